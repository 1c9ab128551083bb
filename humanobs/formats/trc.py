"""OpenSim TRC marker files.

Standard TRC is tab-separated: line 1 ``PathFileType 4 (X/Y/Z) name``, line 2 the keys
(``DataRate CameraRate NumFrames NumMarkers Units ...``), line 3 their values, line 4
``Frame# Time name1 <blank> <blank> name2 ...``, line 5 ``X1 Y1 Z1 ...``, then (after an optional
blank line) one row per frame. Empty cells are missing samples; all-zero samples too. Units
(``mm``, ``cm``, ``m``) are converted to mm. The rows present are read; a ``NumFrames`` that
disagrees gives a warning; a row with only some of a marker's X/Y/Z is an error (truncation).

Some tools write the same layout comma-separated (e.g. pyomeca's test file); OpenSim rejects
that. This reader reads it knowingly, with a :class:`UserWarning` naming the file.
"""

from __future__ import annotations

import csv
import warnings
from pathlib import Path

import numpy as np

from humanobs.formats._core import MarkerFileError

_TO_MM = {"mm": 1.0, "cm": 10.0, "m": 1000.0}


def read_trc_points(
    path: Path | str, /
) -> tuple[list[str], np.ndarray, np.ndarray, np.ndarray, float]:
    """Raw points of a TRC file.

    Args:
        path: The ``.trc`` file.

    Returns:
        ``(names, frame (T,), time_s (T,), xyz_mm (T, M, 3), fps)``; NaN where missing.

    Raises:
        MarkerFileError: unreadable file, bad header (the line and field named), bad value
            (row and column named), or rows with too few fields.
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8-sig")
    except (OSError, UnicodeDecodeError) as exc:
        raise MarkerFileError(f"{path}: cannot read TRC file ({exc})") from exc
    lines = text.splitlines()
    if not lines or not lines[0].startswith("PathFileType"):
        raise MarkerFileError(f"{path}: line 1 must start with 'PathFileType' (a TRC header)")
    delim = "\t"
    if "\t" not in lines[0]:
        if "," not in lines[0]:
            raise MarkerFileError(f"{path}: line 1 is neither tab- nor comma-separated")
        delim = ","
        warnings.warn(
            f"{path}: comma-separated TRC (non-standard; OpenSim reads only tab-separated TRC); "
            "reading it with the standard layout",
            UserWarning,
            stacklevel=3,
        )
    rows = list(csv.reader(lines, delimiter=delim))
    if len(rows) < 5:
        raise MarkerFileError(f"{path}: truncated TRC header ({len(rows)} lines, need 5)")
    keys = [k.strip() for k in rows[1]]
    vals = [v.strip() for v in rows[2]]
    meta = {k: (vals[i] if i < len(vals) else "") for i, k in enumerate(keys) if k}
    for key in ("DataRate", "NumFrames", "NumMarkers", "Units"):
        if key not in meta:
            raise MarkerFileError(f"{path}: line 2 has no {key!r} field (a TRC header needs it)")
    try:
        fps = float(meta["DataRate"])
        n_frames = int(float(meta["NumFrames"]))
        n_markers = int(float(meta["NumMarkers"]))
    except ValueError:
        raise MarkerFileError(
            f"{path}: line 3: DataRate/NumFrames/NumMarkers must be numbers, got "
            f"{meta['DataRate']!r}/{meta['NumFrames']!r}/{meta['NumMarkers']!r}"
        ) from None
    if not fps > 0:
        raise MarkerFileError(f"{path}: line 3: DataRate is {fps}; it must be positive [Hz]")
    units = meta["Units"].lower()
    if units not in _TO_MM:
        raise MarkerFileError(
            f"{path}: line 3: Units is {meta['Units']!r}; valid: {', '.join(sorted(_TO_MM))}"
        )
    name_row = rows[3]
    if len(name_row) < 2 or name_row[0].strip() != "Frame#":
        raise MarkerFileError(f"{path}: line 4 must start with 'Frame#' and 'Time'")
    names = [name_row[2 + 3 * k].strip() for k in range(n_markers) if 2 + 3 * k < len(name_row)]
    if len(names) != n_markers or not all(names):
        raise MarkerFileError(
            f"{path}: line 4 names {len([n for n in names if n])} markers, NumMarkers is "
            f"{n_markers}"
        )
    width = 2 + 3 * n_markers
    data_rows = [(i + 6, r) for i, r in enumerate(rows[5:]) if any(c.strip() for c in r)]
    frame = np.zeros(len(data_rows), dtype=np.int64)
    time_s = np.zeros(len(data_rows))
    xyz = np.full((len(data_rows), n_markers * 3), np.nan)
    for t, (line, row) in enumerate(data_rows):
        if len(row) < 2:
            raise MarkerFileError(
                f"{path}: line {line} is truncated ({len(row)} fields, need {width})"
            )
        cells = [c.strip() for c in row[:width]] + [""] * max(0, width - len(row))
        try:
            frame[t] = int(float(cells[0]))
            time_s[t] = float(cells[1])
        except ValueError:
            raise MarkerFileError(
                f"{path}: line {line}: Frame#/Time must be numbers, got {cells[:2]}"
            ) from None
        for j, cell in enumerate(cells[2:]):
            if cell:
                try:
                    xyz[t, j] = float(cell)
                except ValueError:
                    raise MarkerFileError(
                        f"{path}: line {line}, marker {names[j // 3]!r} {'XYZ'[j % 3]}: "
                        f"{cell!r} is not a number"
                    ) from None
    if len(data_rows) != n_frames:
        warnings.warn(
            f"{path}: NumFrames is {n_frames} but the file has {len(data_rows)} data rows; "
            "reading the rows present",
            UserWarning,
            stacklevel=3,
        )
    xyz = xyz.reshape(len(data_rows), n_markers, 3) * _TO_MM[units]
    partial = np.any(np.isfinite(xyz), axis=2) & ~np.all(np.isfinite(xyz), axis=2)
    if np.any(partial):
        t, m = np.argwhere(partial)[0]
        raise MarkerFileError(
            f"{path}: line {data_rows[t][0]}, marker {names[m]!r}: only some of X/Y/Z are "
            "given (a truncated or malformed row); a missing sample leaves all three empty"
        )
    missing = ~np.all(np.isfinite(xyz), axis=2) | np.all(xyz == 0.0, axis=2)
    xyz[missing] = np.nan
    return names, frame, time_s, xyz, fps
