"""``scalegrasp sweep``: parameter sweeps on the simulated hand (CSV + figure).

* ``sweep torque-map``: success map over normalised torques (Fig. 2.15, 2.16);
* ``sweep spcm``: DAM-by-SPCM lift map over k_theta x delta_theta_p (Fig. 4.9);
* ``sweep objects``: DAM / GGS over shapes, sizes and surfaces (Fig. 5.1, 5.5).

Cells run in worker processes through :func:`scalegrasp.batch.run_tasks` (``--workers``, default
the number of CPUs) with a progress bar on stderr; the CSV is the same whatever the number of
workers, and ``<csv>.provenance.json`` beside it records the versions that produced it. Each kind
prints one summary line on stdout, e.g. ``sweep torque-map (sliding, circle H 32 mm, mu 0.7, hand
thesis-ch2): K / 144 cells grasped -> m.csv, m.png`` (K: cells whose grasp succeeded).
"""

from __future__ import annotations

import argparse
import os
from collections.abc import Callable
from typing import Any

from scalegrasp.cli import add_shape_argument, int_at_least
from scalegrasp.cluster import add_scheduler_argument
from scalegrasp.commands.model import add_hand_argument
from scalegrasp.errors import ScalegraspError

NAME = "sweep"
HELP = "parameter sweeps on the simulated hand: torque-map | spcm | objects -> CSV + figure"


def _common(p: argparse.ArgumentParser) -> None:
    p.add_argument("--workers", type=int_at_least(1), default=None,
                   help="worker processes (default: number of CPUs)")
    p.add_argument("--max-sim-s", type=float, default=None,
                   help="simulated-time limit per cell [s] (default: 15 for torque-map and "
                   "spcm, 40 for objects)")
    p.add_argument("--timestep-s", type=float, default=None,
                   help="integration step [s] (default: 0.001; e.g. 0.0005 to check convergence)")
    p.add_argument("--csv", required=True, help="output CSV (one row per cell)")
    p.add_argument("--out", required=True, help="output figure (.png)")
    p.add_argument("--no-progress", action="store_true", help="hide the progress bar")
    add_scheduler_argument(p)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    sub = parser.add_subparsers(dest="sweep_kind", metavar="KIND")
    sub.required = True
    tm = sub.add_parser("torque-map", help="success map over normalised torques (Fig. 2.15/2.16)",
                        description="success map over normalised torques (Fig. 2.15/2.16)")
    add_shape_argument(tm, default="circle")
    tm.add_argument("--h-object-mm", type=float, default=32.0, help="object height H [mm]")
    tm.add_argument("--mu", type=float, default=0.7, help="friction finger-object")
    tm.add_argument("--mass-kg", type=float, default=0.04, help="object mass [kg]")
    tm.add_argument("--strategy", default="sliding", help="sliding | rolling")
    tm.add_argument("--grid", type=int_at_least(1), default=12, help="cells per axis")
    add_hand_argument(tm, default="thesis-ch2")
    tm.add_argument("--tau-max", type=float, default=6.0, help="largest normalised torque")
    _common(tm)
    sp = sub.add_parser("spcm", help="DAM lift map over k_theta x delta_theta_p (Fig. 4.9)",
                        description="DAM lift map over k_theta x delta_theta_p (Fig. 4.9)")
    sp.add_argument("--alpha-deg", type=float, default=5.0, help="friction angle [deg]")
    sp.add_argument("--h-object-mm", type=float, default=20.0, help="cylinder diameter [mm]")
    sp.add_argument("--mass-kg", type=float, default=0.04, help="object mass [kg]")
    sp.add_argument("--grid", type=int_at_least(1), default=8, help="cells per axis")
    sp.add_argument("--k-theta", type=float, nargs="+", default=None, metavar="K",
                    help="explicit k_theta values [N m/rad] (default: log grid 0.01..10)")
    sp.add_argument("--delta-theta-p", type=float, nargs="+", default=None, metavar="D",
                    help="explicit delta_theta_p values [deg] (default: 5..65)")
    _common(sp)
    ob = sub.add_parser("objects", help="DAM / GGS over shapes, sizes, surfaces (Fig. 5.1/5.5)",
                        description="DAM / GGS over shapes, sizes, surfaces (Fig. 5.1/5.5)")
    ob.add_argument("--strategy", required=True, help="dam | ggs")
    add_shape_argument(ob, flag="--shapes", nargs="+", what="cross-sections",
                       note="default: circle hexagon rectangle triangle")
    ob.add_argument("--d-obj", type=float, nargs="+", default=None, metavar="D",
                    help="sizes H_object / D_tip (default: 0.8 1.2 1.6 2.4 3.2)")
    ob.add_argument("--surfaces", nargs="+", default=None, metavar="SURFACE",
                    help="paper (mu 0.4) | rubber (mu 1.2) (default: both)")
    ob.add_argument("--mass-kg", type=float, default=0.04, help="object mass [kg]")
    ob.add_argument("--k-theta-Nm-per-rad", type=float, default=None, metavar="K",
                    help="SPCM k_theta for every cell [N m/rad] (default: the plan's, per object)")
    ob.add_argument("--delta-theta-p-deg", type=float, default=None, metavar="D",
                    help="SPCM ramp amplitude for every cell [deg] (default: the plan's, per "
                         "object; the thesis' experiment turns 15 -> 80 deg: 65)")
    _common(ob)


def _map_fn(
    args: argparse.Namespace, executor: Any = None
) -> Callable[[Callable[[Any], Any], list], list]:
    from scalegrasp.batch import run_tasks

    workers = (os.cpu_count() or 1) if args.workers is None else args.workers
    if isinstance(workers, bool) or workers < 1:
        raise ScalegraspError(f"--workers must be an integer >= 1, got {args.workers!r}")

    def map_fn(fn: Callable[[Any], Any], items: list) -> list:
        return run_tasks(fn, items, workers=workers, desc=f"sweep {args.sweep_kind}",
                         progress=not args.no_progress, executor=executor)

    return map_fn


def _sim_kw(args: argparse.Namespace) -> dict[str, float]:
    kw = {} if args.max_sim_s is None else {"max_sim_s": args.max_sim_s}
    if args.timestep_s is not None:
        kw["timestep_s"] = args.timestep_s
    return kw


def _objects_title(args: argparse.Namespace) -> str | None:
    """Figure title naming an SPCM override (None: the plot's default title)."""
    parts = [f"{name} = {v:g} {unit}" for name, v, unit in (
        ("k_theta", args.k_theta_Nm_per_rad, "N m/rad"),
        ("delta_theta_p", args.delta_theta_p_deg, "deg")) if v is not None]
    if not parts:
        return None
    return f"{args.strategy.upper()}, SPCM {', '.join(parts)} in every cell"


def _objects_summary(strategy: str, frame: Any) -> str:
    """One line: cells grasped, and for the DAM how many agree with Fig. 5.1's stated limits."""
    from robot.sweeps.objects import fig51_agreement

    line = f"sweep objects ({strategy}): {int(frame['success'].sum())} / {len(frame)} grasped"
    if strategy == "dam" and len(frame):
        hits, n = fig51_agreement(frame)
        line += f"; {hits} / {n} cells as Fig. 5.1 states"
    return line


def _count(frame: Any, column: str) -> int:
    """Cells with a true ``column`` (0 when the sweep has no such column)."""
    return int(frame[column].astype(bool).sum()) if column in frame else 0


def _written(args: argparse.Namespace) -> str:
    return f"-> {args.csv}, {args.out}"


def run(args: argparse.Namespace) -> int:
    from scalegrasp.cluster import executor_for

    with executor_for(args.scheduler) as executor:
        return _run(args, _map_fn(args, executor))


def _run(args: argparse.Namespace, map_fn: Callable[[Callable[[Any], Any], list], list]) -> int:
    from robot.sweeps.common import SweepError
    from scalegrasp_common.io import write_csv, write_with
    from scalegrasp_common.provenance import write_sidecar

    try:
        if args.sweep_kind == "torque-map":
            from robot.sweeps.torque_map import plot_torque_map, torque_map
            from transfer.presets import hand_from_arg

            hand = hand_from_arg(args.hand, default="thesis-ch2")
            frame = torque_map(
                hand=hand, shape=args.shape, h_object_mm=args.h_object_mm, mu=args.mu,
                mass_kg=args.mass_kg,
                strategy=args.strategy, grid=args.grid, tau_max=args.tau_max, map_fn=map_fn,
                **_sim_kw(args),
            )
            title = (f"{args.strategy}, {args.shape} H = {args.h_object_mm:g} mm, "
                     f"mu = {args.mu:g}, hand {hand.name} (D_tip {hand.d_tip_mm:g} mm)")
            write_csv(args.csv, frame)
            write_sidecar(args.csv, command="scalegrasp sweep torque-map")
            write_with(args.out, lambda p: plot_torque_map(frame, p, title=title))
            print(f"sweep torque-map ({args.strategy}, {args.shape} H {args.h_object_mm:g} mm, "
                  f"mu {args.mu:g}, hand {hand.name}): {_count(frame, 'success')} / {len(frame)} "
                  f"cells grasped {_written(args)}")
        elif args.sweep_kind == "spcm":
            from robot.sweeps.spcm import plot_spcm_map, spcm_map

            frame = spcm_map(
                alpha_deg=args.alpha_deg, h_object_mm=args.h_object_mm, mass_kg=args.mass_kg,
                k_theta_Nm_per_rad=args.k_theta, delta_theta_p_deg=args.delta_theta_p,
                grid=args.grid, map_fn=map_fn, **_sim_kw(args),
            )
            write_csv(args.csv, frame)
            write_sidecar(args.csv, command="scalegrasp sweep spcm")
            write_with(args.out, lambda p: plot_spcm_map(
                frame, p, alpha_deg=args.alpha_deg, h_object_mm=args.h_object_mm,
                mass_kg=args.mass_kg))
            print(f"sweep spcm (alpha {args.alpha_deg:g} deg, H {args.h_object_mm:g} mm): "
                  f"{_count(frame, 'lifted')} / {len(frame)} cells lifted by the DAM, "
                  f"{_count(frame, 'success')} grasped {_written(args)}")
        else:
            try:
                from robot.sweeps.objects import objects_sweep, plot_objects
            except ImportError as exc:
                raise ScalegraspError(
                    f"`sweep objects` needs robot.sweeps.objects, which is not available ({exc})"
                ) from exc
            grid = {k: tuple(v) for k, v in (("shapes", args.shapes), ("d_obj", args.d_obj),
                                              ("surfaces", args.surfaces)) if v is not None}
            frame = objects_sweep(
                args.strategy, map_fn=map_fn, mass_kg=args.mass_kg,
                k_theta_Nm_per_rad=args.k_theta_Nm_per_rad,
                delta_theta_p_deg=args.delta_theta_p_deg, **grid, **_sim_kw(args))
            write_csv(args.csv, frame)
            write_sidecar(args.csv, command="scalegrasp sweep objects")
            write_with(args.out, lambda p: plot_objects(frame, p, title=_objects_title(args)))
            print(f"{_objects_summary(args.strategy, frame)} {_written(args)}")
    except SweepError as exc:
        raise ScalegraspError(str(exc)) from exc
    return 0
