"""Success map over the normalised command torques (dissertation Fig. 2.15, 2.16).

Cells: ``tau1_norm = tau_1 / (m_B g l_1)`` x ``tau2_norm = tau_2 / (m_B g l_2)`` with
``tau_3 / (m_B g l_3) = tau2_norm``, on the grid ``tau_max * (1..grid) / grid``; each cell runs the
sliding-based (or rolling-based) grasp on the simulated hand and reports the outcome class
of :mod:`robot.success` and the success indices I_a, I_b (eq. 2.2, 2.3).

The default hand is the Ch. 2 experimental hand, :meth:`transfer.hand.Hand.thesis_ch2` (D_tip 6 mm,
inferred from the chapter's guide-line map; the Ch. 4 model's 10 mm tip makes mu = 0.7 "large
friction" for the 32 mm cylinder, and then no sliding grasp succeeds: docs/robot-reproduction.md).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from robot.exceptions import InvalidCommand
from robot.sweeps.common import (
    MapFn,
    check_grid,
    result_row,
    run_cells,
    scatter_outcomes,
    sim_options,
)

TORQUE_MAP_STRATEGIES: tuple[str, ...] = ("sliding", "rolling")
COLUMNS: tuple[str, ...] = (
    "tau1_norm", "tau2_norm", "success", "outcome", "status", "I_a", "I_b", "L_gap_mm", "held",
    "object_theta_deg", "sim_time_s", "hand",
)


def torque_axis(grid: int, tau_max: float, /) -> np.ndarray:
    """(grid,) normalised torques ``tau_max * k / grid``, k = 1..grid."""
    n = check_grid("grid", grid)
    if not (np.isfinite(tau_max) and tau_max > 0):
        raise InvalidCommand(f"`tau_max` must be positive, got {tau_max!r}")
    return tau_max * np.arange(1, n + 1) / n


def run_torque_cell(task: dict[str, Any], /) -> dict[str, Any]:
    """One cell (a picklable task over plain data): build the column and strategy, simulate."""
    from robot.simulate import simulate
    from robot.strategies.registry import make_strategy
    from transfer.column import Column, section_from_height
    from transfer.presets import hand_from_dict

    column = Column.from_mu(
        section_from_height(task["shape"], task["h_object_mm"]), task["mu"],
        mass_kg=task["mass_kg"],
    )
    strategy = make_strategy(
        task["strategy"], column, tau_norm=(task["tau1_norm"], task["tau2_norm"])
    )
    hand = hand_from_dict(task["hand"], source="torque-map task")
    result = simulate(hand, column, strategy,
                      options=sim_options(task["max_sim_s"], task.get("timestep_s")))
    return {"tau1_norm": task["tau1_norm"], "tau2_norm": task["tau2_norm"], **result_row(result),
            "hand": hand.name}


def torque_map(
    *,
    shape: str = "circle",
    h_object_mm: float = 32.0,
    mu: float = 0.7,
    strategy: str = "sliding",
    grid: int = 12,
    tau_max: float = 6.0,
    mass_kg: float = 0.04,
    max_sim_s: float = 15.0,
    map_fn: MapFn | None = None,
    hand: Any = None,
    timestep_s: float | None = None,
) -> Any:
    """Run the torque map.

    Args:
        shape: Cross-section (``transfer.column.SHAPES``).
        h_object_mm: Object height H_object [mm].
        mu: Friction finger-object.
        strategy: ``sliding`` | ``rolling``.
        grid: Cells per axis.
        tau_max: Largest normalised torque on both axes.
        mass_kg: Object mass m_B [kg].
        max_sim_s: Simulated-time limit per cell [s].
        map_fn: ``map_fn(fn, tasks) -> rows`` (default serial).
        hand: :class:`transfer.hand.Hand` (default :meth:`~transfer.hand.Hand.thesis_ch2`, the
            Ch. 2 experimental hand of Fig. 2.15-2.17).
        timestep_s: Integration step [s] (default the scene's 1 ms), e.g. to check convergence.

    Returns:
        ``pandas.DataFrame`` with :data:`COLUMNS`, one row per cell (tau2 outer, tau1 inner).

    Raises:
        InvalidCommand: bad parameters.
        SweepError: a cell failed.
    """
    import pandas as pd

    from transfer.column import SHAPES
    from transfer.hand import Hand
    from transfer.presets import hand_to_dict

    if strategy not in TORQUE_MAP_STRATEGIES:
        raise InvalidCommand(
            f"unknown torque-map strategy {strategy!r}; valid: {', '.join(TORQUE_MAP_STRATEGIES)}"
        )
    if shape not in SHAPES:
        raise InvalidCommand(f"unknown shape {shape!r}; valid: {', '.join(SHAPES)}")
    for name, v in (("h_object_mm", h_object_mm), ("mu", mu), ("mass_kg", mass_kg),
                    ("max_sim_s", max_sim_s)):
        if not (np.isfinite(v) and v > 0):
            raise InvalidCommand(f"`{name}` must be positive, got {v!r}")
    hand = Hand.thesis_ch2() if hand is None else hand
    if not isinstance(hand, Hand):
        raise InvalidCommand(f"`hand` must be a transfer.hand.Hand, got {type(hand).__name__}")
    hand_d = hand_to_dict(hand)
    sim_options(float(max_sim_s), timestep_s)  # refuse a bad step before any cell runs
    axis = torque_axis(grid, tau_max)
    tasks = [
        {"shape": shape, "h_object_mm": float(h_object_mm), "mu": float(mu),
         "mass_kg": float(mass_kg), "strategy": strategy, "max_sim_s": float(max_sim_s),
         "tau1_norm": round(float(t1), 9), "tau2_norm": round(float(t2), 9), "hand": hand_d,
         "timestep_s": timestep_s}
        for t2 in axis for t1 in axis
    ]
    rows = run_cells(run_torque_cell, tasks, map_fn)
    return pd.DataFrame(rows, columns=list(COLUMNS))


def plot_torque_map(frame: Any, path: str | Path, /, *, title: str | None = None) -> Path:
    """Fig. 2.15-style figure: one marker per outcome class over (tau1_norm, tau2_norm), the
    success cells shaded; right panels: I_a and I_b per cell.

    The project style (:mod:`scalegrasp_common.figstyle`): 150 dpi, a ``.pdf`` beside a
    ``.png``; markers are not clipped at the axes; the legend (only the outcome classes present)
    is under the panels. Returns the named path.
    """
    from matplotlib.patches import Patch, Rectangle

    from scalegrasp_common.figstyle import new_figure, save_figure

    path = Path(path)
    t1 = np.sort(frame["tau1_norm"].unique())
    t2 = np.sort(frame["tau2_norm"].unique())
    fig, axes = new_figure(1, 3, width_in=12.0, height_in=4.3,
                           gridspec_kw={"width_ratios": [1.2, 1, 1]})
    ax = axes[0]
    step1 = t1[1] - t1[0] if len(t1) > 1 else t1[0]
    step2 = t2[1] - t2[0] if len(t2) > 1 else t2[0]
    n_ok = 0
    for _, row in frame[frame["success"] == 1].iterrows():
        ax.add_patch(Rectangle((row.tau1_norm - step1 / 2, row.tau2_norm - step2 / 2),
                               step1, step2, color="tab:green", alpha=0.15, lw=0))
        n_ok += 1
    before = len(ax.collections)
    scatter_outcomes(ax, frame, "tau1_norm", "tau2_norm")
    for marks in ax.collections[before:]:
        marks.set_clip_on(False)  # a cell at the axis limit keeps its whole marker
    ax.set_xlabel(r"$\tau_1 / (m_B g l_1)$")
    ax.set_ylabel(r"$\tau_2 / (m_B g l_2) = \tau_3 / (m_B g l_3)$")
    ax.set_title(title or "torque map")
    ax.set_xlim(0, t1[-1] + step1 / 2)
    ax.set_ylim(0, t2[-1] + step2 / 2)
    handles, labels = ax.get_legend_handles_labels()
    if n_ok:
        handles.append(Patch(color="tab:green", alpha=0.15, lw=0))
        labels.append("success cell")
    if handles:
        fig.legend(handles, labels, loc="outside lower center", ncols=min(len(handles), 6),
                   frameon=False)
    for axis, col, vmax in ((axes[1], "I_a", 2.0), (axes[2], "I_b", 4.0)):
        grid = frame.pivot(index="tau2_norm", columns="tau1_norm", values=col).to_numpy(float)
        im = axis.imshow(np.clip(grid, 0, vmax), origin="lower", cmap="viridis", vmin=0,
                         vmax=vmax, extent=(t1[0] - step1 / 2, t1[-1] + step1 / 2,
                                            t2[0] - step2 / 2, t2[-1] + step2 / 2),
                         aspect="auto", interpolation="nearest")
        fig.colorbar(im, ax=axis, shrink=0.85)
        axis.set_title(f"{col} (clipped at {vmax:g})")
        axis.set_xlabel(r"$\tau_1 / (m_B g l_1)$")
    save_figure(fig, path)
    return path
