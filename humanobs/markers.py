"""Marker tracking: frame-0 identification, then frame-to-frame assignment with motion prediction.

Identity comes only from the frame-0 positions (``markers_init``, or :func:`auto_init`) and from
tracking; all markers may share one colour. At frame 0 each marker is found near its initial
position (colour-agnostic multi-scale search, :func:`humanobs.blobs.round_blobs`) and its colour,
radius and integrated coverage are learned. In every later frame:

1. each marker's position is predicted with a constant-velocity model (held after
   ``max_extrapolate_frames`` unseen frames); its search window grows with the number of frames
   it was not seen;
2. all windows are processed together in one mosaic: the coverage map ``1 - D / B`` (``D`` colour
   distance to the marker's learned colour, ``B`` its local background level;
   :mod:`humanobs.detect`) is thresholded at ``threshold_frac`` (the dot's geometric edge,
   independent of the local contrast, of blur and of brightness flicker); components are gated by
   area, roundness and integrated coverage; sub-pixel centroids are coverage-weighted over a disk.
   A component too large for one dot (two dots touching, or a dot merged with a background close
   to its colour) is searched for dot cores instead;
3. blobs seen by several windows are merged and assigned to markers globally
   (``scipy.optimize.linear_sum_assignment``; cost = squared distance to the prediction plus an
   appearance term, unassigned = the squared search radius): first the markers seen in the
   previous frame, then the markers being re-acquired, which may not take a blob next to a
   tracked marker. So two markers never share a blob and close markers do not swap.

A marker without an assigned blob is reported not visible with NaN coordinates: positions are never
invented. The per-frame machinery is in :mod:`humanobs.tracker`; reading ``markers_init`` and
automatic identification are in :mod:`humanobs.markers_init` and re-exported here.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass

import numpy as np
import pandas as pd

from humanobs.exceptions import TrackingError
from humanobs.markers_init import auto_init, read_markers_init

__all__ = [
    "MarkerTrack",
    "TrackerOptions",
    "auto_init",
    "read_markers_init",
    "track_markers",
]


@dataclass(frozen=True)
class TrackerOptions:
    """Tuning of :func:`track_markers` (defaults suit 3-7 px dots in 640x480 video at 30 Hz).

    Attributes:
        search_radius_px: Largest distance [px] between a marker's predicted and detected position
            while it is tracked.
        search_growth_px: Growth of the search radius [px] per frame the marker was not seen.
        max_search_radius_px: Cap of the search radius [px] while re-acquiring a lost marker.
        init_radius_px: How far [px] from its ``markers_init`` position a marker is looked for at
            frame 0.
        min_radius_px, max_radius_px: Range of marker radii [px] accepted at frame 0.
        threshold_frac: Detection threshold on the marker's coverage map (0-1; 0.5 = the dot's
            edge), relative to the local background level of the map.
        noise_k: A marker must contrast with its local background by at least this many noise
            standard deviations (measured in frame 0) to be detected.
        min_mass_ratio, max_mass_ratio: Accepted range of a blob's integrated coverage (~ its
            area) relative to the marker's learned one.
        min_fill: Minimum fill ratio of a blob's bounding box (a disk has ~0.78).
        max_aspect: Maximum aspect ratio of a blob's bounding box.
        appearance_weight_px: Weight [px] of ``|log(mass ratio)|`` in the assignment cost
            (equivalent distance for a factor e in integrated coverage).
        adapt_rate: Rate (0-1) at which the learned integrated coverage follows the measurements.
        max_extrapolate_frames: Unseen frames over which the velocity is extrapolated before the
            prediction is held. A marker lost right after a jerk (its last frame-to-frame step
            differs from the one before by more than half of ``search_radius_px``) is held from
            the first unseen frame: a velocity from one jittery frame, extrapolated further,
            carried lost finger markers onto their neighbours' dots (issue 2). Markers lost in
            the same frame are held likewise: losing several at once points to a common motion
            change (a finger reversing) that their last velocities cannot show; extrapolated,
            they carried index_tip onto index_dip's dot.
        exclusion_px: A marker being re-acquired may not take a blob closer than this [px] to a
            tracked marker's position; default ``2 * (largest learned marker radius) + 2``.
    """

    search_radius_px: float = 12.0
    search_growth_px: float = 8.0
    max_search_radius_px: float = 80.0
    init_radius_px: float = 6.0
    min_radius_px: float = 2.0
    max_radius_px: float = 9.0
    threshold_frac: float = 0.5
    noise_k: float = 5.0
    min_mass_ratio: float = 0.3
    max_mass_ratio: float = 1.8
    min_fill: float = 0.5
    max_aspect: float = 1.5
    appearance_weight_px: float = 5.0
    adapt_rate: float = 0.1
    max_extrapolate_frames: int = 3
    exclusion_px: float | None = None

    def __post_init__(self) -> None:
        positive = (
            "search_radius_px", "max_search_radius_px", "init_radius_px", "min_radius_px",
            "max_radius_px", "noise_k", "max_mass_ratio", "max_aspect",
        )
        for name in positive:
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
                raise TrackingError(
                    f"TrackerOptions.{name} must be a finite number > 0, got {value!r}"
                )
        for name in ("search_growth_px", "appearance_weight_px"):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value >= 0):
                raise TrackingError(f"TrackerOptions.{name} must be >= 0, got {value!r}")
        for name in ("threshold_frac", "min_fill", "adapt_rate"):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and 0 <= value < 1):
                raise TrackingError(f"TrackerOptions.{name} must be in [0, 1), got {value!r}")
        if not self.min_radius_px < self.max_radius_px:
            raise TrackingError(
                f"TrackerOptions: min_radius_px ({self.min_radius_px}) must be < max_radius_px "
                f"({self.max_radius_px})"
            )
        if not 0 < self.min_mass_ratio < 1 < self.max_mass_ratio:
            raise TrackingError(
                "TrackerOptions: need 0 < min_mass_ratio < 1 < max_mass_ratio, got "
                f"{self.min_mass_ratio}, {self.max_mass_ratio}"
            )
        if self.max_search_radius_px < self.search_radius_px:
            raise TrackingError(
                f"TrackerOptions: max_search_radius_px ({self.max_search_radius_px}) must be >= "
                f"search_radius_px ({self.search_radius_px})"
            )
        if isinstance(self.max_extrapolate_frames, bool) or not (
            isinstance(self.max_extrapolate_frames, int) and self.max_extrapolate_frames >= 0
        ):
            raise TrackingError(
                "TrackerOptions.max_extrapolate_frames must be an integer >= 0, got "
                f"{self.max_extrapolate_frames!r}"
            )
        if self.exclusion_px is not None and not self.exclusion_px >= 0:
            raise TrackingError(
                f"TrackerOptions.exclusion_px must be >= 0, got {self.exclusion_px!r}"
            )

@dataclass(frozen=True, eq=False)
class MarkerTrack:
    """Marker trajectories of one video.

    Attributes:
        names: Marker names, ``M`` of them (the order of the columns of ``xy_px``).
        xy_px: ``(T, M, 2)`` image positions [px] (x right, y down); NaN where not visible.
        visible: ``(T, M)`` bool, True where the marker was detected.
        fps: Frame rate [Hz].
        width_px, height_px: Frame size [px].
    """

    names: tuple[str, ...]
    xy_px: np.ndarray
    visible: np.ndarray
    fps: float
    width_px: int
    height_px: int

    def __post_init__(self) -> None:
        names = tuple(self.names)
        object.__setattr__(self, "names", names)
        if len(set(names)) != len(names):
            raise TrackingError(f"MarkerTrack: repeated marker name in {list(names)}")
        xy = np.asarray(self.xy_px, dtype=np.float64)
        vis = np.asarray(self.visible, dtype=bool)
        if xy.ndim != 3 or xy.shape[1:] != (len(names), 2):
            raise TrackingError(
                f"MarkerTrack: xy_px must have shape (T, {len(names)}, 2), got {xy.shape}"
            )
        if vis.shape != xy.shape[:2]:
            raise TrackingError(
                f"MarkerTrack: visible must have shape {xy.shape[:2]}, got {vis.shape}"
            )
        if np.isnan(xy[vis]).any():
            raise TrackingError("MarkerTrack: a visible marker has a NaN position")
        if not np.isnan(xy[~vis]).all():
            raise TrackingError("MarkerTrack: a marker that is not visible must have NaN position")
        if not (math.isfinite(self.fps) and self.fps > 0):
            raise TrackingError(f"MarkerTrack: fps must be finite and > 0, got {self.fps!r}")
        if self.width_px < 1 or self.height_px < 1:
            raise TrackingError(
                f"MarkerTrack: frame size must be positive, got {self.width_px}x{self.height_px}"
            )
        xy.setflags(write=False)
        vis.setflags(write=False)
        object.__setattr__(self, "xy_px", xy)
        object.__setattr__(self, "visible", vis)

    @property
    def n_frames(self) -> int:
        """Number of frames ``T``."""
        return int(self.xy_px.shape[0])

    def to_frame(self) -> pd.DataFrame:
        """The long ``markers.csv`` layout: a row per (frame, marker), by frame then marker order.

        Returns:
            Columns ``frame, time_s, marker, x_px, y_px, visible`` (visible as int 0/1; NaN
            coordinates where not visible); ``time_s = frame / fps``.
        """
        t, m = self.visible.shape
        frame = np.repeat(np.arange(t), m)
        return pd.DataFrame(
            {
                "frame": frame,
                "time_s": frame / self.fps,
                "marker": np.tile(np.array(self.names, dtype=object), t),
                "x_px": self.xy_px[:, :, 0].ravel(),
                "y_px": self.xy_px[:, :, 1].ravel(),
                "visible": self.visible.ravel().astype(int),
            }
        )




def track_markers(
    frames: Iterable[np.ndarray],
    init: Mapping[str, tuple[float, float]],
    /,
    *,
    fps: float,
    width_px: int,
    height_px: int,
    options: TrackerOptions = TrackerOptions(),
    on_frame: Callable[[int], None] | None = None,
) -> MarkerTrack:
    """Track markers through a stream of frames.

    ``frames`` is consumed once, frame by frame (pass :func:`humanobs.video.iter_frames` to stream
    a video); memory grows only by the ``(T, M, 2)`` result.

    Args:
        frames: Iterable of ``(height_px, width_px, 3)`` uint8 BGR frames.
        init: Approximate frame-0 position ``(x_px, y_px)`` of every marker (within about
            ``options.init_radius_px``); its key order is the marker order of the result.
        fps: Frame rate [Hz] (stored in the result).
        width_px, height_px: Frame size [px]; every frame must have it.
        options: Tracker tuning.
        on_frame: Called with the frame index after each frame is processed (progress).

    Returns:
        The tracks, NaN and ``visible=False`` wherever a marker was not detected.

    Raises:
        TrackingError: An init position is outside the image or no marker is found near it at
            frame 0 (the message names the marker and the position), two markers start on the same
            blob, a frame has the wrong shape or type, or there are no frames.
    """
    from humanobs.tracker import Tracker  # the per-frame machinery

    if not (isinstance(fps, (int, float)) and math.isfinite(fps) and fps > 0):
        raise TrackingError(f"`fps` must be a finite number > 0, got {fps!r}")
    for name, value in (("width_px", width_px), ("height_px", height_px)):
        if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 1:
            raise TrackingError(f"`{name}` must be a positive integer, got {value!r}")
    if not init:
        raise TrackingError("`init` is empty: need the frame-0 position of at least one marker")
    names = tuple(init)
    tracker: Tracker | None = None
    rows: list[np.ndarray] = []
    for i, frame in enumerate(frames):
        if not (
            isinstance(frame, np.ndarray)
            and frame.dtype == np.uint8
            and frame.shape == (height_px, width_px, 3)
        ):
            got = (frame.shape, frame.dtype) if isinstance(frame, np.ndarray) else type(frame)
            raise TrackingError(
                f"frame {i}: expected a ({height_px}, {width_px}, 3) uint8 BGR array, got {got}"
            )
        if tracker is None:
            tracker = Tracker(frame, init, options)
            rows.append(tracker.positions())
        else:
            rows.append(tracker.step(frame))
        if on_frame is not None:
            on_frame(i)
    if tracker is None:
        raise TrackingError("no frames to track")
    xy = np.stack(rows)
    return MarkerTrack(
        names=names,
        xy_px=xy,
        visible=~np.isnan(xy[:, :, 0]),
        fps=float(fps),
        width_px=int(width_px),
        height_px=int(height_px),
    )
