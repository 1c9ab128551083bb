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


def make_column(args: argparse.Namespace):  # noqa: ANN201 - transfer.Column (heavy import)
    from transfer.column import Column, section_from_height

    section = section_from_height(args.shape, args.h_object_mm)
    return Column.from_mu(section, args.mu, mass_kg=args.mass_kg, length_mm=args.length_mm)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    sub = parser.add_subparsers(dest="model_action", metavar="ACTION")
    sub.required = True
    exp = sub.add_parser("export", help="write the scene MJCF", description="write the scene MJCF")
    add_object_arguments(exp)
    exp.add_argument("--timestep-s", type=float, default=0.001, help="integration step [s]")
    exp.add_argument("--out", required=True, help="output .xml file")


def run(args: argparse.Namespace) -> int:
    from robot.model import ModelOptions, build_mjcf
    from scalegrasp.io import write_text
    from transfer.hand import Hand

    column = make_column(args)
    write_text(
        args.out, build_mjcf(Hand.thesis(), column, ModelOptions(timestep_s=args.timestep_s))
    )
    return 0
