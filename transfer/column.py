"""Column objects lying on a table, described by their cross-section (dissertation Sec. 2.3, A2-1).

Cross-section frame: origin at the centroid, x horizontal, y up; the section rests on the table on
its lowest face (polygons) so the table is the line ``y = -height_mm / 2`` only for centrally
symmetric sections; use :attr:`bottom_offset_mm` (centroid height above the table). All lengths in
[mm], mass in [kg], angles in [deg], contact stiffness in [N/mm].
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from types import MappingProxyType
from typing import Protocol

import numpy as np

from transfer.exceptions import InvalidObject

SHAPES: tuple[str, ...] = ("circle", "hexagon", "rectangle", "triangle")
"""The cross-section names (dissertation Fig. 2.1): one vocabulary for the CLI, the sweeps, the
planner and the manifest's ``object_shape`` (``humanobs.objects.SHAPES`` holds the same names)."""

SHAPE_ALIASES: Mapping[str, str] = MappingProxyType({"square": "rectangle"})
"""Other accepted names -> the section name they stand for (the dissertation's rectangular objects
have a square section, so ``square`` is ``rectangle``)."""

SHAPE_NAMES: tuple[str, ...] = SHAPES + tuple(SHAPE_ALIASES)
"""Every accepted name: :data:`SHAPES`, then the aliases."""


def canonical_shape(shape: str, /) -> str:
    """The section name that ``shape`` stands for: one of :data:`SHAPES`.

    Raises:
        InvalidObject: ``shape`` is not a name of :data:`SHAPE_NAMES` (the message lists them).

    Examples:
        >>> canonical_shape("square"), canonical_shape("hexagon")
        ('rectangle', 'hexagon')
    """
    if isinstance(shape, str):
        if shape in SHAPES:
            return shape
        if shape in SHAPE_ALIASES:
            return SHAPE_ALIASES[shape]
    aliases = ", ".join(f"{a} = {s}" for a, s in SHAPE_ALIASES.items())
    raise InvalidObject(f"unknown shape {shape!r}; valid shapes: {', '.join(SHAPES)} "
                        f"(also {aliases})")


def _check_positive(name: str, value: float | None) -> None:
    if value is None or not (math.isfinite(value) and value > 0):
        raise InvalidObject(f"`{name}` must be a positive number, got {value!r}")


class CrossSection(Protocol):
    """What every cross-section provides."""

    @property
    def shape(self) -> str: ...
    @property
    def circumference_mm(self) -> float: ...
    @property
    def height_mm(self) -> float: ...
    @property
    def width_mm(self) -> float: ...
    @property
    def inscribed_diameter_mm(self) -> float: ...
    @property
    def bottom_offset_mm(self) -> float: ...
    def vertices_mm(self) -> np.ndarray | None: ...


@dataclass(frozen=True)
class Circle:
    """Circular cross-section of diameter ``diameter_mm``."""

    diameter_mm: float

    def __post_init__(self) -> None:
        _check_positive("diameter_mm", self.diameter_mm)

    shape = "circle"

    @property
    def circumference_mm(self) -> float:
        return math.pi * self.diameter_mm

    @property
    def height_mm(self) -> float:
        return self.diameter_mm

    @property
    def width_mm(self) -> float:
        return self.diameter_mm

    @property
    def inscribed_diameter_mm(self) -> float:
        return self.diameter_mm

    @property
    def bottom_offset_mm(self) -> float:
        return self.diameter_mm / 2.0

    def vertices_mm(self) -> None:
        """A circle has no vertices."""
        return None


@dataclass(frozen=True)
class RegularPolygon:
    """Regular n-gon of side ``side_mm`` resting on one face (triangle n=3, square 4, hexagon 6)."""

    n_sides: int
    side_mm: float

    def __post_init__(self) -> None:
        if not isinstance(self.n_sides, int) or self.n_sides < 3:
            raise InvalidObject(f"`n_sides` must be an integer >= 3, got {self.n_sides!r}")
        _check_positive("side_mm", self.side_mm)

    @property
    def shape(self) -> str:
        names = {3: "triangle", 4: "square", 6: "hexagon"}
        return names.get(self.n_sides, f"polygon{self.n_sides}")

    @property
    def circumradius_mm(self) -> float:
        return self.side_mm / (2.0 * math.sin(math.pi / self.n_sides))

    @property
    def apothem_mm(self) -> float:
        return self.side_mm / (2.0 * math.tan(math.pi / self.n_sides))

    @property
    def circumference_mm(self) -> float:
        return self.n_sides * self.side_mm

    @property
    def height_mm(self) -> float:
        """Height H_object when resting on a face."""
        if self.n_sides % 2 == 0:
            return 2.0 * self.apothem_mm
        return self.apothem_mm + self.circumradius_mm

    @property
    def width_mm(self) -> float:
        v = self.vertices_mm()
        return float(v[:, 0].max() - v[:, 0].min())

    @property
    def inscribed_diameter_mm(self) -> float:
        return 2.0 * self.apothem_mm

    @property
    def bottom_offset_mm(self) -> float:
        """Height of the centroid above the table [mm]."""
        return self.apothem_mm

    def vertices_mm(self) -> np.ndarray:
        """(n, 2) vertices, CCW, centroid at the origin, bottom face horizontal at y = -apothem."""
        n = self.n_sides
        start = -math.pi / 2 - math.pi / n
        ang = start + 2 * math.pi * np.arange(n) / n
        return self.circumradius_mm * np.column_stack([np.cos(ang), np.sin(ang)])


@dataclass(frozen=True)
class Rectangle:
    """Rectangular cross-section ``width_mm`` (horizontal) x ``height_mm`` (vertical)."""

    width_mm: float
    height_mm: float

    def __post_init__(self) -> None:
        _check_positive("width_mm", self.width_mm)
        _check_positive("height_mm", self.height_mm)

    @property
    def shape(self) -> str:
        return "rectangle"

    @property
    def circumference_mm(self) -> float:
        return 2.0 * (self.width_mm + self.height_mm)

    @property
    def inscribed_diameter_mm(self) -> float:
        return min(self.width_mm, self.height_mm)

    @property
    def bottom_offset_mm(self) -> float:
        return self.height_mm / 2.0

    def vertices_mm(self) -> np.ndarray:
        """(4, 2) vertices, CCW from bottom-left, centroid at the origin."""
        w, h = self.width_mm / 2.0, self.height_mm / 2.0
        return np.array([[-w, -h], [w, -h], [w, h], [-w, h]])


def section_from_height(shape: str, h_object_mm: float) -> Circle | RegularPolygon | Rectangle:
    """The cross-section of the given shape whose height on the table is ``h_object_mm``.

    ``shape`` is a name of :data:`SHAPE_NAMES`: ``rectangle`` (and its alias ``square``) gives a
    square (the dissertation's rectangular objects have a square section); ``hexagon`` and
    ``triangle`` are regular.

    Raises:
        InvalidObject: unknown shape (the message lists the valid ones) or non-positive height.
    """
    shape = canonical_shape(shape)
    _check_positive("h_object_mm", h_object_mm)
    if shape == "circle":
        return Circle(h_object_mm)
    if shape == "rectangle":
        return Rectangle(h_object_mm, h_object_mm)
    if shape == "hexagon":
        return RegularPolygon(6, h_object_mm / math.sqrt(3.0))
    return RegularPolygon(3, h_object_mm * 2.0 / math.sqrt(3.0))


@dataclass(frozen=True)
class Column:
    """A column object lying on the table with its axis horizontal.

    Attributes:
        section: Cross-section (Circle, RegularPolygon or Rectangle).
        alpha_deg: Friction angle alpha between the object and the finger links [deg];
            mu = tan(alpha). Must be in (0, 90).
        mass_kg: Mass m_B [kg].
        length_mm: Length along the axis [mm].
        kp_N_per_mm: Optional 3x3 contact stiffness K_P per contact [N/mm] (row-major nested tuple).
        surface: Free label ("paper", "rubber", ...), for reports.
    """

    section: Circle | RegularPolygon | Rectangle
    alpha_deg: float
    mass_kg: float = 0.04
    length_mm: float = 100.0
    kp_N_per_mm: tuple[tuple[float, float, float], ...] | None = None
    surface: str = ""

    def __post_init__(self) -> None:
        if self.section is None:
            raise InvalidObject("`section` is required")
        if self.alpha_deg is None or not (0.0 < self.alpha_deg < 90.0):
            raise InvalidObject(
                f"`alpha_deg` (friction angle) must be in (0, 90) deg, got {self.alpha_deg!r}"
            )
        _check_positive("mass_kg", self.mass_kg)
        _check_positive("length_mm", self.length_mm)
        if self.kp_N_per_mm is not None:
            kp = np.asarray(self.kp_N_per_mm, dtype=float)
            if kp.shape != (3, 3) or not np.all(np.isfinite(kp)):
                raise InvalidObject(f"`kp_N_per_mm` must be a finite 3x3 matrix, got {kp.tolist()}")
            if np.any(np.linalg.eigvalsh((kp + kp.T) / 2) <= 0):
                raise InvalidObject("`kp_N_per_mm` must be positive definite")

    @classmethod
    def from_mu(
        cls, section: Circle | RegularPolygon | Rectangle, mu: float, **kwargs: object
    ) -> Column:
        """Build from the friction coefficient mu = tan(alpha) (> 0)."""
        if mu is None or not (math.isfinite(mu) and mu > 0):
            raise InvalidObject(f"`mu` must be a positive number, got {mu!r}")
        return cls(section=section, alpha_deg=math.degrees(math.atan(mu)), **kwargs)  # type: ignore[arg-type]

    @property
    def mu(self) -> float:
        return math.tan(math.radians(self.alpha_deg))

    @property
    def shape(self) -> str:
        return self.section.shape

    @property
    def h_object_mm(self) -> float:
        return self.section.height_mm

    @property
    def circumference_mm(self) -> float:
        """L_o [mm]."""
        return self.section.circumference_mm

    @property
    def kp_matrix(self) -> np.ndarray | None:
        return None if self.kp_N_per_mm is None else np.asarray(self.kp_N_per_mm, dtype=float)


def section_to_dict(section: Circle | RegularPolygon | Rectangle, /) -> dict[str, object]:
    """JSON-friendly description of a section (inverse: :func:`section_from_dict`)."""
    if isinstance(section, Circle):
        return {"type": "circle", "diameter_mm": section.diameter_mm}
    if isinstance(section, RegularPolygon):
        return {"type": "regular_polygon", "n_sides": section.n_sides, "side_mm": section.side_mm}
    if isinstance(section, Rectangle):
        return {"type": "rectangle", "width_mm": section.width_mm, "height_mm": section.height_mm}
    raise InvalidObject(f"unknown section type {type(section).__name__}")


def section_from_dict(data: dict[str, object], /) -> Circle | RegularPolygon | Rectangle:
    """Inverse of :func:`section_to_dict`."""
    kind = data.get("type")
    kw = {k: v for k, v in data.items() if k != "type"}
    try:
        if kind == "circle":
            return Circle(**kw)  # type: ignore[arg-type]
        if kind == "regular_polygon":
            return RegularPolygon(**kw)  # type: ignore[arg-type]
        if kind == "rectangle":
            return Rectangle(**kw)  # type: ignore[arg-type]
    except TypeError as exc:
        raise InvalidObject(f"bad section description {data!r}: {exc}") from None
    raise InvalidObject(
        f"unknown section type {kind!r}; valid: circle, regular_polygon, rectangle"
    )


def column_to_dict(column: Column, /) -> dict[str, object]:
    """JSON-friendly description of a column (inverse: :func:`column_from_dict`)."""
    return {
        "shape": column.shape,
        "section": section_to_dict(column.section),
        "alpha_deg": column.alpha_deg,
        "mu": column.mu,
        "mass_kg": column.mass_kg,
        "length_mm": column.length_mm,
        "kp_N_per_mm": (
            None if column.kp_N_per_mm is None else [list(r) for r in column.kp_N_per_mm]
        ),
        "surface": column.surface,
        "h_object_mm": column.h_object_mm,
        "circumference_mm": column.circumference_mm,
    }


def column_from_dict(data: dict[str, object], /) -> Column:
    """Inverse of :func:`column_to_dict` (derived entries such as ``mu`` are ignored)."""
    kp = data.get("kp_N_per_mm")
    return Column(
        section=section_from_dict(data["section"]),  # type: ignore[arg-type]
        alpha_deg=float(data["alpha_deg"]),  # type: ignore[arg-type]
        mass_kg=float(data.get("mass_kg", 0.04)),  # type: ignore[arg-type]
        length_mm=float(data.get("length_mm", 100.0)),  # type: ignore[arg-type]
        kp_N_per_mm=None if kp is None else tuple(tuple(float(v) for v in r) for r in kp),  # type: ignore[union-attr]
        surface=str(data.get("surface", "")),
    )
