"""humanobs.markers: sub-pixel accuracy, identity, occlusion, init files, automatic identification.

Ground truth comes from the test renderer in ``_render.py`` (anti-aliased dots with known centres),
never from the tracker itself.
"""

from __future__ import annotations

import math
from pathlib import Path

import _render as R
import numpy as np
import pytest

from humanobs import DEFAULT_MARKER_SET
from humanobs.exceptions import MarkerInitError, TrackingError
from humanobs.markers import (
    MarkerTrack,
    TrackerOptions,
    auto_init,
    read_markers_init,
    track_markers,
)
from humanobs.video import iter_frames, probe_video

W, H, T = 320, 240, 48
STARTS = [(70, 70), (110, 95), (160, 175), (128, 196), (255, 100), (40, 150), (200, 60),
          (175, 140)]
RADII = np.array([3.0, 4.2, 5.0, 3.5, 6.5, 4.0, 7.0, 3.2])
COLOURS = np.array([R.WHITE, R.WHITE, R.GREEN, R.WHITE, R.MAGENTA, R.WHITE, R.GREEN, R.WHITE])


def _scene(seed: int = 2) -> R.Scene:
    paths = R.smooth_paths(T, STARTS, seed=seed)
    return R.Scene(R.textured_background(W, H, seed=1), paths, RADII, COLOURS)


def _init(scene: R.Scene, offset=(1.5, -1.5)) -> dict[str, tuple[float, float]]:
    return {f"m{i}": (float(x + offset[0]), float(y + offset[1]))
            for i, (x, y) in enumerate(scene.centres[0])}


def _track_video(path: Path, init) -> MarkerTrack:
    info = probe_video(path)
    return track_markers(iter_frames(path), init, fps=info.fps, width_px=info.width_px,
                         height_px=info.height_px)


def _rms(track: MarkerTrack, truth: np.ndarray) -> float:
    err = track.xy_px - truth
    return float(np.sqrt(np.mean((err**2).sum(axis=2))))


@pytest.mark.parametrize("suffix", [".avi", ".mp4"])
def test_subpixel_accuracy_clean(tmp_path, suffix):
    scene = _scene()
    path = R.write_video(tmp_path / f"clean{suffix}", R.render(scene), (W, H))
    track = _track_video(path, _init(scene))
    assert track.visible.all()
    assert _rms(track, scene.centres) <= 0.5


@pytest.mark.parametrize("suffix", [".avi", ".mp4"])
def test_accuracy_noise_blur_flicker(tmp_path, suffix):
    scene = _scene(seed=5)
    frames = R.render(scene, noise_sigma=6.0, blur_sigma=0.7, flicker=0.05, seed=3)
    path = R.write_video(tmp_path / f"noisy{suffix}", frames, (W, H))
    track = _track_video(path, _init(scene))
    assert track.visible.mean() > 0.99
    vis = track.visible
    err = np.hypot(*(track.xy_px - scene.centres).transpose(2, 0, 1))
    assert math.sqrt(np.mean(err[vis] ** 2)) <= 1.0
    assert err[vis].max() < 3.0  # no identity swap anywhere


def test_tracks_from_in_memory_frames_and_reports_progress():
    scene = _scene()
    seen = []
    track = track_markers(R.render(scene), _init(scene), fps=30.0, width_px=W, height_px=H,
                          on_frame=seen.append)
    assert seen == list(range(T))
    assert track.xy_px.shape == (T, len(STARTS), 2)
    assert track.names == tuple(f"m{i}" for i in range(len(STARTS)))
    assert _rms(track, scene.centres) <= 0.3


def test_occlusion_is_reported_and_reacquired_without_swap():
    scene = _scene()
    k = 1  # a white dot with another white dot (m7) nearby
    scene.hidden[20:25, k] = True
    track = track_markers(R.render(scene, noise_sigma=3.0), _init(scene), fps=30.0,
                          width_px=W, height_px=H)
    assert not track.visible[20:25, k].any()
    assert np.isnan(track.xy_px[20:25, k]).all()
    assert track.visible[:20, k].all() and track.visible[25:, k].all()
    others = np.delete(np.arange(len(STARTS)), k)
    assert track.visible[:, others].all()
    err = np.hypot(*(track.xy_px - scene.centres).transpose(2, 0, 1))
    assert np.nanmax(err) < 1.0


def _crossing_scene(colour, sep_px: float) -> R.Scene:
    t = np.linspace(0.0, 1.0, T)[:, None]
    a = np.column_stack([60 + 90 * t[:, 0], 70 + 0 * t[:, 0]])
    b = np.column_stack([150 - 90 * t[:, 0], 70 + sep_px + 0 * t[:, 0]])
    c = np.column_stack([60 + 10 * np.sin(t[:, 0] * 6), 180 + 0 * t[:, 0]])
    centres = np.stack([a, b, c], axis=1)
    return R.Scene(R.textured_background(W, H, seed=4), centres, np.array([4.0, 4.0, 4.0]),
                   np.array([colour] * 3))


@pytest.mark.parametrize("colour", [R.WHITE, R.GREEN])
def test_markers_passing_close_do_not_swap(colour):
    """Two same-coloured dots pass each other 11 px apart (gap of 3 px between them)."""
    scene = _crossing_scene(colour, 11.0)
    track = track_markers(R.render(scene, noise_sigma=4.0), _init(scene, (1.0, 1.0)),
                          fps=30.0, width_px=W, height_px=H)
    err = np.hypot(*(track.xy_px - scene.centres).transpose(2, 0, 1))
    assert track.visible.all()
    assert err.max() < 1.0


def test_touching_markers_are_split():
    """Two dots so close that they merge at half coverage are still told apart."""
    scene = _crossing_scene(R.WHITE, 8.5)
    track = track_markers(R.render(scene, blur_sigma=0.8), _init(scene, (0.5, 0.5)),
                          fps=30.0, width_px=W, height_px=H)
    err = np.hypot(*(track.xy_px - scene.centres).transpose(2, 0, 1))
    vis = track.visible
    assert vis.mean() > 0.95
    assert err[vis].max() < 1.5  # never the other marker (8.5 px away)


def test_marker_leaving_the_image_is_not_visible_and_not_invented():
    t = np.arange(T, dtype=float)
    a = np.column_stack([300 + 2.0 * t, 120 + 0 * t])  # leaves through the right edge
    b = np.column_stack([100 + 0 * t, 100 + 0 * t])
    scene = R.Scene(R.textured_background(W, H, seed=1), np.stack([a, b], axis=1),
                    np.array([4.0, 4.0]), np.array([R.WHITE, R.WHITE]))
    track = track_markers(R.render(scene), _init(scene, (0, 0)), fps=30.0, width_px=W,
                          height_px=H)
    out = a[:, 0] + 4.0 > W - 2
    assert not track.visible[out, 0].any()
    assert track.visible[:, 1].all()
    err = np.hypot(*(track.xy_px - scene.centres).transpose(2, 0, 1))
    assert np.nanmax(err) < 1.0


def test_to_frame_layout():
    xy = np.array([[[1.0, 2.0], [np.nan, np.nan]], [[3.0, 4.0], [5.0, 6.0]]])
    track = MarkerTrack(("b", "a"), xy, ~np.isnan(xy[:, :, 0]), 20.0, 10, 10)
    df = track.to_frame()
    assert list(df.columns) == ["frame", "time_s", "marker", "x_px", "y_px", "visible"]
    assert df["frame"].tolist() == [0, 0, 1, 1]
    assert df["marker"].tolist() == ["b", "a", "b", "a"]
    assert df["time_s"].tolist() == [0.0, 0.0, 0.05, 0.05]
    assert df["visible"].tolist() == [1, 0, 1, 1]
    assert np.isnan(df["x_px"][1]) and df["y_px"][3] == 6.0


def test_marker_track_validates():
    xy = np.zeros((2, 1, 2))
    with pytest.raises(TrackingError, match="NaN position"):
        MarkerTrack(("a",), xy, np.zeros((2, 1), bool), 30.0, 10, 10)
    with pytest.raises(TrackingError, match="shape"):
        MarkerTrack(("a", "b"), xy, np.ones((2, 1), bool), 30.0, 10, 10)


def test_init_outside_image_raises():
    scene = _scene()
    init = _init(scene)
    init["m3"] = (float(W + 5), 10.0)
    with pytest.raises(TrackingError, match=r"'m3'.*\(325\.0, 10\.0\).*outside"):
        track_markers(R.render(scene), init, fps=30.0, width_px=W, height_px=H)


def test_init_far_from_any_marker_raises():
    scene = _scene()
    init = _init(scene)
    init["m2"] = (30.0, 220.0)
    with pytest.raises(TrackingError, match=r"'m2'.*\(30\.0, 220\.0\)"):
        track_markers(R.render(scene), init, fps=30.0, width_px=W, height_px=H)


def test_two_markers_on_one_blob_raise():
    scene = _scene()
    init = _init(scene)
    init["m7"] = init["m1"]
    with pytest.raises(TrackingError, match="same blob"):
        track_markers(R.render(scene), init, fps=30.0, width_px=W, height_px=H)


def test_frame_shape_checked():
    scene = _scene()
    frames = list(R.render(scene))[:3]
    frames[2] = frames[2][:, :100]
    with pytest.raises(TrackingError, match="frame 2"):
        track_markers(frames, _init(scene), fps=30.0, width_px=W, height_px=H)
    with pytest.raises(TrackingError, match="no frames"):
        track_markers([], _init(scene), fps=30.0, width_px=W, height_px=H)


def test_tracker_options_validate():
    with pytest.raises(TrackingError, match="search_radius_px"):
        TrackerOptions(search_radius_px=-1.0)
    with pytest.raises(TrackingError, match="min_radius_px"):
        TrackerOptions(min_radius_px=9.0, max_radius_px=3.0)


def test_deterministic():
    scene = _scene()
    a = track_markers(R.render(scene, noise_sigma=6.0, seed=9), _init(scene), fps=30.0,
                      width_px=W, height_px=H)
    b = track_markers(R.render(scene, noise_sigma=6.0, seed=9), _init(scene), fps=30.0,
                      width_px=W, height_px=H)
    np.testing.assert_array_equal(a.xy_px, b.xy_px)


# ------------------------------------------------------------------ read_markers_init
def _csv(tmp_path: Path, text: str, name: str = "init.csv") -> Path:
    path = tmp_path / name
    path.write_text(text)
    return path


def _good_rows() -> list[str]:
    return [f"{n},{10 + i},{20 + i}" for i, n in enumerate(DEFAULT_MARKER_SET.names)]


def test_read_markers_init_ok(tmp_path):
    rows = _good_rows()[::-1]  # any order in the file
    path = _csv(tmp_path, "x_px,marker,y_px,comment\n" + "\n".join(
        f"{r.split(',')[1]},{r.split(',')[0]},{r.split(',')[2]},hi" for r in rows) + "\n")
    init = read_markers_init(path, DEFAULT_MARKER_SET)
    assert tuple(init) == DEFAULT_MARKER_SET.names
    assert init["wrist"] == (10.0, 20.0)


def test_read_markers_init_missing_file(tmp_path):
    with pytest.raises(MarkerInitError, match=r"nothere\.csv.*does not exist"):
        read_markers_init(tmp_path / "nothere.csv", DEFAULT_MARKER_SET)


def test_read_markers_init_empty(tmp_path):
    with pytest.raises(MarkerInitError, match=r"init\.csv.*empty"):
        read_markers_init(_csv(tmp_path, "\n\n"), DEFAULT_MARKER_SET)


def test_read_markers_init_unreadable(tmp_path):
    path = tmp_path / "init.csv"
    path.write_bytes(b"\xff\xfe\x00\x81binary\x00")
    with pytest.raises(MarkerInitError, match=r"init\.csv.*cannot read"):
        read_markers_init(path, DEFAULT_MARKER_SET)


def test_read_markers_init_missing_column(tmp_path):
    with pytest.raises(MarkerInitError, match=r"init\.csv.*missing column.*y_px"):
        read_markers_init(_csv(tmp_path, "marker,x_px\nwrist,1\n"), DEFAULT_MARKER_SET)


@pytest.mark.parametrize("bad", ["abc", "nan", "inf", ""])
def test_read_markers_init_bad_number(tmp_path, bad):
    rows = _good_rows()
    rows[2] = f"{DEFAULT_MARKER_SET.names[2]},{bad},5"
    path = _csv(tmp_path, "marker,x_px,y_px\n" + "\n".join(rows))
    with pytest.raises(MarkerInitError, match=r"init\.csv: row 3 \(line 4\): x_px"):
        read_markers_init(path, DEFAULT_MARKER_SET)


def test_read_markers_init_duplicate(tmp_path):
    rows = _good_rows() + ["wrist,1,2"]
    path = _csv(tmp_path, "marker,x_px,y_px\n" + "\n".join(rows))
    with pytest.raises(MarkerInitError, match=r"row 11.*'wrist' is given more than once"):
        read_markers_init(path, DEFAULT_MARKER_SET)


def test_read_markers_init_unknown_marker(tmp_path):
    rows = _good_rows() + ["pinky_tip,1,2"]
    path = _csv(tmp_path, "marker,x_px,y_px\n" + "\n".join(rows))
    with pytest.raises(MarkerInitError, match=r"row 11.*'pinky_tip'.*'index_tip'"):
        read_markers_init(path, DEFAULT_MARKER_SET)


def test_read_markers_init_missing_markers(tmp_path):
    rows = _good_rows()[:-2]
    path = _csv(tmp_path, "marker,x_px,y_px\n" + "\n".join(rows))
    with pytest.raises(MarkerInitError, match=r"init\.csv.*lacks.*object_center.*object_rim"):
        read_markers_init(path, DEFAULT_MARKER_SET)


# ------------------------------------------------------------------ auto_init
LAYOUT = {
    "wrist": (160.0, 22.0),
    "index_mcp": (126.3, 58.6), "index_pip": (97.8, 92.1), "index_dip": (81.4, 124.7),
    "index_tip": (72.6, 151.2),
    "thumb_mp": (199.5, 64.2), "thumb_ip": (211.7, 101.4), "thumb_tip": (220.3, 140.8),
    "object_center": (160.2, 172.7), "object_rim": (186.4, 189.5),
}


def _layout_frame(drop: str | None = None, noise: float = 0.0) -> np.ndarray:
    names = [n for n in DEFAULT_MARKER_SET.names if n != drop]
    centres = np.array([[LAYOUT[n] for n in names]])
    colours = np.array([R.WHITE if n.startswith(("index", "thumb", "wrist")) else R.PAPER
                        for n in names])
    scene = R.Scene(R.textured_background(W, H, seed=1), centres, np.full(len(names), 3.5),
                    colours)
    return next(R.render(scene, noise_sigma=noise, seed=1))


@pytest.mark.parametrize("noise", [0.0, 6.0])
def test_auto_init_identifies_layout(noise):
    found = auto_init(_layout_frame(noise=noise), DEFAULT_MARKER_SET)
    assert tuple(found) == DEFAULT_MARKER_SET.names
    for name, (x, y) in LAYOUT.items():
        assert math.hypot(found[name][0] - x, found[name][1] - y) < 0.7, name


def test_auto_init_fails_clearly_when_a_marker_is_missing():
    with pytest.raises(MarkerInitError,
                       match="automatic identification failed: found 9 marker-like blobs, "
                             "expected 10"):
        auto_init(_layout_frame(drop="index_pip"), DEFAULT_MARKER_SET)


def test_auto_init_then_track():
    frame = _layout_frame(noise=3.0)
    init = auto_init(frame, DEFAULT_MARKER_SET)
    track = track_markers([frame, frame], init, fps=30.0, width_px=W, height_px=H)
    assert track.visible.all()
    truth = np.array([LAYOUT[n] for n in DEFAULT_MARKER_SET.names])
    assert np.abs(track.xy_px - truth[None]).max() < 0.5


# ------------------------------------------------------------------ synthetic trials
SYNTH_TRIALS = [
    dict(pattern="dam", shape="circle", surface="rubber", circumference_mm=30.0,
         noise_sigma=6.0, codec="MJPG", occlusion=True, seed=0),
    dict(pattern="rolling", shape="hexagon", surface="paper", circumference_mm=120.0,
         noise_sigma=0.0, codec="mp4v", seed=2),
    dict(pattern="regrasping", shape="triangle", surface="rubber", circumference_mm=60.0,
         noise_sigma=6.0, codec="mp4v", occlusion=True, seed=2),
    dict(pattern="sliding", shape="rectangle", surface="paper", circumference_mm=200.0,
         noise_sigma=0.0, codec="MJPG", seed=1),
]


@pytest.mark.parametrize("spec", SYNTH_TRIALS, ids=lambda s: f"{s['pattern']}-{s['codec']}")
def test_synthetic_trials_against_truth(tmp_path, spec):
    """Against humanobs.synth's ground truth: accuracy, no swaps, hidden frames not invented."""
    synth = pytest.importorskip("humanobs.synth")
    import pandas as pd

    params = synth.TrialParams(hand_span_mm=180.0, duration_s=2.0, **spec)
    row = synth.write_trial(params, tmp_path, "trial")
    video = tmp_path / row["video"]
    init = read_markers_init(tmp_path / row["markers_init"], DEFAULT_MARKER_SET)
    track = _track_video(video, init)
    truth = pd.read_csv(tmp_path / "truth" / "trial" / "markers.csv")
    index = {n: i for i, n in enumerate(DEFAULT_MARKER_SET.names)}
    txy = np.full(track.xy_px.shape, np.nan)
    tvis = np.zeros(track.visible.shape, bool)
    f, m = truth["frame"].to_numpy(), truth["marker"].map(index).to_numpy()
    txy[f, m, 0], txy[f, m, 1] = truth["x_px"], truth["y_px"]
    tvis[f, m] = truth["visible"].to_numpy() == 1
    both = tvis & track.visible
    err = np.hypot(*(track.xy_px - txy).transpose(2, 0, 1))
    limit = 0.5 if spec["noise_sigma"] == 0 else 1.0
    assert math.sqrt(np.mean(err[both] ** 2)) <= limit
    assert err[both].max() < 2.0  # zero identity swaps
    assert both.sum() >= 0.97 * tvis.sum()  # nearly every visible marker found
    # Hidden in truth: not visible, or at worst at its own true position (never another's).
    ghost = ~tvis & track.visible
    if ghost.any():
        assert err[ghost].max() < 2.0


def test_rim_marker_at_the_edge_of_a_small_object_is_found_at_frame_0(tmp_path):
    """A dot touching the edge of a small face breaks up in the colour-agnostic contrast map;
    the frame-0 search then falls back to the colour under the init click (issue 2)."""
    synth = pytest.importorskip("humanobs.synth")
    import pandas as pd

    params = synth.TrialParams(pattern="dam", shape="circle", surface="paper",
                               circumference_mm=52.5, hand_span_mm=196.7, noise_sigma=0.0,
                               codec="mp4v", duration_s=1.5, seed=4008876094, occlusion=True)
    row = synth.write_trial(params, tmp_path, "trial")
    init = read_markers_init(tmp_path / row["markers_init"], DEFAULT_MARKER_SET)
    track = _track_video(tmp_path / row["video"], init)
    truth = pd.read_csv(tmp_path / "truth" / "trial" / "markers.csv")
    rim = DEFAULT_MARKER_SET.names.index("object_rim")
    t_rim = truth[truth["marker"] == "object_rim"].sort_values("frame")
    seen = t_rim["visible"].to_numpy() == 1
    assert track.visible[0, rim]
    both = seen & track.visible[:, rim]
    assert both.sum() >= 0.9 * seen.sum()
    err = np.hypot(track.xy_px[both, rim, 0] - t_rim["x_px"].to_numpy()[both],
                   track.xy_px[both, rim, 1] - t_rim["y_px"].to_numpy()[both])
    assert err.max() < 1.0  # its own dot, not the object centre 14 px away


def test_finger_markers_lost_after_a_jerk_are_not_swapped(tmp_path):
    """A one-frame jerk of the index chain (frame 84) loses index_pip/dip/tip; extrapolating that
    jerk's velocity for 3 frames used to carry index_pip onto index_tip's dot (issue 2). The
    chain then reverses (frame 85) and index_dip/tip are lost together; extrapolating their stale
    velocities carried index_tip onto index_dip's dot at frame 87 (markers lost together are now
    held)."""
    synth = pytest.importorskip("humanobs.synth")
    import pandas as pd

    params = synth.TrialParams(pattern="regrasping", shape="triangle", surface="rubber",
                               circumference_mm=140.0, hand_span_mm=151.5, noise_sigma=6.0,
                               codec="mp4v", duration_s=3.46, seed=2710738889,
                               initial_adjustment=True)
    row = synth.write_trial(params, tmp_path, "trial")
    init = read_markers_init(tmp_path / row["markers_init"], DEFAULT_MARKER_SET)
    track = _track_video(tmp_path / row["video"], init)
    truth = pd.read_csv(tmp_path / "truth" / "trial" / "markers.csv")
    names = DEFAULT_MARKER_SET.names
    txy = np.full(track.xy_px.shape, np.nan)
    f, m = truth["frame"].to_numpy(), truth["marker"].map(names.index).to_numpy()
    txy[f, m, 0], txy[f, m, 1] = truth["x_px"], truth["y_px"]
    for name in ("index_pip", "index_dip", "index_tip"):
        k = names.index(name)
        seen = track.visible[:, k]
        own = np.hypot(*(track.xy_px[seen, k] - txy[seen, k]).T)
        assert own.max() < 3.0, name  # never on another marker's dot
    for name in ("index_pip", "index_dip", "index_tip"):
        assert track.visible[80:, names.index(name)].mean() > 0.9, name


def test_marker_resting_against_a_static_one_and_leaving_is_not_swapped():
    """A dot comes to rest 5 px from a static one (they merge into one blob) and leaves again.

    The merged blob's centroid lies between the dots; taken as one marker it carried that marker
    off with the leaving dot and left the other on the static dot (dam_005: index_mcp and
    thumb_mp swapped). Tracked positions must stay on their own dots; while merged, the markers
    may be reported not visible.
    """
    n = 60
    t = np.arange(n, dtype=float)
    # b: 180 -> 155 in 20 frames, rests for 20 frames, goes back in 20 frames
    u = np.clip(np.minimum(t / 20.0, (n - 1 - t) / 19.0), 0.0, 1.0)
    a = np.column_stack([np.full(n, 150.0), np.full(n, 100.0)])
    # resting 5 px from a (dots of radius 3.5 px overlap), on the line from (180, 97) to a
    rest = a[0] + 5.0 * np.array([30.0, -3.0]) / math.hypot(30.0, -3.0)
    b = np.column_stack([180.0 + (rest[0] - 180.0) * u, 97.0 + (rest[1] - 97.0) * u])
    c = np.column_stack([60 + 10 * np.sin(t / 8.0), np.full(n, 180.0)])
    centres = np.stack([a, b, c], axis=1)
    scene = R.Scene(R.textured_background(W, H, seed=4), centres, np.array([3.5, 3.5, 3.5]),
                    np.array([R.WHITE] * 3))
    track = track_markers(R.render(scene, noise_sigma=2.0, blur_sigma=0.6),
                          _init(scene, (0.5, 0.5)), fps=30.0, width_px=W, height_px=H)
    err = np.hypot(*(track.xy_px - scene.centres).transpose(2, 0, 1))
    vis = track.visible
    assert err[vis].max() < 1.0
    assert vis[:12].all() and vis[-8:].all()  # seen whenever the dots are apart
    assert vis[:, 2].all()
