"""Detection of a marker of known colour (the tracker's per-frame path; vectorised).

:func:`coverage_map`: with ``D`` the weighted L1 colour distance to the marker's colour
(:func:`colour_distance`) and ``B`` the closing of ``D`` (the local background's distance: the
closing fills dips narrower than the kernel), the map is ``1 - D / B``. A pixel covered to the
fraction ``alpha`` by the dot has ``D = (1 - alpha) B``, so the map *is* the coverage whatever the
local contrast: 0.5 is the dot's edge, weighted centroids are coverage-weighted (sub-pixel), and
brightness flicker cancels.

:func:`components` labels a thresholded map and measures its components,
:func:`disk_coverage_centroids` computes the coverage-weighted centroids of many blobs at once and
:func:`dot_cores` finds the dots inside a component that is too large for one. The colour-agnostic
search (frame 0, automatic identification) is in :mod:`humanobs.blobs`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import cv2
import numpy as np

__all__ = [
    "DIST_NOISE_GAIN",
    "DIST_WEIGHTS",
    "Components",
    "colour_distance",
    "components",
    "coverage_map",
    "disk_coverage_centroids",
    "disk_mask",
    "dot_cores",
    "kernel_size_px",
    "marker_signal",
]

#: Channel weights (B, G, R) of the colour distance (those of OpenCV's BGR -> grey conversion,
#: which computes the weighted sum fast).
DIST_WEIGHTS = (0.114, 0.587, 0.299)
#: Standard deviation of the colour distance per unit of per-channel pixel noise.
DIST_NOISE_GAIN = float(np.sqrt(sum(w * w for w in DIST_WEIGHTS)))


def kernel_size_px(radius_px: float, /) -> int:
    """Side [px] of the square closing kernel for dots up to ``radius_px`` (wider than the dot)."""
    return 2 * math.ceil(radius_px) + 5


def colour_distance(roi: np.ndarray, colour: np.ndarray, /) -> np.ndarray:
    """Weighted L1 colour distance ``sum_c w_c |roi_c - colour_c|`` (:data:`DIST_WEIGHTS`), uint8.

    Linear in a dot's coverage like any L1 distance: a pixel covered to the fraction ``alpha`` by
    a dot of colour ``colour`` on a background ``b`` has distance ``(1 - alpha) |b - colour|``.

    Args:
        roi: ``(h, w, 3)`` uint8 BGR.
        colour: The reference colour, ``(3,)`` [0-255] or an ``(h, w, 3)`` uint8 image of it
            (faster).
    """
    if colour.shape != roi.shape:
        colour = np.broadcast_to(
            np.clip(np.rint(colour), 0, 255).astype(np.uint8).reshape(1, 1, 3), roi.shape
        ).copy()
    return cv2.cvtColor(cv2.absdiff(roi, colour), cv2.COLOR_BGR2GRAY)


def coverage_map(
    dist: np.ndarray,
    kernel_px: int,
    /,
    *,
    min_contrast: float = 1.0,
    neutral: np.ndarray | None = None,
) -> np.ndarray:
    """Coverage ``1 - D / closing(D)`` of a colour-distance map (see the module docstring).

    The closing (dilation then erosion) is computed at half resolution (the background level is
    smooth) with a kernel of half the side, then repeated back to full resolution.

    Args:
        dist: ``(h, w)`` uint8 map from :func:`colour_distance` (any size).
        kernel_px: Side of the closing kernel at full resolution [px].
        min_contrast: Where the background's distance is below this (colour distance units,
            0-255), nothing stands out and the map is 0.
        neutral: Optional ``(h, w)`` bool mask of pixels that are not image (gaps between windows
            stacked in one map): they take part in neither the dilation nor the erosion, so
            windows separated by gaps of ``kernel_px // 2`` do not see each other.

    Returns:
        ``(h, w)`` float32 map, <= 1 (slightly negative values occur next to dots); 0 on
        ``neutral`` pixels.
    """
    h, w = dist.shape
    k = max(3, (kernel_px // 2) | 1)
    kernel = np.ones((k, k), np.uint8)
    half = dist[::2, ::2]
    if neutral is not None:
        half_neutral = neutral[::2, ::2]
        half = half.copy()
        half[half_neutral] = 0
        dilated = cv2.dilate(half, kernel)
        dilated[half_neutral] = 255
        closed = cv2.erode(dilated, kernel)
    else:
        closed = cv2.morphologyEx(half, cv2.MORPH_CLOSE, kernel)
    closed = np.repeat(np.repeat(closed, 2, axis=0), 2, axis=1)[:h, :w]
    floor = max(1.0, min_contrast)
    out = 1.0 - cv2.divide(dist, np.maximum(closed, np.uint8(min(255, int(np.ceil(floor))))),
                           dtype=cv2.CV_32F)
    out[closed < floor] = 0.0
    if neutral is not None:
        out[neutral] = 0.0
    return out


def marker_signal(
    roi: np.ndarray, colour_bgr: np.ndarray, kernel_px: int, /, *, min_contrast: float = 1.0
) -> np.ndarray:
    """Coverage map of a marker of known colour in a window: ``(h, w)`` float32, 1 on the dot.

    Args:
        roi: Image window ``(h, w, 3)`` uint8 BGR.
        colour_bgr: The marker's colour ``(3,)`` [0-255].
        kernel_px: Side of the closing kernel [px] (see :func:`kernel_size_px`).
        min_contrast: See :func:`coverage_map`.
    """
    return coverage_map(colour_distance(roi, colour_bgr), kernel_px, min_contrast=min_contrast)


@dataclass(frozen=True)
class Components:
    """Connected components of a mask (arrays ``(K,)``, pixel coordinates of the map).

    Attributes:
        area_px: Pixel count.
        x0, y0, x1, y1: Bounding box, inclusive.
        cx, cy: Centroid of the pixels [px].
    """

    area_px: np.ndarray
    x0: np.ndarray
    y0: np.ndarray
    x1: np.ndarray
    y1: np.ndarray
    cx: np.ndarray
    cy: np.ndarray

    def __len__(self) -> int:
        return int(self.area_px.shape[0])

    def select(self, keep: np.ndarray) -> Components:
        """The components where ``keep`` is True."""
        return Components(*(getattr(self, f)[keep] for f in
                            ("area_px", "x0", "y0", "x1", "y1", "cx", "cy")))

    def round_enough(self, *, min_fill: float, max_aspect: float) -> np.ndarray:
        """Roundness gate: fill ratio of the box >= ``min_fill``, box aspect <= ``max_aspect``."""
        bw = self.x1 - self.x0 + 1
        bh = self.y1 - self.y0 + 1
        return (self.area_px >= min_fill * bw * bh) & (
            np.maximum(bw, bh) <= max_aspect * np.minimum(bw, bh)
        )


def components(mask: np.ndarray, /) -> Components:
    """Label an ``(h, w)`` bool/uint8 mask (8-connectivity) and measure its components.

    Components come in label order (raster order of their first pixel).
    """
    mask8 = np.ascontiguousarray(mask.view(np.uint8) if mask.dtype == np.bool_ else mask)
    points = cv2.findNonZero(mask8)
    if points is None:
        z = np.zeros(0, np.int64)
        return Components(z, z, z, z, z, z.astype(float), z.astype(float))
    _, labels = cv2.connectedComponents(mask8, connectivity=8, ltype=cv2.CV_32S)
    points = points.reshape(-1, 2)
    lab = labels[points[:, 1], points[:, 0]]
    # points are in raster order; a stable sort by label groups each component's pixels
    order = np.argsort(lab, kind="stable")
    xs, ys = points[order, 0], points[order, 1]
    area = np.bincount(lab)[1:]
    starts = np.zeros(area.size, np.int64)
    np.cumsum(area[:-1], out=starts[1:])
    return Components(
        area_px=area,
        x0=np.minimum.reduceat(xs, starts).astype(np.int64),
        y0=ys[starts].astype(np.int64),
        x1=np.maximum.reduceat(xs, starts).astype(np.int64),
        y1=ys[starts + area - 1].astype(np.int64),
        cx=np.add.reduceat(xs, starts, dtype=np.int64) / area,
        cy=np.add.reduceat(ys, starts, dtype=np.int64) / area,
    )


def disk_coverage_centroids(
    dist: np.ndarray,
    background_half: np.ndarray,
    cx: np.ndarray,
    cy: np.ndarray,
    disks: np.ndarray,
    w0: np.ndarray,
    /,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """One-pass coverage-weighted centroids over integer-centred disks (the tracker's fast path).

    The coverage ``1 - D / B`` is evaluated only inside the disks (``B`` = 0 means no contrast:
    coverage 0). Each disk is centred on the pixel nearest the starting centre and is large
    enough (dot radius + 2.5 px) to hold the whole dot whatever its sub-pixel offset; the
    background level ``w0`` is subtracted (clipped at 0), so the pixels around the dot carry
    ~no weight and the pull toward the integer centre is negligible.

    Args:
        dist: ``(h, w)`` uint8 colour distance (:func:`colour_distance`); disks must lie inside.
        background_half: ``(ceil(h/2), ceil(w/2))`` uint8 background distance at half resolution.
        cx, cy: ``(K,)`` starting centres [px].
        disks: ``(K, P, P)`` float32 masks (1 inside the disk), P odd.
        w0: ``(K,)`` background level of the coverage map.

    Returns:
        ``(x, y, mass)``, each ``(K,)``; mass ~ the dot's area [px^2].
    """
    half = disks.shape[1] // 2
    offs = np.arange(-half, half + 1)
    iy = (np.rint(cy).astype(np.int64)[:, None] + offs)[:, :, None]
    ix = (np.rint(cx).astype(np.int64)[:, None] + offs)[:, None, :]
    d = dist[iy, ix].astype(np.float32)
    b = background_half[iy >> 1, ix >> 1].astype(np.float32)
    patch = 1.0 - d / np.maximum(b, 1.0) - w0.astype(np.float32)[:, None, None]
    patch *= disks * (b > 0)
    np.maximum(patch, 0.0, out=patch)
    col = patch.sum(axis=1)
    mass = col.sum(axis=1)
    safe = np.where(mass > 0, mass, 1.0)
    offs32 = offs.astype(np.float32)
    x = ix[:, 0, half] + (col @ offs32) / safe
    y = iy[:, half, 0] + (patch.sum(axis=2) @ offs32) / safe
    return x.astype(np.float64), y.astype(np.float64), mass.astype(np.float64)


def disk_mask(radius_px: float, half: int, /) -> np.ndarray:
    """``(2 half + 1, 2 half + 1)`` float32 mask: 1 inside the centred disk of ``radius_px``."""
    offs = np.arange(-half, half + 1)
    return ((offs[:, None] ** 2 + offs[None, :] ** 2) <= radius_px**2).astype(np.float32)


def dot_cores(
    dist: np.ndarray,
    background_half: np.ndarray,
    comp: Components,
    c: int,
    radius_px: float,
    *,
    level: float = 0.8,
) -> list[tuple[float, float, float]]:
    """Dot cores (coverage > ``level``, round, dot-sized) inside component ``c``.

    Returns ``[(x, y, area_px), ...]`` in map coordinates: the centroid of each core weighted by
    its coverage above ``level``.
    """
    x0, x1 = int(comp.x0[c]) - 1, int(comp.x1[c]) + 2
    y0, y1 = int(comp.y0[c]) - 1, int(comp.y1[c]) + 2
    gy, gx = np.mgrid[y0:y1, x0:x1]
    d = dist[y0:y1, x0:x1].astype(np.float32)
    b = background_half[gy >> 1, gx >> 1].astype(np.float32)
    alpha = np.where(b > 0, 1.0 - d / np.maximum(b, 1.0), 0.0)
    cores = components(alpha > level)
    a_min, a_max = 0.2 * np.pi * radius_px**2, 1.2 * np.pi * (radius_px + 0.3) ** 2
    out = []
    for k in range(len(cores)):
        area = float(cores.area_px[k])
        bw = cores.x1[k] - cores.x0[k] + 1
        bh = cores.y1[k] - cores.y0[k] + 1
        if not (a_min <= area <= a_max and area >= 0.6 * bw * bh
                and max(bw, bh) <= 1.5 * min(bw, bh)):
            continue
        sl = (slice(cores.y0[k], cores.y1[k] + 1), slice(cores.x0[k], cores.x1[k] + 1))
        wts = np.maximum(alpha[sl] - level, 0.0) + 1e-3 * (alpha[sl] > level)
        mass = float(wts.sum())
        out.append((float((wts * gx[sl]).sum() / mass), float((wts * gy[sl]).sum() / mass), area))
    return out
