"""Two master-slave baselines vs strategy transfer on the objects of the human trials
(dissertation Sec. 1.2, Fig. 1.3: why copying the human motion fails on a hand of a different
configuration).

For every ``ok`` trial of an analysis (``trials.csv`` of ``scalegrasp analyze``) the robot gets
"the same object" at the same normalised size: ``d_robot = d_h`` of that trial (Sec. 2.3), so its
circumference is ``L_o = d_h * L_r`` (``L_r`` = the hand's open fingertip distance, 224 mm for the
thesis hand); the cross-section is the trial's shape with its height ``H_object`` scaled to that
circumference (:func:`transfer.column.section_from_height`); the friction is the surface's
(:data:`robot.sweeps.objects.SURFACE_MU`: paper 0.4, rubber 1.2); mass 0.04 kg and length 100 mm
(the thesis' objects). Three runs per trial (:data:`METHODS`), each judged by :mod:`robot.success`:

* ``joint_copy``: the trial's joint angles copied joint by joint (:mod:`scalegrasp.retarget`) and
  replayed by :class:`robot.strategies.master_slave.MasterSlave` with pure position control;
* ``position_retarget``: per frame, the robot's joint angles and palm height that put its links
  where the human's are, scaled to the robot's size, without penetrating the object
  (:mod:`scalegrasp.retarget_position`, least squares as dex-retargeting's position retargeting),
  replayed contact-aware (:class:`robot.strategies.master_slave.ContactHold`: a joint blocked by a
  contact presses with a bounded torque instead of driving through it);
* ``transfer``: :func:`transfer.plan.make_plan` for the object, run by
  :func:`robot.replay.replay` (GGS choice, then the flow diagram). A plan the planner refuses
  (``Unreachable``) is a failed run with status ``unreachable``.

Statuses: ``ok`` | ``timeout`` | ``unstable`` (from the simulation), ``unreachable`` (no plan),
``aborted`` (the robot code raised a ``RobotError`` mid-run, e.g. a commanded posture out of reach:
the method failed on that object) -- all counted as runs in the success rates -- and ``error`` (any
other exception: a bug, not an outcome).

Every run gets an ``outcome_label`` (:data:`OUTCOME_LABELS`, from the success judgement: e.g.
``held_not_enveloped`` = held after the table was lowered but not enveloped, ``pushed_away`` =
never lifted and shoved more than :data:`PUSHED_MM` along the table) and a ``why`` sentence with
the judgement's reasons (which condition of the enveloping-grasp check failed, how far the
retargeted fingertips are from the scaled human's).

An *object class* is (shape, surface, human circumference), the object of :mod:`humanobs.maps`;
its d_h (and so d_robot) varies a little with the subject's hand. The figure groups the runs by
the dissertation's size ranges of d_h (:data:`D_H_BINS`, Sec. 2.2.2) and shape. Runs go through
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
from scalegrasp.retarget_position import PositionRetargetOptions

METHODS: tuple[str, ...] = ("joint_copy", "position_retarget", "transfer")
METHOD_LABELS: dict[str, str] = {"joint_copy": "joint copy (master-slave)",
                                 "position_retarget": "position retargeting (master-slave)",
                                 "transfer": "strategy transfer"}
METHOD_COLORS: dict[str, str] = {"joint_copy": "#8C8C8C", "position_retarget": "#DD8452",
                                 "transfer": "#4C72B0"}
#: Dissertation Sec. 2.2.2: (name, lower, upper) ranges of d_h (upper bound exclusive; the first
#: and last are open-ended here so that every trial falls in one).
D_H_BINS: tuple[tuple[str, float, float], ...] = (
    ("small", 0.26, 0.5), ("medium", 0.5, 1.0), ("large", 1.0, 2.8))
#: Outcome labels of a run, in the order the figure stacks them.
OUTCOME_LABELS: tuple[str, ...] = (
    "enveloped", "held_not_enveloped", "dropped", "pushed_away", "not_lifted", "untouched",
    "unreachable", "aborted", "timeout", "unstable", "error")
OUTCOME_COLORS: dict[str, str] = {
    "enveloped": "#55A868", "held_not_enveloped": "#CCB974", "dropped": "#C44E52",
    "pushed_away": "#DD8452", "not_lifted": "#8172B3", "untouched": "#DA8BC3",
    "unreachable": "#64B5CD", "aborted": "#937860", "timeout": "#8C8C8C", "unstable": "#4D4D4D",
    "error": "#000000"}
#: A never-lifted object whose centroid ends farther than this from its start was pushed away [mm].
PUSHED_MM: float = 10.0
CLASS_COLUMNS: tuple[str, ...] = ("object_shape", "surface", "object_circumference_mm")
COMPARISON_COLUMNS: tuple[str, ...] = (
    "trial_id", "object_shape", "surface", "object_circumference_mm", "d_h", "d_h_bin", "d_robot",
    "h_object_mm", "mu", "method", "success", "status", "outcome", "outcome_label", "why",
    "strategy", "I_a", "I_b", "object_dx_mm", "object_z_mm", "tip_error_mm", "retarget_s",
    "sim_s", "wall_s", "message",
)
SUMMARY_COLUMNS: tuple[str, ...] = (
    "object_shape", "surface", "object_circumference_mm", "d_h_bin", "d_h_mean", "d_robot_mean",
    "method", "n", "n_success", "success_rate", "n_error", "outcomes",
)
BIN_SUMMARY_COLUMNS: tuple[str, ...] = (
    "d_h_bin", "object_shape", "method", "n", "n_success", "n_error", "outcomes")
OUTCOME_COUNT_COLUMNS: tuple[str, ...] = ("method", "d_h_bin", "outcome_label", "n")
TRIALS_NEEDED: tuple[str, ...] = ("trial_id", "status", "d_h", *CLASS_COLUMNS)
SHAPE_ORDER: tuple[str, ...] = ("circle", "hexagon", "rectangle", "square", "triangle")


def d_h_bin(d_h: float, /) -> str:
    """The dissertation's size range (:data:`D_H_BINS`) of a normalised size: ``small`` below 0.5,
    ``medium`` in [0.5, 1.0), ``large`` from 1.0 (``""`` for NaN)."""
    if d_h is None or not math.isfinite(d_h):
        return ""
    for name, _lo, hi in D_H_BINS[:-1]:
        if d_h < hi:
            return name
    return D_H_BINS[-1][0]


@dataclass(frozen=True)
class CompareOptions:
    """Settings of a comparison.

    Attributes:
        max_sim_s: Simulated-time limit of every run [s] (status ``timeout``).
        mass_kg: Robot object mass [kg].
        length_mm: Robot object length [mm].
        retarget: Joint-copy retargeting choices.
        position: Position-retargeting weights and limits.
        contact_aware: Replay the position retargeting with
            :class:`robot.strategies.master_slave.ContactHold` (its press torques normalised with
            ``mass_kg``).
        methods: Which of :data:`METHODS` to run.
    """

    max_sim_s: float = 60.0
    mass_kg: float = 0.04
    length_mm: float = 100.0
    retarget: RetargetOptions = field(default_factory=RetargetOptions)
    position: PositionRetargetOptions = field(default_factory=PositionRetargetOptions)
    contact_aware: bool = True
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
        summary: Success per object class and method (:data:`SUMMARY_COLUMNS`).
        by_bin: Success per d_h bin, shape and method (:data:`BIN_SUMMARY_COLUMNS`).
        outcomes: Outcome-label counts per method and d_h bin (:data:`OUTCOME_COUNT_COLUMNS`).
        comparison_csv, summary_csv, by_bin_csv, outcomes_csv, figure_png, figure_pdf: The files.
        wall_s: Wall time of the whole comparison [s].
    """

    comparison: pd.DataFrame
    summary: pd.DataFrame
    by_bin: pd.DataFrame
    outcomes: pd.DataFrame
    comparison_csv: Path
    summary_csv: Path
    by_bin_csv: Path
    outcomes_csv: Path
    figure_png: Path
    figure_pdf: Path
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


def _simulate_baseline(strategy: Any, hand: Any, column: Any,
                       max_sim_s: float) -> dict[str, Any]:
    """Run a master-slave strategy and judge it (:func:`robot.simulate.run_strategy`), adding what
    the outcome label needs: whether the hand ever touched the object and, for the final state,
    the enveloping-grasp check's reasons (:func:`robot.success.envelope_verdict`)."""
    from robot.mujoco_hand import MujocoHand
    from robot.simulate import SimOptions, run_strategy
    from robot.success import ContactTrace, envelope_verdict, object_pose
    from transfer.success import HandPosture

    so = SimOptions(max_sim_s=float(max_sim_s))
    driver = MujocoHand(hand, column, options=so.model, control_period_s=so.control_period_s,
                        position_kp_Nm_per_rad=so.position_kp_Nm_per_rad,
                        time_limit_s=so.max_sim_s)
    trace = ContactTrace(driver)
    driver.add_observer(trace)
    res = run_strategy(driver, strategy)
    reason = ""
    if res.status != "unstable":
        q = driver.joint_angles_rad()
        posture = HandPosture(tuple(tuple(float(v) for v in q[i, : f.n_joints])
                                    for i, f in enumerate(hand.fingers)),
                              driver.hand_z_mm() - driver.palm_offset_mm, 0.0)
        reason = envelope_verdict(posture, object_pose(driver), column, hand).reason
    return {"success": res.success, "status": res.status, "outcome": res.outcome,
            "strategy": "master_slave", "I_a": res.I_a, "I_b": res.I_b,
            "object_dx_mm": res.object_xz_mm[0], "object_z_mm": res.object_xz_mm[1],
            "sim_s": res.sim_time_s, "message": res.message,
            "_touched": any(trace.on_hand), "_reason": reason, "_held": res.held,
            "_notes": dict(res.notes)}


def _human_side(task: dict[str, Any]) -> tuple[pd.DataFrame, float]:
    from humanobs.objects import object_geometry
    from scalegrasp.retarget import human_table_y_mm

    kin = pd.read_csv(task["kinematics_csv"])
    geom = object_geometry(task["object_shape"], float(task["object_circumference_mm"]))
    return kin, human_table_y_mm(kin, geom.centroid_height_mm)


def _run_joint_copy(task: dict[str, Any], hand: Any, column: Any) -> dict[str, Any]:
    from robot.strategies.master_slave import MasterSlave
    from scalegrasp.retarget import retarget

    kin, table_y = _human_side(task)
    t0 = time.perf_counter()
    rt = retarget(kin, hand, column, human_table_y_mm=table_y,
                  options=RetargetOptions(**task["retarget"]))
    t_rt = time.perf_counter() - t0
    out = _simulate_baseline(MasterSlave(rt.trajectory), hand, column, task["max_sim_s"])
    return out | {"retarget_s": t_rt}


def _run_position_retarget(task: dict[str, Any], hand: Any, column: Any) -> dict[str, Any]:
    import numpy as np

    from robot.strategies.master_slave import ContactHold, MasterSlave
    from scalegrasp.retarget_position import position_retarget

    kin, table_y = _human_side(task)
    opt = dict(task["position"])
    for k in ("joint_range_deg", "z_range_mm"):
        opt[k] = tuple(opt[k])
    rt = position_retarget(kin, hand, column, human_table_y_mm=table_y,
                           human_circumference_mm=float(task["object_circumference_mm"]),
                           options=PositionRetargetOptions(**opt))
    contact = ContactHold(mass_kg=float(task["mass_kg"])) if task["contact_aware"] else None
    out = _simulate_baseline(MasterSlave(rt.trajectory, contact=contact), hand, column,
                             task["max_sim_s"])
    return out | {"retarget_s": rt.solve_s, "tip_error_mm": float(np.mean(rt.tip_error_mm))}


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
    xz = res.get("object_xz_mm") or [math.nan, math.nan]
    return {"success": bool(res["success"]), "status": res["status"], "outcome": res["outcome"],
            "strategy": res.get("strategy") or "", "I_a": res["I_a"], "I_b": res["I_b"],
            "object_dx_mm": _num(xz[0]), "object_z_mm": _num(xz[1]),
            "sim_s": res["sim_time_s"], "message": res.get("message", ""),
            "_held": res.get("held")}


def _num(v: Any) -> float:
    return math.nan if v is None else float(v)


RUNNERS = {"joint_copy": _run_joint_copy, "position_retarget": _run_position_retarget,
           "transfer": _run_transfer}


def outcome_label(row: dict[str, Any], /) -> str:
    """The run's :data:`OUTCOME_LABELS` entry from its status, the success judgement's outcome
    and the object's final displacement (``object_dx_mm``); ``_touched`` (optional) tells a run
    that never touched the object."""
    status = str(row.get("status") or "error")
    if status != "ok":
        return status if status in OUTCOME_LABELS else "error"
    outcome = str(row.get("outcome") or "")
    if outcome == "enveloped" and row.get("success"):
        return "enveloped"
    if outcome in ("fingertip", "enveloped"):
        return "held_not_enveloped"
    if outcome == "dropped":
        return "dropped"
    if row.get("_touched") is False:
        return "untouched"
    dx = row.get("object_dx_mm")
    if dx is not None and math.isfinite(float(dx)) and abs(float(dx)) > PUSHED_MM:
        return "pushed_away"
    return "not_lifted"


def _short_reason(reason: str) -> str:
    """The envelope check's reasons in words (``robot.success.envelope_verdict``)."""
    parts = []
    for r in (x.strip() for x in reason.split(";") if x.strip()):
        if "do not reach below p_B" in r:
            parts.append("fingers do not reach below the object's centre")
        elif "fewer than" in r:
            parts.append(r.replace("finger(s) ", "fingers ").replace("touch the object",
                                                                      "touch it"))
        elif r.startswith("L_gap"):
            parts.append(f"fingertips stay apart ({r})")
        else:
            parts.append(r)
    return "; ".join(parts)


def why_text(row: dict[str, Any], /) -> str:
    """A short sentence explaining the run's outcome label (module docstring)."""
    label = row.get("outcome_label") or outcome_label(row)
    reason = _short_reason(str(row.get("_reason") or ""))
    why = {
        "enveloped": "enveloping grasp held after the table was lowered",
        "held_not_enveloped": "held after the table was lowered, but on the fingertips / "
                              "without wrapping",
        "dropped": "lifted, but the object fell out",
        "pushed_away": "never lifted: the object was pushed "
                       f"{abs(_num(row.get('object_dx_mm'))):.0f} mm along the table",
        "not_lifted": "never lifted: the object stayed on the table",
        "untouched": "the fingers never touched the object",
        "unreachable": "the planner found no strategy",
        "aborted": "the robot gave up mid-run",
        "timeout": "the run hit the simulated-time limit",
        "unstable": "the simulation diverged",
        "error": "the run raised an error (a bug, not an outcome)",
    }[label]
    if label not in ("enveloped", "unreachable", "aborted", "timeout", "unstable", "error") \
            and reason:
        why += f" ({reason})"
    elif label == "held_not_enveloped" and math.isfinite(_num(row.get("I_a"))):
        why += f" (I_a = {_num(row['I_a']):.2f}, I_b = {_num(row['I_b']):.2f})"
    elif label in ("unreachable", "aborted", "error") and row.get("message"):
        why += f": {str(row['message']).splitlines()[0][:160]}"
    tip = row.get("tip_error_mm")
    if tip is not None and math.isfinite(_num(tip)) and _num(tip) > 5.0:
        why += (f"; the robot's fingertips stay {_num(tip):.0f} mm (mean) from the scaled "
                "human's: its fingers cannot reach them")
    return why


def run_compare_task(task: dict[str, Any], /) -> dict[str, Any]:
    """One run (plain data in and out, picklable): the task's fields plus the outcome.

    Args:
        task: ``trial_id``, ``method``, ``kinematics_csv``, ``object_shape``, ``surface``,
            ``object_circumference_mm``, ``d_h``, ``hand`` (preset dict), ``max_sim_s``,
            ``mass_kg``, ``length_mm``, ``retarget`` (:class:`RetargetOptions` fields),
            ``position`` (:class:`PositionRetargetOptions` fields), ``contact_aware``,
            ``observed``.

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
    if task["method"] not in RUNNERS:
        raise ScalegraspError(f"unknown method {task['method']!r}; valid: {', '.join(METHODS)}")
    try:
        out = RUNNERS[task["method"]](task, hand, column)
    except RobotError as exc:  # the robot side gave up mid-run (e.g. a posture out of reach)
        out = {"success": False, "status": "aborted", "message": f"{type(exc).__name__}: {exc}"}
    row = _base_row(task) | out
    row.update(d_robot=d_robot(column.circumference_mm, hand.l_r_mm),
               h_object_mm=column.h_object_mm, mu=column.mu, wall_s=time.perf_counter() - t0)
    row["outcome_label"] = outcome_label(row)
    row["why"] = why_text(row)
    return {k: row[k] for k in COMPARISON_COLUMNS}


def _base_row(task: dict[str, Any]) -> dict[str, Any]:
    row: dict[str, Any] = dict.fromkeys(COMPARISON_COLUMNS, math.nan)
    for k in ("trial_id", "object_shape", "surface", "object_circumference_mm", "d_h", "method"):
        row[k] = task[k]
    row.update(success=False, status="error", outcome="", outcome_label="error", why="",
               strategy="", message="", d_robot=task["d_h"], d_h_bin=d_h_bin(float(task["d_h"])))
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
                "retarget": asdict(options.retarget), "position": asdict(options.position),
                "contact_aware": bool(options.contact_aware),
                "observed": None if observed is None else observed.to_dict(),
            })
    return tasks


def _outcome_string(labels: pd.Series) -> str:
    """``label:count`` pairs in :data:`OUTCOME_LABELS` order, ``;``-separated."""
    counts = labels.value_counts()
    return ";".join(f"{k}:{int(counts[k])}" for k in OUTCOME_LABELS if k in counts.index)


def _method_order(frame: pd.DataFrame) -> pd.Series:
    return frame["method"].map(lambda m: METHODS.index(m) if m in METHODS else len(METHODS))


def _bin_order(frame: pd.DataFrame) -> pd.Series:
    names = [b[0] for b in D_H_BINS]
    return frame["d_h_bin"].map(lambda b: names.index(b) if b in names else len(names))


def _shape_order(frame: pd.DataFrame) -> pd.Series:
    order = {s: i for i, s in enumerate(SHAPE_ORDER)}
    return frame["object_shape"].map(lambda s: order.get(s, len(order)))


def summarize(comparison: pd.DataFrame, /) -> pd.DataFrame:
    """Successes per object class and method (error rows counted apart, not in ``n``), with the
    outcome-label counts (``outcomes``: ``label:count;...``)."""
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
                "d_h_bin": d_h_bin(float(g["d_h"].mean())),
                "d_h_mean": float(g["d_h"].mean()),
                "d_robot_mean": float(pd.to_numeric(g["d_robot"], errors="coerce").mean()),
                "method": method, "n": n, "n_success": k,
                "success_rate": k / n if n else math.nan, "n_error": len(gm) - n,
                "outcomes": _outcome_string(gm["outcome_label"]),
            })
    out = pd.DataFrame(rows, columns=list(SUMMARY_COLUMNS))
    out["_s"], out["_m"] = _shape_order(out), _method_order(out)
    out = out.sort_values(["_s", "object_shape", "surface", "object_circumference_mm", "_m"],
                          kind="stable").drop(columns=["_s", "_m"])
    return out.reset_index(drop=True)


def summarize_by_bin(comparison: pd.DataFrame, /) -> pd.DataFrame:
    """Successes per d_h bin (:data:`D_H_BINS`), shape and method (:data:`BIN_SUMMARY_COLUMNS`);
    ``n`` excludes error rows."""
    if comparison.empty:
        return pd.DataFrame(columns=list(BIN_SUMMARY_COLUMNS))
    rows = []
    for (b, shape, method), g in comparison.groupby(["d_h_bin", "object_shape", "method"],
                                                    sort=False):
        valid = g[g["status"] != "error"]
        rows.append({"d_h_bin": b, "object_shape": shape, "method": method, "n": len(valid),
                     "n_success": int(valid["success"].astype(bool).sum()),
                     "n_error": len(g) - len(valid),
                     "outcomes": _outcome_string(g["outcome_label"])})
    out = pd.DataFrame(rows, columns=list(BIN_SUMMARY_COLUMNS))
    out["_b"], out["_s"], out["_m"] = _bin_order(out), _shape_order(out), _method_order(out)
    out = out.sort_values(["_b", "_s", "object_shape", "_m"], kind="stable")
    return out.drop(columns=["_b", "_s", "_m"]).reset_index(drop=True)


def count_outcomes(comparison: pd.DataFrame, /) -> pd.DataFrame:
    """Runs per method, d_h bin and outcome label (:data:`OUTCOME_COUNT_COLUMNS`; only labels that
    occur)."""
    if comparison.empty:
        return pd.DataFrame(columns=list(OUTCOME_COUNT_COLUMNS))
    out = (comparison.groupby(["method", "d_h_bin", "outcome_label"], sort=False).size()
           .rename("n").reset_index())
    labels = {k: i for i, k in enumerate(OUTCOME_LABELS)}
    out["_m"], out["_b"] = _method_order(out), _bin_order(out)
    out["_o"] = out["outcome_label"].map(lambda k: labels.get(k, len(labels)))
    out = out.sort_values(["_m", "_b", "_o"], kind="stable").drop(columns=["_m", "_b", "_o"])
    return out[list(OUTCOME_COUNT_COLUMNS)].reset_index(drop=True)


def _bin_title(name: str) -> str:
    for b, lo, hi in D_H_BINS:
        if b == name:
            return f"{name} ({lo:g} <= d_h < {hi:g})"
    return name or "?"


def plot_comparison(by_bin: pd.DataFrame, outcomes: pd.DataFrame, path: str | Path, /, *,
                    title: str = "") -> list[Path]:
    """Draw :func:`comparison_figure` and save it with
    :func:`scalegrasp_common.figstyle.save_figure` (PNG + PDF).

    Returns:
        The files written (PNG first).
    """
    from scalegrasp_common.figstyle import save_figure

    return save_figure(comparison_figure(by_bin, outcomes, title=title), path)


def comparison_figure(by_bin: pd.DataFrame, outcomes: pd.DataFrame, /, *,
                      title: str = "") -> Any:
    """The comparison figure (a matplotlib ``Figure``), two panels:

    (a) successes per d_h bin and shape, one bar per method: bar = successes ``k``, outline = runs
    ``n``, ``k/n`` written on it; (b) the outcome labels of every run per d_h bin and method,
    stacked (counts).

    Args:
        by_bin: :func:`summarize_by_bin` table.
        outcomes: :func:`count_outcomes` table.
        title: Title of panel (a) (default: a description).
    """
    import numpy as np

    from scalegrasp_common.figstyle import DOUBLE_WIDTH_IN, new_figure

    groups = by_bin.drop_duplicates(["d_h_bin", "object_shape"])[["d_h_bin", "object_shape"]]
    methods = [m for m in METHODS if m in set(by_bin["method"])] or list(METHODS)
    n_g, n_m = max(1, len(groups)), len(methods)
    fig, (ax, bx) = new_figure(2, 1, width_in=max(DOUBLE_WIDTH_IN, 0.75 * n_g + 2.5),
                               height_in=7.6, gridspec_kw={"height_ratios": [1.15, 1.0]})
    cells = {(r.d_h_bin, r.object_shape, r.method): r for r in by_bin.itertuples(index=False)}
    width = 0.8 / n_m
    x = np.arange(len(groups))
    y_max = max(1, int(by_bin["n"].max()) if len(by_bin) else 1)
    for m_i, method in enumerate(methods):
        pos = x + (m_i - (n_m - 1) / 2) * width
        ks, ns = [], []
        for g in groups.itertuples(index=False):
            hit = cells.get((g.d_h_bin, g.object_shape, method))
            ks.append(int(hit.n_success) if hit is not None else 0)
            ns.append(int(hit.n) if hit is not None else 0)
        sm = by_bin[by_bin["method"] == method]
        label = (f"{METHOD_LABELS.get(method, method)}: {int(sm['n_success'].sum())}/"
                 f"{int(sm['n'].sum())} succeed")
        ax.bar(pos, ns, width * 0.92, facecolor="none", edgecolor=METHOD_COLORS.get(method),
               linewidth=0.9)
        ax.bar(pos, ks, width * 0.92, color=METHOD_COLORS.get(method), label=label)
        for p_, k, n in zip(pos, ks, ns, strict=True):
            if n:
                ax.text(p_, max(k, n) + 0.03 * y_max, f"{k}/{n}", ha="center", va="bottom",
                        fontsize=7 if n_g * n_m <= 30 else 6, rotation=0 if n_g <= 10 else 90)
    ax.set_xticks(x, [g.object_shape for g in groups.itertuples(index=False)], fontsize=8)
    bins = list(groups["d_h_bin"])
    for i in range(1, len(bins)):
        if bins[i] != bins[i - 1]:
            ax.axvline(i - 0.5, color="0.6", linewidth=0.8, linestyle="--")
    for name in dict.fromkeys(bins):
        idx = [i for i, b in enumerate(bins) if b == name]
        ax.text((idx[0] + idx[-1]) / 2, 1.02, _bin_title(name), transform=ax.get_xaxis_transform(),
                ha="center", va="bottom", fontsize=8)
    ax.set_xlim(-0.6, n_g - 0.4)
    ax.set_ylim(0, y_max * 1.25 + 0.5)
    ax.yaxis.get_major_locator().set_params(integer=True)
    ax.set_ylabel("runs (filled: enveloping grasp held)")
    ax.set_title(title or "(a) successes k/n per d_h range and shape (simulated thesis hand)",
                 pad=16)
    ax.legend(loc="upper left", fontsize=7.5, ncol=1, frameon=True)
    # (b) outcome breakdown per bin and method
    bin_names = [b for b in [d[0] for d in D_H_BINS] if b in set(outcomes["d_h_bin"])]
    bin_names += [b for b in dict.fromkeys(outcomes["d_h_bin"]) if b not in bin_names]
    labels = [k for k in OUTCOME_LABELS if k in set(outcomes["outcome_label"])]
    counts = {(r.method, r.d_h_bin, r.outcome_label): int(r.n)
              for r in outcomes.itertuples(index=False)}
    xb, ticks = [], []
    for b_i, b in enumerate(bin_names):
        for m_i, method in enumerate(methods):
            xb.append(b_i * (n_m + 1) + m_i)
            ticks.append({"joint_copy": "joint\ncopy", "position_retarget": "position\nretarget",
                          "transfer": "transfer"}.get(method, method))
    bottom = np.zeros(len(xb))
    for lab in labels:
        h = np.array([counts.get((m, b, lab), 0) for b in bin_names for m in methods], float)
        bx.bar(xb, h, 0.8, bottom=bottom, color=OUTCOME_COLORS.get(lab, "#999999"),
               label=lab.replace("_", " "), edgecolor="white", linewidth=0.5)
        for xi, hi, bi in zip(xb, h, bottom, strict=True):
            if hi:
                bx.text(xi, bi + hi / 2, f"{int(hi)}", ha="center", va="center", fontsize=7)
        bottom += h
    bx.set_xticks(xb, ticks, fontsize=7)
    for b_i, b in enumerate(bin_names):
        bx.text(b_i * (n_m + 1) + (n_m - 1) / 2, 1.02, _bin_title(b),
                transform=bx.get_xaxis_transform(), ha="center", va="bottom", fontsize=8)
    bx.set_ylim(0, max(1.0, float(bottom.max(initial=0))) * 1.12)
    bx.yaxis.get_major_locator().set_params(integer=True)
    bx.set_ylabel("runs")
    bx.set_title("(b) how each run ended (outcome labels)", pad=16)
    bx.legend(loc="upper left", bbox_to_anchor=(1.0, 1.0), fontsize=7.5, frameon=False)
    return fig


def compare(results_dir: str | Path, out_dir: str | Path, /, *, hand: Any = None,
            workers: int = 1, max_trials_per_class: int | None = None,
            options: CompareOptions | None = None, progress: bool = False,
            executor: Any = None, observed: Any = None,
            derive: bool = True) -> CompareSummary:
    """Run the comparison on an analysis folder and write into ``out_dir``: ``comparison.csv``
    (one row per run), ``summary.csv`` (per object class and method), ``summary_by_bin.csv``
    (per d_h bin, shape and method), ``outcomes.csv`` (outcome-label counts) and
    ``comparison.png`` / ``comparison.pdf`` (the figure of :func:`plot_comparison`).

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
            comparison is the baselines vs the strategy transferred from these observations.
        derive: Derive ``observed`` when it is not given (False: plan with the thesis defaults).

    Raises:
        ScalegraspError: no ``trials.csv``, a missing column, or no ok trial.
    """
    from scalegrasp.batch import TaskError, run_tasks
    from scalegrasp_common.io import write_csv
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
            res["why"] = why_text(res)
        rows.append(res)
    comparison = pd.DataFrame(rows, columns=list(COMPARISON_COLUMNS))
    summary, by_bin, outcomes = (summarize(comparison), summarize_by_bin(comparison),
                                 count_outcomes(comparison))
    names = ("comparison.csv", "summary.csv", "summary_by_bin.csv", "outcomes.csv")
    paths = [odir / n for n in names]
    for path, frame in zip(paths, (comparison, summary, by_bin, outcomes), strict=True):
        write_csv(path, frame)
    png, pdf = plot_comparison(by_bin, outcomes, odir / "comparison.png")
    return CompareSummary(comparison, summary, by_bin, outcomes, *paths, figure_png=png,
                          figure_pdf=pdf, wall_s=time.perf_counter() - t0)
