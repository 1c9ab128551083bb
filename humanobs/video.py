"""Video input: probe a recording and stream its frames.

Frames are decoded with OpenCV in a background thread feeding a bounded queue, so decoding overlaps
with whatever the consumer does (OpenCV releases the GIL while it decodes) and memory stays flat in
the length of the video: at most ``prefetch`` decoded frames exist at any time.

Frames are ``(H, W, 3)`` ``uint8`` arrays in OpenCV's BGR channel order, image y down.
"""

from __future__ import annotations

import atexit
import logging
import math
import queue
import threading
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np

from humanobs.exceptions import VideoError

__all__ = ["VideoInfo", "iter_frames", "probe_video"]

_log = logging.getLogger(__name__)

#: Frame rates outside this range [Hz] are treated as a broken header.
_FPS_RANGE_HZ = (0.1, 10000.0)


@dataclass(frozen=True)
class VideoInfo:
    """What :func:`probe_video` learned about a video file.

    Attributes:
        path: The video file.
        fps: Frame rate [Hz] (from the container).
        n_frames: Number of decodable frames.
        width_px: Frame width [px].
        height_px: Frame height [px].
        fourcc: Four-character codec code as reported by the decoder (e.g. ``"MJPG"``, ``"FMP4"``).
        verified: Whether ``n_frames`` was checked by decoding the last frame (or by counting);
            if not, it is the container's count and :func:`iter_frames` checks it while
            streaming (same tolerance as the probe).
    """

    path: Path
    fps: float
    n_frames: int
    width_px: int
    height_px: int
    fourcc: str
    verified: bool = True

    def __post_init__(self) -> None:
        if not (math.isfinite(self.fps) and self.fps > 0):
            raise VideoError(f"{self.path}: `fps` must be finite and > 0, got {self.fps!r}")
        if self.n_frames < 1:
            raise VideoError(f"{self.path}: `n_frames` must be >= 1, got {self.n_frames!r}")
        if self.width_px < 1 or self.height_px < 1:
            raise VideoError(
                f"{self.path}: frame size must be positive, got {self.width_px}x{self.height_px}"
            )

    @property
    def duration_s(self) -> float:
        """Duration [s] = n_frames / fps."""
        return self.n_frames / self.fps


def _open(path: Path) -> cv2.VideoCapture:
    if not path.exists():
        raise VideoError(f"{path}: video file does not exist")
    if not path.is_file():
        raise VideoError(f"{path}: video path is not a file")
    cap = cv2.VideoCapture(str(path), cv2.CAP_FFMPEG)
    if not cap.isOpened():
        cap.release()
        raise VideoError(
            f"{path}: cannot open as a video (not a video file, unsupported codec or corrupt)"
        )
    return cap


def _fourcc_str(code: float) -> str:
    value = int(code) & 0xFFFFFFFF
    text = value.to_bytes(4, "little").decode("latin-1")
    return text if text.isprintable() and value else ""


def _count_frames(cap: cv2.VideoCapture) -> int:
    cap.set(cv2.CAP_PROP_POS_FRAMES, 0)
    n = 0
    while cap.grab():
        n += 1
    return n


def probe_video(path: str | Path, /, *, verify_last: bool = True) -> VideoInfo:
    """Open a video and check that it can be decoded from its first to its last frame.

    The frame count comes from the container; the first frame and the last frame are decoded to
    check it. If the last frame cannot be decoded the frames are counted; a count well below the
    header's (more than 1 % and 2 frames short) means a truncated or corrupt file.

    Args:
        path: The video file.
        verify_last: Seek to and decode the last frame (costs a seek, about 10 ms for a short
            MJPG clip, more for inter-frame codecs). ``False`` trusts the container's count
            and leaves the check to :func:`iter_frames`, which decodes every frame anyway (the
            result has ``verified=False``).

    Returns:
        The video's properties.

    Raises:
        VideoError: The file is missing, is not a video or cannot be opened, has no decodable
            frame, is truncated or corrupt, or has an invalid frame rate. The message names the
            file.
    """
    path = Path(path)
    cap = _open(path)
    try:
        fps = float(cap.get(cv2.CAP_PROP_FPS))
        if not (math.isfinite(fps) and _FPS_RANGE_HZ[0] <= fps <= _FPS_RANGE_HZ[1]):
            raise VideoError(
                f"{path}: invalid frame rate {fps!r} Hz in the video header "
                f"(valid: {_FPS_RANGE_HZ[0]} to {_FPS_RANGE_HZ[1]} Hz)"
            )
        ok, frame = cap.read()
        if not ok or frame is None:
            raise VideoError(f"{path}: the video has no decodable frames")
        if frame.ndim != 3 or frame.shape[2] != 3:
            raise VideoError(f"{path}: expected 3-channel frames, got shape {frame.shape}")
        height_px, width_px = int(frame.shape[0]), int(frame.shape[1])
        fourcc = _fourcc_str(cap.get(cv2.CAP_PROP_FOURCC))
        n_header = int(cap.get(cv2.CAP_PROP_FRAME_COUNT))
        n_frames = n_header
        last_ok = False
        if n_header == 1:
            last_ok = True
        elif n_header > 1 and not verify_last:
            return VideoInfo(path=path, fps=fps, n_frames=n_header, width_px=width_px,
                             height_px=height_px, fourcc=fourcc, verified=False)
        elif n_header > 1:
            cap.set(cv2.CAP_PROP_POS_FRAMES, n_header - 1)
            ok, _ = cap.read()
            last_ok = bool(ok)
        if not last_ok:
            n_frames = _count_frames(cap)
            if n_header > 0 and n_frames < n_header - _count_slack(n_header):
                raise VideoError(
                    f"{path}: truncated or corrupt video: the header announces {n_header} frames "
                    f"but only {n_frames} can be decoded"
                )
            if n_frames < 1:
                raise VideoError(f"{path}: the video has no decodable frames")
            if n_header > 0 and n_frames != n_header:
                _log.warning("%s: header announces %d frames, %d decodable", path, n_header,
                             n_frames)
        return VideoInfo(
            path=path,
            fps=fps,
            n_frames=n_frames,
            width_px=width_px,
            height_px=height_px,
            fourcc=fourcc,
        )
    finally:
        cap.release()


_END = object()

#: Running decode threads (stop event, thread), stopped at interpreter exit: a daemon thread
#: killed inside OpenCV at shutdown aborts the process.
_ACTIVE: set[tuple[threading.Event, threading.Thread]] = set()
_ACTIVE_LOCK = threading.Lock()
_ATEXIT_REGISTERED = False


def _stop_all() -> None:
    with _ACTIVE_LOCK:
        active = list(_ACTIVE)
    for stop, _ in active:
        stop.set()
    for _, thread in active:
        thread.join(timeout=2.0)


def _register(entry: tuple[threading.Event, threading.Thread]) -> None:
    global _ATEXIT_REGISTERED
    with _ACTIVE_LOCK:
        if not _ATEXIT_REGISTERED:
            atexit.register(_stop_all)
            _ATEXIT_REGISTERED = True
        _ACTIVE.add(entry)


class _Failure:
    """Carries an exception from the decode thread to the consumer."""

    def __init__(self, exc: BaseException) -> None:
        self.exc = exc


def _decode_worker(
    path: Path, n_expected: int, slack: int, out: queue.Queue, stop: threading.Event
) -> None:
    def put(item: object) -> bool:
        while not stop.is_set():
            try:
                out.put(item, timeout=0.05)
                return True
            except queue.Full:
                continue
        return False

    cap = None
    try:
        cap = _open(path)
        n = 0
        while not stop.is_set():
            ok, frame = cap.read()
            if not ok or frame is None:
                break
            n += 1
            if not put(frame):
                return
        if stop.is_set():
            return
        if n < n_expected - slack:
            put(_Failure(VideoError(
                f"{path}: decoding failed at frame {n} of {n_expected} (truncated or corrupt video)"
            )))
            return
        if n < n_expected:
            _log.warning("%s: header announces %d frames, %d decodable", path, n_expected, n)
        put(_END)
    except BaseException as exc:  # noqa: BLE001 - handed to the consumer, re-raised there
        put(_Failure(exc))
    finally:
        if cap is not None:
            cap.release()


def iter_frames(
    path: str | Path, /, *, prefetch: int = 8, info: VideoInfo | None = None
) -> Iterator[np.ndarray]:
    """Stream the frames of a video, decoding ahead in a background thread.

    At most ``prefetch`` decoded frames wait in the queue, so memory does not grow with the video's
    length. Closing the generator early (``break`` in a ``for`` loop, ``.close()``, garbage
    collection) stops and joins the decode thread.

    Args:
        path: The video file.
        prefetch: Capacity of the frame queue (>= 1).
        info: The result of :func:`probe_video` on the same file, when the caller has it already
            (saves probing the file a second time); ``None`` probes it here.

    Yields:
        Frames ``(H, W, 3)`` ``uint8`` BGR, in order.

    Raises:
        VideoError: As :func:`probe_video` (raised by this call, before any frame is decoded in
            the background), or, while iterating, when decoding fails part-way (truncated or
            corrupt file).
    """
    if isinstance(prefetch, bool) or not isinstance(prefetch, int) or prefetch < 1:
        raise VideoError(f"`prefetch` must be an integer >= 1, got {prefetch!r}")
    path = Path(path)
    if info is None:
        info = probe_video(path)
    elif not isinstance(info, VideoInfo):
        raise VideoError(f"`info` must be a VideoInfo from probe_video or None, got {info!r}")
    elif info.path.resolve() != path.resolve():
        raise VideoError(f"`info` describes {info.path}, not {path}")
    # An unverified count is the container's: tolerate the probe's slack (see probe_video).
    slack = 0 if info.verified else _count_slack(info.n_frames)
    return _stream(path, info.n_frames, slack, prefetch)


def _count_slack(n_header: int) -> int:
    """Frames a container's count may over-announce before the file counts as truncated."""
    return max(2, math.ceil(0.01 * n_header))


def _stream(path: Path, n_frames: int, slack: int, prefetch: int) -> Iterator[np.ndarray]:
    frames: queue.Queue = queue.Queue(maxsize=prefetch)
    stop = threading.Event()
    worker = threading.Thread(
        target=_decode_worker,
        args=(path, n_frames, slack, frames, stop),
        name=f"decode:{path.name}",
        daemon=True,
    )
    entry = (stop, worker)
    _register(entry)
    worker.start()
    try:
        while True:
            item = frames.get()
            if item is _END:
                return
            if isinstance(item, _Failure):
                raise item.exc
            yield item
    finally:
        stop.set()
        while worker.is_alive():
            try:
                while True:
                    frames.get_nowait()
            except queue.Empty:
                pass
            worker.join(timeout=0.05)
        with _ACTIVE_LOCK:
            _ACTIVE.discard(entry)
