"""Exports of analysed trials to the formats other tools read: C3D, OpenSim TRC, DeepLabCut CSV.

Pure writers, one module each (layouts in their docstrings):

* :func:`write_c3d` (:mod:`humanobs.exports.c3d`, needs ezc3d): marker points in the table frame
  [mm] with z = 0 and residual -1 where not visible, joint angles as an ANGLES point group;
* :func:`write_trc` (:mod:`humanobs.exports.trc`): OpenSim TRC, table frame [mm];
* :func:`write_dlc` (:mod:`humanobs.exports.dlc`): DeepLabCut CSV, image pixels + likelihood.

:func:`export_trial` writes the chosen formats for one trial directory of ``scalegrasp analyze``
(``markers.csv``, ``kinematics.csv``).
"""

from __future__ import annotations

from collections.abc import Iterable
from pathlib import Path

import pandas as pd

from humanobs.exceptions import HumanobsError
from humanobs.exports.c3d import require_ezc3d, write_c3d
from humanobs.exports.dlc import write_dlc
from humanobs.exports.trc import write_trc

FORMATS: tuple[str, ...] = ("c3d", "trc", "dlc")
"""Export format names, in the order they are written."""

SUFFIXES: dict[str, str] = {"c3d": ".c3d", "trc": ".trc", "dlc": "_DLC.csv"}
"""File name of each format: ``<trial_id><suffix>``."""

__all__ = ["FORMATS", "SUFFIXES", "export_trial", "require_ezc3d", "write_c3d", "write_dlc",
           "write_trc"]


def _read(path: Path) -> pd.DataFrame:
    if not path.is_file():
        raise HumanobsError(f"{path}: does not exist")
    try:
        return pd.read_csv(path, dtype={"marker": str})
    except (OSError, ValueError, pd.errors.ParserError) as exc:
        raise HumanobsError(f"{path}: cannot read: {exc}") from None


def export_trial(trial_dir: str | Path, out_dir: str | Path, formats: Iterable[str], *,
                 fps: float, trial_id: str | None = None) -> list[Path]:
    """Export one analysed trial in each of ``formats``.

    Args:
        trial_dir: ``DIR/<trial_id>`` of ``scalegrasp analyze`` (markers.csv; kinematics.csv for
            c3d/trc).
        out_dir: Directory for ``<trial_id>.c3d``, ``<trial_id>.trc``, ``<trial_id>_DLC.csv``.
        formats: Names from :data:`FORMATS`.
        fps: Frame rate of the trial [frames/s].
        trial_id: File stem (default: the name of ``trial_dir``).

    Returns:
        The written files, in :data:`FORMATS` order.

    Raises:
        HumanobsError: Unknown format, missing/unreadable table, or a writer's error (the message
            names the file).
    """
    trial_dir, out_dir = Path(trial_dir), Path(out_dir)
    wanted = list(dict.fromkeys(formats))
    unknown = [f for f in wanted if f not in FORMATS]
    if unknown:
        raise HumanobsError(f"unknown export format(s) {unknown}; valid: {list(FORMATS)}")
    stem = trial_id if trial_id is not None else trial_dir.name
    markers_csv, kinematics_csv = trial_dir / "markers.csv", trial_dir / "kinematics.csv"
    markers = _read(markers_csv)
    kinematics = _read(kinematics_csv) if {"c3d", "trc"} & set(wanted) else None
    written: list[Path] = []
    for fmt in (f for f in FORMATS if f in wanted):
        out = out_dir / f"{stem}{SUFFIXES[fmt]}"
        try:
            if fmt == "c3d":
                written.append(write_c3d(out, markers, kinematics, fps=fps))
            elif fmt == "trc":
                written.append(write_trc(out, markers, kinematics, fps=fps))
            else:
                written.append(write_dlc(out, markers))
        except HumanobsError as exc:
            raise HumanobsError(f"{trial_dir} -> {fmt}: {exc}") from None
    return written
