"""Figure of the guide-line map (dissertation Fig. 2.11); matplotlib is imported when drawing.

The figure uses the project style (:mod:`scalegrasp_common.figstyle`): a PNG at 150 dpi and a PDF
beside it.
"""

from __future__ import annotations

from pathlib import Path

from scalegrasp_common.figstyle import new_figure, save_figure
from transfer.geometry import d_tip_boundary
from transfer.guideline import GROUP_STRATEGIES, MAP_SHAPES, map_regions
from transfer.hand import Hand

_COLOURS = {
    "A": "#8fd694",
    "B1": "#8ecae6",
    "B2": "#ffb703",
    "C1": "#cdb4db",
    "C2": "#f4978e",
}


def plot_guideline_map(hand: Hand, path: str | Path, /, *, d_max: float = 3.0) -> list[Path]:
    """Draw both panels of Fig. 2.11 for ``hand`` and save to ``path`` (format from the suffix).

    Horizontal axis d_robot = L_o / L_r, vertical axis the section shape; regions coloured and
    labelled by group (size group / shape group; D2 rows hatched: rotating motion), with the
    boundaries ``pi D_tip / L_r`` and 1.0 drawn.

    Args:
        hand: The robot hand (L_r, D_tip).
        path: Output image (``.png``, ``.pdf``, ``.svg``); a ``.png`` also gets a ``.pdf``.
        d_max: Right end of the d_robot axis.

    Returns:
        The files written (the named one first).
    """
    from matplotlib.patches import Patch, Rectangle

    rows = map_regions(hand, d_max=d_max)
    b = d_tip_boundary(hand)
    fig, axes = new_figure(2, 1, width_in=9.0, height_in=6.6, sharex=True)
    panels = sorted({(not r["friction_small"], r["panel"]) for r in rows})
    for ax, (_, panel) in zip(axes, panels, strict=True):
        for r in (r for r in rows if r["panel"] == panel):
            y = MAP_SHAPES.index(r["shape"])
            lo, hi = float(r["d_robot_min"]), float(r["d_robot_max"])
            ax.add_patch(
                Rectangle(
                    (lo, y - 0.45), hi - lo, 0.9,
                    facecolor=_COLOURS[str(r["size_group"])],
                    edgecolor="0.3", linewidth=0.8,
                    hatch="//" if r["shape_group"] == "D2" else None,
                )
            )
            narrow = hi - lo < 0.25
            text = str(r["label"]) if narrow else f"{r['label']}\n{r['strategy']}"
            ax.text(
                (lo + hi) / 2, y, text, ha="center", va="center", fontsize=8,
                rotation=90 if narrow else 0,
                bbox={"facecolor": "white", "alpha": 0.8, "edgecolor": "none", "pad": 1.5},
            )
        for x, name in ((b, r"$\pi D_{tip}/L_r$" + f" = {b:.3f}"), (1.0, "1.0")):
            ax.axvline(x, color="k", linewidth=1.6, linestyle="--")
            ax.text(x, len(MAP_SHAPES) - 0.45, " " + name, ha="left", va="bottom", fontsize=8)
        ax.set_xlim(0.0, d_max)
        ax.set_ylim(-0.6, len(MAP_SHAPES) - 0.1)
        ax.set_yticks(range(len(MAP_SHAPES)), list(MAP_SHAPES))
        ax.set_title(f"({'ab'[axes.tolist().index(ax)]}) {panel}", loc="left")
        ax.set_ylabel("cross-section")
    axes[-1].set_xlabel(r"$d_{robot} = L_o / L_r$" + f"   (hand {hand.name!r}, L_r = "
                        f"{hand.l_r_mm:g} mm, D_tip = {hand.d_tip_mm:g} mm)")
    handles = [Patch(facecolor=c, edgecolor="0.3", label=f"{g}: {GROUP_STRATEGIES[g]}")
               for g, c in _COLOURS.items()]
    handles += [Patch(facecolor="white", edgecolor="0.3", label=f"D1: {GROUP_STRATEGIES['D1']}"),
                Patch(facecolor="white", edgecolor="0.3", hatch="//",
                      label=f"D2: {GROUP_STRATEGIES['D2']}")]
    fig.legend(handles=handles, loc="outside right center", title="Table 2.1")
    fig.suptitle("Guide-line map for choosing a grasp strategy (Fig. 2.11)")
    return save_figure(fig, path)
