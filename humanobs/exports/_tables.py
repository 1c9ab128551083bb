"""Shared reading of ``markers.csv`` / ``kinematics.csv`` frames for the exporters."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pandas as pd

from humanobs.exceptions import HumanobsError

MARKER_COLUMNS: tuple[str, ...] = ("frame", "time_s", "marker", "x_px", "y_px", "visible")
"""Columns every ``markers.csv`` has (``likelihood`` is optional)."""

NON_ANGLE_COLUMNS: frozenset[str] = frozenset({"frame", "time_s", "interpolated", "n_interpolated"})
"""``kinematics.csv`` columns that are neither angles nor ``*_mm`` positions."""


@dataclass(frozen=True)
class MarkerArrays:
    """``markers.csv`` in wide form (one row per frame, one column per marker).

    Attributes:
        frames: (T,) frame numbers, ascending.
        time_s: (T,) time of each frame [s].
        names: (M,) marker names in their order of first appearance in markers.csv.
        xy_px: (T, M, 2) image coordinates [px] (x right, y down); NaN where absent.
        visible: (T, M) True where the marker was visible.
        likelihood: (T, M) confidence 0-1: the ``likelihood`` column when present (NaN cells:
            1 where visible, 0 where not), else 1.0 where visible and 0.0 where not.
    """

    frames: np.ndarray
    time_s: np.ndarray
    names: tuple[str, ...]
    xy_px: np.ndarray
    visible: np.ndarray
    likelihood: np.ndarray


def check_fps(fps: float) -> float:
    """Return ``fps`` as a float, or raise HumanobsError unless it is a positive finite number."""
    if isinstance(fps, bool) or not isinstance(fps, int | float) or not math.isfinite(fps) \
            or fps <= 0:
        raise HumanobsError(f"`fps` must be a positive number [frames/s], got {fps!r}")
    return float(fps)


def marker_arrays(markers_frame: pd.DataFrame, /) -> MarkerArrays:
    """Pivot a ``markers.csv`` frame (long form) to :class:`MarkerArrays`.

    Raises:
        HumanobsError: A column is missing, the table is empty, or a (frame, marker) pair repeats.
    """
    missing = [c for c in MARKER_COLUMNS if c not in markers_frame.columns]
    if missing:
        raise HumanobsError(f"markers table lacks columns {missing} "
                            f"(needs {list(MARKER_COLUMNS)}, has {list(markers_frame.columns)})")
    if markers_frame.empty:
        raise HumanobsError("markers table has no rows")
    df = markers_frame.copy()
    df["marker"] = df["marker"].astype(str)
    if df.duplicated(["frame", "marker"]).any():
        dup = df.loc[df.duplicated(["frame", "marker"]), ["frame", "marker"]].iloc[0].tolist()
        raise HumanobsError(f"markers table repeats (frame, marker) {tuple(dup)}")
    names = tuple(pd.unique(df["marker"]))
    frames = np.sort(pd.unique(df["frame"].astype(np.int64)))
    df["frame"] = df["frame"].astype(np.int64)
    times = df.groupby("frame")["time_s"].first().reindex(frames).to_numpy(dtype=float)

    def wide(col: str) -> np.ndarray:
        table = df.pivot(index="frame", columns="marker", values=col)
        return table.reindex(index=frames, columns=list(names)).to_numpy(dtype=float)

    x, y = wide("x_px"), wide("y_px")
    vis_raw = wide("visible")
    visible = np.nan_to_num(vis_raw, nan=0.0) > 0.5
    if "likelihood" in df.columns:
        lik = wide("likelihood")
        lik = np.where(np.isfinite(lik), lik, np.where(visible, 1.0, 0.0))
    else:
        lik = np.where(visible, 1.0, 0.0)
    return MarkerArrays(frames, times, names, np.stack([x, y], axis=-1), visible, lik)


def table_mm(kinematics_frame: pd.DataFrame, names: tuple[str, ...], frames: np.ndarray,
             /) -> np.ndarray:
    """(T, M, 2) table-frame positions [mm] of ``names`` at ``frames`` from a kinematics frame.

    Raises:
        HumanobsError: A ``<marker>_x_mm``/``_y_mm`` column or a frame is missing.
    """
    need = [f"{m}_{a}_mm" for m in names for a in ("x", "y")]
    missing = [c for c in ["frame", *need] if c not in kinematics_frame.columns]
    if missing:
        raise HumanobsError(f"kinematics table lacks columns {missing}")
    kin = kinematics_frame.set_index(kinematics_frame["frame"].astype(np.int64))
    absent = np.setdiff1d(frames, kin.index.to_numpy())
    if absent.size:
        raise HumanobsError(f"kinematics table lacks frames {absent[:5].tolist()} "
                            f"({absent.size} of {frames.size}) that markers table has")
    kin = kin.loc[frames]
    out = np.empty((frames.size, len(names), 2))
    for j, m in enumerate(names):
        out[:, j, 0] = kin[f"{m}_x_mm"].to_numpy(dtype=float)
        out[:, j, 1] = kin[f"{m}_y_mm"].to_numpy(dtype=float)
    return out


def angle_columns(kinematics_frame: pd.DataFrame, /) -> tuple[str, ...]:
    """The angle columns of a kinematics frame [deg]: every column except ``frame``, ``time_s``,
    ``interpolated``, ``n_interpolated`` and those ending ``_mm``, in file order."""
    return tuple(c for c in kinematics_frame.columns
                 if c not in NON_ANGLE_COLUMNS and not str(c).endswith("_mm"))


def fmt(value: float, /) -> str:
    """A finite float as text with 12 significant digits; NaN/inf as an empty cell."""
    return format(float(value), ".12g") if math.isfinite(value) else ""
