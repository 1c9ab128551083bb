"""humanobs.events on analytic per-pattern trajectories (markers -> compute_kinematics -> events).

The trajectories follow DESIGN.md's pattern definitions directly (hand above the object, index tip
on the left, thumb tip on the right); they are built here from closed-form ramps, independently of
the feature code.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass

import numpy as np
import pandas as pd
import pytest

from humanobs import DEFAULT_MARKER_SET, HumanobsError
from humanobs.events import (
    EventsResult,
    analyze_events,
    detect_initial_adjustment,
    detect_t_a,
    fit_onset,
    trial_features,
)
from humanobs.kinematics import compute_kinematics
from humanobs.objects import object_geometry
from humanobs.patterns import PATTERNS as PATTERNS_ALL
from humanobs.patterns import classify as classify_features

FPS = 30.0
MM_PER_PX = 0.25
HEIGHT_PX = 1000
TABLE_Y = 20.0
NAMES = DEFAULT_MARKER_SET.names


def ramp(t, t0, t1):
    """Smoothstep from 0 (t <= t0) to 1 (t >= t1)."""
    u = np.clip((t - t0) / (t1 - t0), 0.0, 1.0)
    return u * u * (3 - 2 * u)


def lin(t, t0, t1):
    return np.clip((t - t0) / (t1 - t0), 0.0, 1.0)


def _rot(v, deg):
    r = np.deg2rad(deg)
    c, s = np.cos(r), np.sin(r)
    return np.stack([c * v[..., 0] - s * v[..., 1], s * v[..., 0] + c * v[..., 1]], axis=-1)


def _chain(wrist, tip, heading_deg, n_inner, side):
    """Markers wrist -> inner... -> tip; the last segment has the given heading (T,) [deg]."""
    h = np.deg2rad(heading_deg)
    last = tip - 12.0 * np.stack([np.cos(h), np.sin(h)], axis=-1)
    pts = [wrist]
    for k in range(1, n_inner):
        u = k / n_inner
        p = wrist + u * (last - wrist)
        d = last - wrist
        normal = np.stack([-d[:, 1], d[:, 0]], axis=-1) * side * 0.15 * math.sin(math.pi * u)
        pts.append(p + normal)
    pts += [last, tip]
    return pts


def make_trial(pattern, *, shape="circle", circumference_mm=100.0, duration_s=3.0, t_a_s=1.5,
               initial_adjustment=False):
    """(T, M, 2) marker positions [mm] of one analytic trial, and its T_a."""
    geom = object_geometry(shape, circumference_mm)
    d = geom.equivalent_diameter_mm
    t = np.arange(int(round(duration_s * FPS))) / FPS
    n = len(t)
    one = np.ones(n)
    x0, y0 = 100.0, TABLE_Y + geom.centroid_height_mm
    obj = np.stack([x0 * one, y0 * one], axis=-1)
    theta = 30.0 * one
    wrist = np.stack([x0 * one, (y0 + 2.5 * d) * one], axis=-1)
    tip_l = np.stack([(x0 - 0.8 * d) * one, (TABLE_Y + 0.3 * d) * one], axis=-1)
    tip_r = np.stack([(x0 + 0.8 * d) * one, (TABLE_Y + 0.3 * d) * one], axis=-1)
    head_l, head_r = -70.0 * one, -110.0 * one
    t0 = 0.0
    if initial_adjustment:
        # Rotate about the right bottom edge (pivot on the table) by -15 deg, then keep that pose.
        phi = -15.0 * ramp(t, 0.2, 0.7)
        pivot = np.array([x0 + geom.half_base_mm, TABLE_Y])
        obj = pivot + _rot(np.array([x0, y0]) - pivot, phi)
        theta = theta + phi
        t0 = 0.8
    if pattern == "direct":
        c = ramp(t, t0 + 0.2, t0 + 0.9)[:, None]
        tip_l = tip_l + c * [0.25 * d, 0.0]
        tip_r = tip_r - c * [0.25 * d, 0.0]
        head_l, head_r = head_l + 25 * c[:, 0], head_r - 25 * c[:, 0]
        up = (1.5 * d * ramp(t, t0 + 1.1, t0 + 2.0))[:, None] * [0.0, 1.0]
        wrist, tip_l, tip_r, obj = wrist + up, tip_l + up, tip_r + up, obj + up
    elif pattern == "sliding":
        c = ramp(t, t0 + 0.1, t0 + 0.6)[:, None]
        tip_l = tip_l + c * [0.35 * d, -0.25 * d]
        tip_r = tip_r - c * [0.35 * d, 0.25 * d]
        wrist = wrist + c * [0.0, -0.25 * d]
        s = ramp(t, t0 + 0.8, t0 + 1.8)
        obj = obj + (0.9 * d * s)[:, None] * [0.0, 1.0]
        theta = theta + 5.0 * s
    elif pattern == "rolling":
        s = ramp(t, t0 + 0.6, t0 + 2.0)
        obj = obj + s[:, None] * [0.3 * d, 0.9 * d]
        theta = theta - 70.0 * s
        tip_l = tip_l + s[:, None] * [0.3 * d, 0.4 * d]
    elif pattern == "regrasping":
        c = ramp(t, 0.2, 0.7)[:, None]
        tip_l = tip_l + c * [0.3 * d, 0.2 * d]
        tip_r = tip_r - c * [0.3 * d, -0.2 * d]
        up = (0.8 * d * ramp(t, 0.9, 1.5))[:, None] * [0.0, 1.0]
        wrist, tip_l, tip_r, obj = wrist + up, tip_l + up, tip_r + up, obj + up
        draw = (0.9 * d * ramp(t, 1.7, 2.5))[:, None] * [0.0, 1.0]
        tip_l, tip_r, obj = tip_l + draw, tip_r + draw, obj + draw
    elif pattern == "dam":
        tip_l = tip_l + [0.3 * d, -0.2 * d]
        tip_r = tip_r - [0.3 * d, 0.2 * d]
        r = lin(t, 0.3, 2.0)
        head_l, head_r = head_l + 35.0 * r, head_r - 35.0 * r
        creep = lin(t, 0.3, t_a_s)
        obj = obj + creep[:, None] * [0.02 * d, 0.03 * d]
        # sudden onset (velocity jumps at T_a), smooth stop
        rise = 1.0 - (1.0 - np.clip(t - t_a_s, 0.0, 0.4) / 0.4) ** 3
        obj = obj + (0.6 * d * rise)[:, None] * [0.0, 1.0]
        theta = theta + 25.0 * rise
    else:
        raise AssertionError(pattern)
    rim = obj + 0.3 * d * np.stack([np.cos(np.deg2rad(theta)), np.sin(np.deg2rad(theta))], -1)
    index = _chain(wrist, tip_l, head_l, 3, +1)
    thumb = _chain(wrist, tip_r, head_r, 2, -1)
    pos = dict(zip(DEFAULT_MARKER_SET.chain("index").markers, index, strict=True))
    pos.update(zip(DEFAULT_MARKER_SET.chain("thumb").markers, thumb, strict=True))
    pos["object_center"], pos["object_rim"] = obj, rim
    return np.stack([pos[m] for m in NAMES], axis=1)


@dataclass
class _Track:
    names: tuple
    xy_px: np.ndarray
    visible: np.ndarray
    fps: float = FPS
    width_px: int = 1000
    height_px: int = HEIGHT_PX


def kinematics_of(xy_mm, *, noise_px=0.0, seed=0):
    px = np.empty_like(xy_mm)
    px[..., 0] = xy_mm[..., 0] / MM_PER_PX
    px[..., 1] = HEIGHT_PX - 1 - xy_mm[..., 1] / MM_PER_PX
    px = px + np.random.default_rng(seed).normal(0.0, noise_px, px.shape)
    track = _Track(NAMES, px, np.ones(px.shape[:2], dtype=bool))
    return compute_kinematics(track, DEFAULT_MARKER_SET, mm_per_px=MM_PER_PX)


CASES = [
    ("direct", "circle"), ("direct", "hexagon"), ("sliding", "circle"), ("sliding", "rectangle"),
    ("rolling", "circle"), ("rolling", "hexagon"), ("regrasping", "circle"),
    ("regrasping", "rectangle"), ("dam", "circle"), ("dam", "hexagon"),
]


@pytest.mark.parametrize(("pattern", "shape"), CASES)
@pytest.mark.parametrize("noise_px", [0.0, 0.3])
def test_patterns_of_analytic_trials(pattern, shape, noise_px):
    kin = kinematics_of(make_trial(pattern, shape=shape), noise_px=noise_px, seed=3)
    res = analyze_events(kin, object_shape=shape, object_circumference_mm=100.0)
    assert res.pattern == pattern, res.features
    assert not res.initial_adjustment
    if pattern == "dam":
        assert res.T_a_s == pytest.approx(1.5, abs=1.0 / FPS)
    else:
        assert res.T_a_s is None


@pytest.mark.parametrize("t_a_s", [1.2, 1.37, 1.5, 1.61])
@pytest.mark.parametrize("circumference_mm", [40.0, 100.0])
def test_t_a_within_one_frame_with_default_filtering(t_a_s, circumference_mm):
    kin = kinematics_of(make_trial("dam", circumference_mm=circumference_mm, t_a_s=t_a_s),
                        noise_px=0.2, seed=1)
    t_a = detect_t_a(kin, object_shape="circle", object_circumference_mm=circumference_mm)
    assert abs(t_a - t_a_s) * FPS <= 1.0


def test_fit_onset_recovers_subframe_breakpoint():
    t = np.arange(60) / FPS
    tau = 1.0123
    y = 0.5 * t + 30.0 * np.maximum(t - tau, 0) + 5.0 * np.maximum(t - tau, 0) ** 2
    est, rms = fit_onset(t, y)
    assert est == pytest.approx(tau, abs=0.1 / FPS) and rms < 0.05


def test_initial_adjustment_on_triangle():
    for ia in (True, False):
        xy = make_trial("sliding", shape="triangle", initial_adjustment=ia)
        kin = kinematics_of(xy, noise_px=0.2)
        assert detect_initial_adjustment(kin, object_shape="triangle",
                                         object_circumference_mm=100.0) is ia
        f = trial_features(kin, object_shape="triangle", object_circumference_mm=100.0)
        assert f["initial_adjustment"] is ia
    # a circle rolling on the table is not rotated about an edge
    kin = kinematics_of(make_trial("rolling"))
    assert not detect_initial_adjustment(kin, object_shape="circle", object_circumference_mm=100.0)


def test_table_height_and_clearance_geometry():
    kin = kinematics_of(make_trial("direct", shape="triangle"))
    f = trial_features(kin, object_shape="triangle", object_circumference_mm=100.0)
    assert f["table_y_mm"] == pytest.approx(TABLE_Y, abs=0.05)
    g = object_geometry("rectangle", 40.0)  # 10 mm square: corner 5*sqrt(2) below at 45 deg
    np.testing.assert_allclose(g.depth_below_centroid_mm(np.array([0.0, 45.0, 90.0])),
                               [5.0, 5.0 * math.sqrt(2), 5.0], atol=1e-9)
    tri = object_geometry("triangle", 30.0)  # side 10: rotating by 60 deg puts a vertex down
    np.testing.assert_allclose(tri.depth_below_centroid_mm(np.array([0.0, 60.0])),
                               [10 / (2 * math.sqrt(3)), 10 / math.sqrt(3)], atol=1e-9)


def test_to_json_is_json_safe_and_has_exact_keys():
    kin = kinematics_of(make_trial("direct"))
    res = analyze_events(kin, object_shape="circle", object_circumference_mm=100.0)
    res2 = EventsResult(res.pattern, float("nan"), res.initial_adjustment,
                        {**res.features, "x": float("inf"), "b": np.bool_(True)})
    for r in (res, res2):
        js = r.to_json()
        assert set(js) == {"pattern", "T_a_s", "initial_adjustment", "features"}
        json.dumps(js, allow_nan=False)
    assert res2.to_json()["T_a_s"] is None and res2.to_json()["features"]["x"] is None


def test_errors_name_the_problem():
    kin = kinematics_of(make_trial("direct"))
    with pytest.raises(HumanobsError, match="lacks columns"):
        analyze_events(kin.drop(columns=["wrist_x_mm"]), object_shape="circle",
                       object_circumference_mm=100.0)
    bad = kin.copy()
    bad.loc[5:, ["pB_y_mm", "object_center_y_mm", "object_rim_y_mm"]] = np.nan
    with pytest.raises(HumanobsError, match="pB_y_mm"):
        analyze_events(bad, object_shape="circle", object_circumference_mm=100.0)
    with pytest.raises(HumanobsError, match="valid shapes"):
        analyze_events(kin, object_shape="star", object_circumference_mm=100.0)
    assert isinstance(kin, pd.DataFrame)


# --------------------------------------------------------------------------- synthetic study truth
@pytest.fixture(scope="module")
def synthetic_plans():
    """A small synthetic study (no video rendering): 20 trials with every pattern, DAM trials and
    initial adjustments on triangles."""
    from humanobs.synth import plan_study, plan_trial, truth_events, truth_kinematics

    out = []
    for _tid, params in plan_study(20, seed=0):
        plan = plan_trial(params)
        out.append((params, plan, truth_kinematics(plan), truth_events(plan)))
    return out


def _score(results):
    ok = [got.pattern == ev["pattern"] for _p, ev, got in results]
    ia = [got.initial_adjustment == ev["initial_adjustment"] for _p, ev, got in results]
    ta = [abs(got.T_a_s - ev["T_a_s"]) * p.fps for p, ev, got in results if ev["pattern"] == "dam"]
    return float(np.mean(ok)), float(np.mean(ia)), ta


def test_synthetic_truth_kinematics(synthetic_plans):
    results = [
        (p, ev, analyze_events(kin, object_shape=p.shape,
                               object_circumference_mm=p.circumference_mm))
        for p, _plan, kin, ev in synthetic_plans
    ]
    acc, ia, ta = _score(results)
    assert {ev["pattern"] for _p, ev, _g in results} == set(PATTERNS_ALL)
    assert any(ev["initial_adjustment"] for _p, ev, _g in results)
    assert acc >= 0.95 and ia == 1.0
    assert len(ta) >= 2 and max(ta) <= 1.0


def test_synthetic_tracked_like_with_default_filtering(synthetic_plans):
    """Truth marker centres plus 0.2 px noise, hidden where the truth says so, through
    compute_kinematics with the default options (gap filling, 6 Hz zero-phase filter)."""
    from humanobs.synth import MARKERS

    results = []
    rng = np.random.default_rng(5)
    for p, plan, _kin, ev in synthetic_plans:
        xy = plan.xy_px + rng.normal(0.0, 0.2, plan.xy_px.shape)
        xy[~plan.visible] = np.nan
        track = _Track(tuple(MARKERS), xy, plan.visible.copy(), p.fps, p.width_px, p.height_px)
        kin = compute_kinematics(track, DEFAULT_MARKER_SET, mm_per_px=plan.mm_per_px)
        results.append((p, ev, analyze_events(kin, object_shape=p.shape,
                                              object_circumference_mm=p.circumference_mm)))
    acc, ia, ta = _score(results)
    assert acc >= 0.95 and ia == 1.0
    assert len(ta) >= 2 and max(ta) <= 1.0


def test_lost_hand_marker_degrades_features_not_the_trial():
    kin = kinematics_of(make_trial("direct"))
    kin.loc[:, ["thumb_tip_x_mm", "thumb_tip_y_mm", "theta_ta"]] = np.nan
    res = analyze_events(kin, object_shape="circle", object_circumference_mm=100.0)
    assert res.pattern == "direct"
    js = res.to_json()
    assert js["features"]["tip_rotation_min_deg"] is None
    assert js["features"]["rise_tip_height_D"] is None
    json.dumps(js, allow_nan=False)


def test_centre_from_rim_when_the_centre_marker_is_lost():
    xy = make_trial("regrasping")
    kin = kinematics_of(xy)
    ref = trial_features(kin, object_shape="circle", object_circumference_mm=100.0)
    lost = kin.copy()
    lost.loc[50:, ["pB_x_mm", "pB_y_mm", "object_center_x_mm", "object_center_y_mm"]] = np.nan
    got = trial_features(lost, object_shape="circle", object_circumference_mm=100.0)
    assert got["drawn_toward_wrist_D"] == pytest.approx(ref["drawn_toward_wrist_D"], abs=0.02)
    assert classify_features(got) == "regrasping"


@pytest.mark.parametrize(("shape", "side", "height", "centroid"), [
    ("circle", 60 / math.pi, 60 / math.pi, 30 / math.pi),
    ("hexagon", 10.0, 10.0 * math.sqrt(3), 5.0 * math.sqrt(3)),
    ("rectangle", 15.0, 15.0, 7.5),
    ("square", 15.0, 15.0, 7.5),
    ("triangle", 20.0, 10.0 * math.sqrt(3), 10.0 / math.sqrt(3)),
])
def test_object_geometry_from_circumference(shape, side, height, centroid):
    g = object_geometry(shape, 60.0)
    assert g.side_mm == pytest.approx(side)
    assert g.height_mm == pytest.approx(height)
    assert g.centroid_height_mm == pytest.approx(centroid)
    assert g.equivalent_diameter_mm == pytest.approx(60.0 / math.pi)
    assert g.depth_below_centroid_mm(np.array([0.0]))[0] == pytest.approx(centroid)


def test_object_geometry_errors():
    from humanobs.exceptions import TrialSpecError

    with pytest.raises(TrialSpecError, match="valid shapes: circle, hexagon, rectangle, triangle"):
        object_geometry("oval", 50.0)
    for bad in (0.0, -3.0, float("nan"), None, True):
        with pytest.raises(TrialSpecError, match="object_circumference_mm"):
            object_geometry("circle", bad)
