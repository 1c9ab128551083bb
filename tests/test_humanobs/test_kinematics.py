"""humanobs.kinematics: angle conventions, invariances, px->mm, filtering, gap filling."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from humanobs import DEFAULT_MARKER_SET, HumanobsError
from humanobs.kinematics import (
    CONTRACT_COLUMNS,
    KinematicsOptions,
    compute_kinematics,
    fill_short_gaps,
    joint_angles,
    lowpass_segments,
    px_to_table_mm,
    unwrap_deg,
)

NAMES = DEFAULT_MARKER_SET.names
IDX = {n: i for i, n in enumerate(NAMES)}


def _polyline(start, headings_deg, lengths):
    """Points of a chain starting at ``start`` whose segments have the given absolute headings."""
    pts = [np.asarray(start, dtype=float)]
    for h, seg in zip(headings_deg, lengths, strict=True):
        r = np.deg2rad(h)
        pts.append(pts[-1] + seg * np.array([np.cos(r), np.sin(r)]))
    return pts


def _layout(index_headings, thumb_headings, theta_b_deg=30.0, wrist=(0.0, 100.0)):
    """(M, 2) layout of the default marker set from absolute segment headings [deg, CCW from +x]."""
    xy = np.zeros((len(NAMES), 2))
    idx = _polyline(wrist, index_headings, [40.0, 25.0, 20.0, 15.0])
    thb = _polyline(wrist, thumb_headings, [30.0, 25.0, 20.0])
    for n, p in zip(DEFAULT_MARKER_SET.chain("index").markers, idx, strict=True):
        xy[IDX[n]] = p
    for n, p in zip(DEFAULT_MARKER_SET.chain("thumb").markers, thb, strict=True):
        xy[IDX[n]] = p
    c = np.array([40.0, 10.0])
    r = np.deg2rad(theta_b_deg)
    xy[IDX["object_center"]] = c
    xy[IDX["object_rim"]] = c + 8.0 * np.array([np.cos(r), np.sin(r)])
    return xy


def _angles(xy):
    a = joint_angles(xy[None], DEFAULT_MARKER_SET)
    return {k: float(v[0]) for k, v in a.items()}


def test_straight_fingers_have_zero_joint_angles_and_tip_angles_follow_conventions():
    a = _angles(_layout([-60] * 4, [-120] * 3, theta_b_deg=30.0))
    for col in ("theta_i1", "theta_i2", "theta_i3", "theta_t1", "theta_t2"):
        assert a[col] == pytest.approx(0.0, abs=1e-9)
    assert a["theta_ia"] == pytest.approx(-60.0)  # CCW positive from +x
    assert a["theta_ta"] == pytest.approx(120.0)  # CW positive from +x
    assert a["theta_B_deg"] == pytest.approx(30.0)


def test_flexion_is_positive_for_index_ccw_and_thumb_cw():
    # Index left of the object pointing down-right, its segments turning CCW by 10, 20, 30 deg.
    # Thumb on the right pointing down-left, each segment turning CW by 15, 25 deg.
    a = _angles(_layout([-80, -70, -50, -20], [-100, -115, -140]))
    assert a["theta_i1"] == pytest.approx(10.0)
    assert a["theta_i2"] == pytest.approx(20.0)
    assert a["theta_i3"] == pytest.approx(30.0)
    assert a["theta_t1"] == pytest.approx(15.0)
    assert a["theta_t2"] == pytest.approx(25.0)
    assert a["theta_ia"] == pytest.approx(-20.0)
    assert a["theta_ta"] == pytest.approx(140.0)
    # Extension (bending the other way) is negative.
    b = _angles(_layout([-80, -90, -90, -90], [-100, -90, -90]))
    assert b["theta_i1"] == pytest.approx(-10.0)
    assert b["theta_t1"] == pytest.approx(-10.0)


def test_angles_unwrap_across_pm180_and_across_nan_gaps():
    t = np.linspace(0.0, 1.0, 50)
    heading = 170.0 + 40.0 * t  # crosses +180
    xy = np.stack([_layout([-60] * 4, [-120] * 3, theta_b_deg=h) for h in heading])
    xy[20:25, IDX["object_rim"]] = np.nan
    a = joint_angles(xy, DEFAULT_MARKER_SET)
    ok = np.isfinite(a["theta_B_deg"])
    assert not ok[20:25].any()
    np.testing.assert_allclose(a["theta_B_deg"][ok], heading[ok], atol=1e-9)
    assert unwrap_deg(np.array([179.0, np.nan, -179.0]))[2] == pytest.approx(181.0)


@settings(max_examples=40, deadline=None)
@given(
    phi=st.floats(-170.0, 170.0),
    dx=st.floats(-500.0, 500.0),
    dy=st.floats(-500.0, 500.0),
    scale=st.floats(0.2, 5.0),
    flex=st.lists(st.floats(-40.0, 40.0), min_size=5, max_size=5),
)
def test_rigid_rotation_translation_scale(phi, dx, dy, scale, flex):
    ih = np.cumsum([-70.0, flex[0], flex[1], flex[2]])
    th = np.cumsum([-110.0, -flex[3], -flex[4]])
    xy = _layout(ih, th, theta_b_deg=20.0)
    r = np.deg2rad(phi)
    rot = np.array([[np.cos(r), -np.sin(r)], [np.sin(r), np.cos(r)]])
    moved = scale * xy @ rot.T + np.array([dx, dy])
    a, b = _angles(xy), _angles(moved)

    def wrap(d):
        return (d + 180.0) % 360.0 - 180.0

    for col in ("theta_i1", "theta_i2", "theta_i3", "theta_t1", "theta_t2"):
        assert wrap(b[col] - a[col]) == pytest.approx(0.0, abs=1e-6)
    assert wrap(b["theta_ia"] - a["theta_ia"] - phi) == pytest.approx(0.0, abs=1e-6)
    assert wrap(b["theta_B_deg"] - a["theta_B_deg"] - phi) == pytest.approx(0.0, abs=1e-6)
    assert wrap(b["theta_ta"] - a["theta_ta"] + phi) == pytest.approx(0.0, abs=1e-6)


def test_px_to_table_mm():
    xy = np.array([[0.0, 479.0], [10.0, 0.0], [np.nan, 5.0]])
    out = px_to_table_mm(xy, mm_per_px=0.5, height_px=480)
    np.testing.assert_allclose(out[0], [0.0, 0.0])
    np.testing.assert_allclose(out[1], [5.0, 239.5])
    assert np.isnan(out[2, 0]) and out[2, 1] == pytest.approx(237.0)
    with pytest.raises(HumanobsError, match="mm_per_px"):
        px_to_table_mm(xy, mm_per_px=0.0, height_px=480)
    with pytest.raises(HumanobsError, match="height_px"):
        px_to_table_mm(xy, mm_per_px=1.0, height_px=0)


def test_options_are_validated():
    KinematicsOptions(cutoff_hz=None)
    KinematicsOptions(cutoff_hz=0)
    for kw in ({"cutoff_hz": -1.0}, {"cutoff_hz": float("nan")}, {"filter_order": 0},
               {"filter_order": 2.5}, {"max_gap_frames": -1}):
        with pytest.raises(HumanobsError):
            KinematicsOptions(**kw)


def test_zero_phase_filter_passes_slow_sinusoid_without_shift_and_keeps_nan_segments():
    fps = 30.0
    t = np.arange(300) / fps
    slow = 5.0 * np.sin(2 * np.pi * 0.5 * t) + 2.0 * t
    fast = 0.5 * np.sin(2 * np.pi * 12.0 * t)
    x = slow + fast
    x[100:110] = np.nan  # NaN runs split the series into three filtered segments
    x[200:205] = np.nan
    y = lowpass_segments(x, fps=fps, cutoff_hz=6.0)
    assert np.isnan(y[100:110]).all() and np.isnan(y[200:205]).all()
    ok = np.isfinite(y)
    # No phase shift / bias: the slow part passes, the 12 Hz part is removed.
    assert np.sqrt(np.mean((y[ok] - slow[ok]) ** 2)) < 0.05
    ys, ss = y[20:90] - y[20:90].mean(), slow[20:90] - slow[20:90].mean()
    assert np.argmax(np.correlate(ys, ss, "full")) == len(ys) - 1  # zero lag


def test_short_segments_stay_unfiltered_and_nyquist_is_checked():
    x = np.full(40, np.nan)
    x[10:18] = np.arange(8.0) ** 2 + np.array([0, 1, 0, 1, 0, 1, 0, 1])
    y = lowpass_segments(x, fps=30.0, cutoff_hz=6.0)
    np.testing.assert_array_equal(y[10:18], x[10:18])
    with pytest.raises(HumanobsError, match="fps/2"):
        lowpass_segments(x, fps=30.0, cutoff_hz=15.0)


def test_fill_short_gaps_interpolates_and_flags_only_short_interior_gaps():
    t = np.arange(60.0)
    s = np.column_stack([t, 0.01 * t**2])
    s[[0, 1], :] = np.nan  # leading gap: no visible frame before -> stays NaN
    s[10:13] = np.nan  # 3-frame interior gap -> filled
    s[30:40] = np.nan  # 10-frame gap -> stays
    s[59] = np.nan  # trailing
    out, flag = fill_short_gaps(s, max_gap_frames=5)
    assert flag[10:13].all() and flag.sum() == 3
    np.testing.assert_allclose(out[10:13, 0], t[10:13], atol=1e-9)
    np.testing.assert_allclose(out[10:13, 1], 0.01 * t[10:13] ** 2, atol=0.02)
    assert np.isnan(out[30:40]).all() and np.isnan(out[:2]).all() and np.isnan(out[59]).all()
    out0, flag0 = fill_short_gaps(s, max_gap_frames=0)
    assert not flag0.any() and np.isnan(out0[10:13]).all()


@dataclass
class _Track:
    names: tuple
    xy_px: np.ndarray
    visible: np.ndarray
    fps: float = 30.0
    width_px: int = 640
    height_px: int = 480


def _smooth_track(n_frames=90, mm_per_px=0.25):
    t = np.arange(n_frames) / 30.0
    frames = []
    for tt in t:
        f = 10.0 * tt
        xy = _layout([-80, -80 + f, -80 + 2 * f, -80 + 3 * f], [-100, -100 - f, -100 - 2 * f],
                     theta_b_deg=30.0 + 20.0 * tt, wrist=(20.0 + 5.0 * tt, 110.0))
        xy[IDX["object_center"], 1] += 3.0 * tt**2
        xy[IDX["object_rim"], 1] += 3.0 * tt**2
        frames.append(xy)
    xy_mm = np.stack(frames)
    xy_px = np.empty_like(xy_mm)
    xy_px[..., 0] = xy_mm[..., 0] / mm_per_px
    xy_px[..., 1] = 479 - xy_mm[..., 1] / mm_per_px
    order = list(reversed(NAMES))  # the track may list markers in any order
    idx = [NAMES.index(n) for n in order]
    track = _Track(tuple(order), xy_px[:, idx].copy(), np.ones((n_frames, len(NAMES)), bool))
    return track, xy_mm


def test_compute_kinematics_columns_and_accuracy_on_smooth_motion():
    track, xy_mm = _smooth_track()
    kin = compute_kinematics(track, DEFAULT_MARKER_SET, mm_per_px=0.25)
    extra = ["interpolated", "n_interpolated"] + [f"{n}_{a}_mm" for n in NAMES for a in "xy"]
    assert list(kin.columns) == list(CONTRACT_COLUMNS) + extra
    assert kin["frame"].tolist() == list(range(90))
    np.testing.assert_allclose(kin["time_s"], np.arange(90) / 30.0)
    truth = joint_angles(xy_mm, DEFAULT_MARKER_SET)
    for col, val in truth.items():
        assert np.sqrt(np.mean((kin[col] - val) ** 2)) < 0.05, col
    np.testing.assert_allclose(kin["pB_y_mm"], xy_mm[:, IDX["object_center"], 1], atol=0.02)
    assert kin["interpolated"].sum() == 0


def test_compute_kinematics_gaps():
    track, xy_mm = _smooth_track()
    k = track.names.index("index_tip")
    track.visible[40:43, k] = False
    track.xy_px[40:43, k] = np.nan
    j = track.names.index("object_rim")
    track.visible[60:75, j] = False  # long gap stays NaN
    kin = compute_kinematics(track, DEFAULT_MARKER_SET, mm_per_px=0.25,
                             options=KinematicsOptions(cutoff_hz=None))
    assert kin["interpolated"].tolist()[40:43] == [1, 1, 1] and kin["interpolated"].sum() == 3
    assert kin["n_interpolated"].max() == 1
    np.testing.assert_allclose(kin["index_tip_x_mm"][40:43], xy_mm[40:43, IDX["index_tip"], 0],
                               atol=0.05)
    assert kin["theta_B_deg"][60:75].isna().all() and kin["theta_B_deg"][:60].notna().all()
    assert kin["theta_ia"].notna().all()


def test_compute_kinematics_errors():
    track, _ = _smooth_track()
    with pytest.raises(HumanobsError, match="fps/2"):
        compute_kinematics(track, DEFAULT_MARKER_SET, mm_per_px=0.25,
                           options=KinematicsOptions(cutoff_hz=20.0))
    bad = _Track(track.names[1:], track.xy_px[:, 1:], track.visible[:, 1:])
    with pytest.raises(HumanobsError, match="lacks markers"):
        compute_kinematics(bad, DEFAULT_MARKER_SET, mm_per_px=0.25)


def test_custom_marker_set_columns_and_extra_track_markers():
    from humanobs import Chain, MarkerSet

    ms = MarkerSet(chains=(Chain("index", 1, ("wrist", "index_mcp", "index_pip", "index_tip"),
                                 ("a1", "a2"), "tip"),))
    track, xy_mm = _smooth_track(n_frames=20)
    kin = compute_kinematics(track, ms, mm_per_px=0.25, options=KinematicsOptions(cutoff_hz=0))
    head = ["frame", "time_s", "a1", "a2", "tip", "pB_x_mm", "pB_y_mm", "theta_B_deg",
            "interpolated", "n_interpolated"]
    assert list(kin.columns[: len(head)]) == head
    # the set's markers first, then the track's other markers
    marker_cols = [c[:-5] for c in kin.columns[len(head):] if c.endswith("_x_mm")]
    assert marker_cols[: len(ms.names)] == list(ms.names)
    assert set(marker_cols) == set(NAMES)
    # a2 is the angle at index_pip between index_mcp->index_pip and index_pip->index_tip
    v1 = xy_mm[:, IDX["index_pip"]] - xy_mm[:, IDX["index_mcp"]]
    v2 = xy_mm[:, IDX["index_tip"]] - xy_mm[:, IDX["index_pip"]]
    want = np.rad2deg(np.arctan2(v1[:, 0] * v2[:, 1] - v1[:, 1] * v2[:, 0],
                                 (v1 * v2).sum(axis=1)))
    np.testing.assert_allclose(kin["a2"], want, atol=1e-6)
