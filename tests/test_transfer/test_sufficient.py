"""The sufficient lift condition (eq. 4.5-4.17) on the thesis model."""

import itertools
import math

import numpy as np
import pytest

from transfer import Circle, Column, Hand
from transfer.cones import span_vectors
from transfer.spcm import spcm_state
from transfer.sufficient import (
    G_M_PER_S2,
    sufficient_condition,
    total_force_eq416,
    vertical_force_combinations,
    vertical_force_per_k,
)

HAND = Hand.thesis()
COL = Column(Circle(20.0), alpha_deg=5.0)
STATE = spcm_state(HAND, COL, np.radians([0.0, 4.0, 10.0, 16.0, 40.0]))
SCALE = np.array([f.k_theta_scale for f in HAND.fingers])


def test_eq_4_16_equals_the_ridge_forces():
    """E V (I - N D^-1 S*) H^# tau_s is the sum of lambda_k v_k with lambda_k = tau / (J^t v_k)."""
    alpha = math.radians(12.0)
    d = 2  # dtheta_p = 10 deg
    jac = STATE.jac_mm[d]
    ridges = span_vectors(STATE.normal[d], alpha, 6)
    tau = -1e3 * 0.7 * SCALE * STATE.delta_theta_s_rad[d]
    rng = np.random.default_rng(3)
    for _ in range(10):
        choice = tuple(int(c) for c in rng.integers(0, 6, size=3))
        expected = sum(
            tau[i] / (jac[i] @ ridges[i, k]) * ridges[i, k] for i, k in enumerate(choice)
        )
        np.testing.assert_allclose(total_force_eq416(jac, ridges, tau, choice), expected, rtol=1e-9)


def test_worst_case_is_the_minimum_over_all_combinations():
    alpha = math.radians(8.0)
    per_k = vertical_force_per_k(STATE, HAND, alpha, n_faces=5)
    combos = vertical_force_combinations(STATE, HAND, alpha, n_faces=5)
    assert combos.shape == (5, 5**3)
    np.testing.assert_allclose(per_k[1:], np.nanmin(combos, axis=1)[1:], rtol=1e-12)
    # brute force with itertools for one column
    ridges = span_vectors(STATE.normal[3], alpha, 5)
    tau = -1e3 * SCALE * STATE.delta_theta_s_rad[3]
    totals = [
        sum(tau[i] / (STATE.jac_mm[3, i] @ ridges[i, k]) * ridges[i, k, 2] for i, k in enumerate(c))
        for c in itertools.product(range(5), repeat=3)
        if all(STATE.jac_mm[3, i] @ ridges[i, k] > 0 for i, k in enumerate(c))
    ]
    assert per_k[3] == pytest.approx(min(totals), rel=1e-12)


def test_frictionless_limit_is_the_normal_force():
    alpha = 1e-9
    fz = vertical_force_per_k(STATE, HAND, alpha, n_faces=8)
    n, jac = STATE.normal, STATE.jac_mm
    expected = np.sum(
        -1e3 * SCALE * STATE.delta_theta_s_rad * n[..., 2] / np.sum(jac * n, axis=-1), axis=-1
    )
    np.testing.assert_allclose(fz[1:], expected[1:], rtol=1e-6)
    assert fz[0] == 0.0  # no rotation, no torque, no force


def test_convergence_with_the_number_of_faces():
    """With a phase that misses the in-plane ridges the worst case converges to the circular cone's
    (attained in the finger plane, where the even-L cones have ridges)."""
    alpha = math.radians(10.0)
    exact = vertical_force_per_k(STATE, HAND, alpha, n_faces=64)[2]
    errors = []
    for n_faces in (3, 5, 9, 17, 33):
        fz = vertical_force_per_k(STATE, HAND, alpha, n_faces=n_faces, phase_rad=math.pi / n_faces)
        errors.append(abs(fz[2] - exact))
        assert fz[2] >= exact - 1e-12  # the inscribed cone is never more pessimistic
    assert all(a > b for a, b in zip(errors, errors[1:], strict=False))
    assert errors[-1] < 1e-2 * abs(exact)
    for n_faces in (4, 8, 16):  # even L has the in-plane ridges: exact already
        assert vertical_force_per_k(STATE, HAND, alpha, n_faces=n_faces)[2] == pytest.approx(exact)


def test_boundary_is_weight_over_worst_vertical_force():
    res = sufficient_condition(STATE, HAND, COL)
    weight = COL.mass_kg * G_M_PER_S2
    assert res.weight_N == pytest.approx(weight)
    d = 2
    assert res.k_theta_star_Nm_per_rad[d] == pytest.approx(weight / res.fz_per_k[d])
    k_star = res.k_theta_star_Nm_per_rad[d]
    lift = res.lift(np.array([0.99 * k_star, 1.01 * k_star]))
    assert not lift[0, d] and lift[1, d]
    assert math.isinf(res.k_theta_star_Nm_per_rad[0])  # dtheta_p = 0: nothing pushes
    assert math.isinf(res.k_theta_star_Nm_per_rad[4])  # 40 deg: the contact normal points down


def test_large_friction_has_no_solution():
    """alpha = 30 deg is wider than any contact normal's elevation: some ridge points down."""
    res = sufficient_condition(STATE, HAND, Column(Circle(20.0), alpha_deg=30.0))
    assert np.all(np.isinf(res.k_theta_star_Nm_per_rad))
