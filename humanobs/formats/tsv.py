"""Qualisys Track Manager (QTM) 3-D TSV exports.

Layout (QTM manual, "Export to TSV format"): a header block of tab-separated ``KEY value...``
lines (``NO_OF_FRAMES``, ``NO_OF_CAMERAS``, ``NO_OF_MARKERS``, ``FREQUENCY``, ``NO_OF_ANALOG``,
``ANALOG_FREQUENCY``, ``DESCRIPTION``, ``TIME_STAMP``, ``DATA_INCLUDED``, ``MARKER_NAMES name...``,
optionally ``TRAJECTORY_TYPES``), then, when exported with the "Include TSV header" option, a
column-name row ``Frame Time name X name Y name Z ...``, then one row per frame: ``Frame`` and
``Time`` columns when that row is present (else frames are numbered from 1 and time is
``(frame - 1) / FREQUENCY``), and X Y Z [mm] per marker. Missing samples are
empty cells or ``0 0 0`` (QTM's gap value); both become NaN.
"""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np

from humanobs.formats._core import MarkerFileError


def read_tsv_points(
    path: Path | str, /
) -> tuple[list[str], np.ndarray, np.ndarray, np.ndarray, float]:
    """Raw points of a QTM TSV export.

    Args:
        path: The ``.tsv`` file.

    Returns:
        ``(names, frame (T,), time_s (T,), xyz_mm (T, M, 3), fps)``; NaN where missing.

    Raises:
        MarkerFileError: unreadable file, header key missing or bad (named), bad value (line and
            column named), or row count different from ``NO_OF_FRAMES`` (truncated file).
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8-sig")
    except (OSError, UnicodeDecodeError) as exc:
        raise MarkerFileError(f"{path}: cannot read Qualisys TSV file ({exc})") from exc
    rows = list(csv.reader(text.splitlines(), delimiter="\t"))
    header: dict[str, list[str]] = {}
    i = 0
    while i < len(rows) and rows[i] and rows[i][0].strip().isupper() \
            and rows[i][0].strip() not in ("FRAME",):
        header[rows[i][0].strip()] = [c.strip() for c in rows[i][1:]]
        i += 1
    for key in ("NO_OF_FRAMES", "NO_OF_MARKERS", "FREQUENCY", "MARKER_NAMES"):
        if key not in header:
            raise MarkerFileError(
                f"{path}: the header has no {key} line (a Qualisys TSV 3-D export needs "
                "NO_OF_FRAMES, NO_OF_MARKERS, FREQUENCY and MARKER_NAMES)"
            )
    try:
        n_frames = int(header["NO_OF_FRAMES"][0])
        n_markers = int(header["NO_OF_MARKERS"][0])
        fps = float(header["FREQUENCY"][0])
    except (ValueError, IndexError):
        raise MarkerFileError(
            f"{path}: NO_OF_FRAMES, NO_OF_MARKERS and FREQUENCY must be numbers"
        ) from None
    if not fps > 0:
        raise MarkerFileError(f"{path}: FREQUENCY is {fps}; it must be positive [Hz]")
    names = [n for n in header["MARKER_NAMES"] if n]
    if len(names) != n_markers:
        raise MarkerFileError(
            f"{path}: MARKER_NAMES lists {len(names)} names, NO_OF_MARKERS is {n_markers}"
        )
    has_time = False
    if i < len(rows) and rows[i] and rows[i][0].strip() == "Frame":
        has_time = True
        i += 1
    lead = 2 if has_time else 0
    width = lead + 3 * n_markers
    data = [(i + k + 1, r) for k, r in enumerate(rows[i:]) if any(c.strip() for c in r)]
    if len(data) != n_frames:
        raise MarkerFileError(
            f"{path}: NO_OF_FRAMES is {n_frames} but the file has {len(data)} data rows "
            "(truncated?)"
        )
    frame = np.arange(1, n_frames + 1, dtype=np.int64)  # QTM numbers frames from 1
    time_s = (frame - 1) / fps
    xyz = np.full((n_frames, 3 * n_markers), np.nan)
    for t, (line, row) in enumerate(data):
        if len(row) < width:
            raise MarkerFileError(
                f"{path}: line {line} has {len(row)} fields, expected {width} (truncated?)"
            )
        cells = [c.strip() for c in row[:width]]
        try:
            if has_time:
                frame[t] = int(cells[0])
                time_s[t] = float(cells[1])
            for j, cell in enumerate(cells[lead:]):
                if cell:
                    xyz[t, j] = float(cell)
        except ValueError:
            raise MarkerFileError(
                f"{path}: line {line}: a value is not a number ({cells})"[:300]
            ) from None
    xyz = xyz.reshape(n_frames, n_markers, 3)
    missing = ~np.all(np.isfinite(xyz), axis=2) | np.all(xyz == 0.0, axis=2)
    xyz[missing] = np.nan
    return names, frame, time_s, xyz, fps
