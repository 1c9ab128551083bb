"""``MujocoHand``: the :class:`~robot.driver.HandDriver` on the generated MuJoCo scene.

Python stays out of the per-step path: commands and set-point ramps are updated once per control
period, and between updates ``mujoco.mj_step(model, data, nstep=k)`` runs ``k`` steps in C. After
each
period the state is checked for divergence (non-finite values or MuJoCo's bad-acceleration warning:
:class:`~robot.driver.SimulationDiverged`) and against the time limit
(:class:`~robot.driver.TimeLimitReached`). Same inputs -> bit-identical trajectories (single thread,
no randomness).

Joint modes (see :mod:`robot.model`): position and compliant modes use the joint's position actuator
with gains written at run time (``gainprm[0] = kp``, ``biasprm[1:3] = (-kp, -kv)``, ``kv`` for
damping ratio ``dampratio`` at the joint's reference inertia); torque mode uses the motor; locked
mode
activates the joint equality with the lock angle in ``eq_data``. The torque sensor reads the total
actuator torque at the joint plus, for a locked joint, the lock's reaction torque.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable

import mujoco
import numpy as np

from robot.driver import (
    CompliantCommand,
    JointCommand,
    JointMode,
    LockCommand,
    PositionCommand,
    SensorReading,
    SimulationDiverged,
    TimeLimitReached,
    TorqueCommand,
    check_joint_index,
)
from robot.exceptions import InvalidCommand
from robot.model import (
    ModelOptions,
    build_mjcf,
    default_hand_z0_mm,
    joint_name,
    palm_offset_mm,
)
from transfer.column import Column
from transfer.hand import Hand

_EQUALITY = int(mujoco.mjtConstraint.mjCNSTR_EQUALITY)
_BADQACC = int(mujoco.mjtWarning.mjWARN_BADQACC)


class MujocoHand:
    """Simulated thesis hand, table slider and object.

    Args:
        hand: Hand description.
        column: Object description.
        options: Scene settings (timestep etc.).
        control_period_s: Period of the controllers [s]; a whole number of timesteps.
        position_kp_Nm_per_rad: Servo stiffness of position mode [N m/rad].
        dampratio: Damping ratio of the position/compliant servos.
        time_limit_s: Simulated-time limit [s]; :meth:`wait` raises ``TimeLimitReached`` at it.

    Attributes:
        model, data: The MuJoCo model and data (ground truth for success judgement and rendering;
            strategies must not use them).
    """

    def __init__(
        self,
        hand: Hand,
        column: Column,
        /,
        *,
        options: ModelOptions | None = None,
        control_period_s: float = 0.005,
        position_kp_Nm_per_rad: float = 10.0,
        dampratio: float = 1.0,
        time_limit_s: float | None = None,
    ) -> None:
        self.options = options or ModelOptions()
        self._hand, self.column = hand, column
        dt = self.options.timestep_s
        n_sub = round(control_period_s / dt) if control_period_s and control_period_s > 0 else 0
        if n_sub < 1 or abs(n_sub * dt - control_period_s) > 1e-9:
            raise InvalidCommand(
                f"`control_period_s` must be a positive multiple of the timestep {dt} s, "
                f"got {control_period_s!r}"
            )
        for name, value in (
            ("position_kp_Nm_per_rad", position_kp_Nm_per_rad),
            ("dampratio", dampratio),
        ):
            if not (math.isfinite(value) and value > 0):
                raise InvalidCommand(f"`{name}` must be positive, got {value!r}")
        if time_limit_s is not None and not (math.isfinite(time_limit_s) and time_limit_s > 0):
            raise InvalidCommand(f"`time_limit_s` must be positive or None, got {time_limit_s!r}")
        self._n_sub = n_sub
        self._period = n_sub * dt
        self._kp_pos = position_kp_Nm_per_rad
        self._zeta = dampratio
        self.time_limit_s = time_limit_s
        self.mjcf = build_mjcf(hand, column, self.options)
        self.model = mujoco.MjModel.from_xml_string(self.mjcf)
        self.data = mujoco.MjData(self.model)
        m = self.model
        self._shape = (hand.n_fingers, max(f.n_joints for f in hand.fingers))
        self._pairs: list[tuple[int, int]] = [
            (i, j) for i, f in enumerate(hand.fingers) for j in range(f.n_joints)
        ]
        n = len(self._pairs)

        def jid(name: str) -> int:
            return mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, name)

        def aid(name: str) -> int:
            return mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_ACTUATOR, name)

        def sadr(name: str) -> int:
            return int(m.sensor_adr[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SENSOR, name)])

        names = [joint_name(i, j) for i, j in self._pairs]
        self._qadr = np.array([m.jnt_qposadr[jid(nm)] for nm in names])
        self._dadr = np.array([m.jnt_dofadr[jid(nm)] for nm in names])
        self._a_pos = np.array([aid(nm + "_pos") for nm in names])
        self._a_mot = np.array([aid(nm + "_mot") for nm in names])
        self._eq = np.array(
            [mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_EQUALITY, nm + "_lock") for nm in names]
        )
        self._eq_to_k = {int(e): k for k, e in enumerate(self._eq)}
        self._s_angle = np.array([sadr(nm + "_angle") for nm in names])
        self._s_torque = np.array([sadr(nm + "_torque") for nm in names])
        self._s_hand, self._s_table = sadr("hand_z"), sadr("table_z")
        self._s_palm = sadr("palm_contact")
        self._a_hand, self._a_table = aid("hand_z"), aid("table_z")
        self._inertia = np.array(m.dof_M0[self._dadr])
        self._index = {p: k for k, p in enumerate(self._pairs)}
        self.hand_z0_mm = (
            self.options.hand_z0_mm
            if self.options.hand_z0_mm is not None
            else default_hand_z0_mm(hand, column)
        )
        self.palm_offset_mm = palm_offset_mm(hand)
        # Controller state: every joint starts position-controlled at its initial angle (0).
        self._modes = [JointMode.POSITION] * n
        self._set = np.zeros(n)
        self._target = np.zeros(n)
        self._rate = np.full(n, np.inf)
        self._ramping = False
        self._hand_set = self._hand_target = self.hand_z0_mm
        self._hand_speed = math.inf
        self._table_set = self._table_target = 0.0
        self._table_speed = math.inf
        self._steps = 0
        self.step_wall_s = 0.0
        """Wall-clock time spent inside ``mj_step`` [s] (for the speed benchmark)."""
        self._observers: list[Callable[[MujocoHand], None]] = []
        for k in range(n):
            self._set_gains(k, self._kp_pos)
            self.data.ctrl[self._a_pos[k]] = 0.0
        # Positions, sensors and contacts of the initial state, so that reads and renders before
        # the first step see the scene (without it every body sits at the origin and a render is
        # black). mj_forward integrates nothing and leaves the warm start alone: the first step
        # recomputes all of it from the same state, so the trajectory is unchanged.
        mujoco.mj_forward(self.model, self.data)

    # ------------------------------------------------------------------------ HandDriver reads
    @property
    def hand(self) -> Hand:
        return self._hand

    @property
    def control_period_s(self) -> float:
        return self._period

    @property
    def sim_steps(self) -> int:
        """Number of MuJoCo steps taken so far."""
        return self._steps

    def time_s(self) -> float:
        return float(self.data.time)

    def _to_grid(self, flat: np.ndarray) -> np.ndarray:
        out = np.full(self._shape, np.nan)
        for k, (i, j) in enumerate(self._pairs):
            out[i, j] = flat[k]
        return out

    def joint_angles_rad(self) -> np.ndarray:
        return self._to_grid(self.data.sensordata[self._s_angle])

    def joint_torques_Nm(self) -> np.ndarray:
        tau = np.array(self.data.sensordata[self._s_torque])
        d = self.data
        nefc = d.nefc
        if nefc and any(md is JointMode.LOCKED for md in self._modes):
            rows = np.flatnonzero(d.efc_type[:nefc] == _EQUALITY)
            for r in rows:
                k = self._eq_to_k.get(int(d.efc_id[r]))
                if k is not None:
                    tau[k] += d.efc_force[r]
        return self._to_grid(tau)

    def palm_contact(self) -> bool:
        return bool(self.data.sensordata[self._s_palm] > 0)

    def hand_z_mm(self) -> float:
        return self.hand_z0_mm + 1e3 * float(self.data.sensordata[self._s_hand])

    def table_z_mm(self) -> float:
        return 1e3 * float(self.data.sensordata[self._s_table])

    def read(self) -> SensorReading:
        return SensorReading(
            time_s=self.time_s(),
            joint_angles_rad=self.joint_angles_rad(),
            joint_torques_Nm=self.joint_torques_Nm(),
            palm_contact=self.palm_contact(),
            hand_z_mm=self.hand_z_mm(),
            table_z_mm=self.table_z_mm(),
        )

    def joint_mode(self, finger: int, joint: int, /) -> JointMode:
        check_joint_index(self._hand, finger, joint)
        return self._modes[self._index[(finger, joint)]]

    # ---------------------------------------------------------------------- HandDriver commands
    def _set_gains(self, k: int, kp: float) -> None:
        a = self._a_pos[k]
        kv = 2.0 * self._zeta * math.sqrt(kp * self._inertia[k]) if kp > 0 else 0.0
        self.model.actuator_gainprm[a, 0] = kp
        self.model.actuator_biasprm[a, 1] = -kp
        self.model.actuator_biasprm[a, 2] = -kv

    def command(self, finger: int, joint: int, cmd: JointCommand, /) -> None:
        check_joint_index(self._hand, finger, joint)
        k = self._index[(finger, joint)]
        d, m = self.data, self.model
        q_now = float(d.qpos[self._qadr[k]])
        d.eq_active[self._eq[k]] = 0
        d.ctrl[self._a_mot[k]] = 0.0
        if isinstance(cmd, TorqueCommand):
            self._set_gains(k, 0.0)
            d.ctrl[self._a_mot[k]] = cmd.tau_Nm
        elif isinstance(cmd, PositionCommand):
            if self._modes[k] is not JointMode.POSITION:
                self._set[k] = q_now
            self._set_gains(k, self._kp_pos)
            self._target[k] = cmd.target_rad
            self._rate[k] = math.inf if cmd.rate_rad_per_s is None else cmd.rate_rad_per_s
            if cmd.rate_rad_per_s is None:
                self._set[k] = cmd.target_rad
            d.ctrl[self._a_pos[k]] = self._set[k]
        elif isinstance(cmd, CompliantCommand):
            self._set_gains(k, cmd.k_theta_Nm_per_rad)
            d.ctrl[self._a_pos[k]] = cmd.theta_ref_rad + cmd.tau_bias_Nm / cmd.k_theta_Nm_per_rad
        elif isinstance(cmd, LockCommand):
            self._set_gains(k, 0.0)
            m.eq_data[self._eq[k], 0] = q_now if cmd.theta_rad is None else cmd.theta_rad
            d.eq_active[self._eq[k]] = 1
        else:
            raise InvalidCommand(
                f"unknown joint command {cmd!r}; valid: TorqueCommand, PositionCommand, "
                "CompliantCommand, LockCommand"
            )
        self._modes[k] = cmd.mode
        self._ramping = any(
            md is JointMode.POSITION and self._set[i] != self._target[i]
            for i, md in enumerate(self._modes)
        )

    @staticmethod
    def _check_move(name: str, z_mm: float, speed: float) -> None:
        if z_mm is None or not math.isfinite(z_mm):
            raise InvalidCommand(f"`{name}` target must be a finite height [mm], got {z_mm!r}")
        if speed is None or not (math.isfinite(speed) and speed > 0):
            raise InvalidCommand(f"`speed_mm_per_s` must be positive, got {speed!r}")

    def move_hand(self, z_mm: float, /, *, speed_mm_per_s: float) -> None:
        self._check_move("move_hand", z_mm, speed_mm_per_s)
        lo, hi = self.hand_z0_mm - 500.0, self.hand_z0_mm + 500.0
        if not lo <= z_mm <= hi:
            raise InvalidCommand(f"hand height must be in [{lo}, {hi}] mm, got {z_mm}")
        self._hand_target, self._hand_speed = float(z_mm), float(speed_mm_per_s)

    def move_table(self, z_mm: float, /, *, speed_mm_per_s: float) -> None:
        self._check_move("move_table", z_mm, speed_mm_per_s)
        if not -200.0 <= z_mm <= 200.0:
            raise InvalidCommand(f"table height must be in [-200, 200] mm, got {z_mm}")
        self._table_target, self._table_speed = float(z_mm), float(speed_mm_per_s)

    # ------------------------------------------------------------------------------- stepping
    def add_observer(self, fn: Callable[[MujocoHand], None], /) -> None:
        """Call ``fn(self)`` after every control period (e.g. a video recorder)."""
        self._observers.append(fn)

    @staticmethod
    def _approach(current: float, target: float, step: float) -> float:
        if abs(target - current) <= step:
            return target
        return current + math.copysign(step, target - current)

    def _update_controls(self) -> None:
        d, period = self.data, self._period
        if self._ramping:
            still = False
            for k, md in enumerate(self._modes):
                if md is JointMode.POSITION and self._set[k] != self._target[k]:
                    self._set[k] = self._approach(
                        self._set[k], self._target[k], self._rate[k] * period
                    )
                    d.ctrl[self._a_pos[k]] = self._set[k]
                    still = still or self._set[k] != self._target[k]
            self._ramping = still
        if self._hand_set != self._hand_target:
            self._hand_set = self._approach(
                self._hand_set, self._hand_target, self._hand_speed * period
            )
        d.ctrl[self._a_hand] = (self._hand_set - self.hand_z0_mm) * 1e-3
        if self._table_set != self._table_target:
            self._table_set = self._approach(
                self._table_set, self._table_target, self._table_speed * period
            )
        d.ctrl[self._a_table] = self._table_set * 1e-3

    def _check_state(self) -> None:
        d = self.data
        if d.warning[_BADQACC].number > 0 or not math.isfinite(
            float(d.qpos @ d.qpos) + float(d.qvel @ d.qvel)
        ):
            raise SimulationDiverged(
                f"simulation diverged at t = {d.time:.4f} s (non-finite state or bad acceleration)"
            )

    def wait(self, duration_s: float, /) -> None:
        if duration_s is None or not (math.isfinite(duration_s) and duration_s >= 0):
            raise InvalidCommand(f"`duration_s` must be >= 0, got {duration_s!r}")
        periods = max(1, math.ceil(duration_s / self._period - 1e-9))
        m, d, n_sub = self.model, self.data, self._n_sub
        limit = self.time_limit_s
        clock = time.perf_counter
        for _ in range(periods):
            self._update_controls()
            t0 = clock()
            mujoco.mj_step(m, d, nstep=n_sub)
            self.step_wall_s += clock() - t0
            self._steps += n_sub
            self._check_state()
            for fn in self._observers:
                fn(self)
            if limit is not None and d.time >= limit - 1e-9:
                raise TimeLimitReached(f"simulated-time limit {limit} s reached")
