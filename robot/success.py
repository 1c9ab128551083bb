"""Success judgement of a simulated run (ground truth allowed here, as the thesis' vision would).

A run succeeds when, at the end (after the table slider has been lowered):

* the object is held: it touches the hand and not the table (``gt_*`` contact sensors), and
* the enveloping-grasp condition holds (:func:`envelope_verdict`): eq. 2.1-2.3
  (:func:`transfer.success.success_indices`, with p_B and the encoder angles) with the per-shape
  and per-size thresholds of :func:`transfer.success.default_thresholds` (Sec. 2.3.1: a cylinder
  touching all links and the palm gives I_a = 0, polygons and objects too small to wrap without
  the palm need larger thresholds), and every finger reaching
  below p_B (the check :func:`transfer.success.can_envelop` makes: a hand resting on top of an
  object satisfies eq. 2.1 but holds nothing), and every finger touching the object with at least
  two of its links. The last check rejects scoop / hook holds, where one finger presses on the
  object with its distal link only while its links 1 and 2 stand 8-10 mm off (I_a about 0.5):
  eq. 2.1 alone cannot separate them from a firm constant-torque envelope whose middle links stand
  off (I_a 0.4 for a 32 mm cylinder, 0.7 for a 16 mm one), so no I_ae can.

Outcome classes of the final state:

* ``enveloped``: held and eq. 2.1 satisfied (success);
* ``fingertip``: held, but not enveloped (e.g. pinched between the fingertips);
* ``dropped``: the object was off the table at some time but is not held at the end;
* ``on_table``: the object never left the table.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import mujoco
import numpy as np

from robot.exceptions import InvalidCommand
from robot.mujoco_hand import MujocoHand
from transfer.column import Column
from transfer.envelope import required_contact_links
from transfer.exceptions import TransferError
from transfer.geometry import segment_section_distance
from transfer.hand import Hand
from transfer.success import (
    HandPosture,
    ObjectPose,
    default_thresholds,
    finger_points,
    success_indices,
)

OUTCOMES: tuple[str, ...] = ("enveloped", "fingertip", "dropped", "on_table")


class ContactTrace:
    """Observer recording, once per control period, whether the object touches the table and the
    hand (ground-truth contact sensors). Install with ``driver.add_observer(trace)``."""

    def __init__(self, driver: MujocoHand, /) -> None:
        m = driver.model

        def adr(name: str) -> int:
            return int(m.sensor_adr[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SENSOR, name)])

        self._a_table, self._a_hand = adr("gt_object_table"), adr("gt_object_hand")
        self.time_s: list[float] = []
        self.on_table: list[bool] = []
        self.on_hand: list[bool] = []

    def __call__(self, driver: MujocoHand) -> None:
        sd = driver.data.sensordata
        self.time_s.append(float(driver.data.time))
        self.on_table.append(bool(sd[self._a_table] > 0))
        self.on_hand.append(bool(sd[self._a_hand] > 0))

    @property
    def ever_off_table(self) -> bool:
        """The object lost contact with the table for at least 3 consecutive periods."""
        return self.first_off_table_s is not None

    def off_table_between(self, t_start_s: float, t_end_s: float, /, *, periods: int = 3) -> bool:
        """The object was off the table for ``periods`` consecutive samples with times in
        ``[t_start_s, t_end_s]`` [s]."""
        run = 0
        for t, on in zip(self.time_s, self.on_table, strict=True):
            if t < t_start_s - 1e-9 or t > t_end_s + 1e-9:
                run = 0
                continue
            run = 0 if on else run + 1
            if run >= periods:
                return True
        return False

    @property
    def first_off_table_s(self) -> float | None:
        """Time [s] at which the object first left the table for at least 3 consecutive periods
        (the start of that run); ``None`` if it never did."""
        run = 0
        for k, on in enumerate(self.on_table):
            run = 0 if on else run + 1
            if run >= 3:
                return self.time_s[k - 2]
        return None


@dataclass(frozen=True)
class EnvelopeVerdict:
    """The enveloping-grasp condition of one state (see :func:`envelope_verdict`).

    Attributes:
        enveloped: Eq. 2.1 with the shape's thresholds and every fingertip below p_B.
        I_a, I_b, L_gap_mm: Eq. 2.2, 2.3 and the fingertip gap [mm].
        reason: Why the condition fails ('' when it holds).
        details: :func:`transfer.success.success_indices` details plus ``fingers_below_pB``.
    """

    enveloped: bool
    I_a: float
    I_b: float
    L_gap_mm: float
    reason: str
    details: dict[str, Any] = field(default_factory=dict)


def link_gaps_mm(
    posture: HandPosture, pose: ObjectPose, column: Column, hand: Hand, /
) -> list[list[float]]:
    """Surface gap between every link (capsule of diameter D_tip) and the object's section, per
    finger [mm] (0 where they overlap)."""
    gaps = []
    for q in finger_points(hand, posture):
        d = segment_section_distance(q[:-1], q[1:], column.section, pose) - hand.r_tip_mm
        gaps.append([max(float(v), 0.0) for v in d])
    return gaps


def envelope_verdict(
    posture: HandPosture,
    pose: ObjectPose,
    column: Column,
    hand: Hand,
    /,
    *,
    thresholds: tuple[float, float] | None = None,
    min_links_in_contact: int | None = None,
    contact_tol_mm: float = 1.5,
) -> EnvelopeVerdict:
    """Whether the hand in ``posture`` envelops the object at ``pose`` (pure geometry).

    Eq. 2.1 with the shape's thresholds, and the object enclosed by the links: every finger
    reaches below p_B and touches the object (surface gap <= ``contact_tol_mm``) with at least
    ``min_links_in_contact`` of its links (all of them for a finger with fewer links).

    Args:
        posture: Encoder angles [rad] and palm height [mm] (world frame).
        pose: p_B (x, z) [mm] in the same frame, rotation [deg].
        column: The object (its shape selects the thresholds).
        hand: The hand.
        thresholds: (I_ae, I_be); default :func:`transfer.success.default_thresholds` of the
            column's shape and height (small objects: the palm keeps the distal links off them).
        min_links_in_contact: Links of every finger that must touch the object [-]; default
            :func:`transfer.envelope.required_contact_links` of the column's shape, height and
            the object's rotation (two, fewer only where even the reachable ideal envelope
            touches with fewer).
        contact_tol_mm: Largest link-object surface gap counted as contact [mm] (soft contacts,
            encoder resolution).
    """
    if min_links_in_contact is None:
        min_links_in_contact = required_contact_links(column.shape, column.h_object_mm,
                                                      theta_deg=pose.theta_deg)
    if not (isinstance(min_links_in_contact, int) and min_links_in_contact >= 0):
        raise InvalidCommand(
            f"`min_links_in_contact` must be an integer >= 0, got {min_links_in_contact!r}"
        )
    if not (math.isfinite(contact_tol_mm) and contact_tol_mm >= 0):
        raise InvalidCommand(f"`contact_tol_mm` must be >= 0 [mm], got {contact_tol_mm!r}")
    i_ae, i_be = (
        default_thresholds(column.shape, column.h_object_mm) if thresholds is None else thresholds
    )
    si = success_indices(posture, pose, column, hand, i_ae=i_ae, i_be=i_be)
    details = dict(si.details)
    below = [bool(float(q[:, 1].min()) < pose.z_mm) for q in finger_points(hand, posture)]
    gaps = link_gaps_mm(posture, pose, column, hand)
    touching = [sum(g <= contact_tol_mm for g in fg) for fg in gaps]
    details["fingers_below_pB"] = all(below)
    details["link_gaps_mm"] = gaps
    details["links_in_contact"] = touching
    h = column.h_object_mm
    reasons = []
    if not si.I_a <= i_ae:
        reasons.append(f"I_a = {si.I_a:.2f} > I_ae = {i_ae:.2f}")
    if not si.I_b <= i_be:
        reasons.append(f"I_b = {si.I_b:.2f} > I_be = {i_be:.2f}")
    if not si.L_gap_mm < h:
        reasons.append(f"L_gap = {si.L_gap_mm:.1f} mm >= H = {h:.1f} mm")
    above = [i for i, b in enumerate(below) if not b]
    if above:
        reasons.append(f"finger(s) {above} do not reach below p_B")
    loose = [i for i, (n, fg) in enumerate(zip(touching, gaps, strict=True))
             if n < min(min_links_in_contact, len(fg))]
    if loose:
        reasons.append(f"finger(s) {loose} touch the object with fewer than "
                       f"{min_links_in_contact} links")
    ok = bool(si.success and not above and not loose)
    return EnvelopeVerdict(ok, si.I_a, si.I_b, si.L_gap_mm, "; ".join(reasons), details)


@dataclass(frozen=True)
class Judgement:
    """Success judgement of the final state.

    Attributes:
        success: Held and enveloped.
        outcome: One of :data:`OUTCOMES`.
        held: The object touches the hand and not the table.
        lifted: The object was off the table at some time during the run.
        I_a, I_b, L_gap_mm: Eq. 2.2, 2.3 and the fingertip gap [mm] (NaN if not computable).
        object_xz_mm: Final p_B (x, z) [mm] relative to the table surface.
        object_theta_deg: Final object rotation in the x-z plane [deg].
        details: Extra values from :func:`transfer.success.success_indices`.
    """

    success: bool
    outcome: str
    held: bool
    lifted: bool
    I_a: float
    I_b: float
    L_gap_mm: float
    object_xz_mm: tuple[float, float]
    object_theta_deg: float
    details: dict[str, Any] = field(default_factory=dict)


def object_pose(driver: MujocoHand, /) -> ObjectPose:
    """Ground-truth planar pose of the object: p_B (x, z) [mm] and rotation [deg]."""
    m, d = driver.model, driver.data
    bid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "object")
    p = d.xpos[bid] * 1e3
    rot = d.xmat[bid].reshape(3, 3)
    theta = math.degrees(math.atan2(rot[2, 0], rot[0, 0]))
    return ObjectPose(float(p[0]), float(p[2]), theta)


def judge(driver: MujocoHand, trace: ContactTrace | None = None, /) -> Judgement:
    """Judge the driver's current (final) state.

    Args:
        driver: The simulated hand after the strategy ran.
        trace: The contact trace recorded during the run (for ``lifted`` / ``dropped``); without it
            only the final state counts.
    """
    hand = driver.hand
    q = driver.joint_angles_rad()
    posture = HandPosture(
        tuple(tuple(float(v) for v in q[i, : f.n_joints]) for i, f in enumerate(hand.fingers)),
        driver.hand_z_mm() - driver.palm_offset_mm,
        0.0,
    )
    try:
        pose: ObjectPose | None = object_pose(driver)
    except TransferError:  # non-finite state (diverged run)
        pose = None
    z_table = driver.table_z_mm()
    if trace is not None and trace.on_table:
        on_table, on_hand = trace.on_table[-1], trace.on_hand[-1]
        lifted = trace.ever_off_table
    else:
        probe = ContactTrace(driver)
        probe(driver)
        on_table, on_hand = probe.on_table[-1], probe.on_hand[-1]
        lifted = not on_table
    held = on_hand and not on_table
    finite = pose is not None and bool(np.all(np.isfinite(q[~np.isnan(q)])))
    if finite and pose is not None:
        v = envelope_verdict(posture, pose, driver.column, hand)
        i_a, i_b, gap, env = v.I_a, v.I_b, v.L_gap_mm, v.enveloped
        details = {**v.details, "reason": v.reason}
    else:
        i_a = i_b = gap = math.nan
        env, details = False, {}
    if held:
        outcome = "enveloped" if env else "fingertip"
    else:
        outcome = "dropped" if lifted else "on_table"
    return Judgement(
        success=bool(held and env),
        outcome=outcome,
        held=bool(held),
        lifted=bool(lifted or held),
        I_a=float(i_a),
        I_b=float(i_b),
        L_gap_mm=float(gap),
        object_xz_mm=(pose.x_mm, pose.z_mm - z_table) if pose else (math.nan, math.nan),
        object_theta_deg=pose.theta_deg if pose else math.nan,
        details=details,
    )
