"""Contact stiffness model (eq. 4.18-4.36) against literal full-matrix formulas and limits."""

import math

import numpy as np
import pytest

from transfer.cones import boundary_projector, in_cone
from transfer.csm import (
    CSMInputs,
    CSMOptions,
    contact_maps,
    csm_lift,
    grasp_matrix_t,
    solve_csm,
)
from transfer.exceptions import InvalidParameter

WEIGHT = 0.04 * 9.81


def test_grasp_matrix_of_hand_computed_contacts():
    r = np.array([[10.0, 0.0, 0.0], [0.0, 20.0, -5.0]])
    gt = grasp_matrix_t(r)
    assert gt.shape == (6, 6)
    f = np.array([0.0, 0.0, 1.0, 2.0, 0.0, 0.0])
    # contact 1: F = (0, 0, 1) at x = 10 -> moment (0, -10, 0);
    # contact 2: F = (2, 0, 0) at (0, 20, -5) -> moment r x F = (0, -10, -40)
    np.testing.assert_allclose(gt @ f, [2.0, 0.0, 1.0, 0.0, -20.0, -40.0])
    dx = np.array([1.0, 2.0, 3.0, 0.1, -0.2, 0.3])
    g = contact_maps(r)
    for i in range(2):  # G_i dx = dp + domega x r_i
        np.testing.assert_allclose(g[i] @ dx, dx[:3] + np.cross(dx[3:], r[i]))


def _random_cell(rng, kp_scale=100.0):
    n = 3
    r = rng.normal(scale=10.0, size=(n, 3))
    r[:, 1] = [0.0, -20.0, 20.0]
    jac = rng.normal(scale=50.0, size=(n, 3))
    jac[:, 1] = 0.0
    a = rng.normal(size=(3, 3))
    kp = kp_scale * (a @ a.T / 3 + np.eye(3))
    normal = rng.normal(size=(n, 3))
    normal /= np.linalg.norm(normal, axis=-1, keepdims=True)
    k_theta = rng.uniform(100.0, 3000.0, size=n)
    tau = rng.uniform(10.0, 200.0, size=n)
    return r, jac, kp, normal, k_theta, tau


def _inputs(r, jac, kp, normal, k_theta, tau):
    return CSMInputs(
        g_blocks=contact_maps(r)[None],
        jac_mm=jac[None],
        normal=normal[None],
        kp_N_per_mm=np.broadcast_to(kp, (3, 3, 3)),
        k_theta_Nmm=k_theta[None],
        tau_bias_Nmm=tau[None],
    )


def _literal(r, jac, kp, k_theta, tau, w_ext, u=None):
    n = len(tau)
    g_t = grasp_matrix_t(r)
    big_j = np.zeros((3 * n, n))
    for i in range(n):
        big_j[3 * i : 3 * i + 3, i] = jac[i]
    big_kp = np.kron(np.eye(n), kp)
    ukp = big_kp if u is None else u @ big_kp
    k_te = np.diag(k_theta) + big_j.T @ ukp @ big_j  # eq. 4.25
    k_pe = ukp @ (np.eye(3 * n) - big_j @ np.linalg.inv(k_te) @ big_j.T @ ukp)  # eq. 4.26
    f_bias = ukp @ big_j @ np.linalg.inv(k_te) @ tau
    m = g_t @ k_pe @ g_t.T
    dx = np.linalg.solve(m, w_ext + g_t @ f_bias)  # eq. 4.28
    return -k_pe @ g_t.T @ dx + f_bias, dx  # eq. 4.29


@pytest.mark.parametrize("seed", range(5))
def test_batched_solution_equals_the_literal_equations(seed):
    rng = np.random.default_rng(seed)
    r, jac, kp, normal, k_theta, tau = _random_cell(rng)
    sol = solve_csm(_inputs(r, jac, kp, normal, k_theta, tau), WEIGHT)
    for f_ez in (0.0, 0.7):
        w = np.array([0.0, 0.0, -(WEIGHT + f_ez), 0.0, 0.0, 0.0])
        f_lit, dx_lit = _literal(r, jac, kp, k_theta, tau, w)
        np.testing.assert_allclose(
            (sol.f0 + f_ez * sol.f1)[0].ravel(), f_lit, rtol=1e-8, atol=1e-10
        )
        np.testing.assert_allclose((sol.x0 + f_ez * sol.x1)[0], dx_lit, rtol=1e-8, atol=1e-12)
        # eq. 4.5: the object is balanced, W_ext = -G^t f_c
        np.testing.assert_allclose(grasp_matrix_t(r) @ f_lit, -w, atol=1e-9)


def test_projected_solution_equals_the_literal_equations():
    rng = np.random.default_rng(7)
    r, jac, kp, normal, k_theta, tau = _random_cell(rng)
    sol = solve_csm(_inputs(r, jac, kp, normal, k_theta, tau), WEIGHT)
    alpha = math.radians(5.0)
    proj = np.stack([np.eye(3), boundary_projector(sol.f0[0, 1], normal[1], alpha), np.eye(3)])
    hat = solve_csm(_inputs(r, jac, kp, normal, k_theta, tau), WEIGHT, projector=proj[None])
    u = np.zeros((9, 9))
    for i in range(3):
        u[3 * i : 3 * i + 3, 3 * i : 3 * i + 3] = proj[i]
    w = np.array([0.0, 0.0, -WEIGHT, 0.0, 0.0, 0.0])
    f_lit, _ = _literal(r, jac, kp, k_theta, tau, w, u=u)  # eq. 4.36 (one contact projected)
    np.testing.assert_allclose(hat.f0[0].ravel(), f_lit, rtol=1e-6, atol=1e-8)
    e = f_lit[3:6] / np.linalg.norm(f_lit[3:6])
    assert abs(abs(e @ normal[1]) - math.cos(alpha)) < 1e-9  # on the cone boundary direction


def test_rigid_contact_limit():
    """For K_P -> infinity, eq. 4.29 tends to the rigid solution [-G^t; J^t] f = [W; tau_bias]."""
    rng = np.random.default_rng(11)
    r, jac, kp, normal, k_theta, tau = _random_cell(rng)
    n = 3
    big_jt = np.zeros((n, 3 * n))
    for i in range(n):
        big_jt[i, 3 * i : 3 * i + 3] = jac[i]
    w = np.array([0.0, 0.0, -WEIGHT, 0.0, 0.0, 0.0])
    rigid = np.linalg.solve(np.vstack([-grasp_matrix_t(r), big_jt]), np.concatenate([w, tau]))
    errors = []
    for scale in (1e2, 1e4, 1e6):
        sol = solve_csm(_inputs(r, jac, kp * scale, normal, k_theta, tau), WEIGHT)
        errors.append(np.linalg.norm(sol.f0[0].ravel() - rigid) / np.linalg.norm(rigid))
    assert errors[0] > errors[1] > errors[2]
    assert errors[-1] < 1e-4


def _symmetric_cell(elevation_deg, k_theta=1500.0, tau=150.0):
    """A symmetric three-finger grasp of a cylinder of radius 10 (finger 1 left, 2 and 3 right)."""
    e = math.radians(elevation_deg)
    n_left = np.array([math.cos(e), 0.0, math.sin(e)])
    n_right = np.array([-math.cos(e), 0.0, math.sin(e)])
    normal = np.stack([n_left, n_right, n_right])
    r = -10.0 * normal + np.array([[0, 0, 0], [0, -20, 0], [0, 20, 0]])
    lever = 85.0
    jac = np.stack([lever * n_left, lever * n_right, lever * n_right])  # pushes along the normal
    k = np.array([k_theta, k_theta / 2, k_theta / 2])
    return r, jac, normal, k, np.array([tau, tau / 2, tau / 2])


def test_frictionless_limit_matches_the_normal_force_balance():
    """alpha -> 0: all three contacts slide, forces along the normals; the object lifts iff the
    normal forces' vertical sum, tau / (J^t n) * n_z summed, exceeds the weight."""
    alpha = math.radians(0.01)
    for elevation, tau in ((15.0, 40.0), (15.0, 70.0), (-5.0, 200.0)):
        r, jac, normal, k, taus = _symmetric_cell(elevation, tau=tau)
        jac = jac + np.array([0.0, 0.0, 20.0])  # J not along n: f_bias leaves the cone
        inputs = _inputs(r, jac, 1e4 * np.eye(3), normal, k, taus)
        res = csm_lift(inputs, alpha, WEIGHT, CSMOptions(n_f_ez=3))
        fz = np.sum(taus / np.sum(jac * normal, -1) * normal[:, 2])
        assert bool(res.lift[0]) == (fz > WEIGHT * 1.001), (elevation, tau, fz)


def test_step_one_lifts_a_squeezed_object():
    r, jac, normal, k, taus = _symmetric_cell(20.0, tau=300.0)
    res = csm_lift(_inputs(r, jac, 100 * np.eye(3), normal, k, taus), math.radians(30.0), WEIGHT)
    assert res.lift[0] and res.step[0] == 1 and res.f_ez_star_N[0] > 0
    r, jac, normal, k, taus = _symmetric_cell(20.0, tau=1.0)  # far too weak to lift 40 g
    res = csm_lift(_inputs(r, jac, 100 * np.eye(3), normal, k, taus), math.radians(30.0), WEIGHT)
    assert not res.lift[0] and res.f_ez_star_N[0] < 0


def test_in_cone_check_of_projected_forces():
    alpha = math.radians(5.0)
    n = np.array([1.0, 0.0, 0.0])
    e = boundary_projector(np.array([1.0, 0.0, 1.0]), n, alpha) @ np.array([1.0, 0.0, 1.0])
    assert in_cone(e, n, alpha, rel_tol=1e-7) and not in_cone(-e, n, alpha, rel_tol=1e-7)


def test_options_are_validated():
    with pytest.raises(InvalidParameter, match="f_ez_max_N"):
        CSMOptions(f_ez_max_N=-1.0)
    with pytest.raises(InvalidParameter, match="n_f_ez"):
        CSMOptions(n_f_ez=0)
    np.testing.assert_allclose(CSMOptions(f_ez_max_N=2.0, n_f_ez=3).samples(), [0.0, 1.0, 2.0])
