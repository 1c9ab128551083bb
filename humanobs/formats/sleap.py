"""SLEAP labels/predictions (``.slp``), read with sleap-io.

Per frame, one instance is taken: of the chosen track when ``individual`` names a track; else a
user-labelled instance when the frame has one (likelihood 1.0 per labelled point), else the
predicted instance with the highest instance score (likelihood = the point scores). The frame rate
is the video's (sleap-io reads it when the video file is found), else the caller's ``fps``.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from humanobs.formats._core import (
    ImportedMarkers,
    MarkerFileError,
    mask_invalid,
    require,
    select_markers,
)


def read_slp(
    path: Path | str,
    /,
    *,
    fps: float | None = None,
    individual: str | None = None,
    min_likelihood: float = 0.6,
    aliases: dict[str, str] | None = None,
) -> ImportedMarkers:
    """Read a SLEAP ``.slp`` file (first video, first skeleton).

    Args:
        path: The ``.slp`` file.
        fps: Frame rate [Hz], used when the video's rate cannot be read (else must agree with it).
        individual: Track name to read; ``None``: the per-frame choice of the module docstring.
        min_likelihood: Points scored below this become not visible.
        aliases: ``{marker_set_name: node_name}``; ``None`` reads every skeleton node.

    Returns:
        Pixel trajectories over the labelled frames, ``source="slp"``.

    Raises:
        MarkerFileError: unreadable file, no labelled frames, unknown track or node, no rate.
    """
    path = Path(path)
    sio = require("sleap_io", path)
    if not path.is_file():
        raise MarkerFileError(f"{path}: no such SLEAP file")
    try:
        labels = sio.load_slp(str(path), open_videos=True)
    except Exception as exc:  # h5py/sleap-io raise many unrelated types on bad files
        raise MarkerFileError(f"{path}: cannot read as a SLEAP .slp file ({exc})") from exc
    if not labels.skeletons or not labels.videos:
        raise MarkerFileError(f"{path}: the file has no skeleton or no video")
    skeleton = labels.skeletons[0]
    video = labels.videos[0]
    node_names = list(skeleton.node_names)
    if individual is not None:
        tracks = [t.name for t in labels.tracks]
        if individual not in tracks:
            raise MarkerFileError(
                f"{path}: no track {individual!r}; the file has "
                f"{', '.join(repr(t) for t in tracks) or 'no tracks'}"
            )
    names, cols = select_markers(path, node_names, aliases)
    rate = _video_fps(video)
    if rate is None:
        if fps is None:
            raise MarkerFileError(
                f"{path}: the video's frame rate cannot be read ({video.filename}); give fps"
            )
        rate = float(fps)
    frames: list[int] = []
    xy_rows: list[np.ndarray] = []
    lik_rows: list[np.ndarray] = []
    lfs = sorted((lf for lf in labels.labeled_frames if lf.video is video),
                 key=lambda lf: lf.frame_idx)
    for lf in lfs:
        inst = _choose(lf.instances, individual, skeleton)
        if inst is None:
            continue
        pts = np.asarray(inst.numpy(), dtype=float)[:, :2]
        if hasattr(inst, "score"):
            scores = np.asarray(inst.numpy(scores=True), dtype=float)[:, 2]
        else:
            scores = np.where(np.all(np.isfinite(pts), axis=1), 1.0, 0.0)
        frames.append(int(lf.frame_idx))
        xy_rows.append(pts[cols])
        lik_rows.append(scores[cols])
    if not frames:
        raise MarkerFileError(f"{path}: no labelled frames" + (
            f" with track {individual!r}" if individual else ""))
    xy, lik, vis = mask_invalid(np.stack(xy_rows), np.stack(lik_rows), min_likelihood)
    frame = np.asarray(frames, dtype=np.int64)
    return ImportedMarkers(
        names=names, frame=frame, time_s=frame / rate, xy=xy, likelihood=lik, visible=vis,
        units="px", fps=rate, source="slp", path=str(path),
    )


def _video_fps(video: object) -> float | None:
    """The video's frame rate [Hz] if sleap-io can read it."""
    try:
        rate = getattr(video, "fps", None)
    except Exception:  # a missing video file raises from the backend
        return None
    if rate is None or not np.isfinite(rate) or rate <= 0:
        return None
    return float(rate)


def _choose(instances: list, individual: str | None, skeleton: object) -> object | None:
    """The instance of a frame to read (see the module docstring)."""
    candidates = [i for i in instances if i.skeleton is skeleton]
    if individual is not None:
        candidates = [i for i in candidates if i.track is not None and i.track.name == individual]
    user = [i for i in candidates if not hasattr(i, "score")]
    if user:
        return user[0]
    if not candidates:
        return None
    return max(candidates, key=lambda i: float(i.score))
