"""Fingertip motions in the finger plane, shared by the regrasping grasp, the initial adjustment
motion and the strategy-flow executor.

Positions use the finger-plane coordinates of :mod:`robot.strategies.planar` (``a`` outwards from
the base joint, ``d`` below the base joints' plane [mm]); motions keep the distal joint at its
current angle unless told otherwise. Free motions (:func:`move_tips`) start from the measured tip
positions; held motions (:func:`drive_tips`, :func:`swing_round`) run on set-points from a given
start, so a tip pressing on the object (and lagging its set-point by the squeeze) keeps pressing.
Every function reads only encoders, joint torques and slider positions.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass

import numpy as np

from robot.driver import HandDriver, PositionCommand
from robot.exceptions import InvalidCommand
from robot.strategies.base import check_positive, hold_position
from robot.strategies.planar import ik_tip_fixed_distal, tip_position_ad


# ------------------------------------------------------------------------ fingertip motions
def tip_ad(driver: HandDriver, finger: int, /) -> tuple[float, float]:
    """Fingertip centre (a, d) [mm] of ``finger`` from its encoders."""
    f = driver.hand.fingers[finger]
    return tip_position_ad(f, driver.joint_angles_rad()[finger, : f.n_joints])


def tip_x_mm(driver: HandDriver, finger: int, /) -> float:
    """Fingertip centre x [mm] (palm frame) from the encoders."""
    f = driver.hand.fingers[finger]
    return f.base_x_mm + f.side * tip_ad(driver, finger)[0]


def a_of_x(driver: HandDriver, finger: int, x_mm: float, /) -> float:
    """Finger-plane ``a`` [mm] of the palm-frame position ``x_mm``."""
    f = driver.hand.fingers[finger]
    return f.side * (x_mm - f.base_x_mm)


def table_depth_mm(driver: HandDriver, table_z_mm: float, /) -> float:
    """Depth ``d`` [mm] of a fingertip centre that touches a table at height ``table_z_mm``."""
    return driver.hand_z_mm() - table_z_mm - driver.hand.r_tip_mm


def fingers_on_side(driver: HandDriver, side: int, /) -> list[int]:
    """Indices of the fingers with ``Finger.side == side``."""
    return [i for i, f in enumerate(driver.hand.fingers) if f.side == side]


def move_tips(
    driver: HandDriver,
    targets: Mapping[int, tuple[float, float]],
    /,
    *,
    speed_mm_per_s: float,
    contact_torque_Nm: float | None = None,
    stop: Callable[[], bool] | None = None,
) -> dict[int, bool]:
    """Move fingertips along straight lines in (a, d) to ``targets`` under position control.

    Args:
        driver: The hand.
        targets: finger -> target (a, d) [mm]; the distal joint keeps its current angle.
        speed_mm_per_s: Fingertip speed [mm/s].
        contact_torque_Nm: If given, a finger stops (holding its position) as soon as one of its
            joint torques departs from its value at the start by more than this [N m].
        stop: Optional condition checked every period; True ends every motion at once.

    Returns:
        finger -> True if it stopped on a contact (or ``stop``), False if it reached its target or
        the target was out of reach.
    """
    check_positive("speed_mm_per_s", speed_mm_per_s)
    hand = driver.hand
    q0 = driver.joint_angles_rad()
    tau0 = driver.joint_torques_Nm()
    start = {i: tip_ad(driver, i) for i in targets}
    last = {i: float(q0[i, hand.fingers[i].n_joints - 1]) for i in targets}
    length = max(math.dist(start[i], targets[i]) for i in targets) if targets else 0.0
    n = max(1, math.ceil(length / (speed_mm_per_s * driver.control_period_s)))
    active = dict.fromkeys(targets, True)
    hit = dict.fromkeys(targets, False)
    for k in range(1, n + 1):
        if stop is not None and stop():
            for i in targets:
                if active[i]:
                    hit[i] = True
                    hold_position(driver, i)
            return hit
        tau = driver.joint_torques_Nm()
        for i in targets:
            if not active[i]:
                continue
            if contact_torque_Nm is not None and float(
                np.nanmax(np.abs(tau[i] - tau0[i]))
            ) > contact_torque_Nm:
                active[i], hit[i] = False, True
                hold_position(driver, i)
                continue
            s = k / n
            a = start[i][0] + s * (targets[i][0] - start[i][0])
            d = start[i][1] + s * (targets[i][1] - start[i][1])
            try:
                q1, q2 = ik_tip_fixed_distal(hand.fingers[i], a, d, theta_last_rad=last[i])
            except InvalidCommand:
                active[i] = False
                continue
            driver.command(i, 0, PositionCommand(q1))
            driver.command(i, 1, PositionCommand(q2))
        if not any(active.values()):
            break
        driver.wait(driver.control_period_s)
    driver.wait(0.05)
    return hit


def move_hand_to(driver: HandDriver, z_mm: float, /, *, speed_mm_per_s: float) -> None:
    """Move the hand mount to ``z_mm`` and wait until it is there (encoder within 0.5 mm)."""
    from robot.strategies.base import wait_until

    driver.move_hand(z_mm, speed_mm_per_s=speed_mm_per_s)
    wait_until(
        driver,
        lambda: abs(driver.hand_z_mm() - z_mm) < 0.5,
        timeout_s=abs(driver.hand_z_mm() - z_mm) / speed_mm_per_s + 1.0,
    )


def insert_along_table(
    driver: HandDriver,
    fingers: list[int],
    table_z_mm: float,
    x_limit_mm: float,
    /,
    *,
    speed_mm_per_s: float,
    contact_torque_Nm: float,
) -> dict[int, bool]:
    """Fingertips go down to the table, then move in along it until a contact or ``x_limit_mm``.

    Returns:
        finger -> True when it stopped on a contact.
    """
    d_table = table_depth_mm(driver, table_z_mm)
    move_tips(
        driver,
        {i: (tip_ad(driver, i)[0], d_table) for i in fingers},
        speed_mm_per_s=speed_mm_per_s,
    )
    targets = {i: (a_of_x(driver, i, x_limit_mm), d_table) for i in fingers}
    return move_tips(
        driver, targets, speed_mm_per_s=speed_mm_per_s, contact_torque_Nm=contact_torque_Nm
    )


# ------------------------------------------------------------------------ held motions
def drive_tips(
    driver: HandDriver,
    path: Callable[[int, float], tuple[float, float, float]],
    fingers: list[int],
    length_mm: float,
    /,
    *,
    speed_mm_per_s: float,
) -> None:
    """Drive fingertip set-points along ``path(finger, s) -> (a, d, theta_last)`` for s in (0, 1].

    Unlike :func:`move_tips`, the path starts where the caller says, not at the measured tips: a
    tip that presses on the object lags its set-point by the squeeze, so starting from the encoders
    would release the grip at the first step.
    """
    n = max(1, math.ceil(length_mm / (speed_mm_per_s * driver.control_period_s)))
    for k in range(1, n + 1):
        for i in fingers:
            a, d, th = path(i, k / n)
            try:
                q1, q2 = ik_tip_fixed_distal(driver.hand.fingers[i], a, d, theta_last_rad=th)
            except InvalidCommand:
                continue
            for j, q in enumerate((q1, q2, th)):
                driver.command(i, j, PositionCommand(q))
        driver.wait(driver.control_period_s)
    driver.wait(0.05)


@dataclass(frozen=True)
class HeldObject:
    """Where the robot believes the pinched object is, in the hand frame (from encoders only).

    Attributes:
        x_mm: Centre across the palm [mm].
        d_mm: Centre depth below the base joints [mm].
        rho_mm: Set-point distance of a pressing tip centre from it (R + r_tip - squeeze) [mm].
    """

    x_mm: float
    d_mm: float
    rho_mm: float


def tip_on_arc(
    driver: HandDriver, finger: int, obj: HeldObject, phi_rad: float, /, *, extra_mm: float = 0.0
) -> tuple[float, float]:
    """(a, d) [mm] of a tip at ``phi_rad`` below the horizontal on its own side of the object."""
    f = driver.hand.fingers[finger]
    rho = obj.rho_mm + extra_mm
    return a_of_x(driver, finger, obj.x_mm + f.side * rho * math.cos(phi_rad)), obj.d_mm + (
        rho * math.sin(phi_rad))


def swing_round(
    driver: HandDriver,
    fingers: list[int],
    obj: HeldObject,
    phi_to_rad: float,
    theta_to_rad: float,
    /,
    *,
    speed_mm_per_s: float,
    extra_mm: float = 0.0,
) -> None:
    """Tips move round the object on the arc of radius ``rho + extra`` to ``phi_to`` below the
    horizontal while the distal joint turns to ``theta_to`` (so the distal link passes under the
    object instead of pressing on its top)."""
    q = driver.joint_angles_rad()
    start = {}
    for i in fingers:
        f = driver.hand.fingers[i]
        x, d = tip_x_mm(driver, i), tip_ad(driver, i)[1]
        start[i] = (math.atan2(d - obj.d_mm, f.side * (x - obj.x_mm)), float(q[i, 2]))

    def path(i: int, s: float) -> tuple[float, float, float]:
        phi = start[i][0] + s * (phi_to_rad - start[i][0])
        return (*tip_on_arc(driver, i, obj, phi, extra_mm=extra_mm),
                start[i][1] + s * (theta_to_rad - start[i][1]))

    sweep = max(abs(phi_to_rad - start[i][0]) for i in fingers) * (obj.rho_mm + extra_mm)
    drive_tips(driver, path, fingers, sweep, speed_mm_per_s=speed_mm_per_s)
