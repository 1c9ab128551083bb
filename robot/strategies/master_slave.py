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
   Nothing is sensed or adapted: a master-slave system just follows.
3. ``hold``: the last sample is held for ``hold_s``.
4. ``table_down``: the table slider is lowered (:class:`~robot.strategies.sliding.ReleaseCheck`),
   the final check every strategy ends with, so that :func:`robot.simulate.simulate` judges the
   master-slave run exactly as any other (:mod:`robot.success`, ground truth for judging only).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from robot.driver import HandDriver, PositionCommand
from robot.exceptions import InvalidCommand
from robot.strategies.base import PhaseLog, Strategy, check_positive, lower_table, wait_until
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
    """

    trajectory: JointTrajectory
    place_rate_rad_per_s: float = 3.0
    place_speed_mm_per_s: float = 60.0
    place_timeout_s: float = 4.0
    hand_speed_mm_per_s: float = 1000.0
    hold_s: float = 0.3
    release: ReleaseCheck = ReleaseCheck()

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
        with log.phase(driver, "follow"):
            for k in range(n):
                self._command(driver, q_path[k])
                driver.move_hand(z0 + float(dz_path[k]), speed_mm_per_s=self.hand_speed_mm_per_s)
                driver.wait(period)
                q_now = driver.joint_angles_rad()
                err[k] = float(np.max(np.abs(q_now[mask] - q_path[k][mask])))
        log.notes["follow_samples"] = n
        log.notes["track_err_max_deg"] = float(np.degrees(err.max()))
        log.notes["track_err_rms_deg"] = float(np.degrees(np.sqrt(np.mean(err**2))))
        with log.phase(driver, "hold"):
            driver.wait(self.hold_s)
        with log.phase(driver, "table_down"):
            r = self.release
            lower_table(driver, drop_mm=r.drop_mm, speed_mm_per_s=r.speed_mm_per_s, hold_s=r.hold_s)
