"""Rendering and framing of the synthetic recordings: sub-pixel marker rendering, occlusions,
marker spacing, and every visible marker inside the frame (split from test_synth.py)."""

from __future__ import annotations

import numpy as np
import pytest

from humanobs.synth import (
    MARKERS,
    PATTERNS,
    TrialParams,
    iter_frames,
    plan_study,
    plan_trial,
    truth_events,
)
from humanobs.synth.render import draw_markers


@pytest.fixture(scope="module")
def study_plans() -> list:
    """Plans (no drawing) of a 40-trial study."""
    return [(tid, plan_trial(p)) for tid, p in plan_study(40, seed=1)]


def _small(pattern: str, **kw) -> TrialParams:
    base = dict(pattern=pattern, shape="circle", surface="paper", circumference_mm=70.0,
                hand_span_mm=175.0, duration_s=3.0, seed=5)
    base.update(kw)
    return TrialParams(**base)


# ----------------------------------------------------------------------------- rendering
def _centroid(diff: np.ndarray) -> tuple[float, float]:
    ys, xs = np.mgrid[0:diff.shape[0], 0:diff.shape[1]]
    return float((diff * xs).sum() / diff.sum()), float((diff * ys).sum() / diff.sum())


def test_isolated_marker_centroid_is_unbiased():
    rng = np.random.default_rng(0)
    worst = 0.0
    for _ in range(200):
        r = rng.uniform(3.0, 7.0)
        bg = rng.integers(0, 256, 3)
        color = rng.integers(0, 256, 3)
        while np.abs(color.astype(int) - bg).max() < 80:
            color = rng.integers(0, 256, 3)
        img = np.empty((40, 40, 3), np.uint8)
        img[:] = bg
        c = rng.uniform(18.0, 21.0, 2)
        draw_markers(img, c[None], r, color[None].astype(np.uint8))
        diff = np.abs(img.astype(float) - bg).sum(axis=2)
        cx, cy = _centroid(diff)
        worst = max(worst, abs(cx - c[0]), abs(cy - c[1]))
    assert worst < 0.05


def test_rendered_object_marker_centroid_is_unbiased():
    plan = plan_trial(_small("direct", circumference_mm=230.0, surface="rubber"))
    frame = next(iter_frames(plan, camera_effects=False)).astype(float)
    face = np.asarray(plan.appearance.face, float)
    r = plan.appearance.marker_radius_px
    j = MARKERS.index("object_center")
    cx, cy = plan.xy_px[0, j]
    h = int(np.ceil(r + 3))
    x0, y0 = int(round(cx)) - h, int(round(cy)) - h
    win = frame[y0:y0 + 2 * h + 1, x0:x0 + 2 * h + 1]
    gx, gy = _centroid(np.abs(win - face).sum(axis=2))
    assert abs(gx + x0 - cx) < 0.05 and abs(gy + y0 - cy) < 0.05


def test_occlusion_hides_exactly_one_marker_for_a_few_frames():
    plan = plan_trial(_small("regrasping", occlusion=True, seed=8))
    occ = plan.occlusion
    assert occ is not None and 0 < occ.start and 3 <= occ.stop - occ.start <= 8
    hidden = ~plan.visible
    assert hidden.sum() == occ.stop - occ.start
    assert hidden[:, occ.marker].sum() == occ.stop - occ.start
    assert not hidden[0].any() and (hidden.sum(axis=1) <= 1).all()
    frames = list(iter_frames(plan, camera_effects=False))
    color = plan.appearance.marker_colors[occ.marker].astype(float)
    skin = np.asarray(plan.appearance.skin, float)
    r = plan.appearance.marker_radius_px
    for k in (occ.start - 1, *range(occ.start, occ.stop), occ.stop):
        x, y = plan.xy_px[k, occ.marker]
        ys, xs = np.mgrid[0:frames[k].shape[0], 0:frames[k].shape[1]]
        disc = np.hypot(xs - x, ys - y) <= r - 0.5
        pix = frames[k][disc].astype(float)
        if plan.visible[k, occ.marker]:
            assert np.abs(pix - color).max(axis=1).mean() < 30.0  # the marker shows
        else:
            assert np.abs(pix - skin).max() < 2.0  # fully covered by the skin blob
    # other markers stay visible and uncovered during the occlusion
    k = occ.start
    for j in range(len(MARKERS)):
        if j != occ.marker:
            x, y = np.round(plan.xy_px[k, j]).astype(int)
            pix = frames[k][y, x].astype(float)
            assert np.abs(pix - plan.appearance.marker_colors[j]).max() < 40.0


def test_frame0_separation_and_marker_spacing(study_plans):
    for tid, plan in study_plans:
        ev = truth_events(plan)
        r = ev["marker_radius_px"]
        assert 2.5 <= r <= 7.0
        assert ev["frame0_min_separation_px"] >= 3.0 * r, tid
        assert ev["min_marker_separation_px"] >= 2.0 * r, tid
        assert 0.2 <= plan.mm_per_px <= 0.7, tid
        xy = plan.xy_px
        assert (xy[..., 0] > r).all() and (xy[..., 0] < 639 - r).all(), tid
        assert (xy[..., 1] > r).all() and (xy[..., 1] < plan.table_row).all(), tid


def _assert_inside_frame(plan, label: str, k_radii: float = 3.0) -> None:
    """Every visible truth marker, every frame: >= k_radii marker radii from each image edge and
    above the table's top edge."""
    p = plan.params
    r = plan.appearance.marker_radius_px
    xy = plan.xy_px[plan.visible]
    gap = np.minimum.reduce([xy[:, 0], p.width_px - 1 - xy[:, 0], xy[:, 1],
                             p.height_px - 1 - xy[:, 1]])
    assert gap.min() >= k_radii * r, (label, float(gap.min()), r)
    assert (xy[:, 1] < plan.table_row).all(), label


def test_markers_stay_inside_the_frame_over_many_studies(study_plans):
    # the studies (seeds 0 and 5, 6 trials) and more drawn trials of the study design
    plans = list(study_plans)
    for seed in (0, 5, 7, 11):
        plans += [(f"{seed}/{tid}", plan_trial(p)) for tid, p in plan_study(12, seed=seed)]
    for tid, plan in plans:
        _assert_inside_frame(plan, tid)


@pytest.mark.parametrize("pattern", PATTERNS)
def test_markers_stay_inside_the_frame_at_extreme_sizes_and_spans(pattern):
    # The study's smallest and largest objects with its smallest and largest hands, every
    # cross-section (also combinations the study never pairs with the pattern, e.g. a direct
    # grasp of a small object, where the folded fingers used to reach through the table).
    shapes = ("circle",) if pattern == "dam" else ("circle", "hexagon", "rectangle", "triangle")
    for shape in shapes:
        for circ in (52.5, 385.0):
            for span in (150.0, 199.0):
                for ia in (False, True) if shape == "triangle" else (False,):
                    p = _small(pattern, shape=shape, circumference_mm=circ, hand_span_mm=span,
                               initial_adjustment=ia, fps=15.0, seed=int(circ + span))
                    _assert_inside_frame(plan_trial(p), f"{shape} {circ} {span} {ia}")
