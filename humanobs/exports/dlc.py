"""DeepLabCut CSV export of one analysed trial (the layout of DeepLabCut's ``analyze_videos``).

Three header rows and one row per frame (index = the frame number)::

    scorer,scalegrasp,scalegrasp,scalegrasp,...
    bodyparts,wrist,wrist,wrist,index_mcp,...
    coords,x,y,likelihood,x,...
    0,321.37,68.74,1.0,...

x, y are image pixels (x right, y down) from markers.csv; ``likelihood`` is markers.csv's
``likelihood`` column when present, else 1.0 where the marker is visible and 0.0 where not. Where a
marker is not visible its x and y cells are empty. DeepLabCut and pandas read the file with
``pd.read_csv(path, header=[0, 1, 2], index_col=0)``; ``sleap_io.load_dlc`` reads it too (it keeps
only the frames whose images it finds next to the CSV, as for DeepLabCut labelled data).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from humanobs.exceptions import HumanobsError
from humanobs.exports._tables import fmt, marker_arrays
from scalegrasp_common.io import write_text

DEFAULT_SCORER = "scalegrasp"


def dlc_text(markers_frame: pd.DataFrame, *, scorer: str = DEFAULT_SCORER) -> str:
    """The DeepLabCut CSV :func:`write_dlc` writes, as text (layout in the module docstring).

    Raises:
        HumanobsError: Bad table, an empty/comma-containing scorer, or no pixel coordinates
            (markers imported from a 3-D source have none).
    """
    if not scorer or any(c in scorer for c in ',"\n'):
        raise HumanobsError(f"`scorer` must be a non-empty name without commas, quotes or "
                            f"newlines, got {scorer!r}")
    arr = marker_arrays(markers_frame)
    if not np.isfinite(arr.xy_px[arr.visible]).any():
        raise HumanobsError("markers table has no pixel coordinates (x_px/y_px empty: markers "
                            "from a 3-D source); a DeepLabCut CSV needs pixels")
    bad = [m for m in arr.names if "," in m or '"' in m]
    if bad:
        raise HumanobsError(f"marker names {bad} contain a comma or quote")
    ok = arr.visible & np.isfinite(arr.xy_px).all(axis=2)
    n_m = len(arr.names)
    lines = [
        ",".join(["scorer", *([scorer] * (3 * n_m))]),
        ",".join(["bodyparts", *(m for m in arr.names for _ in range(3))]),
        ",".join(["coords", *(["x", "y", "likelihood"] * n_m)]),
    ]
    for i, frame in enumerate(arr.frames):
        cells = [str(int(frame))]
        for j in range(n_m):
            if ok[i, j]:
                cells += [fmt(arr.xy_px[i, j, 0]), fmt(arr.xy_px[i, j, 1])]
            else:
                cells += ["", ""]
            cells.append(fmt(arr.likelihood[i, j]))
        lines.append(",".join(cells))
    return "\n".join(lines) + "\n"


def write_dlc(path: str | Path, markers_frame: pd.DataFrame, *,
              scorer: str = DEFAULT_SCORER) -> Path:
    """Write one trial's marker tracks as a DeepLabCut CSV, atomically.

    Args:
        path: Output file (``<trial_id>_DLC.csv`` by convention).
        markers_frame: The trial's markers.csv (frame, time_s, marker, x_px, y_px, visible[,
            likelihood]).
        scorer: Value of the ``scorer`` header row.

    Returns:
        ``path``.

    Raises:
        HumanobsError: See :func:`dlc_text`.
    """
    write_text(path, dlc_text(markers_frame, scorer=scorer))
    return Path(path)
