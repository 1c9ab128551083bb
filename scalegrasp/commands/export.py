"""``scalegrasp export DIR --format c3d|trc|dlc|all --out EXPORTDIR``: analysed trials to the
formats motion-capture, OpenSim and pose-estimation tools read.

For every ``ok`` or ``partial`` row of ``DIR/trials.csv`` (written by ``scalegrasp analyze``) it
reads ``DIR/<trial_id>/markers.csv`` and ``kinematics.csv`` and writes, per chosen format,
``EXPORTDIR/<trial_id>.c3d`` (table frame [mm], z = 0, residual -1 where not visible, joint angles
as an ANGLES point group; :mod:`humanobs.exports.c3d`), ``<trial_id>.trc`` (OpenSim TRC, table
frame [mm]; :mod:`humanobs.exports.trc`) and ``<trial_id>_DLC.csv`` (DeepLabCut CSV, pixels and
likelihood; :mod:`humanobs.exports.dlc`). The point/data rate is the row's ``fps``.
``--format`` may be repeated; ``all`` means every format.

Prints the errors of trials that could not be exported on stderr and one summary line on stdout,
e.g. ``export: 38 trials -> out (c3d, trc, dlc); 2 skipped (error)``. Exit status: 0 when every
ok/partial trial was exported, 1 when some could not be, 2 for a usage error or an unusable DIR
(no trials.csv, missing columns, ezc3d missing for c3d).
"""

from __future__ import annotations

import argparse
import math
import sys
from dataclasses import dataclass
from pathlib import Path

NAME = "export"
HELP = "write analysed trials as C3D, OpenSim TRC and/or DeepLabCut CSV"

_CHOICES = ("c3d", "trc", "dlc", "all")
EXPORTED_STATUSES = ("ok", "partial")
"""trials.csv ``status`` values whose trials are exported."""


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("dir", type=Path, metavar="DIR",
                        help="output folder of `scalegrasp analyze` (DIR/trials.csv)")
    parser.add_argument("--format", dest="formats", action="append", required=True,
                        choices=_CHOICES, metavar="FORMAT",
                        help="c3d, trc, dlc or all; may be given several times")
    parser.add_argument("--out", type=Path, required=True, metavar="EXPORTDIR",
                        help="folder for <trial_id>.c3d, <trial_id>.trc, <trial_id>_DLC.csv")


@dataclass(frozen=True)
class ExportSummary:
    """Outcome of :func:`export_analysis`.

    Attributes:
        out: The export folder.
        formats: Formats written, in ``humanobs.exports.FORMATS`` order.
        n_exported: Trials exported in every format.
        skipped: ``(trial_id, status)`` of rows not exported because of their status.
        failed: ``(trial_id, message)`` of ok/partial trials that could not be exported.
        files: Every written file.
    """

    out: Path
    formats: tuple[str, ...]
    n_exported: int
    skipped: tuple[tuple[str, str], ...]
    failed: tuple[tuple[str, str], ...]
    files: tuple[Path, ...]

    def line(self) -> str:
        """``export: 38 trials -> out (c3d, trc, dlc); 2 skipped (error); 1 failed``."""
        text = f"export: {self.n_exported} trials -> {self.out} ({', '.join(self.formats)})"
        if self.skipped:
            statuses = sorted({s for _, s in self.skipped})
            text += f"; {len(self.skipped)} skipped ({', '.join(statuses)})"
        if self.failed:
            text += f"; {len(self.failed)} failed"
        return text

    @property
    def exit_status(self) -> int:
        """0 when every ok/partial trial was exported, else 1."""
        return 1 if self.failed else 0


def expand_formats(names: list[str]) -> tuple[str, ...]:
    """``--format`` values -> formats in ``FORMATS`` order (``all`` = every format)."""
    from humanobs.exports import FORMATS

    chosen = set(FORMATS) if "all" in names else set(names)
    return tuple(f for f in FORMATS if f in chosen)


def export_analysis(analysis_dir: Path, formats: tuple[str, ...], out: Path) -> ExportSummary:
    """Export every ok/partial trial of ``analysis_dir`` in ``formats`` to ``out``.

    Raises:
        ScalegraspError: trials.csv missing/unreadable/lacking columns, or ezc3d missing for c3d.
    """
    import pandas as pd

    from humanobs.exceptions import HumanobsError
    from humanobs.exports import export_trial, require_ezc3d
    from scalegrasp.errors import ScalegraspError

    trials_csv = analysis_dir / "trials.csv"
    if not trials_csv.is_file():
        raise ScalegraspError(f"{trials_csv}: trials table does not exist (DIR must be the --out "
                              "folder of `scalegrasp analyze`)")
    try:
        trials = pd.read_csv(trials_csv, dtype={"trial_id": str, "status": str})
    except (OSError, ValueError, pd.errors.ParserError) as exc:
        raise ScalegraspError(f"{trials_csv}: cannot read trials table: {exc}") from None
    missing = [c for c in ("trial_id", "status", "fps") if c not in trials.columns]
    if missing:
        raise ScalegraspError(f"{trials_csv}: lacks columns {missing}")
    if "c3d" in formats:
        try:
            require_ezc3d()
        except HumanobsError as exc:
            raise ScalegraspError(str(exc)) from None
    skipped: list[tuple[str, str]] = []
    failed: list[tuple[str, str]] = []
    files: list[Path] = []
    n_exported = 0
    for row in trials.itertuples(index=False):
        trial_id = str(row.trial_id)
        status = str(row.status).strip()
        if status not in EXPORTED_STATUSES:
            skipped.append((trial_id, status))
            continue
        fps = float(row.fps) if pd.notna(row.fps) else math.nan
        if not (math.isfinite(fps) and fps > 0):
            failed.append((trial_id, f"{trials_csv}: fps {row.fps!r} is not a positive number"))
            continue
        try:
            files += export_trial(analysis_dir / trial_id, out, formats, fps=fps,
                                  trial_id=trial_id)
        except HumanobsError as exc:
            failed.append((trial_id, str(exc)))
            continue
        n_exported += 1
    return ExportSummary(out, formats, n_exported, tuple(skipped), tuple(failed), tuple(files))


def run(args: argparse.Namespace) -> int:
    summary = export_analysis(args.dir, expand_formats(args.formats), args.out)
    for trial_id, message in summary.failed[:5]:
        print(f"export: {trial_id}: {message}", file=sys.stderr)
    if len(summary.failed) > 5:
        print(f"export: ... and {len(summary.failed) - 5} more failed trial(s)", file=sys.stderr)
    print(summary.line())
    return summary.exit_status
