"""The posture search behind the ideal envelopes (:mod:`transfer.envelope`): a finger closed link
by link round a fixed object, and, where that posture is not one the hand can take, the reachable
posture of least I_ai. Feasible = every joint within :data:`JOINT_LIMIT_DEG`, links 2-3 out of
the palm box (:func:`palm_box_mm`), link 3 at least ``D_tip`` off link 1 of the same finger
(:func:`self_contact_distance`: the MuJoCo scene collides them), no link inside the object.
Lengths [mm], angles [rad] unless named ``_deg``.
"""

from __future__ import annotations

import math

import numpy as np

from transfer.column import Column
from transfer.exceptions import InvalidParameter
from transfer.geometry import (
    ObjectPose,
    point_segment_distance,
    segment_section_distance,
    segment_segment_distance,
)
from transfer.hand import Finger, Hand
from transfer.kinematics import joint_positions

#: Upper joint limit of the simulated hand [deg] (``robot.model.ModelOptions.joint_range_deg``).
JOINT_LIMIT_DEG = 150.0
#: Palm box thickness above the base-joint plane [mm] (``robot.model.ModelOptions``).
PALM_THICKNESS_MM = 10.0

def palm_box_mm(
    hand: Hand, /, *, z_palm_mm: float, x_palm_mm: float = 0.0,
    thickness_mm: float = PALM_THICKNESS_MM,
) -> tuple[np.ndarray, np.ndarray]:
    """Lower-left and upper-right corners (x, z) of the palm box [mm]."""
    w = hand.palm_width_mm / 2.0
    return (np.array([x_palm_mm - w, z_palm_mm]),
            np.array([x_palm_mm + w, z_palm_mm + thickness_mm]))


def box_segment_distance(
    a: np.ndarray, b: np.ndarray, lo: np.ndarray, hi: np.ndarray, /
) -> np.ndarray:
    """Distance between segments ab (..., 2) and the axis-aligned box [lo, hi] (0 when they
    overlap) [mm]."""
    corners = np.array([[lo[0], lo[1]], [hi[0], lo[1]], [hi[0], hi[1]], [lo[0], hi[1]]])
    c, d = corners, np.roll(corners, -1, axis=0)
    dist = segment_segment_distance(a[..., None, :], b[..., None, :], c, d).min(axis=-1)
    inside = np.all((a >= lo) & (a <= hi), axis=-1)
    return np.where(inside, 0.0, dist)


def self_contact_pairs(n_links: int, /) -> tuple[tuple[int, int], ...]:
    """Pairs (j, k) of 0-based links of one finger that collide in the MuJoCo scene: every pair
    not sharing a joint (k >= j + 2; the scene filters parent-child bodies only). Three links:
    ((0, 2),), link 1 vs link 3."""
    return tuple((j, k) for j in range(n_links) for k in range(j + 2, n_links))


def self_contact_distance(pts: np.ndarray, /) -> np.ndarray:
    """Smallest centre-line distance between non-adjacent links of one finger [mm].

    Args:
        pts: (..., m + 1, 2) joint positions and fingertip of a finger [mm]
            (:func:`transfer.kinematics.joint_positions`).

    Returns:
        (...) distance [mm]; ``inf`` for fingers of fewer than three links. The capsules (radius
        ``D_tip / 2``) overlap where it is below ``D_tip``.
    """
    pts = np.asarray(pts, dtype=float)
    out = np.full(pts.shape[:-2], np.inf)
    for j, k in self_contact_pairs(pts.shape[-2] - 1):
        d = segment_segment_distance(pts[..., j, :], pts[..., j + 1, :], pts[..., k, :],
                                     pts[..., k + 1, :])
        out = np.minimum(out, d)
    return out


# --------------------------------------------------------------------------- closing


def close_fingers(
    column: Column,
    hand: Hand,
    object_pose: ObjectPose,
    /,
    *,
    z_palm_mm: float = 0.0,
    q_max_deg: float = JOINT_LIMIT_DEG,
    n_samples: int = 340,
    avoid_palm: bool = True,
    palm_thickness_mm: float = PALM_THICKNESS_MM,
) -> tuple[tuple[float, ...], ...]:
    """Joint angles [rad] of every finger closed round a fixed object, palm, self-contact and
    limits respected.

    Every finger is first closed link by link (:func:`_close_link_by_link`, palm ignored). If one
    of its links 2..m then enters the palm box (small objects: the distal links curl up through
    the palm) or its distal link meets its proximal one (:func:`self_contact_distance` below
    ``D_tip``), the finger gets instead the reachable posture (joints in [0, ``q_max_deg``], no
    link inside the object, the palm or another link of the finger) with the smallest ``I_ai`` of
    eq. 2.2 (:func:`best_reachable_posture`): the best envelope the finger can make.

    Args:
        column: The object.
        hand: The hand.
        object_pose: Where the object is [mm] / [deg].
        z_palm_mm: Palm (base joint) height [mm].
        q_max_deg: Joint limit for every joint [deg].
        n_samples: Angle samples per joint before bisection.
        avoid_palm: Replace an unreachable link-by-link posture (links in the palm or in each
            other) by :func:`best_reachable_posture` (False: the plain link-by-link closing).
        palm_thickness_mm: Palm box thickness [mm].
    """
    if not (math.isfinite(q_max_deg) and q_max_deg > 0):
        raise InvalidParameter(f"`q_max_deg` must be a positive angle [deg], got {q_max_deg!r}")
    if not (isinstance(n_samples, int) and n_samples >= 2):
        raise InvalidParameter(f"`n_samples` must be an integer >= 2, got {n_samples!r}")
    box = palm_box_mm(hand, z_palm_mm=z_palm_mm, thickness_mm=palm_thickness_mm)
    q_all: list[tuple[float, ...]] = []
    done: dict[tuple[tuple[float, ...], int, float], tuple[float, ...]] = {}
    for f in hand.fingers:
        q = _close_link_by_link(f, column, hand, object_pose, z_palm_mm, q_max_deg, n_samples)
        if avoid_palm:
            pts = joint_positions(f, np.asarray(q), z_palm_mm=z_palm_mm)
            in_palm = float(box_segment_distance(pts[1:-1], pts[2:], *box).min())
            if (in_palm < hand.r_tip_mm - 1e-9
                    or float(self_contact_distance(pts)) < hand.d_tip_mm - 1e-9):
                key = (f.link_lengths_mm, f.side, f.base_x_mm)
                if key not in done:
                    done[key] = best_reachable_posture(
                        f, column, hand, object_pose, z_palm_mm=z_palm_mm, q_max_deg=q_max_deg,
                        palm_thickness_mm=palm_thickness_mm,
                    )
                q = done[key]
        q_all.append(q)
    return tuple(q_all)


def _close_link_by_link(
    f: Finger, column: Column, hand: Hand, pose: ObjectPose, z_palm_mm: float, q_max_deg: float,
    n_samples: int,
) -> tuple[float, ...]:
    """Joint 1 flexes (the distal joints straight) until one of its links touches the object,
    then joint 2, and so on; a link already touching (e.g. at the round base joint) blocks only if
    it goes deeper. Contact found on ``n_samples`` angles, then bisected."""
    sec, r = column.section, hand.r_tip_mm
    q = np.zeros(f.n_joints)
    for k in range(f.n_joints):
        grid = np.linspace(q[k], math.radians(q_max_deg), n_samples)

        def link_gaps(angles: np.ndarray, k: int = k, q: np.ndarray = q) -> np.ndarray:
            qs = np.repeat(q[None, :], len(angles), axis=0)
            qs[:, k] = angles
            pts = joint_positions(f, qs, z_palm_mm=z_palm_mm)
            return segment_section_distance(pts[:, k:-1], pts[:, k + 1 :], sec, pose)

        d = link_gaps(grid)
        limit = np.where(d[0] > r, r, d[0] - 1e-6)
        hit = np.any(d < limit, axis=-1)
        if not hit.any():
            q[k] = grid[-1]
            continue
        first = int(np.argmax(hit))
        if first == 0:
            continue
        lo, hi = grid[first - 1], grid[first]
        for _ in range(30):
            mid = 0.5 * (lo + hi)
            if np.any(link_gaps(np.array([mid]))[0] < limit):
                hi = mid
            else:
                lo = mid
        q[k] = lo
    return tuple(float(v) for v in q)


def _posture_scores(
    f: Finger, qs: np.ndarray, column: Column, hand: Hand, pose: ObjectPose, z_palm_mm: float,
    box: tuple[np.ndarray, np.ndarray],
) -> np.ndarray:
    """I_ai (N,) of postures qs (N, m) [rad]; ``inf`` where a link enters the object, (links
    2..m) the palm box or a non-adjacent link of the finger (:func:`self_contact_distance`)."""
    r, h = hand.r_tip_mm, column.h_object_mm
    pts = joint_positions(f, qs, z_palm_mm=z_palm_mm)
    d_obj = segment_section_distance(pts[:, :-1], pts[:, 1:], column.section, pose)
    d_palm = box_segment_distance(pts[:, 1:-1], pts[:, 2:], *box)
    ok = np.all(d_obj >= r - 1e-9, axis=-1) & np.all(d_palm >= r - 1e-9, axis=-1)
    ok &= self_contact_distance(pts) >= 2 * r - 1e-9
    l_a = point_segment_distance(pose.p_xz, pts[:, :-1], pts[:, 1:]) - r
    i_ai = np.sum(np.abs(h / 2 - l_a), axis=-1) / h
    return np.where(ok, i_ai, np.inf)


def best_reachable_posture(
    f: Finger,
    column: Column,
    hand: Hand,
    object_pose: ObjectPose,
    /,
    *,
    z_palm_mm: float = 0.0,
    q_max_deg: float = JOINT_LIMIT_DEG,
    palm_thickness_mm: float = PALM_THICKNESS_MM,
    n_grid: int = 31,
    n_starts: int = 40,
) -> tuple[float, ...]:
    """The finger posture with the smallest I_ai (eq. 2.2) among the reachable ones.

    Reachable: every joint in [0, ``q_max_deg``], no link capsule inside the object, links 2..m
    not inside the palm box, no two non-adjacent links of the finger overlapping (the scene's
    link 1 / link 3 contact). Search: a grid of ``n_grid`` angles per joint, then a pattern search
    (steps halved down to 1e-7 rad) from the ``n_starts`` best grid postures. Deterministic.

    Returns:
        (m,) joint angles [rad]; all zero (open) if no grid posture is reachable.
    """
    q_max = math.radians(q_max_deg)
    box = palm_box_mm(hand, z_palm_mm=z_palm_mm, thickness_mm=palm_thickness_mm)
    m = f.n_joints
    axes = [np.linspace(0.0, q_max, n_grid)] * m
    grid = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, m)
    score = _posture_scores(f, grid, column, hand, object_pose, z_palm_mm, box)
    order = np.argsort(score, kind="stable")[:n_starts]
    order = order[np.isfinite(score[order])]
    if len(order) == 0:
        return tuple(0.0 for _ in range(m))
    best_q, best_s = grid[order], score[order]
    offsets = np.stack(np.meshgrid(*[np.array([-1.0, 0.0, 1.0])] * m, indexing="ij"),
                       axis=-1).reshape(-1, m)
    step = q_max / (n_grid - 1) / 2
    while step > 1e-7:
        cand = np.clip(best_q[:, None, :] + step * offsets[None], 0.0, q_max)
        s = _posture_scores(f, cand.reshape(-1, m), column, hand, object_pose, z_palm_mm, box)
        s = s.reshape(len(best_q), -1)
        j = np.argmin(s, axis=1)
        s_new = s[np.arange(len(best_q)), j]
        better = s_new < best_s - 1e-12
        best_q = np.where(better[:, None], cand[np.arange(len(best_q)), j], best_q)
        best_s = np.where(better, s_new, best_s)
        if not better.any():
            step /= 2
    return tuple(float(v) for v in best_q[int(np.argmin(best_s))])
