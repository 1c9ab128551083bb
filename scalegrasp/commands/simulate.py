"""``scalegrasp simulate``: run one grasp strategy on the simulated hand and write a result JSON."""

from __future__ import annotations

import argparse

from scalegrasp.commands.model import add_hand_argument, add_object_arguments, make_column

NAME = "simulate"
HELP = "run one grasp strategy on the MuJoCo hand (see --strategy) -> result JSON"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_object_arguments(parser)
    add_hand_argument(parser)
    parser.add_argument("--strategy", required=True,
                        help="direct | sliding | rolling | dam | regrasping | regrasping_rolling")
    parser.add_argument(
        "--tau-norm",
        type=float,
        nargs="+",
        default=None,
        metavar="T",
        help="normalised torques tau_j/(m_B g l_j) for joints 1, 2[, 3] (2.0 1.5)",
    )
    parser.add_argument(
        "--k-theta-Nm-per-rad",
        type=float,
        default=None,
        help="dam: compliant-joint stiffness k_theta [N m/rad] (0.1)",
    )
    parser.add_argument(
        "--delta-theta-p-deg",
        type=float,
        default=None,
        help="dam: position-joint displacement delta_theta_p [deg] (65)",
    )
    parser.add_argument("--max-sim-s", type=float, default=20.0, help="simulated-time limit [s]")
    parser.add_argument("--timestep-s", type=float, default=0.001, help="integration step [s]")
    parser.add_argument(
        "--control-period-s", type=float, default=0.005, help="controller period [s]"
    )
    parser.add_argument("--video", default=None, help="write a headless video (.mp4) of the run")
    parser.add_argument("--out", required=True, help="result .json file")


def run(args: argparse.Namespace) -> int:
    if args.video:
        from robot.render import prepare_gl

        prepare_gl()  # before mujoco is imported
    from robot.model import ModelOptions
    from robot.simulate import SimOptions, simulate
    from robot.strategies.registry import make_strategy
    from scalegrasp_common.io import write_json
    from transfer.presets import hand_from_arg

    hand = hand_from_arg(args.hand)
    column = make_column(args)
    strategy = make_strategy(
        args.strategy,
        column,
        tau_norm=args.tau_norm,
        k_theta_Nm_per_rad=args.k_theta_Nm_per_rad,
        delta_theta_p_deg=args.delta_theta_p_deg,
    )
    options = SimOptions(
        max_sim_s=args.max_sim_s,
        control_period_s=args.control_period_s,
        model=ModelOptions(timestep_s=args.timestep_s),
    )
    result = simulate(hand, column, strategy, options=options, video_path=args.video)
    out = result.to_dict()
    out["object"] = {
        "shape": args.shape,
        "h_object_mm": args.h_object_mm,
        "mu": args.mu,
        "mass_kg": args.mass_kg,
        "length_mm": args.length_mm,
    }
    out["hand"] = {"name": hand.name, "d_tip_mm": hand.d_tip_mm}
    write_json(args.out, out)
    return 0
