"""SPCM geometry (eq. 4.1-4.4): contact constraint, start posture, Jacobians vs finite
differences."""

import math

import numpy as np
import pytest

from transfer import Circle, Column, Hand, InvalidObject, InvalidParameter, Rectangle
from transfer.kinematics import joint_positions, link_directions, link_normals, point_jacobian
from transfer.spcm import StartPosture, spcm_state, start_posture

HAND = Hand.thesis()


def col(h_mm=20.0, alpha=5.0):
    return Column(Circle(h_mm), alpha_deg=alpha)


@pytest.mark.parametrize("h_mm", [10.0, 20.0, 30.0])
def test_start_posture_touches_at_theta_btm_with_the_fingertip(h_mm):
    st = spcm_state(HAND, col(h_mm), np.array([0.0]))
    big_r, r = h_mm / 2, HAND.r_tip_mm
    theta_btm = math.asin((big_r - r) / (big_r + r))
    assert st.valid.all() and st.on_tip.all()
    np.testing.assert_allclose(st.tip_z_mm, r, atol=1e-7)  # the fingertip rests on the table
    np.testing.assert_allclose(np.arcsin(st.normal[..., 2]), theta_btm, atol=1e-7)
    # the finger's outward normal points into the object: towards +x for the left finger
    assert st.normal[0, 0, 0] > 0 and np.all(st.normal[0, 1:, 0] < 0)
    np.testing.assert_allclose(st.delta_theta_s_rad, 0.0, atol=1e-12)


def test_explicit_position_angle_is_used():
    p = start_posture(HAND, col(), StartPosture(position_deg=15.0))
    np.testing.assert_allclose(np.degrees(p.q_rad[:, 2]), 15.0)


def test_contact_constraint_holds_along_the_motion():
    dtp = np.radians(np.linspace(0.0, 30.0, 7))
    st = spcm_state(HAND, col(), dtp)
    assert st.valid.all()
    p = st.posture
    centre = np.array([p.object_center_xz_mm[0], p.object_center_xz_mm[1]])
    dist = np.linalg.norm(st.contact_mm[..., [0, 2]] - centre, axis=-1)
    np.testing.assert_allclose(dist, p.object_radius_mm, atol=1e-7)
    # the position joint turned by dtheta_p, the compliant joint yields (extends) so tau_s > 0
    np.testing.assert_allclose(
        st.q_rad[:, :, 2] - p.q_rad[:, 2], np.broadcast_to(dtp[:, None], (7, 3))
    )
    assert np.all(st.delta_theta_s_rad[1:] < 0)
    assert np.all(st.tau_s_Nmm(1.0, HAND)[1:] > 0)
    np.testing.assert_allclose(
        st.tau_s_Nmm(2.0, HAND)[:, 1], -1e3 * 2.0 * 0.5 * st.delta_theta_s_rad[:, 1]
    )


def test_small_rotation_matches_the_linearised_constraint():
    """d theta_s / d theta_p = -(n . J_p) / (n . J_s) for the fingertip centre on the circle."""
    eps = np.radians(0.01)
    st0 = spcm_state(HAND, col(), np.array([0.0]))
    st = spcm_state(HAND, col(), np.array([eps]))
    for i, finger in enumerate(HAND.fingers):
        q = st0.q_rad[0, i]
        jac = point_jacobian(finger, q, 2, finger.link_lengths_mm[2])  # fingertip centre
        n = st0.normal[0, i, [0, 2]]
        expected = -(n @ jac[:, 2]) / (n @ jac[:, 0]) * eps
        assert st.delta_theta_s_rad[0, i] == pytest.approx(expected, rel=2e-3)


@pytest.mark.parametrize("dtp_deg", [0.0, 8.0, 20.0])
def test_contact_jacobian_matches_finite_differences(dtp_deg):
    st = spcm_state(HAND, col(), np.radians([dtp_deg]))
    z = st.posture.z_palm_mm
    for i, finger in enumerate(HAND.fingers):
        q = st.q_rad[0, i]
        pts = joint_positions(finger, q, z_palm_mm=z)
        u, n = link_directions(finger, q)[2], link_normals(finger, q)[2]
        c = st.contact_mm[0, i, [0, 2]] - pts[2]
        a, b = c @ u, c @ n  # the contact point's coordinates in the last link's frame

        def point(qq, a=a, b=b, finger=finger):
            p = joint_positions(finger, qq, z_palm_mm=z)[2]
            return p + a * link_directions(finger, qq)[2] + b * link_normals(finger, qq)[2]

        h = 1e-6
        e = np.eye(3)[finger.compliant_joint]
        fd = (point(q + h * e) - point(q - h * e)) / (2 * h)
        np.testing.assert_allclose(st.jac_mm[0, i, [0, 2]], fd, atol=1e-5)
        assert st.jac_mm[0, i, 1] == 0.0  # a force along the object axis makes no joint torque


def test_single_finger_torque_is_the_hand_computed_moment():
    """tau = J^t f: a horizontal force on the object of 1 N at the contact gives a moment equal to
    the contact's depth below the compliant joint (the lever arm), with the flexion sign."""
    st = spcm_state(HAND, col(), np.radians([10.0]))
    z = st.posture.z_palm_mm
    for i, finger in enumerate(HAND.fingers):
        depth = z - st.contact_mm[0, i, 2]
        inward = np.array([-finger.side, 0.0, 0.0])  # pushing the object towards the palm centre
        assert st.jac_mm[0, i] @ inward == pytest.approx(depth, rel=1e-12)
        up = np.array([0.0, 0.0, 1.0])
        offset = st.contact_mm[0, i, 0] - finger.base_x_mm
        assert st.jac_mm[0, i] @ up == pytest.approx(-finger.side * offset, rel=1e-12)


def test_errors():
    with pytest.raises(InvalidObject, match="circular"):
        spcm_state(HAND, Column(Rectangle(20, 20), alpha_deg=5), np.array([0.0]))
    with pytest.raises(InvalidParameter, match="delta_theta_p_rad"):
        spcm_state(HAND, col(), np.array([np.nan]))
    with pytest.raises(InvalidParameter, match="tip_tilt_deg"):
        StartPosture(tip_tilt_deg=0.0)
