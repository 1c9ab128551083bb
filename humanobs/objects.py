"""Cross-section geometry of the column objects, from the manifest's shape and circumference.

The recordings only give an object's ``object_shape`` and ``object_circumference_mm`` (L_o); the
event detection needs its size (to normalise distances) and the height of the end-face centre above
the table when the object rests on a face (to estimate the table height from the object's initial
rest).

Shapes (dissertation Fig. 2.1; the rectangular objects have a square section, hexagon and triangle
are regular, every polygon rests on a face):

============  ==============  ===================  ===========================  ==============
shape         side s [mm]     height H [mm]        centroid above table [mm]    half base [mm]
============  ==============  ===================  ===========================  ==============
circle        (D = L/pi)      D                    D/2                          0
hexagon       L/6             s*sqrt(3)            s*sqrt(3)/2                  s/2
rectangle     L/4             s                    s/2                          s/2
triangle      L/3             s*sqrt(3)/2          s*sqrt(3)/6 (= H/3)          s/2
============  ==============  ===================  ===========================  ==============

The *equivalent diameter* ``L/pi`` (the diameter of the circle with the same circumference) is the
length all event features are normalised by ("object diameters" in DESIGN.md). ``humanobs`` does not
import ``transfer``; these few formulas are duplicated on purpose.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from humanobs.exceptions import TrialSpecError

SHAPES: tuple[str, ...] = ("circle", "hexagon", "rectangle", "triangle")
"""The cross-section shapes a manifest may name (``square`` is accepted as ``rectangle``)."""

_ALIASES = {"square": "rectangle"}


@dataclass(frozen=True)
class ObjectGeometry:
    """Size of a column object's cross-section resting on a face.

    Attributes:
        shape: One of :data:`SHAPES`.
        circumference_mm: Circumference L_o of the cross-section [mm], > 0.
    """

    shape: str
    circumference_mm: float

    def __post_init__(self) -> None:
        shape = _ALIASES.get(self.shape, self.shape)
        if shape not in SHAPES:
            raise TrialSpecError(
                f"object_shape: unknown shape {self.shape!r}; valid shapes: {', '.join(SHAPES)}"
            )
        object.__setattr__(self, "shape", shape)
        c = self.circumference_mm
        if c is None or isinstance(c, bool) or not (math.isfinite(float(c)) and float(c) > 0):
            raise TrialSpecError(
                f"object_circumference_mm: must be a positive number [mm], got {c!r}"
            )
        object.__setattr__(self, "circumference_mm", float(c))

    @property
    def side_mm(self) -> float:
        """Side length s of a polygonal section [mm] (the diameter for a circle)."""
        n = {"circle": None, "hexagon": 6, "rectangle": 4, "triangle": 3}[self.shape]
        return self.equivalent_diameter_mm if n is None else self.circumference_mm / n

    @property
    def equivalent_diameter_mm(self) -> float:
        """L_o / pi: diameter of the circle with the same circumference [mm]."""
        return self.circumference_mm / math.pi

    @property
    def height_mm(self) -> float:
        """Height H_object of the section resting on a face [mm]."""
        s = self.side_mm
        return {
            "circle": s,
            "hexagon": s * math.sqrt(3.0),
            "rectangle": s,
            "triangle": s * math.sqrt(3.0) / 2.0,
        }[self.shape]

    @property
    def centroid_height_mm(self) -> float:
        """Height of the centroid (end-face centre marker) above the table at rest [mm]."""
        if self.shape == "triangle":
            return self.height_mm / 3.0
        return self.height_mm / 2.0

    @property
    def half_base_mm(self) -> float:
        """Horizontal distance from the centroid to the bottom edges (pivots) at rest [mm]; 0 for a
        circle, which has no edge."""
        return 0.0 if self.shape == "circle" else self.side_mm / 2.0

    def depth_below_centroid_mm(self, rotation_deg: np.ndarray, /) -> np.ndarray:
        """Depth of the section's lowest point below its centroid after a rotation from rest [mm].

        Args:
            rotation_deg: (T,) rotation from the resting pose (on a face), CCW positive [deg].

        Returns:
            (T,) depth [mm]; ``centroid_height_mm`` at zero rotation.
        """
        rot = np.deg2rad(np.asarray(rotation_deg, dtype=float))
        if self.shape == "circle":
            return np.full(rot.shape, self.equivalent_diameter_mm / 2.0)
        n = {"hexagon": 6, "rectangle": 4, "triangle": 3}[self.shape]
        r = self.side_mm / (2.0 * math.sin(math.pi / n))
        a = -math.pi / 2 - math.pi / n + 2 * math.pi * np.arange(n) / n
        return -np.min(r * np.sin(a[None, :] + rot.reshape(-1)[:, None]), axis=1).reshape(rot.shape)


def object_geometry(shape: str, circumference_mm: float, /) -> ObjectGeometry:
    """The geometry of an object given as in the manifest.

    Args:
        shape: ``circle``, ``hexagon``, ``rectangle`` (square section; ``square`` also accepted) or
            ``triangle``.
        circumference_mm: Circumference L_o [mm].

    Returns:
        The validated :class:`ObjectGeometry`.

    Raises:
        TrialSpecError: Unknown shape (the message lists the valid ones) or a non-positive
            circumference.
    """
    return ObjectGeometry(shape, circumference_mm)
