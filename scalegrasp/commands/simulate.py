"""``scalegrasp simulate``: run one grasp strategy on the simulated hand and write a result JSON.

Prints one line: the strategy, whether the grasp succeeded, the outcome class of the success
judgement (:mod:`robot.success`) and what it means, e.g. ``simulate: sliding grasp: failed
(fingertip): the object was lifted but stayed on the fingertips, not enveloped; I_a 0.53, I_b
2.10 -> result.json``. Exit status 0 means the run completed and was judged (a failed grasp is a
result); 2 is a usage or user error. The result JSON records the versions that produced it
(``"provenance"``).
"""

from __future__ import annotations

import argparse

from typing import Any

from scalegrasp.commands.model import (
    add_hand_argument,
    add_object_arguments,
    make_column,
    object_text,
)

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
        help="normalised torques tau_j/(m_B g l_j) for joints 1, 2[, 3] (default: 2 1.5; "
        "regrasping grasps 20 10 10)",
    )
    parser.add_argument(
        "--k-theta-Nm-per-rad",
        type=float,
        default=None,
        help="dam: compliant-joint stiffness k_theta [N m/rad] (default: 0.1)",
    )
    parser.add_argument(
        "--delta-theta-p-deg",
        type=float,
        default=None,
        help="dam: position-joint displacement delta_theta_p [deg] (default: 65)",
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
    from scalegrasp_common.provenance import provenance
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
    out["provenance"] = provenance(command="scalegrasp simulate")
    write_json(args.out, out)
    print(f"simulate: {object_text(args)}, hand {hand.name}: {verdict(out, args.max_sim_s)} "
          f"-> {args.out}")
    return 0


OUTCOME_MEANINGS: dict[str, str] = {
    "enveloped": "the object was lifted and is held enveloped by the links (eq. 2.1)",
    "fingertip": "the object was lifted but stayed on the fingertips, not enveloped",
    "dropped": "the object left the table but fell out of the hand",
    "on_table": "the object never left the table",
    "unknown": "the simulation diverged, nothing to judge",
}
"""What each outcome class of :data:`robot.success.OUTCOMES` (and ``unknown``) means."""


def _index_text(result: dict[str, Any]) -> str:
    import math

    parts = [f"{k} {result[k]:.2f}" for k in ("I_a", "I_b")
             if isinstance(result.get(k), float) and math.isfinite(result[k])]
    return f"; {', '.join(parts)}" if parts else ""


def verdict(result: dict[str, Any], max_sim_s: float, /) -> str:
    """``sliding grasp: failed (fingertip): <what that means>; I_a 0.53, I_b 2.10``.

    Args:
        result: :meth:`robot.simulate.SimulationResult.to_dict` output.
        max_sim_s: The simulated-time limit of the run [s] (named for a timeout).
    """
    name = f"{result['strategy']} grasp"
    outcome = result["outcome"]
    meaning = OUTCOME_MEANINGS.get(outcome, outcome)
    if result["status"] == "timeout":
        return (f"{name}: failed (timeout): the strategy did not finish within --max-sim-s "
                f"{max_sim_s:g} s; at the limit {meaning}")
    if result["status"] == "unstable":
        why = f": {result['message']}" if result.get("message") else ""
        return f"{name}: failed (unstable): the simulation diverged{why}"
    if result["success"]:
        return f"{name}: succeeded ({outcome}): {meaning}{_index_text(result)}"
    return f"{name}: failed ({outcome}): {meaning}{_index_text(result)}"
