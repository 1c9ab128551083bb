"""Per-trial figure in the style of the dissertation's Fig. 3.2 ("Visual observation during DAM").

Panels, all changes taken from the first frame where the signal is defined:

(a) hand and object posture at the start, at T_a (when detected) and at the end, from the marker
    columns of ``kinematics.csv`` (``<marker>_x_mm``, ``<marker>_y_mm``), when present;
(b) tip angles: delta theta_ia, delta theta_ta [deg] vs time;
(c) index joints: delta theta_i1, theta_i2, theta_i3 [deg];
(d) thumb joints: delta theta_t1, theta_t2 [deg];
(e) trajectory of the object centre p_B (x vs y [mm], equal aspect);
(f) delta p_By [mm] (left axis) and delta theta_B [deg] (right axis) vs time.

T_a (``events.json``) is marked on every time panel when it is not null. Spans where a panel's
signal is undefined (a marker was not visible for longer than the tracker's gap filling covers,
NaN in ``kinematics.csv``) are shaded grey and listed in the legend as "not visible". The angle
axes span at least :data:`MIN_ANGLE_SPAN_DEG` and the height axis :data:`MIN_HEIGHT_SPAN_MM`, so
that a constant signal does not show its noise as if it were motion.

The figure uses the project style (:mod:`scalegrasp_common.figstyle`): a PNG at 150 dpi and a PDF
beside it.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from humanobs.exceptions import HumanobsError
from humanobs.markerset import DEFAULT_MARKER_SET, MarkerSet
from scalegrasp_common.figstyle import ensure_min_span, legend_outside, new_figure, save_figure

KINEMATICS_COLUMNS: tuple[str, ...] = (
    "frame", "time_s", "theta_i1", "theta_i2", "theta_i3", "theta_t1", "theta_t2", "theta_ia",
    "theta_ta", "pB_x_mm", "pB_y_mm", "theta_B_deg",
)
"""The contract columns of ``kinematics.csv`` (DESIGN.md)."""

MIN_ANGLE_SPAN_DEG = 10.0
"""Smallest y-span of an angle axis (panels b, c, d and theta_B of f) [deg]."""

MIN_HEIGHT_SPAN_MM = 10.0
"""Smallest y-span of the object-height axis of panel (f) [mm]."""

NOT_VISIBLE_COLOR = "0.88"
"""Shade of the spans where a panel's signal is undefined (marker not visible)."""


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


def _mark_t_a(ax: Any, t_a_s: float | None) -> Any:
    if t_a_s is not None:
        return ax.axvline(t_a_s, color="0.25", linestyle="--", linewidth=1.1, zorder=1.5,
                          label="$T_a$")
    return None


def gap_spans(t_s: np.ndarray, defined: np.ndarray, /) -> list[tuple[float, float]]:
    """Time spans [s] of the runs of frames where ``defined`` is False.

    Each span reaches half a frame interval beyond its first and last undefined frame (a single
    hidden frame gets a visible band), clipped to the recording.

    Args:
        t_s: (T,) frame times [s], increasing.
        defined: (T,) bool, True where the signal has a value.

    Returns:
        ``[(start_s, end_s), ...]`` in time order; empty when every frame is defined.
    """
    t_s = np.asarray(t_s, dtype=float)
    missing = ~np.asarray(defined, dtype=bool)
    if not missing.any():
        return []
    half = 0.5 * float(np.median(np.diff(t_s))) if t_s.size > 1 else 0.0
    edges = np.diff(np.concatenate([[0], missing.astype(np.int8), [0]]))
    starts, ends = np.flatnonzero(edges == 1), np.flatnonzero(edges == -1) - 1
    lo, hi = float(t_s[0]), float(t_s[-1])
    return [(max(lo, float(t_s[a]) - half), min(hi, float(t_s[b]) + half))
            for a, b in zip(starts, ends, strict=True)]


def _shade_gaps(ax: Any, t_s: np.ndarray, series: list[np.ndarray]) -> Any:
    """Shade where any of ``series`` is NaN; returns a legend handle or None."""
    defined = np.logical_and.reduce([np.isfinite(v) for v in series])
    handle = None
    for a, b in gap_spans(t_s, defined):
        span = ax.axvspan(a, b, color=NOT_VISIBLE_COLOR, linewidth=0, zorder=0,
                          label="not visible" if handle is None else None)
        handle = handle or span
    return handle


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
    object_labelled = False
    for k, (label, i) in enumerate(frames.items()):
        xy = {m: (kin[f"{m}_x_mm"].iloc[i], kin[f"{m}_y_mm"].iloc[i]) for m in names}
        for chain in marker_set.chains:
            pts = np.array([xy[m] for m in chain.markers if m in xy], dtype=float)
            if len(pts):
                ax.plot(pts[:, 0], pts[:, 1], "-o", color=shades[label], markersize=3,
                        linewidth=1.5, clip_on=False,
                        label=f"hand at {label}" if chain is marker_set.chains[0] else None)
        obj = [xy[m] for m in (marker_set.object_center, marker_set.object_rim) if m in xy]
        pts = np.array(obj, dtype=float).reshape(-1, 2)
        if np.isfinite(pts).all(axis=1).any():
            ax.plot(pts[:, 0], pts[:, 1], "-s", color="#d95f0e", markersize=3, linewidth=1.0,
                    alpha=0.5 + 0.5 * k / max(len(frames) - 1, 1), clip_on=False,
                    label=None if object_labelled else "object centre - rim")
            object_labelled = True
    ax.set_aspect("equal", adjustable="datalim")
    ax.margins(0.08)
    ax.set_xlabel("x [mm]")
    ax.set_ylabel("y [mm]")
    handles, labels = ax.get_legend_handles_labels()
    order = sorted(range(len(labels)), key=lambda j: labels[j].startswith("object"))
    ax.legend([handles[j] for j in order], [labels[j] for j in order], loc="best")


def plot_trial(trial_dir: str | Path, path: str | Path, /, *,
               marker_set: MarkerSet = DEFAULT_MARKER_SET, dpi: int | None = None) -> list[Path]:
    """Draw the Fig. 3.2-style panels of one analysed trial and write the image atomically.

    Args:
        trial_dir: ``DIR/<trial_id>`` with ``kinematics.csv`` and ``events.json``.
        path: Output image; the format follows the suffix (``.png``, ``.pdf``, ``.svg``); a
            ``.png`` also gets a ``.pdf`` beside it.
        marker_set: Marker set used for the posture panel's chains.
        dpi: Resolution of raster output [dots per inch]; default the project's 150.

    Returns:
        The files written (the named one first).

    Raises:
        HumanobsError: The folder or its files are missing or malformed.
    """
    trial_dir = Path(trial_dir)
    kin, events = read_trial_outputs(trial_dir)
    t = kin["time_s"].to_numpy(dtype=float)
    col = {c: kin[c].to_numpy(dtype=float) for c in KINEMATICS_COLUMNS}
    t_a = events.get("T_a_s")
    t_a_s = float(t_a) if isinstance(t_a, (int, float)) and math.isfinite(t_a) else None

    fig, axes = new_figure(2, 3, width_in=12.0, height_in=7.2)
    (ax_a, ax_b, ax_c), (ax_d, ax_e, ax_f) = axes

    _posture_panel(ax_a, kin, marker_set, t_a_s)
    ax_a.set_title("(a) posture (start / T_a / end)")

    def time_panel(ax: Any, title: str, series: list[tuple[str, str]]) -> None:
        values = [_delta(col[name]) for name, _ in series]
        for v, (_, label) in zip(values, series, strict=True):
            ax.plot(t, v, label=label)
        _shade_gaps(ax, t, [col[name] for name, _ in series])
        _mark_t_a(ax, t_a_s)
        ensure_min_span(ax, values, MIN_ANGLE_SPAN_DEG)
        ax.set_title(title)
        ax.set_xlabel("time [s]")
        ax.set_ylabel("change of angle [deg]")
        ax.grid(color="0.92")
        ax.legend(loc="best")

    time_panel(ax_b, "(b) fingertip angles",
               [("theta_ia", r"$\Delta\theta_{ia}$"), ("theta_ta", r"$\Delta\theta_{ta}$")])
    time_panel(ax_c, "(c) index finger joints",
               [("theta_i1", r"$\Delta\theta_{i1}$"), ("theta_i2", r"$\Delta\theta_{i2}$"),
                ("theta_i3", r"$\Delta\theta_{i3}$")])
    time_panel(ax_d, "(d) thumb joints",
               [("theta_t1", r"$\Delta\theta_{t1}$"), ("theta_t2", r"$\Delta\theta_{t2}$")])

    x, y = col["pB_x_mm"], col["pB_y_mm"]
    ax_e.plot(x, y, color="#d95f0e", label="$p_B$")
    ok = np.flatnonzero(np.isfinite(x) & np.isfinite(y))
    if ok.size:
        ax_e.plot(x[ok[0]], y[ok[0]], "o", color="#2ca25f", label="start", clip_on=False)
        ax_e.plot(x[ok[-1]], y[ok[-1]], "s", color="#de2d26", label="end", clip_on=False)
        if t_a_s is not None:
            i = int(np.nanargmin(np.abs(t - t_a_s)))
            if np.isfinite(x[i]) and np.isfinite(y[i]):
                ax_e.plot(x[i], y[i], "^", color="0.2", label="T_a", clip_on=False)
        ax_e.legend(loc="best")
    else:
        ax_e.text(0.5, 0.5, "object centre never visible", ha="center", va="center",
                  transform=ax_e.transAxes, color="0.5")
    ax_e.set_aspect("equal", adjustable="datalim")
    ax_e.margins(0.08)
    ax_e.set_title(r"(e) trajectory of $p_B$")
    ax_e.set_xlabel(r"$p_{Bx}$ [mm]")
    ax_e.set_ylabel(r"$p_{By}$ [mm]")
    ax_e.grid(color="0.92")

    d_y, d_theta = _delta(y), _delta(col["theta_B_deg"])
    l1 = ax_f.plot(t, d_y, color="#d95f0e", label=r"$\Delta p_{By}$")
    ax_f.set_ylabel(r"$\Delta p_{By}$ [mm]", color="#d95f0e")
    ax_f.set_xlabel("time [s]")
    ensure_min_span(ax_f, d_y, MIN_HEIGHT_SPAN_MM)
    ax_f2 = ax_f.twinx()
    ax_f2.spines["right"].set_visible(True)
    l2 = ax_f2.plot(t, d_theta, color="#3182bd", label=r"$\Delta\theta_B$")
    ax_f2.set_ylabel(r"$\Delta\theta_B$ [deg]", color="#3182bd")
    ensure_min_span(ax_f2, d_theta, MIN_ANGLE_SPAN_DEG)
    gap = _shade_gaps(ax_f, t, [y, col["theta_B_deg"]])
    t_line = _mark_t_a(ax_f, t_a_s)
    if t_a_s is not None:
        ax_f.annotate(f"$T_a$ = {t_a_s:.2f} s", xy=(t_a_s, 0.95),
                      xycoords=("data", "axes fraction"), xytext=(4, 0),
                      textcoords="offset points", fontsize=8, va="top")
    extra = [h for h in (t_line, gap) if h is not None]
    legend_outside(ax_f2, handles=l1 + l2 + extra, where="below", ncols=len(l1 + l2 + extra))
    ax_f.set_title(r"(f) object height and rotation")
    ax_f.grid(color="0.92")

    pattern = events.get("pattern")
    extra_title = f", T_a = {t_a_s:.2f} s" if t_a_s is not None else ""
    if events.get("initial_adjustment"):
        extra_title += ", initial adjustment"
    fig.suptitle(f"trial {trial_dir.name}: pattern {pattern}{extra_title}", fontsize=11)
    return save_figure(fig, path, dpi=dpi)
