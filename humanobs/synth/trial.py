"""One synthetic trial: place the motion in the image, choose the look, render, write the files.

:func:`plan_trial` does everything except drawing (fast, pure); :func:`iter_frames` draws the
frames before encoding; :func:`write_trial` writes the video, ``init/`` and ``truth/`` files and
returns the manifest row. Every random choice comes from ``params.seed`` through separate streams,
so a longer ``hold_s`` leaves the first frames bit-identical.
"""

from __future__ import annotations

import logging
from collections.abc import Iterator
from dataclasses import dataclass
from typing import Any

import numpy as np

from humanobs.synth.geometry import ColumnSection, HandModel
from humanobs.synth.motion import MARKERS, Motion, rim_room_mm, solve_motion
from humanobs.synth.params import TrialParams
from humanobs.synth.render import (
    Appearance,
    HandPx,
    camera,
    draw_hand,
    draw_markers,
    draw_object,
    draw_occluder,
    make_appearance,
    make_background,
)
from humanobs.synth.timeline import IDX

log = logging.getLogger(__name__)

_MARGIN_X_PX = 16.0
_MARGIN_TOP_PX = 12.0
_NOISE_PAD = 99991
LIFT_THRESHOLD_MM = 2.5
"""The object has lifted off once its lowest point is this high above the table [mm]."""


def _rng(seed: int, stream: int) -> np.random.Generator:
    return np.random.default_rng([seed, stream])


@dataclass(frozen=True)
class Occlusion:
    """A skin-coloured blob hiding one marker during frames [start, stop).

    Attributes:
        marker: Index of the hidden marker in :data:`MARKERS`.
        start: First hidden frame.
        stop: One past the last hidden frame.
        offset_px: Blob centre relative to the marker (2,) [px].
        axes_px: Semi-axes of the blob (major, minor) [px].
        angle_deg: Orientation of the blob [deg].
    """

    marker: int
    start: int
    stop: int
    offset_px: np.ndarray
    axes_px: tuple[float, float]
    angle_deg: float


@dataclass(frozen=True)
class TrialPlan:
    """Everything needed to draw and document one trial.

    Attributes:
        params: The trial parameters.
        motion: Exact kinematics in the motion frame.
        mm_per_px: Image scale [mm/px].
        table_row: Image row of the table's top edge [px].
        offset_mm: Motion frame -> table frame translation (2,) [mm].
        xy_px: Marker centres (T, M, 2) [px].
        xy_mm: Marker positions in the table frame (T, M, 2) [mm].
        visible: (T, M) bool, False where occluded.
        occlusion: The occlusion, if any.
        appearance: Colours and camera.
        hand_px: Drawn radii of the hand [px].
        t_lift_s: Lift-off time of the object (lowest point above :data:`LIFT_THRESHOLD_MM`) [s].
    """

    params: TrialParams
    motion: Motion
    mm_per_px: float
    table_row: int
    offset_mm: np.ndarray
    xy_px: np.ndarray
    xy_mm: np.ndarray
    visible: np.ndarray
    occlusion: Occlusion | None
    appearance: Appearance
    hand_px: HandPx
    t_lift_s: float | None

    def to_px(self, xy_motion_mm: np.ndarray) -> np.ndarray:
        """Motion-frame mm (..., 2) -> image px (..., 2)."""
        xy = np.asarray(xy_motion_mm, dtype=float) + self.offset_mm
        h = self.params.height_px
        return np.stack([xy[..., 0] / self.mm_per_px, (h - 1) - xy[..., 1] / self.mm_per_px],
                        axis=-1)


def _pairwise_min(xy: np.ndarray) -> np.ndarray:
    """Smallest distance between any two markers per frame (T,) for xy (T, M, 2)."""
    d = np.hypot(*(xy[:, :, None, :] - xy[:, None, :, :]).transpose(3, 0, 1, 2))
    m = xy.shape[1]
    d[:, np.arange(m), np.arange(m)] = np.inf
    return d.min(axis=(1, 2))


def _layout(params: TrialParams, motion: Motion, hand: HandModel, section: ColumnSection,
            rng: np.random.Generator) -> tuple[float, int, np.ndarray]:
    """Scale, table row and offset so that hand and object fit the frame with margins.

    Every marker of every frame (drawn hand radius included) fits: left/right margins
    :data:`_MARGIN_X_PX`, top :data:`_MARGIN_TOP_PX`; anything below the table surface (the
    planners avoid it) keeps :data:`_MARGIN_X_PX` from the bottom edge, the table moving up.
    """
    w_px, h_px = params.width_px, params.height_px
    table_row = h_px - 1 - int(round(rng.uniform(0.07, 0.11) * h_px))
    pad = max(max(hand.index_radii), max(hand.thumb_radii), hand.palm_radius)
    xy = motion.xy_mm[:, :8].reshape(-1, 2)
    c = motion.states[:, [IDX["cx"], IDX["cy"]]]
    r = section.circumradius_mm
    x_lo = min(float(xy[:, 0].min()) - pad, float(c[:, 0].min()) - r)
    x_hi = max(float(xy[:, 0].max()) + pad, float(c[:, 0].max()) + r)
    y_hi = max(float(xy[:, 1].max()) + pad, float(c[:, 1].max()) + r)
    y_lo = min(0.0, float(xy[:, 1].min()) - pad)
    if params.mm_per_px is not None:
        mmpp = params.mm_per_px
    else:
        fit = max((x_hi - x_lo) / (w_px - 2 * _MARGIN_X_PX), y_hi / (table_row - _MARGIN_TOP_PX),
                  (y_hi - y_lo) / (h_px - 1 - _MARGIN_TOP_PX - _MARGIN_X_PX))
        mmpp = float(np.ceil(max(0.25, fit * rng.uniform(1.0, 1.12)) * 1e5) / 1e5)
        if mmpp > 0.65:
            log.info("scene needs %.3f mm/px to fit %dx%d px", mmpp, w_px, h_px)
    table_row = min(table_row, int(np.floor(h_px - 1 - _MARGIN_X_PX + y_lo / mmpp)))
    lo = _MARGIN_X_PX * mmpp - x_lo
    hi = (w_px - 1 - _MARGIN_X_PX) * mmpp - x_hi
    x_off = rng.uniform(lo, hi) if hi > lo else 0.5 * (lo + hi)
    return mmpp, table_row, np.array([x_off, (h_px - 1 - table_row) * mmpp])


def _marker_radius(params: TrialParams, xy_px: np.ndarray, room_px: float, n_motion: int,
                   rng: np.random.Generator) -> float:
    want = rng.uniform(3.0, 7.0)
    if params.marker_radius_px is not None:
        return float(params.marker_radius_px)
    sep0 = float(_pairwise_min(xy_px[:1])[0])
    sep = float(_pairwise_min(xy_px[:n_motion]).min())
    r = min(want, sep0 / 3.2, sep / 2.3, room_px - 1.0)
    return float(max(r, 2.5))


def _occlusion(xy_px: np.ndarray, radius: float, n_motion: int, rng: np.random.Generator
               ) -> Occlusion | None:
    n_markers = xy_px.shape[1]
    first = max(3, int(0.2 * n_motion))
    last = n_motion - 12
    if last <= first:
        return None
    for _ in range(300):
        m = int(rng.integers(n_markers))
        length = int(rng.integers(3, 9))
        start = int(rng.integers(first, last))
        off = rng.uniform(0.0, 0.3 * radius) * np.array(
            [np.cos(a := rng.uniform(0, 2 * np.pi)), np.sin(a)])
        minor = radius + float(np.hypot(*off)) + rng.uniform(3.0, 5.0)
        major = minor * rng.uniform(1.0, 1.5)
        centre = xy_px[start:start + length, m] + off
        others = np.delete(xy_px[start:start + length], m, axis=1)
        gap = np.hypot(*(others - centre[:, None]).transpose(2, 0, 1)).min()
        if gap > major + radius + 3.0:
            return Occlusion(marker=m, start=start, stop=start + length, offset_px=off,
                             axes_px=(float(major), float(minor)),
                             angle_deg=float(rng.uniform(0, 180)))
    log.info("no place for an occlusion found")
    return None


def _lift_time(motion: Motion, section: ColumnSection) -> float | None:
    st = motion.states
    low = st[:, IDX["cy"]] - section.lowest_offset_mm(st[:, IDX["th"]])
    above = np.nonzero(low > LIFT_THRESHOLD_MM)[0]
    if len(above) == 0:
        return None
    k = int(above[0])
    if k == 0:
        return 0.0
    t0, t1 = motion.times_s[k - 1], motion.times_s[k]
    y0, y1 = low[k - 1], low[k]
    return float(t0 + (LIFT_THRESHOLD_MM - y0) / (y1 - y0) * (t1 - t0))


def plan_trial(params: TrialParams, /) -> TrialPlan:
    """Solve the motion and choose layout, look and occlusion of a trial (no drawing).

    Args:
        params: The trial.

    Returns:
        The plan: exact marker positions in px and mm for every frame, visibility, appearance.
    """
    hand = HandModel(params.hand_span_mm)
    section = ColumnSection(params.shape, params.circumference_mm)
    motion = solve_motion(params, _rng(params.seed, 0))
    look = _rng(params.seed, 1)
    mmpp, table_row, offset = _layout(params, motion, hand, section, look)
    xy_mm = motion.xy_mm + offset
    h = params.height_px
    xy_px = np.stack([xy_mm[..., 0] / mmpp, (h - 1) - xy_mm[..., 1] / mmpp], axis=-1)
    n_motion = min(params.n_frames, round(params.duration_s * params.time_scale * params.fps))
    room = rim_room_mm(section, motion.rim_radius_mm, motion.rim_phase_deg) / mmpp
    radius = _marker_radius(params, xy_px, room, n_motion, look)
    blur = params.blur_sigma_px if params.blur_sigma_px is not None else look.uniform(0.0, 1.0)
    flicker = params.flicker if params.flicker is not None else look.uniform(0.008, 0.025)
    background = make_background(_rng(params.seed, 7), params.width_px, h, table_row)
    app = make_appearance(look, surface=params.surface, n_hand=8, n_object=2,
                          background=background, marker_radius_px=radius, blur_sigma_px=blur,
                          flicker=flicker, noise_sigma=params.noise_sigma)
    occ = _occlusion(xy_px, radius, n_motion, _rng(params.seed, 2)) if params.occlusion else None
    visible = np.ones(xy_px.shape[:2], dtype=bool)
    if occ is not None:
        visible[occ.start:occ.stop, occ.marker] = False
    hand_px = HandPx(index=tuple(r / mmpp for r in hand.index_radii),  # type: ignore[arg-type]
                     thumb=tuple(r / mmpp for r in hand.thumb_radii),  # type: ignore[arg-type]
                     palm=hand.palm_radius / mmpp, forearm=19.0 * hand.scale / mmpp,
                     forearm_length=110.0 * hand.scale / mmpp)
    return TrialPlan(params=params, motion=motion, mm_per_px=mmpp, table_row=table_row,
                     offset_mm=offset, xy_px=xy_px, xy_mm=xy_mm, visible=visible,
                     occlusion=occ, appearance=app, hand_px=hand_px,
                     t_lift_s=_lift_time(motion, section))


def iter_frames(plan: TrialPlan, /, *, camera_effects: bool = True) -> Iterator[np.ndarray]:
    """The frames of a trial before encoding, (H, W, 3) uint8 BGR each.

    Args:
        plan: From :func:`plan_trial`.
        camera_effects: Apply blur, flicker and noise (False: the clean drawing).
    """
    p = plan.params
    app = plan.appearance
    section = ColumnSection(p.shape, p.circumference_mm)
    n = len(plan.motion.times_s)
    gains = 1.0 + app.flicker * np.clip(_rng(p.seed, 3).normal(size=n), -2.5, 2.5)
    offsets = _rng(p.seed, 4).integers(0, _NOISE_PAD, size=n)
    size = p.height_px * p.width_px * 3
    buf = None
    if camera_effects and app.noise_sigma > 0:
        buf = np.round(_rng(p.seed, 5).normal(0.0, app.noise_sigma, size + _NOISE_PAD)
                       ).astype(np.int16)
    st = plan.motion.states
    names = MARKERS
    for k in range(n):
        img = app.background.copy()
        c_mm = st[k, [IDX["cx"], IDX["cy"]]]
        th = float(st[k, IDX["th"]])
        if section.n_sides == 0:
            c_px = plan.to_px(c_mm)
            draw_object(img, np.empty((0, 2)), (c_px, section.circumradius_mm / plan.mm_per_px),
                        app)
        else:
            draw_object(img, plan.to_px(section.vertices(th) + c_mm), None, app)
        m = {name: plan.xy_px[k, j] for j, name in enumerate(names)}
        psi = np.radians(st[k, IDX["psi"]])
        up = np.array([np.cos(psi) * 0.1 - np.sin(psi), -(np.sin(psi) * 0.1 + np.cos(psi))])
        draw_hand(img, m, up / np.hypot(*up), plan.hand_px, app)
        draw_markers(img, plan.xy_px[k], app.marker_radius_px, app.marker_colors)
        occ = plan.occlusion
        if occ is not None and occ.start <= k < occ.stop:
            draw_occluder(img, plan.xy_px[k, occ.marker] + occ.offset_px, occ.axes_px,
                          occ.angle_deg, app)
        if camera_effects:
            noise = None
            if buf is not None:
                o = int(offsets[k])
                noise = buf[o:o + size].reshape(p.height_px, p.width_px, 3)
            img = camera(img, app, float(gains[k]), noise)
        yield img


def truth_events(plan: TrialPlan, /) -> dict[str, Any]:
    """The content of ``truth/<trial_id>/events.json``."""
    p = plan.params
    section = ColumnSection(p.shape, p.circumference_mm)
    info = dict(plan.motion.info)
    t_a = None
    if p.pattern == "dam":
        t_a = next(t0 for name, t0, _ in plan.motion.phases if name == info["t_a_phase"])
    occ = plan.occlusion
    return {
        "pattern": p.pattern,
        "T_a_s": t_a,
        "initial_adjustment": bool(p.initial_adjustment),
        "t_lift_s": plan.t_lift_s,
        "lift_threshold_mm": LIFT_THRESHOLD_MM,
        "phases": [{"name": n, "start_s": a, "end_s": b} for n, a, b in plan.motion.phases],
        "object": {"shape": p.shape, "circumference_mm": p.circumference_mm,
                   "diameter_mm": section.diameter_mm, "inradius_mm": section.inradius_mm,
                   "circumradius_mm": section.circumradius_mm,
                   "rim_radius_mm": plan.motion.rim_radius_mm},
        "surface": p.surface,
        "d_h": p.d_h,
        "hand_span_mm": p.hand_span_mm,
        "subject": p.subject,
        "mm_per_px": plan.mm_per_px,
        "table_y_mm": float(plan.offset_mm[1]),
        "fps": p.fps,
        "n_frames": p.n_frames,
        "duration_s": p.duration_s,
        "time_scale": p.time_scale,
        "hold_s": p.hold_s,
        "noise_sigma": p.noise_sigma,
        "codec": p.codec,
        "seed": p.seed,
        "marker_radius_px": plan.appearance.marker_radius_px,
        "blur_sigma_px": plan.appearance.blur_sigma_px,
        "flicker": plan.appearance.flicker,
        "occlusion": None if occ is None else {
            "marker": MARKERS[occ.marker], "start_frame": occ.start, "stop_frame": occ.stop},
        "min_marker_separation_px": float(_pairwise_min(plan.xy_px).min()),
        "frame0_min_separation_px": float(_pairwise_min(plan.xy_px[:1])[0]),
        "ik_error_max_mm": float(plan.motion.ik_error_mm.max()),
        "pattern_info": info,
    }
