"""``scalegrasp replay``: execute a grasp plan (``scalegrasp plan ... --out plan.json``) on the
simulated hand through the GGS / flow-diagram executors and write a result JSON.

With ``--strategy strategy.json`` (``scalegrasp transfer``) the plan's object is re-planned for the
plan's hand with that observed strategy (:func:`transfer.plan.make_plan` ``observed=``), keeping
the plan's torque, approach and dither parameters; the re-planned plan is what runs, and the
result records ``strategy`` (the file) and ``replanned_strategies``."""

from __future__ import annotations

import argparse
from typing import Any

NAME = "replay"
HELP = "execute a plan JSON on the MuJoCo hand (GGS, then the strategy flow diagram) -> result JSON"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("plan", help="plan .json written by `scalegrasp plan`")
    parser.add_argument("--mode", default="auto", choices=("auto", "ggs", "flow"),
                        help="auto: GGS choice then the flow diagram on failure; "
                        "ggs: GGS only; flow: flow diagram only")
    parser.add_argument("--max-sim-s", type=float, default=60.0,
                        help="simulated-time limit [s]")
    parser.add_argument("--tau-norm", type=float, nargs="+", default=None, metavar="T",
                        help="override the plan's normalised torques tau_j/(m_B g l_j)")
    parser.add_argument("--strategy", default=None,
                        help="strategy JSON from `scalegrasp transfer`: re-plan the plan's object "
                        "with it before running")
    parser.add_argument("--video", default=None,
                        help="write a headless video of the run (.mp4: H.264; .avi: MJPEG; "
                        "needs MUJOCO_GL=egl or osmesa; default: no video)")
    parser.add_argument("--out", required=True, help="result .json file")


def run(args: argparse.Namespace) -> int:
    if args.video:
        from robot.render import prepare_gl

        prepare_gl()  # before mujoco is imported
    from robot.replay import ReplayOptions, load_plan, replay
    from scalegrasp_common.io import write_json
    from scalegrasp_common.provenance import provenance

    plan = load_plan(args.plan)
    if args.strategy:
        from scalegrasp.derive import read_strategy
        from transfer.plan import make_plan

        observed = read_strategy(args.strategy)
        plan = make_plan(plan.column, plan.hand, torque_norm=plan.torque.normalized,
                         approach=plan.approach, dither=plan.dither, observed=observed)
    options = ReplayOptions(
        max_sim_s=args.max_sim_s,
        mode=args.mode,
        tau_norm=None if args.tau_norm is None else tuple(args.tau_norm),
    )
    if args.video:
        from robot.render import video_settings

        with video_settings(progress=True):
            result = replay(plan, options=options, video_path=args.video)
    else:
        result = replay(plan, options=options)
    result["plan"] = str(args.plan)
    if args.strategy:
        result["strategy_file"] = str(args.strategy)
        result["replanned_strategies"] = list(plan.strategy_names)
    result["provenance"] = provenance(command="scalegrasp replay")
    write_json(args.out, result)
    print(summary_line(plan, result, args.out, video=args.video))
    return 0


def summary_line(plan: Any, result: dict[str, Any], out: str, /, *,
                 video: str | None = None) -> str:
    """``replay: <shape> H=<h> mm -> <strategy>: <outcome line>, <out>[, video <video>]``."""
    from scalegrasp.outcomes import outcome_line

    strategy = result.get("strategy") or "no strategy"
    text = (f"replay: {plan.column.shape} H={plan.column.h_object_mm:g} mm -> {strategy}: "
            f"{outcome_line(result)}, {out}")
    return text + (f", video {video}" if video else "")
