"""OpenSim TRC export of one analysed trial (tab-separated text, read by ``TRCFileAdapter``).

Layout (PathFileType 4, the format OpenSim and Vicon write; cells separated by tabs)::

    PathFileType  4  (X/Y/Z)  <file name>
    DataRate CameraRate NumFrames NumMarkers Units OrigDataRate OrigDataStartFrame OrigNumFrames
    <fps>  <fps>  <T>  <M>  mm  <fps>  1  <T>
    Frame#  Time  <marker 1>  ""  ""  <marker 2> ...
    ""  ""  X1  Y1  Z1  X2  Y2  Z2 ...
    (blank line)
    1  <time_s>  x y z ...

Positions are the table-frame millimetres of ``kinematics.csv`` (x along the table, y up, z = 0;
docs/design.md), ``Time`` is markers.csv's ``time_s`` [s] and ``Frame#`` is markers.csv's
``frame + 1`` (TRC frames count from 1). The cells of a marker that is not visible (markers.csv
``visible = 0``) or unknown are ``NaN`` (not empty: OpenSim's TRCFileAdapter drops empty cells at
the end of a line and then rejects the row).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from humanobs.exports._tables import check_fps, fmt, marker_arrays, table_mm
from scalegrasp_common.io import write_text


def trc_text(markers_frame: pd.DataFrame, kinematics_frame: pd.DataFrame, *, fps: float,
             file_name: str) -> str:
    """The TRC file :func:`write_trc` writes, as text (layout in the module docstring)."""
    fps = check_fps(fps)
    arr = marker_arrays(markers_frame)
    xy_mm = table_mm(kinematics_frame, arr.names, arr.frames)
    ok = arr.visible & np.isfinite(xy_mm).all(axis=2)
    n_t, n_m = arr.frames.size, len(arr.names)
    rate = fmt(fps)
    lines = [
        f"PathFileType\t4\t(X/Y/Z)\t{file_name}",
        "DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\t"
        "OrigDataStartFrame\tOrigNumFrames",
        f"{rate}\t{rate}\t{n_t}\t{n_m}\tmm\t{rate}\t1\t{n_t}",
        "\t".join(["Frame#", "Time", *(f"{m}\t\t" for m in arr.names)]).rstrip("\t"),
        "\t".join(["", "", *(f"X{j}\tY{j}\tZ{j}" for j in range(1, n_m + 1))]),
        "",
    ]
    for i in range(n_t):
        cells = [str(int(arr.frames[i]) + 1), fmt(arr.time_s[i])]
        for j in range(n_m):
            if ok[i, j]:
                cells += [fmt(xy_mm[i, j, 0]), fmt(xy_mm[i, j, 1]), "0"]
            else:
                cells += ["NaN", "NaN", "NaN"]
        lines.append("\t".join(cells))
    return "\n".join(lines) + "\n"


def write_trc(path: str | Path, markers_frame: pd.DataFrame, kinematics_frame: pd.DataFrame, *,
              fps: float) -> Path:
    """Write one trial as an OpenSim TRC file, atomically.

    Args:
        path: Output ``.trc`` file.
        markers_frame: The trial's markers.csv (marker order, visibility, time_s).
        kinematics_frame: The trial's kinematics.csv (``<marker>_x_mm``/``_y_mm``).
        fps: Data rate [frames/s], > 0.

    Returns:
        ``path``.

    Raises:
        HumanobsError: Bad ``fps`` or tables lacking columns/frames.
    """
    path = Path(path)
    write_text(path, trc_text(markers_frame, kinematics_frame, fps=fps, file_name=path.name))
    return path
