"""Initial adjustment motion (rotating motion, Sec. 2.3.5, Fig. 2.20, Fig. 2.23; Fig. 5.3) and the
strategies that start with it (sliding / DAM / direct / regrasping "with rotating motion").

After the approach every fingertip touches the object at the table. On the side with two fingers
(the right side of the thesis hand) one finger is the *pusher*, the other the *inserter*; the
opposite finger(s) hold still at the object's bottom as the pivot stop.

1. ``find_p_top``: the pusher's tip backs off, rises to just below the object's top (height
   ``H - r_tip - top_margin_mm``) and moves in horizontally until its torque signals a contact:
   that is p_top (a point high on the side face, where a horizontal push has the longest lever
   about the far bottom edge). If the tip travels over the object's expected width without a
   contact (the section narrows towards its top, e.g. a triangle), p_top is not found and the tip
   instead comes down from above onto the top of the object, p'_top (Fig. 2.23(c)). If the
   contact lies further in than the tip's contact at the table (the near face leans inwards, the
   section narrows towards its top: W_f > W_t of Sec. 2.3.6, a triangle), the tip moves up and
   searches again with its centre at the object's height: pushed below its middle, a face leaning
   30 deg only lets the tip slide up it, pushed near the top it turns the object.
2. ``rotate``: the stop finger(s) are locked (under position control they yielded and the object
   slid instead of turning) and the inserter backs off (it would block the rising near edge).
   The pusher's tip then moves on the arc about the stop contact that the object's point follows
   (``push_path``; a level push slid up the face and jammed on rubber); the tilt is the angle
   the tip has turned about that pivot, less the stops' measured outward travel (encoders only).
   The push stops at ``target_tilt_deg`` (the tilt that opens a gap of ``gap_factor * D_tip``
   under the near edge), or fails when a pusher torque exceeds ``max_push_torque_Nm`` (the object
   does not rotate: the robot gives up, Sec. 2.3.7).
3. ``insert``: the inserter slides along the table into the gap (Fig. 2.20(d)), pushing into the
   wedge under the raised edge up to ``insert_torque_Nm``, so the object rests tilted on it, but no
   deeper than where that wedge would tilt the object beyond ``insert_max_tilt_deg``
   (:func:`robot.strategies.adjust_geometry.wedge_distance_mm`); then the pusher leaves the top and
   goes down to the table too, and when the inserter got under the raised edge the pusher follows
   it there (both fingers of that side then carry the object, instead of one under it and one
   beside it).
4. the chosen grasp continues from there (:data:`CONTINUATIONS`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from robot.driver import HandDriver
from robot.exceptions import InvalidCommand
from robot.strategies.adjust_geometry import wedge_distance_mm
from robot.strategies.adjust_push import (
    adjustment_roles,
    lock_finger,
    push_at_top_if_narrowing,
    push_rotate,
)
from robot.strategies.approach import ApproachOutcome, ApproachParams, approach
from robot.strategies.base import PhaseLog, Strategy, check_positive, hold_position
from robot.strategies.dither import SpcmRamp, dam_after_contact
from robot.strategies.finish import ReleaseCheck, check_tau_norm
from robot.strategies.palm_carry import PalmCarry
from robot.strategies.regrasping import finish_with_torque
from robot.strategies.tips import (
    a_of_x,
    insert_along_table,
    move_hand_to,
    move_tips,
    table_depth_mm,
    tip_ad,
    tip_x_mm,
)
from transfer.ggs import DitherParams

CONTINUATIONS: tuple[str, ...] = ("sliding", "dam", "direct", "regrasping")
"""What may follow the adjustment (the flow names ``<x>_rotating`` and GGS ``dam_rotating``)."""
PUSH_PATHS: tuple[str, ...] = ("arc", "horizontal")


@dataclass(frozen=True)
class AdjustmentMotion:
    """Parameters of the initial adjustment motion.

    Attributes:
        gap_factor: Gap to open under the near edge, in fingertip diameters [-] (plan: 1.2).
        target_tilt_deg: Tilt to reach [deg]; ``None`` = from the measured width and the gap.
        max_tilt_deg: Never push beyond this tilt [deg] (the object would topple).
        top_margin_mm: p_top search height below the top (tip surface to top) [mm].
        back_off_mm: How far the pusher backs off before rising [mm].
        speed_mm_per_s: Fingertip speed while moving freely [mm/s].
        push_speed_mm_per_s: Fingertip speed while pushing [mm/s].
        contact_torque_Nm: Torque change that signals a contact [N m].
        max_push_torque_Nm: The object does not rotate when a pusher joint needs this torque [N m].
        insert_torque_Nm: Torque change that stops the inserter in the gap [N m] (it may push into
            the wedge under the raised edge, which lifts the edge further).
        push_path: ``arc`` (the fingertip turns about the far bottom edge with the object) or
            ``horizontal`` (a level push, Fig. 2.20(b)).
        top_push_lean_deg: When the near face leans inwards by more than this (measured from the
            p_top contact against the contact at the table) the push moves up to the top of the
            object [deg] (``None``: never).
        insert_max_tilt_deg: The inserter goes no deeper than where, under the bottom face, it
            would wedge the object up to this tilt [deg] (:func:`wedge_distance_mm`; a square
            topples at 45 deg, an equilateral triangle at 60 deg). ``None``: no limit.
    """

    gap_factor: float = 1.2
    target_tilt_deg: float | None = None
    max_tilt_deg: float = 40.0
    top_margin_mm: float = 2.0
    back_off_mm: float = 6.0
    speed_mm_per_s: float = 30.0
    push_speed_mm_per_s: float = 10.0
    contact_torque_Nm: float = 0.01
    max_push_torque_Nm: float = 0.4
    push_path: str = "arc"
    insert_torque_Nm: float = 0.03
    top_push_lean_deg: float | None = 15.0
    insert_max_tilt_deg: float | None = 45.0

    def __post_init__(self) -> None:
        for name in ("gap_factor", "max_tilt_deg", "back_off_mm", "speed_mm_per_s",
                     "push_speed_mm_per_s", "contact_torque_Nm", "max_push_torque_Nm",
                     "insert_torque_Nm"):
            check_positive(name, getattr(self, name))
        t = self.target_tilt_deg
        if t is not None and not (math.isfinite(t) and 0 < t < self.max_tilt_deg):
            raise InvalidCommand(
                f"`target_tilt_deg` must be in (0, max_tilt_deg={self.max_tilt_deg}), got {t!r}"
            )
        if self.push_path not in PUSH_PATHS:
            raise InvalidCommand(
                f"`push_path` must be one of {', '.join(PUSH_PATHS)}, got {self.push_path!r}"
            )
        for name in ("top_push_lean_deg", "insert_max_tilt_deg"):
            v = getattr(self, name)
            if v is not None and not (math.isfinite(v) and 0 < v < 90):
                raise InvalidCommand(f"`{name}` must be in (0, 90) deg, got {v!r}")
        if not (math.isfinite(self.top_margin_mm) and self.top_margin_mm >= 0):
            raise InvalidCommand(f"`top_margin_mm` must be >= 0, got {self.top_margin_mm!r}")


@dataclass(frozen=True)
class AdjustmentOutcome:
    """What the adjustment did (from sensors).

    Attributes:
        p_top_found: The side push point was found (else p'_top, the top, was used).
        contact: The pusher touched the object at all.
        rotated: The push reached the target tilt without exceeding the torque limit.
        tilt_deg: Estimated tilt at the end of the push [deg].
        width_mm: Object width measured between the fingertips at the table [mm].
        inserted: The inserter stopped on a contact (or at the wedge limit) inside the gap.
    """

    p_top_found: bool
    contact: bool
    rotated: bool
    tilt_deg: float
    width_mm: float
    inserted: bool


def initial_adjustment(
    driver: HandDriver,
    out: ApproachOutcome,
    h_object_mm: float,
    motion: AdjustmentMotion,
    log: PhaseLog,
    /,
) -> AdjustmentOutcome:
    """Phases ``find_p_top``, ``rotate``, ``insert`` after an approach (module docstring)."""
    hand = driver.hand
    pusher, inserter, stops = adjustment_roles(driver)
    side = hand.fingers[pusher].side
    r = hand.r_tip_mm
    thr = motion.contact_torque_Nm
    x_near = tip_x_mm(driver, pusher) - side * r  # near face at the table (pusher side)
    x_far = np.mean([tip_x_mm(driver, i) for i in stops]) + side * r
    width = float(abs(x_near - x_far))
    z_table = out.table_z_mm
    for i in stops:
        hold_position(driver, i)
    hold_position(driver, inserter)
    with log.phase(driver, "find_p_top"):
        d_table = table_depth_mm(driver, z_table)
        z_push = max(h_object_mm - r - motion.top_margin_mm, r + 1.0)
        d_push = d_table - (z_push - r)
        a0 = tip_ad(driver, pusher)[0]
        a_out = a0 + motion.back_off_mm
        move_tips(driver, {pusher: (a_out, tip_ad(driver, pusher)[1])},
                  speed_mm_per_s=motion.speed_mm_per_s)
        move_tips(driver, {pusher: (a_out, d_push)}, speed_mm_per_s=motion.speed_mm_per_s)
        a_far = a_of_x(driver, pusher, x_far)
        hit = move_tips(driver, {pusher: (a_far, d_push)},
                        speed_mm_per_s=motion.speed_mm_per_s, contact_torque_Nm=thr)[pusher]
        p_top = bool(hit)
        if p_top:
            hit = push_at_top_if_narrowing(driver, pusher, a0, a_out, a_far, d_table,
                                            h_object_mm, motion, log)
        if not p_top:  # p'_top: come down on the top of the object, near the pusher's side
            a_top = a_of_x(driver, pusher, x_near - side * (0.25 * width))
            d_above = d_table - (h_object_mm + r + 4.0 - r)
            move_tips(driver, {pusher: (a_out, d_above)}, speed_mm_per_s=motion.speed_mm_per_s)
            move_tips(driver, {pusher: (a_top, d_above)}, speed_mm_per_s=motion.speed_mm_per_s)
            hit = move_tips(driver, {pusher: (a_top, d_table)},
                            speed_mm_per_s=motion.speed_mm_per_s, contact_torque_Nm=thr)[pusher]
        log.notes["p_top_found"] = p_top
    if not hit:
        log.notes["adjustment"] = "no contact with the object"
        return AdjustmentOutcome(p_top, False, False, 0.0, width, False)

    gap = motion.gap_factor * hand.d_tip_mm
    target = motion.target_tilt_deg
    if target is None:
        target = math.degrees(math.asin(min(gap / max(width, gap + 1e-6), 1.0)))
    target = min(target, motion.max_tilt_deg)
    with log.phase(driver, "rotate"):
        for i in stops:  # the stop must not yield: the object pivots instead of sliding
            lock_finger(driver, i)
        # the inserter backs off along the table, or the near edge could not rise
        a_i, d_i = tip_ad(driver, inserter)
        move_tips(driver, {inserter: (a_i + motion.back_off_mm, d_i)},
                  speed_mm_per_s=motion.speed_mm_per_s)
        # the object turns about its contact with the locked stop fingertip (the normals of the
        # table and stop contacts meet there; the far bottom edge slides a little towards us)
        pivot = (a_of_x(driver, pusher, x_far), d_table)
        tilt, blocked, stop_yield = push_rotate(driver, pusher, stops, pivot, width, target,
                                                motion, log)
        hold_position(driver, pusher)
        log.notes["adjust_stop_yield_mm"] = round(stop_yield, 2)
        rotated = bool(tilt >= target and not blocked)
        log.notes["adjust_tilt_deg"] = round(tilt, 2)
        log.notes["adjust_rotated"] = rotated
    if not rotated:
        for i in stops:
            hold_position(driver, i)
        return AdjustmentOutcome(p_top, True, False, tilt, width, False)
    with log.phase(driver, "insert"):
        x_limit = x_near - side * gap
        stop = None
        if motion.insert_max_tilt_deg is not None:
            # a 16 mm triangle wedged on to 62 deg toppled over its far edge. The limit applies
            # where the tip can be under the bottom face (inside the near face); an object
            # narrower than that distance is pushed up to the torque stop. It is a stop
            # condition on the same path (the motion is unchanged until the tip gets there).
            x_wedge = x_far + side * wedge_distance_mm(r, motion.insert_max_tilt_deg)
            if side * (x_wedge - x_limit) > 0 and side * (x_near - x_wedge) > 0:
                log.notes["adjust_insert_limit"] = "wedge"

                def stop() -> bool:
                    return side * (tip_x_mm(driver, inserter) - x_wedge) <= 0

        d_table = table_depth_mm(driver, z_table)  # as insert_along_table, with the stop
        move_tips(driver, {inserter: (tip_ad(driver, inserter)[0], d_table)},
                  speed_mm_per_s=motion.speed_mm_per_s)
        ins = move_tips(driver, {inserter: (a_of_x(driver, inserter, x_limit), d_table)},
                        speed_mm_per_s=motion.speed_mm_per_s,
                        contact_torque_Nm=motion.insert_torque_Nm, stop=stop)
        if stop is not None:
            x_limit = x_wedge
        inserted = bool(ins[inserter])
        # the pusher leaves the face and goes down to the table beside the inserter. It first
        # moves out to where it rose in find_p_top (``back_off_mm`` outside the near face at the
        # table): the tilt moved the near edge inwards, so the way down there is clear. Coming
        # down just off the contact point, it landed on the raised near edge of a triangle and
        # pushed the object flat again.
        a, d = tip_ad(driver, pusher)
        move_tips(driver, {pusher: (max(a + motion.back_off_mm, a_out), d)},
                  speed_mm_per_s=motion.speed_mm_per_s)
        # How far the inserter got past the point where a tip at the table touched the near face
        # before the tilt. More than a tip radius: it is under the raised edge, and the pusher
        # follows it there, slowly (at 30 mm/s it knocked a 32 mm box off the table) and up to
        # the same torque (the 0.01 N m contact threshold stops it at once on the table's
        # friction). Otherwise the pusher only comes down. With the pusher left outside, a 24 mm
        # rubber triangle propped on the inserter alone was turned over by the closure.
        depth = side * (x_near + side * r - tip_x_mm(driver, inserter))
        follow = depth > r
        insert_along_table(
            driver, [pusher], z_table, x_limit,
            speed_mm_per_s=motion.push_speed_mm_per_s if follow else motion.speed_mm_per_s,
            contact_torque_Nm=motion.insert_torque_Nm if follow else thr)
        log.notes["adjust_insert_depth_mm"] = round(depth, 1)
        log.notes["adjust_pusher_follows"] = follow
        for i in stops:
            hold_position(driver, i)
    return AdjustmentOutcome(p_top, True, True, tilt, width, inserted)


@dataclass(frozen=True)
class InitialAdjustmentGrasp(Strategy):
    """Approach, initial adjustment motion, then the ``then`` grasp from the adjusted posture.

    Attributes:
        approach: Approach-phase parameters (``h_object_mm`` is the robot's estimate).
        then: ``sliding`` (constant torque), ``dam`` (SPCM then torque), ``direct`` (constant
            torque, then the hand lifts) or ``regrasping`` (the stop finger(s) swing out and are
            inserted along the table too, then torque).
        motion: Adjustment parameters.
        ramp: SPCM parameters (``dam``).
        dither: Jam recovery of the SPCM ramp (``dam``; ``None`` = none).
        tau_norm: Normalised torques of the constant-torque phase.
        mass_kg: Object mass used for the normalisation [kg].
        grasp_max_s: Longest time given to the torque phase to settle [s].
        lift_mm: ``direct``: how far the hand rises with the object [mm].
        release: The table-lowering check.
        carry: ``dam``: bring the palm to the lifted object before the torque phase
            (:class:`~robot.strategies.palm_carry.PalmCarry`; ``None``: no).
    """

    approach: ApproachParams
    then: str = "sliding"
    motion: AdjustmentMotion = AdjustmentMotion()
    ramp: SpcmRamp = SpcmRamp()
    dither: DitherParams | None = DitherParams()
    tau_norm: tuple[float, ...] = (2.0, 1.5)
    mass_kg: float = 0.04
    grasp_max_s: float = 3.0
    lift_mm: float = 30.0
    release: ReleaseCheck = ReleaseCheck()
    carry: PalmCarry | None = None

    name = "initial_adjustment"

    def __post_init__(self) -> None:
        if self.then not in CONTINUATIONS:
            raise InvalidCommand(
                f"unknown continuation {self.then!r}; valid: {', '.join(CONTINUATIONS)}"
            )
        check_tau_norm(self.tau_norm)
        for name in ("mass_kg", "grasp_max_s", "lift_mm"):
            check_positive(name, getattr(self, name))

    @property
    def label(self) -> str:
        """Strategy name in the flow diagram / GGS (``sliding_rotating``, ``dam_rotating``...)."""
        return f"{self.then}_rotating"

    def run(self, driver: HandDriver, log: PhaseLog, /) -> None:
        out = approach(driver, self.approach, log)
        if not out.touched_table:
            return
        adj = initial_adjustment(driver, out, self.approach.h_object_mm, self.motion, log)
        if not adj.rotated:
            log.notes["gave_up"] = "the object did not rotate"
            return
        kw = dict(tau_norm=self.tau_norm, mass_kg=self.mass_kg, grasp_max_s=self.grasp_max_s,
                  release=self.release)
        if self.then == "dam":
            dam_after_contact(driver, log, self.ramp, self.dither, carry=self.carry,
                              h_object_mm=self.approach.h_object_mm, table_z_mm=out.table_z_mm,
                              retry_approach=self.approach,
                              **kw)  # type: ignore[arg-type]
            return
        if self.then == "regrasping":
            _, _, stops = adjustment_roles(driver)
            with log.phase(driver, "swing"):
                for i in stops:
                    a, d = tip_ad(driver, i)
                    move_tips(driver, {i: (a + self.motion.back_off_mm, d)},
                              speed_mm_per_s=self.motion.speed_mm_per_s)
            with log.phase(driver, "insert_rest"):
                x_c = float(np.mean([tip_x_mm(driver, i) for i in range(driver.hand.n_fingers)]))
                insert_along_table(driver, stops, out.table_z_mm, x_c,
                                   speed_mm_per_s=self.motion.speed_mm_per_s,
                                   contact_torque_Nm=self.motion.contact_torque_Nm)
        if self.then != "direct":
            finish_with_torque(driver, log, **kw)  # type: ignore[arg-type]
            return
        from robot.strategies.base import (
            apply_torques,
            lower_table,
            normalised_torques_Nm,
            wait_settled,
        )

        with log.phase(driver, "grasp"):
            apply_torques(driver, normalised_torques_Nm(driver, self.tau_norm, self.mass_kg))
            log.notes["grasp_settled"] = wait_settled(driver, max_s=self.grasp_max_s)
        with log.phase(driver, "lift"):
            move_hand_to(driver, driver.hand_z_mm() + self.lift_mm, speed_mm_per_s=40.0)
            driver.wait(0.2)
        with log.phase(driver, "table_down"):
            r = self.release
            lower_table(driver, drop_mm=r.drop_mm, speed_mm_per_s=r.speed_mm_per_s,
                        hold_s=r.hold_s)
