"""The sufficient lift condition with L-faced polyhedral friction cones (dissertation Sec. 4.2.2,
eq. 4.5-4.17).

With the object fixed, SPCM{K_theta, dtheta_p} gives compliant-joint torques ``tau_si = -k_theta_i
dtheta_si`` (:mod:`transfer.spcm`). Each contact force lies in its friction cone, approximated by L
ridge vectors (:func:`transfer.cones.span_vectors`), and must produce ``tau_si`` (eq. 4.8). The
boundary of the set of total forces is reached when every contact force lies on one ridge (eq.
4.13-4.14): ``f_ci = lambda_i^k v_i^k`` with ``lambda_i^k = tau_si / (J_i^t v_i^k)``; only ridges
with ``lambda >= 0`` (pushing, ineq. 4.13) are admissible. The object is guaranteed to lift iff
``c_z^t f_o - m_B g > 0`` for **every** admissible combination (eq. 4.17), ``f_o = sum_i f_ci`` (eq.
4.16; :func:`total_force_eq416` evaluates eq. 4.16 literally and is used to check the closed form).

Linearity: for a fixed ``dtheta_p`` the geometry is fixed and ``tau_s`` is proportional to k_theta
(k_theta_i = k_theta_scale_i k_theta), so ``min over combinations of c_z^t f_o = k_theta * F_z``
with ``F_z`` [N per N m/rad] one number per dtheta_p, and the boundary is

    k_theta*(dtheta_p) = m_B g / F_z   (F_z > 0; no solution, k_theta* = inf, otherwise).

The minimum over the L^n combinations of a sum of per-finger terms is the sum of the per-finger
minima (:func:`vertical_force_per_k`); :func:`vertical_force_combinations` enumerates every
combination (vectorised) and is kept to show the equivalence.

Choices: a finger whose compliant joint is not deflected towards the object (``tau_si <= 0``) exerts
no force (it would have to pull). Following the thesis, only the ridge points are examined; when
some ridges give ``J_i^t v <= 0`` the set of admissible forces of that finger is unbounded and the
thesis' vertex test does not look at its unbounded directions.

Units: torques [N mm] internally, Jacobians [mm/rad], forces [N], g = 9.81 m/s^2.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from transfer.column import Column
from transfer.cones import span_vectors
from transfer.hand import Hand
from transfer.spcm import SPCMState

G_M_PER_S2 = 9.81


def _finger_terms(
    state: SPCMState, hand: Hand, alpha_rad: float, n_faces: int, phase_rad: float
) -> np.ndarray:
    """(D, n, L) vertical force of each ridge per unit k_theta [N/(N m/rad)]; inf: inadmissible."""
    v = span_vectors(state.normal, alpha_rad, n_faces, phase_rad=phase_rad)  # (D, n, L, 3)
    jtv = np.einsum("dnc,dnlc->dnl", state.jac_mm, v)
    scale = np.array([f.k_theta_scale for f in hand.fingers])
    tau_per_k = -1e3 * scale * state.delta_theta_s_rad  # (D, n) [N mm per N m/rad]
    with np.errstate(divide="ignore", invalid="ignore"):
        lam = tau_per_k[..., None] / jtv
    admissible = (jtv > 0) & (lam >= 0)
    terms = np.where(admissible, lam * v[..., 2], np.inf)
    pushing = tau_per_k > 0
    terms = np.where(pushing[..., None], terms, 0.0)  # no push -> no force
    return np.where(np.isnan(tau_per_k)[..., None], np.nan, terms)


def vertical_force_per_k(
    state: SPCMState,
    hand: Hand,
    alpha_rad: float,
    /,
    *,
    n_faces: int = 8,
    phase_rad: float = 0.0,
) -> np.ndarray:
    """Worst-case vertical total force per unit k_theta, ``F_z`` (D,) [N per N m/rad].

    ``-inf`` where some pushing finger has no admissible ridge; NaN where the SPCM state is invalid.
    """
    terms = _finger_terms(state, hand, alpha_rad, n_faces, phase_rad)
    per_finger = np.min(terms, axis=-1)
    per_finger = np.where(np.isinf(per_finger), -np.inf, per_finger)
    return np.sum(per_finger, axis=-1)


def vertical_force_combinations(
    state: SPCMState,
    hand: Hand,
    alpha_rad: float,
    /,
    *,
    n_faces: int = 8,
    phase_rad: float = 0.0,
) -> np.ndarray:
    """``c_z^t f_o`` per unit k_theta for every ridge combination (D, L^n); NaN = inadmissible."""
    terms = _finger_terms(state, hand, alpha_rad, n_faces, phase_rad)
    n = terms.shape[1]
    total = np.zeros(terms.shape[:1] + (n_faces,) * n)
    for i in range(n):
        shape = [terms.shape[0]] + [1] * n
        shape[1 + i] = n_faces
        total = total + terms[:, i, :].reshape(shape)
    total = total.reshape(terms.shape[0], -1)
    return np.where(np.isinf(total), np.nan, total)


def total_force_eq416(
    jac_mm: np.ndarray, ridges: np.ndarray, tau_Nmm: np.ndarray, choice: tuple[int, ...], /
) -> np.ndarray:
    """Total force ``f_o = E V (I - N D^-1 S*) H^# tau_s`` for one ridge combination (eq. 4.16).

    A literal (unvectorised) evaluation of eq. 4.10-4.16, used to check the closed form.

    Args:
        jac_mm: (n, 3) J_i [mm/rad].
        ridges: (n, L, 3) span vectors.
        tau_Nmm: (n,) compliant joint torques [N mm].
        choice: The ridge index k_i of every contact.

    Returns:
        (3,) total force [N].
    """
    n, n_faces, _ = ridges.shape
    big_v = np.zeros((3 * n, n_faces * n))
    big_h = np.zeros((n, n_faces * n))
    s_star = np.zeros((n * (n_faces - 1), n_faces * n))
    for i in range(n):
        vi = ridges[i].T  # (3, L)
        big_v[3 * i : 3 * i + 3, n_faces * i : n_faces * (i + 1)] = vi
        big_h[i, n_faces * i : n_faces * (i + 1)] = jac_mm[i] @ vi
        others = [k for k in range(n_faces) if k != choice[i]]
        for row, k in enumerate(others):
            s_star[(n_faces - 1) * i + row, n_faces * i + k] = 1.0
    h_pinv = np.linalg.pinv(big_h)
    # N: a full-rank basis of the null space of H (Ln x (L-1)n).
    _, sv, vt = np.linalg.svd(big_h)
    null = vt[np.sum(sv > 1e-12 * sv.max()) :].T
    d = s_star @ null
    proj = np.eye(n_faces * n) - null @ np.linalg.solve(d, s_star)
    e = np.tile(np.eye(3), (1, n))
    return e @ big_v @ proj @ h_pinv @ np.asarray(tau_Nmm, dtype=float)


@dataclass(frozen=True)
class SufficientResult:
    """The sufficient condition along a batch of dtheta_p.

    Attributes:
        delta_theta_p_rad: (D,) [rad].
        fz_per_k: (D,) worst-case vertical force per unit k_theta [N per N m/rad].
        k_theta_star_Nm_per_rad: (D,) boundary k_theta* [N m/rad]; inf = no solution.
        weight_N: m_B g [N].
    """

    delta_theta_p_rad: np.ndarray
    fz_per_k: np.ndarray
    k_theta_star_Nm_per_rad: np.ndarray
    weight_N: float

    def lift(self, k_theta_Nm_per_rad: np.ndarray, /) -> np.ndarray:
        """(K, D) True where ``k_theta * F_z - m_B g > 0`` (eq. 4.17)."""
        k = np.asarray(k_theta_Nm_per_rad, dtype=float)[:, None]
        fz = np.nan_to_num(self.fz_per_k, nan=-np.inf)
        with np.errstate(invalid="ignore"):
            return k * fz - self.weight_N > 0


def sufficient_condition(
    state: SPCMState,
    hand: Hand,
    column: Column,
    /,
    *,
    n_faces: int = 8,
    phase_rad: float = 0.0,
) -> SufficientResult:
    """Evaluate eq. 4.17 for every dtheta_p of ``state``.

    Args:
        state: SPCM geometry (:func:`transfer.spcm.spcm_state`).
        hand: The hand (k_theta scales).
        column: The object (friction angle, mass).
        n_faces: L, faces of the polyhedral cones.
        phase_rad: Angle of the first ridge (:func:`transfer.cones.span_vectors`).

    Returns:
        The :class:`SufficientResult`.
    """
    fz = vertical_force_per_k(
        state, hand, math.radians(column.alpha_deg), n_faces=n_faces, phase_rad=phase_rad
    )
    weight = column.mass_kg * G_M_PER_S2
    with np.errstate(divide="ignore", invalid="ignore"):
        k_star = np.where(fz > 0, weight / np.where(fz > 0, fz, 1.0), np.inf)
    return SufficientResult(
        delta_theta_p_rad=state.delta_theta_p_rad,
        fz_per_k=fz,
        k_theta_star_Nm_per_rad=k_star,
        weight_N=weight,
    )


__all__ = [
    "G_M_PER_S2",
    "SufficientResult",
    "sufficient_condition",
    "total_force_eq416",
    "vertical_force_combinations",
    "vertical_force_per_k",
]
