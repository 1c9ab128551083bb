"""Projection of 3-D lab-frame marker positions [mm] onto the 2-D grasp (table) plane.

The table frame: ``y`` is up (the lab's up axis projected into the plane), ``x`` runs along the
table in the plane, ``n = x cross y`` is the plane normal, so ``(x, y, n)`` is right-handed: an
observer on the ``+n`` side sees ``x`` to the right and ``y`` up, as in a side-view video whose
image y axis is flipped. Coordinates are ``(p . x, p . y)`` [mm] about the lab origin.

With ``plane="fit"`` the plane is the least-squares plane of the chosen markers over the trial
(the normal is the smallest principal axis of their samples); ``y`` is the up axis projected into
it; ``x = y cross n``. The fitted normal has no sign of its own, so the sign is fixed by the rule:
``x`` has a positive component along lab X (along lab Y when ``x`` is perpendicular to lab X,
e.g. when X is the up axis).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from humanobs.formats._core import MarkerFileError

_AXES = {"x": 0, "y": 1, "z": 2}


@dataclass(frozen=True)
class Projection:
    """How 3-D positions map to the table plane.

    Attributes:
        x_axis: Lab-frame vector along the table (with ``y_axis``), or ``None`` to fit the plane.
        y_axis: Lab-frame up vector in the plane, or ``None`` to fit the plane.
        up_axis: Lab up axis for ``plane="fit"``: ``"x"``, ``"y"`` or ``"z"`` (default).
        fit_markers: Names of the markers the plane is fitted to; ``None`` = every marker read.
    """

    x_axis: tuple[float, float, float] | None = None
    y_axis: tuple[float, float, float] | None = None
    up_axis: str = "z"
    fit_markers: tuple[str, ...] | None = None

    def __post_init__(self) -> None:
        if (self.x_axis is None) != (self.y_axis is None):
            raise MarkerFileError("projection: give both x_axis and y_axis, or neither (plane fit)")
        if self.up_axis not in _AXES:
            raise MarkerFileError(
                f"projection: up_axis must be one of 'x', 'y', 'z', got {self.up_axis!r}"
            )
        for label, vec in (("x_axis", self.x_axis), ("y_axis", self.y_axis)):
            if vec is not None:
                arr = np.asarray(vec, dtype=float)
                if arr.shape != (3,) or not np.all(np.isfinite(arr)) or np.linalg.norm(arr) == 0:
                    raise MarkerFileError(
                        f"projection: {label} must be a non-zero 3-vector, got {vec!r}"
                    )
                object.__setattr__(self, label, tuple(float(v) for v in arr))
        if self.fit_markers is not None:
            object.__setattr__(self, "fit_markers", tuple(self.fit_markers))

    @property
    def fit(self) -> bool:
        """True when the plane is fitted to the data (no axes given)."""
        return self.x_axis is None


def axes_from_vectors(
    x_axis: np.ndarray | tuple[float, ...], y_axis: np.ndarray | tuple[float, ...]
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Unit table axes from user vectors.

    Args:
        x_axis: ``(3,)`` lab vector along the table.
        y_axis: ``(3,)`` lab up vector; must be perpendicular to ``x_axis`` within 1 deg.

    Returns:
        ``(x, y, n)`` unit vectors, ``n = x cross y``.

    Raises:
        MarkerFileError: zero vectors or not perpendicular.
    """
    x = np.asarray(x_axis, dtype=float)
    y = np.asarray(y_axis, dtype=float)
    if np.linalg.norm(x) == 0 or np.linalg.norm(y) == 0:
        raise MarkerFileError("projection: x_axis and y_axis must be non-zero")
    x = x / np.linalg.norm(x)
    y = y / np.linalg.norm(y)
    if abs(float(x @ y)) > np.sin(np.deg2rad(1.0)):
        angle = np.rad2deg(np.arccos(np.clip(x @ y, -1, 1)))
        raise MarkerFileError(
            f"projection: x_axis and y_axis must be perpendicular (within 1 deg), "
            f"they are {angle:.1f} deg apart"
        )
    y = y - (y @ x) * x
    y /= np.linalg.norm(y)
    return x, y, np.cross(x, y)


def fit_plane_axes(
    points_mm: np.ndarray, /, *, up_axis: str = "z"
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Table axes of the least-squares plane through points.

    Args:
        points_mm: ``(..., 3)`` lab positions [mm]; NaN rows are ignored.
        up_axis: Lab up axis, ``"x"``, ``"y"`` or ``"z"``.

    Returns:
        ``(x, y, n)`` unit vectors (sign rule in the module docstring).

    Raises:
        MarkerFileError: fewer than 3 finite points, points on a line, or the up axis is
            (within 5 deg) normal to the plane.
    """
    if up_axis not in _AXES:
        raise MarkerFileError(f"projection: up_axis must be 'x', 'y' or 'z', got {up_axis!r}")
    pts = np.asarray(points_mm, dtype=float).reshape(-1, 3)
    pts = pts[np.all(np.isfinite(pts), axis=1)]
    if len(pts) < 3:
        raise MarkerFileError(
            f"projection: plane fit needs at least 3 present samples, got {len(pts)}"
        )
    centred = pts - pts.mean(axis=0)
    _, s, vt = np.linalg.svd(centred, full_matrices=False)
    if s[1] <= 1e-9 * max(s[0], 1e-12):
        raise MarkerFileError("projection: the markers lie on a line; the plane is undefined")
    n = vt[2]
    up = np.zeros(3)
    up[_AXES[up_axis]] = 1.0
    y = up - (up @ n) * n
    if np.linalg.norm(y) < np.sin(np.deg2rad(5.0)):
        raise MarkerFileError(
            f"projection: the fitted plane is (nearly) perpendicular to the up axis "
            f"{up_axis!r}, so 'up' is undefined in it; give x_axis/y_axis or another up_axis"
        )
    y /= np.linalg.norm(y)
    x = np.cross(y, n)
    ref = 0 if abs(x[0]) > 1e-9 else 1
    if x[ref] < 0:
        x, n = -x, -n
    return x, y, n


def project(points_mm: np.ndarray, x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Table-frame coordinates of lab points.

    Args:
        points_mm: ``(..., 3)`` lab positions [mm] (NaN stays NaN).
        x: ``(3,)`` unit table x axis.
        y: ``(3,)`` unit table y axis.

    Returns:
        ``(..., 2)`` table coordinates [mm].
    """
    pts = np.asarray(points_mm, dtype=float)
    return np.stack([pts @ x, pts @ y], axis=-1)


def project_markers(
    xyz_mm: np.ndarray, names: tuple[str, ...], projection: Projection | None
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Project ``(T, M, 3)`` marker positions with a :class:`Projection` (default: fit all).

    Returns:
        ``(xy_mm (T, M, 2), x, y, n)``.

    Raises:
        MarkerFileError: a ``fit_markers`` name is not among ``names``, or the fit fails.
    """
    projection = projection or Projection()
    if not projection.fit:
        x, y, n = axes_from_vectors(projection.x_axis, projection.y_axis)  # type: ignore[arg-type]
    else:
        cols = list(range(len(names)))
        if projection.fit_markers is not None:
            unknown = [m for m in projection.fit_markers if m not in names]
            if unknown:
                raise MarkerFileError(
                    f"projection: fit_markers {unknown} not among the markers read {list(names)}"
                )
            cols = [names.index(m) for m in projection.fit_markers]
        x, y, n = fit_plane_axes(xyz_mm[:, cols], up_axis=projection.up_axis)
    return project(xyz_mm, x, y), x, y, n
