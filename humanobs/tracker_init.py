"""Frame-0 learning of each marker's appearance for :class:`humanobs.tracker.Tracker`.

A marker is found near its init click with a colour-agnostic search for round dots (falling back
to the colour under the click when the dot breaks up, e.g. at the edge of a small face); its
colour, radius, kernel, mass and contrast are then learned with the same signal as in tracking.
"""

from __future__ import annotations

import functools
import math
from typing import TYPE_CHECKING

import numpy as np

from humanobs.blobs import find_blobs, round_blobs
from humanobs.detect import kernel_size_px, marker_signal
from humanobs.exceptions import TrackingError

if TYPE_CHECKING:
    from humanobs.tracker import Tracker


@functools.lru_cache(maxsize=16)
def _scales(min_radius_px: float, max_radius_px: float) -> tuple[float, ...]:
    """Scales [px] of the frame-0 dot search (the same for every marker of a video)."""
    return tuple(float(r) for r in np.geomspace(
        max(min_radius_px, 3.0), max_radius_px,
        max(2, round(math.log(max_radius_px / max(min_radius_px, 3.0)) / 0.3) + 1),
    ))


def learn(tr: Tracker, i: int, name: str, frame: np.ndarray, x: float, y: float) -> None:
    """Find marker ``i`` near (x, y) in frame 0 and learn its colour, radius and contrast."""
    opt = tr.opt

    def fail(why: str) -> TrackingError:
        return TrackingError(
            f"marker {name!r}: no marker found within {opt.init_radius_px:g} px of its init "
            f"position ({x:.1f}, {y:.1f}) in frame 0 ({why})"
        )

    from humanobs.tracker import _window as window

    half = int(math.ceil(opt.init_radius_px + 3 * opt.max_radius_px + 3))
    roi, ox, oy = window(frame, x, y, half)
    lx, ly = x - ox, y - oy
    scales = _scales(opt.min_radius_px, opt.max_radius_px)
    blobs = round_blobs(
        roi,
        radii_px=scales,
        min_contrast=max(opt.noise_k * math.sqrt(3.0) * tr.sigma_img, 30.0),
        min_fill=opt.min_fill, max_aspect=opt.max_aspect, isolated=False, near_px=(lx, ly),
    )
    dist = np.hypot(blobs.x_px - lx, blobs.y_px - ly)
    j = int(np.argmin(dist)) if len(blobs) else -1
    if j >= 0 and dist[j] <= opt.init_radius_px:
        bx, by, r0 = float(blobs.x_px[j]), float(blobs.y_px[j]), float(blobs.radius_px[j])
    else:
        # A dot right at the edge of a face (e.g. the rim marker on a small object) can break
        # up in the colour-agnostic contrast map; look for the colour under the init click.
        seeded = seed_by_colour(tr, roi, lx, ly)
        if seeded is None:
            raise fail("nothing round of marker size stands out" if j < 0 else
                       f"nearest round blob is {dist[j]:.1f} px away")
        bx, by, r0 = seeded
    gy, gx = np.mgrid[0 : roi.shape[0], 0 : roi.shape[1]]
    inner = (gx - bx) ** 2 + (gy - by) ** 2 <= max(1.0, 0.5 * r0) ** 2
    colour = np.median(roi[inner].reshape(-1, 3).astype(np.float32), axis=0)
    # The same signal as in tracking, with the learned colour.
    kernel = kernel_size_px(min(r0 + 1.0, opt.max_radius_px + 1.0))
    signal = marker_signal(roi, colour, kernel, min_contrast=tr.min_contrast)
    bgw = float(np.median(signal[::2, ::2]))
    thr = bgw + opt.threshold_frac * (1.0 - bgw)
    blobs = find_blobs(signal, thr, background=bgw, **tr._gates(max(r0, opt.min_radius_px)))
    if len(blobs) == 0:
        raise fail("the dot's colour does not stand out from its surroundings")
    dist = np.hypot(blobs.x_px - bx, blobs.y_px - by)
    j = int(np.argmin(dist))
    if dist[j] > 2.0:
        raise fail("the dot's colour does not stand out from its surroundings")
    radius = float(blobs.radius_px[j])
    if not opt.min_radius_px * 0.75 <= radius <= opt.max_radius_px * 1.25:
        raise fail(
            f"the dot has radius {radius:.1f} px; valid {opt.min_radius_px:g}-"
            f"{opt.max_radius_px:g} px"
        )
    tr.pos[i] = (blobs.x_px[j] + ox, blobs.y_px[j] + oy)
    tr.colour[i] = colour
    tr.radius[i] = radius
    tr.kernel[i] = kernel_size_px(radius + 1.0)
    tr.mass[i] = float(blobs.mass[j])
    tr.core[i] = float(blobs.core[j])
    tr.w0[i] = bgw

def seed_by_colour(
    tr: Tracker, roi: np.ndarray, lx: float, ly: float
) -> tuple[float, float, float] | None:
    """Frame-0 fallback: the round blob of the colour under the init click (lx, ly) [px].

    The colour is the median of the 3x3 pixels at the click (init clicks are within a dot's
    radius of its centre). It must differ from the window's median colour by the same
    contrast :func:`round_blobs` asks for; the blob of that colour nearest to the click must
    be round, of marker size and within ``init_radius_px``. Returns (x, y, radius) in window
    pixels, or None.
    """
    opt = tr.opt
    h, w = roi.shape[:2]
    cx, cy = int(round(lx)), int(round(ly))
    patch = roi[max(0, cy - 1) : cy + 2, max(0, cx - 1) : cx + 2].reshape(-1, 3)
    colour = np.median(patch.astype(np.float32), axis=0)
    ground = np.median(roi.reshape(-1, 3).astype(np.float32), axis=0)
    if float(np.abs(colour - ground).sum()) < max(
        opt.noise_k * math.sqrt(3.0) * tr.sigma_img, 30.0
    ):
        return None
    kernel = kernel_size_px(opt.max_radius_px + 1.0)
    signal = marker_signal(roi, colour, kernel, min_contrast=tr.min_contrast)
    bgw = float(np.median(signal[::2, ::2]))
    gates = tr._gates(opt.max_radius_px)
    gates["min_area_px"] = tr._gates(opt.min_radius_px)["min_area_px"]
    blobs = find_blobs(signal, bgw + opt.threshold_frac * (1.0 - bgw), background=bgw,
                       **gates)
    if len(blobs) == 0:
        return None
    dist = np.hypot(blobs.x_px - lx, blobs.y_px - ly)
    j = int(np.argmin(dist))
    r = float(blobs.radius_px[j])
    if dist[j] > opt.init_radius_px or not (
        opt.min_radius_px * 0.75 <= r <= opt.max_radius_px * 1.25
    ) or not (1 <= blobs.x_px[j] <= w - 2 and 1 <= blobs.y_px[j] <= h - 2):
        return None
    return float(blobs.x_px[j]), float(blobs.y_px[j]), r
