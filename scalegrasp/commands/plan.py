"""``scalegrasp plan``: object + hand -> a robot grasp plan (JSON).

Prints one line: the object, the guide-line group and the strategies in the order they will be
tried, e.g. ``plan: circle H 20 mm, mu 0.3, 0.04 kg, hand thesis: group B1/D1 -> dam, sliding ->
plan.json``. The plan JSON records the versions that produced it (``"provenance"``; the plan
reader ignores it).
"""

from __future__ import annotations

import argparse
from pathlib import Path

from scalegrasp.cli import add_shape_argument

NAME = "plan"
HELP = "plan the grasp of a column object (guide-line group, GGS + fallback strategies, parameters)"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_shape_argument(parser, required=True)
    parser.add_argument("--h-object-mm", required=True, type=float,
                        help="object height on the table H_object [mm]")
    parser.add_argument("--mu", required=True, type=float,
                        help="friction coefficient finger-object mu = tan(alpha) (> 0)")
    parser.add_argument("--mass-kg", type=float, default=0.04, help="object mass [kg]")
    parser.add_argument("--length-mm", type=float, default=100.0, help="object length [mm]")
    parser.add_argument("--hand", default=None, metavar="NAME|TOML",
                        help="hand: preset (thesis, thesis-ch2) or preset TOML (default: thesis)")
    parser.add_argument("--margin", type=float, default=0.1,
                        help="SPCM margin inside the lift region, fraction of the map")
    parser.add_argument("--strategy", type=Path, default=None,
                        help="strategy JSON from `scalegrasp transfer`: its observed boundaries, "
                        "SPCM ramp and initial-adjustment shapes replace the thesis defaults "
                        "(default: the thesis defaults)")
    parser.add_argument("--out", required=True, type=Path, help="output plan JSON")


def run(args: argparse.Namespace) -> int:
    import json

    from scalegrasp.commands.model import object_text
    from scalegrasp_common.io import write_text
    from scalegrasp_common.provenance import provenance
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
    data = plan.to_dict()
    data["provenance"] = provenance(command="scalegrasp plan")
    write_text(args.out, json.dumps(data, indent=2) + "\n")
    with_strategy = f" (with {args.strategy})" if args.strategy is not None else ""
    print(f"plan: {object_text(args)}, hand {hand.name}{with_strategy}: group "
          f"{plan.guideline.label} -> {', '.join(plan.strategy_names)} -> {args.out}")
    return 0
