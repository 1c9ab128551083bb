"""The transfer stages of ``scalegrasp demo``: derive the strategy, plan every object, draw maps.

* :func:`derive_stage`: the :class:`transfer.observed.ObservedStrategy` derived from the analysis
  (``transfer/strategy.json`` and the table of what changed);
* :func:`robot_objects`, :func:`plan_task`, :func:`plans_stage`: one plan per robot object
  (``transfer/plans/<id>.json`` and ``transfer/plans.csv``, one row per object: see
  :func:`plan_row`);
* :func:`transfer_figures`: the guide-line map and the SPCM lift map of the rendered object's
  cylinder on both surfaces, with the plans' SPCM choices for it passed to
  :func:`transfer.spcm_plots.plot_lift_maps` as ``marks`` (in the colour of their surface's map).
"""

from __future__ import annotations

from typing import Any

MASS_KG = 0.04
ROBOT_SHAPES: tuple[str, ...] = ("circle", "hexagon", "rectangle", "triangle")
ROBOT_D_OBJ: tuple[float, ...] = (1.2, 2.4, 4.0, 6.0, 8.0)
QUICK_SHAPES: tuple[str, ...] = ("circle", "triangle")
QUICK_D_OBJ: tuple[float, ...] = (2.4,)
SURFACES: tuple[str, ...] = ("paper", "rubber")

#: Columns of ``transfer/plans.csv`` in order.
PLAN_COLUMNS: tuple[str, ...] = (
    "id", "shape", "surface", "mu", "d_obj", "h_object_mm", "d_robot", "group", "strategies",
    "tau_norm", "tau_Nm", "k_theta_Nm_per_rad", "delta_theta_p_deg", "spcm_region", "error",
    "notes")


def derive_stage(lay: Any, row: dict[str, Any]) -> Any:
    """The derived ObservedStrategy (written with its changes table), or None if unavailable."""
    import importlib.util

    for stale in (lay.strategy_json, lay.strategy_csv):
        stale.unlink(missing_ok=True)
    if importlib.util.find_spec("scalegrasp.derive") is None:
        row["status"], row["note"] = "skipped", "scalegrasp.derive is not installed"
        return None
    import pandas as pd

    from scalegrasp.derive import derive_strategy
    from scalegrasp_common.io import write_csv, write_text
    from transfer.observed import STRATEGY_FIELDS, ObservedStrategy

    obs = derive_strategy(lay.analysis)
    write_text(lay.strategy_json, obs.to_json() + "\n")
    default = ObservedStrategy.defaults()
    write_csv(lay.strategy_csv, pd.DataFrame([
        {"field": f, "thesis_default": _show(getattr(default, f)),
         "derived": _show(getattr(obs, f)), "source": obs.sources.get(f, "default"),
         "changed": int(getattr(default, f) != getattr(obs, f))}
        for f in STRATEGY_FIELDS]))
    changed = obs.changed()
    row["note"] = (f"changed: {', '.join(changed)}" if changed else "no field changed")
    return obs


def _show(v: Any) -> str:
    if isinstance(v, float):
        return f"{v:.4g}"
    if isinstance(v, tuple):
        return ", ".join(map(str, v)) or "(none)"
    return "(lift map)" if v is None else str(v)


def object_id(shape: str, d_obj: float, surface: str, /) -> str:
    """``("circle", 2.4, "paper")`` -> ``"circle-d2.4-paper"`` (ids of :func:`robot_objects`)."""
    return f"{shape}-d{d_obj:g}-{surface}"


def robot_objects(quick: bool) -> list[dict[str, Any]]:
    """The robot object set: id, shape, d_obj, surface, mu, h_object_mm."""
    from robot.sweeps.objects import SURFACE_MU
    from transfer import Hand

    d_tip = Hand.thesis().d_tip_mm
    shapes, sizes = (QUICK_SHAPES, QUICK_D_OBJ) if quick else (ROBOT_SHAPES, ROBOT_D_OBJ)
    return [{"id": object_id(sh, d, su), "shape": sh, "d_obj": d, "surface": su,
             "mu": SURFACE_MU[su], "h_object_mm": round(d * d_tip, 6)}
            for su in SURFACES for sh in shapes for d in sizes]


def plan_task(task: dict[str, Any], /) -> dict[str, Any]:
    """Plan one robot object (picklable task): the plan's JSON-ready dict."""
    from transfer import Hand
    from transfer.column import Column, section_from_height
    from transfer.plan import make_plan

    column = Column.from_mu(section_from_height(task["shape"], task["h_object_mm"]), task["mu"],
                            mass_kg=MASS_KG, surface=task["surface"])
    kw = {} if task.get("observed") is None else {"observed": task["observed"]}
    return make_plan(column, Hand.thesis(), **kw).to_dict()


def _join(values: Any, fmt: str) -> str:
    return " / ".join(format(float(v), fmt) for v in values)


def plan_row(plan_dict: dict[str, Any], /) -> dict[str, Any]:
    """The plan-dependent columns of one ``plans.csv`` row, read through :class:`Plan`.

    Returns:
        d_robot, group (guide-line ``size/shape`` group, e.g. ``B1/D1``), strategies (``a > b``),
        tau_norm (tau_j / (m_B g l_j) per joint), tau_Nm (joint torques [N m] per joint, one
        ``a / b / c`` triple per finger, fingers separated by ``; `` and listed once when they
        are equal), k_theta_Nm_per_rad, delta_theta_p_deg and spcm_region (empty without SPCM),
        notes.
    """
    from transfer.plan import Plan

    plan = Plan.from_dict(plan_dict)
    fingers: list[str] = []
    for f in plan.torque.torque_Nm:
        text = _join(f, ".4f")
        if text not in fingers:
            fingers.append(text)
    spcm = plan.spcm
    return {
        "d_robot": round(plan.d_robot, 4), "group": plan.guideline.label,
        "strategies": " > ".join(plan.strategy_names),
        "tau_norm": _join(plan.torque.normalized, "g"), "tau_Nm": "; ".join(fingers),
        "k_theta_Nm_per_rad": None if spcm is None else round(spcm.k_theta_Nm_per_rad, 5),
        "delta_theta_p_deg": None if spcm is None else spcm.delta_theta_p_deg,
        "spcm_region": None if spcm is None else spcm.region,
        "notes": " | ".join(plan.notes),
    }


def plans_stage(lay: Any, objects: list[dict[str, Any]], observed: Any, workers: int
                ) -> dict[str, dict[str, Any]]:
    """Plan every object; writes the plan JSONs and ``plans.csv``; returns {id: plan dict}."""
    import pandas as pd

    from scalegrasp.batch import TaskError, run_tasks
    from scalegrasp_common.io import write_csv, write_json

    out = run_tasks(plan_task, [dict(o, observed=observed) for o in objects], workers=workers,
                    desc="plan")
    plans, rows = {}, []
    for obj, p in zip(objects, out, strict=True):
        row = {k: obj[k] for k in ("id", "shape", "surface", "mu", "d_obj", "h_object_mm")}
        if isinstance(p, TaskError):
            rows.append(row | {"error": str(p)})
            continue
        plans[obj["id"]] = p
        write_json(lay.plans_dir / f"{obj['id']}.json", p)
        rows.append(row | plan_row(p) | {"error": ""})
    write_csv(lay.plans_csv, pd.DataFrame(rows).reindex(columns=list(PLAN_COLUMNS)))
    return plans


def transfer_figures(lay: Any, objects: list[dict[str, Any]], plans: dict[str, Any],
                     observed: Any, quick: bool, info: dict[str, Any]) -> None:
    """Guide-line map and SPCM lift map (+ their tables); ``info["spcm"]`` gets the parameters."""
    import numpy as np
    import pandas as pd

    from scalegrasp.demo_robot import RENDER_OBJECT
    from scalegrasp_common.figstyle import save_figure, styled
    from scalegrasp_common.io import write_csv
    from transfer import Hand
    from transfer.column import Circle, Column
    from transfer.guideline import map_regions
    from transfer.liftmap import lift_map
    from transfer.plots import plot_guideline_map
    from transfer.spcm_plots import plot_lift_maps

    hand = Hand.thesis()
    plot_guideline_map(hand, lay.guideline_png)  # writes the PNG and its PDF atomically
    rkw = {"observed": observed} if observed is not None else {}
    write_csv(lay.guideline_csv, pd.DataFrame(map_regions(hand, **rkw)))

    shape, d_obj, _ = RENDER_OBJECT
    h = d_obj * hand.d_tip_mm
    n = 24 if quick else 60
    k_grid, d_grid = np.geomspace(0.01, 10.0, n), np.linspace(0.0, 85.0, n)
    maps, labels, frames, summary, chosen = [], [], [], [], []
    for surface in SURFACES:
        obj = next((o for o in objects if o["surface"] == surface), None)
        mu = obj["mu"] if obj else float("nan")
        col = Column.from_mu(Circle(h), mu, mass_kg=MASS_KG, surface=surface)
        lm = lift_map(hand, col, k_grid, d_grid)
        maps.append(lm)
        labels.append(f"{surface}: mu = {mu:g} (alpha = {col.alpha_deg:.1f} deg)")
        frames.append(lm.to_frame().assign(surface=surface, alpha_deg=col.alpha_deg,
                                           h_object_mm=h))
        spcm = (plans.get(object_id(shape, d_obj, surface)) or {}).get("spcm") or {}
        if spcm:
            chosen.append((float(spcm["delta_theta_p_deg"]), float(spcm["k_theta_Nm_per_rad"]),
                           f"plan's choice ({surface})", len(maps) - 1))
        summary.append({"surface": surface, "mu": mu, "alpha_deg": round(col.alpha_deg, 3),
                        "h_object_mm": h, "cells": lm.sufficient.size,
                        "sufficient_fraction": round(float(lm.sufficient.mean()), 4),
                        "csm_fraction": round(float(lm.csm.mean()), 4),
                        "plan_k_theta_Nm_per_rad": spcm.get("k_theta_Nm_per_rad"),
                        "plan_delta_theta_p_deg": spcm.get("delta_theta_p_deg")})
    title = f"SPCM lift map, cylinder H = {h:g} mm, m_B = {MASS_KG:g} kg"
    with styled():
        fig = plot_lift_maps(maps, None, labels=labels, title=title, marks=chosen)
    save_figure(fig, lay.spcm_png)
    write_csv(lay.spcm_csv, pd.concat(frames, ignore_index=True))
    write_csv(lay.spcm_summary_csv, pd.DataFrame(summary))
    info["spcm"] = {"h_object_mm": h, "mass_kg": MASS_KG,
                    "marks": [{"delta_theta_p_deg": dx, "k_theta_Nm_per_rad": ky, "label": lab}
                              for dx, ky, lab, _ in chosen]}
