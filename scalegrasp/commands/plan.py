"""``scalegrasp plan``: object + hand -> a robot grasp plan (JSON)."""

from __future__ import annotations

import argparse
from pathlib import Path

NAME = "plan"
HELP = "plan the grasp of a column object (guide-line group, GGS + fallback strategies, parameters)"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--shape", required=True,
                        help="cross-section: circle, triangle, rectangle, square, hexagon")
    parser.add_argument("--h-object-mm", required=True, type=float,
                        help="object height on the table H_object [mm]")
    parser.add_argument("--mu", required=True, type=float,
                        help="friction coefficient finger-object mu = tan(alpha) (> 0)")
    parser.add_argument("--mass-kg", type=float, default=0.04, help="object mass [kg] (0.04)")
    parser.add_argument("--length-mm", type=float, default=100.0, help="object length [mm] (100)")
    parser.add_argument("--hand", default=None, metavar="NAME|TOML",
                        help="hand: preset (thesis, thesis-ch2) or preset TOML (default: thesis)")
    parser.add_argument("--margin", type=float, default=0.1,
                        help="SPCM margin inside the lift region, fraction of the map (0.1)")
    parser.add_argument("--strategy", type=Path, default=None,
                        help="strategy JSON from `scalegrasp transfer`: its observed boundaries, "
                        "SPCM ramp and initial-adjustment shapes replace the thesis defaults")
    parser.add_argument("--out", required=True, type=Path, help="output plan JSON")


def run(args: argparse.Namespace) -> int:
    import json
    import logging

    from scalegrasp_common.io import write_text
    from transfer.column import Column, section_from_height
    from transfer.plan import make_plan
    from transfer.presets import hand_from_arg

    observed = None
    if args.strategy is not None:
        from scalegrasp.derive import read_strategy

        observed = read_strategy(args.strategy)
    hand = hand_from_arg(args.hand)
    section = section_from_height(args.shape, args.h_object_mm)
    column = Column.from_mu(section, args.mu, mass_kg=args.mass_kg, length_mm=args.length_mm)
    plan = make_plan(column, hand, margin=args.margin, observed=observed)
    write_text(args.out, plan.to_json() + "\n")
    logging.getLogger(__name__).info(
        "plan: %s -> %s", plan.guideline.label, json.dumps(plan.strategy_names)
    )
    return 0
