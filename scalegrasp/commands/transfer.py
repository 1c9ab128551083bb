"""``scalegrasp transfer``: analyze output -> robot strategy parameters (JSON), with the evidence.

The strategy replaces the thesis defaults in ``scalegrasp plan --strategy`` and
``scalegrasp replay --strategy`` (see :mod:`scalegrasp.derive` for what is derived and how).
The strategy reader accepts only the strategy's own keys, so the versions that produced it go to
the sidecar ``<out>.provenance.json``.
"""

from __future__ import annotations

import argparse
from pathlib import Path

NAME = "transfer"
HELP = ("derive robot strategy parameters (guide-line boundaries, SPCM ramp, initial adjustment) "
        "from an analyze output folder -> strategy JSON")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("results", type=Path, help="folder written by `scalegrasp analyze --out`")
    parser.add_argument("--hand", default=None, metavar="NAME|TOML",
                        help="hand: preset (thesis, thesis-ch2) or preset TOML (default: thesis); "
                        "gives the "
                        "robot-specific boundary pi D_tip / L_r")
    parser.add_argument("--regrasp-boundary", choices=("robot_tip", "observed"),
                        default="robot_tip",
                        help="robot group-C boundary: robot_tip = pi D_tip / L_r (as in the "
                        "thesis) or observed = the human regrasping boundary")
    parser.add_argument("--min-trials", type=int, default=3,
                        help="fewest trials on each side of a boundary / per shape, surface")
    parser.add_argument("--seed", type=int, default=0, help="bootstrap seed")
    parser.add_argument("--out", required=True, type=Path, help="output strategy .json")


def run(args: argparse.Namespace) -> int:
    from scalegrasp.derive import DeriveOptions, derive_strategy, summary_lines
    from scalegrasp_common.io import write_text
    from scalegrasp_common.provenance import write_sidecar
    from transfer.presets import hand_from_arg

    if args.out.suffix.lower() != ".json":
        from scalegrasp.errors import ScalegraspError

        raise ScalegraspError(f"--out must end in .json, got {str(args.out)!r}")
    hand = hand_from_arg(args.hand)
    options = DeriveOptions(min_per_side=args.min_trials, min_dam_trials=args.min_trials,
                            seed=args.seed, regrasp_boundary=args.regrasp_boundary)
    strategy = derive_strategy(args.results, hand, options=options)
    write_text(args.out, strategy.to_json() + "\n")
    write_sidecar(args.out, command="scalegrasp transfer")
    print(f"transfer: {strategy.evidence['n_ok_trials']} ok trials in {str(args.results)!r}")
    for line in summary_lines(strategy, hand):
        print(f"  {line}")
    for note in strategy.notes:
        print(f"  - {note}")
    print(f"strategy written to {str(args.out)!r}")
    return 0
