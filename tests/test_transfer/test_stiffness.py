"""Stiffness sensing (Sec. 4.4, eq. 4.37-4.48) against known contact stiffness matrices."""

import math

import numpy as np
import pytest

from transfer import Hand, InvalidParameter
from transfer.kinematics import point_jacobian
from transfer.stiffness import equilibrium_contact, estimate_stiffness, stiffness_from_displacements

COUPLED = np.array([[1.0, 0.5, 0.8], [0.5, 1.0, 0.5], [0.8, 0.5, 1.0]])


@pytest.mark.parametrize("theta2_deg", [0.0, 25.0])
def test_equilibrium_contact_from_joint_torques(theta2_deg):
    """A normal force f_n on the inner side of link 2 at l* from joint 2: recover l* and p*."""
    l1, d_link, l_star, f_n = 40.0, 5.0, 12.0, 1.5
    th1, th2 = math.radians(30.0), math.radians(theta2_deg)
    a2 = th1 + th2
    joint2 = l1 * np.array([math.cos(th1), math.sin(th1)])
    u2 = np.array([math.cos(a2), math.sin(a2)])
    n2 = np.array([-math.sin(a2), math.cos(a2)])  # inner side (CCW normal)
    p = joint2 + l_star * u2 + d_link * n2
    force = -f_n * n2  # the object pushes the finger back along the normal

    def cross(a, b):
        return a[0] * b[1] - a[1] * b[0]

    tau2 = -cross(p - joint2, force)  # joint torques balancing the contact force
    tau1 = -cross(p, force)
    res = equilibrium_contact((tau1, tau2), (th1, th2), l1_mm=l1, d_link_mm=d_link)
    assert res.l_star_mm == pytest.approx(l_star)
    assert res.f_n_N == pytest.approx(f_n)
    np.testing.assert_allclose(res.point_mm, p, atol=1e-12)


def test_equilibrium_contact_errors():
    with pytest.raises(InvalidParameter, match="no normal contact force"):
        equilibrium_contact((1.0, 1.0), (0.0, 0.0), l1_mm=40.0, d_link_mm=5.0)
    with pytest.raises(InvalidParameter, match="outside link 2"):
        equilibrium_contact((10.0, -1.0), (0.0, 0.0), l1_mm=40.0, d_link_mm=5.0)


def _finger_jacobian():
    """A 3-D fingertip Jacobian: the planar thesis finger plus a spread (abduction) axis."""
    finger = Hand.thesis().fingers[0]
    q = np.radians([60.0, 30.0, 20.0])
    planar = point_jacobian(finger, q, 2, finger.link_lengths_mm[2])  # (2, 3) in (x, z)
    jac = np.zeros((3, 3))
    jac[0], jac[2] = planar[0], planar[1]
    jac[1] = [-20.0, 40.0, 25.0]  # sideways motion from the abduction of the joints
    return jac


def _push_data(kp, jac, directions, rng=None, noise=0.0, step_mm=0.5):
    dp = step_mm * directions / np.linalg.norm(directions, axis=1, keepdims=True)
    dth = np.linalg.solve(jac, dp.T).T  # eq. 4.43
    dtau = (jac.T @ (kp @ dp.T)).T  # eq. 4.41 + 4.42
    if noise:
        dth = dth + rng.normal(scale=noise * np.abs(dth).mean(), size=dth.shape)
        dtau = dtau + rng.normal(scale=noise * np.abs(dtau).mean(), size=dtau.shape)
    return dth, dtau


DIRS = np.array(
    [[1, 0, 0], [0, 1, 0], [0, 0, 1], [1, 1, 0], [0, 1, 1], [1, 0, 1], [1, 1, 1], [-1, 1, 0]],
    dtype=float,
)


@pytest.mark.parametrize(
    "kp", [np.diag([100.0, 100.0, 100.0]), np.diag([10.0, 2.0, 5.0]), 1.0 * COUPLED, 0.5 * COUPLED]
)
@pytest.mark.parametrize("r", [3, 8])
def test_exact_recovery_without_noise(kp, r):
    jac = _finger_jacobian()
    dth, dtau = _push_data(kp, jac, DIRS[:r])
    np.testing.assert_allclose(estimate_stiffness(dth, dtau, jac), kp, rtol=1e-9, atol=1e-12)


def test_error_grows_gracefully_with_noise():
    kp = 1.0 * COUPLED
    jac = _finger_jacobian()
    levels = [0.0, 0.001, 0.01, 0.05]
    errors = []
    for noise in levels:
        trials = []
        for seed in range(20):
            rng = np.random.default_rng(seed)
            dth, dtau = _push_data(kp, jac, DIRS, rng=rng, noise=noise)
            est = estimate_stiffness(dth, dtau, jac)
            trials.append(np.linalg.norm(est - kp) / np.linalg.norm(kp))
        errors.append(float(np.mean(trials)))
    assert errors[0] < 1e-12
    assert errors[1] < errors[2] < errors[3]
    gain = [err / noise for noise, err in zip(levels[1:], errors[1:], strict=True)]
    assert max(gain) < 2.0 * min(gain)  # linear in the noise level: no blow-up
    assert errors[1] < 0.05  # 0.1 % measurement noise -> a few % stiffness error


def test_degenerate_push_directions_are_rejected():
    jac = _finger_jacobian()
    kp = np.eye(3)
    with pytest.raises(InvalidParameter, match="r >= 3"):
        estimate_stiffness(*_push_data(kp, jac, DIRS[:2]), jac)
    collinear = np.array([[1.0, 0, 0], [2.0, 0, 0], [-1.0, 0, 0], [3.0, 0, 0]])
    with pytest.raises(InvalidParameter, match="do not span"):
        estimate_stiffness(*_push_data(kp, jac, collinear), jac)
    coplanar = np.array([[1.0, 0, 0], [0, 1.0, 0], [1.0, 1.0, 1e-6]])
    with pytest.raises(InvalidParameter, match="do not span"):
        stiffness_from_displacements(coplanar, coplanar)
    with pytest.raises(InvalidParameter, match="singular"):
        estimate_stiffness(np.eye(3), np.eye(3), np.diag([1.0, 1.0, 0.0]))
