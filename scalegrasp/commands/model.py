"""``scalegrasp model export``: write the MuJoCo scene (MJCF) of the hand and an object.

Open the exported scene in MuJoCo's viewer with ``python -m mujoco.viewer --mjcf scene.xml``.
"""

from __future__ import annotations

import argparse

from scalegrasp.cli import add_shape_argument

NAME = "model"
HELP = "MuJoCo scene of the hand and an object (model export --shape ... --out scene.xml)"

VIEWER_COMMAND = "python -m mujoco.viewer --mjcf {path}"
"""MuJoCo's interactive viewer (``mujoco.viewer``), opening an exported scene."""


def add_object_arguments(parser: argparse.ArgumentParser) -> None:
    """The object options shared by ``model export`` and ``simulate``."""
    add_shape_argument(parser, required=True)
    parser.add_argument("--h-object-mm", type=float, required=True, help="object height H [mm]")
    parser.add_argument(
        "--mu", type=float, required=True, help="friction finger-object (tan alpha)"
    )
    parser.add_argument("--mass-kg", type=float, default=0.04, help="object mass [kg]")
    parser.add_argument("--length-mm", type=float, default=100.0, help="object length [mm]")


def add_hand_argument(parser: argparse.ArgumentParser, /, *, default: str = "thesis") -> None:
    """``--hand``: a preset name or a hand preset TOML file
    (:func:`transfer.presets.hand_from_arg`)."""
    parser.add_argument(
        "--hand", default=None, metavar="NAME|TOML",
        help=f"hand: preset `thesis` (Ch. 4/5 model, D_tip 10 mm), `thesis-ch2` (Ch. 2 hand, "
        f"D_tip 6 mm, see docs/robot-reproduction.md) or a hand preset .toml "
        f"(default: {default})",
    )


def make_column(args: argparse.Namespace):  # noqa: ANN201 - transfer.Column (heavy import)
    from transfer.column import Column, section_from_height

    section = section_from_height(args.shape, args.h_object_mm)
    return Column.from_mu(section, args.mu, mass_kg=args.mass_kg, length_mm=args.length_mm)


def object_text(args: argparse.Namespace, /) -> str:
    """``circle H 20 mm, mu 0.3, 0.04 kg`` for summary lines."""
    return f"{args.shape} H {args.h_object_mm:g} mm, mu {args.mu:g}, {args.mass_kg:g} kg"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    sub = parser.add_subparsers(dest="model_action", metavar="ACTION")
    sub.required = True
    exp = sub.add_parser("export", help="write the scene MJCF",
                         description="write the scene MJCF; view it with "
                         + VIEWER_COMMAND.format(path="scene.xml"))
    add_object_arguments(exp)
    add_hand_argument(exp)
    exp.add_argument("--timestep-s", type=float, default=0.001, help="integration step [s]")
    exp.add_argument("--out", required=True, help="output .xml file")


def _provenance_comment() -> str:
    """An XML comment naming the versions that wrote the scene (the scene is a result too)."""
    from scalegrasp_common.provenance import versions

    text = ", ".join(f"{k} {v}" for k, v in versions().items() if v is not None)
    return f"<!-- written by scalegrasp model export: {text} -->"


def run(args: argparse.Namespace) -> int:
    from robot.model import ModelOptions, build_mjcf
    from scalegrasp_common.io import write_text
    from transfer.presets import hand_from_arg

    column = make_column(args)
    hand = hand_from_arg(args.hand)
    mjcf = build_mjcf(hand, column, ModelOptions(timestep_s=args.timestep_s))
    write_text(args.out, f"{_provenance_comment()}\n{mjcf}")
    print(f"model export: {object_text(args)}, hand {hand.name} (D_tip {hand.d_tip_mm:g} mm) "
          f"-> {args.out} (view: {VIEWER_COMMAND.format(path=args.out)})")
    return 0
