"""``scalegrasp demo [--out DIR]``: the whole path on embedded synthetic data, into one report.

Stages (each prints ``[k/N] ...`` on stderr, long ones show a tqdm bar):

1. synthesise ``--trials`` recordings with ground truth (``DIR/data/``; reused when the seed and
   count are unchanged);
2. analyse them (``DIR/analysis/``; unchanged trials are reused);
3. human figures: classification map, one trial's Fig. 3.2 panels, accuracy vs the ground truth;
4. derive the robot strategy from the analysis (``DIR/transfer/strategy.json``);
5. plan the grasp of every robot object (four shapes x sizes x paper/rubber) with it;
6. transfer figures: guide-line map, SPCM lift map (with the plans' choices marked);
7. replay every plan on the simulated hand (results of unchanged plans are reused), render one
   grasp and keep a few frames;
8. compare master-slave with strategy transfer (``scalegrasp.compare``, when installed; stages
   7-8 are in :mod:`scalegrasp.demo_robot`);
9. write ``DIR/index.html`` (:mod:`scalegrasp.report`) and ``DIR/run.json``.

The layout of ``DIR`` is :class:`scalegrasp.report.Layout`. ``--quick`` makes everything small
(for tests). The default run finishes in a few minutes on 2 cores.
"""

from __future__ import annotations

import argparse
import contextlib
import logging
import sys
import time
import traceback
from collections.abc import Iterator
from pathlib import Path
from typing import Any

NAME = "demo"
HELP = ("run the whole path on synthetic recordings (analysis, transfer, simulation, comparison) "
        "and write an HTML report")

ROBOT_SHAPES: tuple[str, ...] = ("circle", "hexagon", "rectangle", "triangle")
ROBOT_D_OBJ: tuple[float, ...] = (1.2, 2.4, 4.0, 6.0, 8.0)
QUICK_SHAPES: tuple[str, ...] = ("circle", "triangle")
QUICK_D_OBJ: tuple[float, ...] = (2.4,)
SURFACES: tuple[str, ...] = ("paper", "rubber")
MASS_KG = 0.04
N_STAGES = 9

log = logging.getLogger(__name__)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--out", type=Path, default=Path("scalegrasp-demo"), metavar="DIR",
                        help="output folder (default ./scalegrasp-demo)")
    parser.add_argument("--trials", type=int, default=None, metavar="N",
                        help="number of synthetic trials (default 24; 5 with --quick)")
    parser.add_argument("--seed", type=int, default=0, metavar="S",
                        help="random seed of the synthetic set (default 0)")
    parser.add_argument("--workers", type=int, default=2, metavar="W",
                        help="worker processes (default 2)")
    parser.add_argument("--quick", action="store_true",
                        help="small everything: 5 trials, 4 robot objects, coarse maps, "
                             "no rendering (for tests)")
    parser.add_argument("--render", action=argparse.BooleanOptionalAction, default=None,
                        help="render frames of one simulated grasp (default: on, off with "
                             "--quick)")


def _step(i: int, text: str) -> None:
    print(f"[{i}/{N_STAGES}] {text}", file=sys.stderr, flush=True)


def pick_trial(rows: tuple[dict[str, Any], ...]) -> dict[str, Any] | None:
    """The first ok row whose pattern is ``dam``, else the first ok row, else None."""
    ok = [r for r in rows if r["status"] == "ok"]
    dam = [r for r in ok if r["pattern"] == "dam"]
    return (dam or ok or [None])[0]


class _Stages:
    """Records status and wall time of every stage (``run.json``'s ``stages``)."""

    def __init__(self) -> None:
        self.rows: list[dict[str, Any]] = []

    @contextlib.contextmanager
    def stage(self, k: int, name: str, text: str, *, optional: bool = False
              ) -> Iterator[dict[str, Any]]:
        _step(k, text)
        row: dict[str, Any] = {"stage": name, "status": "ok", "wall_s": 0.0, "note": ""}
        t0 = time.perf_counter()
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
            self.rows.append(row)


# ------------------------------------------------------------------------------- human side


def _synthesize(lay: Any, n_trials: int, seed: int, row: dict[str, Any]) -> Path:
    import json

    from humanobs.synth import synthesize
    from scalegrasp import __version__
    from scalegrasp_common.io import write_json

    stamp = {"n_trials": n_trials, "seed": seed, "version": __version__}
    try:
        old = json.loads(lay.synth_stamp.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        old = None
    if old == stamp and lay.manifest.is_file():
        import pandas as pd

        videos = pd.read_csv(lay.manifest)["video"]
        if all((lay.data / v).is_file() for v in videos):
            row["status"], row["note"] = "reused", "same seed and trial count"
            return lay.manifest
    from tqdm import tqdm

    with tqdm(total=n_trials, desc="synth", unit="trial", file=sys.stderr) as bar:
        manifest = Path(synthesize(lay.data, n_trials=n_trials, seed=seed,
                                   progress=lambda done, total: bar.update(done - bar.n)))
    write_json(lay.synth_stamp, stamp)
    return manifest


def _human_figures(lay: Any, rows: tuple[dict[str, Any], ...], info: dict[str, Any]) -> None:
    import pandas as pd

    from humanobs.plots import plot_trial
    from scalegrasp.commands.map import make_map
    from scalegrasp_common.io import write_csv
    from scalegrasp.report_figures import accuracy_tables

    print(make_map(lay.trials_csv, lay.map_png, lay.map_csv).line())
    chosen = pick_trial(rows)
    if chosen is not None:
        plot_trial(lay.analysis / chosen["trial_id"], lay.trial_png)
        info.update(trial_id=chosen["trial_id"], trial_pattern=chosen["pattern"])
    per, confusion, summary = accuracy_tables(pd.read_csv(lay.trials_csv), lay.truth)
    write_csv(lay.accuracy_csv, per)
    write_csv(lay.confusion_csv, confusion)
    write_csv(lay.accuracy_summary_csv, summary)
    s = summary.iloc[0]
    print(f"accuracy: pattern {s['pattern_accuracy']:.0%} of {int(s['n_ok'])} ok trials; T_a "
          f"mean abs error {s['T_a_mae_s']:.3f} s over {int(s['T_a_detected'])} of "
          f"{int(s['n_dam_true'])} DAM trials")


# ---------------------------------------------------------------------------- transfer side


def _derive(lay: Any, row: dict[str, Any]) -> Any:
    """The derived ObservedStrategy (written with its changes table), or None if unavailable."""
    import importlib.util

    for stale in (lay.strategy_json, lay.strategy_csv):
        stale.unlink(missing_ok=True)
    if importlib.util.find_spec("scalegrasp.derive") is None:
        row["status"], row["note"] = "skipped", "scalegrasp.derive is not installed"
        return None
    import pandas as pd

    from scalegrasp.derive import derive_strategy
    from scalegrasp_common.io import write_csv, write_text
    from transfer.observed import STRATEGY_FIELDS, ObservedStrategy

    obs = derive_strategy(lay.analysis)
    write_text(lay.strategy_json, obs.to_json() + "\n")
    default = ObservedStrategy.defaults()
    write_csv(lay.strategy_csv, pd.DataFrame([
        {"field": f, "thesis_default": _show(getattr(default, f)),
         "derived": _show(getattr(obs, f)), "source": obs.sources.get(f, "default"),
         "changed": int(getattr(default, f) != getattr(obs, f))}
        for f in STRATEGY_FIELDS]))
    changed = obs.changed()
    row["note"] = (f"changed: {', '.join(changed)}" if changed else "no field changed")
    return obs


def _show(v: Any) -> str:
    if isinstance(v, float):
        return f"{v:.4g}"
    if isinstance(v, tuple):
        return ", ".join(map(str, v)) or "(none)"
    return "(lift map)" if v is None else str(v)


def robot_objects(quick: bool) -> list[dict[str, Any]]:
    """The robot object set: id, shape, d_obj, surface, mu, h_object_mm."""
    from robot.sweeps.objects import SURFACE_MU
    from transfer import Hand

    d_tip = Hand.thesis().d_tip_mm
    shapes, sizes = (QUICK_SHAPES, QUICK_D_OBJ) if quick else (ROBOT_SHAPES, ROBOT_D_OBJ)
    return [{"id": f"{sh}-d{d:g}-{su}", "shape": sh, "d_obj": d, "surface": su,
             "mu": SURFACE_MU[su], "h_object_mm": round(d * d_tip, 6)}
            for su in SURFACES for sh in shapes for d in sizes]


def plan_task(task: dict[str, Any], /) -> dict[str, Any]:
    """Plan one robot object (picklable task): the plan's JSON-ready dict."""
    from transfer import Hand
    from transfer.column import Column, section_from_height
    from transfer.plan import make_plan

    column = Column.from_mu(section_from_height(task["shape"], task["h_object_mm"]), task["mu"],
                            mass_kg=MASS_KG, surface=task["surface"])
    kw = {} if task.get("observed") is None else {"observed": task["observed"]}
    return make_plan(column, Hand.thesis(), **kw).to_dict()


def _plans(lay: Any, objects: list[dict[str, Any]], observed: Any, workers: int
           ) -> dict[str, dict[str, Any]]:
    import pandas as pd

    from scalegrasp.batch import TaskError, run_tasks
    from scalegrasp_common.io import write_csv, write_json

    out = run_tasks(plan_task, [dict(o, observed=observed) for o in objects], workers=workers,
                    desc="plan")
    plans, rows = {}, []
    for obj, p in zip(objects, out, strict=True):
        row = {k: obj[k] for k in ("id", "shape", "surface", "mu", "d_obj", "h_object_mm")}
        if isinstance(p, TaskError):
            rows.append(row | {"error": str(p)})
            continue
        plans[obj["id"]] = p
        write_json(lay.plans_dir / f"{obj['id']}.json", p)
        spcm = p.get("spcm") or {}
        rows.append(row | {
            "d_robot": round(p["d_robot"], 4), "group": p["guideline"].get("label"),
            "strategies": " > ".join(s["name"] for s in p["strategies"]),
            "tau_Nm": " / ".join(f"{t:.3f}" for t in p["torque"].get("tau_Nm", [])[:3]),
            "k_theta_Nm_per_rad": spcm.get("k_theta_Nm_per_rad"),
            "delta_theta_p_deg": spcm.get("delta_theta_p_deg"), "error": "",
            "notes": " | ".join(p.get("notes", [])),
        })
    write_csv(lay.plans_csv, pd.DataFrame(rows))
    return plans


def _transfer_figures(lay: Any, objects: list[dict[str, Any]], plans: dict[str, Any],
                      observed: Any, quick: bool, info: dict[str, Any]) -> None:
    import inspect

    import numpy as np
    import pandas as pd

    from scalegrasp_common.io import write_csv, write_with
    from transfer import Hand
    from transfer.column import Circle, Column
    from transfer.guideline import map_regions
    from transfer.liftmap import lift_map
    from transfer.plots import plot_guideline_map
    from transfer.spcm_plots import plot_lift_maps

    hand = Hand.thesis()
    kw = {"observed": observed} if observed is not None and "observed" in inspect.signature(
        plot_guideline_map).parameters else {}
    write_with(lay.guideline_png, lambda p: plot_guideline_map(hand, p, **kw))
    rkw = {"observed": observed} if observed is not None else {}
    write_csv(lay.guideline_csv, pd.DataFrame(map_regions(hand, **rkw)))
    from scalegrasp.demo_robot import RENDER_OBJECT

    shape, d_obj, _ = RENDER_OBJECT
    h = d_obj * hand.d_tip_mm
    n = 24 if quick else 60
    k_grid, d_grid = np.geomspace(0.01, 10.0, n), np.linspace(0.0, 85.0, n)
    maps, labels, frames, summary, chosen = [], [], [], [], []
    for surface in SURFACES:
        obj = next((o for o in objects if o["surface"] == surface), None)
        mu = obj["mu"] if obj else float("nan")
        col = Column.from_mu(Circle(h), mu, mass_kg=MASS_KG, surface=surface)
        lm = lift_map(hand, col, k_grid, d_grid)
        maps.append(lm)
        labels.append(f"{surface}: mu = {mu:g} (alpha = {col.alpha_deg:.1f} deg)")
        frames.append(lm.to_frame().assign(surface=surface, alpha_deg=col.alpha_deg,
                                           h_object_mm=h))
        spcm = (plans.get(f"{shape}-d{d_obj:g}-{surface}") or {}).get("spcm") or {}
        if spcm:
            chosen.append((spcm["delta_theta_p_deg"], spcm["k_theta_Nm_per_rad"], surface))
        summary.append({"surface": surface, "mu": mu, "alpha_deg": round(col.alpha_deg, 3),
                        "h_object_mm": h, "cells": lm.sufficient.size,
                        "sufficient_fraction": round(float(lm.sufficient.mean()), 4),
                        "csm_fraction": round(float(lm.csm.mean()), 4),
                        "plan_k_theta_Nm_per_rad": spcm.get("k_theta_Nm_per_rad"),
                        "plan_delta_theta_p_deg": spcm.get("delta_theta_p_deg")})

    def draw(p: Path) -> None:
        import matplotlib.pyplot as plt

        fig = plot_lift_maps(maps, None, labels=labels, title=(
            f"SPCM lift map, cylinder H = {h:g} mm, m_B = {MASS_KG:g} kg"))
        ax = fig.axes[0]
        old = ax.get_legend()
        handles = list(old.legend_handles) if old is not None else []
        names = [t.get_text() for t in old.get_texts()] if old is not None else []
        colors = plt.get_cmap("tab10").colors
        for dx, ky, surface in chosen:
            (star,) = ax.plot(dx, ky, marker="*", ms=17, c=colors[SURFACES.index(surface)],
                              mec="k", ls="")
            handles.append(star)
            names.append(f"plan's choice ({surface})")
        ax.legend(handles, names, loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8,
                  framealpha=0.9, borderaxespad=0.0)
        fig.savefig(p, format="png", bbox_inches="tight")
        plt.close(fig)

    write_with(lay.spcm_png, draw)
    write_csv(lay.spcm_csv, pd.concat(frames, ignore_index=True))
    write_csv(lay.spcm_summary_csv, pd.DataFrame(summary))
    info["spcm"] = {"h_object_mm": h, "mass_kg": MASS_KG}


# ------------------------------------------------------------------------------------- run


def _versions() -> dict[str, str]:
    import importlib.metadata as md
    import platform

    out = {"python": platform.python_version()}
    for name in ("scalegrasp", "numpy", "scipy", "pandas", "matplotlib", "mujoco",
                 "opencv-python-headless"):
        try:
            out[name] = md.version(name)
        except md.PackageNotFoundError:
            out[name] = "not installed"
    return out


def run(args: argparse.Namespace) -> int:
    from robot.render import prepare_gl

    prepare_gl()  # before anything imports mujoco
    from humanobs.pipeline import AnalyzeOptions
    from scalegrasp.commands.analyze import analyze_manifest, report_errors
    from scalegrasp.demo_robot import compare_stage, simulate_objects
    from scalegrasp.errors import ScalegraspError
    from scalegrasp_common.io import write_json
    from scalegrasp.report import Layout, build_report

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
    t_start = time.perf_counter()
    info: dict[str, Any] = {
        "command": (f"scalegrasp demo --out {out} --trials {n_trials} --seed {args.seed} "
                    f"--workers {args.workers}" + (" --quick" if quick else "")
                    + ("" if render else " --no-render")),
        "seed": args.seed, "trials": n_trials, "quick": quick, "workers": args.workers,
        "started": time.strftime("%Y-%m-%d %H:%M:%S"), "versions": _versions(),
    }
    st = _Stages()
    with st.stage(1, "synthesize", f"synthesising {n_trials} recordings (seed {args.seed})"
                  f" in {lay.data}") as row:
        manifest = _synthesize(lay, n_trials, args.seed, row)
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
        _human_figures(lay, summary.rows, info)
    with st.stage(4, "derive", "deriving the robot strategy from the observation",
                  optional=True) as row:
        observed = None
        observed = _derive(lay, row)
    objects = robot_objects(quick)
    with st.stage(5, "plan", f"planning {len(objects)} robot objects") as row:
        plans = _plans(lay, objects, observed, args.workers)
        row["note"] = f"{len(plans)} of {len(objects)} planned"
    with st.stage(6, "transfer figures", "guide-line map and SPCM lift maps"):
        _transfer_figures(lay, objects, plans, observed, quick, info)
    with st.stage(7, "simulate", f"replaying {len(plans)} plans on the simulated hand"
                  + (" (one rendered)" if render else "")) as row:
        simulate_objects(lay, objects, plans, args.workers, render, info, row)
    with st.stage(8, "compare", "master-slave vs strategy transfer", optional=True) as row:
        compare_stage(lay, args.workers, info, row)
    _step(9, f"writing the report {lay.index}")
    info["stages"] = st.rows
    info["total_wall_s"] = round(time.perf_counter() - t_start, 1)
    write_json(lay.run_json, info)
    build_report(lay, info)
    print(f"demo: done in {info['total_wall_s']:.0f} s; open {lay.index} "
          f"(figures and tables in {out})")
    return 0

