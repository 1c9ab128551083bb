"""Ideal enveloping postures and the thresholds of eq. 2.1 calibrated on them (Sec. 2.3.1).

"For a general column object ... we have to choose the thresholds carefully." The thresholds
(I_ae, I_be) are calibrated on *ideal envelopes*: the hand closed link by link round a fixed
object held under the palm (:func:`close_fingers`, the final posture of constant torque control
on a fixed object, Fig. 2.13(a)). An ideal envelope must be one the hand can reach:

* every joint stays within the simulated hand's limit (:data:`JOINT_LIMIT_DEG`, the upper end of
  ``robot.model.ModelOptions.joint_range_deg``; flexion starts at 0, so the lower end never binds);
* no link capsule (radius ``D_tip / 2``) enters the palm, the box ``|x - x_palm| <= W_palm / 2``,
  ``z_palm <= z <= z_palm + t`` (``t`` = :data:`PALM_THICKNESS_MM`, ``robot.model``'s palm box),
  whose lower face contains the finger base joints. As in the MuJoCo scene, the proximal link is
  exempt: its base joint sits on the palm's edge (the scene has no proximal-link/palm contact pair).

* no link capsule comes closer than ``D_tip`` to a non-adjacent link of the same finger (link 3
  vs link 1 of the three-link fingers, :func:`self_contact_distance`). The scene's geoms keep
  MuJoCo's default collision filter (contype = conaffinity = 1, only parent-child bodies
  excluded), so links that do not share a joint collide there: a closed 12 mm grasp reports
  link 1 / link 3 contacts 1.35-3.9 mm deep. Adjacent links share a joint and never collide;
  the fingers lie in planes 20 mm apart (> ``D_tip``), so links of different fingers never meet.

For small objects closing round the object without the palm would put links 2-3 through the palm
(8 mm cylinder: joint 3 2.4 mm above the palm face); with the palm the distal links stop on it and
stand off the object, so the best reachable I_a grows as H shrinks. Without the self-contact rule
the best posture of a 6-18 mm object folded the distal link through the proximal one (12 mm
circle: q = (124, 116, 149) deg, link 3 crossing link 1). Hence the table
:data:`IDEAL_ENVELOPE_TABLE` of the largest feasible ideal I_a and I_b per shape and size over
:func:`calibration_poses`, and :func:`default_thresholds` interpolates it. The posture search
itself (:func:`close_fingers`, :func:`best_reachable_posture`, the palm and self-contact checks)
lives in :mod:`transfer.envelope_search` and is re-exported here.
"""

from __future__ import annotations

import math

import numpy as np

from transfer.column import Column
from transfer.envelope_search import JOINT_LIMIT_DEG as JOINT_LIMIT_DEG
from transfer.envelope_search import PALM_THICKNESS_MM as PALM_THICKNESS_MM
from transfer.envelope_search import best_reachable_posture as best_reachable_posture
from transfer.envelope_search import box_segment_distance as box_segment_distance
from transfer.envelope_search import close_fingers as close_fingers
from transfer.envelope_search import palm_box_mm as palm_box_mm
from transfer.envelope_search import self_contact_distance as self_contact_distance
from transfer.envelope_search import self_contact_pairs as self_contact_pairs
from transfer.exceptions import InvalidParameter
from transfer.geometry import (
    ObjectPose,
    Section,
    segment_section_distance,
)
from transfer.hand import Hand
from transfer.kinematics import joint_positions

I_AE_DEFAULT = 1.0
I_BE_DEFAULT = 1.6

#: Tolerance added to the ideal envelopes' largest I_a. The link-by-link closing of
#: :func:`close_fingers` makes every link touch where the palm allows; constant torque control
#: closes all joints at once, so the distal link curls in before the middle one arrives and the
#: middle link of a firm envelope stands off the object: 12 mm (0.38 H) for a 32 mm cylinder,
#: 11 mm (0.69 H) for a 16 mm one in the simulated hand. 0.75 allows one such link per finger.
I_A_TOLERANCE = 0.75

#: Per-shape (I_ae, I_be) of eq. 2.1 for an object of unknown size. I_ae = the largest I_a of the
#: ideal envelopes (H = 8-32 mm, :func:`calibration_poses`) plus :data:`I_A_TOLERANCE`, rounded up
#: to 0.05: circle 0 -> 0.75, hexagon 0.23 -> 1.0, square 0.62 -> 1.4, triangle 0.52 -> 1.3.
#: I_be = the largest I_b of the same envelopes, rounded up to 0.05 (a circle 0.3 H below the
#: palm: 1.6; a vertex towards the palm is farther: hexagon 1.76, square 2.01, triangle 1.93).
#: These maxima are attained by the large sizes, whose envelopes never touch the palm; they are
#: the floor of the size-dependent thresholds.
ENVELOPE_THRESHOLDS: dict[str, tuple[float, float]] = {
    "circle": (0.75, 1.6),
    "hexagon": (1.0, 1.8),
    "rectangle": (1.4, 2.05),
    "square": (1.4, 2.05),
    "triangle": (1.3, 1.95),
}

#: Object rotations of the calibration pose set per shape [deg] (a symmetry period).
CALIBRATION_ROTATIONS_DEG: dict[str, tuple[float, ...]] = {
    "circle": (0.0,),
    "hexagon": (0.0, 15.0, 30.0),
    "rectangle": (0.0, 15.0, 30.0, 45.0),
    "square": (0.0, 15.0, 30.0, 45.0),
    "triangle": (0.0, 15.0, 30.0, 45.0, 60.0),
}
#: How far the object's top is below the palm in the calibration pose set [H_object].
CALIBRATION_DROPS: tuple[float, ...] = (0.0, 0.1, 0.2, 0.3)

from transfer.envelope_tables import (  # noqa: E402
    IDEAL_CONTACT_LINKS,
    IDEAL_CONTACT_LINKS_ROTATED,
    IDEAL_ENVELOPE_TABLE,
)


def _ceil_to(x: float, step: float) -> float:
    return round(math.ceil(x / step - 1e-9) * step, 6)


def default_thresholds(shape: str, /, h_object_mm: float | None = None) -> tuple[float, float]:
    """(I_ae, I_be) of eq. 2.1 for a section shape and, if given, its height.

    Without ``h_object_mm``: the per-shape values :data:`ENVELOPE_THRESHOLDS`. With it: I_ae = the
    largest feasible ideal I_a at that height (:data:`IDEAL_ENVELOPE_TABLE`, linearly interpolated,
    clamped to the table's range) plus :data:`I_A_TOLERANCE`, I_be = the largest ideal I_b, both
    rounded up to 0.05 and never below the per-shape values (sizes whose ideal envelopes stay off
    the palm keep them). Other shapes get :data:`I_AE_DEFAULT`, :data:`I_BE_DEFAULT`.

    Args:
        shape: Section shape (``Column.shape``).
        h_object_mm: Object height H_object [mm], or None.

    Raises:
        InvalidParameter: ``h_object_mm`` not a positive finite number.
    """
    if shape not in ENVELOPE_THRESHOLDS:
        return I_AE_DEFAULT, I_BE_DEFAULT
    i_ae, i_be = ENVELOPE_THRESHOLDS[shape]
    if h_object_mm is None:
        return i_ae, i_be
    h = float(h_object_mm)
    if not (math.isfinite(h) and h > 0):
        raise InvalidParameter(f"`h_object_mm` must be a positive height [mm], got {h_object_mm!r}")
    rows = IDEAL_ENVELOPE_TABLE.get(shape, ())
    if not rows:
        return i_ae, i_be
    hs, ia, ib = (np.array(c, dtype=float) for c in zip(*rows, strict=True))
    i_a = float(np.interp(h, hs, ia))
    i_b = float(np.interp(h, hs, ib))
    return (max(i_ae, _ceil_to(i_a + I_A_TOLERANCE, 0.05)), max(i_be, _ceil_to(i_b, 0.05)))


#: Rotation period of a section [deg]: poses ``theta`` and ``theta + period`` (and ``-theta``, by
#: the sections' mirror symmetry) are the same object.
SYMMETRY_PERIOD_DEG: dict[str, float] = {"hexagon": 60.0, "rectangle": 90.0, "square": 90.0,
                                         "triangle": 120.0}


def _monotone_count(rows: tuple[tuple[float, int], ...], h: float) -> int:
    """The smallest count at this height or above, and of the nearest row below (coarse table)."""
    at_or_above = [n for hr, n in rows if hr >= h - 1e-9] or [rows[-1][1]]
    below = [n for hr, n in rows if hr <= h + 1e-9]
    return min(min(at_or_above), below[-1] if below else at_or_above[0])


def required_contact_links(
    shape: str, /, h_object_mm: float | None = None, *, theta_deg: float | None = None,
    cap: int = 2,
) -> int:
    """Links every finger must touch the object with for an envelope (part 3 of the judgement).

    ``cap`` (two: a finger touching with its distal link only is a scoop, not an envelope),
    lowered where even the reachable ideal envelope touches with fewer: at the unrotated pose
    (:data:`IDEAL_CONTACT_LINKS`) and, when the object's rotation ``theta_deg`` is given and the
    table has it, at the nearest calibration rotation (:data:`IDEAL_CONTACT_LINKS_ROTATED`: a
    triangle held with a face on the palm leaves the proximal links off its slanted faces). Taken
    non-decreasing in the height, so a larger object is never judged more leniently than a
    smaller one, and at least one (a finger must touch what it holds). Shapes without a table, or
    no height, get ``cap``.
    """
    rows = IDEAL_CONTACT_LINKS.get(shape, ())
    if h_object_mm is None or not rows:
        return cap
    h = float(h_object_mm)
    if not (math.isfinite(h) and h > 0):
        raise InvalidParameter(f"`h_object_mm` must be a positive height [mm], got {h_object_mm!r}")
    need = min(cap, _monotone_count(rows, h))
    rotated = IDEAL_CONTACT_LINKS_ROTATED.get(shape, ())
    if theta_deg is not None and math.isfinite(theta_deg) and rotated and h >= rotated[0][0] - 1e-9:
        period = SYMMETRY_PERIOD_DEG[shape]
        t = float(theta_deg) % period
        t = min(t, period - t)
        rots = [r for r, _ in rotated[0][1]]
        r_near = min(rots, key=lambda r: abs(r - t))
        per_rot = tuple((hr, dict(counts)[r_near]) for hr, counts in rotated)
        need = min(need, _monotone_count(per_rot, h))
    return int(max(1, need))


def ideal_contact_links(
    shape: str, h_object_mm: float, /, *, hand: Hand | None = None, contact_tol_mm: float = 1.5
) -> int:
    """Links of the least-touching finger of the reachable ideal envelope at the centred,
    unrotated, top-at-the-palm pose (a row of :data:`IDEAL_CONTACT_LINKS`)."""
    from transfer.column import section_from_height
    from transfer.success import HandPosture, finger_points

    hand = Hand.thesis() if hand is None else hand
    column = Column.from_mu(section_from_height(shape, h_object_mm), 0.7)
    pose = top_at_palm_pose(column.section, 0.0)
    post = HandPosture(close_fingers(column, hand, pose, n_samples=120), 0.0)
    counts = []
    for pts in finger_points(hand, post):
        d = segment_section_distance(pts[:-1], pts[1:], column.section, pose) - hand.r_tip_mm
        counts.append(int(np.count_nonzero(d <= contact_tol_mm)))
    return min(counts)


# --------------------------------------------------------------------------- palm


def highest_free_pose(column: Column, hand: Hand, z_palm_mm: float, /) -> ObjectPose:
    """Resting-pose object as high as possible under the palm without entering the open links."""
    sec = column.section
    top = sec.height_mm - sec.bottom_offset_mm
    open_pts = [
        joint_positions(f, np.zeros(f.n_joints), z_palm_mm=z_palm_mm) for f in hand.fingers
    ]

    def clearance(drop: float) -> float:
        pose = ObjectPose(0.0, z_palm_mm - top - drop, 0.0)
        return min(
            float(segment_section_distance(p[:-1], p[1:], sec, pose).min()) for p in open_pts
        ) - hand.r_tip_mm

    if clearance(0.0) >= 0:
        return ObjectPose(0.0, z_palm_mm - top, 0.0)
    lo, hi = 0.0, hand.r_tip_mm + sec.height_mm
    for _ in range(40):
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if clearance(mid) >= 0 else (mid, hi)
    return ObjectPose(0.0, z_palm_mm - top - hi, 0.0)


# --------------------------------------------------------------------------- calibration


def top_at_palm_pose(
    section: Section, theta_deg: float, /, *, z_palm_mm: float = 0.0, drop_mm: float = 0.0
) -> ObjectPose:
    """Pose rotated by ``theta_deg`` whose top is ``drop_mm`` below the palm, centred (x = 0)."""
    v = section.vertices_mm()
    if v is None:
        top = section.height_mm / 2.0
    else:
        c, s = math.cos(math.radians(theta_deg)), math.sin(math.radians(theta_deg))
        top = float((v[:, 0] * s + v[:, 1] * c).max())
    return ObjectPose(0.0, z_palm_mm - top - drop_mm, theta_deg)


def calibration_poses(section: Section, /) -> list[ObjectPose]:
    """The calibration pose set: :data:`CALIBRATION_ROTATIONS_DEG` x :data:`CALIBRATION_DROPS`."""
    h = section.height_mm
    return [
        top_at_palm_pose(section, th, drop_mm=frac * h)
        for th in CALIBRATION_ROTATIONS_DEG.get(section.shape, (0.0,))
        for frac in CALIBRATION_DROPS
    ]


def ideal_envelope_extremes(
    shape: str, h_object_mm: float, /, *, hand: Hand | None = None, n_samples: int = 120,
    avoid_palm: bool = True,
) -> tuple[float, float, float]:
    """Largest I_a, I_b and L_gap [mm] of the ideal envelopes over :func:`calibration_poses`.

    Args:
        shape: Section shape.
        h_object_mm: Object height [mm].
        hand: The hand (default: the thesis hand).
        n_samples: Angle samples per joint of :func:`close_fingers`.
        avoid_palm: Feasible envelopes (True) or the palm-blind closing (False).
    """
    from transfer.column import section_from_height
    from transfer.success import HandPosture, success_indices

    hand = Hand.thesis() if hand is None else hand
    column = Column.from_mu(section_from_height(shape, h_object_mm), 0.7)
    i_a = i_b = gap = 0.0
    for pose in calibration_poses(column.section):
        q = close_fingers(column, hand, pose, n_samples=n_samples, avoid_palm=avoid_palm)
        si = success_indices(HandPosture(q, 0.0), pose, column, hand)
        i_a, i_b, gap = max(i_a, si.I_a), max(i_b, si.I_b), max(gap, si.L_gap_mm)
    return i_a, i_b, gap


def ideal_envelope_table(
    shapes: tuple[str, ...], heights_mm: tuple[float, ...], /, *, hand: Hand | None = None
) -> dict[str, tuple[tuple[float, float, float], ...]]:
    """Rows (H [mm], I_a, I_b) of :data:`IDEAL_ENVELOPE_TABLE`, values rounded to 0.001."""
    out = {}
    for shape in shapes:
        rows = []
        for h in heights_mm:
            i_a, i_b, _ = ideal_envelope_extremes(shape, h, hand=hand)
            rows.append((float(h), round(i_a, 3), round(i_b, 3)))
        out[shape] = tuple(rows)
    return out
