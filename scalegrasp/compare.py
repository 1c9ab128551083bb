"""Master-slave baseline vs strategy transfer on the objects of the human trials (dissertation
Sec. 1.2, Fig. 1.3: why copying the human motion fails on a hand of a different configuration).

For every ``ok`` trial of an analysis (``trials.csv`` of ``scalegrasp analyze``) the robot gets
"the same object" at the same normalised size: ``d_robot = d_h`` of that trial (Sec. 2.3), so its
circumference is ``L_o = d_h * L_r`` (``L_r`` = the hand's open fingertip distance, 224 mm for the
thesis hand); the cross-section is the trial's shape with its height ``H_object`` scaled to that
circumference (:func:`transfer.column.section_from_height`); the friction is the surface's
(:data:`robot.sweeps.objects.SURFACE_MU`: paper 0.4, rubber 1.2); mass 0.04 kg and length 100 mm
(the thesis' objects). Two runs per trial, each judged by :mod:`robot.success`:

* ``master_slave``: the trial's kinematics retargeted joint by joint (:mod:`scalegrasp.retarget`)
  and replayed by :class:`robot.strategies.master_slave.MasterSlave` (:func:`robot.simulate.
  simulate`);
* ``strategy_transfer``: :func:`transfer.plan.make_plan` for the object, run by
  :func:`robot.replay.replay` (GGS choice, then the flow diagram). A plan the planner refuses
  (``Unreachable``) is a failed run with status ``unreachable``.

Statuses: ``ok`` | ``timeout`` | ``unstable`` (from the simulation), ``unreachable`` (no plan),
``aborted`` (the robot code raised a ``RobotError`` mid-run, e.g. a commanded posture out of reach:
the method failed on that object) -- all counted as runs in the success rates -- and ``error`` (any
other exception: a bug, not an outcome).

An *object class* is (shape, surface, human circumference), the object of :mod:`humanobs.maps`;
its d_h (and so d_robot) varies a little with the subject's hand. Runs go through
:func:`scalegrasp.batch.run_tasks` (worker processes); a run that fails unexpectedly becomes a row
with status ``error`` (kept out of the success rates, counted in ``n_error``) and never loses the
other runs. Everything but the wall times is deterministic.
"""

from __future__ import annotations

import math
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import pandas as pd

from scalegrasp.errors import ScalegraspError
from scalegrasp.retarget import RetargetOptions

METHODS: tuple[str, ...] = ("master_slave", "strategy_transfer")
METHOD_LABELS: dict[str, str] = {"master_slave": "master-slave", "strategy_transfer":
                                 "strategy transfer"}
CLASS_COLUMNS: tuple[str, ...] = ("object_shape", "surface", "object_circumference_mm")
COMPARISON_COLUMNS: tuple[str, ...] = (
    "trial_id", "object_shape", "surface", "object_circumference_mm", "d_h", "d_robot",
    "h_object_mm", "mu", "method", "success", "status", "outcome", "strategy", "I_a", "I_b",
    "sim_s", "wall_s", "message",
)
SUMMARY_COLUMNS: tuple[str, ...] = (
    "object_shape", "surface", "object_circumference_mm", "d_h_mean", "d_robot_mean", "method",
    "n", "n_success", "success_rate", "n_error",
)
TRIALS_NEEDED: tuple[str, ...] = ("trial_id", "status", "d_h", *CLASS_COLUMNS)
SHAPE_ORDER: tuple[str, ...] = ("circle", "hexagon", "rectangle", "square", "triangle")


@dataclass(frozen=True)
class CompareOptions:
    """Settings of a comparison.

    Attributes:
        max_sim_s: Simulated-time limit of every run [s] (status ``timeout``).
        mass_kg: Robot object mass [kg].
        length_mm: Robot object length [mm].
        retarget: Master-slave retargeting choices.
        methods: Which of :data:`METHODS` to run.
    """

    max_sim_s: float = 60.0
    mass_kg: float = 0.04
    length_mm: float = 100.0
    retarget: RetargetOptions = field(default_factory=RetargetOptions)
    methods: tuple[str, ...] = METHODS

    def __post_init__(self) -> None:
        for name in ("max_sim_s", "mass_kg", "length_mm"):
            v = getattr(self, name)
            if v is None or not (math.isfinite(v) and v > 0):
                raise ScalegraspError(f"compare option `{name}` must be positive, got {v!r}")
        bad = [m for m in self.methods if m not in METHODS]
        if bad or not self.methods:
            raise ScalegraspError(f"unknown method(s) {bad}; valid: {', '.join(METHODS)}")


@dataclass(frozen=True)
class CompareSummary:
    """What :func:`compare` wrote.

    Attributes:
        comparison: One row per run (:data:`COMPARISON_COLUMNS`).
        summary: Success rate per object class and method (:data:`SUMMARY_COLUMNS`).
        comparison_csv, summary_csv, figure_png: The files.
        wall_s: Wall time of the whole comparison [s].
    """

    comparison: pd.DataFrame
    summary: pd.DataFrame
    comparison_csv: Path
    summary_csv: Path
    figure_png: Path
    wall_s: float


def robot_column(shape: str, surface: str, d_h: float, hand: Any, /, *, mass_kg: float = 0.04,
                 length_mm: float = 100.0) -> Any:
    """The robot's object for a human trial: ``shape``, circumference ``d_h * hand.l_r_mm``, the
    surface's friction (:data:`robot.sweeps.objects.SURFACE_MU`).

    Raises:
        ScalegraspError: unknown surface or non-positive d_h.
    """
    from robot.sweeps.objects import SURFACE_MU
    from transfer.column import Column, section_from_height

    if surface not in SURFACE_MU:
        raise ScalegraspError(f"unknown surface {surface!r}; valid: {', '.join(SURFACE_MU)}")
    if d_h is None or not (math.isfinite(d_h) and d_h > 0):
        raise ScalegraspError(f"d_h must be a positive number, got {d_h!r}")
    per_mm = section_from_height(shape, 1.0).circumference_mm  # circumference of H = 1 mm
    section = section_from_height(shape, d_h * hand.l_r_mm / per_mm)
    return Column.from_mu(section, SURFACE_MU[surface], mass_kg=mass_kg, length_mm=length_mm,
                          surface=surface)


def _run_master_slave(task: dict[str, Any], hand: Any, column: Any) -> dict[str, Any]:
    from humanobs.objects import object_geometry
    from robot.simulate import SimOptions, simulate
    from robot.strategies.master_slave import MasterSlave
    from scalegrasp.retarget import human_table_y_mm, retarget

    kin = pd.read_csv(task["kinematics_csv"])
    geom = object_geometry(task["object_shape"], float(task["object_circumference_mm"]))
    table_y = human_table_y_mm(kin, geom.centroid_height_mm)
    rt = retarget(kin, hand, column, human_table_y_mm=table_y,
                  options=RetargetOptions(**task["retarget"]))
    res = simulate(hand, column, MasterSlave(rt.trajectory),
                   options=SimOptions(max_sim_s=float(task["max_sim_s"])))
    return {"success": res.success, "status": res.status, "outcome": res.outcome,
            "strategy": "master_slave", "I_a": res.I_a, "I_b": res.I_b, "sim_s": res.sim_time_s,
            "message": res.message}


def _run_transfer(task: dict[str, Any], hand: Any, column: Any) -> dict[str, Any]:
    from robot.replay import ReplayOptions, replay
    from transfer.exceptions import Unreachable
    from transfer.observed import ObservedStrategy
    from transfer.plan import make_plan

    observed = ObservedStrategy.from_dict(task["observed"]) if task.get("observed") else None
    try:
        plan = make_plan(column, hand, observed=observed)
    except Unreachable as exc:
        return {"success": False, "status": "unreachable", "outcome": "", "strategy": "",
                "I_a": math.nan, "I_b": math.nan, "sim_s": 0.0, "message": str(exc)}
    res = replay(plan, options=ReplayOptions(max_sim_s=float(task["max_sim_s"])))
    return {"success": bool(res["success"]), "status": res["status"], "outcome": res["outcome"],
            "strategy": res.get("strategy") or "", "I_a": res["I_a"], "I_b": res["I_b"],
            "sim_s": res["sim_time_s"], "message": res.get("message", "")}


def run_compare_task(task: dict[str, Any], /) -> dict[str, Any]:
    """One run (plain data in and out, picklable): the task's fields plus the outcome.

    Args:
        task: ``trial_id``, ``method``, ``kinematics_csv``, ``object_shape``, ``surface``,
            ``object_circumference_mm``, ``d_h``, ``hand`` (preset dict), ``max_sim_s``,
            ``mass_kg``, ``length_mm``, ``retarget`` (:class:`RetargetOptions` fields).

    Returns:
        A row with :data:`COMPARISON_COLUMNS`.
    """
    from robot.exceptions import RobotError
    from transfer.geometry import d_robot
    from transfer.presets import hand_from_dict

    t0 = time.perf_counter()
    hand = hand_from_dict(task["hand"], source="compare task")
    column = robot_column(task["object_shape"], task["surface"], float(task["d_h"]), hand,
                          mass_kg=float(task["mass_kg"]), length_mm=float(task["length_mm"]))
    run = _run_master_slave if task["method"] == "master_slave" else _run_transfer
    try:
        out = run(task, hand, column)
    except RobotError as exc:  # the robot side gave up mid-run (e.g. a posture out of reach)
        out = {"success": False, "status": "aborted", "message": f"{type(exc).__name__}: {exc}"}
    row = _base_row(task) | out
    row.update(d_robot=d_robot(column.circumference_mm, hand.l_r_mm),
               h_object_mm=column.h_object_mm, mu=column.mu, wall_s=time.perf_counter() - t0)
    return row


def _base_row(task: dict[str, Any]) -> dict[str, Any]:
    row: dict[str, Any] = dict.fromkeys(COMPARISON_COLUMNS, math.nan)
    for k in ("trial_id", "object_shape", "surface", "object_circumference_mm", "d_h", "method"):
        row[k] = task[k]
    row.update(success=False, status="error", outcome="", strategy="", message="",
               d_robot=task["d_h"])
    return row


def select_trials(trials: pd.DataFrame, /, *, max_trials_per_class: int | None = None,
                  source: str = "trials.csv") -> pd.DataFrame:
    """The ``ok`` trials in ``trial_id`` order, at most ``max_trials_per_class`` per object class.

    Raises:
        ScalegraspError: a needed column is missing or ``max_trials_per_class`` < 1.
    """
    missing = [c for c in TRIALS_NEEDED if c not in trials.columns]
    if missing:
        raise ScalegraspError(f"{source} is missing column(s) {', '.join(missing)}; needed: "
                              f"{', '.join(TRIALS_NEEDED)}")
    if max_trials_per_class is not None and (
        isinstance(max_trials_per_class, bool) or int(max_trials_per_class) < 1
    ):
        raise ScalegraspError(f"max_trials_per_class must be >= 1, got {max_trials_per_class!r}")
    ok = trials[trials["status"].astype(str) == "ok"].copy()
    ok["trial_id"] = ok["trial_id"].astype(str)
    ok = ok.sort_values("trial_id", kind="stable")
    if max_trials_per_class is not None:
        ok = ok.groupby(list(CLASS_COLUMNS), sort=False, dropna=False).head(
            int(max_trials_per_class))
    return ok.reset_index(drop=True)


def make_tasks(results_dir: Path, trials: pd.DataFrame, hand: Any, options: CompareOptions,
               /, observed: Any = None) -> list[dict[str, Any]]:
    """One task per (trial, method), trials in order, methods in :data:`METHODS` order.

    ``observed`` (a :class:`transfer.observed.ObservedStrategy`) is what strategy transfer plans
    with: the strategy derived from the same observations."""
    from transfer.presets import hand_to_dict

    hand_d = hand_to_dict(hand)
    tasks = []
    for _, r in trials.iterrows():
        for method in (m for m in METHODS if m in options.methods):
            tasks.append({
                "trial_id": str(r["trial_id"]), "method": method,
                "kinematics_csv": str(results_dir / str(r["trial_id"]) / "kinematics.csv"),
                "object_shape": str(r["object_shape"]), "surface": str(r["surface"]),
                "object_circumference_mm": float(r["object_circumference_mm"]),
                "d_h": float(r["d_h"]), "hand": hand_d, "max_sim_s": options.max_sim_s,
                "mass_kg": options.mass_kg, "length_mm": options.length_mm,
                "retarget": asdict(options.retarget),
                "observed": None if observed is None else observed.to_dict(),
            })
    return tasks


def summarize(comparison: pd.DataFrame, /) -> pd.DataFrame:
    """Success rate per object class and method (error rows counted apart, not in ``n``)."""
    rows = []
    if comparison.empty:
        return pd.DataFrame(columns=list(SUMMARY_COLUMNS))
    keys = list(CLASS_COLUMNS)
    for cls, g in comparison.groupby(keys, sort=False):
        for method in METHODS:
            gm = g[g["method"] == method]
            if gm.empty:
                continue
            valid = gm[gm["status"] != "error"]
            n, k = len(valid), int(valid["success"].astype(bool).sum())
            rows.append(dict(zip(keys, cls, strict=True)) | {
                "d_h_mean": float(g["d_h"].mean()),
                "d_robot_mean": float(pd.to_numeric(g["d_robot"], errors="coerce").mean()),
                "method": method, "n": n, "n_success": k,
                "success_rate": k / n if n else math.nan, "n_error": len(gm) - n,
            })
    out = pd.DataFrame(rows, columns=list(SUMMARY_COLUMNS))
    order = {s: i for i, s in enumerate(SHAPE_ORDER)}
    out["_s"] = out["object_shape"].map(lambda s: order.get(s, len(order)))
    out["_m"] = out["method"].map(METHODS.index)
    out = out.sort_values(["_s", "object_shape", "surface", "object_circumference_mm", "_m"],
                          kind="stable").drop(columns=["_s", "_m"])
    return out.reset_index(drop=True)


def plot_comparison(summary: pd.DataFrame, path: str | Path, /, *, title: str = "") -> None:
    """Grouped bars: success rate per object class, one bar per method, ``k/n`` on each bar."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    classes = summary.drop_duplicates(list(CLASS_COLUMNS))[list(CLASS_COLUMNS) + ["d_h_mean"]]
    n_c = max(1, len(classes))
    fig, ax = plt.subplots(figsize=(min(16.0, max(7.0, 0.7 * n_c + 2.0)), 5.2),
                           constrained_layout=True)
    x = np.arange(len(classes))
    width = 0.8 / len(METHODS)
    colors = {"master_slave": "#8C8C8C", "strategy_transfer": "#4C72B0"}
    cells = {(*(r[c] for c in CLASS_COLUMNS), r["method"]): r for _, r in summary.iterrows()}
    for m_i, method in enumerate(METHODS):
        rates, labels = [], []
        for c in classes.itertuples(index=False):
            hit = cells.get((*(getattr(c, k) for k in CLASS_COLUMNS), method))
            if hit is None or not hit["n"]:
                rates.append(0.0)
                labels.append("-")
            else:
                rates.append(float(hit["success_rate"]))
                labels.append(f"{int(hit['n_success'])}/{int(hit['n'])}")
        sm = summary[summary["method"] == method]
        n_tot, k_tot = int(sm["n"].sum()), int(sm["n_success"].sum())
        pos = x + (m_i - (len(METHODS) - 1) / 2) * width
        bars = ax.bar(pos, rates, width * 0.95, color=colors[method],
                      label=f"{METHOD_LABELS[method]} ({k_tot}/{n_tot} runs succeed)")
        for b, lab in zip(bars, labels, strict=True):
            ax.text(b.get_x() + b.get_width() / 2, b.get_height() + 0.02, lab, ha="center",
                    va="bottom", fontsize=7, rotation=90 if n_c > 12 else 0)
    ticks = [f"{c.object_shape}\n{c.surface}\nL={c.object_circumference_mm:g} mm\n"
             f"d={c.d_h_mean:.2f}" for c in classes.itertuples()]
    ax.set_xticks(x, ticks, fontsize=7 if n_c > 12 else 8)
    ax.set_xlim(-0.6, n_c - 0.4)
    ax.set_ylim(0, 1.22)
    ax.set_ylabel("success rate (enveloping grasp held)")
    ax.set_xlabel("object class (shape, surface, human circumference L_o, mean d_h = d_robot)")
    ax.set_title(title or "Master-slave replay vs strategy transfer (simulated thesis hand)")
    ax.legend(loc="upper right", fontsize=9)
    ax.grid(axis="y", alpha=0.3)
    fig.savefig(path, dpi=120)
    plt.close(fig)


def compare(results_dir: str | Path, out_dir: str | Path, /, *, hand: Any = None,
            workers: int = 1, max_trials_per_class: int | None = None,
            options: CompareOptions | None = None, progress: bool = False,
            executor: Any = None, observed: Any = None,
            derive: bool = True) -> CompareSummary:
    """Run the comparison on an analysis folder and write ``comparison.csv``, ``summary.csv`` and
    ``comparison.png`` into ``out_dir``.

    Args:
        results_dir: Output folder of ``scalegrasp analyze`` (``trials.csv`` + per-trial folders).
        out_dir: Where to write (created).
        hand: A :class:`transfer.hand.Hand` (default: the thesis hand).
        workers: Worker processes (1 = in this process).
        max_trials_per_class: Keep at most this many trials per object class (trial_id order).
        options: Run settings.
        progress: Show a progress bar on stderr.
        executor: An executor for :func:`scalegrasp.batch.run_tasks` (e.g. Dask).
        observed: The strategy that strategy transfer plans with (a
            :class:`transfer.observed.ObservedStrategy`); by default (``derive=True``) it is derived
            from the same analysis folder with :func:`scalegrasp.derive.derive_strategy`, so the
            comparison is master-slave vs the strategy transferred from these observations.
        derive: Derive ``observed`` when it is not given (False: plan with the thesis defaults).

    Raises:
        ScalegraspError: no ``trials.csv``, a missing column, or no ok trial.
    """
    from scalegrasp.batch import TaskError, run_tasks
    from scalegrasp_common.io import write_csv, write_with
    from transfer.hand import Hand

    t0 = time.perf_counter()
    opt = options or CompareOptions()
    hand = Hand.thesis() if hand is None else hand
    rdir, odir = Path(results_dir), Path(out_dir)
    trials_csv = rdir / "trials.csv"
    if not trials_csv.is_file():
        raise ScalegraspError(f"{str(trials_csv)!r} not found: RESULTS_DIR must be the output "
                              "folder of `scalegrasp analyze`")
    trials = select_trials(pd.read_csv(trials_csv), max_trials_per_class=max_trials_per_class,
                           source=str(trials_csv))
    if trials.empty:
        raise ScalegraspError(f"{str(trials_csv)!r} has no trial with status ok")
    if observed is None and derive:
        from scalegrasp.derive import derive_strategy

        observed = derive_strategy(rdir, hand)
    tasks = make_tasks(rdir, trials, hand, opt, observed)
    results = run_tasks(run_compare_task, tasks, workers=workers, desc="compare",
                        progress=progress, executor=executor)
    rows = []
    for task, res in zip(tasks, results, strict=True):
        if isinstance(res, TaskError):
            res = _base_row(task) | {"message": str(res)}
        rows.append(res)
    comparison = pd.DataFrame(rows, columns=list(COMPARISON_COLUMNS))
    summary = summarize(comparison)
    paths = (odir / "comparison.csv", odir / "summary.csv", odir / "comparison.png")
    write_csv(paths[0], comparison)
    write_csv(paths[1], summary)
    write_with(paths[2], lambda p: plot_comparison(summary, p))
    return CompareSummary(comparison, summary, *paths, wall_s=time.perf_counter() - t0)
