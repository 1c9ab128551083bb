"""Planar finger kinematics in the world frame (see :mod:`transfer.hand` for the conventions).

A finger with relative joint angles ``q`` [rad] (shape ``(..., m)``) has cumulative link angles
``phi_j = q_1 + ... + q_j``; link ``j`` points along ``u(phi_j) = (side * cos phi_j, -sin phi_j)``
in the
finger's (x, z) plane. The base joint sits at ``(base_x_mm, z_palm_mm)``.
"""

from __future__ import annotations

import numpy as np

from transfer.hand import Finger


def link_directions(finger: Finger, q_rad: np.ndarray, /) -> np.ndarray:
    """Unit direction of every link.

    Args:
        finger: The finger.
        q_rad: (..., m) relative joint angles [rad].

    Returns:
        (..., m, 2) unit vectors (x, z).
    """
    q = np.asarray(q_rad, dtype=float)
    if q.shape[-1] != finger.n_joints:
        raise ValueError(f"`q_rad` must have {finger.n_joints} joint angles, got shape {q.shape}")
    phi = np.cumsum(q, axis=-1)
    return np.stack([finger.side * np.cos(phi), -np.sin(phi)], axis=-1)


def link_normals(finger: Finger, q_rad: np.ndarray, /) -> np.ndarray:
    """Unit inner normal of every link: the side that faces the object (the flexion side).

    With ``u = (s cos phi, -sin phi)`` the inner normal is ``du/dphi = (-s sin phi, -cos phi)``.

    Returns:
        (..., m, 2) unit vectors (x, z).
    """
    return _flexion_side(finger, link_directions(finger, q_rad))


def _flexion_side(finger: Finger, u: np.ndarray) -> np.ndarray:
    s = finger.side
    cos_phi = s * u[..., 0]
    sin_phi = -u[..., 1]
    return np.stack([-s * sin_phi, -cos_phi], axis=-1)


def joint_positions(
    finger: Finger, q_rad: np.ndarray, /, *, z_palm_mm: float
) -> np.ndarray:
    """Positions of the joints and the fingertip centre.

    Args:
        finger: The finger.
        q_rad: (..., m) relative joint angles [rad].
        z_palm_mm: Height of the finger base joints above the table [mm].

    Returns:
        (..., m + 1, 2) points (x, z) [mm]: base joint, joints 2..m, fingertip (end of the last
        link).
    """
    u = link_directions(finger, q_rad)
    seg = u * np.asarray(finger.link_lengths_mm)[:, None]
    base = np.array([finger.base_x_mm, z_palm_mm])
    pts = np.cumsum(seg, axis=-2) + base
    base_b = np.broadcast_to(base, pts[..., :1, :].shape)
    return np.concatenate([base_b, pts], axis=-2)


def point_jacobian(
    finger: Finger, q_rad: np.ndarray, link: int, s_mm: float, offset_mm: float = 0.0, /
) -> np.ndarray:
    """Jacobian d p / d q of a point fixed on a link.

    The point lies ``s_mm`` along link ``link`` (0-based) from its proximal joint and ``offset_mm``
    along the link's inner normal (e.g. the link radius for a point on its surface).

    Args:
        finger: The finger.
        q_rad: (m,) relative joint angles [rad].
        link: 0-based link index.
        s_mm: Distance along the link [mm].
        offset_mm: Offset along the inner normal [mm].

    Returns:
        (2, m) Jacobian [mm / rad]; columns beyond ``link`` are zero.
    """
    q = np.asarray(q_rad, dtype=float)
    m = finger.n_joints
    if not 0 <= link < m:
        raise ValueError(f"`link` must be in [0, {m - 1}], got {link}")
    pts = joint_positions(finger, q, z_palm_mm=0.0)
    u = link_directions(finger, q)[link]
    n = _flexion_side(finger, u)
    p = pts[link] + s_mm * u + offset_mm * n
    jac = np.zeros((2, m))
    # Every joint k <= link rotates the point about joint k in the flexion sense: d p = omega x r,
    # with the planar "flexion rotation" R' r = (-s r_z, s r_x) in (x, z) for side s (checked by
    # FD).
    s = finger.side
    for k in range(link + 1):
        r = p - pts[k]
        jac[:, k] = (s * r[1], -s * r[0])
    return jac
