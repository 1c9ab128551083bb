"""Success condition of an enveloping grasp (dissertation Sec. 2.3.1, eq. 2.1-2.4, Fig. 2.8, 2.9).

Everything is planar in the world x-z plane (:mod:`transfer.hand`): the object is a prism along y,
each finger moves in its own plane ``y = base_y_mm`` and is projected onto x-z. Links are capsules
of diameter ``D_tip`` around the segments between the joints; the palm is the horizontal segment ``z
= z_palm_mm``, ``|x - x_palm_mm| <= palm_width_mm / 2``, which contains the finger base joints.

* ``L_aij`` = distance from p_B to the surface of link j of finger i (centre-line distance minus
  ``D_tip / 2``); ``I_ai = sum_j |H/2 - L_aij| / H`` and ``I_a = max_i I_ai`` (eq. 2.2).
* ``L_b`` = distance from p_B to the palm; ``I_b = L_b / (H / 2)`` (eq. 2.3).
* ``L_gap`` = the largest surface distance between the fingertips of a left and a right finger, 0
  for a pair whose links intersect (overlap in the x-z projection).
* success iff ``I_a <= I_ae and I_b <= I_be and L_gap < H_object`` (eq. 2.1).

Default thresholds (``I_AE_DEFAULT = 1.0``, ``I_BE_DEFAULT = 1.6``). A cylinder touching all links
and the palm gives (0, 1). A firm envelope of a polygon cannot reach that: a link lying on a face of
a triangle is H/6 too close and one touching a vertex H/6 too far, and a triangle whose apex touches
the palm has ``I_b = (2H/3) / (H/2) = 4/3``. Closing the thesis hand link by link round every
shipped section (circle, square, hexagon, triangle, 8-60 mm high; see :func:`envelop_posture` and
tests/test_transfer/test_success.py) gives ``I_a <= 0.84`` and ``I_b <= 4/3``, so 1.0 and 1.6 accept all
of them with a margin (1.6 also tolerates a palm gap of 0.3 H/2 for a cylinder). A fingertip pinch
of a 20 mm cylinder (held at the fingertips, ~90 mm below the palm) gives ``I_b ~ 9`` and ``I_a ~
3.8`` (40 mm: 4.5 and 1.05); an object left on the table under a lifted hand gives ``I_b`` = its
distance to the palm over H/2 (7 for 20 mm, 60 mm lift): all rejected.

The worst case of eq. 2.4 (unknown section) is larger by construction: for the same firm envelopes
``I_a_max <= 2.41`` and ``I_b_max <= 2.24`` (small triangles and squares, whose candidate area V_pB
is widest), so :func:`worst_case_indices` has its own defaults ``I_AE_WORST_DEFAULT =
I_BE_WORST_DEFAULT = 2.5``; the pinches above still give ``I_b_max >= 4.4``. It only sees the
posture, so it cannot tell a hand closed round an object from one closed round the same empty space.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from transfer.column import Column
from transfer.envelope import (
    ENVELOPE_THRESHOLDS,
    I_A_TOLERANCE,
    I_AE_DEFAULT,
    I_BE_DEFAULT,
    IDEAL_ENVELOPE_TABLE,
    JOINT_LIMIT_DEG,
    PALM_THICKNESS_MM,
    close_fingers,
    default_thresholds,
    highest_free_pose,
)
from transfer.exceptions import InvalidParameter
from transfer.geometry import (
    ObjectPose,
    inscribed_diameter_worst_mm,
    point_segment_distance,
    segment_segment_distance,
)
from transfer.hand import Hand
from transfer.kinematics import joint_positions

__all__ = [
    "ENVELOPE_THRESHOLDS", "I_AE_DEFAULT", "I_AE_WORST_DEFAULT", "I_A_TOLERANCE", "I_BE_DEFAULT",
    "I_BE_WORST_DEFAULT", "IDEAL_ENVELOPE_TABLE", "HandPosture", "ObjectPose", "SuccessIndices",
    "as_posture",
    "can_envelop", "default_thresholds", "envelop_posture", "finger_points", "fingertip_gap_mm",
    "palm_segment", "success_indices", "worst_case_indices",
]

I_AE_WORST_DEFAULT = 2.5
I_BE_WORST_DEFAULT = 2.5


@dataclass(frozen=True)
class HandPosture:
    """What the encoders and the arm report.

    Attributes:
        q_rad: Relative joint angles per finger [rad] (one tuple per finger, hand's finger order).
        z_palm_mm: Height of the palm surface (and of the base joints) above the table [mm].
        x_palm_mm: Lateral position of the palm centre in the world frame [mm].
    """

    q_rad: tuple[tuple[float, ...], ...]
    z_palm_mm: float
    x_palm_mm: float = 0.0

    def __post_init__(self) -> None:
        if self.q_rad is None or len(self.q_rad) == 0:
            raise InvalidParameter("`q_rad` needs one tuple of joint angles per finger")
        object.__setattr__(self, "q_rad", tuple(tuple(float(v) for v in q) for q in self.q_rad))
        for name in ("z_palm_mm", "x_palm_mm"):
            if not math.isfinite(getattr(self, name)):
                raise InvalidParameter(f"`{name}` must be finite, got {getattr(self, name)!r}")

    def check(self, hand: Hand, /) -> None:
        """Raise InvalidParameter unless there is one angle per joint of every finger."""
        if len(self.q_rad) != hand.n_fingers:
            raise InvalidParameter(
                f"`q_rad` has {len(self.q_rad)} fingers, "
                f"the hand {hand.name!r} has {hand.n_fingers}"
            )
        for i, (q, f) in enumerate(zip(self.q_rad, hand.fingers, strict=True)):
            if len(q) != f.n_joints or not all(math.isfinite(v) for v in q):
                raise InvalidParameter(f"`q_rad[{i}]` must be {f.n_joints} finite angles, got {q}")


@dataclass(frozen=True)
class SuccessIndices:
    """Result of eq. 2.1 (or eq. 2.4 for the worst case).

    Attributes:
        I_a: max_i I_ai (eq. 2.2) [-].
        I_b: L_b / (H/2) (eq. 2.3) [-].
        L_gap_mm: Fingertip gap [mm].
        success: The condition of eq. 2.1.
        details: Per-finger I_ai and L_aij [mm], L_b [mm], thresholds, per-pair gaps [mm], ...
    """

    I_a: float
    I_b: float
    L_gap_mm: float
    success: bool
    details: dict[str, Any] = field(default_factory=dict)


# --------------------------------------------------------------------------- indices


def finger_points(hand: Hand, posture: HandPosture, /) -> list[np.ndarray]:
    """Joint and fingertip positions per finger, world x-z: list of (m + 1, 2) arrays [mm]."""
    posture.check(hand)
    out = []
    for f, q in zip(hand.fingers, posture.q_rad, strict=True):
        pts = joint_positions(f, np.asarray(q), z_palm_mm=posture.z_palm_mm)
        out.append(pts + np.array([posture.x_palm_mm, 0.0]))
    return out


def palm_segment(hand: Hand, posture: HandPosture, /) -> tuple[np.ndarray, np.ndarray]:
    """End points of the palm surface segment (x-z) [mm]."""
    w = hand.palm_width_mm / 2.0
    z = posture.z_palm_mm
    return np.array([posture.x_palm_mm - w, z]), np.array([posture.x_palm_mm + w, z])


def fingertip_gap_mm(hand: Hand, posture: HandPosture, /) -> tuple[float, dict[str, float]]:
    """``L_gap`` [mm] and the gap of every (left, right) finger pair (keys ``"i-j"``)."""
    pts = finger_points(hand, posture)
    left = [i for i, f in enumerate(hand.fingers) if f.side < 0]
    right = [i for i, f in enumerate(hand.fingers) if f.side > 0]
    gaps: dict[str, float] = {}
    for i in left:
        for j in right:
            pi, pj = pts[i], pts[j]
            links = segment_segment_distance(
                pi[:-1, None, :], pi[1:, None, :], pj[None, :-1, :], pj[None, 1:, :]
            )
            if np.any(links < hand.d_tip_mm):
                gaps[f"{i}-{j}"] = 0.0
            else:
                gaps[f"{i}-{j}"] = max(float(np.linalg.norm(pi[-1] - pj[-1])) - hand.d_tip_mm, 0.0)
    return max(gaps.values()), gaps


def _indices_at(
    p: np.ndarray, pts: list[np.ndarray], palm: tuple[np.ndarray, np.ndarray], h: float, r: float
) -> tuple[np.ndarray, np.ndarray, list[np.ndarray]]:
    """I_a (...) and I_b (...) at points p (..., 2), plus L_aij per finger (..., m)."""
    l_a = [point_segment_distance(p[..., None, :], q[:-1], q[1:]) - r for q in pts]
    i_ai = np.stack([np.sum(np.abs(h / 2 - la), axis=-1) / h for la in l_a], axis=-1)
    l_b = point_segment_distance(p, palm[0], palm[1])
    return i_ai.max(axis=-1), l_b / (h / 2), l_a


def _check_thresholds(i_ae: float, i_be: float) -> None:
    for name, v in (("i_ae", i_ae), ("i_be", i_be)):
        if not (math.isfinite(v) and v > 0):
            raise InvalidParameter(f"`{name}` must be a positive threshold, got {v!r}")


def success_indices(
    hand_posture: HandPosture,
    object_pose: ObjectPose,
    column: Column,
    hand: Hand,
    /,
    *,
    i_ae: float = I_AE_DEFAULT,
    i_be: float = I_BE_DEFAULT,
) -> SuccessIndices:
    """Eq. 2.1-2.3 for a known p_B (simulator ground truth, like the thesis' vision).

    Args:
        hand_posture: Joint angles [rad] and palm position [mm].
        object_pose: p_B [mm] (the rotation is reported, not used: eq. 2.2-2.3 use p_B only).
        column: The object (H_object from its section).
        hand: The hand.
        i_ae: Threshold I_ae for I_a (default :data:`I_AE_DEFAULT`).
        i_be: Threshold I_be for I_b (default :data:`I_BE_DEFAULT`).
    """
    _check_thresholds(i_ae, i_be)
    h = column.h_object_mm
    pts = finger_points(hand, hand_posture)
    palm = palm_segment(hand, hand_posture)
    i_a, i_b, l_a = _indices_at(object_pose.p_xz, pts, palm, h, hand.r_tip_mm)
    gap, gaps = fingertip_gap_mm(hand, hand_posture)
    i_a, i_b = float(i_a), float(i_b)
    ok = i_a <= i_ae and i_b <= i_be and gap < h
    tips_below = [bool(q[-1, 1] < object_pose.z_mm) for q in pts]
    details = {
        "I_ai": [float(np.sum(np.abs(h / 2 - la)) / h) for la in l_a],
        "L_aij_mm": [la.tolist() for la in l_a],
        "L_b_mm": i_b * h / 2,
        "H_object_mm": h,
        "I_ae": i_ae,
        "I_be": i_be,
        "pair_gaps_mm": gaps,
        "tips_below_pB": tips_below,
    }
    return SuccessIndices(i_a, i_b, gap, bool(ok), details)


def _enclosed_cells(
    hand: Hand,
    pts: list[np.ndarray],
    palm: tuple[np.ndarray, np.ndarray],
    step: float,
    *,
    pad_mm: float,
) -> tuple[np.ndarray, tuple[int, int], np.ndarray]:
    """Grid cells (N, 2) enclosed by the palm, the links and the tip-to-tip lines (flood fill)."""
    from scipy import ndimage

    allpts = np.concatenate([*pts, np.stack(palm)])
    lo, hi = allpts.min(axis=0) - pad_mm, allpts.max(axis=0) + pad_mm
    xs = np.arange(lo[0], hi[0] + step, step)
    zs = np.arange(lo[1], hi[1] + step, step)
    grid = np.stack(np.meshgrid(xs, zs, indexing="xy"), axis=-1).reshape(-1, 2)
    shape = (len(zs), len(xs))
    wall = point_segment_distance(grid, palm[0], palm[1]) <= step
    for q in pts:
        wall |= point_segment_distance(grid[:, None, :], q[:-1], q[1:]).min(axis=1) <= max(
            hand.r_tip_mm, step
        )
    left = [i for i, f in enumerate(hand.fingers) if f.side < 0]
    right = [i for i, f in enumerate(hand.fingers) if f.side > 0]
    for i in left:
        for j in right:
            wall |= point_segment_distance(grid, pts[i][-1], pts[j][-1]) <= step
    labels, _ = ndimage.label(~wall.reshape(shape))
    border = np.unique(
        np.concatenate([labels[0], labels[-1], labels[:, 0], labels[:, -1]])
    )
    enclosed = ~np.isin(labels, border) & (labels > 0)
    return grid, shape, enclosed.reshape(-1)


def worst_case_indices(
    hand_posture: HandPosture,
    h_object_mm: float,
    hand: Hand,
    /,
    *,
    inscribed_diameter_mm: float | None = None,
    i_ae: float = I_AE_WORST_DEFAULT,
    i_be: float = I_BE_WORST_DEFAULT,
    step_mm: float | None = None,
) -> SuccessIndices:
    """Eq. 2.4: the worst case over the candidate area V_pB of an unknown section (Fig. 2.9).

    V_pB is the set of points p inside the region closed by the palm, the links and the lines
    between the tips of every (left, right) finger pair (found by flood fill on the grid), such that
    the circle C of diameter ``inscribed_diameter_mm`` centred at p enters neither a link (capsules
    of diameter D_tip) nor the palm. C defaults to the triangle's, ``2 H / 3`` (the worst case).
    V_pB is sampled on a square grid of ``step_mm`` (default ``clip(H / 50, 0.1, 1)`` mm);
    ``I_a_max``, ``I_b_max`` are the maxima over it. An empty V_pB (no section of this height fits
    in the hand) gives ``inf`` and ``success=False``.
    """
    _check_thresholds(i_ae, i_be)
    if not (h_object_mm is not None and math.isfinite(h_object_mm) and h_object_mm > 0):
        raise InvalidParameter(f"`h_object_mm` must be positive, got {h_object_mm!r}")
    d_c = inscribed_diameter_worst_mm(h_object_mm) if inscribed_diameter_mm is None else (
        inscribed_diameter_mm
    )
    if not 0 < d_c <= h_object_mm:
        raise InvalidParameter(f"`inscribed_diameter_mm` must be in (0, H_object], got {d_c!r}")
    step = float(np.clip(h_object_mm / 50, 0.1, 1.0)) if step_mm is None else float(step_mm)
    if not step > 0:
        raise InvalidParameter(f"`step_mm` must be positive, got {step_mm!r}")
    pts = finger_points(hand, hand_posture)
    palm = palm_segment(hand, hand_posture)
    grid, shape, enclosed = _enclosed_cells(hand, pts, palm, step, pad_mm=d_c + 3 * step)
    ok = enclosed.copy()
    clear = d_c / 2 + hand.r_tip_mm
    for q in pts:
        ok &= point_segment_distance(grid[:, None, :], q[:-1], q[1:]).min(axis=1) >= clear
    ok &= (hand_posture.z_palm_mm - grid[:, 1]) >= d_c / 2
    gap, gaps = fingertip_gap_mm(hand, hand_posture)
    cand = grid[ok]
    details: dict[str, Any] = {
        "H_object_mm": h_object_mm,
        "C_diameter_mm": d_c,
        "n_candidates": int(len(cand)),
        "step_mm": step,
        "I_ae": i_ae,
        "I_be": i_be,
        "pair_gaps_mm": gaps,
    }
    if len(cand) == 0:
        details["V_pB_empty"] = True
        return SuccessIndices(math.inf, math.inf, gap, False, details)
    i_a, i_b, _ = _indices_at(cand, pts, palm, h_object_mm, hand.r_tip_mm)
    details["argmax_I_a_xz_mm"] = cand[int(np.argmax(i_a))].tolist()
    details["argmax_I_b_xz_mm"] = cand[int(np.argmax(i_b))].tolist()
    details["V_pB_empty"] = False
    i_a_max, i_b_max = float(i_a.max()), float(i_b.max())
    ok_all = i_a_max <= i_ae and i_b_max <= i_be and gap < h_object_mm
    return SuccessIndices(i_a_max, i_b_max, gap, bool(ok_all), details)


# --------------------------------------------------------------------------- enveloping posture


def envelop_posture(
    column: Column,
    hand: Hand,
    /,
    *,
    object_pose: ObjectPose | None = None,
    z_palm_mm: float = 0.0,
    q_max_deg: float = JOINT_LIMIT_DEG,
    n_samples: int = 340,
    avoid_palm: bool = True,
    palm_thickness_mm: float = PALM_THICKNESS_MM,
) -> HandPosture:
    """Close every finger link by link round an object held against the palm.

    Joint 1 flexes (the distal joints straight) until some link touches the object, then joint 2,
    and so on: the final posture of constant torque control on a fixed object (Fig. 2.13(a)).
    The posture is reachable: joints stop at ``q_max_deg`` and links 2..m at the palm box
    (:func:`transfer.envelope.close_fingers`). Used to check that a hand can envelop an object
    and to calibrate the thresholds.

    Args:
        column: The object.
        hand: The hand.
        object_pose: Where the object is; default: resting pose, as high under the palm as the
            open fingers allow (the top touches the palm when it fits between the finger bases).
        z_palm_mm: Palm height [mm].
        q_max_deg: Joint limit for every joint [deg] (default: the simulated hand's).
        n_samples: Angle samples per joint before bisection.
        avoid_palm: Links 2..m stop at the palm (False: the palm is ignored).
        palm_thickness_mm: Palm box thickness above the base joints [mm].
    """
    if object_pose is None:
        object_pose = highest_free_pose(column, hand, z_palm_mm)
    q = close_fingers(
        column, hand, object_pose, z_palm_mm=z_palm_mm, q_max_deg=q_max_deg,
        n_samples=n_samples, avoid_palm=avoid_palm, palm_thickness_mm=palm_thickness_mm,
    )
    return HandPosture(q, z_palm_mm, 0.0)


_highest_free_pose = highest_free_pose


def as_posture(q_rad: Sequence[Sequence[float]], z_palm_mm: float, x_palm_mm: float = 0.0, /) -> (
    HandPosture
):
    """Convenience constructor from nested sequences (e.g. a robot driver's encoder readings)."""
    return HandPosture(tuple(tuple(q) for q in q_rad), float(z_palm_mm), float(x_palm_mm))


def can_envelop(
    column: Column,
    hand: Hand,
    /,
    *,
    i_ae: float = I_AE_DEFAULT,
    i_be: float = I_BE_DEFAULT,
    n_drops: int = 7,
) -> tuple[bool, SuccessIndices]:
    """Whether closing the hand round the object held under the palm satisfies eq. 2.1.

    The object is tried at the highest free position under the palm and lowered in ``n_drops``
    steps up to 0.3 H_object (lower still would fail I_b); the best attempt (smallest I_a among the
    successes, else among all) is returned. Besides eq. 2.1 every finger must reach below p_B (a
    hand resting on top of a huge object satisfies eq. 2.1 but holds nothing). Objects wider than
    the open fingertips (``W >= L_r - D_tip``) are rejected without closing.
    """
    sec = column.section
    if sec.width_mm >= hand.l_r_mm - hand.d_tip_mm:
        fail = SuccessIndices(
            math.inf, math.inf, math.inf, False,
            {"reason": f"object width {sec.width_mm:.1f} mm >= open hand L_r - D_tip "
             f"= {hand.l_r_mm - hand.d_tip_mm:.1f} mm"},
        )
        return False, fail
    top = highest_free_pose(column, hand, 0.0)
    best: SuccessIndices | None = None
    for drop in np.linspace(0.0, 0.3 * sec.height_mm, n_drops):
        pose = ObjectPose(top.x_mm, top.z_mm - float(drop), 0.0)
        # Palm ignored: this screens reachability (fingers below p_B) and notes eq. 2.1 with the
        # default thresholds; the palm-avoiding search (seconds for small objects, run for every
        # plan) only refines I_a, which the judgement's size-aware thresholds already account for.
        post = envelop_posture(column, hand, object_pose=pose, n_samples=120, avoid_palm=False)
        si = success_indices(post, pose, column, hand, i_ae=i_ae, i_be=i_be)
        lowest = [float(p[:, 1].min()) for p in finger_points(hand, post)]
        wraps = all(z < pose.z_mm for z in lowest)
        si = SuccessIndices(si.I_a, si.I_b, si.L_gap_mm, si.success and wraps, si.details)
        si.details["drop_mm"] = float(drop)
        si.details["fingers_reach_below_pB"] = wraps
        if best is None or (si.success, -si.I_a) > (best.success, -best.I_a):
            best = si
        if si.success:
            break
    assert best is not None
    return best.success, best
