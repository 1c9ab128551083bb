"""Geometry of the initial adjustment motion (Sec. 2.3.5, Fig. 2.20): how far a box-like section's
near face advances when it tilts about its far bottom edge, its inverse, and where a fingertip on
the table wedges under a tilted bottom face. Pure functions, lengths [mm], angles [deg].
"""

from __future__ import annotations

import math

from robot.exceptions import InvalidCommand
from robot.strategies.base import check_positive


def _face_advance_mm(width_mm: float, height_mm: float, phi_rad: float, /) -> float:
    """How far [mm] the near face's point at ``height_mm`` has moved in after a tilt ``phi_rad``
    about the far bottom edge: ``w - (w cos phi - (h - w sin phi) tan phi)``."""
    w, h = width_mm, height_mm
    return w - (w * math.cos(phi_rad) - (h - w * math.sin(phi_rad)) * math.tan(phi_rad))


def max_advance_tilt_deg(width_mm: float, height_mm: float, /, *, limit_deg: float = 60.0) -> float:
    """Tilt [deg] in [0, ``limit_deg``] at which the face advance of :func:`tilt_for_advance_deg`
    is largest (``limit_deg`` when it still grows there).

    The advance ``w (1 - cos phi) + (h - w sin phi) tan phi`` has the derivative
    ``(h - w sin phi) / cos^2 phi``: it grows while the push height is above the turned near edge
    (``w sin phi < h``) and has its maximum at ``phi = asin(h / w)`` when ``h < w``.
    """
    if height_mm >= width_mm:
        return float(limit_deg)
    return float(min(math.degrees(math.asin(height_mm / width_mm)), limit_deg))


def tilt_for_advance_deg(width_mm: float, height_mm: float, advance_mm: float, /) -> float:
    """Tilt [deg] of a box-like section of ``width_mm`` turning about its far bottom edge when a
    fingertip at ``height_mm`` above the table pushes its near face in by ``advance_mm``.

    The face's point at height h after a tilt phi lies at ``w cos phi - (h - w sin phi) tan phi``
    from the pivot. The advance is monotonic only up to :func:`max_advance_tilt_deg` (at most
    60 deg); the inverse is found by bisection on that branch, and an advance at or beyond its
    maximum returns the tilt of the maximum.
    """
    w, h = width_mm, height_mm
    if advance_mm <= 0:
        return 0.0
    hi = math.radians(max_advance_tilt_deg(w, h))
    if _face_advance_mm(w, h, hi) <= advance_mm:
        return math.degrees(hi)
    lo = 0.0
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        if _face_advance_mm(w, h, mid) < advance_mm:
            lo = mid
        else:
            hi = mid
    return math.degrees(0.5 * (lo + hi))


def wedge_distance_mm(r_tip_mm: float, tilt_deg: float, /) -> float:
    """Distance [mm] from the pivot (the far bottom edge, on the table) of a fingertip centre that
    rests on the table and touches the bottom face of an object tilted by ``tilt_deg`` about
    that pivot: ``r / tan(tilt / 2)``.

    The tip centre (u, r) is at the distance r from the face line through the pivot at the angle
    phi: ``u sin phi - r cos phi = r``, so ``u = r (1 + cos phi) / sin phi = r / tan(phi / 2)``.
    A tip pushed closer to the pivot than this wedges the object beyond ``tilt_deg``.

    Raises:
        InvalidCommand: ``r_tip_mm`` not positive or ``tilt_deg`` not in (0, 180).
    """
    check_positive("r_tip_mm", r_tip_mm)
    if not (math.isfinite(tilt_deg) and 0 < tilt_deg < 180):
        raise InvalidCommand(f"`tilt_deg` must be in (0, 180) deg, got {tilt_deg!r}")
    return float(r_tip_mm / math.tan(math.radians(tilt_deg) / 2.0))
