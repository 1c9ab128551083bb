"""Labeled video: the recording with each tracked marker drawn on it (for checking the tracking).

Each visible marker gets a circle, its name and a trail of its last positions; a marker that is
not visible in a frame is not drawn there. The video is streamed again (memory stays flat) and
written to a temporary file that replaces the destination only when complete.
"""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np

from humanobs.exceptions import HumanobsError, VideoError
from scalegrasp_common.io import write_with
from humanobs.markers import MarkerTrack
from humanobs.video import iter_frames, probe_video

__all__ = ["CODECS", "write_labeled_video"]

#: Output codec by file extension.
CODECS = {".avi": "MJPG", ".mp4": "mp4v"}

_PALETTE = (
    (0, 0, 255), (0, 160, 255), (0, 230, 230), (0, 200, 0), (255, 160, 0),
    (255, 0, 0), (200, 0, 200), (255, 0, 160), (128, 128, 255), (0, 128, 128),
)


def write_labeled_video(
    video_path: str | Path,
    track: MarkerTrack,
    out_path: str | Path,
    /,
    *,
    trail_frames: int = 10,
) -> None:
    """Write ``video_path`` with ``track``'s markers drawn on every frame to ``out_path``.

    Args:
        video_path: The recording the track was computed from.
        track: Its marker tracks (same frame count and frame size).
        out_path: Output video; the extension chooses the codec (``.avi`` MJPG, ``.mp4`` mp4v).
        trail_frames: Length of the trail of past positions [frames] (0 = none).

    Raises:
        VideoError: The video cannot be read, does not match the track, or the output cannot be
            written.
        HumanobsError: Bad ``out_path`` extension or ``trail_frames``.
    """
    out_path = Path(out_path)
    fourcc = CODECS.get(out_path.suffix.lower())
    if fourcc is None:
        raise HumanobsError(
            f"{out_path}: unsupported labeled-video extension {out_path.suffix!r}; "
            f"use one of {sorted(CODECS)}"
        )
    if isinstance(trail_frames, bool) or not isinstance(trail_frames, int) or trail_frames < 0:
        raise HumanobsError(f"`trail_frames` must be an integer >= 0, got {trail_frames!r}")
    info = probe_video(video_path)
    if (info.width_px, info.height_px) != (track.width_px, track.height_px):
        raise VideoError(
            f"{info.path}: frame size {info.width_px}x{info.height_px} does not match the track's "
            f"{track.width_px}x{track.height_px}"
        )
    if info.n_frames != track.n_frames:
        raise VideoError(
            f"{info.path}: {info.n_frames} frames but the track has {track.n_frames}"
        )

    def write(tmp: Path) -> None:
        writer = cv2.VideoWriter(
            str(tmp), cv2.VideoWriter_fourcc(*fourcc), info.fps, (info.width_px, info.height_px)
        )
        if not writer.isOpened():
            raise VideoError(f"{out_path}: cannot open a {fourcc} video writer")
        try:
            n = 0
            for i, frame in enumerate(iter_frames(info.path)):
                if i >= track.n_frames:
                    raise VideoError(f"{info.path}: more frames than the track ({track.n_frames})")
                writer.write(_draw(frame.copy(), track, i, trail_frames))
                n += 1
            if n != track.n_frames:
                raise VideoError(f"{info.path}: {n} frames decoded, the track has {track.n_frames}")
        finally:
            writer.release()

    write_with(out_path, write)


def _draw(img: np.ndarray, track: MarkerTrack, i: int, trail_frames: int) -> np.ndarray:
    """Draw frame ``i``'s markers (circle, name, trail) on ``img`` in place and return it."""
    scale = max(0.35, img.shape[0] / 1200.0)
    lo = max(0, i - trail_frames)
    for m, name in enumerate(track.names):
        colour = _PALETTE[m % len(_PALETTE)]
        trail = track.xy_px[lo : i + 1, m]
        trail = trail[~np.isnan(trail[:, 0])]
        if trail.shape[0] >= 2:
            pts = np.rint(trail * 4).astype(np.int32).reshape(-1, 1, 2)
            cv2.polylines(img, [pts], False, colour, 1, cv2.LINE_AA, shift=2)
        if not track.visible[i, m]:
            continue
        x, y = track.xy_px[i, m]
        centre = (int(round(x * 4)), int(round(y * 4)))
        cv2.circle(img, centre, 4 * 8, colour, 1, cv2.LINE_AA, shift=2)
        cv2.putText(img, name, (int(x) + 9, int(y) - 6), cv2.FONT_HERSHEY_SIMPLEX, scale, colour,
                    1, cv2.LINE_AA)
    return img
