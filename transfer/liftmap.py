"""k_theta x delta_theta_p lift maps (dissertation Sec. 4.2.4, Fig. 4.7, 4.9, 4.12).

:func:`lift_map` evaluates both lift conditions on a grid: the sufficient condition
(:mod:`transfer.sufficient`, one closed-form boundary ``k_theta*(dtheta_p)`` per column) and the
contact stiffness model (:mod:`transfer.csm`, every cell at once with batched linear algebra). The
SPCM geometry (:mod:`transfer.spcm`) is solved once per column. Model: all fingers turn their
position-controlled joint by the same ``dtheta_p`` and ``k_theta_i = k_theta_scale_i k_theta``
(thesis: 1, 1/2, 1/2).

:func:`lift_cell` is the naive per-cell path: it solves one cell from scratch with the literal
full-matrix equations (eq. 4.25-4.29 with the 3n x 3n ``K_P``, 3n x n ``J`` and 3n x 6 ``G``). It is
the reference of the tests and the baseline of ``bench/spcm_speed.py``.

``K_P`` is given in the world frame (the frame in which Sec. 4.4 senses it), the same for every
contact, default ``diag(100, 100, 100)`` N/mm (Sec. 4.2.4) unless the column carries one.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from transfer.column import Column
from transfer.cones import boundary_projector, in_cone
from transfer.csm import CSMInputs, CSMOptions, contact_maps, csm_lift, grasp_matrix_t
from transfer.exceptions import InvalidParameter
from transfer.hand import Hand
from transfer.spcm import HandPosture, SPCMState, StartPosture, spcm_state
from transfer.sufficient import G_M_PER_S2, sufficient_condition

DEFAULT_KP_N_PER_MM = 100.0


def kp_matrix(kp_N_per_mm: float | np.ndarray | None, column: Column, /) -> np.ndarray:
    """The 3 x 3 contact stiffness [N/mm]: a scalar k gives ``k I``; None: the column's or 100 I.

    Raises:
        InvalidParameter: not a positive scalar or a finite positive definite 3 x 3 matrix.
    """
    if kp_N_per_mm is None:
        kp_N_per_mm = column.kp_matrix if column.kp_matrix is not None else DEFAULT_KP_N_PER_MM
    kp = np.asarray(kp_N_per_mm, dtype=float)
    if kp.ndim == 0:
        if not (math.isfinite(float(kp)) and kp > 0):
            raise InvalidParameter(f"`kp_N_per_mm` must be positive [N/mm], got {float(kp)!r}")
        return float(kp) * np.eye(3)
    if kp.shape != (3, 3) or not np.all(np.isfinite(kp)):
        raise InvalidParameter(f"`kp_N_per_mm` must be a scalar or a finite 3x3 matrix, got {kp!r}")
    if np.any(np.linalg.eigvalsh((kp + kp.T) / 2.0) <= 0):
        raise InvalidParameter(f"`kp_N_per_mm` must be positive definite, got {kp.tolist()}")
    return kp


def _check_axis(name: str, values: np.ndarray, *, positive: bool) -> np.ndarray:
    v = np.asarray(values, dtype=float)
    if v.ndim != 1 or v.size == 0 or not np.all(np.isfinite(v)):
        raise InvalidParameter(
            f"`{name}` must be a non-empty finite 1-D array, got shape {v.shape}"
        )
    if positive and np.any(v <= 0):
        raise InvalidParameter(f"`{name}` must be positive, got min {v.min()!r}")
    return v


def csm_inputs(
    state: SPCMState, hand: Hand, k_theta_Nm_per_rad: np.ndarray, kp: np.ndarray, /
) -> tuple[CSMInputs, np.ndarray]:
    """Batch the CSM inputs of a (K, D) grid; invalid SPCM columns get a harmless dummy geometry.

    Returns:
        ``(inputs, valid)`` with ``valid`` (D,) True where every finger's SPCM state is valid.
    """
    valid = np.all(state.valid, axis=1)
    good = int(np.argmax(valid)) if valid.any() else 0
    fix = np.where(valid, np.arange(valid.size), good)
    centre = state.posture.object_center_xz_mm
    cog = np.array([centre[0], 0.0, centre[1]])
    g = contact_maps(state.contact_mm[fix] - cog)  # (D, n, 3, 6)
    n_k, n_d, n = len(k_theta_Nm_per_rad), valid.size, hand.n_fingers
    scale = np.array([f.k_theta_scale for f in hand.fingers])
    k_th = np.broadcast_to(
        1e3 * np.asarray(k_theta_Nm_per_rad)[:, None, None] * scale, (n_k, n_d, n)
    )
    dts = np.nan_to_num(state.delta_theta_s_rad[fix])
    inputs = CSMInputs(
        g_blocks=np.broadcast_to(g, (n_k,) + g.shape).copy(),
        jac_mm=np.broadcast_to(state.jac_mm[fix], (n_k, n_d, n, 3)).copy(),
        normal=np.broadcast_to(state.normal[fix], (n_k, n_d, n, 3)).copy(),
        kp_N_per_mm=np.broadcast_to(kp, (n, 3, 3)),
        k_theta_Nmm=k_th.copy(),
        tau_bias_Nmm=-k_th * dts,
    )
    return inputs, valid


@dataclass(frozen=True)
class LiftMap:
    """Both lift conditions on a k_theta x delta_theta_p grid.

    Attributes:
        k_theta_Nm_per_rad: (K,) base joint stiffness k_theta [N m/rad].
        delta_theta_p_deg: (D,) rotation of the position-controlled joints [deg].
        sufficient: (K, D) True where the sufficient condition guarantees the lift (eq. 4.17).
        csm: (K, D) True where the contact stiffness model lifts the object (Fig. 4.5).
        k_theta_star_Nm_per_rad: (D,) sufficient boundary k_theta*; inf = no solution.
        csm_step: (K, D) 1/2 = CSM lift found in Step-1/Step-2, 0 = no lift.
        alpha_deg: Friction angle [deg].
        h_object_mm: Object diameter H_object [mm].
        mass_kg: m_B [kg].
        kp_N_per_mm: 3 x 3 contact stiffness used [N/mm].
        n_cone_faces: L.
        f_ez_max_N: f_ezL [N].
    """

    k_theta_Nm_per_rad: np.ndarray
    delta_theta_p_deg: np.ndarray
    sufficient: np.ndarray
    csm: np.ndarray
    k_theta_star_Nm_per_rad: np.ndarray
    csm_step: np.ndarray
    alpha_deg: float
    h_object_mm: float
    mass_kg: float
    kp_N_per_mm: tuple[tuple[float, float, float], ...]
    n_cone_faces: int
    f_ez_max_N: float
    notes: tuple[str, ...] = field(default=())

    def __post_init__(self) -> None:
        shape = (len(self.k_theta_Nm_per_rad), len(self.delta_theta_p_deg))
        for name in ("sufficient", "csm", "csm_step"):
            if np.shape(getattr(self, name)) != shape:
                raise InvalidParameter(f"`{name}` must have shape {shape}")
        if np.shape(self.k_theta_star_Nm_per_rad) != shape[1:]:
            raise InvalidParameter(f"`k_theta_star_Nm_per_rad` must have shape {shape[1:]}")
        for name in (
            "k_theta_Nm_per_rad",
            "delta_theta_p_deg",
            "sufficient",
            "csm",
            "k_theta_star_Nm_per_rad",
            "csm_step",
        ):
            arr = np.array(getattr(self, name))
            arr.flags.writeable = False
            object.__setattr__(self, name, arr)

    def csm_boundary_Nm_per_rad(self) -> np.ndarray:
        """(D,) smallest grid k_theta with a CSM lift in each column (NaN: none)."""
        k = self.k_theta_Nm_per_rad
        first = np.argmax(self.csm, axis=0)
        return np.where(self.csm.any(axis=0), k[first], np.nan)

    def to_frame(self):
        """One row per cell: k_theta_Nm_per_rad, delta_theta_p_deg, sufficient, csm (0/1)."""
        import pandas as pd

        kk, dd = np.meshgrid(self.k_theta_Nm_per_rad, self.delta_theta_p_deg, indexing="ij")
        return pd.DataFrame(
            {
                "k_theta_Nm_per_rad": kk.ravel(),
                "delta_theta_p_deg": dd.ravel(),
                "sufficient": self.sufficient.ravel().astype(int),
                "csm": self.csm.ravel().astype(int),
            }
        )


def lift_map(
    hand: Hand,
    column: Column,
    k_theta_Nm_per_rad: np.ndarray,
    delta_theta_p_deg: np.ndarray,
    /,
    *,
    kp_N_per_mm: float | np.ndarray | None = None,
    n_cone_faces: int = 8,
    f_ez_max_N: float = 1.0,
    n_f_ez: int = 3,
    posture: StartPosture | HandPosture | None = None,
) -> LiftMap:
    """Evaluate the sufficient condition and the CSM on a k_theta x delta_theta_p grid.

    Args:
        hand: The hand (thesis default: :meth:`transfer.Hand.thesis`).
        column: A circular column (friction angle, mass, diameter).
        k_theta_Nm_per_rad: (K,) positive k_theta values [N m/rad].
        delta_theta_p_deg: (D,) dtheta_p values [deg].
        kp_N_per_mm: Contact stiffness: scalar (isotropic), 3 x 3, or None (column's or 100 N/mm).
        n_cone_faces: L of the polyhedral cones of the sufficient condition.
        f_ez_max_N: f_ezL, upper end of the virtual-force search [N].
        n_f_ez: Samples of the f_ez search.
        posture: Start posture (rule or explicit), default :class:`transfer.spcm.StartPosture`.

    Returns:
        The :class:`LiftMap`.

    Raises:
        InvalidParameter: bad grid or options.
        InvalidObject: the column is not circular.
        Unreachable: the start posture cannot be built.
    """
    k = _check_axis("k_theta_Nm_per_rad", k_theta_Nm_per_rad, positive=True)
    d = _check_axis("delta_theta_p_deg", delta_theta_p_deg, positive=False)
    kp = kp_matrix(kp_N_per_mm, column)
    options = CSMOptions(f_ez_max_N=f_ez_max_N, n_f_ez=n_f_ez)
    state = spcm_state(hand, column, np.radians(d), posture=posture)
    suff = sufficient_condition(state, hand, column, n_faces=n_cone_faces)
    inputs, valid = csm_inputs(state, hand, k, kp)
    res = csm_lift(inputs, math.radians(column.alpha_deg), column.mass_kg * G_M_PER_S2, options)
    csm = res.lift & valid[None, :]
    notes: tuple[str, ...] = ()
    if not valid.all():
        bad = d[~valid].round(2).tolist()
        notes = (f"SPCM has no solution for dtheta_p = {bad} deg (marked no lift)",)
    return LiftMap(
        k_theta_Nm_per_rad=k,
        delta_theta_p_deg=d,
        sufficient=suff.lift(k) & valid[None, :],
        csm=csm,
        k_theta_star_Nm_per_rad=np.where(valid, suff.k_theta_star_Nm_per_rad, np.inf),
        csm_step=np.where(csm, res.step, 0).astype(np.int8),
        alpha_deg=float(column.alpha_deg),
        h_object_mm=float(column.h_object_mm),
        mass_kg=float(column.mass_kg),
        kp_N_per_mm=tuple(tuple(float(v) for v in row) for row in kp),
        n_cone_faces=int(n_cone_faces),
        f_ez_max_N=float(f_ez_max_N),
        notes=notes,
    )


def lift_cell(
    hand: Hand,
    column: Column,
    k_theta_Nm_per_rad: float,
    delta_theta_p_deg: float,
    /,
    *,
    kp_N_per_mm: float | np.ndarray | None = None,
    n_cone_faces: int = 8,
    f_ez_max_N: float = 1.0,
    n_f_ez: int = 3,
    posture: StartPosture | HandPosture | None = None,
) -> tuple[bool, bool]:
    """One cell from scratch with the literal equations: ``(sufficient, csm)``.

    The sufficient condition enumerates every ridge combination (eq. 4.17); the CSM builds the full
    ``K_P`` (3n x 3n), ``J`` (3n x n), ``G`` (3n x 6), ``U`` and follows Fig. 4.5 one f_ez at a
    time. Same model and options as :func:`lift_map` (which it is the reference for).
    """
    import itertools

    from transfer.cones import span_vectors

    kp = kp_matrix(kp_N_per_mm, column)
    alpha = math.radians(column.alpha_deg)
    weight = column.mass_kg * G_M_PER_S2
    st = spcm_state(hand, column, np.radians([float(delta_theta_p_deg)]), posture=posture)
    if not st.valid.all():
        return False, False
    n = hand.n_fingers
    scale = np.array([f.k_theta_scale for f in hand.fingers])
    k_theta = 1e3 * float(k_theta_Nm_per_rad) * scale  # [N mm/rad]
    tau = -k_theta * st.delta_theta_s_rad[0]
    jac, normal = st.jac_mm[0], st.normal[0]
    # --- sufficient: every combination of one admissible ridge per contact (eq. 4.13-4.17)
    ridges = span_vectors(normal, alpha, n_cone_faces)
    options_per_finger = []
    for i in range(n):
        if tau[i] <= 1e-12:
            options_per_finger.append([0.0])
            continue
        zs = [tau[i] / (jac[i] @ v) * v[2] for v in ridges[i] if jac[i] @ v > 0]
        options_per_finger.append(zs)
    combos = list(itertools.product(*options_per_finger))
    sufficient = bool(combos) and all(sum(c) - weight > 0 for c in combos)
    # --- CSM, full matrices
    centre = st.posture.object_center_xz_mm
    r = st.contact_mm[0] - np.array([centre[0], 0.0, centre[1]])
    g_t = grasp_matrix_t(r)  # (6, 3n)
    big_g = g_t.T
    big_j = np.zeros((3 * n, n))
    for i in range(n):
        big_j[3 * i : 3 * i + 3, i] = jac[i]
    big_kp = np.kron(np.eye(n), kp)
    k_th = np.diag(k_theta)
    options = CSMOptions(f_ez_max_N=f_ez_max_N, n_f_ez=n_f_ez)
    rows = [0, 1, 2, 3, 5]
    f_c = np.zeros(3 * n)
    for f_ez in options.samples():
        w_ext = np.array([0.0, 0.0, -(weight + f_ez), 0.0, 0.0, 0.0])
        for projected in (False, True):
            if not projected:
                u = np.eye(3 * n)
            else:
                u = np.zeros((3 * n, 3 * n))
                for i in range(n):
                    fi = f_c[3 * i : 3 * i + 3]
                    block = (
                        np.eye(3)
                        if in_cone(fi, normal[i], alpha, rel_tol=options.cone_tol)
                        else boundary_projector(fi, normal[i], alpha)
                    )
                    u[3 * i : 3 * i + 3, 3 * i : 3 * i + 3] = block
            ukp = u @ big_kp
            k_te = k_th + big_j.T @ ukp @ big_j  # eq. 4.25 (hat: eq. 4.36)
            k_pe = ukp @ (np.eye(3 * n) - big_j @ np.linalg.solve(k_te, big_j.T @ ukp))
            f_bias = ukp @ big_j @ np.linalg.solve(k_te, tau)
            m = g_t @ k_pe @ big_g
            rhs = w_ext + g_t @ f_bias
            n_sliding = sum(
                not np.allclose(u[3 * i : 3 * i + 3, 3 * i : 3 * i + 3], np.eye(3))
                for i in range(n)
            )
            if n_sliding <= 1:  # M regular: all six balance equations
                dx = np.linalg.solve(m, rhs)
            else:  # singular: free rolling about the object's axis
                dx = np.linalg.pinv(m[rows]) @ rhs[rows]
            f_c = -k_pe @ big_g @ dx + f_bias  # eq. 4.29 / 4.36
            force_scale = weight + f_ez + np.sum(np.linalg.norm(f_c.reshape(n, 3), axis=1))
            balanced = (
                np.linalg.norm((w_ext + g_t @ f_c)[rows]) <= options.balance_tol * force_scale
            )
            ok = all(
                in_cone(f_c[3 * i : 3 * i + 3], normal[i], alpha, rel_tol=options.cone_tol)
                for i in range(n)
            )
            if ok and dx[2] >= 0.0 and balanced:
                return sufficient, True
            if ok:
                break  # Step-1 forces are in the cones but the balance is below the table
    return sufficient, False
