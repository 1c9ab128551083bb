"""Regrasping-based grasp (groups C_1 / C_2, Sec. 2.3.4, Fig. 2.18) and the fingertip motions it
shares with the initial adjustment motion.

For an object too small for a fingertip to get under it (``d_robot < pi D_tip / L_r``):

1. ``approach`` (open, descend, follow: every fingertip on the table, touching the object).
2. ``pick_up``: the left finger and one right finger pinch the object between their tips (each tip
   pushed ``squeeze_mm`` further in under position control) and the hand rises by ``lift_mm``
   (about one fingertip diameter), Fig. 2.18(a).
3. ``hook``: the remaining finger slides its tip along the table under the object's near half,
   Fig. 2.18(b).
4. ``release``: the pinching fingers open; the object comes down on the hooking fingertip and the
   table, so there is a gap under it, Fig. 2.18(c).
5. ``swing``: the left finger swings out and both released fingertips go down to the table, so they
   do not interfere while closing, Fig. 2.18(d).
6. ``insert``: both released fingertips move in along the table into the gap, Fig. 2.18(e).
7. ``rolling`` (C_2 only): the right fingers flex under a larger torque while the left finger holds
   still as a support, so the object rolls over the left finger towards the palm instead of having
   to slide (the friction is too large for sliding).
8. ``grasp``: constant torque control envelops the object, Fig. 2.18(f); ``table_down`` checks it.

Every decision uses encoders, joint torques and the slider positions only. Fingertip motions use
the finger-plane coordinates of :mod:`robot.strategies.planar` (``a`` outwards from the base joint,
``d`` below the base joints' plane [mm]) and keep the distal joint at its current angle.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass

import numpy as np

from robot.driver import HandDriver, PositionCommand
from robot.exceptions import InvalidCommand
from robot.strategies.approach import ApproachOutcome, ApproachParams, approach
from robot.strategies.base import (
    PhaseLog,
    Strategy,
    apply_torques,
    check_positive,
    hold_position,
    lower_table,
    normalised_torques_Nm,
    wait_settled,
)
from robot.strategies.planar import ik_tip_fixed_distal, tip_position_ad
from robot.strategies.sliding import ReleaseCheck, check_tau_norm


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


# ------------------------------------------------------------------------------- strategy
@dataclass(frozen=True)
class RegraspParams:
    """Motion parameters of the regrasping-based grasp.

    Attributes:
        squeeze_mm: How far each pinching fingertip is pushed past its contact [mm].
        lift_mm: Hand rise while pinching [mm]; ``None`` = D_tip + 5 mm, enough for a fingertip to
            pass under the object.
        hook_fraction: Where the hooking fingertip stops, as a fraction of H_object from the
            object's centre towards its own side (0 = under the centre) [-].
        swing_mm: How far the left fingertip swings out before it goes down [mm].
        speed_mm_per_s: Fingertip speed of every motion [mm/s].
        lift_speed_mm_per_s: Hand speed [mm/s].
        contact_torque_Nm: Torque change that signals a contact [N m].
        rolling_gain: C_2: torque factor of the right fingers during the rolling motion [-].
        rolling_s: C_2: duration of the rolling motion [s].
    """

    squeeze_mm: float = 2.0
    lift_mm: float | None = None
    hook_fraction: float = 0.2
    swing_mm: float = 6.0
    speed_mm_per_s: float = 30.0
    lift_speed_mm_per_s: float = 20.0
    contact_torque_Nm: float = 0.01
    rolling_gain: float = 2.0
    rolling_s: float = 1.0

    def __post_init__(self) -> None:
        for name in ("squeeze_mm", "swing_mm", "speed_mm_per_s", "lift_speed_mm_per_s",
                     "contact_torque_Nm", "rolling_gain", "rolling_s"):
            check_positive(name, getattr(self, name))
        if self.lift_mm is not None:
            check_positive("lift_mm", self.lift_mm)
        if not (math.isfinite(self.hook_fraction) and -0.5 <= self.hook_fraction <= 0.5):
            raise InvalidCommand(
                f"`hook_fraction` must be in [-0.5, 0.5], got {self.hook_fraction!r}"
            )


@dataclass(frozen=True)
class RegraspingGrasp(Strategy):
    """Regrasping-based grasp (C_1), or with rolling motion after detaching (C_2, ``rolling``).

    Attributes:
        approach: Approach-phase parameters.
        motion: Pick-up / hook / insertion parameters.
        rolling: Use the rolling motion before the constant torque (group C_2).
        tau_norm: Normalised torques of the constant-torque phase.
        mass_kg: Object mass used for the normalisation [kg].
        grasp_max_s: Longest time given to the torque phase to settle [s].
        release: The table-lowering check.
    """

    approach: ApproachParams
    motion: RegraspParams = RegraspParams()
    rolling: bool = False
    tau_norm: tuple[float, ...] = (2.0, 1.5)
    mass_kg: float = 0.04
    grasp_max_s: float = 3.0
    release: ReleaseCheck = ReleaseCheck()

    name = "regrasping"

    def __post_init__(self) -> None:
        check_tau_norm(self.tau_norm)
        check_positive("mass_kg", self.mass_kg)
        check_positive("grasp_max_s", self.grasp_max_s)

    @property
    def label(self) -> str:
        """Flow-diagram name: ``regrasping`` or ``regrasping_rolling``."""
        return "regrasping_rolling" if self.rolling else "regrasping"

    def run(self, driver: HandDriver, log: PhaseLog, /) -> None:
        out = approach(driver, self.approach, log)
        if not out.touched_table:
            return
        if not regrasp(driver, out, self.approach.h_object_mm, self.motion, log):
            return
        finish_with_torque(
            driver, log, tau_norm=self.tau_norm, mass_kg=self.mass_kg,
            grasp_max_s=self.grasp_max_s, release=self.release,
            rolling=self.motion if self.rolling else None,
        )


def regrasp(
    driver: HandDriver,
    out: ApproachOutcome,
    h_object_mm: float,
    motion: RegraspParams,
    log: PhaseLog,
    /,
) -> bool:
    """Phases ``pick_up`` .. ``insert`` after an approach; False when the pick-up failed."""
    hand = driver.hand
    left = fingers_on_side(driver, -1)
    right = fingers_on_side(driver, +1)
    if len(right) < 2 and len(left) < 2:
        raise InvalidCommand("the regrasping-based grasp needs two fingers on one side")
    # the side with two fingers pinches with one and hooks with the other
    pinch_a, pinch_b, hooker = (left[0], right[0], right[1]) if len(right) >= 2 else (
        right[0], left[0], left[1])
    speed, thr = motion.speed_mm_per_s, motion.contact_torque_Nm
    lift = hand.d_tip_mm + 5.0 if motion.lift_mm is None else motion.lift_mm
    with log.phase(driver, "pick_up"):
        x_a, x_b = tip_x_mm(driver, pinch_a), tip_x_mm(driver, pinch_b)
        x_c = 0.5 * (x_a + x_b)
        squeeze = {}
        for i in (pinch_a, pinch_b, hooker):
            a, d = tip_ad(driver, i)
            squeeze[i] = (a - motion.squeeze_mm, d)
        move_tips(driver, squeeze, speed_mm_per_s=speed)
        tau_pinch = driver.joint_torques_Nm()
        move_hand_to(driver, driver.hand_z_mm() + lift, speed_mm_per_s=motion.lift_speed_mm_per_s)
        driver.wait(0.1)
        # the pinch still pushes on something: the tips have not closed past each other
        gap_tips = abs(tip_x_mm(driver, pinch_b) - tip_x_mm(driver, pinch_a))
        held = gap_tips > hand.d_tip_mm and float(
            np.nanmax(np.abs(driver.joint_torques_Nm()[pinch_a]))
        ) > 0.5 * float(np.nanmax(np.abs(tau_pinch[pinch_a])))
        log.notes["pick_up_held"] = bool(held)
    if not held:
        return False
    with log.phase(driver, "hook"):
        # the hooking tip goes round the object's lower quarter, staying in contact, so that it
        # pushes up on it while the other two still pinch
        side = hand.fingers[hooker].side
        a0, d0 = tip_ad(driver, hooker)
        x_hook = x_c + side * motion.hook_fraction * h_object_mm
        d_table = table_depth_mm(driver, out.table_z_mm)
        a_mid = 0.5 * (a0 + a_of_x(driver, hooker, x_hook))
        move_tips(driver, {hooker: (a0 + 0.5, 0.5 * (d0 + d_table))}, speed_mm_per_s=speed)
        move_tips(driver, {hooker: (a_mid, d_table - 0.5 * h_object_mm)},
                  speed_mm_per_s=speed)
        move_tips(driver, {hooker: (a_of_x(driver, hooker, x_hook), d_table - 0.5 * h_object_mm)},
                  speed_mm_per_s=speed)
    with log.phase(driver, "release"):
        opened = {}
        for i in (pinch_a, pinch_b):
            a, d = tip_ad(driver, i)
            opened[i] = (a + motion.squeeze_mm + 3.0, d)
        move_tips(driver, opened, speed_mm_per_s=speed)
        driver.wait(0.2)
    with log.phase(driver, "swing"):
        a, d = tip_ad(driver, pinch_a)
        move_tips(driver, {pinch_a: (a + motion.swing_mm, d)}, speed_mm_per_s=speed)
    with log.phase(driver, "insert"):
        inserted = insert_along_table(
            driver, [pinch_a, pinch_b], out.table_z_mm, x_c, speed_mm_per_s=speed,
            contact_torque_Nm=thr,
        )
        log.notes["inserted"] = int(sum(inserted.values()))
    return True


def rolling_motion(driver: HandDriver, tau_Nm: np.ndarray, motion: RegraspParams, /) -> None:
    """C_2 rolling motion: the left finger(s) hold still, the right ones flex under
    ``rolling_gain`` times the grasp torque for ``rolling_s`` [s]."""
    from robot.driver import TorqueCommand

    for i, f in enumerate(driver.hand.fingers):
        if f.side < 0:
            hold_position(driver, i)
        else:
            for j in range(f.n_joints):
                driver.command(i, j, TorqueCommand(float(motion.rolling_gain * tau_Nm[i, j])))
    driver.wait(motion.rolling_s)


def finish_with_torque(
    driver: HandDriver,
    log: PhaseLog,
    /,
    *,
    tau_norm: tuple[float, ...],
    mass_kg: float,
    grasp_max_s: float,
    release: ReleaseCheck,
    rolling: RegraspParams | None = None,
) -> None:
    """Optional rolling motion, then constant torque and the table-lowering check."""
    tau = normalised_torques_Nm(driver, tau_norm, mass_kg)
    if rolling is not None:
        with log.phase(driver, "rolling"):
            rolling_motion(driver, tau, rolling)
    with log.phase(driver, "grasp"):
        apply_torques(driver, tau)
        log.notes["grasp_settled"] = wait_settled(driver, max_s=grasp_max_s)
        log.notes["palm_contact_after_grasp"] = driver.palm_contact()
    with log.phase(driver, "table_down"):
        lower_table(driver, drop_mm=release.drop_mm, speed_mm_per_s=release.speed_mm_per_s,
                    hold_s=release.hold_s)
