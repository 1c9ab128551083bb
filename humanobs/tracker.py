"""Per-frame machinery of :func:`humanobs.markers.track_markers` (state: one object per video).

The :class:`Tracker` learns each marker's appearance at frame 0 and then, per frame, predicts,
detects in a window around the prediction, merges blobs seen by several windows and assigns blobs to
markers globally in two stages (tracked markers, then markers being re-acquired). See
:mod:`humanobs.markers` for the method.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import TYPE_CHECKING

import cv2
import numpy as np
from scipy.optimize import linear_sum_assignment

from humanobs.blobs import noise_sigma
from humanobs.detect import (
    DIST_NOISE_GAIN,
    colour_distance,
    components,
    disk_coverage_centroids,
    disk_mask,
    dot_cores,
    kernel_size_px,
)
from humanobs.exceptions import TrackingError
from humanobs.tracker_init import learn

if TYPE_CHECKING:
    from humanobs.markers import TrackerOptions

__all__ = ["Tracker"]

_INFEASIBLE = 1e12
#: Integrated coverage (relative to the marker's) above which a blob may be two merged dots.
_HEAVY_RATIO = 1.35
#: Core levels (coverage) tried in turn to split such a blob into its dots.
_HEAVY_CORE_LEVELS = (0.8, 0.85, 0.9)


def _window(
    frame: np.ndarray, x: float, y: float, half: int
) -> tuple[np.ndarray, int, int]:
    """The window of half-size ``half`` [px] around (x, y), clipped to the image; (roi, x0, y0)."""
    h, w = frame.shape[:2]
    cx, cy = int(round(x)), int(round(y))
    x0, y0 = max(0, cx - half), max(0, cy - half)
    x1, y1 = min(w, cx + half + 1), min(h, cy + half + 1)
    return frame[y0:y1, x0:x1], x0, y0


def _robust_level(values: np.ndarray) -> tuple[float, float]:
    """(median, MAD-based standard deviation) of an array."""
    med = float(np.median(values))
    return med, float(1.4826 * np.median(np.abs(values - med)))


class Tracker:
    """Tracking state for one video.

    Args:
        frame0: The first frame ``(H, W, 3)`` uint8 BGR.
        init: Approximate frame-0 positions ``{name: (x_px, y_px)}``.
        options: Tracker tuning.

    Raises:
        TrackingError: An init position is not finite or outside the image, no marker is found
            near it, or two markers start on the same blob.
    """

    def __init__(
        self, frame0: np.ndarray, init: Mapping[str, tuple[float, float]], options: TrackerOptions
    ) -> None:
        self.opt = options
        self.names = tuple(init)
        h, w = frame0.shape[:2]
        m = len(self.names)
        self.pos = np.empty((m, 2))
        self.vel = np.zeros((m, 2))
        self.vel_prev = np.zeros((m, 2))  # the velocity one tracked frame earlier
        self.gap = np.zeros(m, dtype=np.int64)
        # Lost in the same frame as another marker: its prediction is held (see step()).
        self.hold = np.zeros(m, dtype=bool)
        self.colour = np.empty((m, 3), np.float32)
        self.radius = np.empty(m)
        self.kernel = np.empty(m, dtype=np.int64)
        self.mass = np.empty(m)
        self.core = np.empty(m)
        # Contrast floor (colour distance) below which nothing is taken to stand out.
        self.sigma_img = max(noise_sigma(frame0), 1.0)
        self.min_contrast = options.noise_k * DIST_NOISE_GAIN * self.sigma_img
        self.w0 = np.zeros(m)  # background level of each marker's coverage map
        for i, name in enumerate(self.names):
            xy = init[name]
            try:
                x, y = float(xy[0]), float(xy[1])
            except (TypeError, ValueError, IndexError):
                raise TrackingError(
                    f"marker {name!r}: init position must be (x_px, y_px), got {xy!r}"
                ) from None
            if not (math.isfinite(x) and math.isfinite(y)):
                raise TrackingError(f"marker {name!r}: init position ({x}, {y}) is not finite")
            if not (0 <= x <= w - 1 and 0 <= y <= h - 1):
                raise TrackingError(
                    f"marker {name!r}: init position ({x:.1f}, {y:.1f}) is outside the {w}x{h} "
                    f"image (valid x 0..{w - 1}, y 0..{h - 1})"
                )
            self._learn(i, name, frame0, x, y)
        for i in range(m):
            for j in range(i + 1, m):
                d = float(np.hypot(*(self.pos[i] - self.pos[j])))
                if d < max(1.5, 0.5 * min(self.radius[i], self.radius[j])):
                    raise TrackingError(
                        f"markers {self.names[i]!r} and {self.names[j]!r} were both found at the "
                        f"same blob ({self.pos[i, 0]:.1f}, {self.pos[i, 1]:.1f}) in frame 0; check "
                        "their init positions"
                    )
        # One closing kernel for all windows (they are processed together).
        self.kernel_all = kernel_size_px(float(self.radius.max()) + 1.0)
        # Centroid disks (dot radius + 2.5 px, integer-centred), margins and gaps of the mosaic.
        disk_half = int(math.ceil(float(self.radius.max()) + 2.5))
        self.disks = np.stack([disk_mask(r + 2.5, disk_half) for r in self.radius])
        self.margin = disk_half
        self.gap_px = max(self.kernel_all // 2 + 1, disk_half)
        self.exclusion_px = (
            2.0 * float(self.radius.max()) + 2.0 if options.exclusion_px is None
            else float(options.exclusion_px)
        )
        k_half = max(3, (self.kernel_all // 2) | 1)
        self._kernel_half = np.ones((k_half, k_half), np.uint8)
        self._floor = int(min(255, max(1, math.ceil(self.min_contrast))))
        self._layout_cache: tuple[tuple[bytes, ...], tuple] | None = None
        # Area gates of a candidate (one dot) and of a component searched for dot cores [px^2].
        r = self.radius
        self._area_lo = np.maximum(2.0, 0.3 * np.pi * r * r)
        self._area_hi = 2.0 * np.pi * (r + 1.0) ** 2
        self._odd_lo = 0.3 * np.pi * r * r
        self._odd_hi = 12.0 * np.pi * (r + 1.0) ** 2

    # ------------------------------------------------------------------ frame 0
    def _gates(self, radius_px: float) -> dict[str, float]:
        return {
            "min_area_px": max(2.0, 0.3 * math.pi * radius_px**2),
            "max_area_px": 3.0 * math.pi * (radius_px + 1.0) ** 2,
            "min_fill": self.opt.min_fill,
            "max_aspect": self.opt.max_aspect,
        }

    def _learn(self, i: int, name: str, frame: np.ndarray, x: float, y: float) -> None:
        """Find marker ``i`` near (x, y) in frame 0 and learn its appearance
        (:func:`humanobs.tracker_init.learn`)."""
        learn(self, i, name, frame, x, y)

    def positions(self) -> np.ndarray:
        """Current positions ``(M, 2)`` [px], NaN for markers not seen in the last frame."""
        out = self.pos.copy()
        out[self.gap > 0] = np.nan
        return out

    # ------------------------------------------------------------------ later frames
    def step(self, frame: np.ndarray) -> np.ndarray:
        """Process one frame; returns the positions ``(M, 2)`` [px], NaN where not visible."""
        opt = self.opt
        m = len(self.names)
        steps = np.minimum(self.gap + 1, opt.max_extrapolate_frames)
        # A marker lost right after a jerk: its last velocity is not to be trusted further.
        jerk = np.hypot(*(self.vel - self.vel_prev).T) > 0.5 * opt.search_radius_px
        steps = np.where((self.gap > 0) & (jerk | self.hold), np.minimum(steps, 1), steps)
        pred = self.pos + self.vel * steps[:, None]
        search = np.minimum(opt.search_radius_px + opt.search_growth_px * self.gap,
                            opt.max_search_radius_px)
        out = np.full((m, 2), np.nan)
        assigned = np.full(m, -1)
        cands = self._detect(frame, pred, search)
        if cands is not None:
            cmark, cxy, cmass = cands
            blob_id = self._merge(cmark, cxy)
            n_blobs = int(blob_id.max()) + 1
            # Cost per (marker, physical blob): squared distance + appearance; keep the best.
            total = ((cxy - pred[cmark]) ** 2).sum(axis=1) + (
                opt.appearance_weight_px * np.log(cmass / self.mass[cmark])
            ) ** 2
            cost = np.full((m, n_blobs), _INFEASIBLE)
            np.minimum.at(cost, (cmark, blob_id), total)
            meas = np.full((m, n_blobs), -1)
            best = total <= cost[cmark, blob_id]
            meas[cmark[best], blob_id[best]] = np.flatnonzero(best)
            tracked = np.flatnonzero(self.gap == 0)
            lost = np.flatnonzero(self.gap > 0)
            taken = np.zeros(n_blobs, bool)
            _assign(tracked, cost, search, taken, assigned)
            if lost.size:
                # Blobs next to a tracked marker are not available for re-acquisition.
                blob_xy = np.zeros((n_blobs, 2))
                blob_xy[blob_id] = cxy
                anchor_xy = pred[tracked]
                done = tracked[assigned[tracked] >= 0]
                if done.size:
                    anchor_xy = np.concatenate([anchor_xy, cxy[meas[done, assigned[done]]]])
                if anchor_xy.size:
                    dmin = np.sqrt(
                        ((blob_xy[:, None, :] - anchor_xy[None, :, :]) ** 2).sum(axis=2)
                    ).min(axis=1)
                    taken |= dmin < self.exclusion_px
                _assign(lost, cost, search, taken, assigned)
            seen = np.flatnonzero(assigned >= 0)
            if seen.size:
                c = meas[seen, assigned[seen]]
                new = cxy[c]
                out[seen] = new
                v_new = (new - self.pos[seen]) / (self.gap[seen] + 1)[:, None]
                steady = (self.gap[seen] == 0)[:, None]
                self.vel_prev[seen] = np.where(steady, self.vel[seen], v_new)
                self.vel[seen] = v_new
                self.pos[seen] = new
                a = opt.adapt_rate
                self.mass[seen] = (1 - a) * self.mass[seen] + a * cmass[c]
        seen_mask = assigned >= 0
        # Markers lost together (e.g. a finger reversing): a common motion change their last
        # velocity does not show, since the frame of the loss has no measurement.
        new_lost = (self.gap == 0) & ~seen_mask
        self.hold[seen_mask] = False
        if np.count_nonzero(new_lost) >= 2:
            self.hold[new_lost] = True
        self.gap[seen_mask] = 0
        self.gap[~seen_mask] += 1
        return out

    def _layout(self, tiles: np.ndarray, th: np.ndarray, tw: np.ndarray) -> dict[str, object]:
        """Mosaic layout for the windows ``tiles`` of sizes (th, tw); cached, it rarely changes.

        The windows are stacked vertically, separated by gaps of half the closing kernel (neutral
        for the closing) and framed by a margin for the centroid disks.
        """
        key = (tiles.tobytes(), th.tobytes(), tw.tobytes())
        if self._layout_cache is not None and self._layout_cache[0] == key:
            return self._layout_cache[1]
        margin, gap = self.margin, self.gap_px
        width = int(tw.max()) + 2 * margin
        width += width % 2
        tops = margin + np.concatenate([[0], np.cumsum(th + gap)[:-1]]).astype(np.int64)
        height = int(tops[-1] + th[-1]) + margin
        height += height % 2
        content = np.zeros((height, width), np.uint8)
        colour = np.zeros((height, width, 3), np.uint8)
        for j, i in enumerate(tiles):
            rows = slice(int(tops[j]), int(tops[j] + th[j]))
            content[rows, margin : margin + int(tw[j])] = 255
            colour[rows] = np.clip(np.rint(self.colour[i]), 0, 255).astype(np.uint8)
        layout = {
            "tops": tops,
            "content": content,
            "content_half": np.ascontiguousarray(content[::2, ::2]),
            "neutral_half": np.ascontiguousarray(255 - content[::2, ::2]),
            "colour": colour,
            "rgb": np.zeros((height, width, 3), np.uint8),
            "size": (width, height),
            "x_end": margin + tw - 1,
            "y_end": tops + th - 1,
        }
        self._layout_cache = (key, layout)
        return layout

    def _detect(
        self, frame: np.ndarray, pred: np.ndarray, search: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
        """Detect blobs in every marker's window at once (windows stacked into one mosaic).

        The colour distance ``D`` of each window to its marker's colour and its background level
        ``B`` (closing at half resolution, gaps neutral) are computed for the whole mosaic; pixels
        with ``D < (1 - threshold_frac) B`` (coverage above ``threshold_frac``) form the blobs,
        and the coverage ``1 - D / B`` is evaluated only inside the centroid disks.

        Returns ``(marker (N,), xy (N, 2) [px], mass (N,))`` of the candidates within each
        marker's search radius and mass gate, or None.
        """
        opt = self.opt
        h, w = frame.shape[:2]
        margin = self.margin
        half = np.ceil(search + self.radius + 2.0).astype(np.int64)
        cxy = np.rint(pred).astype(np.int64)
        x0 = np.minimum(np.maximum(cxy[:, 0] - half, 0), w)
        x1 = np.minimum(np.maximum(cxy[:, 0] + half + 1, 0), w)
        y0 = np.minimum(np.maximum(cxy[:, 1] - half, 0), h)
        y1 = np.minimum(np.maximum(cxy[:, 1] + half + 1, 0), h)
        tw, th = x1 - x0, y1 - y0
        tiles = np.flatnonzero((tw >= 3) & (th >= 3))
        if tiles.size == 0:
            return None
        x0, y0, tw, th = x0[tiles], y0[tiles], tw[tiles], th[tiles]
        layout = self._layout(tiles, th, tw)
        tops, rgb = layout["tops"], layout["rgb"]
        for t, ya, xa, hj, wj in zip(tops.tolist(), y0.tolist(), x0.tolist(), th.tolist(),
                                     tw.tolist(), strict=True):
            rgb[t : t + hj, margin : margin + wj] = frame[ya : ya + hj, xa : xa + wj]
        dist = colour_distance(rgb, layout["colour"])
        # Background level B: closing at half resolution with neutral gaps; 0 where below floor.
        kernel = self._kernel_half
        background = cv2.erode(
            cv2.bitwise_or(
                cv2.dilate(cv2.bitwise_and(dist[::2, ::2], layout["content_half"]), kernel),
                layout["neutral_half"],
            ),
            kernel,
        )
        background = cv2.threshold(background, self._floor - 1, 255, cv2.THRESH_TOZERO)[1]
        limit = cv2.resize(
            cv2.convertScaleAbs(background, alpha=1.0 - opt.threshold_frac),
            layout["size"],
            interpolation=cv2.INTER_NEAREST,
        )
        mask = cv2.bitwise_and(cv2.compare(dist, limit, cv2.CMP_LT), layout["content"])
        comp = components(mask)
        if len(comp) == 0:
            return None
        j = np.searchsorted(tops, comp.y0, side="right") - 1
        owner = tiles[j]
        r = self.radius[owner]
        # offset mosaic -> image of each component's tile
        ox, oy = x0[j] - margin, y0[j] - tops[j]
        dx, dy = comp.cx + ox - pred[owner, 0], comp.cy + oy - pred[owner, 1]
        reach = search[owner] + r + 1.5
        inside = (
            (comp.x0 > margin) & (comp.x1 < layout["x_end"][j])
            & (comp.y0 > tops[j]) & (comp.y1 < layout["y_end"][j])
            & (dx * dx + dy * dy <= reach * reach)
        )
        area = comp.area_px
        area_ok = (area >= self._area_lo[owner]) & (area <= self._area_hi[owner])
        # A component that is too big or not round (two dots touching, or a dot merged with a
        # background that is nearly as close to its colour) is searched for dot cores instead.
        round_ok = comp.round_enough(min_fill=opt.min_fill, max_aspect=opt.max_aspect)
        keep = inside & area_ok & round_ok
        odd = inside & ~keep & (area >= self._odd_lo[owner]) & (area <= self._odd_hi[owner])
        split: list[tuple[float, float, float, int]] = []
        for c in np.flatnonzero(odd):
            rc = float(r[c])
            for x, y, area in dot_cores(dist, background, comp, int(c), rc):
                # Mass of a whole dot with this core (the core is ~0.7 of the dot's area).
                mass_c = float(self.mass[owner[c]]) * area / (0.7 * np.pi * rc * rc)
                split.append((x, y, mass_c, int(c)))
        if not keep.any() and not split:
            return None
        sel = np.flatnonzero(keep)
        bx, by, mass = disk_coverage_centroids(
            dist, background, comp.cx[sel], comp.cy[sel], self.disks[owner[sel]],
            self.w0[owner[sel]],
        )
        # A kept component carrying clearly more than one dot's coverage is two dots merged (two
        # markers passing each other): if it holds two dot cores, those replace it, since its
        # centroid lies between the dots and would carry one marker onto the other's dot.
        heavy = mass > _HEAVY_RATIO * self.mass[owner[sel]]
        if heavy.any():
            drop = np.zeros(sel.size, bool)
            for k in np.flatnonzero(heavy):
                c = int(sel[k])
                rc = float(r[c])
                # The overlap of two dots joins their cores at 0.8: raise the level until they part.
                for level in _HEAVY_CORE_LEVELS:
                    cores = dot_cores(dist, background, comp, c, rc, level=level)
                    if len(cores) >= 2:
                        break
                if len(cores) < 2:
                    # Not separable: if it lies within another marker's gate too, it is most
                    # likely both dots and its centroid belongs to neither; nobody takes it.
                    gx_k = bx[k] + (x0[j[c]] - margin)
                    gy_k = by[k] + (y0[j[c]] - tops[j[c]])
                    d_other = np.hypot(pred[:, 0] - gx_k, pred[:, 1] - gy_k)
                    d_other[owner[c]] = np.inf
                    drop[k] = bool((d_other <= search).any())
                    continue
                drop[k] = True
                # Each dot's share of the blob's coverage (the cores shrink with the level).
                mass_c = float(mass[k]) / len(cores)
                for x, y, _ in cores:
                    split.append((x, y, mass_c, c))
            bx, by, mass, sel = bx[~drop], by[~drop], mass[~drop], sel[~drop]
        if split:
            parts_arr = np.asarray(split)
            bx = np.concatenate([bx, parts_arr[:, 0]])
            by = np.concatenate([by, parts_arr[:, 1]])
            mass = np.concatenate([mass, parts_arr[:, 2]])
            sel = np.concatenate([sel, parts_arr[:, 3].astype(np.int64)])
        owner, j = owner[sel], j[sel]
        gx = bx + (x0[j] - margin)
        gy = by + (y0[j] - tops[j])
        ratio = mass / self.mass[owner]
        ok = (
            (np.hypot(gx - pred[owner, 0], gy - pred[owner, 1]) <= search[owner])
            & (ratio >= opt.min_mass_ratio)
            & (ratio <= opt.max_mass_ratio)
        )
        if not ok.any():
            return None
        return owner[ok], np.column_stack([gx[ok], gy[ok]]), mass[ok]

    def _merge(self, cmark: np.ndarray, cxy: np.ndarray) -> np.ndarray:
        """Group candidates seen by several markers' windows into physical blobs: ids ``(N,)``."""
        n = cmark.size
        if n == 1:
            return np.zeros(1, dtype=np.int64)
        tol = np.maximum(1.5, 0.5 * self.radius[cmark])
        diff = cxy[:, None, :] - cxy[None, :, :]
        d2 = np.einsum("ijk,ijk->ij", diff, diff)
        close = d2 < np.minimum(tol[:, None], tol[None, :]) ** 2
        first, second = np.nonzero(close)
        upper = first < second
        first, second = first[upper], second[upper]
        if first.size == 0:  # every candidate is its own blob
            return np.arange(n)
        # union-find over the few close pairs; a group's root is its smallest member
        parent = list(range(n))

        def root(a: int) -> int:
            while parent[a] != a:
                a = parent[a]
            return a

        for a, b in zip(first.tolist(), second.tolist(), strict=True):
            ra, rb = root(a), root(b)
            if ra != rb:
                parent[max(ra, rb)] = min(ra, rb)
        ids = np.array([root(a) for a in range(n)])
        # number the groups in the order of their smallest members
        return np.cumsum(ids == np.arange(n))[ids] - 1


def _assign(
    rows: np.ndarray,
    cost: np.ndarray,
    search: np.ndarray,
    taken: np.ndarray,
    assigned: np.ndarray,
) -> None:
    """Assign free blobs to the markers ``rows`` globally (in place); not assigning costs gate^2."""
    if rows.size == 0:
        return
    free = np.flatnonzero(~taken)
    if free.size == 0:
        return
    sub = cost[rows[:, None], free[None, :]]
    gate = search[rows] ** 2
    feasible = sub <= gate[:, None]
    n_row = feasible.sum(axis=1)
    if n_row.max() <= 1:
        # At most one blob within each marker's gate: if no two markers share it, taking it
        # (cost <= gate) beats leaving the marker unassigned, so that is the optimum.
        hit = np.flatnonzero(n_row)
        cols = free[feasible[hit].argmax(axis=1)]
        if np.unique(cols).size == cols.size:
            assigned[rows[hit]] = cols
            taken[cols] = True
            return
    sub = np.where(feasible, sub, _INFEASIBLE)
    if not feasible.any():
        return
    dummy = np.full((rows.size, rows.size), _INFEASIBLE)
    np.fill_diagonal(dummy, gate)
    full = np.concatenate([sub, dummy], axis=1)
    r_idx, c_idx = linear_sum_assignment(full)
    hit = (c_idx < free.size) & (full[r_idx, c_idx] < _INFEASIBLE)
    assigned[rows[r_idx[hit]]] = free[c_idx[hit]]
    taken[free[c_idx[hit]]] = True
