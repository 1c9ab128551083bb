"""k_theta x delta_theta_p lift-map figures in the style of dissertation Fig. 4.7 / 4.12.

Each map has one colour and two regions, drawn so that neither hides the other:

* the sufficient region (eq. 4.17: the lift is guaranteed) is hatched, bounded by a thick, pale
  solid line k_theta*(delta_theta_p);
* the CSM region (Fig. 4.5: the contact stiffness model lifts the object) is a light fill bounded
  by a thin dashed line, drawn on top of the sufficient boundary.

The legend lists only the regions that are drawn; a region that is empty at the map's parameters
is said so in a note inside the panel, together with the side of the boundaries on which the
object lifts. Several maps (alpha, H_object or K_P values) share one figure. The figure uses the
project style (:mod:`scalegrasp_common.figstyle`); matplotlib is imported inside the functions (no
side effects at import).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from transfer.exceptions import InvalidParameter
from transfer.liftmap import LiftMap

_HATCHES = ("///", "\\\\\\", "|||", "---", "xxx", "...", "+++", "ooo")
_FILL_ALPHA = 0.16
_SUFFICIENT_LW = 3.2
_CSM_LW = 1.3


def default_label(lift: LiftMap, /, varying: Sequence[str] = ("alpha", "h")) -> str:
    """A short legend label naming the parameters that vary between maps."""
    parts = []
    if "alpha" in varying:
        parts.append(f"alpha = {lift.alpha_deg:g} deg")
    if "h" in varying:
        parts.append(f"H = {lift.h_object_mm:g} mm")
    if "kp" in varying:
        kp = np.asarray(lift.kp_N_per_mm)
        if np.allclose(kp, kp[0, 0] * np.eye(3)):
            parts.append(f"K_P = {kp[0, 0]:g} I N/mm")
        else:
            parts.append(f"K_P = coupled ({kp[0, 0]:g} diag) N/mm")
    return ", ".join(parts)


def lift_side(mask: np.ndarray, /) -> str:
    """On which side of its boundary a (K, D) region over k_theta x delta_theta_p lies.

    Returns:
        ``"above"`` when in every delta_theta_p column the region is the cells from some k_theta
        upwards (larger k_theta lifts), ``"below"`` for the mirror case, ``"inside"`` otherwise,
        ``"empty"`` for no cell.
    """
    m = np.asarray(mask, dtype=bool)
    if not m.any():
        return "empty"
    step = np.diff(m.astype(np.int8), axis=0)
    if (step >= 0).all():
        return "above"
    if (step <= 0).all():
        return "below"
    return "inside"


@dataclass(frozen=True)
class DrawnRegions:
    """What :func:`draw_lift_regions` put on the axes for one map.

    Attributes:
        handles: legend handles, one per region drawn (sufficient first).
        empty: names of the regions with no cell at this map's parameters
            (``"sufficient"``, ``"CSM"``).
        sides: side of the boundary where the object lifts, per drawn region (:func:`lift_side`).
    """

    handles: tuple[Any, ...]
    empty: tuple[str, ...]
    sides: tuple[str, ...]


def draw_lift_regions(ax: Any, lift: LiftMap, /, *, color: Any, label: str,
                      hatch: str = "///", widen: float = 0.0) -> DrawnRegions:
    """Draw ``lift``'s sufficient (hatched, thick pale line) and CSM (fill, dashed) regions.

    Args:
        ax: matplotlib Axes with x = delta_theta_p [deg], y = k_theta [N m/rad].
        lift: the map.
        color: its colour.
        label: its name in the legend entries.
        hatch: hatch pattern of the sufficient region.
        widen: extra width of both boundary lines [pt]: give the maps drawn first wider lines,
            so that where boundaries of several maps coincide each stays visible.

    Returns:
        The legend handles of the regions drawn and the names of the empty ones.
    """
    from matplotlib.colors import to_rgba
    from matplotlib.patches import Patch

    x, y = np.asarray(lift.delta_theta_p_deg), np.asarray(lift.k_theta_Nm_per_rad)
    suff, csm = np.asarray(lift.sufficient, bool), np.asarray(lift.csm, bool)
    handles: list[Any] = []
    empty: list[str] = []
    sides: list[str] = []
    two_d = len(x) > 1 and len(y) > 1
    if suff.any():
        side = lift_side(suff)
        top = float(y.max())
        k_star = np.asarray(lift.k_theta_star_Nm_per_rad, dtype=float)
        inside = np.isfinite(k_star) & (k_star <= top)
        if side == "above" and inside.sum() > 1:  # the exact boundary k_theta*, hatched above
            k_line = np.where(inside, np.maximum(k_star, float(y.min())), np.nan)
            ax.fill_between(x, k_line, top, where=inside, facecolor="none", edgecolor=color,
                            hatch=hatch, linewidth=0.0, zorder=1)
            ax.plot(x, k_line, color=color, lw=_SUFFICIENT_LW + widen, alpha=0.5,
                    solid_capstyle="butt", zorder=2)
        elif two_d:
            filled = ax.contourf(x, y, suff.astype(float), levels=[0.5, 1.5], colors="none",
                                 hatches=[hatch], zorder=1)
            filled.set_edgecolor(color)  # the hatch takes the edge colour
            ax.contour(x, y, suff.astype(float), levels=[0.5], colors=[color],
                       linewidths=_SUFFICIENT_LW + widen, alpha=0.5, zorder=2)
        handles.append(Patch(facecolor="none", edgecolor=color, hatch=hatch, linewidth=1.5,
                             label=f"{label}: sufficient (eq. 4.17)"))
        sides.append(side)
    else:
        empty.append("sufficient")
    if csm.any():
        if two_d:
            ax.contourf(x, y, csm.astype(float), levels=[0.5, 1.5],
                        colors=[to_rgba(color, _FILL_ALPHA)], zorder=0.5)
            ax.contour(x, y, csm.astype(float), levels=[0.5], colors=[color],
                       linewidths=_CSM_LW + widen, linestyles="--", zorder=3)
        handles.append(Patch(facecolor=to_rgba(color, _FILL_ALPHA), edgecolor=color,
                             linestyle="--", linewidth=_CSM_LW,
                             label=f"{label}: CSM lifts (Fig. 4.5)"))
        sides.append(lift_side(csm))
    else:
        empty.append("CSM")
    return DrawnRegions(tuple(handles), tuple(empty), tuple(sides))


def lift_note(sides: Sequence[str], empties: Sequence[tuple[str, Sequence[str]]], /) -> str:
    """The panel note: where the object lifts, and which regions are empty at these parameters.

    Args:
        sides: :func:`lift_side` of every drawn region.
        empties: ``(map label, empty region names)`` per map.
    """
    drawn = [s for s in sides if s != "empty"]
    if not drawn:
        lines = ["no sufficient region and no CSM lift at these parameters"]
    elif set(drawn) == {"above"}:
        lines = [r"object lifts above each boundary (larger $k_\theta$)"]
    elif set(drawn) == {"below"}:
        lines = [r"object lifts below each boundary (smaller $k_\theta$)"]
    else:
        lines = ["object lifts inside the hatched / shaded regions"]
    for label, names in empties:
        if names and drawn:
            what = " and ".join(("sufficient region" if n == "sufficient" else "CSM lift")
                                for n in names)
            lines.append(f"{label}: no {what} at these parameters")
    return "\n".join(lines)


def place_note(ax: Any, text: str, masks: Sequence[np.ndarray], /) -> Any:
    """Write ``text`` in the corner of ``ax`` that the (K, D) region masks cover least."""
    corners = {"lower right": (0.98, 0.03, "right", "bottom"),
               "lower left": (0.02, 0.03, "left", "bottom"),
               "upper right": (0.98, 0.97, "right", "top"),
               "upper left": (0.02, 0.97, "left", "top")}
    cover = dict.fromkeys(corners, 0.0)
    for m in masks:
        m = np.asarray(m, bool)
        if m.size == 0:
            continue
        k, d = m.shape
        lo_k, hi_k = m[: max(k // 2, 1)], m[k // 2:]
        for name, part in (("lower", lo_k), ("upper", hi_k)):
            w = part.shape[1]
            cover[f"{name} left"] += float(part[:, : max(w // 2, 1)].mean())
            cover[f"{name} right"] += float(part[:, w // 2:].mean())
    best = min(corners, key=lambda c: (cover[c], list(corners).index(c)))
    x, y, ha, va = corners[best]
    return ax.text(x, y, text, transform=ax.transAxes, ha=ha, va=va, fontsize=8, zorder=5,
                   bbox={"facecolor": "white", "edgecolor": "0.7", "alpha": 0.9,
                         "boxstyle": "round,pad=0.3"})


def plot_lift_maps(
    maps: Sequence[LiftMap],
    path: str | Path | None = None,
    /,
    *,
    labels: Sequence[str] | None = None,
    title: str | None = None,
    log_k: bool = True,
    marks: Sequence[tuple[Any, ...]] | None = None,
):
    """Draw one or more lift maps on one axes (and save the figure when ``path`` is given).

    Args:
        maps: The maps (same or different grids).
        path: Output file (.png/.pdf/.svg), written atomically with
            :func:`scalegrasp_common.figstyle.save_figure` (a ``.png`` gets a ``.pdf`` beside it).
        labels: One legend label per map (default: :func:`default_label`).
        title: Figure title.
        log_k: Logarithmic k_theta axis.
        marks: Points to mark with a star, each ``(delta_theta_p_deg, k_theta_Nm_per_rad,
            label)`` or ``(..., label, map_index)``; the star takes the colour of map
            ``map_index`` (default: its position in ``marks``) and a legend entry ``label``
            (e.g. a plan's chosen SPCM parameters).

    Returns:
        The matplotlib ``Figure`` (not registered with pyplot; the legend is beside the axes and
        lists only what is drawn; the note on empty regions and the lifting side is in the panel).

    Raises:
        InvalidParameter: no maps, or a label count that does not match.
    """
    from matplotlib import colormaps

    from scalegrasp_common.figstyle import legend_outside, new_figure, save_figure, styled

    if not maps:
        raise InvalidParameter("`maps` must contain at least one LiftMap")
    if labels is not None and len(labels) != len(maps):
        raise InvalidParameter(f"need {len(maps)} labels, got {len(labels)}")
    labels = list(labels) if labels is not None else [default_label(m) for m in maps]
    colors = colormaps["tab10"].colors
    fig, ax = new_figure(width_in=9.0, height_in=4.8)
    handles: list[Any] = []
    sides: list[str] = []
    empties: list[tuple[str, tuple[str, ...]]] = []
    with styled():
        for i, (lm, label) in enumerate(zip(maps, labels, strict=True)):
            drawn = draw_lift_regions(ax, lm, color=colors[i % len(colors)], label=label,
                                      hatch=_HATCHES[i % len(_HATCHES)],
                                      widen=1.2 * (len(maps) - 1 - i))
            handles.extend(drawn.handles)
            sides.extend(drawn.sides)
            empties.append((label, drawn.empty))
        if log_k:
            ax.set_yscale("log")
        ax.set_xlabel(r"$\Delta\theta_p$ [deg]")
        ax.set_ylabel(r"$k_\theta$ [N m/rad]")
        ax.set_xlim(min(float(m.delta_theta_p_deg.min()) for m in maps),
                    max(float(m.delta_theta_p_deg.max()) for m in maps))
        ax.set_ylim(min(float(m.k_theta_Nm_per_rad.min()) for m in maps),
                    max(float(m.k_theta_Nm_per_rad.max()) for m in maps))
        ax.grid(True, which="both", alpha=0.25)
        for j, mark in enumerate(marks or ()):
            if len(mark) not in (3, 4):
                raise InvalidParameter(
                    f"marks[{j}] must be (delta_theta_p_deg, k_theta_Nm_per_rad, label[, "
                    f"map_index]), got {mark!r}")
            index = int(mark[3]) if len(mark) == 4 else j
            (star,) = ax.plot(float(mark[0]), float(mark[1]), marker="*", ms=15, ls="",
                              color=colors[index % len(colors)], mec="k", clip_on=False,
                              zorder=6, label=str(mark[2]))
            handles.append(star)
        place_note(ax, lift_note(sides, empties),
                   [m.sufficient for m in maps] + [m.csm for m in maps])
        legend_outside(ax, handles=handles)
        ax.set_title(title or r"$k_\theta$ - $\Delta\theta_p$ lift map")
    if path is not None:
        save_figure(fig, path)
    return fig
