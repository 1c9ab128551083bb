"""Synthetic recordings: layout, determinism, truth conventions, pattern signatures, rendering."""

from __future__ import annotations

import json
import math
from pathlib import Path

import cv2
import numpy as np
import pandas as pd
import pytest

from humanobs import DEFAULT_MARKER_SET, HumanobsError
from humanobs.synth import (
    MANIFEST_COLUMNS,
    MARKERS,
    PATTERNS,
    HandModel,
    TrialParams,
    iter_frames,
    plan_study,
    plan_trial,
    synthesize,
    truth_events,
    truth_kinematics,
    write_trial,
)

ANGLES = ("theta_i1", "theta_i2", "theta_i3", "theta_t1", "theta_t2", "theta_ia", "theta_ta")


# ----------------------------------------------------------------------------- independent maths
def _signed(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Signed CCW angle from vectors a to b (T, 2) in (-180, 180] [deg]."""
    cross = a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]
    dot = (a * b).sum(axis=1)
    return np.degrees(np.arctan2(cross, dot))


def _unwrap(a_deg: np.ndarray) -> np.ndarray:
    return np.degrees(np.unwrap(np.radians(a_deg)))


def recompute_angles(xy: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    """DESIGN.md "Angles" from marker positions in the table frame (name -> (T, 2) mm)."""
    out = {}
    for chain in DEFAULT_MARKER_SET.chains:
        pts = [xy[m] for m in chain.markers]
        for j, col in enumerate(chain.joint_angles, start=1):
            out[col] = chain.sign * _signed(pts[j] - pts[j - 1], pts[j + 1] - pts[j])
        last = pts[-1] - pts[-2]
        out[chain.tip_angle] = _unwrap(chain.sign * np.degrees(np.arctan2(last[:, 1], last[:, 0])))
    rim = xy["object_rim"] - xy["object_center"]
    out["theta_B_deg"] = _unwrap(np.degrees(np.arctan2(rim[:, 1], rim[:, 0])))
    return out


def _xy(kin: pd.DataFrame, name: str) -> np.ndarray:
    return kin[[f"{name}_x_mm", f"{name}_y_mm"]].to_numpy()


def _dist(kin: pd.DataFrame, a: str, b: str) -> np.ndarray:
    return np.hypot(*(_xy(kin, a) - _xy(kin, b)).T)


# ----------------------------------------------------------------------------- fixtures
@pytest.fixture(scope="module")
def dataset(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """Five rendered trials, one of each pattern (the study's fixed allocation)."""
    out = tmp_path_factory.mktemp("synth")
    synthesize(out, n_trials=5, seed=3)
    return out


@pytest.fixture(scope="module")
def study_plans() -> list:
    """Plans (no drawing) of a 40-trial study."""
    return [(tid, plan_trial(p)) for tid, p in plan_study(40, seed=1)]


def _small(pattern: str, **kw) -> TrialParams:
    base = dict(pattern=pattern, shape="circle", surface="paper", circumference_mm=70.0,
                hand_span_mm=175.0, duration_s=3.0, seed=5)
    base.update(kw)
    return TrialParams(**base)


# ----------------------------------------------------------------------------- layout
def test_layout_and_manifest_columns(dataset: Path):
    man = pd.read_csv(dataset / "manifest.csv")
    assert tuple(man.columns) == MANIFEST_COLUMNS
    assert set(man["true_pattern"]) == set(PATTERNS)
    assert set(man["object_shape"]) <= {"circle", "hexagon", "rectangle", "triangle"}
    assert set(man["surface"]) <= {"paper", "rubber"}
    for row in man.itertuples():
        suffix = {"MJPG": ".avi", "mp4v": ".mp4"}[row.codec]
        assert row.video == f"videos/{row.trial_id}{suffix}"
        assert (dataset / row.video).is_file()
        init = pd.read_csv(dataset / row.markers_init)
        assert list(init.columns) == ["marker", "x_px", "y_px"]
        assert tuple(init["marker"]) == MARKERS
        truth = dataset / "truth" / row.trial_id
        mk = pd.read_csv(truth / "markers.csv")
        assert list(mk.columns) == ["frame", "time_s", "marker", "x_px", "y_px", "visible"]
        kin = pd.read_csv(truth / "kinematics.csv")
        expected = ["frame", "time_s", *ANGLES, "pB_x_mm", "pB_y_mm", "theta_B_deg"]
        expected += [f"{m}_{a}_mm" for m in MARKERS for a in ("x", "y")]
        assert list(kin.columns) == expected
        ev = json.loads((truth / "events.json").read_text())
        assert ev["pattern"] == row.true_pattern
        assert ev["initial_adjustment"] == bool(row.true_initial_adjustment)
        assert (ev["T_a_s"] is not None) == (row.true_pattern == "dam")
        assert len(mk) == len(kin) * len(MARKERS) == ev["n_frames"] * len(MARKERS)
        assert mk["x_px"].notna().all() and set(mk["visible"]) <= {0, 1}
        # init: frame-0 truth perturbed by at most 1.5 px
        f0 = mk[mk["frame"] == 0].set_index("marker").loc[list(MARKERS)]
        d = np.hypot(init["x_px"].to_numpy() - f0["x_px"].to_numpy(),
                     init["y_px"].to_numpy() - f0["y_px"].to_numpy())
        assert d.max() <= 1.5 + 0.01


def test_videos_decode_with_right_frames_and_fps(dataset: Path):
    man = pd.read_csv(dataset / "manifest.csv")
    assert set(man["codec"]) == {"MJPG", "mp4v"}
    for row in man.itertuples():
        ev = json.loads((dataset / "truth" / row.trial_id / "events.json").read_text())
        cap = cv2.VideoCapture(str(dataset / row.video))
        assert cap.isOpened()
        assert cap.get(cv2.CAP_PROP_FPS) == pytest.approx(30.0)
        n, shape = 0, None
        while True:
            ok, frame = cap.read()
            if not ok:
                break
            shape = frame.shape
            n += 1
        cap.release()
        assert n == ev["n_frames"]
        assert shape == (480, 640, 3)


def test_truth_px_and_mm_agree(dataset: Path):
    man = pd.read_csv(dataset / "manifest.csv")
    for row in man.itertuples():
        truth = dataset / "truth" / row.trial_id
        mk = pd.read_csv(truth / "markers.csv")
        kin = pd.read_csv(truth / "kinematics.csv")
        for name in MARKERS:
            m = mk[mk["marker"] == name]
            np.testing.assert_allclose(m["x_px"].to_numpy() * row.mm_per_px,
                                       kin[f"{name}_x_mm"], atol=2e-5)
            np.testing.assert_allclose((479 - m["y_px"].to_numpy()) * row.mm_per_px,
                                       kin[f"{name}_y_mm"], atol=2e-5)
        np.testing.assert_allclose(kin["pB_x_mm"], kin["object_center_x_mm"])


def test_same_seed_identical_files(tmp_path: Path):
    a, b = tmp_path / "a", tmp_path / "b"
    for out in (a, b):
        synthesize(out, n_trials=2, seed=11, width_px=320, height_px=240)
    assert (a / "manifest.csv").read_bytes() == (b / "manifest.csv").read_bytes()
    for f in sorted((a / "truth").rglob("*")) + sorted((a / "init").glob("*")):
        if f.is_file():
            assert f.read_bytes() == (b / f.relative_to(a)).read_bytes(), f
    assert plan_study(2, seed=11) != plan_study(2, seed=12)


# ----------------------------------------------------------------------------- study design
def test_study_design_covers_patterns_noise_and_codecs():
    for n in (5, 10, 17, 40):
        trials = plan_study(n, seed=n)
        pats = {p.pattern for _, p in trials}
        assert pats == set(PATTERNS), n
    trials = plan_study(8, seed=0, noise_levels=(0, 2, 4, 6))
    combos = {(p.noise_sigma, p.codec) for _, p in trials}
    assert combos == {(s, c) for s in (0.0, 2.0, 4.0, 6.0) for c in ("MJPG", "mp4v")}


def test_study_design_follows_dissertation_rules():
    trials = [p for _, p in plan_study(400, seed=2)]
    for p in trials:
        assert 150.0 <= p.hand_span_mm <= 200.0
        assert 0.26 <= p.d_h <= 2.8
        if p.d_h >= 1.0:
            assert p.pattern == "direct"
        elif p.d_h >= 0.5:
            assert p.pattern in ("sliding", "rolling", "regrasping")
            if p.surface == "rubber":
                assert p.pattern != "sliding"
        else:
            assert p.pattern in ("regrasping", "dam", "rolling")
        if p.pattern == "dam":
            assert p.shape == "circle"
        if p.initial_adjustment:
            assert p.shape == "triangle"
        assert 3.0 <= p.duration_s <= 5.0
    tri = [p for p in trials if p.shape == "triangle"]
    assert 0.55 <= np.mean([p.initial_adjustment for p in tri]) <= 0.85
    occluded = np.mean([p.occlusion for p in trials])
    assert 0.25 <= occluded <= 0.4
    small = [p for p in trials if p.d_h < 0.5]
    assert sum(p.pattern == "regrasping" for p in small) > len(small) / 2


# ----------------------------------------------------------------------------- angle conventions
def test_truth_angles_match_design_recomputation(dataset: Path, study_plans):
    kins = [pd.read_csv(f) for f in sorted((dataset / "truth").glob("*/kinematics.csv"))]
    kins += [truth_kinematics(plan) for _, plan in study_plans[::4]]
    for kin in kins:
        got = recompute_angles({m: _xy(kin, m) for m in MARKERS})
        for col, values in got.items():
            np.testing.assert_allclose(kin[col].to_numpy(), values, atol=2e-3, err_msg=col)
            assert -180.0 < kin[col].iloc[0] <= 180.0


def test_known_postures_give_known_angles():
    hand = HandModel(180.0)
    cases = [  # index theta (3,), thumb theta (2,)
        ((0.0, 0.0, 0.0), (0.0, 0.0)),
        ((90.0, 0.0, 0.0), (90.0, 0.0)),
        ((0.0, 90.0, 0.0), (0.0, 90.0)),
        ((20.0, 30.0, 40.0), (15.0, 25.0)),
    ]
    for ti, tt in cases:
        m = hand.forward(np.array([[0.0, 100.0]]), np.zeros(1), np.array([ti]), np.zeros(1),
                         np.array([tt]))
        got = recompute_angles(m | {"object_center": np.zeros((1, 2)),
                                    "object_rim": np.array([[1.0, 0.0]])})
        for col, v in zip(("theta_i1", "theta_i2", "theta_i3"), ti, strict=True):
            assert got[col][0] == pytest.approx(v, abs=1e-9)
        for col, v in zip(("theta_t1", "theta_t2"), tt, strict=True):
            assert got[col][0] == pytest.approx(v, abs=1e-9)
    # flexion curls the index (left of the object) toward +x and the thumb (right) toward -x
    straight = hand.forward(np.array([[0.0, 100.0]]), np.zeros(1), np.zeros((1, 3)), np.zeros(1),
                            np.zeros((1, 2)))
    flexed = hand.forward(np.array([[0.0, 100.0]]), np.zeros(1), np.array([[0.0, 90.0, 0.0]]),
                          np.zeros(1), np.array([[0.0, 90.0]]))
    assert flexed["index_tip"][0, 0] > straight["index_tip"][0, 0]
    assert flexed["thumb_tip"][0, 0] < straight["thumb_tip"][0, 0]
    assert straight["index_mcp"][0, 0] < 0.0 < straight["thumb_mp"][0, 0]
    # hand span: tip distance in the spread pose
    spread = hand.forward(np.zeros((1, 2)), np.zeros(1), np.array([[-25.0, 0.0, 0.0]]),
                          np.zeros(1), np.array([[-35.0, 0.0]]))
    assert np.hypot(*(spread["index_tip"] - spread["thumb_tip"])[0]) == pytest.approx(180.0)


# ----------------------------------------------------------------------------- signatures
def _signature_checks(kin: pd.DataFrame, ev: dict, d_mm: float) -> None:
    """DESIGN.md "Grasp patterns" thresholds on the truth kinematics."""
    t = kin["time_s"].to_numpy()
    pattern = ev["pattern"]
    table = ev["table_y_mm"]
    y = kin["pB_y_mm"].to_numpy()
    th = kin["theta_B_deg"].to_numpy()
    ow = _dist(kin, "object_center", "wrist")
    t_lift = ev["t_lift_s"]
    assert t_lift is not None, pattern
    k = int(np.searchsorted(t, t_lift))
    assert y[-1] - y[k] > min(8.0, 0.3 * d_mm), pattern  # the object is lifted
    if pattern == "direct":
        closed_i = _dist(kin, "object_center", "index_tip")[k:]
        assert np.ptp(ow[k:]) < 0.15 * d_mm
        assert np.abs(th[k:] - th[k]).max() < 15.0
        assert np.ptp(closed_i) < 0.05 * d_mm  # closed before the rise, no relative motion
    elif pattern == "sliding":
        assert ow[k] - ow[-1] > 0.4 * d_mm
        assert np.ptp(_xy(kin, "wrist")[k:], axis=0).max() < 2.0
        for tip in ("index_tip", "thumb_tip"):
            assert (kin[f"{tip}_y_mm"].to_numpy()[k:] - table).max() < 10.0
        assert np.abs(th[k:] - th[k]).max() < 20.0
    elif pattern == "rolling":
        assert np.abs(th[k:] - th[k]).max() > 45.0
        assert ow[k] - ow[-1] > 0.15 * d_mm
    elif pattern == "regrasping":
        pinch = next(p for p in ev["phases"] if p["name"] == "lift")
        sel = (t >= pinch["start_s"]) & (t < pinch["end_s"])
        for tip in ("index_tip", "thumb_tip"):
            assert np.ptp(_dist(kin, "object_center", tip)[sel]) < 0.5
        assert y[sel].max() - y[sel].min() > 10.0
        after = t >= pinch["end_s"]
        assert ow[after][0] - ow[-1] > 0.5 * d_mm
        assert (kin["index_tip_y_mm"].to_numpy()[after] - table).min() > 5.0  # in the air
    elif pattern == "dam":
        t_a = ev["T_a_s"]
        ka = int(np.searchsorted(t, t_a))  # first frame after T_a
        before = (t > t_a - 0.9) & (t < t_a)
        assert np.ptp(_xy(kin, "wrist")[t < t_a][-30:], axis=0).max() < 0.5
        for col in ("theta_ia", "theta_ta"):
            a = kin[col].to_numpy()
            assert a[before][-1] - a[before][0] > 15.0  # steady rotation before T_a
            assert 25.0 < a[-1] - a[ka - 40] < 55.0
        assert np.ptp(y[before]) < 2.5  # creeping
        vy = np.diff(y)
        assert np.abs(vy[ka - 4:ka - 1]).max() < 0.1  # mm/frame before
        assert vy[ka] > 1.0 or vy[ka - 1] > 1.0  # sudden onset within a frame
        rise = (t >= t_a) & (t < t_a + 0.6)
        assert y[rise].max() - y[ka - 1] > 8.0
        assert 15.0 < abs(th[-1] - th[ka - 1]) < 40.0
    if ev["initial_adjustment"]:
        ia = [p for p in ev["phases"] if p["name"] == "ia_push"][0]
        sel = (t >= ia["start_s"]) & (t <= ia["end_s"] + 0.1)
        assert 15.0 <= np.abs(th[sel] - th[0]).max() <= 30.0
    elif pattern in ("direct", "regrasping"):
        assert np.abs(th[:k] - th[0]).max() < 1.0  # nothing turns the object before the lift


def test_every_pattern_signature_holds_on_truth(study_plans):
    seen = set()
    for tid, plan in study_plans:
        ev = truth_events(plan)
        _signature_checks(truth_kinematics(plan), ev, ev["object"]["diameter_mm"])
        seen.add(ev["pattern"])
        assert ev["ik_error_max_mm"] < 8.0, tid
    assert seen == set(PATTERNS)


def test_signatures_hold_at_extreme_sizes_and_hands():
    cases = [("direct", "triangle", 2.2, True), ("direct", "rectangle", 1.3, False),
             ("sliding", "hexagon", 0.8, False), ("rolling", "circle", 0.8, False),
             ("rolling", "hexagon", 0.8, False), ("regrasping", "triangle", 0.3, True),
             ("regrasping", "hexagon", 0.8, False), ("dam", "circle", 0.3, False),
             ("dam", "circle", 0.45, False)]
    for pattern, shape, dh, ia in cases:
        for span in (152.0, 198.0):
            p = _small(pattern, shape=shape, circumference_mm=round(dh * 175.0, 1),
                       hand_span_mm=span, initial_adjustment=ia, duration_s=3.5)
            plan = plan_trial(p)
            ev = truth_events(plan)
            _signature_checks(truth_kinematics(plan), ev, ev["object"]["diameter_mm"])


def test_noise_levels_render_the_requested_sigma():
    for sigma in (0.0, 4.0):
        p = _small("direct", circumference_mm=230.0, noise_sigma=sigma, blur_sigma_px=0.0,
                   flicker=0.0, duration_s=2.0)
        plan = plan_trial(p)
        clean = next(iter_frames(plan, camera_effects=False)).astype(float)
        noisy = next(iter_frames(plan)).astype(float)
        resid = (noisy - clean)[(clean > 20).all(axis=2) & (clean < 235).all(axis=2)]
        assert resid.std() == pytest.approx(sigma, abs=0.15)


def test_hold_keeps_first_frames_and_time_scale_stretches():
    base = _small("dam", circumference_mm=52.5, duration_s=3.0)
    long = _small("dam", circumference_mm=52.5, duration_s=3.0, hold_s=1.0)
    pa, pb = plan_trial(base), plan_trial(long)
    n = pa.xy_px.shape[0]
    assert pb.xy_px.shape[0] == n + 30
    np.testing.assert_array_equal(pa.xy_px, pb.xy_px[:n])
    for fa, fb, _ in zip(iter_frames(pa), iter_frames(pb), range(3), strict=False):
        np.testing.assert_array_equal(fa, fb)
    slow = plan_trial(_small("dam", circumference_mm=52.5, duration_s=3.0, time_scale=10.0,
                             mm_per_px=pa.mm_per_px))
    assert slow.xy_px.shape[0] == 10 * n
    np.testing.assert_allclose(slow.motion.xy_mm[::10], pa.motion.xy_mm, atol=1e-9)
    ta = truth_events(pa)["T_a_s"]
    assert truth_events(slow)["T_a_s"] == pytest.approx(10 * ta)


def test_write_trial_returns_manifest_row(tmp_path: Path):
    p = _small("sliding", codec="mp4v", duration_s=1.6, width_px=320, height_px=240)
    row = write_trial(p, tmp_path, "one")
    assert tuple(row) == MANIFEST_COLUMNS
    assert row["video"] == "videos/one.mp4" and (tmp_path / row["video"]).is_file()
    assert not list(tmp_path.rglob("*.tmp*"))
    with pytest.raises(HumanobsError, match="trial_id"):
        write_trial(p, tmp_path, "../bad")


@pytest.mark.parametrize("kwargs, match", [
    ({"pattern": "wave"}, "pattern"),
    ({"shape": "oval"}, "shape"),
    ({"pattern": "dam", "shape": "hexagon"}, "dam"),
    ({"initial_adjustment": True}, "initial_adjustment"),
    ({"codec": "H264"}, "codec"),
    ({"noise_sigma": -1.0}, "noise_sigma"),
])
def test_trial_params_are_validated(kwargs, match):
    with pytest.raises(HumanobsError, match=match):
        _small(**{"pattern": "direct", **kwargs})


def test_synthesize_rejects_bad_arguments(tmp_path: Path):
    with pytest.raises(HumanobsError, match="n_trials"):
        synthesize(tmp_path, n_trials=0)
    with pytest.raises(HumanobsError, match="codecs"):
        synthesize(tmp_path, n_trials=1, codecs=("XVID",))


def test_cli_synth(tmp_path: Path, capsys):
    from scalegrasp.cli import main

    out = tmp_path / "set"
    assert main(["synth", str(out), "--trials", "1", "--seed", "4", "--noise", "2"]) == 0
    printed = capsys.readouterr()
    assert printed.out.strip() == str(out / "manifest.csv")
    man = pd.read_csv(out / "manifest.csv")
    assert len(man) == 1 and man["noise_sigma"].iloc[0] == 2.0
    assert main(["synth", str(tmp_path / "x"), "--trials", "0"]) == 2
    assert "error:" in capsys.readouterr().err
    assert math.isfinite(man["mm_per_px"].iloc[0])
