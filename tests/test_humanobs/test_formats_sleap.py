"""SLEAP .slp reader against the real dance.mp4.labels.slp, read independently with h5py."""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest

from humanobs.exceptions import HumanobsError
from humanobs.formats import read_markers

from _formats_data import REAL, SHARED

SLP = REAL / "sleap/dance.mp4.labels.slp"

pytest.importorskip("sleap_io")


def _h5py_truth(path: Path) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(frame_idx (T,), xy (T, 17, 2), score (T, 17)) by the reader's rule, from the raw tables."""
    import h5py

    with h5py.File(path) as f:
        frames, inst = f["frames"][:], f["instances"][:]
        pts, pred = f["points"][:], f["pred_points"][:]
    out_f, out_xy, out_s = [], [], []
    for fr in sorted(frames, key=lambda r: r["frame_idx"]):
        rows = inst[fr["instance_id_start"]:fr["instance_id_end"]]
        user = [r for r in rows if r["instance_type"] == 0]
        r = user[0] if user else max(rows, key=lambda r: r["score"])
        src = pts if r["instance_type"] == 0 else pred
        p = src[r["point_id_start"]:r["point_id_end"]]
        xy = np.stack([p["x"], p["y"]], axis=1)
        xy[~p["visible"]] = np.nan
        score = np.ones(len(p)) if r["instance_type"] == 0 else p["score"]
        out_f.append(fr["frame_idx"])
        out_xy.append(xy)
        out_s.append(np.where(p["visible"], score, 0.0))
    return np.array(out_f), np.array(out_xy), np.array(out_s)


def test_real_slp_matches_h5py() -> None:
    m = read_markers(SLP, fps=30.0, min_likelihood=0.0)
    frame, xy, score = _h5py_truth(SLP)
    assert m.names[:3] == ("nose", "left_eye", "right_eye") and len(m.names) == 17
    np.testing.assert_array_equal(m.frame, frame)
    np.testing.assert_allclose(m.time_s, frame / 30.0)
    np.testing.assert_allclose(m.xy, xy, equal_nan=True)
    np.testing.assert_allclose(m.likelihood, np.clip(score, 0, 1))
    assert m.source == "slp" and m.units == "px"


def test_slp_low_scores_become_invisible() -> None:
    m = read_markers(SLP, fps=30.0)  # min_likelihood 0.6
    _, xy, score = _h5py_truth(SLP)
    expect = ~np.isnan(xy[..., 0]) & (score >= 0.6)
    np.testing.assert_array_equal(m.visible, expect)
    assert 0 < m.visible.sum() < expect.size  # the file really has low-score points
    assert np.isnan(m.xy[~m.visible]).all()


def test_slp_rate_from_the_video_when_it_is_found(tmp_path: Path) -> None:
    video = SHARED / "sleap/dance.mp4"
    if not video.is_file():
        pytest.skip("dance.mp4 (not copied into tests/data) is not available")
    shutil.copy(SLP, tmp_path / SLP.name)
    shutil.copy(video, tmp_path / video.name)
    m = read_markers(tmp_path / SLP.name)
    assert m.fps == pytest.approx(30.0)


def test_slp_errors_name_the_file(tmp_path: Path) -> None:
    with pytest.raises(HumanobsError, match=r"labels.slp: the video's frame rate.*give fps"):
        read_markers(SLP)
    with pytest.raises(HumanobsError, match=r"dance.mp4.labels.slp: no track 'mouse'"):
        read_markers(SLP, fps=30.0, individual="mouse")
    with pytest.raises(HumanobsError, match=r"dance.mp4.labels.slp.*'wrist' -> 'hand'.*'nose'"):
        read_markers(SLP, fps=30.0, aliases={"wrist": "hand"})
    bad = tmp_path / "cut.slp"
    bad.write_bytes(SLP.read_bytes()[:4096])
    with pytest.raises(HumanobsError, match=r"cut.slp: cannot read as a SLEAP"):
        read_markers(bad, fps=30.0)
