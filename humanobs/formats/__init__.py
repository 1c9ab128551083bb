"""Readers for marker files written by other tools (markerless pose estimation, motion capture).

:func:`read_markers` picks the reader from the file extension:

=========  ==============================================  ======  ==================
extension  format                                          units   needs
=========  ==============================================  ======  ==================
``.csv``   DeepLabCut CSV (single/multi-animal, old/v2)    px      (core)
``.h5``    DeepLabCut HDF5 (pandas table)                  px      ``tables``
``.slp``   SLEAP labels/predictions                        px      ``sleap-io``
``.c3d``   C3D motion capture                              mm      ``ezc3d``
``.trc``   OpenSim TRC (tab; comma variant with a warning) mm      (core)
``.tsv``   Qualisys TSV 3-D export                         mm      (core)
=========  ==============================================  ======  ==================

2-D sources keep image pixels (x right, y down). 3-D sources are lab-frame mm projected onto the
table plane by :mod:`humanobs.formats.projection` (the lab positions stay in ``xyz_mm``).
Missing or low-confidence samples are ``visible=False`` with NaN coordinates.
Optional libraries: ``pip install 'scalegrasp[formats]'``.

Examples:
    >>> from humanobs.formats import read_markers
    >>> m = read_markers("CollectedData_Mackenzie.csv", fps=30.0,
    ...                  aliases={"wrist": "Hand", "index_tip": "Finger1"})  # doctest: +SKIP
    >>> m.to_frame().columns.tolist()  # doctest: +SKIP
    ['frame', 'time_s', 'marker', 'x_px', 'y_px', 'visible', 'likelihood']
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from humanobs.formats._core import (
    INSTALL_HINT,
    ImportedMarkers,
    MarkerFileError,
    check_min_likelihood,
    mask_invalid,
    select_markers,
)
from humanobs.formats.c3d import read_c3d_points
from humanobs.formats.dlc import read_dlc_csv, read_dlc_h5
from humanobs.formats.projection import Projection, project_markers
from humanobs.formats.sleap import read_slp
from humanobs.formats.trc import read_trc_points
from humanobs.formats.tsv import read_tsv_points

__all__ = [
    "EXTENSIONS",
    "INSTALL_HINT",
    "ImportedMarkers",
    "MarkerFileError",
    "Projection",
    "read_markers",
]

EXTENSIONS = (".csv", ".h5", ".slp", ".c3d", ".trc", ".tsv")


def read_markers(
    path: Path | str,
    /,
    *,
    individual: str | None = None,
    min_likelihood: float = 0.6,
    aliases: dict[str, str] | None = None,
    fps: float | None = None,
    projection: Projection | None = None,
) -> ImportedMarkers:
    """Read a marker file of another tool; the format follows the extension.

    Args:
        path: ``.csv``/``.h5`` (DeepLabCut), ``.slp`` (SLEAP), ``.c3d``, ``.trc``, ``.tsv``.
        individual: Multi-animal DeepLabCut: the individual (default the first); SLEAP: the
            track name (default: per frame, the user-labelled or best-scored instance).
            Must be ``None`` for 3-D sources.
        min_likelihood: 2-D sources: samples scored below this are not visible, in [0, 1].
        aliases: ``{marker_set_name: name_in_file}``; with it, exactly those markers are read,
            in this order; ``None`` reads every marker under the file's names.
        fps: Frame rate [Hz] for files that store none (DeepLabCut; SLEAP when its video is not
            found). Files that store a rate use theirs and ``fps`` must then be ``None``.
        projection: 3-D sources: the table plane (default: fit to all markers read, up = z).

    Returns:
        The trajectories, see :class:`ImportedMarkers`.

    Raises:
        MarkerFileError: unknown extension, missing file or optional library, malformed file,
            unknown marker/individual (the message names the file and lists what it has).
    """
    path = Path(path)
    min_likelihood = check_min_likelihood(min_likelihood)
    ext = path.suffix.lower()
    if ext not in EXTENSIONS:
        raise MarkerFileError(
            f"{path}: unknown marker file extension {ext!r}; valid: {', '.join(EXTENSIONS)}"
        )
    if not path.is_file():
        raise MarkerFileError(f"{path}: no such marker file")
    if aliases is not None:
        aliases = {str(k): str(v) for k, v in aliases.items()}
    if ext in (".csv", ".h5", ".slp"):
        if projection is not None:
            raise MarkerFileError(f"{path}: projection applies to 3-D files (.c3d .trc .tsv)")
        reader = {".csv": read_dlc_csv, ".h5": read_dlc_h5, ".slp": read_slp}[ext]
        return reader(path, fps=fps, individual=individual, min_likelihood=min_likelihood,
                      aliases=aliases)
    if individual is not None:
        raise MarkerFileError(f"{path}: individual applies to DeepLabCut/SLEAP files only")
    if fps is not None:
        raise MarkerFileError(
            f"{path}: this format stores its own rate; fps must not be given (got {fps})"
        )
    if ext == ".c3d":
        file_names, frame, xyz, rate = read_c3d_points(path)
        time_s = (frame - frame[0]) / rate
        source = "c3d"
    else:
        reader3 = read_trc_points if ext == ".trc" else read_tsv_points
        file_names, frame, time_s, xyz, rate = reader3(path)
        source = ext[1:]
    return _from_points(path, source, file_names, frame, time_s, xyz, rate, aliases, projection)


def _from_points(
    path: Path,
    source: str,
    file_names: list[str],
    frame: np.ndarray,
    time_s: np.ndarray,
    xyz: np.ndarray,
    fps: float,
    aliases: dict[str, str] | None,
    projection: Projection | None,
) -> ImportedMarkers:
    """Select, project and wrap 3-D points (likelihood 1 where present, 0 where missing)."""
    names, cols = select_markers(path, file_names, aliases)
    xyz = xyz[:, cols]
    try:
        xy, _, _, _ = project_markers(xyz, names, projection)
    except MarkerFileError as exc:
        raise MarkerFileError(f"{path}: {exc}") from exc
    present = np.all(np.isfinite(xyz), axis=2)
    xy, lik, vis = mask_invalid(xy, present.astype(float), 1.0)
    return ImportedMarkers(
        names=names, frame=frame, time_s=time_s, xy=xy, likelihood=lik, visible=vis,
        units="mm", fps=fps, source=source, path=str(path), xyz_mm=xyz,
    )
