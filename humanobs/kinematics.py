"""Marker tracks -> finger joint angles and object pose in the table frame (dissertation Sec. 3.2).

Pipeline of :func:`compute_kinematics`, per marker:

1. pixels -> table millimetres (:func:`px_to_table_mm`; x right, y up, origin at the centre of the
   bottom-left pixel); hidden markers are NaN;
2. short gaps (at most ``max_gap_frames`` consecutive hidden frames with visible frames on both
   sides) are filled by shape-preserving cubic (PCHIP) interpolation in mm and flagged; longer gaps,
   and gaps at the start or end of the recording, stay NaN;
3. zero-phase low-pass filtering (Butterworth, ``scipy.signal.butter`` + ``sosfiltfilt``, odd
   extension at the ends, so straight-line motion passes unchanged) of x and y, separately on every
   contiguous finite segment. A segment not longer than the filter's pad length
   (``3 * (2 * n_sections + 1)`` frames, 9 for the default order 2) is left unfiltered;
4. angles (:func:`joint_angles`) from the filtered positions.

Angle conventions (DESIGN.md "Angles", binding). With ``ang(u, v)`` the signed angle from vector
``u`` to vector ``v``, CCW positive, in (-180, 180]:

* joint angle at chain marker ``m_j`` = ``sign * ang(m_j - m_{j-1}, m_{j+1} - m_j)``: 0 for a
  straight finger, positive for flexion (index on the left of the object bends CCW, sign +1; thumb
  on the right bends CW, sign -1);
* tip angle = ``sign * atan2`` of the chain's last segment (theta_ia CCW positive from +x, theta_ta
  CW positive from +x);
* theta_B_deg = ``atan2`` of object_center -> object_rim, CCW positive; pB = object_center.

Every angle is in degrees and unwrapped in time; the unwrapping continues across NaN gaps (the first
finite value lies in (-180, 180]).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Protocol

import numpy as np
import pandas as pd
from scipy.interpolate import PchipInterpolator
from scipy.signal import butter, sosfiltfilt

from humanobs.exceptions import HumanobsError
from humanobs.markerset import MarkerSet

CONTRACT_COLUMNS: tuple[str, ...] = (
    "frame", "time_s", "theta_i1", "theta_i2", "theta_i3", "theta_t1", "theta_t2", "theta_ia",
    "theta_ta", "pB_x_mm", "pB_y_mm", "theta_B_deg",
)
"""Leading columns of ``kinematics.csv`` for the default marker set (DESIGN.md "Outputs")."""


@dataclass(frozen=True)
class TableTrack:
    """Marker trajectories already in table millimetres (3-D marker files projected onto the
    grasp plane): :func:`compute_kinematics` uses them as they are, without ``mm_per_px``.

    Attributes:
        names: Marker names, M of them.
        xy_mm: ``(T, M, 2)`` table-frame positions [mm] (x along the table, y up); NaN where not
            visible.
        visible: ``(T, M)`` bool.
        fps: Sample rate [Hz].
    """

    names: tuple[str, ...]
    xy_mm: np.ndarray
    visible: np.ndarray
    fps: float


class TrackLike(Protocol):
    """What :func:`compute_kinematics` needs from a :class:`humanobs.markers.MarkerTrack`."""

    names: tuple[str, ...]
    xy_px: np.ndarray
    visible: np.ndarray
    fps: float
    width_px: int
    height_px: int


@dataclass(frozen=True)
class KinematicsOptions:
    """Options of :func:`compute_kinematics`.

    Attributes:
        cutoff_hz: Low-pass cut-off [Hz]; ``None`` or 0 disables filtering. Must be below the
            Nyquist frequency of the recording (checked in :func:`compute_kinematics`).
        filter_order: Butterworth order (1-8); ``sosfiltfilt`` doubles the effective order.
        max_gap_frames: Longest run of hidden frames that is interpolated [frames]; 0 disables it.
    """

    cutoff_hz: float | None = 6.0
    filter_order: int = 2
    max_gap_frames: int = 5

    def __post_init__(self) -> None:
        c = self.cutoff_hz
        if c is not None and (
            isinstance(c, bool) or not isinstance(c, int | float) or not math.isfinite(c) or c < 0
        ):
            raise HumanobsError(f"`cutoff_hz` must be None, 0 or a positive number [Hz], got {c!r}")
        o = self.filter_order
        if isinstance(o, bool) or not isinstance(o, int) or not 1 <= o <= 8:
            raise HumanobsError(f"`filter_order` must be an integer in [1, 8], got {o!r}")
        g = self.max_gap_frames
        if isinstance(g, bool) or not isinstance(g, int) or g < 0:
            raise HumanobsError(f"`max_gap_frames` must be an integer >= 0, got {g!r}")

    @property
    def filtering(self) -> bool:
        """True when a low-pass filter is applied."""
        return bool(self.cutoff_hz)


def px_to_table_mm(xy_px: np.ndarray, /, *, mm_per_px: float, height_px: int) -> np.ndarray:
    """Image pixels -> table-frame millimetres.

    Args:
        xy_px: (..., 2) image coordinates [px] (x right, y down); NaN stays NaN.
        mm_per_px: Scale [mm/px], > 0.
        height_px: Image height [px], > 0.

    Returns:
        (..., 2) array [mm]: ``x_mm = x_px * mm_per_px``,
        ``y_mm = (height_px - 1 - y_px) * mm_per_px``.

    Raises:
        HumanobsError: Bad shape, scale or height.
    """
    xy = np.asarray(xy_px, dtype=float)
    if xy.ndim < 1 or xy.shape[-1] != 2:
        raise HumanobsError(f"`xy_px` must have shape (..., 2), got {xy.shape}")
    if not (math.isfinite(mm_per_px) and mm_per_px > 0):
        raise HumanobsError(f"`mm_per_px` must be a positive number, got {mm_per_px!r}")
    if isinstance(height_px, bool) or int(height_px) != height_px or height_px <= 0:
        raise HumanobsError(f"`height_px` must be a positive integer, got {height_px!r}")
    out = np.empty_like(xy)
    out[..., 0] = xy[..., 0] * mm_per_px
    out[..., 1] = (height_px - 1 - xy[..., 1]) * mm_per_px
    return out


def unwrap_deg(angle_deg: np.ndarray, /) -> np.ndarray:
    """Unwrap a (T,) angle series [deg] in time, continuing across NaN gaps."""
    a = np.asarray(angle_deg, dtype=float)
    out = a.copy()
    ok = np.isfinite(a)
    if ok.any():
        out[ok] = np.rad2deg(np.unwrap(np.deg2rad(a[ok])))
    return out


def _angle_of(v: np.ndarray) -> np.ndarray:
    """Angle of (T, 2) vectors from +x, CCW positive, in (-180, 180] [deg]; NaN for NaN input."""
    return np.rad2deg(np.arctan2(v[:, 1], v[:, 0]))


def _signed_angle(u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Signed angle from u to v, CCW positive, for (T, 2) vectors [deg]."""
    cross = u[:, 0] * v[:, 1] - u[:, 1] * v[:, 0]
    dot = u[:, 0] * v[:, 0] + u[:, 1] * v[:, 1]
    return np.rad2deg(np.arctan2(cross, dot))


def joint_angles(
    xy_mm: np.ndarray, marker_set: MarkerSet, /, *, names: tuple[str, ...] | None = None
) -> dict[str, np.ndarray]:
    """Joint, tip and object angles of every frame.

    Args:
        xy_mm: (T, M, 2) marker positions in the table frame [mm]; NaN where unknown.
        marker_set: Gives the chains, their signs and the object markers.
        names: Marker names of axis 1 (default ``marker_set.names``); must contain every marker of
            the set.

    Returns:
        ``{column: (T,) [deg]}`` for every name in ``marker_set.angle_columns`` (in that order) and
        ``theta_B_deg``; unwrapped in time, NaN where a needed marker is unknown.

    Raises:
        HumanobsError: Bad shape or a marker of the set missing from ``names``.
    """
    xy = np.asarray(xy_mm, dtype=float)
    names = tuple(marker_set.names if names is None else names)
    if xy.ndim != 3 or xy.shape[2] != 2 or xy.shape[1] != len(names):
        raise HumanobsError(
            f"`xy_mm` must have shape (T, {len(names)}, 2) for markers {list(names)}, "
            f"got {xy.shape}"
        )
    index = {n: i for i, n in enumerate(names)}
    missing = [m for m in marker_set.names if m not in index]
    if missing:
        raise HumanobsError(f"markers {missing} of the marker set are not in {list(names)}")

    def pos(m: str) -> np.ndarray:
        return xy[:, index[m], :]

    raw: dict[str, np.ndarray] = {}
    for chain in marker_set.chains:
        pts = [pos(m) for m in chain.markers]
        for j, col in enumerate(chain.joint_angles, start=1):
            raw[col] = chain.sign * _signed_angle(pts[j] - pts[j - 1], pts[j + 1] - pts[j])
        raw[chain.tip_angle] = chain.sign * _angle_of(pts[-1] - pts[-2])
    out = {col: unwrap_deg(raw[col]) for col in marker_set.angle_columns}
    if marker_set.object_center is None or marker_set.object_rim is None:  # hand-only set
        out["theta_B_deg"] = np.full(xy.shape[0], np.nan)
        return out
    rim = pos(marker_set.object_rim) - pos(marker_set.object_center)
    out["theta_B_deg"] = unwrap_deg(_angle_of(rim))
    return out


def _runs(mask: np.ndarray) -> list[tuple[int, int]]:
    """[start, stop) index pairs of the runs of True in a (T,) bool array."""
    m = np.concatenate([[False], np.asarray(mask, dtype=bool), [False]])
    d = np.diff(m.astype(np.int8))
    return list(zip(np.flatnonzero(d == 1), np.flatnonzero(d == -1), strict=True))


def fill_short_gaps(series: np.ndarray, /, *, max_gap_frames: int) -> tuple[np.ndarray, np.ndarray]:
    """Interpolate short interior gaps of a (T, D) series (PCHIP per column over the finite frames).

    A frame is finite when all D values are finite. A gap is interpolated when it is at most
    ``max_gap_frames`` long and has finite frames on both sides.

    Args:
        series: (T, D) values, NaN where unknown.
        max_gap_frames: Longest gap filled [frames].

    Returns:
        (filled (T, D), interpolated (T,) bool).
    """
    x = np.array(series, dtype=float)
    ok = np.all(np.isfinite(x), axis=1)
    filled = np.zeros(len(x), dtype=bool)
    if max_gap_frames <= 0 or ok.sum() < 2:
        return x, filled
    t = np.flatnonzero(ok)
    gaps = [(a, b) for a, b in _runs(~ok) if a > 0 and b < len(x) and b - a <= max_gap_frames]
    if not gaps:
        return x, filled
    idx = np.concatenate([np.arange(a, b) for a, b in gaps])
    x[np.ix_(idx, range(x.shape[1]))] = PchipInterpolator(t, x[t], axis=0)(idx)
    filled[idx] = True
    return x, filled


def lowpass_segments(
    series: np.ndarray, /, *, fps: float, cutoff_hz: float, order: int = 2
) -> np.ndarray:
    """Zero-phase Butterworth low-pass of a (T,) or (T, D) series, per contiguous finite segment.

    Segments whose length does not exceed the pad length of ``sosfiltfilt`` are returned unfiltered;
    NaN frames stay NaN.

    Args:
        series: (T,) or (T, D) values.
        fps: Sampling rate [Hz].
        cutoff_hz: Cut-off frequency [Hz], 0 < cutoff_hz < fps / 2.
        order: Butterworth order.

    Raises:
        HumanobsError: Cut-off not below the Nyquist frequency.
    """
    if not (0 < cutoff_hz < fps / 2):
        raise HumanobsError(
            f"`cutoff_hz` must be in (0, fps/2 = {fps / 2:g}) Hz for this recording, "
            f"got {cutoff_hz!r}"
        )
    x = np.array(series, dtype=float)
    if x.size == 0:
        return x
    flat = x.reshape(len(x), -1)
    sos = butter(order, cutoff_hz, btype="low", fs=fps, output="sos")
    padlen = 3 * (2 * len(sos) + 1)
    ok = np.all(np.isfinite(flat), axis=1)
    for a, b in _runs(ok):
        if b - a > padlen:
            flat[a:b] = sosfiltfilt(sos, flat[a:b], axis=0, padtype="odd", padlen=padlen)
    return flat.reshape(x.shape)


def _check_track(
    track: TrackLike | TableTrack, marker_set: MarkerSet
) -> tuple[np.ndarray, list[str]]:
    names = list(track.names)
    xy = np.asarray(track.xy_mm if isinstance(track, TableTrack) else track.xy_px, dtype=float)
    vis = np.asarray(track.visible, dtype=bool)
    if xy.ndim != 3 or xy.shape[1:] != (len(names), 2) or vis.shape != xy.shape[:2]:
        raise HumanobsError(
            f"marker track: positions must be (T, {len(names)}, 2) and visible "
            f"(T, {len(names)}), got {xy.shape} and {vis.shape}"
        )
    missing = [m for m in marker_set.names if m not in names]
    if missing:
        raise HumanobsError(f"marker track lacks markers {missing} of the marker set (has {names})")
    if not (math.isfinite(track.fps) and track.fps > 0):
        raise HumanobsError(f"marker track: fps must be a positive number, got {track.fps!r}")
    order = list(marker_set.names) + [n for n in names if n not in marker_set.names]
    idx = [names.index(n) for n in order]
    xy = xy[:, idx, :].copy()
    xy[~vis[:, idx]] = np.nan
    return xy, order


def compute_kinematics(
    track: TrackLike | TableTrack,
    marker_set: MarkerSet,
    /,
    *,
    mm_per_px: float | None = None,
    options: KinematicsOptions = KinematicsOptions(),  # noqa: B008 (frozen, immutable)
) -> pd.DataFrame:
    """Joint angles and object pose of every frame of a marker track.

    Args:
        track: A :class:`humanobs.markers.MarkerTrack` (or anything with ``names``, ``xy_px``
            (T, M, 2) [px], ``visible`` (T, M), ``fps`` [Hz], ``height_px``), or a
            :class:`TableTrack` already in table mm.
        marker_set: The marker set; every one of its markers must be in the track.
        mm_per_px: Image scale [mm/px]; required for pixel tracks, unused (may be None) for a
            :class:`TableTrack`.
        options: Gap filling and filtering.

    Returns:
        DataFrame with columns ``frame, time_s``, ``marker_set.angle_columns``,
        ``pB_x_mm, pB_y_mm, theta_B_deg`` (for the default set exactly :data:`CONTRACT_COLUMNS`;
        NaN for a hand-only marker set),
        then ``interpolated`` (0/1: a value in the row comes from gap interpolation),
        ``n_interpolated`` (number of interpolated markers in the row) and ``<marker>_x_mm``,
        ``<marker>_y_mm`` for every marker (marker-set markers first, then any others of the track).

    Raises:
        HumanobsError: Inconsistent track, marker missing, bad scale, cut-off above Nyquist.
    """
    xy_in, order = _check_track(track, marker_set)
    if isinstance(track, TableTrack):
        xy = xy_in
    else:
        if mm_per_px is None:
            raise HumanobsError("`mm_per_px` is required for a marker track in pixels")
        xy = px_to_table_mm(xy_in, mm_per_px=mm_per_px, height_px=track.height_px)
    n_frames = xy.shape[0]
    interp = np.zeros(xy.shape[:2], dtype=bool)
    for k in range(len(order)):
        xy[:, k, :], interp[:, k] = fill_short_gaps(
            xy[:, k, :], max_gap_frames=options.max_gap_frames
        )
    if options.filtering:
        assert options.cutoff_hz is not None
        # markers with the same finite frames have the same segments: filter them in one call
        # (the filter works column by column, so the result is the same as marker by marker)
        finite = np.all(np.isfinite(xy), axis=2)  # (T, M)
        groups: dict[bytes, list[int]] = {}
        for k in range(len(order)):
            groups.setdefault(np.packbits(finite[:, k]).tobytes(), []).append(k)
        for ks in groups.values():
            xy[:, ks, :] = lowpass_segments(
                xy[:, ks, :], fps=float(track.fps), cutoff_hz=float(options.cutoff_hz),
                order=options.filter_order,
            )
    n_set = len(marker_set.names)
    angles = joint_angles(xy[:, :n_set, :], marker_set)
    frame = np.arange(n_frames)
    cols: dict[str, np.ndarray] = {"frame": frame, "time_s": frame / float(track.fps)}
    for col in marker_set.angle_columns:
        cols[col] = angles[col]
    if marker_set.object_center is None:  # hand-only set: the object pose columns are empty
        cols["pB_x_mm"] = np.full(n_frames, np.nan)
        cols["pB_y_mm"] = np.full(n_frames, np.nan)
    else:
        centre = order.index(marker_set.object_center)
        cols["pB_x_mm"] = xy[:, centre, 0]
        cols["pB_y_mm"] = xy[:, centre, 1]
    cols["theta_B_deg"] = angles["theta_B_deg"]
    n_interp = interp.sum(axis=1)
    cols["interpolated"] = (n_interp > 0).astype(np.int64)
    cols["n_interpolated"] = n_interp.astype(np.int64)
    for k, name in enumerate(order):
        cols[f"{name}_x_mm"] = xy[:, k, 0]
        cols[f"{name}_y_mm"] = xy[:, k, 1]
    return pd.DataFrame(cols)
