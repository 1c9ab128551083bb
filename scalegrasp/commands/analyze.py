"""``scalegrasp analyze MANIFEST.csv --out DIR``: every trial of a manifest, video to grasp pattern.

Writes ``DIR/trials.csv`` (one row per manifest row, always, in manifest order) with
``DIR/trials.csv.provenance.json`` beside it (the versions that produced it), and
``DIR/<trial_id>/`` (markers.csv, kinematics.csv, events.json, inputs.json, labeled.avi) for every
trial analysed without error; a ``partial`` trial (it failed after tracking) keeps the outputs
written before the failing stage (no events.json, no inputs.json).

Prints the first error messages on stderr and one summary line on stdout, e.g. ``analyze: 37 ok,
1 partial, 2 error of 40 trials -> results/trials.csv``. Exit status
(:meth:`AnalyzeSummary.exit_status`): 0 when every trial is ok, 1 when the batch ran but one or
more trials are partial or ended in error (their rows in trials.csv say why), 2 for a usage error
or a manifest that cannot be used at all (missing file, missing required columns).
"""

from __future__ import annotations

import argparse
import functools
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from scalegrasp.cli import int_at_least
from scalegrasp.cluster import add_scheduler_argument

if TYPE_CHECKING:
    from humanobs.manifest import TrialSpec
    from humanobs.pipeline import AnalyzeOptions

NAME = "analyze"
HELP = "track markers, compute kinematics, events and grasp patterns for every trial of a manifest"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("manifest", type=Path, metavar="MANIFEST.csv",
                        help="manifest CSV, one row per trial (paths relative to its folder)")
    parser.add_argument("--out", type=Path, required=True, metavar="DIR",
                        help="output folder (DIR/trials.csv and DIR/<trial_id>/)")
    parser.add_argument("--workers", type=int_at_least(1), default=1, metavar="N",
                        help="worker processes")
    add_scheduler_argument(parser)
    parser.add_argument("--resume", action="store_true",
                        help="skip trials whose inputs and outputs are unchanged since the last "
                             "run")
    parser.add_argument("--labeled-video", action="store_true",
                        help="also write DIR/<trial_id>/labeled.avi with the tracked markers drawn")
    parser.add_argument("--cutoff-hz", type=float, default=None, metavar="F",
                        help="low-pass cut-off of the marker trajectories [Hz] (0 = no filter; "
                             "default 6)")
    parser.add_argument("--max-gap-frames", type=int, default=None, metavar="K",
                        help="interpolate hidden markers over gaps up to K frames (0 = never; "
                             "default 5)")


@dataclass(frozen=True)
class AnalyzeSummary:
    """Outcome of :func:`analyze_manifest`.

    Attributes:
        trials_csv: Path of the written ``trials.csv``.
        rows: The ``trials.csv`` rows, in manifest order.
        n_ok: Rows with ``status == "ok"``.
        n_error: Rows with ``status == "error"``.
        n_resumed: Ok rows taken from an earlier run (``--resume``).
        n_partial: Rows with ``status == "partial"`` (failed after tracking, outputs kept).
    """

    trials_csv: Path
    rows: tuple[dict[str, Any], ...]
    n_ok: int
    n_error: int
    n_resumed: int
    n_partial: int = 0

    @property
    def n_not_ok(self) -> int:
        """Rows that are not ok (partial or error)."""
        return self.n_partial + self.n_error

    def line(self) -> str:
        """One-line human summary: ``analyze: 37 ok, 1 partial, 2 error of 40 trials
        (5 resumed) -> results/trials.csv``."""
        resumed = f" ({self.n_resumed} resumed)" if self.n_resumed else ""
        return (f"analyze: {self.n_ok} ok, {self.n_partial} partial, {self.n_error} error of "
                f"{len(self.rows)} trials{resumed} -> {self.trials_csv}")

    def exit_status(self) -> int:
        """0 when every trial is ok, 1 when one or more are partial or ended in error."""
        return 1 if self.n_not_ok else 0


def _analyze_task(spec: TrialSpec, *, out_dir: Path, options: AnalyzeOptions,
                  resume: bool) -> tuple[dict[str, Any], bool]:
    """One trial: the stored row when resuming an unchanged trial, else a fresh analysis."""
    from humanobs.pipeline import analyze_trial, resume_row

    if resume:
        row = resume_row(spec, out_dir, options)
        if row is not None:
            return row, True
    return analyze_trial(spec, out_dir, options), False


def trials_columns(rows: list[dict[str, Any]]) -> list[str]:
    """Column order of ``trials.csv``: result columns, manifest columns, then extra columns."""
    from humanobs.pipeline import MANIFEST_OUTPUT_COLUMNS, RESULT_COLUMNS

    cols = list(RESULT_COLUMNS) + list(MANIFEST_OUTPUT_COLUMNS)
    for row in rows:
        cols.extend(k for k in row if k not in cols)
    return cols


def analyze_manifest(manifest: Path, out_dir: Path, options: AnalyzeOptions, *, workers: int = 1,
                     resume: bool = False, progress: bool = True,
                     scheduler: str | None = None) -> AnalyzeSummary:
    """Analyse every trial of ``manifest`` into ``out_dir`` and write ``out_dir/trials.csv``.

    Args:
        manifest: The manifest CSV.
        out_dir: Output folder (created if missing).
        options: Analysis options.
        workers: Worker processes.
        resume: Reuse the results of unchanged trials.
        progress: Show a progress bar on stderr.
        scheduler: Dask scheduler address (``tcp://HOST:PORT``) to run the trials on instead of
            local processes; the manifest, videos and ``out_dir`` must be at the same paths on
            every worker.

    Returns:
        The summary (rows in manifest order).

    Raises:
        ManifestError: The manifest is missing or lacks required columns.
        ScalegraspError: ``out_dir`` is not a folder, ``workers`` < 1, or the scheduler cannot
            be used (unreachable, ``distributed`` missing, workers not sharing the paths).
    """
    import pandas as pd

    from humanobs.manifest import TrialRowError, TrialSpec, read_manifest
    from humanobs.pipeline import error_row, failed_row
    from scalegrasp.batch import TaskError, run_tasks
    from scalegrasp.cluster import executor_for
    from scalegrasp.errors import ScalegraspError
    from scalegrasp_common.io import write_csv
    from scalegrasp_common.provenance import write_sidecar

    entries = read_manifest(manifest)
    if out_dir.exists() and not out_dir.is_dir():
        raise ScalegraspError(f"--out {out_dir}: exists and is not a folder")
    out_dir.mkdir(parents=True, exist_ok=True)
    specs = [e for e in entries if isinstance(e, TrialSpec)]
    task = functools.partial(_analyze_task, out_dir=out_dir.absolute(), options=options,
                             resume=resume)
    with executor_for(scheduler, workers=workers, shared_paths=(manifest, out_dir)) as executor:
        results = run_tasks(task, specs, workers=workers, desc="analyze", progress=progress,
                            executor=executor)
    by_id: dict[int, Any] = {id(s): r for s, r in zip(specs, results, strict=True)}
    rows: list[dict[str, Any]] = []
    n_resumed = 0
    for entry in entries:
        if isinstance(entry, TrialRowError):
            rows.append(error_row(entry))
            continue
        result = by_id[id(entry)]
        if isinstance(result, TaskError):
            rows.append(failed_row(entry, f"{entry.where}: internal error while analysing "
                                          f"{entry.markers or entry.video}: {result}"))
            continue
        row, resumed = result
        n_resumed += resumed
        rows.append(row)
    trials_csv = out_dir / "trials.csv"
    table = pd.DataFrame(rows, columns=trials_columns(rows))
    table["n_frames"] = table["n_frames"].astype("Int64")
    write_csv(trials_csv, table)
    write_sidecar(trials_csv, command="scalegrasp analyze")
    n_ok = sum(r["status"] == "ok" for r in rows)
    n_partial = sum(r["status"] == "partial" for r in rows)
    return AnalyzeSummary(trials_csv, tuple(rows), n_ok, len(rows) - n_ok - n_partial, n_resumed,
                          n_partial)


def options_from_args(args: argparse.Namespace) -> AnalyzeOptions:
    """:class:`AnalyzeOptions` from the command-line flags (defaults where not given)."""
    from humanobs.kinematics import KinematicsOptions
    from humanobs.pipeline import AnalyzeOptions

    kw: dict[str, Any] = {}
    if args.cutoff_hz is not None:
        kw["cutoff_hz"] = args.cutoff_hz
    if args.max_gap_frames is not None:
        kw["max_gap_frames"] = args.max_gap_frames
    return AnalyzeOptions(kinematics=KinematicsOptions(**kw), labeled_video=args.labeled_video)


def report_errors(rows: tuple[dict[str, Any], ...], *, limit: int = 5) -> None:
    """Print the first ``limit`` error messages (of error and partial rows) to stderr."""
    errors = [r for r in rows if r["status"] != "ok"]
    for r in errors[:limit]:
        kind = "error" if r["status"] == "error" else f"{r['status']} (outputs kept)"
        print(f"  {kind}: {r['error']}", file=sys.stderr)
    if len(errors) > limit:
        print(f"  ... and {len(errors) - limit} more error/partial rows (see trials.csv)",
              file=sys.stderr)


def run(args: argparse.Namespace) -> int:
    summary = analyze_manifest(args.manifest, args.out, options_from_args(args),
                               workers=args.workers, resume=args.resume,
                               scheduler=args.scheduler)
    report_errors(summary.rows)
    if summary.n_not_ok:
        print(f"analyze: {summary.n_not_ok} of {len(summary.rows)} trials ended in error or "
              f"partial (exit status 1; their rows in {summary.trials_csv} say why)",
              file=sys.stderr)
    print(summary.line())
    return summary.exit_status()
