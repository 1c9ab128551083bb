"""Run a strategy on the MuJoCo hand with a simulated-time limit and judge the result.

``simulate(hand, column, strategy)`` builds a :class:`~robot.mujoco_hand.MujocoHand`, runs the
strategy, and returns a :class:`SimulationResult` (JSON-ready with
:meth:`SimulationResult.to_dict`).
Status: ``ok`` (the strategy finished), ``timeout`` (the simulated-time limit was reached first) or
``unstable`` (the simulation diverged). A run never raises for either; invalid parameters raise
:class:`~robot.exceptions.InvalidCommand` before anything runs.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from robot.driver import SimulationDiverged, TimeLimitReached
from robot.exceptions import InvalidCommand
from robot.model import ModelOptions
from robot.mujoco_hand import MujocoHand
from robot.strategies.base import PhaseLog, PhaseRecord, Strategy
from robot.success import ContactTrace, judge
from transfer.column import Column
from transfer.hand import Hand

STATUSES: tuple[str, ...] = ("ok", "unstable", "timeout")


@dataclass(frozen=True)
class SimOptions:
    """Settings of one simulated run.

    Attributes:
        max_sim_s: Simulated-time limit [s] (status ``timeout`` when reached).
        control_period_s: Controller period [s] (a multiple of the timestep).
        position_kp_Nm_per_rad: Position-mode servo stiffness [N m/rad].
        model: Scene settings.
    """

    max_sim_s: float = 20.0
    control_period_s: float = 0.005
    position_kp_Nm_per_rad: float = 10.0
    model: ModelOptions = field(default_factory=ModelOptions)

    def __post_init__(self) -> None:
        if self.max_sim_s is None or not (math.isfinite(self.max_sim_s) and self.max_sim_s > 0):
            raise InvalidCommand(f"`max_sim_s` must be positive, got {self.max_sim_s!r}")


@dataclass(frozen=True)
class SimulationResult:
    """Outcome of one run (see :mod:`robot.success` for outcome classes).

    Attributes:
        strategy: Strategy name.
        status: ``ok`` | ``unstable`` | ``timeout``.
        success: Enveloping grasp achieved and object held after the table was lowered (only with
            status ``ok``).
        outcome: ``enveloped`` | ``fingertip`` | ``dropped`` | ``on_table`` (``unknown`` if
        unstable).
        I_a, I_b, L_gap_mm: Eq. 2.2, 2.3 and the fingertip gap [mm] of the final state.
        lifted: The object left the table at some time.
        held: The object is held by the hand (not on the table) at the end.
        phases: Phases the strategy went through.
        sim_steps: MuJoCo steps taken.
        sim_time_s: Simulated time [s].
        wall_s: Wall-clock time of the run [s].
        message: Why a run stopped early ('' when ok).
        object_xz_mm: Final object centroid (x, height above the table) [mm].
        object_theta_deg: Final object rotation [deg].
        notes: Strategy notes (e.g. whether phases settled).
        lifted_in: The phases during which the object was off the table (3 consecutive control
            periods inside the phase), e.g. ``spcm`` when the DAM itself lifted it.
    """

    strategy: str
    status: str
    success: bool
    outcome: str
    I_a: float
    I_b: float
    L_gap_mm: float
    lifted: bool
    held: bool
    phases: tuple[PhaseRecord, ...]
    sim_steps: int
    sim_time_s: float
    wall_s: float
    message: str = ""
    object_xz_mm: tuple[float, float] = (math.nan, math.nan)
    object_theta_deg: float = math.nan
    notes: dict[str, Any] = field(default_factory=dict)
    lifted_in: tuple[str, ...] = ()

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dictionary (NaN stays float; ``scalegrasp_common.io.write_json`` writes null)."""
        return {
            "strategy": self.strategy,
            "status": self.status,
            "success": self.success,
            "outcome": self.outcome,
            "I_a": self.I_a,
            "I_b": self.I_b,
            "L_gap_mm": self.L_gap_mm,
            "lifted": self.lifted,
            "held": self.held,
            "phases": [p.to_dict() for p in self.phases],
            "sim_steps": self.sim_steps,
            "sim_time_s": self.sim_time_s,
            "wall_s": self.wall_s,
            "message": self.message,
            "object_xz_mm": list(self.object_xz_mm),
            "object_theta_deg": self.object_theta_deg,
            "lifted_in": list(self.lifted_in),
            "notes": {
                k: v for k, v in self.notes.items() if isinstance(v, bool | int | float | str)
            },
        }


def _lifted_in(records: list[PhaseRecord], trace: ContactTrace) -> tuple[str, ...]:
    """Phases during which the object was off the table (in phase order, no repeats)."""
    out: list[str] = []
    for rec in records:
        if rec.phase not in out and trace.off_table_between(rec.t_start_s, rec.t_end_s):
            out.append(rec.phase)
    return tuple(out)


def run_strategy(driver: MujocoHand, strategy: Strategy, /) -> SimulationResult:
    """Run ``strategy`` on an existing driver (its ``time_limit_s`` bounds the run) and judge."""
    trace = ContactTrace(driver)
    driver.add_observer(trace)
    log = PhaseLog()
    status, message = "ok", ""
    t0 = time.perf_counter()
    try:
        strategy.run(driver, log)
    except TimeLimitReached as exc:
        status, message = "timeout", str(exc)
    except SimulationDiverged as exc:
        status, message = "unstable", str(exc)
    wall = time.perf_counter() - t0
    if status == "unstable":
        nan = math.nan
        return SimulationResult(
            strategy.name,
            status,
            False,
            "unknown",
            nan,
            nan,
            nan,
            trace.ever_off_table,
            False,
            tuple(log.records),
            driver.sim_steps,
            driver.time_s(),
            wall,
            message,
            notes=dict(log.notes),
            lifted_in=_lifted_in(log.records, trace),
        )
    j = judge(driver, trace)
    return SimulationResult(
        strategy=strategy.name,
        status=status,
        success=bool(j.success and status == "ok"),
        outcome=j.outcome,
        I_a=j.I_a,
        I_b=j.I_b,
        L_gap_mm=j.L_gap_mm,
        lifted=j.lifted,
        held=j.held,
        phases=tuple(log.records),
        sim_steps=driver.sim_steps,
        sim_time_s=driver.time_s(),
        wall_s=wall,
        message=message,
        object_xz_mm=j.object_xz_mm,
        object_theta_deg=j.object_theta_deg,
        notes=dict(log.notes),
        lifted_in=_lifted_in(log.records, trace),
    )


def simulate(
    hand: Hand,
    column: Column,
    strategy: Strategy,
    /,
    *,
    options: SimOptions | None = None,
    video_path: str | Path | None = None,
) -> SimulationResult:
    """Build the scene, run ``strategy`` within ``options.max_sim_s`` and judge the result.

    Args:
        hand: Hand description.
        column: Object description.
        strategy: The strategy (see :func:`robot.strategies.registry.make_strategy`).
        options: Run settings.
        video_path: If given, render a headless video of the run there (``RenderError`` if no
            OpenGL backend works).
    """
    opt = options or SimOptions()
    driver = MujocoHand(
        hand,
        column,
        options=opt.model,
        control_period_s=opt.control_period_s,
        position_kp_Nm_per_rad=opt.position_kp_Nm_per_rad,
        time_limit_s=opt.max_sim_s,
    )
    recorder = None
    if video_path is not None:
        from robot.render import VideoRecorder

        recorder = VideoRecorder(driver, video_path)
        driver.add_observer(recorder)
    try:
        return run_strategy(driver, strategy)
    finally:
        if recorder is not None:
            recorder.close()
