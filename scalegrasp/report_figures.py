"""Tables and figures of the demo report that no package draws itself.

* :func:`accuracy_tables`: the analysis against the synthetic ground truth (pattern confusion,
  T_a error);
* :func:`success_summary` and :func:`plot_success_map`: simulated success over shape x size x
  surface (dissertation Fig. 5.5 style);
* :func:`extract_frames` and :func:`plot_frames`: still frames of a rendered grasp video.

Figures use the project style (:mod:`scalegrasp_common.figstyle`: ``new_figure`` and
``save_figure``, which writes the PNG and a PDF beside it, atomically); matplotlib and OpenCV are
imported when drawing.
"""

from __future__ import annotations

import json
import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from scalegrasp.errors import ScalegraspError
from scalegrasp_common.io import write_with

PATTERN_ORDER: tuple[str, ...] = ("direct", "sliding", "rolling", "regrasping", "dam")
SHAPE_ORDER: tuple[str, ...] = ("circle", "hexagon", "rectangle", "triangle")


def _truth_t_a(truth_dir: Path, trial_id: str) -> float:
    try:
        data = json.loads((truth_dir / trial_id / "events.json").read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return math.nan
    v = data.get("T_a_s")
    return float(v) if isinstance(v, (int, float)) else math.nan


def accuracy_tables(
    trials: pd.DataFrame, truth_dir: str | Path, /
) -> tuple[pd.DataFrame, pd.DataFrame, pd.DataFrame]:
    """Compare the analysis with the synthetic ground truth.

    Args:
        trials: ``trials.csv`` of the analysis, with the manifest's ``true_pattern`` column.
        truth_dir: ``<synth>/truth`` (``<trial_id>/events.json`` holds the true ``T_a_s``).

    Returns:
        ``(per_trial, confusion, summary)``: per trial (trial_id, subject, object_shape, surface,
        d_h, status, true_pattern, pattern, correct 0/1, true_T_a_s, T_a_s, T_a_error_s);
        the confusion counts over ok trials (rows: true pattern, columns: detected, plus
        ``recall``); a one-row summary (n_trials, n_ok, pattern_accuracy, n_dam_true,
        T_a_detected, T_a_mae_s, T_a_max_error_s).

    Raises:
        ScalegraspError: ``trials`` has no ``true_pattern`` column.
    """
    if "true_pattern" not in trials.columns:
        raise ScalegraspError("trials table has no `true_pattern` column: the accuracy needs "
                              "the synthetic manifest's ground truth")
    truth_dir = Path(truth_dir)
    cols = [c for c in ("trial_id", "subject", "object_shape", "surface", "d_h", "status",
                        "true_pattern", "pattern") if c in trials.columns]
    per = trials[cols].copy()
    ok = per["status"] == "ok"
    per["correct"] = ((per["pattern"] == per["true_pattern"]) & ok).astype(int)
    per["true_T_a_s"] = [_truth_t_a(truth_dir, str(t)) for t in per["trial_id"]]
    per["T_a_s"] = pd.to_numeric(trials.get("T_a_s"), errors="coerce")
    per["T_a_error_s"] = per["T_a_s"] - per["true_T_a_s"]
    seen = [p for p in dict.fromkeys([*per["true_pattern"].dropna(), *per["pattern"].dropna()])
            if p not in PATTERN_ORDER]
    labels = [*PATTERN_ORDER, *sorted(map(str, seen))]
    okp = per[ok]
    confusion = pd.crosstab(pd.Categorical(okp["true_pattern"], categories=labels),
                            pd.Categorical(okp["pattern"], categories=labels), dropna=False)
    confusion.index.name, confusion.columns.name = "true_pattern", None
    confusion = confusion.astype(int)
    totals = confusion.sum(axis=1)
    diag = pd.Series(np.diag(confusion.to_numpy()), index=confusion.index)
    confusion["recall"] = (diag / totals.where(totals > 0)).round(3)
    confusion = confusion.reset_index()
    dam = per[per["true_pattern"] == "dam"]
    err = dam["T_a_error_s"].abs().dropna()
    summary = pd.DataFrame([{
        "n_trials": len(per),
        "n_ok": int(ok.sum()),
        "pattern_accuracy": round(float(okp["correct"].mean()), 4) if len(okp) else math.nan,
        "n_dam_true": len(dam),
        "T_a_detected": int(dam["T_a_s"].notna().sum()),
        "T_a_mae_s": round(float(err.mean()), 4) if len(err) else math.nan,
        "T_a_max_error_s": round(float(err.max()), 4) if len(err) else math.nan,
    }])
    return per, confusion, summary


def success_summary(results: pd.DataFrame, /) -> pd.DataFrame:
    """Success rate per (surface, shape) and overall: n, n_success, success_rate in [0, 1]."""
    df = results.assign(success=results["success"].fillna(False).astype(bool))
    g = df.groupby(["surface", "shape"], sort=False)["success"]
    out = pd.DataFrame({"n": g.size(), "n_success": g.sum().astype(int)}).reset_index()
    total = pd.DataFrame([{"surface": "all", "shape": "all", "n": len(df),
                           "n_success": int(df["success"].sum())}])
    out = pd.concat([out, total], ignore_index=True)
    out["success_rate"] = (out["n_success"] / out["n"]).round(4)
    return out


_ABBREV = {"dam_rotating": "dam+rot", "direct_rotating": "direct+rot",
           "sliding_rotating": "slide+rot", "regrasping_rotating": "regr+rot",
           "regrasping_rolling": "regr+roll", "regrasping": "regrasp", "sliding": "slide"}


def plot_success_map(results: pd.DataFrame, path: str | Path, /, *,
                     title: str | None = None) -> Path:
    """Fig. 5.5-style map: one panel per surface, shape on x, d_obj on y (one row per size).

    O (green) = success, X (red) = failure, triangle (grey) = the run raised an error; under each
    marker the strategy that ran last. Needs columns shape, surface, d_obj, success (and
    optionally executed, status). Written with :func:`scalegrasp_common.figstyle.save_figure`
    (a ``.png`` gets a ``.pdf`` beside it); returns ``path``.
    """
    from matplotlib.lines import Line2D

    from scalegrasp_common.figstyle import new_figure, save_figure, styled

    need = {"shape", "surface", "d_obj", "success"}
    if need - set(results.columns):
        raise ScalegraspError(f"results table lacks columns {sorted(need - set(results.columns))}")
    surfaces = list(dict.fromkeys(results["surface"]))
    shapes = [s for s in SHAPE_ORDER if s in set(results["shape"])]
    shapes += [s for s in dict.fromkeys(results["shape"]) if s not in shapes]
    sizes = sorted(set(float(d) for d in results["d_obj"]))
    n = max(len(surfaces), 1)
    fig, axes = new_figure(1, n, width_in=3.6 * n + 1.4,
                           height_in=1.0 + 0.7 * max(len(sizes), 2), squeeze=False,
                           sharey=True)
    axes = axes[0]
    with styled():
        _draw_success(fig, axes, results, surfaces, shapes, sizes, Line2D, title)
    return save_figure(fig, path)[0]


def _draw_success(fig: Any, axes: Any, results: pd.DataFrame, surfaces: list[Any],
                  shapes: list[Any], sizes: list[float], Line2D: Any, title: str | None
                  ) -> None:
    for ax, surface in zip(axes, surfaces, strict=False):
        sub = results[results["surface"] == surface]
        for _, r in sub.iterrows():
            x, y = shapes.index(r["shape"]), sizes.index(float(r["d_obj"]))
            status = str(r.get("status", "ok"))
            if status == "error":
                ax.scatter(x, y, marker="^", s=110, c="0.55")
            elif bool(r["success"]):
                ax.scatter(x, y, marker="o", s=150, facecolors="none", edgecolors="tab:green",
                           linewidths=2.2)
            else:
                ax.scatter(x, y, marker="x", s=110, c="tab:red", linewidths=2.2)
            label = r.get("executed")
            label = "" if not isinstance(label, str) else _ABBREV.get(label, label)
            ax.annotate(label, (x, y), xytext=(0, -11), textcoords="offset points",
                        ha="center", va="top", fontsize=6.5, color="0.25")
        mu = sub["mu"].iloc[0] if "mu" in sub.columns and len(sub) else math.nan
        ax.set_title(f"{surface}" + (f" (mu = {mu:.1f})" if math.isfinite(mu) else ""))
        ax.set_xticks(range(len(shapes)), shapes)
        ax.set_xlim(-0.6, len(shapes) - 0.4)
        ax.set_ylim(-0.8, len(sizes) - 0.4)
        ax.set_yticks(range(len(sizes)), [f"{d:g}" for d in sizes])
        ax.grid(True, alpha=0.25)
        ax.set_xlabel("cross-section")
    axes[0].set_ylabel("d_obj = H_object / D_tip")
    handles = [
        Line2D([], [], marker="o", ls="", mfc="none", mec="tab:green", mew=2, ms=10,
               label="success"),
        Line2D([], [], marker="x", ls="", c="tab:red", mew=2, ms=9, label="failure"),
        Line2D([], [], marker="^", ls="", c="0.55", ms=9, label="error"),
    ]
    fig.legend(handles=handles, loc="outside right center")
    fig.suptitle(title or "Simulated grasp success (strategy transfer)")


def frame_times(phases: Sequence[dict[str, Any]], sim_time_s: float, /, *,
                max_frames: int = 8) -> list[tuple[float, str]]:
    """(time [s], label) of the frames to show: the start of each phase and the end of the run.

    Phases with the same name in a row count once; at most ``max_frames`` (evenly thinned).
    """
    marks: list[tuple[float, str]] = []
    for p in sorted(phases, key=lambda p: float(p.get("t_start_s", 0.0))):
        name = str(p.get("phase", ""))
        t = float(p.get("t_start_s", 0.0))
        if marks and marks[-1][1].split(" ")[0] == name:
            continue
        marks.append((t, name))
    marks.append((float(sim_time_s), "end"))
    if len(marks) > max_frames:
        keep = np.unique(np.linspace(0, len(marks) - 1, max_frames).round().astype(int))
        marks = [marks[i] for i in keep]
    return marks


def extract_frames(video: str | Path, marks: Sequence[tuple[float, str]], out_dir: str | Path,
                   /, *, root: str | Path | None = None) -> pd.DataFrame:
    """Write the frames of ``video`` nearest to the times of ``marks`` as PNGs.

    Args:
        video: A video file readable by OpenCV.
        marks: (time [s], label) pairs.
        out_dir: Folder for ``frame_<k>.png``.
        root: Paths in the ``file`` column are relative to it (default: ``out_dir``'s parent).

    Returns:
        One row per written frame: k, label, time_s, frame, file.

    Raises:
        ScalegraspError: the video cannot be read or has no frames.
    """
    import cv2

    video, out_dir = Path(video), Path(out_dir)
    root = Path(root) if root is not None else out_dir.parent
    cap = cv2.VideoCapture(str(video))
    if not cap.isOpened():
        raise ScalegraspError(f"cannot open video {video}")
    fps = cap.get(cv2.CAP_PROP_FPS) or 30.0
    wanted = {max(round(t * fps), 0) for t, _ in marks}
    kept: dict[int, np.ndarray] = {}  # only the frames asked for: a video can be long
    last: np.ndarray | None = None
    n = 0
    ok, img = cap.read()
    while ok:
        if n in wanted:
            kept[n] = img
        last, n = img, n + 1
        ok, img = cap.read()
    cap.release()
    if last is None:
        raise ScalegraspError(f"video {video} has no frames")
    rows = []
    for k, (t, label) in enumerate(marks):
        idx = int(min(max(round(t * fps), 0), n - 1))
        frame = kept.get(idx, last)
        path = out_dir / f"frame_{k:02d}.png"
        write_with(path, lambda p, im=frame: _imwrite(p, im))
        rows.append({"k": k, "label": label, "time_s": round(idx / fps, 3), "frame": idx,
                     "file": path.relative_to(root).as_posix()})
    return pd.DataFrame(rows)


def _imwrite(path: Path, img: np.ndarray) -> None:
    import cv2

    if not cv2.imwrite(str(path), img):
        raise ScalegraspError(f"cannot write image {path}")


def plot_frames(frames: pd.DataFrame, root: str | Path, path: str | Path, /, *,
                title: str | None = None) -> Path:
    """Contact sheet of :func:`extract_frames`' PNGs (4 per row) with label and time."""
    import matplotlib.image as mpimg

    from scalegrasp_common.figstyle import new_figure, save_figure, styled

    if frames.empty:
        raise ScalegraspError("no frames to draw")
    n = len(frames)
    cols = min(4, n)
    rows = math.ceil(n / cols)
    fig, axes = new_figure(rows, cols, width_in=2.6 * cols, height_in=2.1 * rows + 0.3,
                           squeeze=False)
    axes = np.asarray(axes).ravel()
    with styled():
        for ax in axes:
            ax.axis("off")
        for ax, (_, r) in zip(axes, frames.iterrows(), strict=False):
            ax.imshow(mpimg.imread(Path(root) / r["file"]))
            ax.set_title(f"{r['label']}  t = {r['time_s']:.1f} s")
        if title:
            fig.suptitle(title)
    return save_figure(fig, path)[0]
