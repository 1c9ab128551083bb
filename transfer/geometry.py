"""Object quantities the strategies depend on (dissertation Sec. 2.3, Fig. 2.8, 2.9, 2.12, 2.19,
2.21, 2.22).

Table frame of a section lying on the table: x horizontal, z up, table z = 0, the section's centroid
at ``(0, bottom_offset_mm)``. All lengths in [mm], angles in [deg] at the API.

* ``d_robot = L_o / L_r`` (Sec. 2.3) and its palm-sensor estimate ``pi * H_object / L_r``
  (Sec. 2.3.6, exact for a circle, an underestimate for polygons).
* ``theta_btm`` (Fig. 2.12): angle between the horizontal and the inward normal ``n_btm`` of the
  object at the point where a fingertip of diameter ``D_tip`` resting on the table touches it. For a
  circle of radius R and fingertip radius r: ``sin(theta_btm) = (R - r) / (R + r)``. For a polygon
  on a face it is the inclination of the inward normal of the lower side face (``90 - 360 / n`` deg
  for a regular n-gon: hexagon 30, square 0, triangle -30, negative when the face overhangs inward),
  as long as the fingertip touches that face and not the vertex above it.
* A horizontal push lifts the object only if ``theta_btm > 0`` (Fig. 2.19).
* ``beta_1, beta_2`` (Fig. 2.22): the object-side angles between the table and the edges at the two
  ends of the resting face; group (a) both > 90 deg, (b) one, (c) none (a rectangle's 90 deg is (c):
  it needs the initial adjustment motion, Sec. 2.3.5).
* ``W_f, W_t`` (Fig. 2.21): widths at the bottom and a bit higher; ``W_f < W_t`` = round bottom
  (circle, hexagon, ...), ``W_f >= W_t`` = triangle or rectangle.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq

from transfer.column import Circle, Rectangle, RegularPolygon
from transfer.exceptions import InvalidObject, InvalidParameter
from transfer.hand import Hand

Section = Circle | RegularPolygon | Rectangle

_TOL = 1e-9


def d_robot(circumference_mm: float, l_r_mm: float, /) -> float:
    """Normalised object size ``d_robot = L_o / L_r`` (Sec. 2.3).

    Args:
        circumference_mm: Object circumference L_o [mm].
        l_r_mm: Distance between the fingertips of the open hand L_r [mm].
    """
    if not (circumference_mm > 0 and l_r_mm > 0):
        raise InvalidParameter(
            f"L_o and L_r must be positive [mm], got {circumference_mm!r}, {l_r_mm!r}"
        )
    return float(circumference_mm / l_r_mm)


def d_robot_from_height(h_object_mm: float, l_r_mm: float, /) -> float:
    """Palm-sensor estimate ``d_robot ~ pi * H_object / L_r`` (Sec. 2.3.6)."""
    if not (h_object_mm > 0 and l_r_mm > 0):
        raise InvalidParameter(
            f"H_object and L_r must be positive [mm], got {h_object_mm!r}, {l_r_mm!r}"
        )
    return float(math.pi * h_object_mm / l_r_mm)


def d_tip_boundary(hand: Hand, /) -> float:
    """The size boundary ``pi * D_tip / L_r`` between groups B and C (Fig. 2.11)."""
    return float(math.pi * hand.d_tip_mm / hand.l_r_mm)


def inscribed_diameter_worst_mm(h_object_mm: float, /) -> float:
    """Diameter of the circle C for an unknown section of height H (Fig. 2.9(a)).

    The worst case is the equilateral triangle, whose inscribed circle has diameter ``2 H / 3``
    (its apothem is H / 3). Any convex section of height H contains a smaller or equal C only if it
    is thinner than the triangle, which the palm-sensor estimate cannot exclude; we follow the
    dissertation and take the triangle.
    """
    if not h_object_mm > 0:
        raise InvalidParameter(f"`h_object_mm` must be positive, got {h_object_mm!r}")
    return 2.0 * h_object_mm / 3.0


def table_vertices_mm(section: Section, /) -> np.ndarray | None:
    """(n, 2) polygon vertices (x, z) in the table frame (CCW), or ``None`` for a circle."""
    v = section.vertices_mm()
    if v is None:
        return None
    return np.asarray(v, dtype=float) + np.array([0.0, section.bottom_offset_mm])


# --------------------------------------------------------------------------- theta_btm


def _closest_on_polygon(p: np.ndarray, verts: np.ndarray) -> np.ndarray:
    """Closest point of the boundary of polygon ``verts`` (n, 2) to the point ``p`` (2,)."""
    a = verts
    b = np.roll(verts, -1, axis=0)
    ab = b - a
    t = np.clip(np.einsum("ij,ij->i", p - a, ab) / np.einsum("ij,ij->i", ab, ab), 0.0, 1.0)
    q = a + t[:, None] * ab
    return q[np.argmin(np.linalg.norm(q - p, axis=1))]


def _inside_convex(p: np.ndarray, verts: np.ndarray) -> bool:
    a = verts
    b = np.roll(verts, -1, axis=0)
    cross = (b[:, 0] - a[:, 0]) * (p[1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (p[0] - a[:, 0])
    return bool(np.all(cross >= -_TOL))


def bottom_contact(
    section: Section, d_tip_mm: float, /, *, side: int = 1, tip_height_mm: float | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """Where a fingertip resting on the table, pushed horizontally, touches the object (Fig. 2.12).

    Args:
        section: The cross-section, lying on the table in its resting pose.
        d_tip_mm: Fingertip diameter D_tip [mm].
        side: +1 = the fingertip comes from the right (x > 0), -1 = from the left.
        tip_height_mm: Height of the fingertip centre [mm]; default ``D_tip / 2`` (resting on the
            table); 0 = level with the object's bottom (a fingertip inserted under it).

    Returns:
        ``(contact_xz_mm (2,), n_btm (2,))``: the contact point in the table frame [mm] and the
        object's inward unit normal there (pointing from the fingertip into the object).
    """
    if side not in (-1, 1):
        raise InvalidParameter(f"`side` must be -1 or +1, got {side!r}")
    if not d_tip_mm > 0:
        raise InvalidParameter(f"`d_tip_mm` must be positive, got {d_tip_mm!r}")
    r = d_tip_mm / 2.0
    h_t = r if tip_height_mm is None else float(tip_height_mm)
    if not 0.0 <= h_t <= r:
        raise InvalidParameter(f"`tip_height_mm` must be in [0, D_tip/2], got {tip_height_mm!r}")
    if isinstance(section, Circle):
        big_r = section.diameter_mm / 2.0
        centre = np.array([0.0, big_r])
        dz = big_r - h_t
        tip = np.array([side * math.sqrt((big_r + r) ** 2 - dz * dz), h_t])
        n = (centre - tip) / (big_r + r)
        return tip + r * n, n
    verts = table_vertices_mm(section)
    assert verts is not None

    def gap(x: float) -> float:
        p = np.array([x, h_t])
        if _inside_convex(p, verts):
            return -r
        return float(np.linalg.norm(_closest_on_polygon(p, verts) - p)) - r

    x_far = side * (float(np.abs(verts[:, 0]).max()) + 2.0 * r + 1.0)
    lo, hi = sorted((0.0, x_far))
    x_root = brentq(gap, lo, hi, xtol=1e-12)
    tip = np.array([x_root, h_t])
    contact = _closest_on_polygon(tip, verts)
    n = contact - tip
    return contact, n / np.linalg.norm(n)


def theta_btm_deg(section: Section, d_tip_mm: float, /, *, tip_height_mm: float | None = None) -> (
    float
):
    """Bottom normal angle theta_btm [deg] (Fig. 2.12); the smaller of the two sides.

    Positive: a horizontal push has an upward component (Fig. 2.19(a)); zero for a rectangle;
    negative when the lower face overhangs inward (triangle, -30 deg). ``tip_height_mm`` as in
    :func:`bottom_contact` (default: the fingertip rests on the table).
    """
    angles = []
    for side in (-1, 1):
        _, n = bottom_contact(section, d_tip_mm, side=side, tip_height_mm=tip_height_mm)
        angles.append(math.degrees(math.atan2(n[1], abs(n[0]))))
    return float(min(angles))


def theta_btm_inserted_deg(section: Section, d_tip_mm: float, /) -> float:
    """theta_btm seen by a fingertip inserted under the object, its centre level with the object's
    bottom (Fig. 2.18(e), the regrasping-based grasps): ``sin = R / (R + r)`` for a circle."""
    return theta_btm_deg(section, d_tip_mm, tip_height_mm=0.0)


def can_lift_by_push(section: Section, d_tip_mm: float, /) -> bool:
    """True when a simple horizontal push produces an upward force (Fig. 2.19): theta_btm > 0."""
    return theta_btm_deg(section, d_tip_mm) > 1e-9


def bottom_face_length_mm(section: Section, /) -> float:
    """Length of the face the section rests on [mm] (0 for a circle)."""
    verts = table_vertices_mm(section)
    if verts is None:
        return 0.0
    on_table = verts[np.abs(verts[:, 1]) < 1e-9 * max(1.0, section.height_mm)]
    return float(on_table[:, 0].max() - on_table[:, 0].min()) if len(on_table) >= 2 else 0.0


def adjustment_tilt_deg(section: Section, d_tip_mm: float, /) -> float | None:
    """Tilt psi of the initial adjustment that lets a fingertip in under the object (Fig. 2.20(c)).

    The section is rotated about one end of its resting face until the other end is ``D_tip`` above
    the table: ``sin(psi) = D_tip / b`` with b the face length. ``None`` when ``b <= D_tip`` (no
    gap large enough for a fingertip can be made) or for a circle (no adjustment needed).
    """
    b = bottom_face_length_mm(section)
    if b <= d_tip_mm:
        return None
    return math.degrees(math.asin(d_tip_mm / b))


def theta_btm_after_adjustment_deg(section: Section, d_tip_mm: float, /) -> float | None:
    """theta_btm seen by the fingertip inserted into the gap after the initial adjustment [deg].

    After the tilt psi of :func:`adjustment_tilt_deg` the fingertip pushes the former resting face,
    whose inward normal is ``90 - psi`` deg above the horizontal (Fig. 2.20(d)). This is the angle
    the friction angle is compared with for the group-D2 objects (Sec. 2.3.5: after the insertion
    "we apply the same grasping mode as those taken for cylindrical objects"). ``None`` when no gap
    can be made.
    """
    psi = adjustment_tilt_deg(section, d_tip_mm)
    return None if psi is None else 90.0 - psi


# --------------------------------------------------------------------------- beta grouping


def beta_angles_deg(vertices_mm: np.ndarray, /) -> tuple[float, float]:
    """Object-side angles (beta_1 left, beta_2 right) between the table and the edges at the ends
    of the resting face (Fig. 2.22).

    Args:
        vertices_mm: (n, 2) vertices of a convex polygon (either orientation) resting on a face:
            the lowest y must be attained by exactly one edge.

    Raises:
        InvalidObject: fewer than 3 vertices, non-convex, or not resting on a face.
    """
    v = np.asarray(vertices_mm, dtype=float)
    if v.ndim != 2 or v.shape[1] != 2 or len(v) < 3 or not np.all(np.isfinite(v)):
        raise InvalidObject(f"`vertices_mm` must be a finite (n>=3, 2) array, got shape {v.shape}")
    area2 = np.sum(v[:, 0] * np.roll(v[:, 1], -1) - np.roll(v[:, 0], -1) * v[:, 1])
    if area2 < 0:
        v = v[::-1]
    e = np.roll(v, -1, axis=0) - v
    cross = e[:, 0] * np.roll(e[:, 1], -1) - e[:, 1] * np.roll(e[:, 0], -1)
    scale = float(np.ptp(v, axis=0).max())
    if np.any(cross < -1e-9 * scale**2):
        raise InvalidObject("`vertices_mm` must describe a convex polygon")
    tol = 1e-9 * scale
    low = np.flatnonzero(v[:, 1] < v[:, 1].min() + tol)
    if len(low) != 2:
        raise InvalidObject("the polygon must rest on a face (exactly two lowest vertices)")
    n = len(v)
    i_left, i_right = sorted(low, key=lambda i: v[i, 0])

    def interior(i: int) -> float:
        a = v[(i - 1) % n] - v[i]
        b = v[(i + 1) % n] - v[i]
        return math.degrees(math.atan2(abs(a[0] * b[1] - a[1] * b[0]), float(a @ b)))

    return interior(int(i_left)), interior(int(i_right))


def section_beta_angles_deg(section: Section, /) -> tuple[float, float]:
    """beta_1, beta_2 of a section [deg]; a circle has no edge and counts as 180 deg each."""
    verts = table_vertices_mm(section)
    if verts is None:
        return 180.0, 180.0
    return beta_angles_deg(verts)


def beta_group(beta_deg: tuple[float, float], /) -> str:
    """Fig. 2.22 group: ``"a"`` both beta > 90 deg, ``"b"`` exactly one, ``"c"`` none.

    90 deg itself is not "greater than pi/2" (a rectangle is group (c)); a tolerance of 1e-6 deg
    absorbs rounding.
    """
    n_obtuse = sum(b > 90.0 + 1e-6 for b in beta_deg)
    return {2: "a", 1: "b", 0: "c"}[n_obtuse]


def needs_initial_adjustment(section: Section, /) -> bool:
    """True for beta group (c) (triangle, rectangle): the initial adjustment motion comes first."""
    return beta_group(section_beta_angles_deg(section)) == "c"


# --------------------------------------------------------------------------- widths


def chord_width_mm(section: Section, z_mm: float, /) -> float:
    """Width of the section at height ``z_mm`` above the table [mm] (0 outside the section)."""
    h = section.height_mm
    if isinstance(section, Circle):
        big_r = section.diameter_mm / 2.0
        d = z_mm - big_r
        return 2.0 * math.sqrt(max(big_r * big_r - d * d, 0.0))
    verts = table_vertices_mm(section)
    assert verts is not None
    if z_mm < -_TOL * h or z_mm > h * (1 + _TOL):
        return 0.0
    xs: list[float] = []
    a, b = verts, np.roll(verts, -1, axis=0)
    for (x0, z0), (x1, z1) in zip(a, b, strict=True):
        if abs(z1 - z0) < _TOL * h:
            if abs(z0 - z_mm) < _TOL * h:
                xs += [x0, x1]
            continue
        t = (z_mm - z0) / (z1 - z0)
        if -_TOL <= t <= 1 + _TOL:
            xs.append(x0 + t * (x1 - x0))
    return float(max(xs) - min(xs)) if xs else 0.0


def bottom_widths_mm(
    section: Section, /, *, z_f_mm: float = 0.0, z_t_mm: float | None = None
) -> tuple[float, float]:
    """``(W_f, W_t)`` [mm]: widths at the bottom and a bit higher (Fig. 2.21).

    Args:
        section: The section in its resting pose.
        z_f_mm: Height of the "bottom" measurement [mm] (default: the table).
        z_t_mm: Height of the higher measurement [mm]; default ``H_object / 4`` (below the widest
            point of every regular section, so a round bottom gives ``W_f < W_t``).
    """
    h = section.height_mm
    z_t = h / 4.0 if z_t_mm is None else z_t_mm
    if not 0.0 <= z_f_mm < z_t <= h:
        raise InvalidParameter(
            f"need 0 <= z_f_mm < z_t_mm <= H_object ({h} mm), got {z_f_mm!r}, {z_t!r}"
        )
    return chord_width_mm(section, z_f_mm), chord_width_mm(section, z_t)


def round_bottom(w_f_mm: float, w_t_mm: float, /, *, rel_tol: float = 1e-6) -> bool:
    """``W_f < W_t`` (beyond a relative tolerance): pentagon, hexagon, circle, ... (Sec. 2.3.6)."""
    return w_f_mm < w_t_mm - rel_tol * max(abs(w_t_mm), 1.0)


# --------------------------------------------------------------------------- object pose, distances


@dataclass(frozen=True)
class ObjectPose:
    """Planar object pose: centroid p_B (x, z) [mm] and rotation theta_B [deg] (CCW about +y)."""

    x_mm: float
    z_mm: float
    theta_deg: float = 0.0

    def __post_init__(self) -> None:
        for name in ("x_mm", "z_mm", "theta_deg"):
            if not math.isfinite(getattr(self, name)):
                raise InvalidParameter(f"`{name}` must be finite, got {getattr(self, name)!r}")

    @property
    def p_xz(self) -> np.ndarray:
        return np.array([self.x_mm, self.z_mm])


def point_segment_distance(p: np.ndarray, a: np.ndarray, b: np.ndarray, /) -> np.ndarray:
    """Distance from points to segments, broadcast over leading axes: (..., 2) -> (...) [mm]."""
    ab = b - a
    denom = np.maximum(np.sum(ab * ab, axis=-1), 1e-300)
    t = np.clip(np.sum((p - a) * ab, axis=-1) / denom, 0.0, 1.0)
    return np.linalg.norm(p - (a + t[..., None] * ab), axis=-1)


def _cross(u: np.ndarray, v: np.ndarray) -> np.ndarray:
    return u[..., 0] * v[..., 1] - u[..., 1] * v[..., 0]


def segment_segment_distance(
    a: np.ndarray, b: np.ndarray, c: np.ndarray, d: np.ndarray, /
) -> np.ndarray:
    """Distance between segments ab and cd (0 when they cross), broadcast: (..., 2) -> (...)."""
    dist = np.minimum(
        np.minimum(point_segment_distance(a, c, d), point_segment_distance(b, c, d)),
        np.minimum(point_segment_distance(c, a, b), point_segment_distance(d, a, b)),
    )
    d1, d2 = _cross(b - a, c - a), _cross(b - a, d - a)
    d3, d4 = _cross(d - c, a - c), _cross(d - c, b - c)
    crossing = (d1 * d2 < 0) & (d3 * d4 < 0)
    return np.where(crossing, 0.0, dist)


def section_outline(section: Section, pose: ObjectPose, /) -> np.ndarray | None:
    """(n, 2) world vertices of a polygonal section at ``pose`` (None for a circle)."""
    v = section.vertices_mm()
    if v is None:
        return None
    th = math.radians(pose.theta_deg)
    rot = np.array([[math.cos(th), -math.sin(th)], [math.sin(th), math.cos(th)]])
    return np.asarray(v, dtype=float) @ rot.T + pose.p_xz


def segment_section_distance(
    a: np.ndarray, b: np.ndarray, section: Section, pose: ObjectPose, /
) -> np.ndarray:
    """Distance between segments (..., 2) and the section's area (0 when they overlap) [mm]."""
    if isinstance(section, Circle):
        return np.maximum(point_segment_distance(pose.p_xz, a, b) - section.diameter_mm / 2, 0.0)
    verts = section_outline(section, pose)
    assert verts is not None
    c, d = verts, np.roll(verts, -1, axis=0)
    dist = segment_segment_distance(a[..., None, :], b[..., None, :], c, d).min(axis=-1)
    inside = np.all(_cross(d - c, a[..., None, :] - c) >= 0, axis=-1)
    return np.where(inside, 0.0, dist)
