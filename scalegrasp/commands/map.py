"""``scalegrasp map DIR/trials.csv --out map.png [--csv counts.csv]``: grasp-pattern classification
map (dissertation Fig. 2.3) and the counts behind it.

The counts CSV (default: ``--out`` with the suffix ``.csv``) is in long format: ``object_shape,
surface, object_circumference_mm, d_h_mean, pattern, n_subjects``, one row per object and pattern
(zero counts included), with ``<counts>.provenance.json`` beside it (the versions that wrote it).
Only ``status == ok`` rows of trials.csv are counted.
"""

from __future__ import annotations

import argparse
from dataclasses import dataclass
from pathlib import Path

NAME = "map"
HELP = "grasp-pattern classification map (Fig. 2.3) and counts CSV from an analysis trials.csv"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("trials", type=Path, metavar="TRIALS.csv",
                        help="trials.csv written by `scalegrasp analyze`")
    parser.add_argument("--out", type=Path, required=True, metavar="MAP.png",
                        help="output figure (.png, .pdf or .svg)")
    parser.add_argument("--csv", type=Path, default=None, metavar="COUNTS.csv",
                        help="output counts table (default: --out with suffix .csv)")


@dataclass(frozen=True)
class MapSummary:
    """Outcome of :func:`make_map`.

    Attributes:
        figure: The written figure.
        counts_csv: The written counts table.
        n_ok: ok rows counted.
        n_skipped: rows skipped because their status is not ok.
        n_objects: distinct objects (shape, surface, circumference).
    """

    figure: Path
    counts_csv: Path
    n_ok: int
    n_skipped: int
    n_objects: int

    def line(self) -> str:
        """One-line human summary."""
        return (f"map: {self.n_ok} ok trial(s) counted ({self.n_skipped} error row(s) skipped), "
                f"{self.n_objects} object(s) -> {self.figure}, {self.counts_csv}")


def make_map(trials_csv: Path, out: Path, counts_csv: Path | None = None) -> MapSummary:
    """Read ``trials_csv``, write the counts table and the map figure.

    Raises:
        ScalegraspError: The table is missing, unreadable, lacks columns or has no ok row.
    """
    import pandas as pd

    from humanobs.exceptions import HumanobsError
    from scalegrasp_common.io import write_csv
    from humanobs.maps import pattern_counts, plot_classification_map
    from scalegrasp.errors import ScalegraspError
    from scalegrasp_common.provenance import write_sidecar

    counts_csv = counts_csv if counts_csv is not None else out.with_suffix(".csv")
    if counts_csv.absolute() == out.absolute():
        raise ScalegraspError(f"--csv {counts_csv}: must differ from --out")
    if not trials_csv.is_file():
        raise ScalegraspError(f"{trials_csv}: trials table does not exist "
                              "(run `scalegrasp analyze MANIFEST.csv --out DIR` first)")
    try:
        trials = pd.read_csv(trials_csv, dtype={"trial_id": str, "subject": str, "pattern": str,
                                                "status": str})
    except (OSError, ValueError, pd.errors.ParserError) as exc:
        raise ScalegraspError(f"{trials_csv}: cannot read trials table: {exc}") from None
    try:
        counts = pattern_counts(trials)
    except HumanobsError as exc:
        raise ScalegraspError(f"{trials_csv}: {exc}") from None
    n_ok = int((trials["status"].astype(str).str.strip() == "ok").sum())
    if n_ok == 0:
        raise ScalegraspError(f"{trials_csv}: no status=ok rows to map "
                              f"({len(trials)} rows, all errors)")
    keys = ["object_shape", "surface", "object_circumference_mm"]
    n_objects = len(counts.drop_duplicates(keys))
    write_csv(counts_csv, counts)
    write_sidecar(counts_csv, command="scalegrasp map")
    plot_classification_map(counts, out)
    return MapSummary(out, counts_csv, n_ok, len(trials) - n_ok, n_objects)


def run(args: argparse.Namespace) -> int:
    print(make_map(args.trials, args.out, args.csv).line())
    return 0
