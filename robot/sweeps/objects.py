"""Grasp experiments over object shape x size x surface (dissertation Fig. 5.1 for the DAM and
Fig. 5.5 for the GGS).

Each cell simulates one grasp of a column of the given shape with ``H_object = d_obj * D_tip`` and
the surface's friction. ``paper`` and ``rubber`` are two friction values: :data:`SURFACE_MU` (paper
on the links about 0.3-0.5, rubber about 1.0-1.3; the thesis' success maps use mu = 0.7 and 1.3).
The simulation is deterministic; ``seed`` is recorded in the frame only. Tasks are top-level
functions over plain data, so any ``map_fn`` (e.g. a process pool's ``map``) can run them.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from robot.exceptions import InvalidCommand
from robot.sweeps.common import sim_options

SURFACE_MU: dict[str, float] = {"paper": 0.4, "rubber": 1.2}
SWEEP_STRATEGIES: tuple[str, ...] = ("dam", "ggs")
DEFAULT_SHAPES: tuple[str, ...] = ("circle", "hexagon", "rectangle", "triangle")
DEFAULT_D_OBJ: tuple[float, ...] = (0.8, 1.2, 1.6, 2.4, 3.2)

MapFn = Callable[[Callable[[dict[str, Any]], dict[str, Any]], list], list]

#: Fig. 5.1 in the dissertation's words (Sec. 5.1): "The robot hand can grasp the following
#: objects; a circular object whose d_obj is larger than 0.7, a hexagonal object whose d_obj is
#: larger than 0.9, and a rectangular object whose d_obj is larger than 1.2", and triangles not at
#: all. The text gives one set for both surfaces. Reference data for comparison only; nothing in a
#: run reads it.
FIG_5_1_MIN_D_OBJ: dict[str, float] = {"circle": 0.7, "hexagon": 0.9, "rectangle": 1.2}


def fig51_expected(shape: str, d_obj: float, /) -> bool:
    """Whether Fig. 5.1's text says the DAM grasps ``shape`` at ``d_obj`` (``square`` =
    ``rectangle``; a triangle never).

    Raises:
        InvalidCommand: a shape the figure does not have.
    """
    key = "rectangle" if shape == "square" else shape
    if key == "triangle":
        return False
    if key not in FIG_5_1_MIN_D_OBJ:
        raise InvalidCommand(f"Fig. 5.1 has no shape {shape!r}; it has circle, hexagon, "
                             f"rectangle, triangle")
    return float(d_obj) > FIG_5_1_MIN_D_OBJ[key]


def fig51_agreement(frame: Any, /) -> tuple[int, int]:
    """(cells whose ``success`` matches :func:`fig51_expected`, cells) of an objects frame."""
    hits = sum(bool(row.success) == fig51_expected(row.shape, row.d_obj)
               for row in frame[["shape", "d_obj", "success"]].itertuples(index=False))
    return int(hits), len(frame)


def plan_kit(column: Any, hand: Any, /, *, plan: Any = None) -> Any:
    """The :class:`~robot.strategies.ggs_executor.StrategyKit` with the parameters
    :func:`transfer.plan.make_plan` chooses for ``column`` (``plan``: an already made plan): the
    SPCM k_theta / delta_theta_p / ramp rate from the lift map, the constant-torque commands, the
    dither, and the palm-to-object motion after the DAM lift
    (:class:`robot.strategies.palm_carry.PalmCarry`: under large friction the object cannot slide up
    the links to the palm, so the palm comes down to it; the envelope then closes from the palm
    outwards; when the object falls off the fingertips during that descent, the approach and the
    plain DAM start over).

    Raises:
        transfer.exceptions.Unreachable: the plan finds that the hand cannot envelop the object.
    """
    from robot.strategies.dither import SpcmRamp
    from robot.strategies.ggs_executor import StrategyKit
    from robot.strategies.palm_carry import PalmCarry
    from transfer.plan import make_plan

    plan = make_plan(column, hand) if plan is None else plan
    sp = plan.spcm
    ramp = SpcmRamp() if sp is None else SpcmRamp(
        k_theta_Nm_per_rad=sp.k_theta_Nm_per_rad, delta_theta_p_deg=sp.delta_theta_p_deg,
        ramp_rate_deg_per_s=sp.ramp_rate_deg_per_s)
    return StrategyKit(mass_kg=column.mass_kg,
                       tau_norm=tuple(float(v) for v in plan.torque.normalized), ramp=ramp,
                       dither=plan.dither, carry=PalmCarry())


def cell_strategy(
    column: Any,
    hand: Any,
    strategy: str,
    /,
    *,
    k_theta_Nm_per_rad: float | None = None,
    delta_theta_p_deg: float | None = None,
) -> tuple[str, Any, dict[str, Any]]:
    """The strategy a cell runs, with the parameters :func:`transfer.plan.make_plan` chooses for
    ``column``: SPCM k_theta / delta_theta_p / ramp rate from the lift map, the constant-torque
    commands, the dither. ``strategy`` ``dam`` runs the DAM alone (no initial adjustment, no
    dither; Fig. 5.1), ``ggs`` the plan's GGS branch (Fig. 5.5) through :func:`plan_kit` (with
    the palm-to-object motion after the DAM lift and the palm-outwards closure).

    ``k_theta_Nm_per_rad`` / ``delta_theta_p_deg`` replace the plan's SPCM choice (e.g. the
    thesis' experimental ramp 15 -> 80 deg, Sec. 4.3: ``delta_theta_p_deg=65``); the row's
    ``spcm_region`` is then ``override``.

    Returns:
        (chosen strategy name, the runnable strategy, plan values for the frame row).

    Raises:
        transfer.exceptions.Unreachable: the plan finds that the hand cannot envelop the object.
    """
    from robot.strategies.approach import ApproachParams
    from robot.strategies.dam import DamGrasp
    from transfer.plan import make_plan

    plan = _with_spcm_override(make_plan(column, hand), hand, k_theta_Nm_per_rad,
                               delta_theta_p_deg)
    tau_norm = tuple(float(v) for v in plan.torque.normalized)
    info: dict[str, Any] = {"tau_norm": "/".join(f"{v:g}" for v in tau_norm)}
    sp = plan.spcm
    if sp is not None:
        info.update(k_theta_Nm_per_rad=round(sp.k_theta_Nm_per_rad, 6),
                    delta_theta_p_deg=sp.delta_theta_p_deg, spcm_region=sp.region)
    ap = ApproachParams(h_object_mm=column.h_object_mm)
    if strategy == "dam":
        if sp is None:
            return "dam", DamGrasp(ap, tau_norm=tau_norm, mass_kg=column.mass_kg), info
        return "dam", DamGrasp(ap, k_theta_Nm_per_rad=sp.k_theta_Nm_per_rad,
                               delta_theta_p_deg=sp.delta_theta_p_deg,
                               ramp_rate_deg_per_s=sp.ramp_rate_deg_per_s,
                               tau_norm=tau_norm, mass_kg=column.mass_kg), info
    chosen = plan.strategies[0].name
    kit = plan_kit(column, hand, plan=plan)
    return chosen, kit.make(chosen, column.h_object_mm), info


def _with_spcm_override(
    plan: Any, hand: Any, k_theta: float | None, delta_theta_p: float | None, /
) -> Any:
    """``plan`` with its SPCM k_theta and/or delta_theta_p replaced (region ``override``); a
    plan without an SPCM choice gets one from the strategy defaults (:class:`SpcmRamp`)."""
    import dataclasses

    from robot.strategies.dither import SpcmRamp
    from transfer.ggs import SPCMParams

    if k_theta is None and delta_theta_p is None:
        return plan
    sp = plan.spcm
    if sp is None:
        d = SpcmRamp()
        sp = SPCMParams(k_theta_Nm_per_rad=d.k_theta_Nm_per_rad, k_theta_per_finger_Nm_per_rad=(),
                        delta_theta_p_deg=d.delta_theta_p_deg, theta_p_start_deg=15.0,
                        ramp_rate_deg_per_s=d.ramp_rate_deg_per_s, region="override",
                        clearance=0.0, margin_met=False)
    k = sp.k_theta_Nm_per_rad if k_theta is None else float(k_theta)
    sp = dataclasses.replace(
        sp, k_theta_Nm_per_rad=k,
        k_theta_per_finger_Nm_per_rad=tuple(k * f.k_theta_scale for f in hand.fingers),
        delta_theta_p_deg=sp.delta_theta_p_deg if delta_theta_p is None else float(delta_theta_p),
        region="override", clearance=0.0, margin_met=False)
    return dataclasses.replace(plan, spcm=sp)


def check_spcm_override(k_theta: float | None, delta_theta_p: float | None, /) -> None:
    """Raise :class:`InvalidCommand` for an SPCM override the DAM would refuse (the ramp's own
    checks, :class:`~robot.strategies.dither.SpcmRamp`)."""
    from robot.strategies.dither import SpcmRamp

    if k_theta is None and delta_theta_p is None:
        return
    d = SpcmRamp()
    SpcmRamp(k_theta_Nm_per_rad=d.k_theta_Nm_per_rad if k_theta is None else k_theta,
             delta_theta_p_deg=d.delta_theta_p_deg if delta_theta_p is None else delta_theta_p)


def run_object_cell(task: dict[str, Any], /) -> dict[str, Any]:
    """Simulate one cell (plain-data in and out, picklable).

    Args:
        task: ``strategy``, ``shape``, ``surface``, ``mu``, ``d_obj``, ``mass_kg``, ``max_sim_s``;
            optional ``k_theta_Nm_per_rad`` / ``delta_theta_p_deg`` (SPCM override) and
            ``timestep_s`` (None: the defaults).

    Returns:
        The frame row (``outcome`` ``unreachable`` when the plan rejects the object).
    """
    from robot.simulate import simulate
    from transfer.column import Column, section_from_height
    from transfer.exceptions import Unreachable
    from transfer.geometry import d_robot
    from transfer.hand import Hand

    hand = Hand.thesis()
    h = float(task["d_obj"]) * hand.d_tip_mm
    column = Column.from_mu(section_from_height(task["shape"], h), float(task["mu"]),
                            mass_kg=float(task["mass_kg"]), surface=task["surface"])
    row: dict[str, Any] = {
        "strategy": task["strategy"], "shape": task["shape"], "surface": task["surface"],
        "mu": column.mu, "d_obj": float(task["d_obj"]), "h_object_mm": h,
        "d_robot": d_robot(column.circumference_mm, hand.l_r_mm), "seed": task.get("seed", 0),
    }
    try:
        chosen, strategy, info = cell_strategy(
            column, hand, task["strategy"], k_theta_Nm_per_rad=task.get("k_theta_Nm_per_rad"),
            delta_theta_p_deg=task.get("delta_theta_p_deg"))
    except Unreachable:
        row.update(chosen="none", success=False, outcome="unreachable", status="ok",
                   I_a=float("nan"), I_b=float("nan"), lifted_in="", sim_time_s=0.0, wall_s=0.0)
        return row
    res = simulate(hand, column, strategy,
                   options=sim_options(float(task["max_sim_s"]), task.get("timestep_s")))
    row.update(
        chosen=chosen, success=bool(res.success), outcome=res.outcome, status=res.status,
        I_a=res.I_a, I_b=res.I_b, lifted_in="+".join(res.lifted_in), sim_time_s=res.sim_time_s,
        wall_s=res.wall_s, **info,
    )
    return row


def objects_sweep(
    strategy: str,
    /,
    *,
    shapes: Sequence[str] = DEFAULT_SHAPES,
    d_obj: Sequence[float] = DEFAULT_D_OBJ,
    surfaces: Sequence[str] = ("paper", "rubber"),
    map_fn: MapFn | None = None,
    seed: int = 0,
    mass_kg: float = 0.04,
    max_sim_s: float = 40.0,
    k_theta_Nm_per_rad: float | None = None,
    delta_theta_p_deg: float | None = None,
    timestep_s: float | None = None,
):  # noqa: ANN201 - pandas.DataFrame (imported lazily)
    """Success of ``strategy`` over shape x d_obj x surface (Fig. 5.1 / 5.5).

    Args:
        strategy: ``dam`` (the DAM alone, Fig. 5.1) or ``ggs`` (Fig. 5.5: direct for d_robot > 1,
            else DAM, with the initial adjustment for triangles and rectangles, dither recovery).
            Both take their parameters from :func:`transfer.plan.make_plan` for each object
            (:func:`cell_strategy`).
        shapes: Cross-section shapes (:data:`transfer.column.SHAPES`).
        d_obj: Sizes H_object / D_tip [-].
        surfaces: Keys of :data:`SURFACE_MU`.
        map_fn: ``map_fn(fn, tasks) -> results`` (default: the built-in serial ``map``).
        seed: Recorded in the frame (the simulation is deterministic).
        mass_kg: Object mass [kg].
        max_sim_s: Simulated-time limit per cell [s].
        k_theta_Nm_per_rad: If given, every cell's SPCM k_theta [N m/rad] instead of the plan's.
        delta_theta_p_deg: If given, every cell's SPCM ramp amplitude [deg] instead of the plan's
            (the thesis' experiment, Sec. 4.3, turns the position-controlled joints 15 -> 80 deg:
            65).
        timestep_s: Integration step [s] (default the scene's 1 ms), e.g. to check convergence.

    Returns:
        DataFrame, one row per cell: strategy, shape, surface, mu, d_obj, h_object_mm, d_robot,
        seed, chosen, success, outcome, status, I_a, I_b, lifted_in (phases during which the
        object was off the table, ``+``-joined), sim_time_s, wall_s, and the plan's tau_norm,
        k_theta_Nm_per_rad, delta_theta_p_deg, spcm_region (``override`` for an override).

    Raises:
        InvalidCommand: unknown strategy / surface / shape, a non-positive size or mass, or an
            invalid override.
    """
    import pandas as pd

    from transfer.column import SHAPES

    if strategy not in SWEEP_STRATEGIES:
        raise InvalidCommand(
            f"unknown sweep strategy {strategy!r}; valid: {', '.join(SWEEP_STRATEGIES)}"
        )
    for s in surfaces:
        if s not in SURFACE_MU:
            raise InvalidCommand(f"unknown surface {s!r}; valid: {', '.join(SURFACE_MU)}")
    for s in shapes:
        if s not in SHAPES:
            raise InvalidCommand(f"unknown shape {s!r}; valid: {', '.join(SHAPES)}")
    for d in d_obj:
        if not (math.isfinite(d) and d > 0):
            raise InvalidCommand(f"`d_obj` values must be positive, got {list(d_obj)}")
    if not (math.isfinite(mass_kg) and mass_kg > 0):
        raise InvalidCommand(f"`mass_kg` must be positive, got {mass_kg!r}")
    check_spcm_override(k_theta_Nm_per_rad, delta_theta_p_deg)
    sim_options(float(max_sim_s), timestep_s)  # refuse a bad step before any cell runs
    tasks = [
        {"strategy": strategy, "shape": sh, "surface": su, "mu": SURFACE_MU[su], "d_obj": float(d),
         "mass_kg": mass_kg, "max_sim_s": max_sim_s, "seed": seed,
         "k_theta_Nm_per_rad": k_theta_Nm_per_rad, "delta_theta_p_deg": delta_theta_p_deg,
         "timestep_s": timestep_s}
        for su in surfaces for sh in shapes for d in d_obj
    ]
    rows = list(map(run_object_cell, tasks)) if map_fn is None else list(
        map_fn(run_object_cell, tasks))
    return pd.DataFrame(rows)


def plot_objects(
    frame: Any, path: str | Path, /, *, title: str | None = None, thesis: bool | None = None
) -> Path:
    """Fig. 5.1 / 5.5 style: shape on x, d_obj on y, O = success, x = failure (a red triangle
    when the DAM itself lifted the object, column ``lifted_in``, but no envelope followed); one
    panel per surface. With ``thesis`` (default: when every row is a ``dam`` row) each shape gets
    Fig. 5.1's stated size limit (:data:`FIG_5_1_MIN_D_OBJ`, dashed) and each panel the count of
    cells that agree with it. The project style (:mod:`scalegrasp_common.figstyle`): 150 dpi, a
    ``.pdf`` beside a ``.png``, markers not clipped, one legend under the panels with only the
    kinds of cell drawn. Returns the written path."""
    from scalegrasp_common.figstyle import new_figure, save_figure

    need = {"shape", "surface", "d_obj", "success"}
    missing = need - set(frame.columns)
    if missing:
        raise InvalidCommand(f"objects frame lacks columns {sorted(missing)}")
    if thesis is None:
        thesis = "strategy" in frame.columns and len(frame) > 0 and bool(
            (frame["strategy"] == "dam").all())
    surfaces = list(dict.fromkeys(frame["surface"]))
    shapes = [s for s in DEFAULT_SHAPES if s in set(frame["shape"])]
    shapes += [s for s in dict.fromkeys(frame["shape"]) if s not in shapes]
    n_panels = max(len(surfaces), 1)
    fig, axes = new_figure(1, n_panels, width_in=3.6 * n_panels + 0.6, height_in=4.0,
                           squeeze=False, sharey=True)
    for ax, surface in zip(axes[0], surfaces, strict=False):
        sub = frame[frame["surface"] == surface]
        for k, shape in enumerate(shapes):
            cell = sub[sub["shape"] == shape]
            ok = cell[cell["success"].astype(bool)]
            bad = cell[~cell["success"].astype(bool)]
            if "lifted_in" in cell.columns:
                dam_lift = bad["lifted_in"].fillna("").astype(str).str.contains("spcm")
            else:
                dam_lift = bad["d_obj"] != bad["d_obj"]  # all False
            lift, rest = bad[dam_lift], bad[~dam_lift]
            for cells, style in (
                (ok, {"marker": "o", "facecolors": "none", "edgecolors": "k", "s": 60,
                      "label": "success"}),
                (lift, {"marker": "^", "facecolors": "none", "edgecolors": "tab:red", "s": 50,
                        "label": "lifted by the DAM, not enveloped"}),
                (rest, {"marker": "x", "c": "k", "s": 50, "label": "failure"}),
            ):
                if len(cells):  # a legend entry only for a kind of cell that is drawn
                    ax.scatter([k] * len(cells), cells["d_obj"], clip_on=False, zorder=3,
                               **style)
        ax.set_xticks(range(len(shapes)), shapes)
        ax.set_xlim(-0.5, len(shapes) - 0.5)
        head = f"{surface} (mu = {SURFACE_MU.get(surface, float('nan')):.1f})"
        if thesis:
            _draw_fig51_limits(ax, shapes)
            hits, n = fig51_agreement(sub)
            head += f"\n{hits} / {n} cells as Fig. 5.1 states"
        ax.set_title(head)
        ax.margins(y=0.08)
        ax.set_xlabel("shape")
        ax.grid(True, axis="y", alpha=0.3)
    axes[0][0].set_ylabel("d_obj = H_object / D_tip")
    by_label: dict[str, Any] = {}
    for ax in axes[0]:
        for h, lab in zip(*ax.get_legend_handles_labels(), strict=True):
            by_label.setdefault(lab, h)
    if by_label:
        fig.legend(list(by_label.values()), list(by_label.keys()), loc="outside lower center",
                   ncols=min(len(by_label), 4), frameon=False)
    if title:
        fig.suptitle(title)
    out = Path(path)
    save_figure(fig, out)
    return out


def _draw_fig51_limits(ax: Any, shapes: Sequence[str], /) -> None:
    """Fig. 5.1's stated size limit per shape: a dashed bar (succeeds above it) or "never"."""
    first = True
    for k, shape in enumerate(shapes):
        key = "rectangle" if shape == "square" else shape
        if key in FIG_5_1_MIN_D_OBJ:
            ax.plot([k - 0.35, k + 0.35], [FIG_5_1_MIN_D_OBJ[key]] * 2, ls="--", c="0.45", lw=1.2,
                    label="Fig. 5.1: succeeds above" if first else None)
            first = False
        elif key == "triangle":
            ax.annotate("Fig. 5.1: never", (k, 0.0), xycoords=("data", "axes fraction"),
                        xytext=(0, 4), textcoords="offset points", ha="center", fontsize=7,
                        color="0.35")
