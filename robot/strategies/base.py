"""Common machinery of the grasp strategies: the phase log, the strategy base class and small
sensor-driven helpers (wait until a condition, wait until the encoders settle, constant torques).

A strategy is a phase machine over :class:`~robot.driver.HandDriver` readings only: torque
thresholds, encoder angles, the palm ON/OFF sensor, the hand/table slider positions. It never looks
at simulator ground truth.
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from robot.driver import HandDriver, PositionCommand, TorqueCommand
from robot.exceptions import InvalidCommand

G_M_PER_S2 = 9.81


@dataclass(frozen=True)
class PhaseRecord:
    """One phase of a run: name and driver times [s]."""

    phase: str
    t_start_s: float
    t_end_s: float

    def to_dict(self) -> dict[str, float | str]:
        return {"phase": self.phase, "t_start_s": self.t_start_s, "t_end_s": self.t_end_s}


class PhaseLog:
    """Records the phases a strategy goes through (also when a phase ends by an exception)."""

    def __init__(self) -> None:
        self.records: list[PhaseRecord] = []
        self.notes: dict[str, object] = {}

    @contextmanager
    def phase(self, driver: HandDriver, name: str) -> Iterator[None]:
        t0 = driver.time_s()
        try:
            yield
        finally:
            self.records.append(PhaseRecord(name, t0, driver.time_s()))


class Strategy(ABC):
    """A grasp strategy: :meth:`run` drives the hand through its phases."""

    name: ClassVar[str]

    @abstractmethod
    def run(self, driver: HandDriver, log: PhaseLog, /) -> None:
        """Execute the strategy on ``driver``, recording phases in ``log``."""


def check_positive(name: str, value: float) -> None:
    if value is None or not (math.isfinite(value) and value > 0):
        raise InvalidCommand(f"`{name}` must be a positive number, got {value!r}")


def wait_until(driver: HandDriver, condition: Callable[[], bool], /, *, timeout_s: float) -> bool:
    """Wait one control period at a time until ``condition()`` holds; False on timeout."""
    t_end = driver.time_s() + timeout_s
    period = driver.control_period_s
    while driver.time_s() < t_end - 1e-9:
        if condition():
            return True
        driver.wait(period)
    return bool(condition())


def wait_settled(
    driver: HandDriver,
    /,
    *,
    tol_rad: float = 2e-3,
    window_s: float = 0.2,
    min_s: float = 0.3,
    max_s: float = 3.0,
) -> bool:
    """Wait until no encoder moved more than ``tol_rad`` over the last ``window_s`` [s].

    Returns:
        True when settled, False when ``max_s`` passed first.
    """
    period = driver.control_period_s
    t0 = driver.time_s()
    q_ref = driver.joint_angles_rad()
    t_ref = t0
    while True:
        now = driver.time_s()
        q = driver.joint_angles_rad()
        if float(np.nanmax(np.abs(q - q_ref))) >= tol_rad:
            q_ref, t_ref = q, now
        elif now - t_ref >= window_s - 1e-9 and now - t0 >= min_s - 1e-9:
            return True
        if now - t0 >= max_s - 1e-9:
            return False
        driver.wait(period)


def normalised_torques_Nm(
    driver: HandDriver, tau_norm: Sequence[float], mass_kg: float, /, *, split: bool = True
) -> np.ndarray:
    """Joint torques tau_ij = tau_norm_j * m_B g l_j (Fig. 2.15 normalisation).

    ``tau_norm`` gives one value per joint, or fewer: the last value repeats (the thesis' maps use
    ``tau_3 / (m_B g l_3) = tau_2 / (m_B g l_2)``). With ``split`` each finger takes its
    ``k_theta_scale`` share (the two opposing fingers of the thesis hand each push half as hard, so
    that the forces on the object balance).

    Returns:
        (n_fingers, n_joints) torques [N m] (NaN where a finger has fewer joints).
    """
    hand = driver.hand
    if len(tau_norm) == 0:
        raise InvalidCommand("`tau_norm` needs at least one value")
    for t in tau_norm:
        if not (math.isfinite(t) and t >= 0):
            raise InvalidCommand(f"normalised torques must be >= 0, got {list(tau_norm)}")
    n_j = max(f.n_joints for f in hand.fingers)
    out = np.full((hand.n_fingers, n_j), np.nan)
    for i, f in enumerate(hand.fingers):
        share = f.k_theta_scale if split else 1.0
        for j, length in enumerate(f.link_lengths_mm):
            tn = tau_norm[min(j, len(tau_norm) - 1)]
            out[i, j] = share * tn * mass_kg * G_M_PER_S2 * length * 1e-3
    return out


def apply_torques(driver: HandDriver, tau_Nm: np.ndarray, /) -> None:
    """Constant torque control on every joint."""
    for i, f in enumerate(driver.hand.fingers):
        for j in range(f.n_joints):
            driver.command(i, j, TorqueCommand(float(tau_Nm[i, j])))


def ramp_torques(driver: HandDriver, tau_Nm: np.ndarray, /, *, duration_s: float) -> None:
    """Constant torque control reached along a linear ramp of ``duration_s`` [s] (a soft start:
    the torque set-point rises once per control period; 0 = a step).

    Args:
        driver: The hand.
        tau_Nm: (n_fingers, n_joints) final torques [N m].
        duration_s: Ramp time [s] (>= 0).
    """
    if not (math.isfinite(duration_s) and duration_s >= 0):
        raise InvalidCommand(f"`duration_s` must be >= 0, got {duration_s!r}")
    n = max(1, round(duration_s / driver.control_period_s))
    start = driver.joint_torques_Nm()
    start = np.where(np.isfinite(start), start, 0.0)
    for k in range(1, n + 1):
        apply_torques(driver, start + (tau_Nm - start) * (k / n))
        if k < n:
            driver.wait(driver.control_period_s)


def hold_position(driver: HandDriver, finger: int, /) -> None:
    """Position-control every joint of ``finger`` at its current encoder angle."""
    q = driver.joint_angles_rad()
    for j in range(driver.hand.fingers[finger].n_joints):
        driver.command(finger, j, PositionCommand(float(q[finger, j])))


def lower_table(
    driver: HandDriver, /, *, drop_mm: float, speed_mm_per_s: float, hold_s: float
) -> None:
    """Move the table slider down by ``drop_mm`` and wait ``hold_s`` after it arrives."""
    target = driver.table_z_mm() - drop_mm
    driver.move_table(target, speed_mm_per_s=speed_mm_per_s)
    wait_until(
        driver, lambda: driver.table_z_mm() < target + 0.5, timeout_s=drop_mm / speed_mm_per_s + 1.0
    )
    driver.wait(hold_s)


def close_proximal_first(
    driver: HandDriver,
    tau_Nm: np.ndarray,
    /,
    *,
    ramp_s: float = 0.5,
    settle_max_s: float = 1.0,
) -> tuple[bool, ...]:
    """Constant torque control reached link by link, from the palm outwards.

    Stage ``j`` (j = 1 .. n_joints): joints ``1..j`` of every finger are under constant torque
    (joint ``j``'s torque ramped over ``ramp_s`` from what its servo was giving), the joints
    beyond ``j`` are position-held at their angles when the stage starts; the stage ends when the
    encoders settle (at most ``settle_max_s``). With the fingers open round the object the
    proximal link then closes onto it first, then the middle link, then the distal one, as an
    ideal envelope is built (:func:`transfer.success.envelop_posture`). Under a single step of
    all torques the unloaded distal joint, with the least inertia, curls in first and pushes the
    object away from the palm before the proximal links arrive. At the end every joint is under
    ``tau_Nm``.

    Measured after :func:`robot.strategies.palm_carry.carry_to_palm` (12-16 mm objects): the fingers
    are then folded into a claw (joint 1 at 20-40 deg, joint 2 at 135-145 deg, the distal links
    under the object), so stage 1 turns the rigid finger about joint 1 and only presses the tips
    up against the object (link 1 does not approach it); at stage 2 joint 2's torque cannot hold
    joint 1's through the tip contact (about 10 mm from joint 1, 47 mm from joint 2), the finger
    snaps open at joint 2 and link 1 swings onto the object's side. Under constant torque the tip
    contacts then creep (soft friction), faster than the settle tolerance of 0.11 deg per 0.2 s,
    so most stages end at ``settle_max_s`` rather than settled (the returned flags). On a 12 mm
    circle the snap comes at stage 3 instead (joint 2 holds until the distal joint pushes the tip
    on), and the finger ends as a loop with its tip wedged between the object and its own link 1
    (the scene's link 1 / link 3 contact). Where it stops is held by the tip friction short of the
    torque equilibrium; the GGS then dithers the torques
    (:func:`robot.strategies.palm_carry.dither_torques`).

    Args:
        driver: The hand.
        tau_Nm: (n_fingers, n_joints) final torques [N m] (NaN where a finger has fewer joints).
        ramp_s: Soft start of each joint's torque [s] (>= 0).
        settle_max_s: Longest wait for each stage to settle [s] (> 0).

    Returns:
        Whether each stage settled before ``settle_max_s`` (one per joint index).
    """
    if not (math.isfinite(ramp_s) and ramp_s >= 0):
        raise InvalidCommand(f"`ramp_s` must be >= 0, got {ramp_s!r}")
    check_positive("settle_max_s", settle_max_s)
    hand = driver.hand
    tau = np.asarray(tau_Nm, dtype=float)
    n_j = max(f.n_joints for f in hand.fingers)
    if tau.shape != (hand.n_fingers, n_j):
        raise InvalidCommand(
            f"`tau_Nm` must have shape ({hand.n_fingers}, {n_j}), got {tau.shape}"
        )
    period = driver.control_period_s
    settled: list[bool] = []
    for stage in range(n_j):
        q = driver.joint_angles_rad()
        start = driver.joint_torques_Nm()
        for i, f in enumerate(hand.fingers):
            for j in range(stage + 1, f.n_joints):
                driver.command(i, j, PositionCommand(float(q[i, j])))
        n = max(1, round(ramp_s / period))
        for k in range(1, n + 1):
            for i, f in enumerate(hand.fingers):
                for j in range(min(stage, f.n_joints - 1) + 1):
                    t_j = float(tau[i, j])
                    if j == stage:
                        t0 = float(start[i, j]) if math.isfinite(start[i, j]) else 0.0
                        t_j = t0 + (t_j - t0) * (k / n)
                    driver.command(i, j, TorqueCommand(t_j))
            if k < n:
                driver.wait(period)
        settled.append(wait_settled(driver, max_s=settle_max_s))
    return tuple(settled)
