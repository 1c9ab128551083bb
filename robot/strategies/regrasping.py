"""Regrasping-based grasp (groups C_1 / C_2, Sec. 2.3.4, Fig. 2.18).

For an object too small for a fingertip to get under it (``d_robot < pi D_tip / L_r``):

1. ``approach`` (open, descend, follow: every fingertip on the table, touching the object).
2. ``pick_up``: the single finger (finger 0) pinches the object against the pair (fingers 1 and
   2, each at half the force, so the pinch has no twisting couple about the vertical: finger 0
   lies in the plane between them); every tip is pushed ``squeeze_mm`` past contact on
   set-points, the hand rises by about one fingertip diameter and the pinched tips carry the
   object up to ``carry_depth_mm`` below the base joints, where the fingers are flexed enough
   for their distal links to pass under it (Fig. 2.18(a)). The object counts as held when the
   settled single finger still carries a load (:func:`pick_up_held`): a polygon may have wedged
   up out of the squeeze and rest on the tips rather than being pinched.
3. ``hook``: the pair swings round under the object's near half (``hook_deg`` below the
   horizontal, distal joints at ``hook_distal_deg``) while finger 0 keeps pressing (Fig. 2.18(b)).
4. ``release``: finger 0 backs off to the contact plus a clearance; the object settles on the
   hooking pair (Fig. 2.18(c)).
5. ``swing``: finger 0 swings round the object at that clearance (Fig. 2.18(d)).
6. ``insert``: finger 0 moves in under the object until contact (Fig. 2.18(e)).
7. C_2 only, the lifting motion that carries the object to the palm (the friction is too large
   for it to slide up the links). Default ``c2_lift="palm_carry"``: the palm is brought to the
   object (:func:`robot.strategies.palm_carry.carry_to_palm`, phases ``palm_descent`` /
   ``cage_lift``): the hand slider comes down while every fingertip is kept where it is, so the
   object stays on the hooking and inserted tips and the fingers fold round it until the palm
   ON/OFF sensor reports its top; the caged object is then carried back up. That is the relative
   motion the thesis' rolling motion produces (object and palm meet without the object sliding
   on the links). ``c2_lift="rolling"`` keeps the Group-B2 rolling motion (phase ``rolling``:
   the pair flexes under the grasp torque while finger 0 holds still); measured, it leaves the
   rubber object stuck on the links 5-18 mm below the palm (I_b 2.5-4.6).
8. ``grasp``: constant torque control envelops the object, Fig. 2.18(f); ``table_down`` checks it.

Every decision uses encoders, joint torques and the slider positions only; the motions are in
:mod:`robot.strategies.tips`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from robot.driver import HandDriver
from robot.exceptions import InvalidCommand
from robot.strategies.approach import ApproachOutcome, ApproachParams, approach
from robot.strategies.base import (
    PhaseLog,
    Strategy,
    apply_torques,
    check_positive,
    hold_position,
    normalised_torques_Nm,
    wait_settled,
)
from robot.strategies.finish import ReleaseCheck, check_tau_norm, table_down
from robot.strategies.palm_carry import PalmCarry, carry_to_palm
from robot.strategies.tips import (
    HeldObject,
    drive_tips,
    fingers_on_side,
    move_hand_to,
    move_tips,
    swing_round,
    tip_ad,
    tip_on_arc,
    tip_x_mm,
)

# ------------------------------------------------------------------------------- strategy
#: Lifting motions of group C_2 (:attr:`RegraspingGrasp.c2_lift`).
C2_LIFTS: tuple[str, ...] = ("palm_carry", "rolling")


@dataclass(frozen=True)
class RegraspParams:
    """Motion parameters of the regrasping-based grasp.

    Attributes:
        squeeze_mm: How far each pinching set-point lies inside its contact [mm]: the position
            servos then press with about ``kp * squeeze / lever`` (0.1-0.2 N m at joint 1), well
            above what friction needs to carry 40 g at mu 0.4.
        lift_mm: Hand rise while pinching [mm]; ``None`` = D_tip + 5 mm, enough for a fingertip to
            pass under the object.
        carry_depth_mm: Depth below the base joints to which the pinched tips carry the object
            [mm]: near the palm the fingers are flexed, so their distal links lie flat enough to
            pass under the object (hanging fingers would press on its top instead).
        hook_deg: Angle below the horizontal, seen from the object's centre, at which the hooking
            and inserted tips end [deg] (the contact normal then carries the weight).
        hook_distal_deg: Distal joint angle at the end of the hook / insertion [deg].
        swing_mm: Clearance of the released tip while it swings round the object [mm].
        speed_mm_per_s: Fingertip speed of every motion [mm/s].
        lift_speed_mm_per_s: Hand speed [mm/s].
        contact_torque_Nm: Torque change that signals a contact [N m].
        rolling_gain: C_2: torque factor of the right fingers during the rolling motion [-].
        rolling_s: C_2: duration of the rolling motion [s].
        hold_torque_Nm: Least settled joint torque of the single finger after the carry that
            says the tips still carry the object [N m] (:func:`pick_up_held`; unloaded, the
            gravity-compensated finger reads < 1e-4 N m, a 40 g object resting on the tips
            gives >= 0.01 N m).
    """

    squeeze_mm: float = 1.5
    lift_mm: float | None = None
    carry_depth_mm: float = 40.0
    hook_deg: float = 60.0
    hook_distal_deg: float = 80.0
    swing_mm: float = 2.0
    speed_mm_per_s: float = 30.0
    lift_speed_mm_per_s: float = 20.0
    contact_torque_Nm: float = 0.01
    rolling_gain: float = 1.0
    rolling_s: float = 0.5
    hold_torque_Nm: float = 0.003

    def __post_init__(self) -> None:
        for name in ("squeeze_mm", "carry_depth_mm", "swing_mm", "speed_mm_per_s",
                     "lift_speed_mm_per_s", "contact_torque_Nm", "rolling_gain", "rolling_s",
                     "hold_torque_Nm"):
            check_positive(name, getattr(self, name))
        if self.lift_mm is not None:
            check_positive("lift_mm", self.lift_mm)
        for name, lo, hi in (("hook_deg", 0.0, 90.0), ("hook_distal_deg", 0.0, 150.0)):
            v = getattr(self, name)
            if not (math.isfinite(v) and lo <= v <= hi):
                raise InvalidCommand(f"`{name}` must be in [{lo}, {hi}] deg, got {v!r}")


@dataclass(frozen=True)
class RegraspingGrasp(Strategy):
    """Regrasping-based grasp (C_1), or with rolling motion after detaching (C_2, ``rolling``).

    Attributes:
        approach: Approach-phase parameters.
        motion: Pick-up / hook / insertion parameters.
        rolling: Group C_2: a lifting motion (``c2_lift``) before the constant torque.
        c2_lift: C_2 lifting motion: ``"palm_carry"`` (bring the palm to the object, module
            docstring) or ``"rolling"`` (the Group-B2 rolling motion).
        carry: Parameters of the palm carry.
        tau_norm: Normalised torques of the constant-torque phase (default: the plan's
            ``torque_norm`` (20, 10, 10); (2, 1.5) cannot draw the object to the palm).
        mass_kg: Object mass used for the normalisation [kg].
        grasp_max_s: Longest time given to the torque phase to settle [s].
        release: The table-lowering check.
    """

    approach: ApproachParams
    motion: RegraspParams = RegraspParams()
    rolling: bool = False
    c2_lift: str = "palm_carry"
    carry: PalmCarry = PalmCarry()
    tau_norm: tuple[float, ...] = (20.0, 10.0, 10.0)
    mass_kg: float = 0.04
    grasp_max_s: float = 3.0
    release: ReleaseCheck = ReleaseCheck()

    name = "regrasping"

    def __post_init__(self) -> None:
        check_tau_norm(self.tau_norm)
        check_positive("mass_kg", self.mass_kg)
        check_positive("grasp_max_s", self.grasp_max_s)
        if self.c2_lift not in C2_LIFTS:
            raise InvalidCommand(f"`c2_lift` must be one of {C2_LIFTS}, got {self.c2_lift!r}")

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
        roll = self.rolling and self.c2_lift == "rolling"
        if self.rolling and not roll:
            log.notes["palm_carry"] = carry_to_palm(
                driver, self.carry, log, h_object_mm=self.approach.h_object_mm,
                table_z_mm=out.table_z_mm)
        finish_with_torque(
            driver, log, tau_norm=self.tau_norm, mass_kg=self.mass_kg,
            grasp_max_s=self.grasp_max_s, release=self.release,
            rolling=self.motion if roll else None,
        )


def regrasp(
    driver: HandDriver,
    out: ApproachOutcome,
    h_object_mm: float,
    motion: RegraspParams,
    log: PhaseLog,
    /,
) -> bool:
    """Phases ``pick_up`` .. ``insert`` after an approach; False when the pick-up failed.

    The single finger (side -1 on the thesis hand, in the object's mid-plane) pinches against the
    two side-by-side fingers together: they sit 20 mm either side of it along the object, so only
    the pair, pressing half as hard each, balances it without a couple about the vertical axis (a
    single offset finger twists the object out of the pinch). The pair is the thesis' hooking
    "right finger"; the single finger is the one released and swung.
    """
    hand = driver.hand
    left, right = fingers_on_side(driver, -1), fingers_on_side(driver, +1)
    single, pair = (left, right) if len(left) <= len(right) else (right, left)
    pinch = single + pair
    speed = motion.speed_mm_per_s
    lift = hand.d_tip_mm + 5.0 if motion.lift_mm is None else motion.lift_mm
    r_obj = 0.5 * h_object_mm
    with log.phase(driver, "pick_up"):
        x_c = float(np.mean([tip_x_mm(driver, single[0]), tip_x_mm(driver, pair[0])]))
        d_c = driver.hand_z_mm() - out.table_z_mm - r_obj
        start = {i: (tip_ad(driver, i)[0] - motion.squeeze_mm, tip_ad(driver, i)[1]) for i in pinch}
        move_tips(driver, start, speed_mm_per_s=speed)
        move_hand_to(driver, driver.hand_z_mm() + lift, speed_mm_per_s=motion.lift_speed_mm_per_s)
        rise = max(0.0, start[single[0]][1] - motion.carry_depth_mm)
        theta = {i: float(driver.joint_angles_rad()[i, 2]) for i in pinch}
        drive_tips(driver, lambda i, s: (start[i][0], start[i][1] - s * rise, theta[i]), pinch,
                   rise, speed_mm_per_s=speed)
        obj = HeldObject(x_c, d_c - rise, r_obj + hand.r_tip_mm - motion.squeeze_mm)
        held = pick_up_held(driver, single, pair, motion)
        log.notes["pick_up_held"] = held
    if not held:
        return False
    phi, th = math.radians(motion.hook_deg), math.radians(motion.hook_distal_deg)
    with log.phase(driver, "hook"):
        # the pair goes round under the object's near half; the single finger still presses
        swing_round(driver, pair, obj, phi, th, speed_mm_per_s=speed)
    with log.phase(driver, "release"):
        # the single finger lets go: its set-point goes to the contact + clearance, so the object
        # settles on the hooking pair and leans on the released tip
        phi_s = math.atan2(tip_ad(driver, single[0])[1] - obj.d_mm,
                           hand.fingers[single[0]].side * (tip_x_mm(driver, single[0]) - obj.x_mm))
        clear = motion.squeeze_mm + motion.swing_mm
        move_tips(driver, {single[0]: tip_on_arc(driver, single[0], obj, phi_s, extra_mm=clear)},
                  speed_mm_per_s=speed)
    with log.phase(driver, "swing"):
        swing_round(driver, single, obj, phi, th, speed_mm_per_s=speed,
                    extra_mm=motion.squeeze_mm + motion.swing_mm)
    with log.phase(driver, "insert"):
        a1, d1 = tip_on_arc(driver, single[0], obj, phi)
        hit = move_tips(driver, {single[0]: (a1, d1)}, speed_mm_per_s=speed,
                        contact_torque_Nm=motion.contact_torque_Nm)
        log.notes["inserted"] = int(sum(hit.values()))
    return True


def pick_up_held(
    driver: HandDriver, single: list[int], pair: list[int], motion: RegraspParams, /
) -> bool:
    """Whether the pinching tips still carry the object after the carry (sensors only).

    The fingers are gravity-compensated, so once the servos have settled an unloaded finger
    reads no joint torque (below 1e-4 N m in the simulation): any object the tips carry loads
    the single finger by at least ``hold_torque_Nm``. The load need not be a firm pinch: a
    polygon pinched below its widest section (a hexagon's corners lie at mid-height, above the
    tip centres) wedges up out of the squeeze until the tips reach their set-points and then
    rests on them, which loads the single finger with only m g / (2 tan 30 deg) ~ 0.34 N
    horizontally (0.011-0.013 N m), below the former 0.02 N m pinch threshold. The tips must
    also still lie apart by more than a tip diameter (they have not closed past each other).

    Args:
        driver: The hand, after the carry.
        single: The single pinching finger (one index).
        pair: The pinching pair.
        motion: Gives ``hold_torque_Nm``.
    """
    hand = driver.hand
    wait_settled(driver, tol_rad=1e-3, window_s=0.05, min_s=0.1, max_s=0.5)
    tau = driver.joint_torques_Nm()
    gap_tips = abs(tip_x_mm(driver, pair[0]) - tip_x_mm(driver, single[0]))
    load = float(np.nanmax(np.abs(tau[single[0]])))
    return bool(gap_tips > hand.d_tip_mm and load > motion.hold_torque_Nm)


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
    table_down(driver, log, release)
