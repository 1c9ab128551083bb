"""Fingertip motions of the initial adjustment motion (:mod:`robot.strategies.initial_adjustment`):
the finger roles, the ``rotate`` push about the stop contact, and the move of the push point to the
top of a face that leans in. Encoders and joint torques only.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from robot.driver import HandDriver, LockCommand, PositionCommand
from robot.exceptions import InvalidCommand
from robot.strategies.adjust_geometry import tilt_for_advance_deg
from robot.strategies.base import PhaseLog
from robot.strategies.planar import ik_tip_fixed_distal
from robot.strategies.tips import fingers_on_side, move_tips, tip_ad, tip_x_mm

if TYPE_CHECKING:
    from robot.strategies.initial_adjustment import AdjustmentMotion


def lock_finger(driver: HandDriver, finger: int, /) -> None:
    """Lock every joint of ``finger`` at its current angle (stiffer than position control)."""
    for j in range(driver.hand.fingers[finger].n_joints):
        driver.command(finger, j, LockCommand())


def mean_tip_x_mm(driver: HandDriver, fingers: list[int], /) -> float:
    return float(np.mean([tip_x_mm(driver, i) for i in fingers]))


def push_rotate(
    driver: HandDriver,
    pusher: int,
    stops: list[int],
    pivot_ad: tuple[float, float],
    width_mm: float,
    target_deg: float,
    motion: AdjustmentMotion,
    log: PhaseLog,
    /,
) -> tuple[float, bool, float]:
    """The ``rotate`` push, until the estimated tilt reaches ``target_deg`` or the push is blocked.

    ``arc``: the fingertip moves on the circle about ``pivot_ad`` (the stop contact) that a point
    fixed to the turning object follows, so the contact does not slide up the face (with rubber,
    friction against that sliding stops the rotation); the tilt is the angle the fingertip has
    turned about the pivot. ``horizontal``: a level push, tilt from :func:`tilt_for_advance_deg`.
    Both use the encoders only and correct for the stops' outward travel (the pivot moves with
    them). Returns (estimated tilt [deg], blocked, the stops' outward travel [mm]).
    """
    f = driver.hand.fingers[pusher]
    th_last = float(driver.joint_angles_rad()[pusher, f.n_joints - 1])
    x_stop0 = mean_tip_x_mm(driver, stops)
    a_c, d_c = tip_ad(driver, pusher)
    a_p, d_p = pivot_ad
    px, pz = a_c - a_p, d_p - d_c  # tip relative to the pivot: towards the near side, up [mm]
    radius, ang0 = math.hypot(px, pz), math.atan2(pz, px)
    arc = motion.push_path == "arc"
    step = motion.push_speed_mm_per_s * driver.control_period_s / (max(radius, 1.0) if arc else 1)
    limit = math.radians(motion.max_tilt_deg + 10.0) if arc else 1.5 * width_mm

    def path(c: float) -> tuple[float, float]:
        if arc:
            return a_p + radius * math.cos(ang0 + c), d_p - radius * math.sin(ang0 + c)
        return a_c - c, d_c

    cmd, tilt, stop_yield = 0.0, 0.0, 0.0
    while tilt < target_deg and cmd < limit:
        lag = math.dist(tip_ad(driver, pusher), path(cmd))
        tau = driver.joint_torques_Nm()[pusher]
        if float(np.nanmax(np.abs(tau))) > motion.max_push_torque_Nm or lag > 3.0:
            log.notes["adjust_blocked"] = "torque" if lag <= 3.0 else "lag"
            return tilt, True, stop_yield
        cmd += step
        try:
            q1, q2 = ik_tip_fixed_distal(f, *path(cmd), theta_last_rad=th_last)
        except InvalidCommand:
            log.notes["adjust_blocked"] = "reach"
            return tilt, True, stop_yield
        driver.command(pusher, 0, PositionCommand(q1))
        driver.command(pusher, 1, PositionCommand(q2))
        driver.wait(driver.control_period_s)
        stop_yield = max(f.side * (x_stop0 - mean_tip_x_mm(driver, stops)), 0.0)
        a_now, d_now = tip_ad(driver, pusher)
        if arc:  # the pivot moved out with the stops (towards smaller a of the pusher)
            ang = math.atan2(d_p - d_now, a_now - (a_p - stop_yield))
            tilt = max(math.degrees(ang - math.atan2(pz, px + stop_yield)), 0.0)
        else:
            tilt = tilt_for_advance_deg(width_mm, max(pz, 1.0), a_c - a_now - stop_yield)
    return tilt, False, stop_yield


def push_at_top_if_narrowing(
    driver: HandDriver,
    pusher: int,
    a_table: float,
    a_out: float,
    a_far: float,
    d_table: float,
    h_object_mm: float,
    motion: AdjustmentMotion,
    log: PhaseLog,
    /,
) -> bool:
    """After the p_top search touched the near face: if the face leans inwards (the section
    narrows towards its top, W_f > W_t of Sec. 2.3.6: the contact lies further in than the tip's
    contact at the table), move the push point up to the top.

    On a face leaning in by more than ``top_push_lean_deg`` a push below the face's middle presses
    the object into the table (the contact normal points down past the far bottom edge) and the
    arc push only slides the tip up the face (a 16 mm triangle turned 4 deg for an estimated
    40 deg). With the tip centre at the object's height the contact is just below the top, above
    the face's middle, where the normal force turns the object about the far edge.

    Returns:
        True when the pusher ends on a contact (at the top, or back at the first contact).
    """
    a_hit, d_hit = tip_ad(driver, pusher)
    rise = d_table - d_hit
    lean_mm = a_table - a_hit
    lean_deg = math.degrees(math.atan2(lean_mm, max(rise, 1e-6)))
    log.notes["adjust_face_lean_deg"] = round(lean_deg, 1)
    r = driver.hand.r_tip_mm
    d_top = d_table - (h_object_mm - r)
    if motion.top_push_lean_deg is None or lean_deg < motion.top_push_lean_deg or d_top >= d_hit:
        return True
    speed, thr = motion.speed_mm_per_s, motion.contact_torque_Nm
    move_tips(driver, {pusher: (a_out, d_hit)}, speed_mm_per_s=speed)
    move_tips(driver, {pusher: (a_out, d_top)}, speed_mm_per_s=speed)
    if move_tips(driver, {pusher: (a_far, d_top)}, speed_mm_per_s=speed,
                 contact_torque_Nm=thr)[pusher]:
        log.notes["adjust_push_at_top"] = True
        return True
    # nothing at the top (the height estimate was too high): back to the face contact
    log.notes["adjust_push_at_top"] = False
    move_tips(driver, {pusher: (a_out, d_top)}, speed_mm_per_s=speed)
    move_tips(driver, {pusher: (a_out, d_hit)}, speed_mm_per_s=speed)
    return move_tips(driver, {pusher: (a_far, d_hit)}, speed_mm_per_s=speed,
                     contact_torque_Nm=thr)[pusher]


def adjustment_roles(driver: HandDriver) -> tuple[int, int, list[int]]:
    right, left = fingers_on_side(driver, +1), fingers_on_side(driver, -1)
    if len(right) >= 2:
        return right[0], right[1], left
    if len(left) >= 2:
        return left[0], left[1], right
    raise InvalidCommand("the initial adjustment motion needs two fingers on one side of the palm")
