"""Per-trial figure in the style of the dissertation's Fig. 3.2 ("Visual observation during DAM").

Panels, all changes taken from the first frame where the signal is defined:

(a) hand and object posture at the start, at T_a (when detected) and at the end, from the marker
    columns of ``kinematics.csv`` (``<marker>_x_mm``, ``<marker>_y_mm``), when present;
(b) tip angles: delta theta_ia, delta theta_ta [deg] vs time;
(c) index joints: delta theta_i1, theta_i2, theta_i3 [deg];
(d) thumb joints: delta theta_t1, theta_t2 [deg];
(e) trajectory of the object centre p_B (x vs y [mm], equal aspect);
(f) delta p_By [mm] (left axis) and delta theta_B [deg] (right axis) vs time.

T_a (``events.json``) is marked on every time panel when it is not null.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from humanobs.exceptions import HumanobsError
from scalegrasp_common.io import write_with
from humanobs.markerset import DEFAULT_MARKER_SET, MarkerSet

KINEMATICS_COLUMNS: tuple[str, ...] = (
    "frame", "time_s", "theta_i1", "theta_i2", "theta_i3", "theta_t1", "theta_t2", "theta_ia",
    "theta_ta", "pB_x_mm", "pB_y_mm", "theta_B_deg",
)
"""The contract columns of ``kinematics.csv`` (DESIGN.md)."""


def _delta(values: np.ndarray) -> np.ndarray:
    """Change from the first finite sample, shape kept; all-NaN stays NaN."""
    finite = np.flatnonzero(np.isfinite(values))
    if finite.size == 0:
        return np.full_like(values, np.nan, dtype=float)
    return values - values[finite[0]]


def read_trial_outputs(trial_dir: str | Path, /) -> tuple[pd.DataFrame, dict[str, Any]]:
    """Load ``kinematics.csv`` and ``events.json`` of one analysed trial.

    Args:
        trial_dir: ``DIR/<trial_id>`` written by ``scalegrasp analyze``.

    Returns:
        The kinematics table (T rows) and the events dictionary.

    Raises:
        HumanobsError: The folder or a file is missing or malformed (the message names it).
    """
    trial_dir = Path(trial_dir)
    if not trial_dir.is_dir():
        raise HumanobsError(
            f"{trial_dir}: not a trial folder (expected DIR/<trial_id> written by "
            "`scalegrasp analyze`, containing kinematics.csv and events.json)"
        )
    kin_path, ev_path = trial_dir / "kinematics.csv", trial_dir / "events.json"
    for p in (kin_path, ev_path):
        if not p.is_file():
            raise HumanobsError(f"{p}: file does not exist (was the trial analysed without error?)")
    try:
        kin = pd.read_csv(kin_path)
    except (OSError, ValueError, pd.errors.ParserError) as exc:
        raise HumanobsError(f"{kin_path}: cannot read kinematics: {exc}") from None
    missing = [c for c in KINEMATICS_COLUMNS if c not in kin.columns]
    if missing:
        raise HumanobsError(f"{kin_path}: missing column(s) {', '.join(missing)}")
    if kin.empty:
        raise HumanobsError(f"{kin_path}: no rows")
    try:
        events = json.loads(ev_path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise HumanobsError(f"{ev_path}: cannot read events: {exc}") from None
    if not isinstance(events, dict) or "pattern" not in events:
        raise HumanobsError(f"{ev_path}: expected a JSON object with a 'pattern' key")
    return kin, events


def _mark_t_a(ax: Any, t_a_s: float | None) -> None:
    if t_a_s is not None:
        ax.axvline(t_a_s, color="0.3", linestyle="--", linewidth=1.0, zorder=1)


def _posture_panel(ax: Any, kin: pd.DataFrame, marker_set: MarkerSet, t_a_s: float | None) -> None:
    names = [m for m in marker_set.names if f"{m}_x_mm" in kin and f"{m}_y_mm" in kin]
    if not names:
        ax.text(0.5, 0.5, "no marker columns\nin kinematics.csv", ha="center", va="center",
                transform=ax.transAxes, color="0.5")
        ax.set_axis_off()
        return
    t = kin["time_s"].to_numpy(dtype=float)
    frames = {"start": 0, "end": len(kin) - 1}
    if t_a_s is not None and np.isfinite(t).any():
        frames = {"start": 0, "T_a": int(np.nanargmin(np.abs(t - t_a_s))), "end": len(kin) - 1}
    shades = {"start": "#9ecae1", "T_a": "#4292c6", "end": "#08306b"}
    for label, i in frames.items():
        xy = {m: (kin[f"{m}_x_mm"].iloc[i], kin[f"{m}_y_mm"].iloc[i]) for m in names}
        for chain in marker_set.chains:
            pts = np.array([xy[m] for m in chain.markers if m in xy], dtype=float)
            if len(pts):
                ax.plot(pts[:, 0], pts[:, 1], "-o", color=shades[label], markersize=3,
                        linewidth=1.5, label=label if chain is marker_set.chains[0] else None)
        obj = [xy[m] for m in (marker_set.object_center, marker_set.object_rim) if m in xy]
        if obj:
            pts = np.array(obj, dtype=float)
            ax.plot(pts[:, 0], pts[:, 1], "-s", color="#d95f0e", markersize=3, linewidth=1.0,
                    alpha=0.5 + 0.25 * list(frames).index(label) / max(len(frames) - 1, 1))
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x [mm]")
    ax.set_ylabel("y [mm]")
    ax.legend(fontsize=7, loc="best")


def plot_trial(trial_dir: str | Path, path: str | Path, /, *,
               marker_set: MarkerSet = DEFAULT_MARKER_SET, dpi: int = 130) -> None:
    """Draw the Fig. 3.2-style panels of one analysed trial and write the image atomically.

    Args:
        trial_dir: ``DIR/<trial_id>`` with ``kinematics.csv`` and ``events.json``.
        path: Output image; the format follows the suffix (``.png``, ``.pdf``, ``.svg``).
        marker_set: Marker set used for the posture panel's chains.
        dpi: Resolution of raster output [dots per inch].

    Raises:
        HumanobsError: The folder or its files are missing or malformed.
    """
    from matplotlib.figure import Figure

    trial_dir = Path(trial_dir)
    kin, events = read_trial_outputs(trial_dir)
    t = kin["time_s"].to_numpy(dtype=float)
    col = {c: kin[c].to_numpy(dtype=float) for c in KINEMATICS_COLUMNS}
    t_a = events.get("T_a_s")
    t_a_s = float(t_a) if isinstance(t_a, (int, float)) and math.isfinite(t_a) else None

    fig = Figure(figsize=(13.0, 7.6), layout="constrained")
    axes = fig.subplots(2, 3)
    (ax_a, ax_b, ax_c), (ax_d, ax_e, ax_f) = axes

    _posture_panel(ax_a, kin, marker_set, t_a_s)
    ax_a.set_title("(a) posture (start / T_a / end)", fontsize=10)

    def time_panel(ax: Any, title: str, series: list[tuple[str, str]]) -> None:
        for name, label in series:
            ax.plot(t, _delta(col[name]), label=label, linewidth=1.4)
        _mark_t_a(ax, t_a_s)
        ax.set_title(title, fontsize=10)
        ax.set_xlabel("time [s]")
        ax.set_ylabel("change of angle [deg]")
        ax.grid(color="0.92")
        ax.legend(fontsize=8, loc="best")

    time_panel(ax_b, "(b) fingertip angles",
               [("theta_ia", r"$\Delta\theta_{ia}$"), ("theta_ta", r"$\Delta\theta_{ta}$")])
    time_panel(ax_c, "(c) index finger joints",
               [("theta_i1", r"$\Delta\theta_{i1}$"), ("theta_i2", r"$\Delta\theta_{i2}$"),
                ("theta_i3", r"$\Delta\theta_{i3}$")])
    time_panel(ax_d, "(d) thumb joints",
               [("theta_t1", r"$\Delta\theta_{t1}$"), ("theta_t2", r"$\Delta\theta_{t2}$")])

    x, y = col["pB_x_mm"], col["pB_y_mm"]
    ax_e.plot(x, y, color="#d95f0e", linewidth=1.4)
    ok = np.flatnonzero(np.isfinite(x) & np.isfinite(y))
    if ok.size:
        ax_e.plot(x[ok[0]], y[ok[0]], "o", color="#2ca25f", label="start")
        ax_e.plot(x[ok[-1]], y[ok[-1]], "s", color="#de2d26", label="end")
        if t_a_s is not None:
            i = int(np.nanargmin(np.abs(t - t_a_s)))
            if np.isfinite(x[i]) and np.isfinite(y[i]):
                ax_e.plot(x[i], y[i], "^", color="0.2", label="T_a")
        ax_e.legend(fontsize=8, loc="best")
    ax_e.set_aspect("equal", adjustable="datalim")
    ax_e.set_title(r"(e) trajectory of $p_B$", fontsize=10)
    ax_e.set_xlabel(r"$p_{Bx}$ [mm]")
    ax_e.set_ylabel(r"$p_{By}$ [mm]")
    ax_e.grid(color="0.92")

    l1 = ax_f.plot(t, _delta(y), color="#d95f0e", linewidth=1.4, label=r"$\Delta p_{By}$")
    ax_f.set_ylabel(r"$\Delta p_{By}$ [mm]", color="#d95f0e")
    ax_f.set_xlabel("time [s]")
    ax_f2 = ax_f.twinx()
    l2 = ax_f2.plot(t, _delta(col["theta_B_deg"]), color="#3182bd", linewidth=1.4,
                    label=r"$\Delta\theta_B$")
    ax_f2.set_ylabel(r"$\Delta\theta_B$ [deg]", color="#3182bd")
    _mark_t_a(ax_f, t_a_s)
    if t_a_s is not None:
        ax_f.annotate(f"$T_a$ = {t_a_s:.2f} s", xy=(t_a_s, 0.95),
                      xycoords=("data", "axes fraction"), xytext=(4, 0),
                      textcoords="offset points", fontsize=8, va="top")
    ax_f.legend(handles=l1 + l2, fontsize=8, loc="center left")
    ax_f.set_title(r"(f) object height and rotation", fontsize=10)
    ax_f.grid(color="0.92")

    pattern = events.get("pattern")
    extra = f", T_a = {t_a_s:.2f} s" if t_a_s is not None else ""
    if events.get("initial_adjustment"):
        extra += ", initial adjustment"
    fig.suptitle(f"trial {trial_dir.name}: pattern {pattern}{extra}", fontsize=12)
    write_with(path, lambda tmp: fig.savefig(tmp, dpi=dpi))
