"""``scalegrasp compare``: two master-slave baselines (joint copy; position retargeting with
contact-aware replay) vs strategy transfer, on the same objects at the same normalised size
(d_robot = d_h), on the simulated hand.

Writes into CMP_DIR ``comparison.csv`` (one row per run, with its outcome label and why),
``summary.csv`` (per object class and method), ``summary_by_bin.csv`` (per d_h bin, shape and
method), ``outcomes.csv`` (outcome-label counts) and ``comparison.png`` + ``.pdf``, and prints the
summary. See :mod:`scalegrasp.compare`.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    import pandas as pd

METHODS_DEFAULT: tuple[str, ...] = ("joint_copy", "position_retarget", "transfer")

NAME = "compare"
HELP = ("master-slave baselines (joint copy, position retargeting) vs strategy transfer on the "
        "simulated hand -> comparison.csv, summary*.csv, outcomes.csv, comparison.png/.pdf")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("results", type=Path, help="output folder of `scalegrasp analyze`")
    parser.add_argument("--out", required=True, type=Path, help="output folder CMP_DIR")
    parser.add_argument("--workers", type=int, default=1, help="worker processes")
    parser.add_argument("--max-trials-per-class", type=int, default=None, metavar="K",
                        help="at most K trials per object class (default: all)")
    parser.add_argument("--hand", default=None, metavar="NAME|TOML",
                        help="hand: preset (thesis, thesis-ch2) or preset TOML (default: thesis)")
    parser.add_argument("--max-sim-s", type=float, default=60.0,
                        help="simulated-time limit per run [s]")
    parser.add_argument("--strategy", type=Path, default=None,
                        help="strategy JSON (from `scalegrasp transfer`) for strategy transfer "
                             "(default: derived from RESULTS itself)")
    parser.add_argument("--default-strategy", action="store_true",
                        help="plan strategy transfer with the thesis defaults instead")
    parser.add_argument("--methods", default=",".join(METHODS_DEFAULT), metavar="M,M",
                        help="comma-separated methods to run")
    parser.add_argument("--no-contact-aware", action="store_true",
                        help="replay the position retargeting with pure position control "
                             "(default: contact-aware)")
    parser.add_argument("--no-progress", action="store_true", help="hide the progress bar")


def format_summary(summary: pd.DataFrame, /) -> str:
    """The summary table as text: one line per object class, the methods side by side, then the
    totals."""
    from scalegrasp.compare import CLASS_COLUMNS, METHODS

    if summary.empty:
        return "(no runs)"
    head = f"{'shape':<10} {'surface':<7} {'L_o mm':>7} {'d_h':>5}"
    lines = [head + "".join(f"  {m:>17}" for m in METHODS)]
    for key, g in summary.groupby(list(CLASS_COLUMNS), sort=False):
        shape, surface, circ = key
        line = f"{shape:<10} {surface:<7} {circ:>7g} {g['d_h_mean'].iloc[0]:>5.2f}"
        for method in METHODS:
            r = g[g["method"] == method]
            n = int(r["n"].iloc[0]) if len(r) else 0
            cell = f"{int(r['n_success'].iloc[0])}/{n} ({r['success_rate'].iloc[0]:.0%})" if n \
                else "-"
            line += f"  {cell:>17}"
        lines.append(line)
    tot = summary.groupby("method", sort=False)[["n", "n_success", "n_error"]].sum()
    parts = []
    for method in METHODS:
        if method in tot.index:
            n, k, e = (int(tot.loc[method, c]) for c in ("n", "n_success", "n_error"))
            parts.append(f"{method} {k}/{n} ({k / n:.0%})" if n else f"{method} -")
            parts[-1] += f", {e} error" if e else ""
    lines.append("total: " + "; ".join(parts))
    return "\n".join(lines)


def format_outcomes(outcomes: pd.DataFrame, /) -> str:
    """One line per method: how its runs ended (outcome label: count)."""
    from scalegrasp.compare import METHODS, OUTCOME_LABELS

    lines = []
    for method in METHODS:
        g = outcomes[outcomes["method"] == method]
        if g.empty:
            continue
        tot = g.groupby("outcome_label")["n"].sum()
        cells = [f"{k} {int(tot[k])}" for k in OUTCOME_LABELS if k in tot.index]
        lines.append(f"{method}: " + ", ".join(cells))
    return "\n".join(lines)


def run(args: argparse.Namespace) -> int:
    from scalegrasp.compare import CompareOptions, compare
    from scalegrasp.errors import ScalegraspError
    from transfer.presets import hand_from_arg

    if isinstance(args.workers, bool) or args.workers < 1:
        raise ScalegraspError(f"--workers must be an integer >= 1, got {args.workers!r}")
    hand = hand_from_arg(args.hand)
    observed = None
    if args.strategy is not None:
        from scalegrasp.derive import read_strategy

        observed = read_strategy(args.strategy)
    methods = tuple(m.strip() for m in str(args.methods).split(",") if m.strip())
    bad = [m for m in methods if m not in METHODS_DEFAULT]
    if bad or not methods:
        raise ScalegraspError(f"--methods: unknown method(s) {bad or [args.methods]}; valid: "
                              f"{', '.join(METHODS_DEFAULT)}")
    res = compare(args.results, args.out, hand=hand, workers=args.workers,
                  max_trials_per_class=args.max_trials_per_class,
                  options=CompareOptions(max_sim_s=args.max_sim_s, methods=methods,
                                         contact_aware=not args.no_contact_aware),
                  progress=not args.no_progress, observed=observed,
                  derive=not args.default_strategy)
    print(format_summary(res.summary))
    print(format_outcomes(res.outcomes))
    runs = res.comparison
    print(f"compare: {len(runs)} runs in {res.wall_s:.1f} s (mean {runs['wall_s'].mean():.2f} s "
          f"per run); outputs in {args.out}")
    return 0
