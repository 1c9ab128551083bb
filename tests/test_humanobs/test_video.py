"""humanobs.video: probing, streaming, early close, error propagation."""

from __future__ import annotations

import threading
from pathlib import Path

import cv2
import numpy as np
import pytest

import humanobs.video as video
from humanobs.exceptions import VideoError
from humanobs.video import VideoInfo, iter_frames, probe_video


def _write(path: Path, n: int, *, size=(64, 48), fps: float = 30.0) -> Path:
    fourcc = {".avi": "MJPG", ".mp4": "mp4v"}[path.suffix]
    writer = cv2.VideoWriter(str(path), cv2.VideoWriter_fourcc(*fourcc), fps, size)
    assert writer.isOpened()
    for i in range(n):
        frame = np.full((size[1], size[0], 3), 40, np.uint8)
        cv2.putText(frame, str(i), (5, 30), cv2.FONT_HERSHEY_SIMPLEX, 0.8, (255, 255, 255), 2)
        frame[:, i % size[0]] = 250  # frame-dependent content
        writer.write(frame)
    writer.release()
    return path


@pytest.mark.parametrize("suffix", [".avi", ".mp4"])
def test_probe_reads_properties(tmp_path, suffix):
    path = _write(tmp_path / f"v{suffix}", 23, size=(80, 60), fps=25.0)
    info = probe_video(path)
    assert isinstance(info, VideoInfo)
    assert (info.n_frames, info.width_px, info.height_px) == (23, 80, 60)
    assert info.fps == pytest.approx(25.0)
    assert info.fourcc in ("MJPG", "FMP4", "mp4v", "MP4V")
    assert info.path == path


def test_probe_missing_file(tmp_path):
    with pytest.raises(VideoError, match=r"nope\.avi.*does not exist"):
        probe_video(tmp_path / "nope.avi")


def test_probe_text_file_renamed(tmp_path):
    path = tmp_path / "notes.avi"
    path.write_text("this is not a video\n" * 50)
    with pytest.raises(VideoError, match=r"notes\.avi.*cannot open"):
        probe_video(path)


def test_probe_zero_frames(tmp_path):
    path = _write(tmp_path / "empty.avi", 0)
    with pytest.raises(VideoError, match=r"empty\.avi.*(no decodable frames|cannot open)"):
        probe_video(path)


@pytest.mark.parametrize(("suffix", "message"), [
    (".avi", r"cut\.avi.*truncated or corrupt"),
    (".mp4", r"cut\.mp4"),  # the mp4 index is at the end: "cannot open" or "truncated"
])
def test_probe_truncated(tmp_path, suffix, message):
    path = _write(tmp_path / f"full{suffix}", 40)
    data = path.read_bytes()
    cut = tmp_path / f"cut{suffix}"
    cut.write_bytes(data[: len(data) // 2])
    with pytest.raises(VideoError, match=message):
        probe_video(cut)


@pytest.mark.parametrize("suffix", [".avi", ".mp4"])
def test_light_probe_leaves_the_truncation_check_to_the_stream(tmp_path, suffix):
    path = _write(tmp_path / f"full{suffix}", 40)
    info = probe_video(path, verify_last=False)
    assert (info.n_frames, info.verified) == (40, False)
    assert len(list(iter_frames(path, info=info))) == 40
    cut = tmp_path / f"cut{suffix}"
    data = path.read_bytes()
    cut.write_bytes(data[: len(data) // 2])
    try:
        info = probe_video(cut, verify_last=False)
    except VideoError:
        return  # nothing readable left (mp4 index at the end): reported by the probe
    with pytest.raises(VideoError, match=r"cut\..*truncated or corrupt"):
        list(iter_frames(cut, info=info))


def test_iter_frames_streams_all_frames_in_order(tmp_path):
    path = _write(tmp_path / "v.avi", 17)
    frames = list(iter_frames(path, prefetch=2))
    assert len(frames) == 17
    assert all(f.shape == (48, 64, 3) and f.dtype == np.uint8 for f in frames)
    # Column i % 64 is bright in frame i: the order is kept.
    for i, f in enumerate(frames):
        assert int(np.argmax(f[:, :, 1].mean(axis=0))) == i % 64


def test_iter_frames_takes_a_probed_info(tmp_path):
    path = _write(tmp_path / "v.avi", 9)
    info = probe_video(path)
    frames = list(iter_frames(path, info=info))
    assert len(frames) == 9
    for i, f in enumerate(frames):
        assert int(np.argmax(f[:, :, 1].mean(axis=0))) == i % 64
    other = _write(tmp_path / "w.avi", 3)
    with pytest.raises(VideoError, match="w.avi"):
        iter_frames(other, info=info)
    with pytest.raises(VideoError, match="VideoInfo"):
        iter_frames(path, info="v.avi")


def _decode_threads() -> list[threading.Thread]:
    return [t for t in threading.enumerate() if t.name.startswith("decode:")]


def test_iter_frames_early_close_stops_thread(tmp_path):
    path = _write(tmp_path / "v.avi", 60)
    gen = iter_frames(path, prefetch=3)
    first = [next(gen) for _ in range(2)]
    assert len(first) == 2 and _decode_threads()
    gen.close()
    assert not _decode_threads()


def test_iter_frames_break_stops_thread(tmp_path):
    path = _write(tmp_path / "v.avi", 60)
    for i, _ in enumerate(iter_frames(path, prefetch=2)):
        if i == 3:
            break
    # The for loop dropped its reference: the generator is closed by garbage collection.
    assert not _decode_threads()


def test_iter_frames_memory_is_bounded(tmp_path):
    """The decoder never runs more than `prefetch` frames ahead of the consumer."""
    path = _write(tmp_path / "v.avi", 40)
    gen = iter_frames(path, prefetch=4)
    next(gen)
    worker = _decode_threads()[0]
    worker.join(timeout=0.5)  # give it time to fill the queue
    assert worker.is_alive()  # blocked on the full queue instead of decoding everything
    gen.close()


def test_iter_frames_propagates_decode_failure(tmp_path, monkeypatch):
    """A decode failure part-way (fewer frames than probed) is raised in the consumer."""
    path = _write(tmp_path / "v.avi", 10)
    real = probe_video(path)

    def fake_probe(p):
        return VideoInfo(real.path, real.fps, real.n_frames + 5, real.width_px, real.height_px,
                         real.fourcc)

    monkeypatch.setattr(video, "probe_video", fake_probe)
    got = []
    with pytest.raises(VideoError, match=r"v\.avi.*decoding failed at frame 10 of 15"):
        for f in iter_frames(path):
            got.append(f)
    assert len(got) == 10
    assert not _decode_threads()


def test_iter_frames_errors_at_call(tmp_path):
    with pytest.raises(VideoError, match="does not exist"):
        iter_frames(tmp_path / "missing.mp4")
    with pytest.raises(VideoError, match="prefetch"):
        iter_frames(tmp_path / "missing.mp4", prefetch=0)


def test_video_info_validates():
    with pytest.raises(VideoError, match="fps"):
        VideoInfo(Path("x.avi"), float("nan"), 3, 10, 10, "MJPG")
    with pytest.raises(VideoError, match="n_frames"):
        VideoInfo(Path("x.avi"), 30.0, 0, 10, 10, "MJPG")
