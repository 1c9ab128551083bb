"""Master-slave baseline (dissertation Sec. 1.2, Fig. 1.3): the robot replays recorded joint
trajectories as they are, with no sensing and no strategy of its own.

The human motion (already retargeted to this hand's joints, see :mod:`scalegrasp.retarget`) is given
as samples: times ``time_s`` (T,) [s], joint targets ``joint_rad`` (T, n_fingers, n_joints) [rad]
and hand-mount height offsets ``hand_dz_mm`` (T,) [mm] from the start height ``start_z_mm`` [mm].
:class:`MasterSlave` runs four phases:

1. ``place``: the fingers take the first sampled posture at the driver's start height (clear of the
   object in any posture), then the hand moves to ``start_z_mm + hand_dz_mm[0]``: the slave starts
   where the master started, placed over the object (the operator's job, not sensed).
2. ``follow``: once per control period every joint is position-controlled towards the trajectory
   linearly interpolated at the elapsed time, and the hand mount towards the interpolated height.
   Without :class:`ContactHold` nothing is sensed or adapted: a master-slave system just follows.
   With it (``contact=ContactHold()``) the follow is *contact-aware*, from the robot's own sensors
   only: a joint whose torque sensor reads more than ``tau_detect_Nm`` in the direction its
   command is ahead of its encoder by at least ``lag_detect_rad``, for ``periods`` control periods
   in a row, is blocked by a contact; it then stops driving through it and presses with a bounded
   constant torque (the thesis' normalised torques ``tau_norm`` for the object mass, each finger
   its ``k_theta_scale`` share, :func:`robot.strategies.base.normalised_torques_Nm`) until the
   master's command retreats behind the encoder (the master opens), when position control
   resumes. While the palm's tactile sensor is on, the hand mount does not descend further.
3. ``hold``: the last sample is held for ``hold_s``.
4. ``table_down``: the table slider is lowered (:class:`~robot.strategies.sliding.ReleaseCheck`),
   the final check every strategy ends with, so that :func:`robot.simulate.simulate` judges the
   master-slave run exactly as any other (:mod:`robot.success`, ground truth for judging only).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from robot.driver import HandDriver, PositionCommand, TorqueCommand
from robot.exceptions import InvalidCommand
from robot.strategies.base import (
    PhaseLog,
    Strategy,
    check_positive,
    lower_table,
    normalised_torques_Nm,
    wait_until,
)
from robot.strategies.finish import ReleaseCheck


def _readonly(a: np.ndarray) -> np.ndarray:
    out = np.array(a, dtype=float, copy=True)
    out.flags.writeable = False
    return out


@dataclass(frozen=True)
class JointTrajectory:
    """Sampled joint and hand-height targets for :class:`MasterSlave`.

    Attributes:
        time_s: (T,) sample times [s], strictly increasing (T >= 2); the replay starts at
            ``time_s[0]``.
        joint_rad: (T, n_fingers, n_joints) joint targets [rad] (0 = open horizontal, positive =
            flexion, :mod:`transfer.hand`); NaN only for joints a finger does not have.
        hand_dz_mm: (T,) hand-mount height offsets from ``start_z_mm`` [mm] (positive = up).
        start_z_mm: Height of the finger base joints above the table at the start [mm]; ``None``
            keeps the driver's start height.
    """

    time_s: np.ndarray = field(repr=False)
    joint_rad: np.ndarray = field(repr=False)
    hand_dz_mm: np.ndarray = field(repr=False)
    start_z_mm: float | None = None

    def __post_init__(self) -> None:
        if self.time_s is None or self.joint_rad is None or self.hand_dz_mm is None:
            raise InvalidCommand("`time_s`, `joint_rad` and `hand_dz_mm` are all required")
        t = np.asarray(self.time_s, dtype=float)
        q = np.asarray(self.joint_rad, dtype=float)
        dz = np.asarray(self.hand_dz_mm, dtype=float)
        if t.ndim != 1 or t.size < 2:
            raise InvalidCommand(f"`time_s` must be a (T,) array with T >= 2, got shape {t.shape}")
        if not np.all(np.isfinite(t)) or np.any(np.diff(t) <= 0):
            raise InvalidCommand("`time_s` must be finite and strictly increasing")
        if q.ndim != 3 or q.shape[0] != t.size:
            raise InvalidCommand(
                f"`joint_rad` must have shape ({t.size}, n_fingers, n_joints), got {q.shape}"
            )
        if dz.shape != t.shape or not np.all(np.isfinite(dz)):
            raise InvalidCommand(
                f"`hand_dz_mm` must be a finite ({t.size},) array, got shape {dz.shape}"
            )
        if np.any(np.isinf(q)):
            raise InvalidCommand("`joint_rad` must not contain infinite values")
        z0 = self.start_z_mm
        if z0 is not None and not math.isfinite(z0):
            raise InvalidCommand(f"`start_z_mm` must be finite or None, got {z0!r}")
        object.__setattr__(self, "time_s", _readonly(t))
        object.__setattr__(self, "joint_rad", _readonly(q))
        object.__setattr__(self, "hand_dz_mm", _readonly(dz))

    @property
    def duration_s(self) -> float:
        """Length of the replay [s]."""
        return float(self.time_s[-1] - self.time_s[0])

    def at(self, t_s: np.ndarray, /) -> tuple[np.ndarray, np.ndarray]:
        """Linear interpolation at elapsed times ``t_s`` (K,) [s] from the first sample (clamped).

        Returns:
            ``(joint_rad (K, n_fingers, n_joints) [rad], hand_dz_mm (K,) [mm])``.
        """
        tt = np.asarray(t_s, dtype=float) + self.time_s[0]
        n_t, n_f, n_j = self.joint_rad.shape
        flat = self.joint_rad.reshape(n_t, n_f * n_j)
        q = np.stack([np.interp(tt, self.time_s, flat[:, k]) for k in range(n_f * n_j)], axis=-1)
        return q.reshape(tt.shape + (n_f, n_j)), np.interp(tt, self.time_s, self.hand_dz_mm)


@dataclass(frozen=True)
class ContactHold:
    """Contact-aware following for :class:`MasterSlave` (module docstring, phase 2).

    Attributes:
        tau_detect_Nm: Torque-sensor reading, in the direction the command is ahead, above which a
            lagging joint counts as blocked [N m] (free motion reads < 0.05 N m).
        lag_detect_rad: Least lag of the encoder behind the command for a blocked joint [rad].
        periods: Consecutive control periods both conditions must hold [-].
        tau_norm: Normalised press torques per joint (the last repeats), as
            :func:`robot.strategies.base.normalised_torques_Nm` (the thesis' direct grasp: 2, 1.5).
        mass_kg: Object mass the press torques are normalised with [kg].
        hold_on_palm: Stop the hand mount's descent while the palm's tactile sensor is on.
    """

    tau_detect_Nm: float = 0.1
    lag_detect_rad: float = math.radians(2.0)
    periods: int = 3
    tau_norm: tuple[float, ...] = (2.0, 1.5)
    mass_kg: float = 0.04
    hold_on_palm: bool = True

    def __post_init__(self) -> None:
        for name in ("tau_detect_Nm", "lag_detect_rad", "mass_kg"):
            check_positive(name, getattr(self, name))
        if isinstance(self.periods, bool) or not isinstance(self.periods, int) or self.periods < 1:
            raise InvalidCommand(f"`periods` must be an integer >= 1, got {self.periods!r}")
        if not self.tau_norm or not all(math.isfinite(t) and t > 0 for t in self.tau_norm):
            raise InvalidCommand(f"`tau_norm` must be positive numbers, got {self.tau_norm!r}")


@dataclass(frozen=True)
class MasterSlave(Strategy):
    """Replay a :class:`JointTrajectory` with position control (the master-slave baseline).

    Attributes:
        trajectory: The targets to follow.
        place_rate_rad_per_s: Joint rate while taking the first posture [rad/s].
        place_speed_mm_per_s: Hand speed while moving to the start height [mm/s].
        place_timeout_s: Longest wait for the first posture / start height [s].
        hand_speed_mm_per_s: Hand-mount set-point speed limit while following [mm/s]; the default
            is far above any recorded wrist speed, so the set-point lands on every sample.
        hold_s: Time the last sample is held before the table is lowered [s].
        release: The final table-lowering check.
        contact: Contact-aware following (:class:`ContactHold`); ``None`` = the plain replay.
    """

    trajectory: JointTrajectory
    place_rate_rad_per_s: float = 3.0
    place_speed_mm_per_s: float = 60.0
    place_timeout_s: float = 4.0
    hand_speed_mm_per_s: float = 1000.0
    hold_s: float = 0.3
    release: ReleaseCheck = ReleaseCheck()
    contact: ContactHold | None = None

    name = "master_slave"

    def __post_init__(self) -> None:
        if not isinstance(self.trajectory, JointTrajectory):
            raise InvalidCommand(
                f"`trajectory` must be a JointTrajectory, got {type(self.trajectory).__name__}"
            )
        for name in ("place_rate_rad_per_s", "place_speed_mm_per_s", "place_timeout_s",
                     "hand_speed_mm_per_s"):
            check_positive(name, getattr(self, name))
        if not (math.isfinite(self.hold_s) and self.hold_s >= 0):
            raise InvalidCommand(f"`hold_s` must be >= 0, got {self.hold_s!r}")
        if self.contact is not None and not isinstance(self.contact, ContactHold):
            raise InvalidCommand(
                f"`contact` must be a ContactHold or None, got {type(self.contact).__name__}"
            )

    def _check_shape(self, driver: HandDriver) -> None:
        hand = driver.hand
        _, n_f, n_j = self.trajectory.joint_rad.shape
        want = (hand.n_fingers, max(f.n_joints for f in hand.fingers))
        if (n_f, n_j) != want:
            raise InvalidCommand(
                f"trajectory has {n_f} fingers x {n_j} joints, the hand needs {want[0]} x {want[1]}"
            )
        q = self.trajectory.joint_rad
        for i, f in enumerate(hand.fingers):
            if np.any(np.isnan(q[:, i, : f.n_joints])):
                raise InvalidCommand(f"trajectory targets of finger {i} contain NaN")

    def _command(self, driver: HandDriver, q: np.ndarray, rate: float | None = None) -> None:
        for i, f in enumerate(driver.hand.fingers):
            for j in range(f.n_joints):
                driver.command(i, j, PositionCommand(float(q[i, j]), rate_rad_per_s=rate))

    def run(self, driver: HandDriver, log: PhaseLog, /) -> None:
        self._check_shape(driver)
        traj = self.trajectory
        period = driver.control_period_s
        z0 = driver.hand_z_mm() if traj.start_z_mm is None else float(traj.start_z_mm)
        q_first = traj.joint_rad[0]
        with log.phase(driver, "place"):
            self._command(driver, q_first, self.place_rate_rad_per_s)
            mask = ~np.isnan(q_first)
            wait_until(
                driver,
                lambda: float(np.max(np.abs(driver.joint_angles_rad()[mask] - q_first[mask])))
                < 0.01,
                timeout_s=self.place_timeout_s,
            )
            z_start = z0 + float(traj.hand_dz_mm[0])
            driver.move_hand(z_start, speed_mm_per_s=self.place_speed_mm_per_s)
            wait_until(driver, lambda: abs(driver.hand_z_mm() - z_start) < 0.5,
                       timeout_s=self.place_timeout_s)
        n = int(math.floor(traj.duration_s / period + 1e-9)) + 1
        q_path, dz_path = traj.at(np.arange(1, n + 1) * period)
        err = np.zeros(n)
        follower = None if self.contact is None else _ContactFollower(driver, self.contact, mask)
        with log.phase(driver, "follow"):
            for k in range(n):
                z_cmd = z0 + float(dz_path[k])
                if follower is None:
                    self._command(driver, q_path[k])
                else:
                    follower.command(driver, q_path[k])
                    if self.contact is not None and self.contact.hold_on_palm \
                            and driver.palm_contact():
                        z_cmd = max(z_cmd, driver.hand_z_mm())
                driver.move_hand(z_cmd, speed_mm_per_s=self.hand_speed_mm_per_s)
                driver.wait(period)
                q_now = driver.joint_angles_rad()
                free = mask if follower is None else mask & ~follower.latched
                err[k] = float(np.max(np.abs(q_now[free] - q_path[k][free]))) if free.any() \
                    else 0.0
        log.notes["follow_samples"] = n
        if follower is not None:
            log.notes["contact_joints"] = int(follower.ever.sum())
            log.notes["contact_joints_at_end"] = int(follower.latched.sum())
            if follower.first_s is not None:
                log.notes["first_contact_s"] = follower.first_s
        log.notes["track_err_max_deg"] = float(np.degrees(err.max()))
        log.notes["track_err_rms_deg"] = float(np.degrees(np.sqrt(np.mean(err**2))))
        with log.phase(driver, "hold"):
            driver.wait(self.hold_s)
        with log.phase(driver, "table_down"):
            r = self.release
            lower_table(driver, drop_mm=r.drop_mm, speed_mm_per_s=r.speed_mm_per_s, hold_s=r.hold_s)


class _ContactFollower:
    """The per-joint contact latch of :class:`ContactHold` (state of one follow phase)."""

    def __init__(self, driver: HandDriver, hold: ContactHold, mask: np.ndarray, /) -> None:
        self.hold = hold
        self.mask = mask
        self.press_Nm = normalised_torques_Nm(driver, hold.tau_norm, hold.mass_kg)
        self.count = np.zeros(mask.shape, dtype=int)
        self.latched = np.zeros(mask.shape, dtype=bool)
        self.ever = np.zeros(mask.shape, dtype=bool)
        self.sign = np.zeros(mask.shape)
        self.first_s: float | None = None

    def command(self, driver: HandDriver, target: np.ndarray, /) -> None:
        h = self.hold
        ahead = np.where(self.mask, target - driver.joint_angles_rad(), 0.0)
        tau = np.nan_to_num(driver.joint_torques_Nm())
        sgn = np.sign(ahead)
        blocked = self.mask & (np.abs(ahead) >= h.lag_detect_rad) & (tau * sgn >= h.tau_detect_Nm)
        self.count = np.where(blocked, self.count + 1, 0)
        new = ~self.latched & (self.count >= h.periods)
        released = self.latched & (ahead * self.sign < 0)  # the master opened past the encoder
        self.sign = np.where(new, sgn, self.sign)
        self.latched = (self.latched | new) & ~released
        self.count[released] = 0
        if new.any():
            self.ever |= new
            if self.first_s is None:
                self.first_s = driver.time_s()
        for i, f in enumerate(driver.hand.fingers):
            for j in range(f.n_joints):
                if self.latched[i, j]:
                    cmd = TorqueCommand(float(self.sign[i, j] * self.press_Nm[i, j]))
                else:
                    cmd = PositionCommand(float(target[i, j]))
                driver.command(i, j, cmd)
