"""``scalegrasp guideline-map``: the guide-line map (Fig. 2.11, Table 2.1) for a hand, as a figure
and optionally as a table (with a ``<csv>.provenance.json`` sidecar: the versions that wrote it).

Prints one line, e.g. ``guideline-map: hand thesis (D_tip 10 mm), 24 regions over d_robot 0..3
-> gl.png, gl.csv``."""

from __future__ import annotations

import argparse
from pathlib import Path

NAME = "guideline-map"
HELP = "draw the guide-line map (Fig. 2.11) for a hand; optional CSV of its regions"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--out", required=True, type=Path, help="output figure (.png, .pdf, .svg)")
    parser.add_argument("--hand", default=None, metavar="NAME|TOML",
                        help="hand: preset (thesis, thesis-ch2) or preset TOML (default: thesis)")
    parser.add_argument("--csv", type=Path, default=None, help="also write the regions as CSV")
    parser.add_argument("--d-max", type=float, default=3.0,
                        help="right end of the d_robot axis (> 1)")


def run(args: argparse.Namespace) -> int:
    import pandas as pd

    from scalegrasp.errors import ScalegraspError
    from scalegrasp_common.io import write_csv, write_with
    from scalegrasp_common.provenance import write_sidecar
    from transfer.guideline import map_regions
    from transfer.plots import plot_guideline_map
    from transfer.presets import hand_from_arg

    if not args.d_max > 1.0:
        raise ScalegraspError(f"--d-max must be > 1.0, got {args.d_max}")
    if args.out.suffix.lower() not in (".png", ".pdf", ".svg"):
        raise ScalegraspError(f"--out must end in .png, .pdf or .svg, got {args.out}")
    hand = hand_from_arg(args.hand)
    write_with(args.out, lambda tmp: plot_guideline_map(hand, tmp, d_max=args.d_max))
    regions = map_regions(hand, d_max=args.d_max)
    written = [str(args.out)]
    if args.csv is not None:
        write_csv(args.csv, pd.DataFrame(regions))
        write_sidecar(args.csv, command="scalegrasp guideline-map")
        written.append(str(args.csv))
    print(f"guideline-map: hand {hand.name} (D_tip {hand.d_tip_mm:g} mm), {len(regions)} regions "
          f"over d_robot 0..{args.d_max:g} -> {', '.join(written)}")
    return 0
