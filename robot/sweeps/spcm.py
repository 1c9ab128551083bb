"""DAM-by-SPCM lift map over k_theta x delta_theta_p (dissertation Sec. 4.3, Fig. 4.9).

Each cell runs :class:`~robot.strategies.dam.DamGrasp` (approach; joint 1 compliant with
k_theta_i = k_theta_scale_i k_theta, joint 2 locked, joint 3 position-controlled through
delta_theta_p; then constant torque; then the table is lowered) on a circular column and reports

* ``lifted``: the object was off the table during the ``spcm`` phase (the DAM itself lifted it:
  the thesis' triangle and circle marks),
* ``success``: the final enveloping grasp held after the table was lowered (the circle mark).

:func:`plot_spcm_map` draws the cells and, when :mod:`transfer.liftmap` is available, the
sufficient-condition boundary k_theta*(delta_theta_p) and the CSM boundary over them.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from robot.exceptions import InvalidCommand
from robot.sweeps.common import (
    MapFn,
    check_grid,
    positive_axis,
    result_row,
    run_cells,
    sim_options,
)

COLUMNS: tuple[str, ...] = (
    "k_theta_Nm_per_rad", "delta_theta_p_deg", "lifted", "success", "outcome", "status", "I_a",
    "I_b", "L_gap_mm", "held", "object_theta_deg", "sim_time_s",
)


def default_axes(grid: int, /) -> tuple[np.ndarray, np.ndarray]:
    """Default grid: k_theta log-spaced over [0.01, 10] N m/rad, delta_theta_p over [5, 65] deg
    (65 = the thesis' 15 -> 80 deg ramp)."""
    n = check_grid("grid", grid)
    k = np.geomspace(0.01, 10.0, n) if n > 1 else np.array([1.0])
    d = np.linspace(5.0, 65.0, n) if n > 1 else np.array([65.0])
    return np.round(k, 9), np.round(d, 9)


def column_for(alpha_deg: float, h_object_mm: float, mass_kg: float, /) -> Any:
    """The circular column of the map."""
    from transfer.column import Column, section_from_height

    return Column(section_from_height("circle", h_object_mm), alpha_deg=alpha_deg, mass_kg=mass_kg)


def run_spcm_cell(task: dict[str, Any], /) -> dict[str, Any]:
    """One cell (a picklable task over plain data)."""
    from robot.simulate import simulate
    from robot.strategies.registry import make_strategy
    from transfer.hand import Hand

    column = column_for(task["alpha_deg"], task["h_object_mm"], task["mass_kg"])
    strategy = make_strategy(
        "dam", column, k_theta_Nm_per_rad=task["k_theta_Nm_per_rad"],
        delta_theta_p_deg=task["delta_theta_p_deg"],
    )
    result = simulate(Hand.thesis(), column, strategy,
                      options=sim_options(task["max_sim_s"], task.get("timestep_s")))
    return {
        "k_theta_Nm_per_rad": task["k_theta_Nm_per_rad"],
        "delta_theta_p_deg": task["delta_theta_p_deg"],
        "lifted": int("spcm" in result.lifted_in),
        **result_row(result),
    }


def spcm_map(
    *,
    alpha_deg: float = 5.0,
    h_object_mm: float = 20.0,
    mass_kg: float = 0.04,
    k_theta_Nm_per_rad: Sequence[float] | None = None,
    delta_theta_p_deg: Sequence[float] | None = None,
    grid: int = 8,
    max_sim_s: float = 15.0,
    map_fn: MapFn | None = None,
    timestep_s: float | None = None,
) -> Any:
    """Run the SPCM lift map.

    Args:
        alpha_deg: Friction angle finger-object [deg] (mu = tan alpha).
        h_object_mm: Cylinder diameter [mm].
        mass_kg: Object mass m_B [kg].
        k_theta_Nm_per_rad: k_theta values [N m/rad]; default :func:`default_axes`.
        delta_theta_p_deg: delta_theta_p values [deg] (in (0, 120]); default :func:`default_axes`.
        grid: Cells per axis of the default axes.
        max_sim_s: Simulated-time limit per cell [s].
        timestep_s: Integration step [s] (default the scene's 1 ms), e.g. to check convergence.
        map_fn: ``map_fn(fn, tasks) -> rows`` (default serial).

    Returns:
        ``pandas.DataFrame`` with :data:`COLUMNS` (delta_theta_p outer, k_theta inner).
    """
    import pandas as pd

    if not 0.0 < alpha_deg < 90.0:
        raise InvalidCommand(f"`alpha_deg` must be in (0, 90), got {alpha_deg!r}")
    for name, v in (("h_object_mm", h_object_mm), ("mass_kg", mass_kg), ("max_sim_s", max_sim_s)):
        if not (np.isfinite(v) and v > 0):
            raise InvalidCommand(f"`{name}` must be positive, got {v!r}")
    sim_options(float(max_sim_s), timestep_s)  # refuse a bad step before any cell runs
    k_def, d_def = default_axes(grid)
    k = positive_axis("k_theta_Nm_per_rad", k_def if k_theta_Nm_per_rad is None
                      else k_theta_Nm_per_rad)
    d = positive_axis("delta_theta_p_deg", d_def if delta_theta_p_deg is None
                      else delta_theta_p_deg)
    if max(d) > 120.0:
        raise InvalidCommand(f"`delta_theta_p_deg` must be <= 120 deg, got {max(d)}")
    tasks = [
        {"alpha_deg": float(alpha_deg), "h_object_mm": float(h_object_mm),
         "mass_kg": float(mass_kg), "max_sim_s": float(max_sim_s),
         "k_theta_Nm_per_rad": kk, "delta_theta_p_deg": dd, "timestep_s": timestep_s}
        for dd in d for kk in k
    ]
    rows = run_cells(run_spcm_cell, tasks, map_fn)
    return pd.DataFrame(rows, columns=list(COLUMNS))


def analytic_lift_map(frame: Any, /, *, alpha_deg: float, h_object_mm: float,
                      mass_kg: float = 0.04, n_fine: int = 60) -> Any | None:
    """transfer's sufficient condition and CSM on a fine grid spanning the frame's axes, or
    ``None`` when :mod:`transfer.liftmap` is not available."""
    try:
        from transfer.liftmap import lift_map
    except ImportError:
        return None
    from transfer.hand import Hand

    k = frame["k_theta_Nm_per_rad"].to_numpy(float)
    d = frame["delta_theta_p_deg"].to_numpy(float)
    k_lo, k_hi = (k.min(), k.max()) if k.max() > k.min() else (k.min() / 2, k.min() * 2)
    d_lo, d_hi = (d.min(), d.max()) if d.max() > d.min() else (max(d.min() - 5, 0.5),
                                                               d.min() + 5)
    k_fine = np.geomspace(k_lo, k_hi, n_fine)
    d_fine = np.linspace(d_lo, d_hi, n_fine)
    return lift_map(Hand.thesis(), column_for(alpha_deg, h_object_mm, mass_kg), k_fine, d_fine)


def sufficient_cells(frame: Any, /, *, alpha_deg: float, h_object_mm: float,
                     mass_kg: float = 0.04) -> np.ndarray | None:
    """(rows,) True where transfer's sufficient condition holds at the frame's cells (None when
    :mod:`transfer.liftmap` is missing)."""
    try:
        from transfer.liftmap import lift_map
    except ImportError:
        return None
    from transfer.hand import Hand

    k = np.sort(frame["k_theta_Nm_per_rad"].unique())
    d = np.sort(frame["delta_theta_p_deg"].unique())
    lm = lift_map(Hand.thesis(), column_for(alpha_deg, h_object_mm, mass_kg), k, d)
    ik = np.searchsorted(k, frame["k_theta_Nm_per_rad"].to_numpy(float))
    jd = np.searchsorted(d, frame["delta_theta_p_deg"].to_numpy(float))
    return np.asarray(lm.sufficient)[ik, jd]


def plot_spcm_map(frame: Any, path: str | Path, /, *, alpha_deg: float, h_object_mm: float,
                  mass_kg: float = 0.04, title: str | None = None) -> Path:
    """Fig. 4.9-style figure: x = failure, triangle = lifted but no enveloping grasp, circle =
    success, over (delta_theta_p, k_theta) with a log k_theta axis; transfer's sufficient-condition
    region (hatched, thick pale boundary) and CSM region (light fill, dashed boundary) when
    available, drawn by :func:`transfer.spcm_plots.draw_lift_regions`.

    The project style (:mod:`scalegrasp_common.figstyle`): 150 dpi, a ``.pdf`` beside a
    ``.png``. The axes reach half a cell beyond the outermost cells and markers are not clipped;
    the legend, beside the axes, lists only what is drawn, and a note in the panel names the
    analytic regions that are empty at these parameters and the side on which the object lifts.
    Returns the named path.
    """
    from scalegrasp_common.figstyle import legend_outside, new_figure, save_figure

    path = Path(path)
    fig, ax = new_figure(width_in=8.0, height_in=4.6)
    lm = analytic_lift_map(frame, alpha_deg=alpha_deg, h_object_mm=h_object_mm, mass_kg=mass_kg)
    handles: list[Any] = []
    if lm is not None:
        from transfer.spcm_plots import draw_lift_regions, lift_note, place_note

        drawn = draw_lift_regions(ax, lm, color="tab:purple", label="transfer")
        handles.extend(drawn.handles)
        place_note(ax, lift_note(drawn.sides, [("transfer", drawn.empty)]),
                   [lm.sufficient, lm.csm])
    fail = frame[(frame["lifted"] == 0) & (frame["success"] == 0)]
    lift = frame[(frame["lifted"] == 1) & (frame["success"] == 0)]
    good = frame[frame["success"] == 1]
    styles = (
        (fail, {"marker": "x", "c": "tab:red", "label": "failure in DAM"}),
        (lift, {"marker": "^", "facecolors": "none", "edgecolors": "tab:orange",
                "label": "lifted, no enveloping grasp"}),
        (good, {"marker": "o", "facecolors": "none", "edgecolors": "tab:green", "s": 50,
                "label": "success"}),
    )
    for cells, style in styles:
        if len(cells):
            handles.append(ax.scatter(cells["delta_theta_p_deg"], cells["k_theta_Nm_per_rad"],
                                      clip_on=False, zorder=4, linewidths=1.3, **style))
    ax.set_yscale("log")
    d = np.sort(frame["delta_theta_p_deg"].unique().astype(float))
    k = np.sort(frame["k_theta_Nm_per_rad"].unique().astype(float))
    if d.size:
        pad_d = 0.5 * float(np.min(np.diff(d))) if d.size > 1 else 5.0
        ax.set_xlim(d[0] - pad_d, d[-1] + pad_d)
    if k.size:
        pad_k = float(np.sqrt(np.min(k[1:] / k[:-1]))) if k.size > 1 else 2.0
        ax.set_ylim(k[0] / pad_k, k[-1] * pad_k)
    ax.set_xlabel(r"$\Delta\theta_p$ [deg]")
    ax.set_ylabel(r"$k_\theta$ [N m/rad]")
    ax.set_title(title or rf"DAM by SPCM, $\alpha$ = {alpha_deg:g} deg, H = {h_object_mm:g} mm")
    legend_outside(ax, handles=handles)
    save_figure(fig, path)
    return path
