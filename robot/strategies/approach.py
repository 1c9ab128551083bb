"""The approach phase (Sec. 2.3.4, Fig. 2.14(a)-(b)), used by every strategy except the direct
grasp.

1. ``open``: the fingers take an opened posture whose fingertips lie outside the object, the last
   joint at ``theta_last_deg`` (15 deg: the start of the SPCM ramp of Sec. 4.3).
2. ``descend``: the hand comes down until a fingertip touches the table, detected by the torque
   sensors (any joint torque departs from its value at the start of the descent by more than
   ``contact_torque_Nm``). The table height is then known from the encoders and the hand slider.
3. ``follow``: every fingertip moves inwards along the table surface (closed-form IK, last joint
   fixed) until a link touches the object, again detected by torque; each finger stops on its own.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from robot.driver import HandDriver, PositionCommand
from robot.exceptions import InvalidCommand
from robot.strategies.base import (
    PhaseLog,
    check_positive,
    hold_position,
    wait_settled,
    wait_until,
)
from robot.strategies.planar import ik_tip_fixed_distal, tip_position_ad


@dataclass(frozen=True)
class ApproachParams:
    """Parameters of the approach phase.

    Attributes:
        h_object_mm: Object height H_object as the robot estimates it [mm] (vision / palm sensor).
        theta_last_deg: Angle of the last joint during the approach [deg].
        clearance_mm: Fingertip clearance outside the object's half-width (taken as 0.65 H) [mm].
        palm_clearance_mm: Least gap between the palm and the object's top at table contact [mm].
        palm_height_mm: Height of the palm above the table at table contact [mm] (at least
            ``h_object_mm + palm_clearance_mm``): the fingers reach down nearly straight, so the
            object has to travel up the links to the palm (Fig. 2.14).
        open_rate_rad_per_s: Joint rate while opening [rad/s].
        descend_speed_mm_per_s: Hand speed while coming down [mm/s].
        follow_speed_mm_per_s: Fingertip speed along the table [mm/s].
        contact_torque_Nm: Torque change that signals a contact [N m].
        follow_warmup_s: While following, the torque reference is re-read for this long [s]
            (the fingertips' drag on the table is not a contact).
        max_descend_mm: Give up descending after this travel [mm].
    """

    h_object_mm: float
    theta_last_deg: float = 15.0
    clearance_mm: float = 6.0
    palm_clearance_mm: float = 8.0
    palm_height_mm: float = 75.0
    open_rate_rad_per_s: float = 4.0
    descend_speed_mm_per_s: float = 80.0
    follow_speed_mm_per_s: float = 25.0
    contact_torque_Nm: float = 0.01
    follow_warmup_s: float = 0.1
    max_descend_mm: float = 200.0

    def __post_init__(self) -> None:
        for name in (
            "h_object_mm",
            "open_rate_rad_per_s",
            "descend_speed_mm_per_s",
            "follow_speed_mm_per_s",
            "contact_torque_Nm",
            "max_descend_mm",
            "palm_height_mm",
        ):
            check_positive(name, getattr(self, name))
        for name in ("clearance_mm", "palm_clearance_mm", "follow_warmup_s"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v >= 0):
                raise InvalidCommand(f"`{name}` must be >= 0, got {v!r}")
        if not -30.0 <= self.theta_last_deg <= 120.0:
            raise InvalidCommand(
                f"`theta_last_deg` must be in [-30, 120], got {self.theta_last_deg}"
            )


@dataclass(frozen=True)
class ApproachOutcome:
    """What the approach found (from sensors only).

    Attributes:
        table_z_mm: Table height estimated from the encoders at the fingertip-table contact [mm].
        touched_table: A fingertip-table contact was detected.
        touched_object: Per finger: its links touched the object during ``follow``.
        palm_contact: The palm touched the object during the descent.
    """

    table_z_mm: float
    touched_table: bool
    touched_object: tuple[bool, ...]
    palm_contact: bool


def open_fingers(driver: HandDriver, params: ApproachParams, /) -> np.ndarray:
    """Command the opened posture (tips outside the object, ``palm_clearance`` above its top).

    Returns:
        (n_fingers, n_joints) commanded joint angles [rad].
    """
    hand = driver.hand
    depth = (
        max(params.h_object_mm + params.palm_clearance_mm, params.palm_height_mm) - hand.r_tip_mm
    )
    th3 = math.radians(params.theta_last_deg)
    targets = np.full(driver.joint_angles_rad().shape, np.nan)
    for i, f in enumerate(hand.fingers):
        a = 0.65 * params.h_object_mm + hand.r_tip_mm + params.clearance_mm - abs(f.base_x_mm)
        q1, q2 = ik_tip_fixed_distal(f, a, depth, theta_last_rad=th3)
        for j, q in enumerate((q1, q2, th3)):
            targets[i, j] = q
            driver.command(i, j, PositionCommand(q, rate_rad_per_s=params.open_rate_rad_per_s))
    return targets


def approach(driver: HandDriver, params: ApproachParams, log: PhaseLog, /) -> ApproachOutcome:
    """Run the approach phase (open, descend, follow) and return what it found."""
    hand = driver.hand
    n_f = hand.n_fingers
    with log.phase(driver, "open"):
        targets = open_fingers(driver, params)
        wait_until(
            driver,
            lambda: float(np.nanmax(np.abs(driver.joint_angles_rad() - targets))) < 0.01,
            timeout_s=3.0,
        )
        driver.wait(0.05)

    thr = params.contact_torque_Nm
    with log.phase(driver, "descend"):
        tau0 = driver.joint_torques_Nm()
        z_start = driver.hand_z_mm()
        z_goal = z_start - params.max_descend_mm
        driver.move_hand(z_goal, speed_mm_per_s=params.descend_speed_mm_per_s)

        def touched() -> bool:
            return (
                driver.palm_contact()
                or float(np.nanmax(np.abs(driver.joint_torques_Nm() - tau0))) > thr
            )

        hit = wait_until(
            driver, touched, timeout_s=params.max_descend_mm / params.descend_speed_mm_per_s + 0.5
        )
        driver.move_hand(driver.hand_z_mm(), speed_mm_per_s=params.descend_speed_mm_per_s)
        palm = driver.palm_contact()
        q = driver.joint_angles_rad()
        z_hand = driver.hand_z_mm()
        depths = [tip_position_ad(f, q[i, : f.n_joints])[1] for i, f in enumerate(hand.fingers)]
        table_est = z_hand - max(depths) - hand.r_tip_mm
        driver.wait(0.05)
    if not hit or palm:
        log.notes["approach"] = "palm contact" if palm else "no table contact"
        return ApproachOutcome(table_est, bool(hit and not palm), (False,) * n_f, palm)

    touched_obj = [False] * n_f
    with log.phase(driver, "follow"):
        th3 = math.radians(params.theta_last_deg)
        z_hand = driver.hand_z_mm()
        depth = z_hand - (table_est + hand.r_tip_mm)
        q = driver.joint_angles_rad()
        a_now = [tip_position_ad(f, q[i, : f.n_joints])[0] for i, f in enumerate(hand.fingers)]
        a_min = [-abs(f.base_x_mm) for f in hand.fingers]
        active = [True] * n_f
        wait_settled(driver, tol_rad=1e-3, window_s=0.05, min_s=0.05, max_s=0.5)
        tau0 = driver.joint_torques_Nm()
        step = params.follow_speed_mm_per_s * driver.control_period_s
        # The drag of the fingertips on the table changes the torques once they move: the
        # reference is re-read while the fingers get going (``follow_warmup_s``), so only a
        # contact (a torque change on top of the steady drag) stops a finger.
        t_warm = driver.time_s() + params.follow_warmup_s
        t_max = max(a - b for a, b in zip(a_now, a_min, strict=True)) / params.follow_speed_mm_per_s
        t_end = driver.time_s() + t_max + 1.0
        while any(active) and driver.time_s() < t_end:
            tau = driver.joint_torques_Nm()
            warming = driver.time_s() < t_warm
            if warming:
                tau0 = tau
            for i, f in enumerate(hand.fingers):
                if not active[i]:
                    continue
                if not warming and float(np.nanmax(np.abs(tau[i] - tau0[i]))) > thr:
                    active[i] = False
                    touched_obj[i] = True
                    hold_position(driver, i)
                    continue
                a_now[i] -= step
                if a_now[i] <= a_min[i]:
                    active[i] = False
                    continue
                try:
                    q1, q2 = ik_tip_fixed_distal(f, a_now[i], depth, theta_last_rad=th3)
                except InvalidCommand:
                    active[i] = False
                    continue
                driver.command(i, 0, PositionCommand(q1))
                driver.command(i, 1, PositionCommand(q2))
            driver.wait(driver.control_period_s)
    return ApproachOutcome(table_est, True, tuple(touched_obj), driver.palm_contact())
