"""Finger-plane kinematics the strategies need (the robot knows its own geometry).

Finger-plane coordinates: ``a`` = distance outwards from the finger's base joint (away from the
palm centre) [mm], ``d`` = depth below the base joints' plane [mm]. With cumulative link angle
``phi`` a link points along ``(cos phi, sin phi)`` in (a, d), the same convention as
:mod:`transfer.kinematics` (``x = base_x + side * a``, ``z = z_palm - d``).
"""

from __future__ import annotations

import math

import numpy as np

from robot.exceptions import InvalidCommand
from transfer.hand import Finger
from transfer.kinematics import joint_positions


def tip_position_ad(finger: Finger, q_rad: np.ndarray, /) -> tuple[float, float]:
    """Fingertip centre (a, d) [mm] for joint angles ``q_rad`` (m,) [rad]."""
    pts = joint_positions(finger, np.asarray(q_rad, dtype=float), z_palm_mm=0.0)
    x, z = pts[-1]
    return float(finger.side * (x - finger.base_x_mm)), float(-z)


def ik_tip_fixed_distal(
    finger: Finger, a_mm: float, d_mm: float, /, *, theta_last_rad: float
) -> tuple[float, float]:
    """Joint 1 and 2 angles putting the fingertip centre at (a, d) with the last joint fixed.

    The distal links (2 .. m, with joints 3 .. m at ``theta_last_rad``) act as one rigid link; the
    elbow (joint 2) takes the flexed branch.

    Args:
        finger: A finger with 3 links.
        a_mm: Outward distance of the tip centre from the base joint [mm].
        d_mm: Depth of the tip centre below the base joint [mm].
        theta_last_rad: Angle of the last joint [rad].

    Returns:
        (theta_1, theta_2) [rad].

    Raises:
        InvalidCommand: the point is out of reach or the finger does not have 3 links.
    """
    if finger.n_joints != 3:
        raise InvalidCommand(f"the approach IK needs 3-link fingers, got {finger.n_joints} links")
    l1, l2, l3 = finger.link_lengths_mm
    cx = l2 + l3 * math.cos(theta_last_rad)
    cy = l3 * math.sin(theta_last_rad)
    lp = math.hypot(cx, cy)
    delta = math.atan2(cy, cx)
    r2 = a_mm * a_mm + d_mm * d_mm
    cos_b = (r2 - l1 * l1 - lp * lp) / (2.0 * l1 * lp)
    if not -1.0 <= cos_b <= 1.0:
        raise InvalidCommand(
            f"fingertip target (a={a_mm:.1f}, d={d_mm:.1f}) mm is out of reach "
            f"(reach {abs(l1 - lp):.1f}..{l1 + lp:.1f} mm)"
        )
    beta = math.acos(cos_b)
    phi1 = math.atan2(d_mm, a_mm) - math.atan2(lp * math.sin(beta), l1 + lp * math.cos(beta))
    return phi1, beta - delta
