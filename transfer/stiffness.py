"""Detecting the contact stiffness of an object by active sensing (dissertation Sec. 4.4,
eq. 4.37-4.48).

Two steps:

1. :func:`equilibrium_contact`: the equilibrium contact point ``p*`` on the inner side of link 2
   from the joint torques (eq. 4.37-4.40). In the finger's own plane (base joint at the origin, x
   along ``theta = 0``, angles CCW), a normal force ``f_n`` at distance ``l*`` from joint 2 along
   link 2 and ``d_link`` (half the link width) off its axis gives ``tau_2 = l* f_n`` and ``tau_1 =
   (l_1 cos(theta_2) + l*) f_n`` (the thesis writes the straight finger, ``theta_2 = 0``), so ``f_n
   = (tau_1 - tau_2) / (l_1 cos theta_2)``, ``l* = tau_2 / f_n`` and (eq. 4.39-4.40, with the link-2
   angle ``theta_1 + theta_2``) ``p* = l_1 (cos th1, sin th1) + sqrt(l*^2 + d^2) (cos, sin)(th1 +
   th2 + atan(d / l*))``.
2. :func:`estimate_stiffness`: ``r >= 3`` small push-in motions of the fingertip from ``p*``; each
   gives joint-angle and joint-torque increments, mapped to ``dp = J dtheta`` (eq. 4.43) and ``df =
   J^-t dtau`` (eq. 4.42); all nine entries of ``K_Pi`` follow from ``df = K_Pi dp`` (eq. 4.41,
   4.44-4.46) by least squares over the stacked ``F_ci = A_k K_Psi`` (eq. 4.47-4.48).

The push directions must span 3-D space: fewer than 3 motions, or directions that are (nearly)
coplanar or collinear, leave ``A_k^t A_k`` singular and raise :class:`InvalidParameter`.

Units: lengths [mm], angles [rad], torques [N mm], forces [N], stiffness [N/mm].
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from transfer.exceptions import InvalidParameter


@dataclass(frozen=True)
class EquilibriumContact:
    """Result of :func:`equilibrium_contact`.

    Attributes:
        point_mm: (2,) p* in the finger plane [mm].
        l_star_mm: Distance of the contact from joint 2 along link 2 [mm].
        f_n_N: Normal contact force [N].
    """

    point_mm: np.ndarray
    l_star_mm: float
    f_n_N: float


def equilibrium_contact(
    tau_Nmm: tuple[float, float],
    theta_rad: tuple[float, float],
    /,
    *,
    l1_mm: float,
    d_link_mm: float,
) -> EquilibriumContact:
    """The equilibrium contact point from the joint torques (eq. 4.37-4.40).

    Args:
        tau_Nmm: ``(tau_1*, tau_2*)`` joint torques in equilibrium [N mm].
        theta_rad: ``(theta_1*, theta_2*)`` joint angles [rad] (theta_2 relative to link 1).
        l1_mm: Length of link 1 [mm].
        d_link_mm: Half of the link width [mm].

    Returns:
        The :class:`EquilibriumContact`.

    Raises:
        InvalidParameter: non-positive ``l1_mm``, negative ``d_link_mm``, no normal force or a
            contact outside link 2 (``l* <= 0``).
    """
    tau1, tau2 = (float(v) for v in tau_Nmm)
    th1, th2 = (float(v) for v in theta_rad)
    if not (math.isfinite(l1_mm) and l1_mm > 0):
        raise InvalidParameter(f"`l1_mm` must be positive, got {l1_mm!r}")
    if not (math.isfinite(d_link_mm) and d_link_mm >= 0):
        raise InvalidParameter(f"`d_link_mm` must be >= 0, got {d_link_mm!r}")
    lever = l1_mm * math.cos(th2)
    if abs(lever) < 1e-9:
        raise InvalidParameter(f"link 2 is perpendicular to link 1 (theta_2 = {th2!r} rad)")
    f_n = (tau1 - tau2) / lever
    if not (math.isfinite(f_n) and abs(f_n) > 1e-12):
        raise InvalidParameter(f"no normal contact force: tau_1 - tau_2 = {tau1 - tau2!r} N mm")
    l_star = tau2 / f_n
    if not l_star > 0:
        raise InvalidParameter(
            f"the torques put the contact outside link 2 (l* = {l_star:.3g} mm); expected l* > 0"
        )
    reach = math.hypot(l_star, d_link_mm)
    ang = th1 + th2 + math.atan2(d_link_mm, l_star)
    point = np.array(
        [
            l1_mm * math.cos(th1) + reach * math.cos(ang),
            l1_mm * math.sin(th1) + reach * math.sin(ang),
        ]
    )
    return EquilibriumContact(point_mm=point, l_star_mm=l_star, f_n_N=f_n)


def stiffness_from_displacements(
    delta_p_mm: np.ndarray, delta_f_N: np.ndarray, /, *, min_conditioning: float = 1e-3
) -> np.ndarray:
    """Least-squares ``K_Pi`` from ``r`` displacement/force increments (eq. 4.44-4.48).

    Args:
        delta_p_mm: (r, 3) fingertip displacements [mm].
        delta_f_N: (r, 3) contact force increments [N].
        min_conditioning: Smallest accepted ratio of the smallest to the largest singular value of
            the displacement matrix (below it the directions are called degenerate).

    Returns:
        (3, 3) stiffness [N/mm] (all nine entries, not symmetrised).

    Raises:
        InvalidParameter: shapes, ``r < 3``, non-finite data or degenerate push directions.
    """
    dp = np.asarray(delta_p_mm, dtype=float)
    df = np.asarray(delta_f_N, dtype=float)
    if dp.ndim != 2 or dp.shape[1] != 3 or df.shape != dp.shape:
        raise InvalidParameter(
            f"displacements and forces must both be (r, 3), got {dp.shape} and {df.shape}"
        )
    r = dp.shape[0]
    if r < 3:
        raise InvalidParameter(
            f"stiffness sensing needs at least 3 push-in motions (r >= 3), got r = {r}"
        )
    if not (np.all(np.isfinite(dp)) and np.all(np.isfinite(df))):
        raise InvalidParameter("push-in data contain non-finite values")
    sv = np.linalg.svd(dp, compute_uv=False)
    if sv[0] <= 0 or sv[-1] / sv[0] < min_conditioning:
        raise InvalidParameter(
            "the push-in directions do not span 3-D space (nearly collinear or coplanar: "
            f"singular values {np.round(sv, 6).tolist()} mm); use >= 3 independent directions"
        )
    # eq. 4.47: F_ci = A_k K_Psi with K_Psi = [kxx, kxy, kxz, kyx, ..., kzz]
    a_k = np.zeros((3 * r, 9))
    for k in range(r):
        for row in range(3):
            a_k[3 * k + row, 3 * row : 3 * row + 3] = dp[k]
    f_ci = df.reshape(-1)
    k_ps = np.linalg.solve(a_k.T @ a_k, a_k.T @ f_ci)  # eq. 4.48
    return k_ps.reshape(3, 3)


def estimate_stiffness(
    delta_theta_rad: np.ndarray,
    delta_tau_Nmm: np.ndarray,
    jacobian_mm: np.ndarray,
    /,
    *,
    min_conditioning: float = 1e-3,
) -> np.ndarray:
    """``K_Pi`` from joint-angle and joint-torque increments of ``r`` push-in motions.

    Args:
        delta_theta_rad: (r, 3) joint-angle increments [rad].
        delta_tau_Nmm: (r, 3) joint-torque increments [N mm].
        jacobian_mm: (3, 3) fingertip Jacobian at the representative point [mm/rad], or (r, 3, 3)
        one per motion. min_conditioning: See :func:`stiffness_from_displacements`.

    Returns:
        (3, 3) stiffness [N/mm].

    Raises:
        InvalidParameter: bad shapes, a singular Jacobian, ``r < 3`` or degenerate directions.
    """
    dth = np.asarray(delta_theta_rad, dtype=float)
    dtau = np.asarray(delta_tau_Nmm, dtype=float)
    jac = np.asarray(jacobian_mm, dtype=float)
    if dth.ndim != 2 or dth.shape[1] != 3 or dtau.shape != dth.shape:
        raise InvalidParameter(
            f"joint increments must both be (r, 3), got {dth.shape} and {dtau.shape}"
        )
    if jac.shape == (3, 3):
        jac = np.broadcast_to(jac, (dth.shape[0], 3, 3))
    if jac.shape != (dth.shape[0], 3, 3):
        raise InvalidParameter(f"`jacobian_mm` must be (3, 3) or (r, 3, 3), got {jac.shape}")
    sv = np.linalg.svd(jac, compute_uv=False)
    if np.any(sv[:, -1] <= 1e-9 * sv[:, 0]):
        raise InvalidParameter("the fingertip Jacobian is singular: the finger cannot push in 3-D")
    dp = (jac @ dth[..., None])[..., 0]  # eq. 4.43
    df = np.linalg.solve(np.swapaxes(jac, -1, -2), dtau[..., None])[..., 0]  # eq. 4.42
    return stiffness_from_displacements(dp, df, min_conditioning=min_conditioning)
