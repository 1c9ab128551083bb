"""DeepLabCut marker files: CSV (old and v2 headers, single- and multi-animal) and HDF5.

Layout (both): column header rows ``scorer``, optionally ``individuals`` (multi-animal),
``bodyparts`` and ``coords`` (``x``, ``y`` and, for predictions, ``likelihood``); then one row per
image or frame. The row index is a frame number (analysis output), an image path (labeled data,
old header) or three cells ``labeled-data, video, imgNNN.png`` (v2 header). Frame numbers are the
index when it is an integer, else the digits of the image file name (``img005.png`` -> 5), else the
row number (also when those numbers repeat).

Human labels (no ``likelihood`` column) get likelihood 1.0 where labelled and 0.0 where empty.
The files have no frame rate: the caller gives ``fps``.
"""

from __future__ import annotations

import csv
import re
from pathlib import Path

import numpy as np

from humanobs.formats._core import (
    ImportedMarkers,
    MarkerFileError,
    mask_invalid,
    require,
    select_markers,
)

_HEADER_ROWS = ("scorer", "individuals", "bodyparts", "coords")
_DIGITS = re.compile(r"(\d+)(?!.*\d)")


def read_dlc_csv(
    path: Path | str,
    /,
    *,
    fps: float | None,
    individual: str | None = None,
    min_likelihood: float = 0.6,
    aliases: dict[str, str] | None = None,
) -> ImportedMarkers:
    """Read a DeepLabCut CSV (labels or predictions).

    Args:
        path: The ``.csv`` file.
        fps: Frame rate [Hz] of the video the file belongs to (DLC files do not store it).
        individual: Multi-animal files: the individual to read (default: the first one);
            single-animal files: must be ``None``.
        min_likelihood: Samples scored below this become not visible.
        aliases: ``{marker_set_name: bodypart}``; ``None`` reads every body part.

    Returns:
        Pixel trajectories, ``source="dlc_csv"``.

    Raises:
        MarkerFileError: unreadable file, bad header or value (row and column named), unknown
            individual or body part, or no ``fps``.
    """
    path = Path(path)
    try:
        with path.open(newline="", encoding="utf-8-sig") as fh:
            rows = list(csv.reader(fh))
    except (OSError, UnicodeDecodeError) as exc:
        raise MarkerFileError(f"{path}: cannot read DeepLabCut CSV ({exc})") from exc
    header: dict[str, list[str]] = {}
    i = 0
    while i < len(rows) and rows[i] and rows[i][0].strip() in _HEADER_ROWS:
        header[rows[i][0].strip()] = rows[i]
        i += 1
    if not {"scorer", "bodyparts", "coords"} <= set(header):
        raise MarkerFileError(
            f"{path}: not a DeepLabCut CSV: the first rows must be 'scorer', optionally "
            f"'individuals', 'bodyparts' and 'coords' (found first cells "
            f"{[r[0] if r else '' for r in rows[:4]]})"
        )
    coords_row = header["coords"]
    n_index = next((j for j in range(1, len(coords_row)) if coords_row[j].strip()), None)
    if n_index is None:
        raise MarkerFileError(f"{path}: the 'coords' row (row {i}) names no coordinates")
    n_cols = len(coords_row)
    for row in header.values():
        if len(row) < n_cols:
            row.extend([""] * (n_cols - len(row)))
    columns = [
        (
            header["individuals"][j].strip() if "individuals" in header else None,
            header["bodyparts"][j].strip(),
            coords_row[j].strip(),
        )
        for j in range(n_index, n_cols)
    ]
    index: list[tuple[str, ...]] = []
    values = np.full((len(rows) - i, len(columns)), np.nan)
    for r, row in enumerate(rows[i:]):
        line = i + r + 1
        if len(row) > n_cols and any(c.strip() for c in row[n_cols:]):
            raise MarkerFileError(
                f"{path}: row {line} has {len(row)} fields, the header has {n_cols}"
            )
        if len(row) < n_index + 1:
            raise MarkerFileError(
                f"{path}: row {line} is truncated ({len(row)} fields, the header has {n_cols})"
            )
        index.append(tuple(row[:n_index]))
        for j, cell in enumerate(row[n_index:n_cols]):
            cell = cell.strip()
            if cell:
                try:
                    values[r, j] = float(cell)
                except ValueError:
                    raise MarkerFileError(
                        f"{path}: row {line}, column {n_index + j + 1} "
                        f"({columns[j][1]} {columns[j][2]}): {cell!r} is not a number"
                    ) from None
    return _assemble(path, "dlc_csv", index, columns, values, fps, individual,
                     min_likelihood, aliases)


def read_dlc_h5(
    path: Path | str,
    /,
    *,
    fps: float | None,
    individual: str | None = None,
    min_likelihood: float = 0.6,
    aliases: dict[str, str] | None = None,
) -> ImportedMarkers:
    """Read a DeepLabCut HDF5 file (a pandas table, read with :func:`pandas.read_hdf`).

    Arguments, result and errors as :func:`read_dlc_csv` (``source="dlc_h5"``); needs the optional
    library ``tables``.
    """
    import pandas as pd

    path = Path(path)
    require("tables", path)
    if not path.is_file():
        raise MarkerFileError(f"{path}: no such DeepLabCut HDF5 file")
    try:
        df = pd.read_hdf(path)
    except Exception as exc:  # pytables/h5py raise many unrelated types on bad files
        raise MarkerFileError(f"{path}: cannot read as a DeepLabCut HDF5 table ({exc})") from exc
    if not isinstance(df, pd.DataFrame) or df.columns.nlevels not in (3, 4):
        raise MarkerFileError(
            f"{path}: not a DeepLabCut table: expected columns (scorer, [individuals,] bodyparts, "
            f"coords)"
        )
    names = list(df.columns.names)
    multi = df.columns.nlevels == 4
    columns = [
        (str(c[1]) if multi else None, str(c[-2]), str(c[-1])) for c in df.columns.to_list()
    ]
    if names[-1] not in (None, "coords") or names[-2] not in (None, "bodyparts"):
        raise MarkerFileError(f"{path}: unexpected column levels {names}")
    index = [tuple(str(v) for v in (k if isinstance(k, tuple) else (k,))) for k in df.index]
    values = df.to_numpy(dtype=float)
    return _assemble(path, "dlc_h5", index, columns, values, fps, individual,
                     min_likelihood, aliases)


def _frame_numbers(index: list[tuple[str, ...]]) -> np.ndarray:
    """Frame number of each row (see the module docstring)."""
    frames: list[int] = []
    for key in index:
        last = key[-1].strip() if key else ""
        if re.fullmatch(r"\d+", last):
            frames.append(int(last))
            continue
        match = _DIGITS.search(Path(last).stem) if last else None
        if match is None:
            return np.arange(len(index))
        frames.append(int(match.group(1)))
    out = np.asarray(frames, dtype=np.int64)
    if len(np.unique(out)) != len(out):
        return np.arange(len(index))
    return out


def _assemble(
    path: Path,
    source: str,
    index: list[tuple[str, ...]],
    columns: list[tuple[str | None, str, str]],
    values: np.ndarray,
    fps: float | None,
    individual: str | None,
    min_likelihood: float,
    aliases: dict[str, str] | None,
) -> ImportedMarkers:
    """Pick one individual and build :class:`ImportedMarkers` from the parsed table."""
    if fps is None:
        raise MarkerFileError(
            f"{path}: DeepLabCut files do not store a frame rate; give fps (the video's, in Hz)"
        )
    individuals = list(dict.fromkeys(c[0] for c in columns))
    if individuals == [None]:
        if individual is not None:
            raise MarkerFileError(
                f"{path}: individual={individual!r} given, but this is a single-animal file"
            )
    else:
        if individual is None:
            individual = individuals[0]
        if individual not in individuals:
            raise MarkerFileError(
                f"{path}: no individual {individual!r}; the file has "
                f"{', '.join(repr(n) for n in individuals)}"
            )
    parts = list(dict.fromkeys(c[1] for c in columns if c[0] == individual))
    where = {(c[1], c[2]): j for j, c in enumerate(columns) if c[0] == individual}
    for part in parts:
        for coord in ("x", "y"):
            if (part, coord) not in where:
                raise MarkerFileError(f"{path}: body part {part!r} has no {coord!r} column")
    names, cols = select_markers(path, parts, aliases)
    chosen = [parts[k] for k in cols]
    xy = np.stack(
        [np.stack([values[:, where[(p, "x")]], values[:, where[(p, "y")]]], axis=-1)
         for p in chosen], axis=1,
    ) if chosen else np.empty((len(index), 0, 2))
    if all((p, "likelihood") in where for p in chosen):
        lik = np.stack([values[:, where[(p, "likelihood")]] for p in chosen], axis=1) \
            if chosen else np.empty((len(index), 0))
        if np.any((lik < 0) | (lik > 1)):
            raise MarkerFileError(f"{path}: likelihood values outside [0, 1]")
    else:
        lik = np.ones(xy.shape[:2])
    xy, lik, vis = mask_invalid(xy, lik, min_likelihood)
    frame = _frame_numbers(index)
    return ImportedMarkers(
        names=names, frame=frame, time_s=frame / float(fps), xy=xy, likelihood=lik,
        visible=vis, units="px", fps=float(fps), source=source, path=str(path),
    )
