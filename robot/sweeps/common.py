"""Shared pieces of the parameter sweeps: the ``map_fn`` hook, grids, one simulated cell.

Every sweep builds a list of plain-data tasks (dicts of floats and strings) and hands them, with a
module-level task function, to ``map_fn(fn, tasks) -> results`` (default :func:`serial_map`). The
CLI passes an executor such as ``scalegrasp.batch.run_tasks`` (worker processes); ``robot`` itself
never imports ``scalegrasp``. A cell is a deterministic simulation, so the same parameters give the
same rows whatever executor runs them, and rows keep the task order.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from robot.exceptions import InvalidCommand, RobotError

MapFn = Callable[[Callable[[Any], Any], list], list]

#: Marker style per outcome class (:data:`robot.success.OUTCOMES`), like the thesis' maps.
OUTCOME_STYLE: dict[str, dict[str, Any]] = {
    "enveloped": {
        "marker": "o", "facecolors": "none", "edgecolors": "tab:green",
        "label": "enveloped (success)",
    },
    "fingertip": {"marker": "x", "c": "tab:red", "label": "held, not enveloped"},
    "dropped": {"marker": "s", "c": "black", "label": "dropped"},
    "on_table": {
        "marker": "D", "facecolors": "none", "edgecolors": "tab:blue", "label": "not lifted",
    },
    "unknown": {"marker": "*", "c": "tab:gray", "label": "unstable / timeout"},
}


class SweepError(RobotError):
    """A sweep cell failed (an exception inside the task, reported by the executor)."""


def serial_map(fn: Callable[[Any], Any], items: list, /) -> list:
    """The default ``map_fn``: run every task in this process, in order."""
    return [fn(item) for item in items]


def run_cells(fn: Callable[[dict[str, Any]], dict[str, Any]], tasks: list[dict[str, Any]], /,
              map_fn: MapFn | None = None) -> list[dict[str, Any]]:
    """Run ``fn`` over ``tasks`` with ``map_fn`` and check that every cell produced a row.

    Raises:
        SweepError: an executor returned something else than a row (e.g. a task error object).
    """
    rows = (map_fn or serial_map)(fn, tasks)
    rows = list(rows)
    if len(rows) != len(tasks):
        raise SweepError(f"the executor returned {len(rows)} results for {len(tasks)} tasks")
    for task, row in zip(tasks, rows, strict=True):
        if not isinstance(row, dict):
            raise SweepError(f"sweep cell {task} failed: {row}")
    return rows


def check_grid(name: str, n: int, /) -> int:
    """A grid size: an integer >= 1."""
    if isinstance(n, bool) or not isinstance(n, int | np.integer) or n < 1:
        raise InvalidCommand(f"`{name}` must be an integer >= 1, got {n!r}")
    return int(n)


def positive_axis(name: str, values: Sequence[float], /) -> list[float]:
    """A non-empty list of finite positive floats."""
    out = [float(v) for v in values]
    if not out or not all(math.isfinite(v) and v > 0 for v in out):
        raise InvalidCommand(f"`{name}` must be non-empty positive numbers, got {list(values)!r}")
    return out


def sim_options(max_sim_s: float, timestep_s: float | None = None, /) -> Any:
    """The :class:`~robot.simulate.SimOptions` of one cell: the time limit and, if given, the
    integration step (default :class:`~robot.model.ModelOptions`' 1 ms).

    Raises:
        InvalidCommand: a step the scene refuses (> 5 ms, or too coarse for the contact time
            constant) or one the 5 ms control period is not a whole multiple of.
    """
    from robot.model import ModelOptions
    from robot.simulate import SimOptions

    if timestep_s is None:
        return SimOptions(max_sim_s=max_sim_s)
    if isinstance(timestep_s, bool) or not (isinstance(timestep_s, int | float)
                                            and math.isfinite(timestep_s) and timestep_s > 0):
        raise InvalidCommand(f"`timestep_s` must be a positive number, got {timestep_s!r}")
    opt = SimOptions(max_sim_s=max_sim_s, model=ModelOptions(timestep_s=float(timestep_s)))
    ratio = opt.control_period_s / opt.model.timestep_s
    if abs(ratio - round(ratio)) > 1e-6:
        raise InvalidCommand(f"`timestep_s` must divide the {opt.control_period_s} s control "
                             f"period, got {timestep_s!r}")
    return opt


def result_row(result: Any, /) -> dict[str, Any]:
    """The columns every sweep reports from a :class:`~robot.simulate.SimulationResult`."""
    return {
        "success": int(bool(result.success)),
        "outcome": result.outcome if result.status == "ok" else "unknown",
        "status": result.status,
        "I_a": round(float(result.I_a), 6),
        "I_b": round(float(result.I_b), 6),
        "L_gap_mm": round(float(result.L_gap_mm), 4),
        "held": int(bool(result.held)),
        "object_theta_deg": round(float(result.object_theta_deg), 3),
        "sim_time_s": round(float(result.sim_time_s), 4),
    }


def scatter_outcomes(ax: Any, frame: Any, x: str, y: str, /) -> None:
    """Scatter ``frame``'s cells on ``ax`` with one marker per outcome class."""
    for outcome, style in OUTCOME_STYLE.items():
        sub = frame[frame["outcome"] == outcome]
        if len(sub):
            ax.scatter(sub[x], sub[y], s=46, linewidths=1.5, **style)
