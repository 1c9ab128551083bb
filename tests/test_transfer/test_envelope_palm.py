"""Ideal envelopes are reachable: no link in the palm, joints within the limits (Sec. 2.3.1)."""

import math

import numpy as np
import pytest
from envelope_oracle import brute_force_best_i_a

from transfer.column import Column, section_from_height
from transfer.envelope import (
    ENVELOPE_THRESHOLDS,
    I_A_TOLERANCE,
    IDEAL_ENVELOPE_TABLE,
    JOINT_LIMIT_DEG,
    PALM_THICKNESS_MM,
    box_segment_distance,
    top_at_palm_pose,
)
from transfer.exceptions import InvalidParameter
from transfer.geometry import ObjectPose
from transfer.hand import Finger, Hand
from transfer.kinematics import joint_positions
from transfer.success import HandPosture, default_thresholds, envelop_posture, success_indices

THESIS = Hand.thesis()
R = THESIS.r_tip_mm


def _col(shape, h):
    return Column.from_mu(section_from_height(shape, h), 0.7)


def _box_distance(p, lo, hi):
    """Point (..., 2) to box distance by clamping (0 inside)."""
    d = np.maximum(np.maximum(lo - p, 0.0), p - hi)
    return np.linalg.norm(d, axis=-1)


def _link_samples(pts, n=400):
    """(links, n, 2) points along every link's centre line."""
    t = np.linspace(0.0, 1.0, n)[None, :, None]
    return pts[:-1, None, :] + t * (pts[1:, None, :] - pts[:-1, None, :])


def test_box_segment_distance_analytic():
    lo, hi = np.array([-22.0, 0.0]), np.array([22.0, 10.0])
    seg = np.array([[[-10.0, -7.0], [10.0, -7.0]],  # under the face: 7
                    [[0.0, -5.0], [0.0, 5.0]],  # through the face: 0
                    [[0.0, 2.0], [1.0, 3.0]],  # inside: 0
                    [[30.0, -6.0], [40.0, -6.0]],  # off the corner (22, 0): 10
                    [[-30.0, 5.0], [-30.0, 50.0]]])  # beside the box: 8
    d = box_segment_distance(seg[:, 0], seg[:, 1], lo, hi)
    np.testing.assert_allclose(d, [7.0, 0.0, 0.0, 10.0, 8.0], atol=1e-12)


@pytest.mark.parametrize(
    ("shape", "h_mm", "theta_deg", "drop_frac"),
    [("circle", 8.0, 0.0, 0.0), ("circle", 12.0, 0.0, 0.3), ("circle", 20.0, 0.0, 0.1),
     ("hexagon", 10.0, 15.0, 0.2), ("rectangle", 8.0, 30.0, 0.0), ("triangle", 12.0, 45.0, 0.1)],
)
def test_no_ideal_posture_enters_the_palm_or_the_object(shape, h_mm, theta_deg, drop_frac):
    col = _col(shape, h_mm)
    pose = top_at_palm_pose(col.section, theta_deg, drop_mm=drop_frac * h_mm)
    post = envelop_posture(col, THESIS, object_pose=pose, n_samples=120)
    lo, hi = np.array([-22.0, 0.0]), np.array([22.0, PALM_THICKNESS_MM])
    blind = envelop_posture(col, THESIS, object_pose=pose, n_samples=120, avoid_palm=False)
    entered = False
    for f, q, qb in zip(THESIS.fingers, post.q_rad, blind.q_rad, strict=True):
        assert all(0.0 <= v <= math.radians(JOINT_LIMIT_DEG) + 1e-12 for v in q)
        links = _link_samples(joint_positions(f, np.asarray(q), z_palm_mm=0.0))
        # Links 2..m stay a link radius off the palm box (the proximal link is hinged on its edge).
        assert _box_distance(links[1:], lo, hi).min() >= R - 1e-6
        # Link 3 stays a link diameter off link 1 (they collide in the scene).
        d13 = np.linalg.norm(links[2][:, None, :] - links[0][None, :, :], axis=-1)
        assert d13.min() >= 2 * R - 1e-3
        if col.section.vertices_mm() is None:  # and no link enters the cylinder
            assert np.linalg.norm(links - pose.p_xz, axis=-1).min() >= h_mm / 2 + R - 1e-6
        blind_links = _link_samples(joint_positions(f, np.asarray(qb), z_palm_mm=0.0))
        entered |= bool(_box_distance(blind_links[1:], lo, hi).min() < R - 1e-3)
    assert entered  # these are the cases the palm-blind closing got wrong


@pytest.mark.parametrize("shape", ["circle", "hexagon", "rectangle", "triangle"])
def test_large_objects_keep_the_palm_blind_posture(shape):
    col = _col(shape, 32.0)
    pose = top_at_palm_pose(col.section, 15.0 if shape != "circle" else 0.0, drop_mm=3.2)
    a = envelop_posture(col, THESIS, object_pose=pose, n_samples=120)
    b = envelop_posture(col, THESIS, object_pose=pose, n_samples=120, avoid_palm=False)
    assert a.q_rad == b.q_rad


def test_analytic_box_hand_envelope_is_unchanged():
    # Palm 30 mm, links 25 + 20 mm, D_tip 10: q = (90, 90) deg makes link 1 vertical at x = -15,
    # link 2 horizontal at z = -25, both tangent to the 20 mm circle at (0, -10) on the palm.
    modes = ("compliant", "position")
    box = Hand(fingers=(Finger((25.0, 20.0), -1, -15.0, spcm_modes=modes),
                        Finger((25.0, 20.0), 1, 15.0, spcm_modes=modes)),
               d_tip_mm=10.0, l_r_mm=120.0, palm_width_mm=30.0, name="box")
    col = _col("circle", 20.0)
    post = envelop_posture(col, box, object_pose=ObjectPose(0.0, -10.0), n_samples=200)
    np.testing.assert_allclose(post.q_rad, [[math.pi / 2] * 2] * 2, atol=1e-6)





def test_small_cylinder_ideal_is_the_best_reachable_envelope():
    col = _col("circle", 8.0)
    pose = top_at_palm_pose(col.section, 0.0)
    post = envelop_posture(col, THESIS, object_pose=pose, n_samples=120)
    si = success_indices(post, pose, col, THESIS)
    # As good as an independent 5 deg grid search, up to what its tolerance of 0.05 mm of
    # penetration buys (a few 0.05 mm / H per link) ...
    assert si.I_a <= brute_force_best_i_a(col, pose, 5.0) + 0.01
    # ... and, with the palm in the way, no perfect envelope: I_a > 0.75 (the old I_ae).
    assert si.I_a > ENVELOPE_THRESHOLDS["circle"][0]
    assert si.I_b == pytest.approx(1.0)


def test_size_dependent_thresholds():
    for shape, (i_ae, i_be) in ENVELOPE_THRESHOLDS.items():
        assert default_thresholds(shape) == (i_ae, i_be)
        assert default_thresholds(shape, None) == (i_ae, i_be)
        # Large objects never touch the palm: today's per-shape thresholds.
        assert default_thresholds(shape, 32.0) == (i_ae, i_be)
        assert default_thresholds(shape, 60.0) == (i_ae, i_be)
        for h in (6.0, 9.0, 15.0, 26.0):
            t_ae, t_be = default_thresholds(shape, h)
            assert t_ae >= i_ae and t_be >= i_be
    rows = IDEAL_ENVELOPE_TABLE["circle"]
    h0, i_a0, _ = rows[1]
    expected = math.ceil((i_a0 + I_A_TOLERANCE) / 0.05 - 1e-9) * 0.05
    assert default_thresholds("circle", h0)[0] == pytest.approx(expected)
    assert default_thresholds("circle", 8.0)[0] > ENVELOPE_THRESHOLDS["circle"][0]
    # Interpolated between rows, so non-increasing where the table is.
    hs = np.linspace(rows[0][0], rows[-1][0], 50)
    assert np.all(np.diff([default_thresholds("circle", h)[0] for h in hs]) <= 1e-12)
    for bad in (0.0, -3.0, math.nan, math.inf):
        with pytest.raises(InvalidParameter, match="h_object_mm"):
            default_thresholds("circle", bad)
    assert default_thresholds("polygon5", 8.0) == (1.0, 1.6)


def test_envelop_posture_validation():
    col = _col("circle", 20.0)
    with pytest.raises(InvalidParameter, match="q_max_deg"):
        envelop_posture(col, THESIS, q_max_deg=0.0)
    with pytest.raises(InvalidParameter, match="n_samples"):
        envelop_posture(col, THESIS, n_samples=1)
    assert isinstance(envelop_posture(col, THESIS, n_samples=60), HandPosture)
