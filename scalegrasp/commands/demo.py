"""``scalegrasp demo [--out DIR]``: the whole path on embedded synthetic data, into one report.

Stages (each prints ``[k/N] ...`` on stderr, long ones show a tqdm bar):

1. synthesise ``--trials`` recordings with ground truth (``DIR/data/``; reused when the seed and
   count are unchanged);
2. analyse them (``DIR/analysis/``; unchanged trials are reused);
3. human figures: classification map, one trial's Fig. 3.2 panels, accuracy vs the ground truth;
4. derive the robot strategy from the analysis (``DIR/transfer/strategy.json``);
5. plan the grasp of every robot object (four shapes x sizes x paper/rubber) with it;
6. transfer figures: guide-line map, SPCM lift map (with the plans' choices marked);
7. replay every plan on the simulated hand (results of unchanged plans are reused), rendering
   one grasp as an H.264 video while it is simulated, and keep a few frames;
8. compare master-slave with strategy transfer (``scalegrasp.compare``, when installed);
9. write ``DIR/index.html`` (:mod:`scalegrasp.report`) and ``DIR/run.json``.

Stages 1 and 3 are in :mod:`scalegrasp.demo_human`, 4-6 in :mod:`scalegrasp.demo_transfer`, 7-8
in :mod:`scalegrasp.demo_robot`. ``run.json`` records the command, the ``provenance`` (versions
of scalegrasp, MuJoCo, numpy, OpenCV, ...) and, per stage, its status, wall time and CPU time
(this process and its finished worker processes). The layout of ``DIR`` is
:class:`scalegrasp.report.Layout`. ``--quick`` makes everything small (for tests).
"""

from __future__ import annotations

import argparse
import contextlib
import logging
import resource
import sys
import time
import traceback
from collections.abc import Iterator
from pathlib import Path
from typing import Any

NAME = "demo"
HELP = ("run the whole path on synthetic recordings (analysis, transfer, simulation, comparison) "
        "and write an HTML report")

N_STAGES = 9

log = logging.getLogger(__name__)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--out", type=Path, default=Path("scalegrasp-demo"), metavar="DIR",
                        help="output folder")
    parser.add_argument("--trials", type=int, default=None, metavar="N",
                        help="number of synthetic trials (default 24; 5 with --quick)")
    parser.add_argument("--seed", type=int, default=0, metavar="S",
                        help="random seed of the synthetic set")
    parser.add_argument("--workers", type=int, default=2, metavar="W",
                        help="worker processes")
    parser.add_argument("--quick", action="store_true",
                        help="small everything: 5 trials, 4 robot objects, coarse maps, "
                             "no rendering (about a minute; for tests and a first look)")
    parser.add_argument("--render", action=argparse.BooleanOptionalAction, default=None,
                        help="render a video of one simulated grasp (default: on, off with "
                             "--quick)")


def _step(i: int, text: str) -> None:
    print(f"[{i}/{N_STAGES}] {text}", file=sys.stderr, flush=True)


def _cpu_s() -> float:
    """CPU time [s] of this process and of its finished children (worker processes)."""
    own = resource.getrusage(resource.RUSAGE_SELF)
    kids = resource.getrusage(resource.RUSAGE_CHILDREN)
    return own.ru_utime + own.ru_stime + kids.ru_utime + kids.ru_stime


class _Stages:
    """Records status, wall and CPU time of every stage (``run.json``'s ``stages``)."""

    def __init__(self) -> None:
        self.rows: list[dict[str, Any]] = []

    @contextlib.contextmanager
    def stage(self, k: int, name: str, text: str, *, optional: bool = False
              ) -> Iterator[dict[str, Any]]:
        _step(k, text)
        row: dict[str, Any] = {"stage": name, "status": "ok", "wall_s": 0.0, "cpu_s": 0.0,
                               "note": ""}
        t0, c0 = time.perf_counter(), _cpu_s()
        try:
            yield row
        except Exception as exc:
            if not optional:
                raise
            row["status"], row["note"] = "error", f"{type(exc).__name__}: {exc}"
            log.warning("demo: stage %s failed: %s", name, row["note"])
            log.debug("%s", traceback.format_exc())
            print(f"    stage {name} failed ({row['note']}); the report says so",
                  file=sys.stderr)
        finally:
            row["wall_s"] = round(time.perf_counter() - t0, 2)
            row["cpu_s"] = round(_cpu_s() - c0, 2)
            self.rows.append(row)


def run(args: argparse.Namespace) -> int:
    from robot.render import prepare_gl

    prepare_gl()  # before anything imports mujoco
    from humanobs.pipeline import AnalyzeOptions
    from scalegrasp.commands.analyze import analyze_manifest, report_errors
    from scalegrasp.demo_human import human_figures, synthesize_stage
    from scalegrasp.demo_robot import compare_stage, simulate_objects
    from scalegrasp.demo_transfer import (
        derive_stage,
        plans_stage,
        robot_objects,
        transfer_figures,
    )
    from scalegrasp.errors import ScalegraspError
    from scalegrasp.report import Layout, build_report
    from scalegrasp_common.io import write_json
    from scalegrasp_common.provenance import provenance

    quick = bool(args.quick)
    n_trials = args.trials if args.trials is not None else (5 if quick else 24)
    render = (not quick) if args.render is None else bool(args.render)
    if n_trials < 1:
        raise ScalegraspError(f"--trials must be >= 1, got {n_trials}")
    if args.workers < 1:
        raise ScalegraspError(f"--workers must be >= 1, got {args.workers}")
    if args.seed < 0:
        raise ScalegraspError(f"--seed must be >= 0, got {args.seed}")
    out: Path = args.out
    if out.exists() and not out.is_dir():
        raise ScalegraspError(f"--out {out}: exists and is not a folder")
    lay = Layout(out)
    t_start, c_start = time.perf_counter(), _cpu_s()
    prov = provenance(command="scalegrasp demo")
    info: dict[str, Any] = {
        "command": (f"scalegrasp demo --out {out} --trials {n_trials} --seed {args.seed} "
                    f"--workers {args.workers}" + (" --quick" if quick else "")
                    + ("" if render else " --no-render")),
        "seed": args.seed, "trials": n_trials, "quick": quick, "workers": args.workers,
        "started": time.strftime("%Y-%m-%d %H:%M:%S"), "provenance": prov,
        "versions": prov["versions"],
    }
    st = _Stages()
    with st.stage(1, "synthesize", f"synthesising {n_trials} recordings (seed {args.seed})"
                  f" in {lay.data}") as row:
        manifest = synthesize_stage(lay, n_trials, args.seed, row)
    with st.stage(2, "analyze", f"analysing them with {args.workers} worker(s)") as row:
        summary = analyze_manifest(manifest, lay.analysis, AnalyzeOptions(),
                                   workers=args.workers, resume=True)
        report_errors(summary.rows)
        print(summary.line())
        row["note"] = f"{summary.n_ok} ok, {summary.n_error} error, {summary.n_resumed} reused"
    if not summary.n_ok:
        raise ScalegraspError("no trial was analysed without error: nothing to map or transfer "
                              f"(see {lay.trials_csv})")
    with st.stage(3, "human figures", "classification map, trial panels, accuracy"):
        human_figures(lay, summary.rows, info)
    with st.stage(4, "derive", "deriving the robot strategy from the observation",
                  optional=True) as row:
        observed = None
        observed = derive_stage(lay, row)
    objects = robot_objects(quick)
    with st.stage(5, "plan", f"planning {len(objects)} robot objects") as row:
        plans = plans_stage(lay, objects, observed, args.workers)
        row["note"] = f"{len(plans)} of {len(objects)} planned"
    with st.stage(6, "transfer figures", "guide-line map and SPCM lift maps"):
        transfer_figures(lay, objects, plans, observed, quick, info)
    with st.stage(7, "simulate", f"replaying {len(plans)} plans on the simulated hand"
                  + (" (one rendered)" if render else "")) as row:
        simulate_objects(lay, objects, plans, args.workers, render, info, row)
    with st.stage(8, "compare", "master-slave vs strategy transfer", optional=True) as row:
        compare_stage(lay, args.workers, info, row)
    _step(9, f"writing the report {lay.index}")
    info["stages"] = st.rows
    info["total_wall_s"] = round(time.perf_counter() - t_start, 1)
    info["total_cpu_s"] = round(_cpu_s() - c_start, 1)
    write_json(lay.run_json, info)
    build_report(lay, info)
    print(f"demo: done in {info['total_wall_s']:.0f} s ({info['total_cpu_s']:.0f} s CPU); "
          f"open {lay.index} (figures and tables in {out})")
    return 0
