"""Colour-agnostic round-dot search (frame 0, automatic identification) and generic blob tools.

:func:`round_blobs` finds dots of unknown colour by their contrast with a local median background
at several scales; :func:`find_blobs` thresholds any map and returns gated, sub-pixel centroids
(:func:`refine_centroids`); :func:`noise_sigma` measures the pixel noise.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from humanobs.detect import components

__all__ = [
    "Blobs",
    "contrast_signal",
    "find_blobs",
    "noise_sigma",
    "refine_centroids",
    "round_blobs",
]


@dataclass(frozen=True)
class Blobs:
    """Marker-like blobs found in one map (arrays ``(K,)``; coordinates of the map).

    Attributes:
        x_px, y_px: Weighted sub-pixel centroid [px].
        mass: Summed background-subtracted signal over the blob (~ contrast * pi r^2).
        core: Mean signal in the blob's inner part (~ the contrast).
        area_px: Thresholded area [px^2].
    """

    x_px: np.ndarray
    y_px: np.ndarray
    mass: np.ndarray
    core: np.ndarray
    area_px: np.ndarray

    def __len__(self) -> int:
        return int(self.x_px.shape[0])

    @property
    def radius_px(self) -> np.ndarray:
        """Equivalent radius sqrt(mass / (pi core)) [px]."""
        return np.sqrt(self.mass / (np.pi * np.maximum(self.core, 1e-6)))


def contrast_signal(image: np.ndarray, radius_px: float, /) -> np.ndarray:
    """Colour-agnostic small-spot contrast: L1 colour distance to a local median background.

    The median over a square of side ``4 * radius_px + 1`` ignores anything covering less than
    about half of it, so dots of up to ``radius_px`` and thin structures vanish from the background
    (unlike a top-hat, the median does not break when two small structures are close).

    Args:
        image: ``(h, w, 3)`` uint8 BGR.
        radius_px: Largest dot radius [px].

    Returns:
        ``(h, w)`` float32 map, >= 0 [0-765].
    """
    ksize = 2 * int(np.ceil(2.0 * radius_px)) + 1
    background = cv2.medianBlur(image, ksize)
    # The channel sum as a 1x3 transform (integers <= 765: exact in float32, like the numpy sum,
    # and several times faster on small windows).
    diff = cv2.absdiff(image, background).astype(np.float32)
    return cv2.transform(diff, _ONES_1X3).reshape(image.shape[:2])


_ONES_1X3 = np.ones((1, 3), np.float32)


def round_blobs(
    image: np.ndarray,
    /,
    *,
    radii_px: tuple[float, ...],
    min_contrast: float,
    min_fill: float = 0.6,
    max_aspect: float = 1.6,
    isolated: bool = True,
    near_px: tuple[float, float] | None = None,
) -> Blobs:
    """Colour-agnostic multi-scale search for round dots: :func:`contrast_signal` at each scale.

    At scale ``s`` the median background ignores dots up to ``s`` px, and the blobs of radius
    ``s / 2`` to ``1.3 s`` are kept. A small scale keeps the background right next to edges
    and on small faces, a large one finds large dots; a dot found at several scales is kept from
    the smallest.

    Args:
        image: ``(h, w, 3)`` uint8 BGR.
        radii_px: Scales [px], ascending.
        min_contrast: Absolute threshold on the contrast (L1 colour units, 0-765).
        min_fill, max_aspect: Roundness gate (see :meth:`Components.round_enough`).
        isolated: Keep only blobs whose surrounding ring is quiet (90th percentile below 40 % of
            the blob's contrast): rejects corners and line junctions, but also dots right at the
            edge of a small convex face.
        near_px: Only the blob nearest to this point ``(x, y)`` is wanted: stop after a scale
            once a blob found so far is so close to it that no later scale can add a nearer one
            (a later blob that near lies within the de-duplication distance of the found one).
            The nearest blob is then the same as with all scales.

    Returns:
        The blobs (``core`` = mean contrast in the inner disk).
    """
    found: list[Blobs] = []
    h, w = image.shape[:2]
    for k, scale in enumerate(radii_px):
        signal = contrast_signal(image, scale)
        # Half of the local maximum: the dot's geometric edge, whatever the blur or contrast.
        size = 2 * int(np.ceil(1.3 * scale)) + 3
        local_max = cv2.dilate(signal, np.ones((size, size), np.uint8))
        comp = components((signal > min_contrast) & (signal >= 0.5 * local_max))
        lo = 0.5 * scale if k else 0.5 * scale / 1.5
        keep = (
            (comp.area_px >= max(2.0, np.pi * lo * lo))
            & (comp.area_px <= np.pi * (1.3 * scale + 1.0) ** 2)
            & comp.round_enough(min_fill=min_fill, max_aspect=max_aspect)
            & (comp.x0 >= 1) & (comp.y0 >= 1) & (comp.x1 <= w - 2) & (comp.y1 <= h - 2)
        )
        comp = comp.select(keep)
        if len(comp) == 0:
            continue
        x, y, mass, core = refine_centroids(
            signal, comp.cx, comp.cy, np.sqrt(comp.area_px / np.pi), 0.0
        )
        # A dot contrasts with all of its surroundings: a ring around it must be quiet (this
        # rejects corners and line junctions, which contrast on some sides only).
        r_eq = np.sqrt(comp.area_px / np.pi)
        quiet = np.array([
            not isolated or _ring_level(signal, xi, yi, ri + 2.0, ri + 4.0) < 0.4 * ci
            for xi, yi, ri, ci in zip(x, y, r_eq, core, strict=True)
        ], dtype=bool)
        blobs = Blobs(x[quiet], y[quiet], mass[quiet], core[quiet],
                      comp.area_px[quiet].astype(float))
        if len(blobs) == 0:
            continue
        keep = blobs.radius_px <= 1.3 * scale
        for prev in found:
            if len(prev):
                d2 = (blobs.x_px[:, None] - prev.x_px[None, :]) ** 2 + (
                    blobs.y_px[:, None] - prev.y_px[None, :]
                ) ** 2
                keep &= (d2 > (0.5 * scale + 1.0) ** 2).all(axis=1)
        found.append(Blobs(*(getattr(blobs, f)[keep] for f in
                             ("x_px", "y_px", "mass", "core", "area_px"))))
        if near_px is not None and k + 1 < len(radii_px) and len(found[-1]):
            d_min = min(float(np.hypot(b.x_px - near_px[0], b.y_px - near_px[1]).min())
                        for b in found if len(b))
            # a later blob b nearer than d_min to the point is < 2 d_min from the found one
            if 2.0 * d_min < 0.5 * radii_px[k + 1] + 1.0:
                break
    if not found:
        z = np.zeros(0)
        return Blobs(z, z, z, z, z)
    return Blobs(*(np.concatenate([getattr(b, f) for b in found]) for f in
                   ("x_px", "y_px", "mass", "core", "area_px")))


def _ring_level(signal: np.ndarray, x: float, y: float, r_in: float, r_out: float) -> float:
    """90th percentile of ``signal`` in the ring r_in <= r < r_out around (x, y)."""
    h, w = signal.shape
    x0, x1 = max(0, int(x - r_out)), min(w, int(x + r_out) + 2)
    y0, y1 = max(0, int(y - r_out)), min(h, int(y + r_out) + 2)
    patch = signal[y0:y1, x0:x1]
    gy, gx = np.mgrid[y0:y1, x0:x1]
    d2 = (gx - x) ** 2 + (gy - y) ** 2
    ring = patch[(d2 >= r_in * r_in) & (d2 < r_out * r_out)]
    return float(np.percentile(ring, 90)) if ring.size else 0.0


def noise_sigma(image: np.ndarray, /) -> float:
    """Robust estimate of the per-channel pixel noise standard deviation [0-255 units].

    Immerkaer's Laplacian-difference estimator with a median absolute deviation, so edges and
    texture hardly matter.
    """
    if image.dtype == np.uint8 and min(image.shape[:2]) < 3:
        return 0.0  # no interior pixel: the median of nothing is 0 here (an empty histogram)
    if image.dtype == np.uint8:
        # Integer responses (|r| <= 16 * 255): the exact median from a histogram, several times
        # faster than sorting a frame's worth of floats.
        # The kernel is the outer product [1, -2, 1]^T [1, -2, 1]: the separable filter gives the
        # same integers (|intermediate| <= 4 * 255, exact in any arithmetic) faster. The border
        # rows/columns (the only ones the border mode touches) are not used.
        resp = cv2.sepFilter2D(image, cv2.CV_16S, _IMMERKAER_1D, _IMMERKAER_1D,
                               borderType=cv2.BORDER_REFLECT)
        inner = resp[1:-1, 1:-1]
        absr = np.abs(inner).view(np.uint16)  # |r| in 0..4080
        if absr.size < 2**24:
            # cv2's histogram counts in float32, exact for fewer than 2^24 values (a 640x480 BGR
            # frame has 0.9 M), and is much faster than np.bincount.
            counts = cv2.calcHist([absr.reshape(absr.shape[0], -1)], [0], None, [_HIST_BINS],
                                  [0, _HIST_BINS]).ravel().astype(np.int64)
        else:
            counts = np.bincount(absr.ravel())
        median = np.float32(_median_from_counts(counts))  # float32 like the branch below
    else:
        resp = cv2.filter2D(image.astype(np.float32), -1, _IMMERKAER,
                            borderType=cv2.BORDER_REFLECT)
        median = np.median(np.abs(resp[1:-1, 1:-1]))
    # For white noise the response has std 6 sigma; MAD -> std for a normal distribution.
    return float(1.4826 * median / 6.0)


_IMMERKAER = np.array([[1, -2, 1], [-2, 4, -2], [1, -2, 1]], np.float32)
_IMMERKAER_1D = np.array([1, -2, 1], np.float32)
#: Histogram bins of |Immerkaer response| of a uint8 image (<= 16 * 255 = 4080).
_HIST_BINS = 4096


def _median_from_counts(counts: np.ndarray, /) -> float:
    """Median of the non-negative integers whose histogram is ``counts`` (as ``np.median``:
    the mean of the two middle values for an even count)."""
    n = int(counts.sum())
    cum = np.cumsum(counts)
    lo = int(np.searchsorted(cum, (n - 1) // 2 + 1))
    hi = int(np.searchsorted(cum, n // 2 + 1))
    return 0.5 * (lo + hi)


def refine_centroids(
    signal: np.ndarray,
    cx: np.ndarray,
    cy: np.ndarray,
    radius_px: np.ndarray,
    background: np.ndarray | float,
    /,
    *,
    iterations: int = 3,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Background-subtracted weighted centroids over a disk around each blob, all blobs at once.

    Args:
        signal: ``(h, w)`` float32 map.
        cx, cy: ``(K,)`` starting centres [px].
        radius_px: ``(K,)`` blob radii [px]; the disk has radius ``radius_px + 2``.
        background: Scalar or ``(K,)`` background level subtracted (clipped at 0) before weighting.
        iterations: Re-centring passes.

    Returns:
        ``(x, y, mass, core)``, each ``(K,)``: centroid [px], summed weight, mean signal minus
        background in the inner disk (radius ``max(1, radius_px / 2)``). Mass 0 = no signal.
    """
    h, w = signal.shape
    k = cx.shape[0]
    radius = np.asarray(radius_px, np.float64)
    r_w = radius + 2.0
    half = int(np.ceil(r_w.max())) + 1 if k else 1
    offs = np.arange(-half, half + 1)
    ix0 = np.rint(cx).astype(np.int64)
    iy0 = np.rint(cy).astype(np.int64)
    ix = np.clip(ix0[:, None] + offs[None, :], 0, w - 1)
    iy = np.clip(iy0[:, None] + offs[None, :], 0, h - 1)
    bg = np.broadcast_to(np.asarray(background, np.float32), (k,))
    patch = signal[iy[:, :, None], ix[:, None, :]] - bg[:, None, None]
    np.maximum(patch, 0.0, out=patch)
    # Coordinates relative to each patch's integer centre (clipped indices at map borders).
    px = (ix - ix0[:, None]).astype(np.float32)
    py = (iy - iy0[:, None]).astype(np.float32)
    x = (cx - ix0).astype(np.float32)
    y = (cy - iy0).astype(np.float32)
    rr = (r_w * r_w).astype(np.float32)[:, None, None]
    mass = np.zeros(k, np.float32)
    for _ in range(iterations):
        dx2 = (px - x[:, None]) ** 2
        dy2 = (py - y[:, None]) ** 2
        wts = patch * ((dy2[:, :, None] + dx2[:, None, :]) <= rr)
        col = wts.sum(axis=1)  # (K, P) over rows -> weight per column
        row = wts.sum(axis=2)  # (K, P) per row
        mass = col.sum(axis=1)
        ok = mass > 0
        safe = np.where(ok, mass, 1.0)
        x = np.where(ok, (col * px).sum(axis=1) / safe, x)
        y = np.where(ok, (row * py).sum(axis=1) / safe, y)
    dx2 = (px - x[:, None]) ** 2
    dy2 = (py - y[:, None]) ** 2
    inner = (dy2[:, :, None] + dx2[:, None, :]) <= (
        np.maximum(1.0, 0.5 * radius) ** 2
    ).astype(np.float32)[:, None, None]
    n_inner = np.maximum(inner.sum(axis=(1, 2)), 1)
    core = (patch * inner).sum(axis=(1, 2)) / n_inner
    return (
        x.astype(np.float64) + ix0,
        y.astype(np.float64) + iy0,
        mass.astype(np.float64),
        core.astype(np.float64),
    )


def find_blobs(
    signal: np.ndarray,
    threshold: float,
    /,
    *,
    min_area_px: float,
    max_area_px: float,
    min_fill: float,
    max_aspect: float,
    background: float | None = None,
) -> Blobs:
    """Threshold a map and return gated, sub-pixel centroids of its round blobs.

    Components are kept if their area is within [min_area_px, max_area_px], they are round enough
    (:meth:`Components.round_enough`) and they do not touch the map's border (a cut blob has a
    biased centroid); centroids come from :func:`refine_centroids`.

    Args:
        signal: ``(h, w)`` float32 map.
        threshold: Detection threshold (signal units).
        min_area_px, max_area_px: Area gate [px^2].
        min_fill: Minimum fill ratio of the bounding box (a disk has ~0.78).
        max_aspect: Maximum bounding-box aspect ratio (>= 1).
        background: Signal level of the background; default the median of the map.

    Returns:
        The blobs with positive mass.
    """
    h, w = signal.shape
    comp = components(signal > threshold)
    keep = (
        (comp.area_px >= min_area_px)
        & (comp.area_px <= max_area_px)
        & comp.round_enough(min_fill=min_fill, max_aspect=max_aspect)
        & (comp.x0 >= 1) & (comp.y0 >= 1) & (comp.x1 <= w - 2) & (comp.y1 <= h - 2)
    )
    comp = comp.select(keep)
    if len(comp) == 0:
        z = np.zeros(0)
        return Blobs(z, z, z, z, z)
    bg = float(np.median(signal[::2, ::2])) if background is None else float(background)
    x, y, mass, core = refine_centroids(
        signal, comp.cx, comp.cy, np.sqrt(comp.area_px / np.pi), bg
    )
    ok = mass > 0
    return Blobs(x[ok], y[ok], mass[ok], core[ok], comp.area_px[ok].astype(float))
