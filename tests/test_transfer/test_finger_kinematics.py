import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from transfer import Hand
from transfer.kinematics import joint_positions, link_directions, link_normals, point_jacobian

HAND = Hand.thesis()


def test_open_hand_tip_distance_is_l_r():
    q = np.zeros(3)
    left = joint_positions(HAND.fingers[0], q, z_palm_mm=100.0)[-1]
    right = joint_positions(HAND.fingers[1], q, z_palm_mm=100.0)[-1]
    assert right[0] - left[0] == pytest.approx(HAND.l_r_mm)
    assert left[1] == right[1] == pytest.approx(100.0)


def test_first_joint_at_90_deg_points_down():
    f = HAND.fingers[0]
    tip = joint_positions(f, np.array([np.pi / 2, 0, 0]), z_palm_mm=100.0)[-1]
    assert tip == pytest.approx([f.base_x_mm, 100.0 - f.length_mm])


def test_normals_are_unit_and_perpendicular():
    q = np.array([0.3, 0.8, 1.1])
    for f in HAND.fingers:
        u, n = link_directions(f, q), link_normals(f, q)
        np.testing.assert_allclose(np.linalg.norm(n, axis=-1), 1.0)
        np.testing.assert_allclose(np.sum(u * n, axis=-1), 0.0, atol=1e-12)


@settings(max_examples=40, deadline=None)
@given(
    q=st.lists(st.floats(-0.5, 2.5), min_size=3, max_size=3),
    link=st.integers(0, 2),
    s=st.floats(0.0, 25.0),
    off=st.floats(-5.0, 5.0),
    finger=st.integers(0, 2),
)
def test_point_jacobian_matches_finite_differences(q, link, s, off, finger):
    f = HAND.fingers[finger]
    q = np.array(q)

    def point(qq):
        pts = joint_positions(f, qq, z_palm_mm=0.0)
        return pts[link] + s * link_directions(f, qq)[link] + off * link_normals(f, qq)[link]

    eps = 1e-6
    fd = np.stack(
        [(point(q + eps * e) - point(q - eps * e)) / (2 * eps) for e in np.eye(3)], axis=1
    )
    np.testing.assert_allclose(point_jacobian(f, q, link, s, off), fd, atol=1e-5)
