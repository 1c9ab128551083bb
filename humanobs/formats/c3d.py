"""C3D motion-capture files (Vicon, Qualisys, OptiTrack, ...), read with ezc3d.

Points are converted to mm from ``POINT:UNITS`` (``mm``, ``cm``, ``m``; mm when absent). A
sample is missing when its residual is negative (the C3D convention), when it is NaN (ezc3d's
reading of such samples) or when all three coordinates are exactly 0 (what some systems write
for a gap). The rate is
``POINT:RATE``; frame numbers start at the header's first frame (0-based as ezc3d reports it).
Points that a modelling step stored beside the markers (labels listed in ``POINT:ANGLES``,
``FORCES``, ``MOMENTS``, ``POWERS``, ``SCALARS`` or ``REACTIONS``: Vicon's convention, and how
``scalegrasp export --format c3d`` stores the joint angles) are not markers and are left out.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from humanobs.formats._core import MarkerFileError, require

_TO_MM = {"mm": 1.0, "cm": 10.0, "m": 1000.0}
_MODEL_OUTPUTS = ("ANGLES", "FORCES", "MOMENTS", "POWERS", "SCALARS", "REACTIONS")


def read_c3d_points(path: Path | str, /) -> tuple[list[str], np.ndarray, np.ndarray, float]:
    """Raw points of a C3D file.

    Args:
        path: The ``.c3d`` file.

    Returns:
        ``(labels, frame (T,), xyz_mm (T, M, 3), fps)``; NaN where a sample is missing.

    Raises:
        MarkerFileError: unreadable file, no points, unknown units or bad rate.
    """
    path = Path(path)
    ezc3d = require("ezc3d", path)
    if not path.is_file():
        raise MarkerFileError(f"{path}: no such C3D file")
    try:
        c3d = ezc3d.c3d(str(path))
    except Exception as exc:  # ezc3d raises RuntimeError/IndexError/... on bad files
        raise MarkerFileError(f"{path}: cannot read as C3D ({exc})") from exc
    point = c3d["parameters"]["POINT"]
    labels = [str(v).strip() for v in point["LABELS"]["value"]]
    data = np.asarray(c3d["data"]["points"], dtype=float)
    if data.ndim != 3 or data.shape[1] == 0 or data.shape[2] == 0:
        raise MarkerFileError(f"{path}: the C3D file holds no 3-D points")
    labels = labels[: data.shape[1]]
    unit_values = list(point["UNITS"]["value"]) if "UNITS" in point else []
    units = str(unit_values[0]).strip().lower() if unit_values else "mm"  # absent: mm
    if units not in _TO_MM:
        raise MarkerFileError(
            f"{path}: POINT:UNITS is {units!r}; valid: {', '.join(sorted(_TO_MM))}"
        )
    fps = float(np.asarray(point["RATE"]["value"]).ravel()[0])
    if not np.isfinite(fps) or fps <= 0:
        raise MarkerFileError(f"{path}: POINT:RATE is {fps}; it must be a positive rate in Hz")
    xyz = np.transpose(data[:3], (2, 1, 0)) * _TO_MM[units]
    residual = np.asarray(c3d["data"]["meta_points"]["residuals"], dtype=float)[0].T
    missing = (
        (residual < 0)
        | ~np.all(np.isfinite(xyz), axis=2)
        | np.all(xyz == 0.0, axis=2)
    )
    xyz[missing] = np.nan
    outputs = {str(v).strip() for group in _MODEL_OUTPUTS if group in point
               for v in point[group]["value"]}
    keep = [i for i, label in enumerate(labels) if label not in outputs]
    first = int(c3d["header"]["points"]["first_frame"])
    frame = first + np.arange(xyz.shape[0], dtype=np.int64)
    return [labels[i] for i in keep], frame, xyz[:, keep], fps
