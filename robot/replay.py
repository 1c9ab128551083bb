"""Execute a :class:`transfer.plan.Plan` on the MuJoCo hand through the executors.

Modes:

* ``auto`` (default): the plan's first entry if it is a GGS choice (``direct`` / ``dam`` /
  ``dam_rotating``, :func:`robot.strategies.ggs_executor.run_ggs`); if that fails, the object is put
  back and the strategy flow diagram runs live on the sensors
  (:func:`robot.strategies.flow_executor.run_flow`);
* ``ggs``: the GGS choice only;
* ``flow``: the flow diagram only (H_object measured by the palm sensor).

The result has the fields of ``scalegrasp simulate`` (success, status ok|unstable|timeout, outcome,
I_a, I_b, L_gap_mm, lifted, phases, sim_steps, wall_s, ...) plus ``attempts`` and ``trace`` (the
strategy decisions with their reasons).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

from robot.driver import SimulationDiverged, TimeLimitReached
from robot.exceptions import InvalidCommand
from robot.model import ModelOptions
from robot.mujoco_hand import MujocoHand
from robot.strategies.approach import ApproachParams
from robot.strategies.base import check_positive
from robot.strategies.dither import SpcmRamp
from robot.strategies.flow_executor import Attempt, ExecutorOptions, put_back, run_flow
from robot.strategies.ggs_executor import StrategyKit, run_ggs
from robot.strategies.initial_adjustment import AdjustmentMotion
from robot.strategies.palm_carry import PalmCarry
from robot.success import ContactTrace, judge
from transfer.ggs import GGS_STRATEGIES, ggs_plan
from transfer.observed import ObservedStrategy
from transfer.plan import Plan

MODES: tuple[str, ...] = ("auto", "ggs", "flow")


@dataclass(frozen=True)
class ReplayOptions:
    """Settings of a replay.

    Attributes:
        max_sim_s: Simulated-time limit [s] (status ``timeout``).
        mode: One of :data:`MODES`.
        tau_norm: Override the plan's normalised torques (``None``: the plan's).
        control_period_s: Controller period [s].
        model: Scene settings.
    """

    max_sim_s: float = 60.0
    mode: str = "auto"
    tau_norm: tuple[float, ...] | None = None
    control_period_s: float = 0.005
    model: ModelOptions = ModelOptions()

    def __post_init__(self) -> None:
        check_positive("max_sim_s", self.max_sim_s)
        if self.mode not in MODES:
            raise InvalidCommand(f"unknown replay mode {self.mode!r}; valid: {', '.join(MODES)}")


def kit_from_plan(plan: Plan, /, *, tau_norm: tuple[float, ...] | None = None) -> StrategyKit:
    """Strategy parameters from a plan: torques, approach, SPCM, adjustment, dither."""
    ap = plan.approach
    approach = ApproachParams(
        h_object_mm=plan.column.h_object_mm,
        clearance_mm=ap.side_clearance_mm,
        descend_speed_mm_per_s=ap.descent_speed_mm_per_s,
        follow_speed_mm_per_s=ap.slide_speed_mm_per_s,
        contact_torque_Nm=ap.table_contact_torque_Nm,
    )
    ramp = SpcmRamp()
    if plan.spcm is not None:
        s = plan.spcm
        ramp = SpcmRamp(k_theta_Nm_per_rad=s.k_theta_Nm_per_rad,
                        delta_theta_p_deg=s.delta_theta_p_deg,
                        ramp_rate_deg_per_s=s.ramp_rate_deg_per_s)
        approach = replace(approach, theta_last_deg=s.theta_p_start_deg)
    motion = AdjustmentMotion()
    adj = plan.adjustment
    if adj is not None:
        motion = AdjustmentMotion(
            gap_factor=adj.target_gap_mm / plan.hand.d_tip_mm,
            target_tilt_deg=adj.target_tilt_deg if adj.target_tilt_deg < adj.max_tilt_deg else None,
            max_tilt_deg=adj.max_tilt_deg,
        )
    tn = plan.torque.normalized if tau_norm is None else tuple(tau_norm)
    # The palm comes down to the lifted object (as in the objects sweep's GGS): under large
    # friction it cannot slide up the links to the palm.
    return StrategyKit(mass_kg=plan.column.mass_kg, tau_norm=tuple(tn), approach=approach,
                       ramp=ramp, dither=plan.dither, carry=PalmCarry(), motion=motion)


def _vision(driver: MujocoHand) -> bool:
    return judge(driver).success


def replay(
    plan: Plan, /, *, options: ReplayOptions | None = None, video_path: str | Path | None = None
) -> dict[str, Any]:
    """Run ``plan`` and return the JSON-ready result (see the module docstring)."""
    opt = options or ReplayOptions()
    kit = kit_from_plan(plan, tau_norm=opt.tau_norm)
    driver = MujocoHand(plan.hand, plan.column, options=opt.model,
                        control_period_s=opt.control_period_s, time_limit_s=opt.max_sim_s)
    trace = ContactTrace(driver)
    driver.add_observer(trace)
    recorder = None
    if video_path is not None:
        from robot.render import VideoRecorder

        recorder = VideoRecorder(driver, video_path)
        driver.add_observer(recorder)
    attempts: list[Attempt] = []
    decisions: list[dict[str, Any]] = []
    phases: list[Any] = []
    measurements: dict[str, Any] = {}
    status, message = "ok", ""
    ex_opt = ExecutorOptions(tau_grasp_Nm=tuple(map(tuple, kit.torques_Nm(driver).tolist())))
    t0 = time.perf_counter()
    try:
        first = plan.strategies[0] if plan.strategies else None
        z_home, t_home = driver.hand_z_mm(), driver.table_z_mm()
        done = False
        if opt.mode in ("auto", "ggs") and first is not None and first.name in GGS_STRATEGIES:
            observed = (
                ObservedStrategy.from_dict(plan.observed) if plan.observed is not None else None
            )
            g = ggs_plan(plan.column, plan.hand, dither=plan.dither, d_robot=plan.d_robot,
                         observed=observed)
            res = run_ggs(driver, g, kit, _vision, h_object_mm=plan.column.h_object_mm,
                          options=ex_opt)
            attempts += res.attempts
            decisions += [dict(d, source="ggs") for d in res.trace]
            done = res.success or opt.mode == "ggs"
            if not done:
                from robot.strategies.base import PhaseLog

                log = PhaseLog()
                put_back(driver, z_home, t_home, log)
                phases += log.records
        elif opt.mode == "ggs":
            raise InvalidCommand(
                f"the plan's first strategy {first.name if first else None!r} is not a GGS choice"
            )
        if not done:
            res = run_flow(driver, kit.make, _vision, options=ex_opt, attempts_out=attempts)
            decisions += [dict(d, source="flow") for d in res.trace]
            phases += res.phases
            measurements = res.measurements
    except TimeLimitReached as exc:
        status, message = "timeout", str(exc)
    except SimulationDiverged as exc:
        status, message = "unstable", str(exc)
    finally:
        if recorder is not None:
            recorder.close()
    wall = time.perf_counter() - t0
    all_phases = sorted(
        [p.to_dict() | {"attempt": None} for p in phases]
        + [p.to_dict() | {"attempt": k} for k, a in enumerate(attempts) for p in a.phases],
        key=lambda p: (p["t_start_s"], p["t_end_s"]),
    )
    nan = math.nan
    out: dict[str, Any] = {
        "strategy": attempts[-1].strategy if attempts else None,
        "status": status,
        "mode": opt.mode,
        "message": message,
        "phases": all_phases,
        "attempts": [a.to_dict() for a in attempts],
        "trace": decisions,
        "measurements": measurements,
        "sim_steps": driver.sim_steps,
        "sim_time_s": driver.time_s(),
        "wall_s": wall,
    }
    if status == "unstable":
        out.update(success=False, outcome="unknown", I_a=nan, I_b=nan, L_gap_mm=nan,
                   lifted=trace.ever_off_table, held=False)
        return out
    j = judge(driver, trace)
    out.update(success=bool(j.success and status == "ok"), outcome=j.outcome, I_a=j.I_a,
               I_b=j.I_b, L_gap_mm=j.L_gap_mm, lifted=j.lifted, held=j.held,
               object_xz_mm=list(j.object_xz_mm), object_theta_deg=j.object_theta_deg)
    return out


def load_plan(path: str | Path, /) -> Plan:
    """Read a plan JSON file.

    Raises:
        InvalidCommand: the file is missing, not JSON or not a valid plan (message names it).
    """
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except OSError as exc:
        raise InvalidCommand(f"cannot read plan file {str(p)!r}: {exc.strerror or exc}") from None
    try:
        return Plan.from_json(text)
    except (KeyError, TypeError, ValueError, AttributeError) as exc:
        what = f"missing entry {exc}" if isinstance(exc, KeyError) else str(exc)
        raise InvalidCommand(f"plan file {str(p)!r} is not a valid plan: {what}") from None
