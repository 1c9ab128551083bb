"""The container every reader returns, the error type and small shared helpers.

Array convention: axis 0 is time (T samples), axis 1 is the marker (M markers).
"""

from __future__ import annotations

import importlib
from dataclasses import dataclass
from pathlib import Path
from types import ModuleType
from typing import Literal

import numpy as np
import pandas as pd

from humanobs.exceptions import HumanobsError

INSTALL_HINT = "pip install 'scalegrasp[formats]'"


class MarkerFileError(HumanobsError):
    """A marker file from another tool is missing, malformed or lacks a requested marker."""


def require(module: str, path: Path | str) -> ModuleType:
    """Import an optional reader library or raise a :class:`MarkerFileError` saying how to get it.

    Args:
        module: Importable module name (``"ezc3d"``, ``"sleap_io"``, ``"tables"``).
        path: The file that needs it (named in the message).

    Raises:
        MarkerFileError: the library is not installed.
    """
    try:
        return importlib.import_module(module)
    except ImportError as exc:
        raise MarkerFileError(
            f"{path}: reading this format needs the optional library '{module}', which is not "
            f"installed; install it with: {INSTALL_HINT}"
        ) from exc


@dataclass(frozen=True)
class ImportedMarkers:
    """Marker trajectories read from another tool's file.

    Attributes:
        names: Marker names (the marker-set names after aliases), M of them.
        frame: ``(T,)`` int frame numbers (from the file where it has them, else 0..T-1).
        time_s: ``(T,)`` sample times [s] (the file's timestamps, else ``frame / fps``).
        xy: ``(T, M, 2)`` positions: [px] for 2-D sources (image x right, y down, as in the
            file); [mm] in the projected table frame for 3-D sources. NaN where not visible.
        likelihood: ``(T, M)`` confidence in [0, 1] (the tool's score; 1.0 for a motion-capture
            sample present, 0.0 where missing).
        visible: ``(T, M)`` bool; False exactly where ``xy`` is NaN.
        units: ``"px"`` (2-D sources) or ``"mm"`` (3-D sources).
        fps: Sample rate [Hz].
        source: Format name: ``"dlc_csv"``, ``"dlc_h5"``, ``"slp"``, ``"c3d"``, ``"trc"`` or
            ``"tsv"``.
        path: The file read.
        xyz_mm: ``(T, M, 3)`` lab-frame positions [mm] for 3-D sources (NaN where missing),
            ``None`` for 2-D sources.
    """

    names: tuple[str, ...]
    frame: np.ndarray
    time_s: np.ndarray
    xy: np.ndarray
    likelihood: np.ndarray
    visible: np.ndarray
    units: Literal["px", "mm"]
    fps: float
    source: str
    path: str = ""
    xyz_mm: np.ndarray | None = None

    def __post_init__(self) -> None:
        names = tuple(str(n) for n in self.names)
        if len(set(names)) != len(names):
            raise MarkerFileError(f"{self.path}: duplicate marker names {names}")
        xy = np.asarray(self.xy, dtype=float)
        t = xy.shape[0] if xy.ndim == 3 else -1
        if xy.ndim != 3 or xy.shape[1:] != (len(names), 2):
            raise MarkerFileError(
                f"{self.path}: xy must have shape (T, {len(names)}, 2), got {xy.shape}"
            )
        frame = np.asarray(self.frame, dtype=np.int64)
        time_s = np.asarray(self.time_s, dtype=float)
        lik = np.asarray(self.likelihood, dtype=float)
        vis = np.asarray(self.visible, dtype=bool)
        for label, arr, shape in (
            ("frame", frame, (t,)),
            ("time_s", time_s, (t,)),
            ("likelihood", lik, xy.shape[:2]),
            ("visible", vis, xy.shape[:2]),
        ):
            if arr.shape != shape:
                raise MarkerFileError(
                    f"{self.path}: {label} must have shape {shape}, got {arr.shape}"
                )
        if self.units not in ("px", "mm"):
            raise MarkerFileError(f"{self.path}: units must be 'px' or 'mm', got {self.units!r}")
        if not (np.isfinite(self.fps) and self.fps > 0):
            raise MarkerFileError(f"{self.path}: fps must be a positive number, got {self.fps}")
        if np.any(np.isnan(lik)) or np.any((lik < 0) | (lik > 1)):
            raise MarkerFileError(f"{self.path}: likelihood must be in [0, 1]")
        if np.any(np.isnan(xy[vis])) or not np.all(np.isnan(xy[~vis])):
            raise MarkerFileError(f"{self.path}: visible must be False exactly where xy is NaN")
        xyz = None
        if self.xyz_mm is not None:
            xyz = np.asarray(self.xyz_mm, dtype=float)
            if xyz.shape != (t, len(names), 3):
                raise MarkerFileError(
                    f"{self.path}: xyz_mm must have shape (T, M, 3), got {xyz.shape}"
                )
        for arr in (frame, time_s, xy, lik, vis) + ((xyz,) if xyz is not None else ()):
            arr.setflags(write=False)
        object.__setattr__(self, "names", names)
        object.__setattr__(self, "frame", frame)
        object.__setattr__(self, "time_s", time_s)
        object.__setattr__(self, "xy", xy)
        object.__setattr__(self, "likelihood", lik)
        object.__setattr__(self, "visible", vis)
        object.__setattr__(self, "fps", float(self.fps))
        object.__setattr__(self, "xyz_mm", xyz)

    def to_frame(self) -> pd.DataFrame:
        """The markers.csv layout, one row per (sample, marker).

        Returns:
            Columns ``frame, time_s, marker, x_px, y_px, visible, likelihood`` and, for 3-D
            sources, ``x_mm, y_mm`` (table frame) with ``x_px``/``y_px`` empty (NaN). Coordinates
            are NaN where not visible; ``visible`` is int 0/1.
        """
        t, m = self.visible.shape
        x = self.xy[:, :, 0].ravel()
        y = self.xy[:, :, 1].ravel()
        empty = np.full(t * m, np.nan)
        cols: dict[str, object] = {
            "frame": np.repeat(self.frame, m),
            "time_s": np.repeat(self.time_s, m),
            "marker": np.tile(np.array(self.names, dtype=object), t),
            "x_px": x if self.units == "px" else empty,
            "y_px": y if self.units == "px" else empty,
            "visible": self.visible.ravel().astype(int),
            "likelihood": self.likelihood.ravel(),
        }
        if self.units == "mm":
            cols["x_mm"] = x
            cols["y_mm"] = y
        return pd.DataFrame(cols)


def select_markers(
    path: Path | str,
    file_names: list[str],
    aliases: dict[str, str] | None,
) -> tuple[tuple[str, ...], list[int]]:
    """Resolve marker-set names to column indices of the file's markers.

    Args:
        path: The file (named in errors).
        file_names: The marker names in the file, in file order.
        aliases: ``{marker_set_name: file_name}``; ``None`` keeps every file marker under its own
            name. With aliases, exactly the aliased markers are returned, in the mapping's order.

    Returns:
        ``(names, indices)``: output names and the file index of each.

    Raises:
        MarkerFileError: an aliased file name is not in the file (the message lists the file's
            names).
    """
    if aliases is None:
        return tuple(file_names), list(range(len(file_names)))
    index = {n: i for i, n in enumerate(file_names)}
    missing = [f"{k!r} -> {v!r}" for k, v in aliases.items() if v not in index]
    if missing:
        raise MarkerFileError(
            f"{path}: marker(s) {', '.join(missing)} not in the file; it has: "
            f"{', '.join(repr(n) for n in file_names)}"
        )
    return tuple(aliases), [index[v] for v in aliases.values()]


def mask_invalid(
    xy: np.ndarray, likelihood: np.ndarray, min_likelihood: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """NaN coordinates and zero likelihood where a sample is missing or below ``min_likelihood``.

    Args:
        xy: ``(T, M, D)`` coordinates, NaN where the file has no value (its likelihood becomes 0;
            a present sample below ``min_likelihood`` keeps its score).
        likelihood: ``(T, M)`` scores in [0, 1] (NaN is treated as 0).
        min_likelihood: Samples with a lower score become not visible.

    Returns:
        ``(xy, likelihood, visible)`` copies.
    """
    xy = np.array(xy, dtype=float)
    lik = np.nan_to_num(np.asarray(likelihood, dtype=float), nan=0.0)
    lik = np.clip(lik, 0.0, 1.0)
    present = np.all(np.isfinite(xy), axis=2)
    lik = np.where(present, lik, 0.0)
    visible = present & (lik >= min_likelihood)
    xy[~visible] = np.nan
    return xy, lik, visible


def check_min_likelihood(min_likelihood: float) -> float:
    """Validate ``min_likelihood`` (in [0, 1])."""
    value = float(min_likelihood)
    if not 0.0 <= value <= 1.0:
        raise MarkerFileError(f"min_likelihood must be in [0, 1], got {min_likelihood}")
    return value
