"""``scalegrasp plot-trial DIR/<trial_id> --out trial.png``: Fig. 3.2-style panels of one trial
(tip angles, index and thumb joints, object trajectory, object height and rotation with T_a)."""

from __future__ import annotations

import argparse
from pathlib import Path

NAME = "plot-trial"
HELP = "Fig. 3.2-style panels (joint angles, object motion, T_a) of one analysed trial"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("trial_dir", type=Path, metavar="DIR/TRIAL_ID",
                        help="a trial folder written by `scalegrasp analyze`")
    parser.add_argument("--out", type=Path, required=True, metavar="TRIAL.png",
                        help="output figure (.png, .pdf or .svg)")


def run(args: argparse.Namespace) -> int:
    from humanobs.plots import plot_trial

    plot_trial(args.trial_dir, args.out)
    print(f"plot-trial: {args.trial_dir.name} -> {args.out}")
    return 0
