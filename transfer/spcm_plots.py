"""k_theta x delta_theta_p lift-map figures in the style of dissertation Fig. 4.7 / 4.12.

The sufficient region (eq. 4.17) is hatched and bounded by a thick line, the CSM region (Fig. 4.5)
is bounded by a thin line of the same colour; several maps (alpha, H_object or K_P values) share one
figure. matplotlib is imported inside the functions (no side effects at import).
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np

from transfer.exceptions import InvalidParameter
from transfer.liftmap import LiftMap

_HATCHES = ("///", "\\\\\\", "|||", "---", "xxx", "...", "+++", "ooo")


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


def plot_lift_maps(
    maps: Sequence[LiftMap],
    path: str | Path | None = None,
    /,
    *,
    labels: Sequence[str] | None = None,
    title: str | None = None,
    log_k: bool = True,
):
    """Draw one or more lift maps on one axes (and save the figure when ``path`` is given).

    Args:
        maps: The maps (same or different grids).
        path: Output file (.png/.pdf/.svg), written atomically by the caller's writer or here.
        labels: One legend label per map (default: :func:`default_label`).
        title: Figure title.
        log_k: Logarithmic k_theta axis.

    Returns:
        The matplotlib ``Figure``.

    Raises:
        InvalidParameter: no maps, or a label count that does not match.
    """
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    if not maps:
        raise InvalidParameter("`maps` must contain at least one LiftMap")
    if labels is not None and len(labels) != len(maps):
        raise InvalidParameter(f"need {len(maps)} labels, got {len(labels)}")
    labels = list(labels) if labels is not None else [default_label(m) for m in maps]
    colors = plt.get_cmap("tab10").colors
    fig, ax = plt.subplots(figsize=(10.0, 5.5), dpi=120)
    handles = []
    for i, (lm, label) in enumerate(zip(maps, labels, strict=True)):
        color = colors[i % len(colors)]
        x, y = lm.delta_theta_p_deg, lm.k_theta_Nm_per_rad
        suff = lm.sufficient
        csm = lm.csm.astype(float)
        top = float(y.max())
        k_star = np.asarray(lm.k_theta_star_Nm_per_rad, dtype=float)
        inside = np.isfinite(k_star) & (k_star < top)
        if inside.any():  # the exact boundary k_theta*(dtheta_p), hatched above
            k_line = np.where(inside, k_star, np.nan)
            ax.fill_between(
                x,
                k_line,
                top,
                where=inside,
                facecolor="none",
                edgecolor=color,
                hatch=_HATCHES[i % len(_HATCHES)],
                linewidth=0.0,
                interpolate=False,
            )
            ax.plot(x, k_line, color=color, lw=2.8)
        if len(x) > 1 and len(y) > 1:
            if csm.any():
                ax.contour(x, y, csm, levels=[0.5], colors=[color], linewidths=1.0)
        handles.append(
            Patch(
                facecolor="none",
                edgecolor=color,
                hatch=_HATCHES[i % len(_HATCHES)],
                label=f"{label}" + ("" if suff.any() else " (no sufficient region)"),
            )
        )
    handles.append(Line2D([], [], color="k", lw=2.8, label="sufficient condition (eq. 4.17)"))
    handles.append(Line2D([], [], color="k", lw=1.0, label="contact stiffness model (Fig. 4.5)"))
    if log_k:
        ax.set_yscale("log")
    ax.set_xlabel(r"$\Delta\theta_p$ [deg]")
    ax.set_ylabel(r"$k_\theta$ [N m/rad]")
    lo = min(float(m.delta_theta_p_deg.min()) for m in maps)
    hi = max(float(m.delta_theta_p_deg.max()) for m in maps)
    ax.set_xlim(lo, hi)
    ax.set_ylim(
        min(float(m.k_theta_Nm_per_rad.min()) for m in maps),
        max(float(m.k_theta_Nm_per_rad.max()) for m in maps),
    )
    ax.grid(True, which="both", alpha=0.25)
    ax.legend(
        handles=handles,
        loc="upper left",
        bbox_to_anchor=(1.01, 1.0),
        fontsize=8,
        framealpha=0.9,
        borderaxespad=0.0,
    )
    ax.set_title(
        title or r"$k_\theta$ - $\Delta\theta_p$ lift map (the object lifts above the lines)",
        fontsize=10,
    )
    fig.tight_layout()
    if path is not None:
        fig.savefig(path)
    return fig
