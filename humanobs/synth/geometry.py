"""Planar geometry of the synthetic scene: the column's cross-section and the kinematic hand.

All coordinates are millimetres in the table frame (x right, y up). Angles are degrees, CCW
positive, except the thumb's joint angles, which follow the marker set's convention (flexion = CW =
positive).

The hand (index on the left of the object, thumb on the right, wrist above):

* ``wrist -> index_mcp`` is the index metacarpal, rigid in the hand frame (orientation ``psi_deg``);
  then three links (``theta_i1..3`` at mcp, pip, dip, CCW = flexion positive);
* ``wrist -> thumb_mp`` is the thumb metacarpal; it may swing about the wrist by ``cmc_deg``
  (the thumb's CMC joint); then two links (``theta_t1..2`` at mp, ip, CW = flexion positive).

Every length scales with the hand span: the nominal hand (scale 1) has span
:data:`NOMINAL_SPAN_MM`, the distance between the tips in the spread pose (index ``theta_i1 = -25``,
thumb ``theta_t1 = -35``, all other joints straight).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from humanobs.exceptions import HumanobsError

# Nominal hand (scale 1); hand-frame offsets with the hand upright (fingers pointing down).
_INDEX_MC = (-24.0, -52.0)
_THUMB_MC = (24.0, -50.0)
_INDEX_LINKS = (40.0, 24.0, 21.0)
_THUMB_LINKS = (40.0, 34.0)
_INDEX_RADII = (9.0, 8.2, 7.5)
_THUMB_RADII = (10.0, 9.0)
_PALM_RADIUS = 9.0
_DIP_COUPLING = 0.75  # theta_i3 = 0.75 theta_i2 in the natural posture
_SPREAD_INDEX = (-25.0, 0.0, 0.0)
_SPREAD_THUMB = (-35.0, 0.0)


def _u(angle_deg: np.ndarray | float) -> np.ndarray:
    a = np.radians(angle_deg)
    return np.stack([np.cos(a), np.sin(a)], axis=-1)


def _ang(v: np.ndarray) -> np.ndarray:
    return np.degrees(np.arctan2(v[..., 1], v[..., 0]))


def wrap_deg(a: np.ndarray | float) -> np.ndarray:
    """Wrap angles into (-180, 180] [deg]."""
    return 180.0 - np.mod(180.0 - np.asarray(a, dtype=float), 360.0)


def rotate(v: np.ndarray, angle_deg: np.ndarray | float) -> np.ndarray:
    """Rotate 2-vectors ``v`` (..., 2) CCW by ``angle_deg`` (broadcast) [deg]."""
    a = np.radians(angle_deg)
    c, s = np.cos(a), np.sin(a)
    x, y = v[..., 0], v[..., 1]
    return np.stack([c * x - s * y, s * x + c * y], axis=-1)


@dataclass(frozen=True)
class ColumnSection:
    """Cross-section of the column object, centroid at the origin, flat side down at rotation 0.

    Attributes:
        shape: ``circle``, ``hexagon``, ``rectangle`` (square) or ``triangle`` (equilateral).
        circumference_mm: Perimeter of the section [mm].
    """

    shape: str
    circumference_mm: float

    def __post_init__(self) -> None:
        if self.shape not in ("circle", "hexagon", "rectangle", "triangle"):
            raise HumanobsError(f"ColumnSection: unknown shape {self.shape!r}")
        if not self.circumference_mm > 0:
            raise HumanobsError(
                f"ColumnSection: `circumference_mm` must be > 0, got {self.circumference_mm!r}"
            )

    @property
    def n_sides(self) -> int:
        """Number of sides (0 for the circle)."""
        return {"circle": 0, "hexagon": 6, "rectangle": 4, "triangle": 3}[self.shape]

    @property
    def circumradius_mm(self) -> float:
        """Radius of the circumscribed circle [mm]."""
        n = self.n_sides
        if n == 0:
            return self.circumference_mm / (2 * math.pi)
        return self.circumference_mm / n / (2 * math.sin(math.pi / n))

    @property
    def inradius_mm(self) -> float:
        """Radius of the inscribed circle (apothem) [mm]."""
        n = self.n_sides
        return self.circumradius_mm if n == 0 else self.circumradius_mm * math.cos(math.pi / n)

    @property
    def diameter_mm(self) -> float:
        """Equivalent diameter circumference / pi [mm] (the 'object diameter' of the signatures)."""
        return self.circumference_mm / math.pi

    def vertices(self, theta_deg: float = 0.0) -> np.ndarray:
        """Polygon vertices (n, 2) relative to the centroid, rotated by ``theta_deg`` [mm].

        The circle is returned as a 96-gon.
        """
        n = self.n_sides
        if n == 0:
            k = np.arange(96)
            return self.circumradius_mm * _u(theta_deg + k * 360.0 / 96)
        k = np.arange(n)
        return self.circumradius_mm * _u(theta_deg - 90.0 + 180.0 / n + k * 360.0 / n)

    def lowest_offset_mm(self, theta_deg: np.ndarray | float) -> np.ndarray:
        """Distance from the centroid down to the lowest point of the rotated section [mm]."""
        theta = np.asarray(theta_deg, dtype=float)
        n = self.n_sides
        if n == 0:
            return np.full_like(theta, self.circumradius_mm)
        k = np.arange(n)
        ang = theta[..., None] - 90.0 + 180.0 / n + k * 360.0 / n
        return -self.circumradius_mm * np.sin(np.radians(ang)).min(axis=-1)

    def highest_offset_mm(self, theta_deg: float) -> float:
        """Distance from the centroid up to the highest point of the rotated section [mm]."""
        if self.n_sides == 0:
            return self.circumradius_mm
        return float(self.vertices(theta_deg)[:, 1].max())

    def radial_mm(self, phi_deg: np.ndarray | float, theta_deg: np.ndarray | float) -> np.ndarray:
        """Distance from the centroid to the boundary along the world direction ``phi_deg`` [mm]."""
        phi = np.asarray(phi_deg, dtype=float) - np.asarray(theta_deg, dtype=float)
        n = self.n_sides
        if n == 0:
            return np.full_like(phi, self.circumradius_mm)
        sector = 360.0 / n
        rel = np.mod(phi + 90.0 + sector / 2, sector) - sector / 2  # angle to nearest edge normal
        return self.inradius_mm / np.cos(np.radians(rel))

    def tip_point(self, center: np.ndarray, theta_deg: np.ndarray | float,
                  phi_deg: np.ndarray | float, clearance_mm: float) -> np.ndarray:
        """Point ``clearance_mm`` outside the boundary along direction ``phi_deg`` (..., 2) [mm]."""
        r = self.radial_mm(phi_deg, theta_deg) + clearance_mm
        return np.asarray(center, dtype=float) + r[..., None] * _u(phi_deg)


@dataclass(frozen=True)
class HandModel:
    """Planar index finger + thumb, scaled to a hand span.

    Attributes:
        hand_span_mm: Distance thumb tip to index tip in the spread pose [mm].
    """

    hand_span_mm: float

    def __post_init__(self) -> None:
        if not 50.0 <= self.hand_span_mm <= 400.0:
            raise HumanobsError(f"HandModel: `hand_span_mm` must be in [50, 400], "
                                f"got {self.hand_span_mm!r}")

    @property
    def scale(self) -> float:
        """Length scale relative to the nominal hand [-]."""
        return self.hand_span_mm / NOMINAL_SPAN_MM

    @property
    def index_mc(self) -> np.ndarray:
        """Hand-frame offset wrist -> index_mcp (2,) [mm]."""
        return self.scale * np.array(_INDEX_MC)

    @property
    def thumb_mc(self) -> np.ndarray:
        """Hand-frame offset wrist -> thumb_mp at cmc 0 (2,) [mm]."""
        return self.scale * np.array(_THUMB_MC)

    @property
    def index_links(self) -> tuple[float, float, float]:
        """Lengths mcp->pip, pip->dip, dip->tip [mm]."""
        s = self.scale
        return (s * _INDEX_LINKS[0], s * _INDEX_LINKS[1], s * _INDEX_LINKS[2])

    @property
    def thumb_links(self) -> tuple[float, float]:
        """Lengths mp->ip, ip->tip [mm]."""
        return (self.scale * _THUMB_LINKS[0], self.scale * _THUMB_LINKS[1])

    @property
    def index_radii(self) -> tuple[float, ...]:
        """Drawn half-thickness of the index links [mm]."""
        return tuple(self.scale * r for r in _INDEX_RADII)

    @property
    def thumb_radii(self) -> tuple[float, ...]:
        """Drawn half-thickness of the thumb links [mm]."""
        return tuple(self.scale * r for r in _THUMB_RADII)

    @property
    def palm_radius(self) -> float:
        """Drawn half-thickness of the palm outline [mm]."""
        return self.scale * _PALM_RADIUS

    # ------------------------------------------------------------------ forward kinematics
    def forward(self, wrist: np.ndarray, psi_deg: np.ndarray, theta_index: np.ndarray,
                cmc_deg: np.ndarray, theta_thumb: np.ndarray) -> dict[str, np.ndarray]:
        """Marker positions of the hand.

        Args:
            wrist: Wrist positions (T, 2) [mm].
            psi_deg: Hand orientation (T,) [deg], 0 = upright.
            theta_index: theta_i1..3 (T, 3) [deg], CCW positive.
            cmc_deg: Thumb metacarpal swing about the wrist (T,) [deg], CCW positive.
            theta_thumb: theta_t1..2 (T, 2) [deg], CW positive.

        Returns:
            Marker name -> positions (T, 2) [mm] for the 8 hand markers.
        """
        l1, l2, l3 = self.index_links
        m1, m2 = self.thumb_links
        mcp = wrist + rotate(self.index_mc, psi_deg)
        a1 = self.index_mc_angle + psi_deg + theta_index[:, 0]
        a2 = a1 + theta_index[:, 1]
        a3 = a2 + theta_index[:, 2]
        pip = mcp + l1 * _u(a1)
        dip = pip + l2 * _u(a2)
        tip = dip + l3 * _u(a3)
        mp = wrist + rotate(self.thumb_mc, psi_deg + cmc_deg)
        b1 = self.thumb_mc_angle + psi_deg + cmc_deg - theta_thumb[:, 0]
        b2 = b1 - theta_thumb[:, 1]
        ip = mp + m1 * _u(b1)
        ttip = ip + m2 * _u(b2)
        return {"wrist": wrist, "index_mcp": mcp, "index_pip": pip, "index_dip": dip,
                "index_tip": tip, "thumb_mp": mp, "thumb_ip": ip, "thumb_tip": ttip}

    @property
    def index_mc_angle(self) -> float:
        """Direction of wrist -> index_mcp in the hand frame [deg]."""
        return float(_ang(np.array(_INDEX_MC)))

    @property
    def thumb_mc_angle(self) -> float:
        """Direction of wrist -> thumb_mp in the hand frame at cmc 0 [deg]."""
        return float(_ang(np.array(_THUMB_MC)))

    # ------------------------------------------------------------------ inverse kinematics
    def index_ik(self, mcp: np.ndarray, psi_deg: np.ndarray, tip: np.ndarray,
                 tip_angle_deg: np.ndarray) -> np.ndarray:
        """Joint angles theta_i1..3 (T, 3) [deg] placing the tip at ``tip`` with the distal link at
        absolute angle ``tip_angle_deg``; out-of-reach targets are approached as closely as
        possible.
        """
        l1, l2, l3 = self.index_links
        dip = tip - l3 * _u(tip_angle_deg)
        q1, q2 = _two_link(mcp, dip, l1, l2, flex_sign=1.0)
        theta1 = wrap_deg(q1 - self.index_mc_angle - psi_deg)
        theta3 = wrap_deg(tip_angle_deg - q1 - q2)
        return np.stack([theta1, q2, theta3], axis=-1)

    def thumb_ik(self, wrist: np.ndarray, psi_deg: np.ndarray, tip: np.ndarray,
                 tip_angle_deg: np.ndarray, *, follow: bool = True
                 ) -> tuple[np.ndarray, np.ndarray]:
        """CMC swing (T,) and theta_t1..2 (T, 2) [deg] for a thumb tip position and distal-link
        direction (absolute, CCW) [deg]. With ``follow`` the CMC branch starting nearest to 0 is
        followed in time, otherwise each row takes the branch nearest to 0.
        """
        m1, m2 = self.thumb_links
        rm = float(np.hypot(*self.thumb_mc))
        ip = tip - m2 * _u(tip_angle_deg)
        d_vec = ip - wrist
        d = np.maximum(np.hypot(d_vec[:, 0], d_vec[:, 1]), 1e-9)
        # mp on circle(wrist, rm) and circle(ip, m1): angle at the wrist between wrist->ip and
        # wrist->mp from the law of cosines (clamped when the circles do not meet).
        cos_w = np.clip((rm**2 + d**2 - m1**2) / (2 * rm * d), -1.0, 1.0)
        w = np.degrees(np.arccos(cos_w))
        base = _ang(d_vec)
        nominal = self.thumb_mc_angle + psi_deg
        dev = wrap_deg(np.stack([base + w, base - w], axis=-1) - nominal[:, None])
        # Follow one branch continuously (start nearest to cmc = 0): both are exact solutions,
        # they meet where the thumb is straight at the mp joint.
        if follow:
            cmc = np.empty(len(dev))
            prev = 0.0
            for k, (c0, c1) in enumerate(dev.tolist()):
                prev = c0 if abs(c0 - prev) <= abs(c1 - prev) else c1
                cmc[k] = prev
        else:
            cmc = np.where(np.abs(dev[:, 0]) <= np.abs(dev[:, 1]), dev[:, 0], dev[:, 1])
        mp = wrist + rm * _u(nominal + cmc)
        b1 = _ang(ip - mp)
        theta1 = wrap_deg(nominal + cmc - b1)
        theta2 = wrap_deg(b1 - tip_angle_deg)
        return cmc, np.stack([theta1, theta2], axis=-1)

    def natural_index_angle(self, mcp: np.ndarray, psi_deg: float, tip: np.ndarray) -> float:
        """Distal-link direction [deg] of a natural posture reaching ``tip`` from ``mcp``: the
        exact 3-link solution closest to the DIP-PIP coupling theta_i3 = 0.75 theta_i2 within
        comfortable joint ranges (searched over the distal direction)."""
        a = np.arange(-180.0, 90.1, 1.5)
        n = len(a)
        ps = np.full(n, float(psi_deg))
        q = self.index_ik(np.broadcast_to(mcp, (n, 2)), ps, np.broadcast_to(tip, (n, 2)), a)
        w = np.asarray(mcp, float) - rotate(self.index_mc, float(psi_deg))
        reached = self.forward(np.broadcast_to(w, (n, 2)), ps, q, np.zeros(n),
                               np.zeros((n, 2)))["index_tip"]
        err = np.hypot(*(reached - tip).T)
        cost = (100.0 * err**2 + _range_cost(q, _INDEX_NATURAL)
                + 0.01 * (q[:, 2] - _DIP_COUPLING * q[:, 1]) ** 2)
        return float(a[int(np.argmin(cost))])

    def natural_thumb_angle(self, wrist: np.ndarray, psi_deg: float, tip: np.ndarray) -> float:
        """Distal-link direction [deg] of a natural thumb posture reaching ``tip``: small CMC
        swing, joints within comfortable ranges (searched over the distal direction)."""
        a = np.arange(-270.0, 0.1, 1.5)
        n = len(a)
        ps = np.full(n, float(psi_deg))
        w = np.broadcast_to(np.asarray(wrist, float), (n, 2))
        cmc, q = self.thumb_ik(w, ps, np.broadcast_to(tip, (n, 2)), a, follow=False)
        reached = self.forward(w, ps, np.zeros((n, 3)), cmc, q)["thumb_tip"]
        err = np.hypot(*(reached - tip).T)
        cost = (100.0 * err**2 + _range_cost(np.column_stack([q, cmc]), _THUMB_NATURAL)
                + 0.02 * cmc**2 + 0.005 * (q[:, 1] - q[:, 0]) ** 2)
        return float(a[int(np.argmin(cost))])


_INDEX_NATURAL = (np.array([-20.0, 0.0, -5.0]), np.array([80.0, 100.0, 80.0]))
_THUMB_NATURAL = (np.array([-35.0, 0.0, -12.0]), np.array([70.0, 90.0, 12.0]))  # t1, t2, cmc


def _range_cost(q: np.ndarray, limits: tuple[np.ndarray, np.ndarray]) -> np.ndarray:
    lo, hi = limits
    return (np.maximum(lo - q, 0.0) ** 2 + np.maximum(q - hi, 0.0) ** 2).sum(axis=-1)


def _two_link(base: np.ndarray, target: np.ndarray, l1: float, l2: float,
              *, flex_sign: float) -> tuple[np.ndarray, np.ndarray]:
    """Absolute angle of link 1, relative CCW angle of link 2 [deg] (elbow sign ``flex_sign``)."""
    v = target - base
    d = np.hypot(v[..., 0], v[..., 1])
    d = np.clip(d, abs(l1 - l2) + 1e-6, l1 + l2 - 1e-6)
    cos2 = np.clip((d**2 - l1**2 - l2**2) / (2 * l1 * l2), -1.0, 1.0)
    q2 = flex_sign * np.degrees(np.arccos(cos2))
    r2 = np.radians(q2)
    q1 = _ang(v) - np.degrees(np.arctan2(l2 * np.sin(r2), l1 + l2 * np.cos(r2)))
    return q1, q2


def _nominal_span() -> float:
    index = np.array(_INDEX_MC) + sum(
        length * _u(float(_ang(np.array(_INDEX_MC))) + _SPREAD_INDEX[0]) for length in _INDEX_LINKS
    )
    b1 = float(_ang(np.array(_THUMB_MC))) - _SPREAD_THUMB[0]
    thumb = np.array(_THUMB_MC) + sum(length * _u(b1) for length in _THUMB_LINKS)
    return float(np.hypot(*(index - thumb)))


NOMINAL_SPAN_MM: float = _nominal_span()
"""Tip-to-tip distance of the nominal (scale 1) hand in the spread pose [mm]."""
