"""The robot ``Plan``: object + hand -> strategies and their parameters (dissertation ch. 2, 4, 5).

:func:`make_plan` puts together: d_robot and the guide-line-map group (Fig. 2.11), the strategy
sequence (the GGS choice of Fig. 5.2 first, then the flow-diagram fallbacks of Fig. 2.21 in the
order the diagram would try them when every strategy but the one the map recommends fails),
constant-torque commands (normalised ``tau_j / (m_B g l_j)`` as in Fig. 2.15, and in [N m]), SPCM
``k_theta`` and the ``delta_theta_p`` ramp chosen inside the lift region of the
k_theta-delta_theta_p map (Fig. 4.7) with a margin, approach, initial adjustment and dither
parameters. A Plan is frozen and JSON-serialisable (:meth:`Plan.to_json` / :meth:`Plan.from_json`).
"""

from __future__ import annotations

import json
import math
from dataclasses import asdict, dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from transfer import geometry as geo
from transfer.column import Column, column_from_dict, column_to_dict
from transfer.exceptions import InvalidParameter, TransferError, Unreachable
from transfer.flow import FlowDiagram, Measurement, Outcome
from transfer.ggs import (
    AdjustmentParams,
    ApproachParams,
    DitherParams,
    SPCMParams,
    TorqueCommand,
    adjustment_params,
    choose_spcm,
    ggs_plan,
    torque_command,
)
from transfer.guideline import GuidelineGroup, guideline_group
from transfer.hand import Hand
from transfer.presets import hand_from_dict, hand_to_dict
from transfer.success import can_envelop

if TYPE_CHECKING:
    from transfer.observed import ObservedStrategy

PLAN_VERSION = 1
K_THETA_GRID_NM_PER_RAD = tuple(float(v) for v in np.geomspace(0.01, 10.0, 31))
DELTA_THETA_P_GRID_DEG = tuple(float(v) for v in np.linspace(5.0, 85.0, 17))


@dataclass(frozen=True)
class PlannedStrategy:
    """One entry of the strategy sequence.

    Attributes:
        name: Strategy id (GGS: direct, dam, dam_rotating; flow: :data:`transfer.flow.STRATEGIES`).
        source: "ggs" or "flow".
        block: Flow-diagram block ("I", "II", "III") or None for the GGS entry.
        phases: Phase names in execution order.
        reason: Why it is in the sequence.
    """

    name: str
    source: str
    block: str | None
    phases: tuple[str, ...]
    reason: str


_FLOW_PHASES: dict[str, tuple[str, ...]] = {
    "direct": ("lower_until_palm_contact", "constant_torque"),
    "direct_rotating": ("initial_adjustment", "lower_until_palm_contact", "constant_torque"),
    "sliding": ("approach", "constant_torque"),
    "sliding_rotating": ("approach", "initial_adjustment", "constant_torque"),
    "rolling": ("approach", "rolling", "constant_torque"),
    "regrasping": ("pick_up", "alternative_finger_insertion", "constant_torque"),
    "regrasping_rolling": ("pick_up", "alternative_finger_insertion", "rolling",
                           "constant_torque"),
    "regrasping_rotating": ("initial_adjustment", "pick_up", "alternative_finger_insertion",
                            "constant_torque"),
}


@dataclass(frozen=True)
class Plan:
    """Everything a robot needs to grasp ``column`` with ``hand``.

    ``observed`` is the :meth:`transfer.observed.ObservedStrategy.to_dict` of the strategy the plan
    was made with (None: the thesis defaults; then it is left out of the JSON).
    """

    column: Column
    hand: Hand
    d_robot: float
    guideline: GuidelineGroup
    strategies: tuple[PlannedStrategy, ...]
    torque: TorqueCommand
    spcm: SPCMParams | None
    approach: ApproachParams
    adjustment: AdjustmentParams | None
    dither: DitherParams
    envelope_check: dict[str, Any] = field(default_factory=dict)
    notes: tuple[str, ...] = ()
    version: int = PLAN_VERSION
    observed: dict[str, Any] | None = None

    @property
    def strategy_names(self) -> tuple[str, ...]:
        return tuple(s.name for s in self.strategies)

    def to_dict(self) -> dict[str, Any]:
        out = {
            "version": self.version,
            "column": column_to_dict(self.column),
            "hand": hand_to_dict(self.hand),
            "d_robot": self.d_robot,
            "guideline": self.guideline.to_dict(),
            "strategies": [asdict(s) for s in self.strategies],
            "torque": asdict(self.torque),
            "spcm": None if self.spcm is None else asdict(self.spcm),
            "approach": asdict(self.approach),
            "adjustment": None if self.adjustment is None else asdict(self.adjustment),
            "dither": asdict(self.dither),
            "envelope_check": self.envelope_check,
            "notes": list(self.notes),
        }
        if self.observed is not None:
            out["observed"] = self.observed
        return out

    def to_json(self) -> str:
        return json.dumps(self.to_dict(), indent=2)

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> Plan:
        if d.get("version") != PLAN_VERSION:
            raise InvalidParameter(
                f"plan version {d.get('version')!r} is not supported (expected {PLAN_VERSION})"
            )

        def tup(x: Any) -> Any:
            return tuple(tup(v) for v in x) if isinstance(x, list) else x

        def build(klass: type, data: dict[str, Any] | None) -> Any:
            return None if data is None else klass(**{k: tup(v) for k, v in data.items()})

        return cls(
            column=column_from_dict(d["column"]),
            hand=hand_from_dict(d["hand"], source="plan"),
            d_robot=float(d["d_robot"]),
            guideline=GuidelineGroup.from_dict(d["guideline"]),
            strategies=tuple(build(PlannedStrategy, s) for s in d["strategies"]),
            torque=build(TorqueCommand, d["torque"]),
            spcm=build(SPCMParams, d["spcm"]),
            approach=build(ApproachParams, d["approach"]),
            adjustment=build(AdjustmentParams, d["adjustment"]),
            dither=build(DitherParams, d["dither"]),
            envelope_check=dict(d.get("envelope_check", {})),
            notes=tuple(d.get("notes", ())),
            version=int(d["version"]),
            observed=None if d.get("observed") is None else dict(d["observed"]),
        )

    @classmethod
    def from_json(cls, text: str) -> Plan:
        try:
            data = json.loads(text)
        except json.JSONDecodeError as exc:
            raise InvalidParameter(f"plan JSON is invalid: {exc}") from None
        return cls.from_dict(data)


def _predicted_outcome(strategy: str, group: GuidelineGroup) -> Outcome:
    if strategy == group.strategy:
        return Outcome.SUCCESS
    if strategy.startswith("regrasping") and not group.friction_small:
        return Outcome.IN_HAND
    return Outcome.ON_TABLE


def flow_fallbacks(column: Column, hand: Hand, group: GuidelineGroup, /) -> list[PlannedStrategy]:
    """The flow-diagram order (Fig. 2.21) when only the map's strategy would succeed.

    The measurements are the exact ones of the section (``H_object``, ``W_f``, ``W_t``); failures
    are predicted "on the table", except regrasping under large friction ("in the hand").
    """
    w_f, w_t = geo.bottom_widths_mm(column.section)
    flow = FlowDiagram(hand)
    step = flow.step(Measurement(column.h_object_mm, w_f, w_t))
    out = []
    while not step.done:
        assert step.strategy is not None
        out.append(PlannedStrategy(step.strategy, "flow", step.block,
                                   _FLOW_PHASES[step.strategy], step.reason))
        step = flow.step(Measurement(outcome=_predicted_outcome(step.strategy, group)))
    return out


def _lift_region(
    column: Column, hand: Hand, k_grid: np.ndarray, d_grid: np.ndarray, notes: list[str]
) -> tuple[np.ndarray, np.ndarray] | None:
    try:
        from transfer.liftmap import lift_map
    except ImportError:
        notes.append("transfer.liftmap is not available: no SPCM parameters")
        return None
    col = column
    try:
        lm = lift_map(hand, col, k_grid, d_grid, kp_N_per_mm=None)
    except TransferError as exc:
        if col.shape == "circle":
            raise
        from transfer.column import Circle

        col = Column(Circle(column.h_object_mm), column.alpha_deg, column.mass_kg,
                     column.length_mm, column.kp_N_per_mm, column.surface)
        notes.append(
            f"lift map computed for a circle of the same height (H = {column.h_object_mm:.1f} mm):"
            f" {exc}"
        )
        lm = lift_map(hand, col, k_grid, d_grid, kp_N_per_mm=None)
    notes.extend(str(n) for n in getattr(lm, "notes", ()))
    return np.asarray(lm.sufficient, dtype=bool), np.asarray(lm.csm, dtype=bool)


def make_plan(
    column: Column,
    hand: Hand,
    /,
    *,
    margin: float = 0.1,
    torque_norm: tuple[float, ...] = (20.0, 10.0, 10.0),
    k_theta_grid_Nm_per_rad: tuple[float, ...] = K_THETA_GRID_NM_PER_RAD,
    delta_theta_p_grid_deg: tuple[float, ...] = DELTA_THETA_P_GRID_DEG,
    theta_p_start_deg: float = 15.0,
    ramp_rate_deg_per_s: float = 20.0,
    approach: ApproachParams | None = None,
    dither: DitherParams | None = None,
    observed: ObservedStrategy | None = None,
) -> Plan:
    """Plan the grasp of ``column`` with ``hand``.

    Args:
        column: The object.
        hand: The hand.
        margin: Required clearance of the SPCM choice from the lift-region boundary, as a fraction
            of each axis of the map (in grid units normalised to [0, 1]).
        torque_norm: Constant-torque commands per joint, ``tau_j / (m_B g l_j)`` (Fig. 2.15's
            axes; the default gives 0.31 / 0.098 / 0.098 N m for 40 g on the thesis hand).
        k_theta_grid_Nm_per_rad: k_theta axis of the lift map [N m/rad] (increasing).
        delta_theta_p_grid_deg: delta_theta_p axis of the lift map [deg] (increasing).
        theta_p_start_deg: Position-controlled joint angle where the ramp starts (Sec. 4.3: 15).
        ramp_rate_deg_per_s: Ramp speed of the position-controlled joints [deg/s].
        approach: Approach parameters (default :class:`ApproachParams`).
        dither: Dither parameters (default :class:`transfer.ggs.DitherParams`).
        observed: A strategy derived from human observation
            (:class:`transfer.observed.ObservedStrategy`). Its guide-line boundaries, friction
            split and initial-adjustment shapes go to :func:`transfer.guideline.guideline_group`
            and :func:`transfer.ggs.ggs_plan`; its ``theta_p_start_deg`` replaces
            ``theta_p_start_deg``; its ramp duration (with its amplitude) replaces
            ``ramp_rate_deg_per_s``; its ``delta_theta_p_deg`` is added to the map's
            delta_theta_p axis and k_theta is chosen on that column of the lift map (when that
            column has no lifting cell, the map's own choice is kept, with a note). None: the
            thesis defaults (identical to earlier versions).

    Raises:
        Unreachable: the object does not fit between the open fingertips, or the closed fingers
            cannot reach below its centroid.
        InvalidParameter: bad options.
    """
    if not (isinstance(margin, (int, float)) and 0.0 <= margin < 0.5):
        raise InvalidParameter(f"`margin` must be in [0, 0.5), got {margin!r}")
    notes: list[str] = []
    ok, env = can_envelop(column, hand)
    if not ok and (math.isinf(env.I_a) or not env.details.get("fingers_reach_below_pB", True)):
        why = env.details.get("reason") or (
            f"the closed fingers do not reach below the object's centroid (H = "
            f"{column.h_object_mm:.1f} mm, width {column.section.width_mm:.1f} mm)"
        )
        raise Unreachable(f"hand {hand.name!r} cannot envelop the {column.shape}: {why}")
    if not ok:
        notes.append(
            f"closing the fingers round the object held at the palm does not satisfy eq. 2.1 "
            f"(I_a = {env.I_a:.2f}, I_b = {env.I_b:.2f}, L_gap = {env.L_gap_mm:.1f} mm)"
        )
    group = guideline_group(column, hand, observed=observed)
    dither = DitherParams() if dither is None else dither
    ggs = ggs_plan(column, hand, dither=dither, observed=observed)
    delta_obs = None
    if observed is not None:
        theta_p_start_deg = observed.theta_p_start_deg
        ramp_rate_deg_per_s = observed.ramp_rate_deg_per_s(ramp_rate_deg_per_s)
        delta_obs = observed.delta_theta_p_deg
        if delta_obs is not None:
            delta_theta_p_grid_deg = tuple(sorted({*map(float, delta_theta_p_grid_deg),
                                                   float(delta_obs)}))
    strategies = [PlannedStrategy(ggs.strategy, "ggs", None, ggs.phases, ggs.reason)]
    strategies += [s for s in flow_fallbacks(column, hand, group) if s.name != ggs.strategy]
    spcm = None
    if ggs.strategy != "direct":
        k_grid = np.asarray(k_theta_grid_Nm_per_rad, dtype=float)
        d_grid = np.asarray(delta_theta_p_grid_deg, dtype=float)
        region = _lift_region(column, hand, k_grid, d_grid, notes)
        if region is not None:
            spcm = None
            if delta_obs is not None:
                spcm = choose_spcm(region[0], region[1], k_grid, d_grid, hand, margin=margin,
                                   theta_p_start_deg=theta_p_start_deg,
                                   ramp_rate_deg_per_s=ramp_rate_deg_per_s,
                                   delta_theta_p_deg=delta_obs)
                if spcm is None:
                    notes.append(f"the observed delta_theta_p = {delta_obs:.1f} deg does not lift "
                                 f"this object for any k_theta of the map: the map's own "
                                 f"choice is used")
                else:
                    notes.append(f"SPCM delta_theta_p = {delta_obs:.1f} deg from observation; "
                                 f"k_theta from the lift map at it")
            if spcm is None:
                spcm = choose_spcm(region[0], region[1], k_grid, d_grid, hand, margin=margin,
                                   theta_p_start_deg=theta_p_start_deg,
                                   ramp_rate_deg_per_s=ramp_rate_deg_per_s)
            if spcm is None:
                notes.append("the lift map has no lifting region on the grid: DAM is skipped")
                strategies = strategies[1:]
            elif not spcm.margin_met:
                notes.append(f"the lift region is thinner than the margin {margin}: "
                             f"chose its most interior point ({spcm.clearance:.3f})")
    try:
        adjustment = adjustment_params(column, hand, force=ggs.needs_initial_adjustment)
    except Unreachable as exc:
        adjustment = None
        notes.append(f"no initial adjustment parameters: {exc}")
    return Plan(
        column=column,
        hand=hand,
        d_robot=group.d_robot,
        guideline=group,
        strategies=tuple(strategies),
        torque=torque_command(column, hand, torque_norm),
        spcm=spcm,
        approach=ApproachParams() if approach is None else approach,
        adjustment=adjustment,
        dither=dither,
        envelope_check={"success": ok, "I_a": env.I_a, "I_b": env.I_b,
                        "L_gap_mm": env.L_gap_mm, "drop_mm": env.details.get("drop_mm")},
        notes=tuple(notes),
        observed=None if observed is None else observed.to_dict(),
    )
