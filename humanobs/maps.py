"""Grasp-pattern classification maps (dissertation Sec. 2.2.2, Fig. 2.3).

From the per-trial table (``trials.csv`` of ``scalegrasp analyze``) to the number of subjects who
took each grasp pattern for each object, and a figure of it. An *object* is a (cross-section shape,
surface, circumference) triple; its normalised size d_h = L_o / L_h depends on the subject's hand,
so an object is placed at the mean over subjects of their (per-subject mean) d_h.

Only rows with ``status == "ok"`` are counted. A subject who took the same pattern several times on
one object counts once for that pattern; one who took several patterns counts once for each. When
the table has no ``subject`` values, every trial counts as a subject of its own.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np
import pandas as pd

from humanobs.exceptions import HumanobsError
from humanobs.manifest import SURFACES
from humanobs.objects import SHAPES
from humanobs.patterns import PATTERNS
from scalegrasp_common.figstyle import new_figure, save_figure

PATTERN_ORDER: tuple[str, ...] = PATTERNS
"""Canonical order of the grasp patterns (pattern-1 ... pattern-4, then DAM)."""

PATTERN_COLORS: dict[str, str] = {
    "direct": "#4C72B0",
    "sliding": "#DD8452",
    "rolling": "#55A868",
    "regrasping": "#C44E52",
    "dam": "#8172B3",
}
_OTHER_COLORS = ("#937860", "#DA8BC3", "#8C8C8C", "#CCB974", "#64B5CD")
_PATTERN_LABELS = {
    "direct": "pattern-1 direct",
    "sliding": "pattern-2 sliding",
    "rolling": "pattern-3 rolling",
    "regrasping": "pattern-4 regrasping",
    "dam": "DAM",
}

TRIALS_COLUMNS: tuple[str, ...] = (
    "trial_id", "status", "pattern", "d_h", "object_shape", "surface", "object_circumference_mm",
)
"""Columns of ``trials.csv`` that :func:`pattern_counts` needs (``subject`` is optional)."""

COUNT_COLUMNS: tuple[str, ...] = (
    "object_shape", "surface", "object_circumference_mm", "d_h_mean", "pattern", "n_subjects",
)
"""Columns of the long-format counts table."""


def _order_key(values: Sequence[str], canonical: Sequence[str]) -> list[str]:
    known = [v for v in canonical if v in values]
    return known + sorted(v for v in set(values) if v not in canonical)


def pattern_counts(trials: pd.DataFrame, /) -> pd.DataFrame:
    """Count subjects per grasp pattern per object.

    Args:
        trials: One row per trial with at least :data:`TRIALS_COLUMNS` (``subject`` optional).

    Returns:
        Long table with :data:`COUNT_COLUMNS`: for every object (ordered by shape, surface, then
        ``d_h_mean`` ascending) one row per pattern (every pattern of :data:`PATTERN_ORDER`, zero
        counts included, then any other pattern seen), ``n_subjects`` an int.

    Raises:
        HumanobsError: A needed column is missing, or an ok row has no pattern or a non-numeric
            d_h / circumference.
    """
    missing = [c for c in TRIALS_COLUMNS if c not in trials.columns]
    if missing:
        raise HumanobsError(
            f"trials table is missing column(s) {', '.join(missing)}; needed: "
            f"{', '.join(TRIALS_COLUMNS)} (as written by `scalegrasp analyze`)"
        )
    status = trials["status"].astype(str).str.strip()
    ok = trials.loc[status == "ok"].copy()
    ok["pattern"] = ok["pattern"].astype("string").str.strip()
    bad_pattern = ok["pattern"].isna() | (ok["pattern"] == "")
    if bad_pattern.any():
        ids = ", ".join(map(str, ok.loc[bad_pattern, "trial_id"].head(5)))
        raise HumanobsError(f"status=ok rows without a pattern (trial_id {ids})")
    for col in ("d_h", "object_circumference_mm"):
        num = pd.to_numeric(ok[col], errors="coerce")
        bad = num.isna() | ~np.isfinite(num.to_numpy(dtype=float, na_value=np.nan))
        if bad.any():
            ids = ", ".join(map(str, ok.loc[bad, "trial_id"].head(5)))
            raise HumanobsError(f"status=ok rows with a non-numeric {col!r} (trial_id {ids})")
        ok[col] = num.astype(float)
    ok["object_shape"] = ok["object_shape"].astype(str)
    ok["surface"] = ok["surface"].astype(str)
    if "subject" in ok.columns:
        subj = ok["subject"].astype("string").str.strip()
        fallback = "trial:" + ok["trial_id"].astype(str)
        ok["_subject"] = subj.where(subj.notna() & (subj != ""), fallback)
    else:
        ok["_subject"] = "trial:" + ok["trial_id"].astype(str)
    ok["pattern"] = ok["pattern"].astype(str)

    keys = ["object_shape", "surface", "object_circumference_mm"]
    seen = ok["pattern"].unique().tolist()
    patterns = [*PATTERN_ORDER, *sorted(p for p in seen if p not in PATTERN_ORDER)]
    if ok.empty:
        return pd.DataFrame({c: pd.Series(dtype=t) for c, t in zip(
            COUNT_COLUMNS, (str, str, float, float, str, int), strict=True)})
    per_subject = ok.groupby([*keys, "_subject"], sort=False)["d_h"].mean()
    d_h_mean = per_subject.groupby(level=keys, sort=False).mean().rename("d_h_mean").reset_index()
    n = (ok.groupby([*keys, "pattern"], sort=False)["_subject"].nunique()
         .rename("n_subjects").reset_index())
    shapes = _order_key(d_h_mean["object_shape"].unique().tolist(), SHAPES)
    surfaces = _order_key(d_h_mean["surface"].unique().tolist(), SURFACES)
    d_h_mean["_shape"] = d_h_mean["object_shape"].map({s: i for i, s in enumerate(shapes)})
    d_h_mean["_surface"] = d_h_mean["surface"].map({s: i for i, s in enumerate(surfaces)})
    objects = d_h_mean.sort_values(["_shape", "_surface", "d_h_mean", "object_circumference_mm"],
                                   kind="stable")[[*keys, "d_h_mean"]]
    grid = objects.merge(pd.DataFrame({"pattern": patterns}), how="cross")
    grid["_p"] = grid["pattern"].map({p: i for i, p in enumerate(patterns)})
    out = grid.merge(n, on=[*keys, "pattern"], how="left")
    out["n_subjects"] = out["n_subjects"].fillna(0).astype(int)
    return out[list(COUNT_COLUMNS)].reset_index(drop=True)


def _draw_section(ax: object, shape: str, surface: str) -> None:
    from matplotlib.patches import Circle, Polygon, RegularPolygon

    face = "black" if surface == "rubber" else "white"
    style = {"facecolor": face, "edgecolor": "black", "linewidth": 1.2}
    if shape == "circle":
        patch = Circle((0.0, 0.0), 0.9, **style)
    elif shape == "hexagon":
        patch = RegularPolygon((0.0, 0.0), 6, radius=0.95, orientation=np.pi / 6, **style)
    elif shape == "rectangle":
        patch = Polygon([(-0.75, -0.75), (0.75, -0.75), (0.75, 0.75), (-0.75, 0.75)], **style)
    elif shape == "triangle":
        patch = RegularPolygon((0.0, -0.2), 3, radius=1.0, **style)
    else:
        ax.text(0.0, 0.0, "?", ha="center", va="center")  # type: ignore[attr-defined]
        patch = None
    if patch is not None:
        ax.add_patch(patch)  # type: ignore[attr-defined]
    ax.set_xlim(-1.1, 1.1)  # type: ignore[attr-defined]
    ax.set_ylim(-1.1, 1.1)  # type: ignore[attr-defined]
    ax.set_aspect("equal")  # type: ignore[attr-defined]
    ax.axis("off")  # type: ignore[attr-defined]


def plot_classification_map(counts: pd.DataFrame, path: str | Path, /, *,
                            title: str | None = None, dpi: int | None = None) -> list[Path]:
    """Draw the classification map (Fig. 2.3 style) and write it atomically.

    One panel per (shape, surface) present, rows = shapes, columns = surfaces; in each panel one
    stacked bar per object at its d_h (labels under the bars), a colour per pattern, the
    cross-section drawn in the corner (white = paper, black = rubber) and a common legend.

    Args:
        counts: The output of :func:`pattern_counts` (:data:`COUNT_COLUMNS`).
        path: Output image; the format follows the suffix (``.png``, ``.pdf``, ``.svg``); a
            ``.png`` also gets a ``.pdf`` beside it (``scalegrasp_common.figstyle.save_figure``).
        title: Figure title (default: a description with the number of objects).
        dpi: Resolution of raster output [dots per inch]; default the project's 150.

    Returns:
        The files written (the named one first).

    Raises:
        HumanobsError: ``counts`` lacks columns or is empty.
    """
    from matplotlib.patches import Patch
    from matplotlib.ticker import MaxNLocator

    missing = [c for c in COUNT_COLUMNS if c not in counts.columns]
    if missing:
        raise HumanobsError(f"counts table is missing column(s) {', '.join(missing)}")
    if counts.empty:
        raise HumanobsError("no counts to plot (no status=ok trials)")
    keys = ["object_shape", "surface", "object_circumference_mm"]
    patterns = list(dict.fromkeys(counts["pattern"]))
    colors = dict(PATTERN_COLORS)
    others = iter(_OTHER_COLORS * 4)
    for p in patterns:
        colors.setdefault(p, next(others))
    shapes = list(dict.fromkeys(counts["object_shape"]))
    surfaces = _order_key(counts["surface"].unique().tolist(), SURFACES)
    totals = counts.groupby(keys, sort=False)["n_subjects"].sum()
    y_top = max(1, int(totals.max())) * 1.45

    n_rows, n_cols = len(shapes), len(surfaces)
    fig, axes = new_figure(n_rows, n_cols, width_in=4.2 * n_cols + 0.6,
                           height_in=2.4 * n_rows + 1.2, squeeze=False, sharey=True)
    for r, shape in enumerate(shapes):
        for c, surface in enumerate(surfaces):
            ax = axes[r][c]
            sub = counts[(counts["object_shape"] == shape) & (counts["surface"] == surface)]
            objects = sub.drop_duplicates(keys)[[*keys, "d_h_mean"]].reset_index(drop=True)
            ax.set_title(f"{shape}, {surface}")
            icon = ax.inset_axes((0.015, 0.70, 0.13, 0.28))
            _draw_section(icon, shape, surface)
            ax.set_ylim(0, y_top)
            ax.yaxis.set_major_locator(MaxNLocator(integer=True))
            ax.grid(axis="y", color="0.9", zorder=0)
            if objects.empty:
                ax.text(0.5, 0.45, "no trials", transform=ax.transAxes, ha="center",
                        va="center", color="0.5")
                ax.set_xticks([])
                continue
            x = np.arange(len(objects))
            bottom = np.zeros(len(objects))
            for p in patterns:
                h = np.array([
                    int(sub.loc[(sub["object_circumference_mm"] == o.object_circumference_mm)
                                & (sub["pattern"] == p), "n_subjects"].sum())
                    for o in objects.itertuples()
                ], dtype=float)
                ax.bar(x, h, bottom=bottom, width=0.7, color=colors[p], edgecolor="white",
                       linewidth=0.6, zorder=2)
                for xi, hi, bi in zip(x, h, bottom, strict=True):
                    if hi >= 1 and len(objects) <= 12:
                        ax.text(xi, bi + hi / 2, f"{int(hi)}", ha="center", va="center",
                                fontsize=7, color="white", zorder=3)
                bottom += h
            ax.set_xticks(x)
            ax.set_xticklabels([f"{d:.2f}" for d in objects["d_h_mean"]], fontsize=8,
                               rotation=0 if len(objects) <= 8 else 90)
            ax.set_xlim(-0.6, max(len(objects), 4) - 0.4)
            if r == n_rows - 1:
                ax.set_xlabel("objects by $d_h = L_o / L_h$")
            if c == 0:
                ax.set_ylabel("No. of subjects")
    handles = [Patch(facecolor=colors[p], label=_PATTERN_LABELS.get(p, p)) for p in patterns]
    fig.legend(handles=handles, loc="outside lower center", frameon=False,
               ncols=min(len(handles), 5 if n_cols > 1 else 3))
    n_objects = len(counts.drop_duplicates(keys))
    plural = "object" if n_objects == 1 else "objects"
    fig.suptitle(title or f"Grasp pattern classification map ({n_objects} {plural})",
                 fontsize=11)
    return save_figure(fig, path, dpi=dpi)
