"""Friction cones: the circular Coulomb cone, its L-faced polyhedral approximation (dissertation
Sec. 4.2.2, Fig. 4.2, eq. 4.7) and the projection onto the cone boundary (eq. 4.30-4.32).

A contact with unit normal ``n`` (the finger's outward normal ``n_CF``: the direction in which the
finger pushes the object) and friction angle ``alpha`` admits the forces ``f`` on the object with
``n^t f >= cos(alpha) ||f||`` (eq. 4.30). The polyhedral cone is spanned by the L ridge vectors

    v^k = cos(alpha) n + sin(alpha) (cos(beta_k) t_1 + sin(beta_k) t_2),
    beta_k = phase + 2 pi k / L,   k = 0..L-1,

unit vectors on the circular cone (inscribed approximation), with ``t_1`` the in-plane tangent ``e_y
x n`` normalised (for a planar finger it lies in the finger's x-z plane) and ``t_2`` completing the
right-handed frame. With ``phase = 0`` the two in-plane directions are ridges for even L.
"""

from __future__ import annotations

import math

import numpy as np

from transfer.exceptions import InvalidParameter

_E_Y = np.array([0.0, 1.0, 0.0])


def _check_alpha(alpha_rad: float) -> None:
    if not (math.isfinite(alpha_rad) and 0.0 <= alpha_rad < math.pi / 2):
        raise InvalidParameter(
            f"friction angle must be in [0, 90) deg, got {math.degrees(alpha_rad)}"
        )


def tangent_frame(normal: np.ndarray, /) -> tuple[np.ndarray, np.ndarray]:
    """Two unit tangents ``(t_1, t_2)`` completing each unit normal to a right-handed frame.

    Args:
        normal: (..., 3) unit normals.

    Returns:
        ``t_1`` (..., 3) = normalised ``e_y x n`` (``e_x x n`` where n is along y) and
        ``t_2 = n x t_1`` (..., 3).
    """
    n = np.asarray(normal, dtype=float)
    t1 = np.cross(_E_Y, n)
    norm = np.linalg.norm(t1, axis=-1, keepdims=True)
    alt = np.cross(np.array([1.0, 0.0, 0.0]), n)
    t1 = np.where(norm > 1e-9, t1 / np.where(norm > 1e-9, norm, 1.0), alt)
    t1 = t1 / np.linalg.norm(t1, axis=-1, keepdims=True)
    return t1, np.cross(n, t1)


def span_vectors(
    normal: np.ndarray, alpha_rad: float, n_faces: int, /, *, phase_rad: float = 0.0
) -> np.ndarray:
    """Ridge (span) vectors ``V_i = [v_i^1 .. v_i^L]`` of the L-faced polyhedral cone (eq. 4.7).

    Args:
        normal: (..., 3) unit contact normals (finger outward normals).
        alpha_rad: Friction angle [rad], in [0, pi/2).
        n_faces: L >= 3.
        phase_rad: Angle of the first ridge from ``t_1`` [rad].

    Returns:
        (..., L, 3) unit ridge vectors.

    Raises:
        InvalidParameter: bad ``alpha_rad`` or ``n_faces``.
    """
    _check_alpha(alpha_rad)
    if not isinstance(n_faces, int | np.integer) or n_faces < 3:
        raise InvalidParameter(f"`n_faces` (L) must be an integer >= 3, got {n_faces!r}")
    n = np.asarray(normal, dtype=float)
    t1, t2 = tangent_frame(n)
    beta = phase_rad + 2.0 * np.pi * np.arange(n_faces) / n_faces
    ca, sa = math.cos(alpha_rad), math.sin(alpha_rad)
    return (
        ca * n[..., None, :]
        + sa * np.cos(beta)[:, None] * t1[..., None, :]
        + sa * np.sin(beta)[:, None] * t2[..., None, :]
    )


def in_cone(
    force: np.ndarray, normal: np.ndarray, alpha_rad: float, /, *, rel_tol: float = 1e-9
) -> np.ndarray:
    """The friction-cone test of eq. 4.30, ``n^t f >= cos(alpha) ||f||`` (a zero force passes).

    Args:
        force: (..., 3) forces on the object [N].
        normal: (..., 3) unit finger outward normals.
        alpha_rad: Friction angle [rad].
        rel_tol: Tolerance relative to ``||f||`` (forces exactly on the boundary pass).

    Returns:
        (...) bool.
    """
    f = np.asarray(force, dtype=float)
    mag = np.linalg.norm(f, axis=-1)
    return np.sum(np.asarray(normal) * f, axis=-1) >= (math.cos(alpha_rad) - rel_tol) * mag


def boundary_direction(force: np.ndarray, normal: np.ndarray, alpha_rad: float, /) -> np.ndarray:
    """Unit direction ``e_ci`` of the nearest cone boundary ray (eq. 4.31).

    ``e = cos(alpha) n + sin(alpha) f_t / ||f_t||`` with ``f_t = f - (n^t f) n``; where ``f_t`` is
    zero (a purely normal or zero force) ``e = n``.

    Args:
        force: (..., 3) forces [N].
        normal: (..., 3) unit normals.
        alpha_rad: Friction angle [rad].

    Returns:
        (..., 3) unit vectors.
    """
    f = np.asarray(force, dtype=float)
    n = np.asarray(normal, dtype=float)
    ft = f - np.sum(n * f, axis=-1, keepdims=True) * n
    norm = np.linalg.norm(ft, axis=-1, keepdims=True)
    unit_t = np.where(norm > 1e-12, ft / np.where(norm > 1e-12, norm, 1.0), 0.0)
    e = math.cos(alpha_rad) * n + math.sin(alpha_rad) * unit_t
    return np.where(norm > 1e-12, e, n)


def boundary_projector(force: np.ndarray, normal: np.ndarray, alpha_rad: float, /) -> np.ndarray:
    """``U_i = e_ci e_ci^t`` (eq. 4.32).

    Returns:
        (..., 3, 3) rank-one projectors.
    """
    e = boundary_direction(force, normal, alpha_rad)
    return e[..., :, None] * e[..., None, :]
