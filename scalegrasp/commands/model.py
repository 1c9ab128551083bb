"""``scalegrasp model export``: write the MuJoCo scene (MJCF) of the hand and an object."""

from __future__ import annotations

import argparse

NAME = "model"
HELP = "MuJoCo scene of the hand and an object (model export --shape ... --out scene.xml)"


def add_object_arguments(parser: argparse.ArgumentParser) -> None:
    """The object options shared by ``model export`` and ``simulate``."""
    parser.add_argument(
        "--shape", required=True, help="circle | triangle | rectangle | square | hexagon"
    )
    parser.add_argument("--h-object-mm", type=float, required=True, help="object height H [mm]")
    parser.add_argument(
        "--mu", type=float, required=True, help="friction finger-object (tan alpha)"
    )
    parser.add_argument("--mass-kg", type=float, default=0.04, help="object mass [kg] (0.04)")
    parser.add_argument("--length-mm", type=float, default=100.0, help="object length [mm] (100)")


def add_hand_argument(parser: argparse.ArgumentParser, /, *, default: str = "thesis") -> None:
    """``--hand``: a preset name or a hand preset TOML file
    (:func:`transfer.presets.hand_from_arg`)."""
    parser.add_argument(
        "--hand", default=None, metavar="NAME|TOML",
        help=f"hand: preset `thesis` (Ch. 4/5 model, D_tip 10 mm), `thesis-ch2` (Ch. 2 hand, "
        f"D_tip 6 mm, see docs/robot-reproduction.md) or a hand preset .toml ({default})",
    )


def make_column(args: argparse.Namespace):  # noqa: ANN201 - transfer.Column (heavy import)
    from transfer.column import Column, section_from_height

    section = section_from_height(args.shape, args.h_object_mm)
    return Column.from_mu(section, args.mu, mass_kg=args.mass_kg, length_mm=args.length_mm)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    sub = parser.add_subparsers(dest="model_action", metavar="ACTION")
    sub.required = True
    exp = sub.add_parser("export", help="write the scene MJCF", description="write the scene MJCF")
    add_object_arguments(exp)
    add_hand_argument(exp)
    exp.add_argument("--timestep-s", type=float, default=0.001, help="integration step [s]")
    exp.add_argument("--out", required=True, help="output .xml file")


def run(args: argparse.Namespace) -> int:
    from robot.model import ModelOptions, build_mjcf
    from scalegrasp_common.io import write_text
    from transfer.presets import hand_from_arg

    column = make_column(args)
    write_text(
        args.out, build_mjcf(hand_from_arg(args.hand), column,
                             ModelOptions(timestep_s=args.timestep_s))
    )
    return 0
