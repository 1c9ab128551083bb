"""humanobs.overlay: the labeled video is a decodable video of the same length and size."""

from __future__ import annotations

import _render as R
import numpy as np
import pytest

from humanobs.exceptions import HumanobsError, VideoError
from humanobs.markers import MarkerTrack, track_markers
from humanobs.overlay import write_labeled_video
from humanobs.video import iter_frames, probe_video

W, H, T = 160, 120, 12


@pytest.fixture()
def recording(tmp_path):
    t = np.arange(T, dtype=float)
    centres = np.stack([np.column_stack([40 + t, 40 + 0 * t]),
                        np.column_stack([100 - t, 70 + 0.5 * t])], axis=1)
    scene = R.Scene(R.textured_background(W, H, seed=1), centres, np.array([4.0, 4.0]),
                    np.array([R.WHITE, R.GREEN]))
    path = R.write_video(tmp_path / "rec.avi", R.render(scene), (W, H))
    init = {"a": (40.0, 40.0), "b": (100.0, 70.0)}
    track = track_markers(iter_frames(path), init, fps=30.0, width_px=W, height_px=H)
    return path, track


@pytest.mark.parametrize("suffix", [".avi", ".mp4"])
def test_labeled_video_same_length(tmp_path, recording, suffix):
    path, track = recording
    out = tmp_path / "out" / f"labeled{suffix}"
    write_labeled_video(path, track, out, trail_frames=5)
    info = probe_video(out)
    assert (info.n_frames, info.width_px, info.height_px) == (T, W, H)
    # Something was drawn: the labeled frames differ from the originals.
    diff = [np.abs(a.astype(int) - b.astype(int)).max()
            for a, b in zip(iter_frames(path), iter_frames(out), strict=True)]
    assert min(diff) > 50
    assert not list((tmp_path / "out").glob(".*tmp*"))  # no temp file left


def test_labeled_video_bad_extension(tmp_path, recording):
    path, track = recording
    with pytest.raises(HumanobsError, match=r"\.mkv.*\.avi"):
        write_labeled_video(path, track, tmp_path / "x.mkv")


def test_labeled_video_track_mismatch(tmp_path, recording):
    path, track = recording
    short = MarkerTrack(track.names, track.xy_px[:5], track.visible[:5], track.fps, W, H)
    out = tmp_path / "x.avi"
    with pytest.raises(VideoError, match="frames"):
        write_labeled_video(path, short, out)
    assert not out.exists()
