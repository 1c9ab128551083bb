"""The contact stiffness model (CSM) lift test (dissertation Sec. 4.2.3, eq. 4.18-4.36, Fig. 4.5).

Notation of the thesis, n contacts, ``f_c`` (3n) the forces the fingers apply to the object [N],
``W_ext = [0, 0, -(m_B g + f_ez), 0, 0, 0]`` the load wrench at the centre of gravity [N, N mm],
``G^t = [[I_3 ...], [(r_i x) ...]]`` (6 x 3n, eq. 4.5, ``W_ext = -G^t f_c``), ``J = diag(J_i)`` (3n
x n, ``tau_s = J^t f_c``, eq. 4.18), ``K_P = diag(K_Pi)`` (3n x 3n contact stiffness [N/mm]),
``K_theta = diag(k_theta_i)`` [N mm/rad], ``dx = [dp; domega]`` [mm; rad] the object displacement:

    K_theta_e = K_theta + J^t K_P J                                   (eq. 4.25)
    K_Pe      = K_P (I - J K_theta_e^-1 J^t K_P)                      (eq. 4.26)
    f_bias    = K_P J K_theta_e^-1 tau_bias                           (eq. 4.28)
    dx        = (G^t K_Pe G)^-1 (W_ext + G^t f_bias)                  (eq. 4.28)
    f_c       = -K_Pe G dx + f_bias                                   (eq. 4.27, 4.29)

and, with ``U = diag(U_i)``, ``U_i = e_ci e_ci^t`` for the contacts outside their cone (eq.
4.31-4.32) and ``I_3`` for the others, the same with ``U K_P`` in place of ``K_P`` (eq. 4.33-4.36).
Because J is block diagonal, ``K_theta_e`` is diagonal and ``K_Pe`` block diagonal: every
per-contact quantity is a 3 x 3 expression, and only ``G^t K_Pe G`` (6 x 6) couples the contacts.
All cells of a k_theta x dtheta_p grid are evaluated at once with batched linear algebra.

Flow chart (Fig. 4.5) as implemented, for each cell and each virtual force ``f_ez`` of the search
``0 = f_ez_0 < ... < f_ez_S-1 = f_ezL``:

* Step-1: ``f_c`` by eq. 4.29; the cell lifts if every ``f_ci`` satisfies eq. 4.30 **and** the
  balance is at or above the table, ``dx_z >= 0``.
* Step-2 (for the f_ez where Step-1 fails): ``U`` from the violating contacts, ``f^_c`` by eq. 4.36;
  the cell lifts if every ``f^_ci`` satisfies eq. 4.30 (a projected force must point outwards along
  ``e_ci``), the projected balance is at or above the table and the load is balanced.

Modelling choices, beyond the thesis' text:

* The height condition ``dx_z >= 0``. The linear spring model balances any load; what tells whether
  the fingers lift the object is where that balance is. ``dx = 0`` is the object on the table, so a
  balance with ``dx_z < 0`` is below the table surface: there the table, not the fingers, carries
  the object. This is the thesis' own reading of f_ez (Sec. 4.2.1: f_ez is the extra downward force
  needed to hold the object in place; the object lifts when it is removed) made explicit; without it
  the projected (sliding) model lifts every object in the frictionless limit, contradicting the
  convergence of the two conditions as alpha -> 0 stated in Sec. 4.2.4. Since ``dx_z`` decreases
  with ``f_ez``, ``f_ez = 0`` is always the easiest sample for the height, and the result is exact
  in the height: ``f_ez* >= 0`` with ``f_ez*`` the force that keeps the object on the table.
* With one projected contact ``G^t K^_Pe G`` is regular and eq. 4.36 is used as written. With two
  or more it is singular (a projected contact is stiff in one direction only); then the balance is
  solved by the pseudo-inverse without the moment about the object's own axis, which a round object
  cannot resist through sliding contacts and which only makes it roll ("we do not care what kind of
  motion actually happens", Sec. 4.2.4), and the remaining load balance ``||W_ext + G^t f^_c||``
  must vanish (relative tolerance ``balance_tol``).
* A force exactly on the cone boundary passes eq. 4.30 (relative tolerance ``cone_tol``).
* The f_ez search: ``n_f_ez`` samples of [0, f_ezL] (default 3 samples of [0, 1 N]). On the thesis
  model the answer was always decided at ``f_ez = 0`` (1 to 41 samples, f_ezL = 1 or 5 N gave
  identical maps), as a heavier load makes both the friction and the height test harder.
* The CSM boundary lies slightly above the rigid sufficient one where both exist, by the factor
  ``1 + k_theta / (J^t K_P J)`` (the compliant joint relaxes through the contact compliance):
  0.1-0.3 % at K_P = 100 N/mm, a few % at 10 N/mm; for very soft contacts (K_P <= 1 N/mm) the push
  is limited by K_P times the penetration and the CSM region shrinks below the sufficient one.

Units: N, mm, rad throughout (k_theta [N m/rad] at the API is multiplied by 1e3).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from transfer.cones import boundary_projector, in_cone
from transfer.exceptions import InvalidParameter

_BALANCE_ROWS = np.array([0, 1, 2, 3, 5])  # all but the moment about the object's axis (y)


def skew(v: np.ndarray, /) -> np.ndarray:
    """(..., 3, 3) cross-product matrices ``(v x)``."""
    v = np.asarray(v, dtype=float)
    z = np.zeros(v.shape[:-1])
    return np.stack(
        [
            np.stack([z, -v[..., 2], v[..., 1]], -1),
            np.stack([v[..., 2], z, -v[..., 0]], -1),
            np.stack([-v[..., 1], v[..., 0], z], -1),
        ],
        -2,
    )


def contact_maps(r_mm: np.ndarray, /) -> np.ndarray:
    """Per-contact blocks ``G_i = [I_3, -(r_i x)]`` (..., n, 3, 6) so that ``G^t`` (eq. 4.5) is
    ``[G_1^t ... G_n^t]`` and ``G_i dx`` is the displacement of the object point at ``r_i``.

    Args:
        r_mm: (..., n, 3) contact points relative to the object's centre of gravity [mm].
    """
    r = np.asarray(r_mm, dtype=float)
    eye = np.broadcast_to(np.eye(3), r.shape[:-1] + (3, 3))
    return np.concatenate([eye, -skew(r)], axis=-1)


def grasp_matrix_t(r_mm: np.ndarray, /) -> np.ndarray:
    """The grasp matrix ``G^t`` (..., 6, 3n) of eq. 4.5."""
    gi = contact_maps(r_mm)
    gt = np.swapaxes(gi, -1, -2)  # (..., n, 6, 3)
    return np.concatenate(list(np.moveaxis(gt, -3, 0)), axis=-1)


@dataclass(frozen=True)
class CSMInputs:
    """Geometry and stiffness of a batch of cells (batch shape ``B``, every array but ``kp`` full).

    Attributes:
        g_blocks: (B, n, 3, 6) ``G_i``.
        jac_mm: (B, n, 3) ``J_i`` [mm/rad].
        normal: (B, n, 3) finger outward normals.
        kp_N_per_mm: (n, 3, 3) or (B, n, 3, 3) contact stiffness.
        k_theta_Nmm: (B, n) compliant joint stiffness [N mm/rad].
        tau_bias_Nmm: (B, n) bias torques [N mm].
    """

    g_blocks: np.ndarray
    jac_mm: np.ndarray
    normal: np.ndarray
    kp_N_per_mm: np.ndarray
    k_theta_Nmm: np.ndarray
    tau_bias_Nmm: np.ndarray


@dataclass(frozen=True)
class CSMSolution:
    """Solution of eq. 4.29 (or 4.36) as an affine function of f_ez.

    ``f_c(f_ez) = f0 + f_ez * f1`` and ``dx(f_ez) = x0 + f_ez * x1``.

    Attributes:
        f0, f1: (B, n, 3) [N], [N/N].
        x0, x1: (B, 6) [mm | rad], per N.
        balance_residual: (B,) load-balance residual ``||W_ext + G^t f_c||`` (all rows but the axis
            moment) relative to the cell's force scale ``m_B g + sum ||f_ci||`` (and per unit f_ez).
    """

    f0: np.ndarray
    f1: np.ndarray
    x0: np.ndarray
    x1: np.ndarray
    balance_residual: np.ndarray


def solve_csm(
    inputs: CSMInputs, weight_N: float, /, *, projector: np.ndarray | None = None
) -> CSMSolution:
    """Contact forces and object displacement by eq. 4.29 (``projector=None``) or eq. 4.36.

    Args:
        inputs: The cells.
        weight_N: m_B g [N].
        projector: (B, n, 3, 3) ``U_i`` or None (all identity).

    Returns:
        The affine-in-f_ez :class:`CSMSolution`.
    """
    g, jac, kp = inputs.g_blocks, inputs.jac_mm, inputs.kp_N_per_mm
    ukp = kp if projector is None else projector @ kp  # U K_P (B, n, 3, 3)
    ukp_j = (ukp @ jac[..., None])[..., 0]  # U K_P J (B, n, 3)
    with np.errstate(divide="ignore", invalid="ignore"):
        inv_ke = 1.0 / (inputs.k_theta_Nmm + np.sum(jac * ukp_j, axis=-1))  # K_theta_e^-1 (B, n)
    jt_ukp = (jac[..., None, :] @ ukp)[..., 0, :]  # J^t U K_P (B, n, 3)
    kpe = ukp - inv_ke[..., None, None] * ukp_j[..., :, None] * jt_ukp[..., None, :]
    f_bias = ukp_j * (inv_ke * inputs.tau_bias_Nmm)[..., None]  # (B, n, 3)
    gt = np.swapaxes(g, -1, -2)  # (B, n, 6, 3)
    big_m = np.sum(gt @ kpe @ g, axis=-3)  # G^t K_Pe G (B, 6, 6)
    gt_fb = np.sum((gt @ f_bias[..., None])[..., 0], axis=-2)  # G^t f_bias (B, 6)
    rhs = np.zeros(big_m.shape[:-1] + (2,))
    rhs[..., :, 0] = gt_fb
    rhs[..., 2, 0] -= weight_N
    rhs[..., 2, 1] = -1.0
    if projector is None:
        x = np.linalg.solve(big_m, rhs)
    else:
        # one sliding contact: M is regular, all six balance equations; two or more: each is stiff
        # in one direction only, M is singular and the moment about the object's own axis is left
        # free (the object may roll)
        eye = np.eye(3)
        n_sliding = np.sum(~np.all(np.isclose(projector, eye), axis=(-2, -1)), axis=-1)
        x = np.empty(rhs.shape)
        one = n_sliding <= 1
        if np.any(one):
            x[one] = _min_norm_solve(big_m[one], rhs[one], np.arange(6))
        if np.any(~one):
            x[~one] = _min_norm_solve(
                big_m[~one][..., _BALANCE_ROWS, :], rhs[~one][..., _BALANCE_ROWS, :], _BALANCE_ROWS
            )
    f = -(kpe @ (g @ x[..., None, :, :]))  # (B, n, 3, 2)
    f[..., 0] += f_bias
    # load balance W_ext + G^t f_c (all rows but the axis moment), at f_ez = 0 and per unit f_ez
    bal = np.sum(gt @ f, axis=-3)  # (B, 6, 2)
    bal[..., 2, 0] -= weight_N
    bal[..., 2, 1] -= 1.0
    bal = bal[..., _BALANCE_ROWS, :]
    # relative to the force scale of the cell (the weight or the contact forces, if larger)
    scale0 = weight_N + np.sum(np.linalg.norm(f[..., 0], axis=-1), axis=-1)
    scale1 = 1.0 + np.sum(np.linalg.norm(f[..., 1], axis=-1), axis=-1)
    resid = np.maximum(
        np.linalg.norm(bal[..., 0], axis=-1) / scale0, np.linalg.norm(bal[..., 1], axis=-1) / scale1
    )
    return CSMSolution(
        f0=f[..., 0], f1=f[..., 1], x0=x[..., 0], x1=x[..., 1], balance_residual=resid
    )


_L0_MM = 10.0  # length that makes moment rows / rotation columns commensurate with forces


def _min_norm_solve(a: np.ndarray, b: np.ndarray, rows: np.ndarray) -> np.ndarray:
    """Minimum-norm least-squares solution of possibly rank-deficient systems ``a x = b``.

    ``a`` (B, r, 6), ``b`` (B, r, k), ``rows`` (r,) the wrench rows kept. Moment rows and rotation
    columns are scaled by a reference length so that all entries are commensurate, then the
    pseudo-inverse (SVD, relative cut-off 1e-12) is applied.
    """
    col = np.array([1.0, 1.0, 1.0, _L0_MM, _L0_MM, _L0_MM])  # x = col * x'
    row = np.where(rows >= 3, 1.0 / _L0_MM, 1.0)
    a_s = a * col * row[:, None]
    b_s = b * row[:, None]
    return (np.linalg.pinv(a_s, rcond=1e-12) @ b_s) * col[:, None]


@dataclass(frozen=True)
class CSMOptions:
    """Options of the f_ez search.

    Attributes:
        f_ez_max_N: Upper limit f_ezL of the virtual force [N].
        n_f_ez: Number of f_ez samples in [0, f_ezL] (f_ez = 0 included).
        cone_tol: Relative tolerance of the cone test (eq. 4.30).
        balance_tol: Accepted relative load-balance residual of the projected model (relative to
            ``m_B g + sum ||f_ci||``; the fully projected system can be badly conditioned).
    """

    f_ez_max_N: float = 1.0
    n_f_ez: int = 3
    cone_tol: float = 1e-7
    balance_tol: float = 1e-3

    def __post_init__(self) -> None:
        if self.f_ez_max_N is None or not (math.isfinite(self.f_ez_max_N) and self.f_ez_max_N >= 0):
            raise InvalidParameter(f"`f_ez_max_N` must be >= 0 [N], got {self.f_ez_max_N!r}")
        if not isinstance(self.n_f_ez, int) or self.n_f_ez < 1:
            raise InvalidParameter(f"`n_f_ez` must be an integer >= 1, got {self.n_f_ez!r}")
        for name in ("cone_tol", "balance_tol"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0):
                raise InvalidParameter(f"`{name}` must be >= 0, got {value!r}")

    def samples(self) -> np.ndarray:
        """(S,) the f_ez values [N]."""
        if self.n_f_ez == 1:
            return np.zeros(1)
        return np.linspace(0.0, self.f_ez_max_N, self.n_f_ez)


@dataclass(frozen=True)
class CSMResult:
    """Outcome of the flow chart for a batch of cells.

    Attributes:
        lift: (B,) True where the robot hand lifts the object.
        step: (B,) 1 = lifted in Step-1, 2 = in Step-2, 0 = not lifted.
        f_ez_star_N: (B,) virtual force that keeps the unprojected balance on the table
            (``dx_z = 0``) [N]; positive = the fingers push up more than the weight.
    """

    lift: np.ndarray
    step: np.ndarray
    f_ez_star_N: np.ndarray


def csm_lift(
    inputs: CSMInputs,
    alpha_rad: float,
    weight_N: float,
    /,
    options: CSMOptions | None = None,
) -> CSMResult:
    """The lift judgement of Fig. 4.5 (Step-1 and Step-2) for every cell of ``inputs``.

    Args:
        inputs: The cells (batch shape B).
        alpha_rad: Friction angle [rad].
        weight_N: m_B g [N].
        options: Search options (default :class:`CSMOptions`).

    Returns:
        The :class:`CSMResult`.
    """
    options = CSMOptions() if options is None else options
    f_ez = options.samples()  # (S,)
    normal = inputs.normal
    sol = solve_csm(inputs, weight_N)
    forces = sol.f0[..., None, :, :] + f_ez[:, None, None] * sol.f1[..., None, :, :]  # (B,S,n,3)
    height = sol.x0[..., None, 2] + f_ez * sol.x1[..., None, 2]  # (B, S)
    cone_ok = in_cone(forces, normal[..., None, :, :], alpha_rad, rel_tol=options.cone_tol)
    finite = np.all(np.isfinite(forces), axis=(-1, -2))
    step1 = np.all(cone_ok, axis=-1) & (height >= 0.0) & finite
    lift1 = np.any(step1, axis=-1)
    with np.errstate(divide="ignore", invalid="ignore"):
        f_star = np.where(sol.x1[..., 2] < 0, -sol.x0[..., 2] / sol.x1[..., 2], np.nan)
    lift2 = np.zeros_like(lift1)
    todo = ~lift1 & np.all(np.isfinite(sol.f0), axis=(-1, -2))
    if np.any(todo):
        lift2[todo] = _step2(inputs, sol, forces, cone_ok, todo, f_ez, alpha_rad, weight_N, options)
    step = np.where(lift1, 1, np.where(lift2, 2, 0)).astype(np.int8)
    return CSMResult(lift=lift1 | lift2, step=step, f_ez_star_N=f_star)


def _step2(
    inputs: CSMInputs,
    sol: CSMSolution,
    forces: np.ndarray,
    cone_ok: np.ndarray,
    todo: np.ndarray,
    f_ez: np.ndarray,
    alpha_rad: float,
    weight_N: float,
    options: CSMOptions,
) -> np.ndarray:
    """Step-2 for the cells ``todo`` (B,) bool: project the violating contacts, eq. 4.36."""
    n_s = f_ez.size
    sel_f = forces[todo]  # (T, S, n, 3)
    sel_ok = cone_ok[todo]  # (T, S, n)
    proj = boundary_projector(sel_f, inputs.normal[todo][:, None], alpha_rad)  # (T, S, n, 3, 3)
    eye = np.broadcast_to(np.eye(3), proj.shape)
    proj = np.where(sel_ok[..., None, None], eye, proj)

    def pick(a: np.ndarray) -> np.ndarray:
        return np.repeat(a[todo][:, None], n_s, axis=1)

    kp = inputs.kp_N_per_mm
    kp_sel = kp if kp.ndim == 3 else pick(kp)
    sub = CSMInputs(
        g_blocks=pick(inputs.g_blocks),
        jac_mm=pick(inputs.jac_mm),
        normal=pick(inputs.normal),
        kp_N_per_mm=kp_sel,
        k_theta_Nmm=pick(inputs.k_theta_Nmm),
        tau_bias_Nmm=pick(inputs.tau_bias_Nmm),
    )
    hat = solve_csm(sub, weight_N, projector=proj)
    f_hat = hat.f0 + f_ez[None, :, None, None] * hat.f1  # (T, S, n, 3)
    height = hat.x0[..., 2] + f_ez[None, :] * hat.x1[..., 2]
    ok = np.all(in_cone(f_hat, sub.normal, alpha_rad, rel_tol=options.cone_tol), axis=-1)
    ok &= height >= 0.0
    ok &= hat.balance_residual <= options.balance_tol
    ok &= np.all(np.isfinite(f_hat), axis=(-1, -2))
    return np.any(ok, axis=-1)
