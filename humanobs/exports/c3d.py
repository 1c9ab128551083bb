"""C3D export of one analysed trial (written by ezc3d, not by hand).

Layout of the file :func:`write_c3d` writes:

* ``POINT:LABELS`` = the marker names (markers.csv order), then the angle names; ``POINT:RATE`` =
  ``fps``; ``POINT:UNITS`` = ``mm``; one C3D frame per markers.csv frame, in order.
* Marker points: the table-frame positions of ``kinematics.csv`` (``<marker>_x_mm``,
  ``<marker>_y_mm``; x along the table, y up, docs/design.md) with ``z = 0``. The residual is
  ``-1`` (invalid; readers return NaN) wherever markers.csv has ``visible = 0`` or the position is
  unknown, else ``0`` (valid, computed: the positions are gap-filled and low-pass filtered).
* Joint angles: **an ANGLES point group** (the Vicon / Plug-in Gait convention, read by ezc3d,
  pyomeca, Kinetics Toolkit and Mokka): one extra point per ``kinematics.csv`` angle column
  (``theta_i1`` ... ``theta_B_deg``; every column except frame, time_s, interpolated,
  n_interpolated and ``*_mm``), named as the column, listed in ``POINT:ANGLES``, with
  ``POINT:ANGLE_UNITS = deg``; the angle in degrees is its X coordinate, Y = Z = 0, residual -1
  where the angle is NaN. Points rather than analogs because angles share the point rate and the
  point residual marks missing samples, which analog channels cannot.

ezc3d is an optional dependency (``pip install 'scalegrasp[formats]'``).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from humanobs.exceptions import HumanobsError
from humanobs.exports._tables import angle_columns, check_fps, marker_arrays, table_mm
from scalegrasp_common.io import write_with

INSTALL_HINT = "pip install 'scalegrasp[formats]'"


def require_ezc3d() -> Any:
    """Import and return ezc3d.

    Raises:
        HumanobsError: ezc3d is not installed (the message names the install command).
    """
    try:
        import ezc3d
    except ImportError:
        raise HumanobsError(f"C3D export needs the ezc3d package, which is not installed: "
                            f"{INSTALL_HINT}") from None
    return ezc3d


def c3d_arrays(markers_frame: pd.DataFrame, kinematics_frame: pd.DataFrame
               ) -> tuple[list[str], list[str], np.ndarray, np.ndarray]:
    """The labels, angle labels, points and residuals :func:`write_c3d` writes.

    Returns:
        ``(labels, angle_labels, points, residuals)``: labels = marker names then angle names;
        points (4, M + A, T) [mm; deg in X for angles], homogeneous row 1; residuals (1, M + A, T),
        -1 where invalid (coordinates there are 0).
    """
    arr = marker_arrays(markers_frame)
    xy_mm = table_mm(kinematics_frame, arr.names, arr.frames)
    angles = angle_columns(kinematics_frame)
    kin = kinematics_frame.set_index(kinematics_frame["frame"].astype(np.int64)).loc[arr.frames]
    n_t, n_m, n_a = arr.frames.size, len(arr.names), len(angles)
    points = np.zeros((4, n_m + n_a, n_t))
    points[3] = 1.0
    valid = np.zeros((n_m + n_a, n_t), dtype=bool)
    points[0, :n_m] = xy_mm[:, :, 0].T
    points[1, :n_m] = xy_mm[:, :, 1].T
    valid[:n_m] = (arr.visible & np.isfinite(xy_mm).all(axis=2)).T
    for k, col in enumerate(angles):
        values = kin[col].to_numpy(dtype=float)
        points[0, n_m + k] = values
        valid[n_m + k] = np.isfinite(values)
    points[:3][:, ~valid] = 0.0
    residuals = np.where(valid, 0.0, -1.0)[None, :, :]
    return [*arr.names, *angles], list(angles), points, residuals


def write_c3d(path: str | Path, markers_frame: pd.DataFrame, kinematics_frame: pd.DataFrame, *,
              fps: float) -> Path:
    """Write one trial as C3D (layout in the module docstring), atomically.

    Args:
        path: Output ``.c3d`` file.
        markers_frame: The trial's markers.csv (frame, time_s, marker, x_px, y_px, visible[,
            likelihood]); gives the marker order and visibility.
        kinematics_frame: The trial's kinematics.csv (angles, ``<marker>_x_mm``/``_y_mm``).
        fps: Point rate [frames/s], > 0.

    Returns:
        ``path``.

    Raises:
        HumanobsError: ezc3d missing, bad ``fps`` or tables lacking columns/frames.
    """
    ezc3d = require_ezc3d()
    fps = check_fps(fps)
    labels, angle_labels, points, residuals = c3d_arrays(markers_frame, kinematics_frame)
    n_points, n_frames = points.shape[1], points.shape[2]

    def writer(tmp: Path) -> None:
        c3d = ezc3d.c3d()
        c3d["parameters"]["POINT"]["RATE"]["value"] = [fps]
        c3d["parameters"]["POINT"]["LABELS"]["value"] = labels
        c3d["parameters"]["POINT"]["DESCRIPTIONS"]["value"] = [
            *("marker, table frame [mm]" for _ in labels[:len(labels) - len(angle_labels)]),
            *("angle [deg] in X" for _ in angle_labels)]
        c3d["parameters"]["POINT"]["UNITS"]["value"] = ["mm"]
        if angle_labels:
            c3d.add_parameter("POINT", "ANGLES", angle_labels)
            c3d.add_parameter("POINT", "ANGLE_UNITS", ["deg"])
        c3d["data"]["points"] = points
        c3d["data"]["meta_points"] = {
            "residuals": residuals,
            "camera_masks": np.zeros((7, n_points, n_frames), dtype=bool),
        }
        c3d.write(str(tmp))

    write_with(path, writer)
    return Path(path)
