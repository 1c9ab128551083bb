"""Executor of the strategy flow diagram (Sec. 2.3.6, Fig. 2.21) on a :class:`HandDriver`.

1. ``measure_height``: the fingers are fully opened and the hand comes down until the palm sensor
   (or a finger link, by torque) touches the object: ``H_object`` = palm height above the table.
2. ``calibrate``: with the hand back up, the fingers close empty under the grasp torques; the
   settled encoder angles are the "nothing in the hand" reference.
3. ``measure_widths`` (when the flow asks for them): the fingertips approach the object along the
   table and touch its bottom (``W_f``), then a quarter of ``H_object`` higher (``W_t``); widths
   within ``width_tol_mm`` of each other count as equal (the probe's resolution).
4. loop: :class:`transfer.flow.FlowDiagram` names the next strategy; it runs; success is judged by
   the caller's ``judge`` (the thesis' vision: :func:`robot.success.judge` in simulation); a failure
   is classified from sensors (palm contact, or fingers held away from their empty closure: the
   object is in the hand; otherwise it is on the table); the object is put back on the table
   (table slider back up, fingers opened, hand raised) and the flow diagram chooses again, until
   success or every applicable strategy failed.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from robot.driver import HandDriver, PositionCommand
from robot.exceptions import InvalidCommand
from robot.model import palm_offset_mm
from robot.strategies.approach import ApproachParams, approach
from robot.strategies.base import (
    PhaseLog,
    PhaseRecord,
    Strategy,
    apply_torques,
    check_positive,
    wait_settled,
    wait_until,
)
from robot.strategies.tips import (
    insert_along_table,
    move_hand_to,
    move_tips,
    tip_ad,
    tip_x_mm,
)
from transfer.exceptions import TransferError
from transfer.flow import FlowDiagram, Measurement, Outcome, Step

StrategyFactory = Callable[[str, float], Strategy]
"""``factory(flow_name, h_object_mm) -> Strategy`` (raises InvalidCommand if not available)."""
Judge = Callable[[HandDriver], bool]
"""Vision-equivalent success judgement of the current state."""


@dataclass(frozen=True)
class ExecutorOptions:
    """Settings of the flow executor.

    Attributes:
        tau_grasp_Nm: (n_fingers, n_joints) torques used to calibrate the empty closure [N m].
        in_hand_tol_deg: A finger held this far from its empty closure holds the object [deg].
        width_tol_mm: W_f and W_t closer than this count as equal [mm].
        move_speed_mm_per_s: Hand speed of the measuring and putting-back motions [mm/s].
        max_attempts: Upper bound on attempts (the flow diagram stops after at most 8).
    """

    tau_grasp_Nm: tuple[tuple[float, ...], ...] | None = None
    in_hand_tol_deg: float = 8.0
    width_tol_mm: float = 1.0
    move_speed_mm_per_s: float = 60.0
    max_attempts: int = 8

    def __post_init__(self) -> None:
        for name in ("in_hand_tol_deg", "width_tol_mm", "move_speed_mm_per_s"):
            check_positive(name, getattr(self, name))
        if not (isinstance(self.max_attempts, int) and self.max_attempts >= 1):
            raise InvalidCommand(f"`max_attempts` must be an integer >= 1, got {self.max_attempts}")


@dataclass(frozen=True)
class Attempt:
    """One strategy attempt.

    Attributes:
        strategy: Flow / GGS name.
        outcome: ``success`` | ``on_table`` | ``in_hand`` (sensor classification on failure).
        success: The judge's verdict.
        t_start_s, t_end_s: Driver times [s].
        phases: Phases of the attempt.
        notes: Strategy notes.
        reason: Why it was chosen.
    """

    strategy: str
    outcome: str
    success: bool
    t_start_s: float
    t_end_s: float
    phases: tuple[PhaseRecord, ...]
    notes: dict[str, Any] = field(default_factory=dict)
    reason: str = ""

    def to_dict(self) -> dict[str, Any]:
        return {
            "strategy": self.strategy, "outcome": self.outcome, "success": self.success,
            "t_start_s": self.t_start_s, "t_end_s": self.t_end_s, "reason": self.reason,
            "phases": [p.to_dict() for p in self.phases],
            "notes": {k: v for k, v in self.notes.items()
                      if isinstance(v, bool | int | float | str)},
        }


@dataclass(frozen=True)
class ExecutionResult:
    """What an executor did.

    Attributes:
        success: The last attempt succeeded.
        attempts: Every attempt in order.
        trace: The decisions (flow-diagram steps / GGS choice) as dictionaries.
        measurements: Sensor measurements (``h_object_mm``, ``w_f_mm``, ``w_t_mm``).
        phases: Measuring / putting-back phases outside the attempts.
    """

    success: bool
    attempts: tuple[Attempt, ...]
    trace: tuple[dict[str, Any], ...]
    measurements: dict[str, float | None]
    phases: tuple[PhaseRecord, ...] = ()

    @property
    def strategies(self) -> tuple[str, ...]:
        return tuple(a.strategy for a in self.attempts)


# --------------------------------------------------------------------------------- sensing
def open_flat(driver: HandDriver, /, *, rate_rad_per_s: float = 3.0) -> None:
    """Every joint to 0 (fingers fully open, horizontal) and wait until there."""
    for i, f in enumerate(driver.hand.fingers):
        for j in range(f.n_joints):
            driver.command(i, j, PositionCommand(0.0, rate_rad_per_s=rate_rad_per_s))
    wait_until(driver, lambda: float(np.nanmax(np.abs(driver.joint_angles_rad()))) < 0.02,
               timeout_s=3.0)


def measure_height(driver: HandDriver, log: PhaseLog, /, *, speed_mm_per_s: float = 60.0,
                   contact_torque_Nm: float = 0.01, max_descend_mm: float = 200.0) -> float:
    """Phase ``measure_height``: H_object [mm] from the palm sensor (or a link contact)."""
    hand = driver.hand
    with log.phase(driver, "measure_height"):
        z0 = driver.hand_z_mm()
        open_flat(driver)
        driver.wait(0.1)
        tau0 = driver.joint_torques_Nm()
        driver.move_hand(z0 - max_descend_mm, speed_mm_per_s=speed_mm_per_s)

        def touched() -> bool:
            return driver.palm_contact() or float(
                np.nanmax(np.abs(driver.joint_torques_Nm() - tau0))) > contact_torque_Nm

        hit = wait_until(driver, touched, timeout_s=max_descend_mm / speed_mm_per_s + 0.5)
        palm = driver.palm_contact()
        z = driver.hand_z_mm()
        driver.move_hand(z, speed_mm_per_s=speed_mm_per_s)
        if not hit:
            raise InvalidCommand("measure_height: nothing touched the palm or the fingers")
        h = z - palm_offset_mm(hand) - driver.table_z_mm() - (0.0 if palm else hand.r_tip_mm)
        move_hand_to(driver, z0, speed_mm_per_s=speed_mm_per_s)
    return float(h)


def calibrate_empty(driver: HandDriver, tau_Nm: np.ndarray, log: PhaseLog, /) -> np.ndarray:
    """Phase ``calibrate``: encoder angles [rad] of the empty hand closing under ``tau_Nm``
    (call with the hand above the object); the fingers are opened again afterwards."""
    with log.phase(driver, "calibrate"):
        apply_torques(driver, tau_Nm)
        wait_settled(driver, max_s=2.0)
        q = driver.joint_angles_rad()
        open_flat(driver)
    return q


def measure_widths(driver: HandDriver, h_object_mm: float, log: PhaseLog, /, *,
                   tol_mm: float = 1.0) -> tuple[float, float]:
    """Phase ``measure_widths``: (W_f, W_t) [mm] probed by the fingertips (Fig. 2.21)."""
    hand = driver.hand
    z0 = driver.hand_z_mm()
    sub = PhaseLog()
    out = approach(driver, ApproachParams(h_object_mm), sub)
    with log.phase(driver, "measure_widths"):
        left = [i for i, f in enumerate(hand.fingers) if f.side < 0]
        right = [i for i, f in enumerate(hand.fingers) if f.side > 0]

        def width() -> float:
            xl = max(tip_x_mm(driver, i) for i in left)
            xr = min(tip_x_mm(driver, i) for i in right)
            return xr - xl - hand.d_tip_mm

        w_f = width()
        dz = max(h_object_mm / 4.0, 1.0)
        for i in range(hand.n_fingers):
            a, d = tip_ad(driver, i)
            move_tips(driver, {i: (a + 4.0, d - dz)}, speed_mm_per_s=30.0)
        # each side may travel up to where the other side touched at the bottom (the object may
        # lie off-centre)
        x_l = max(tip_x_mm(driver, i) for i in left) + hand.r_tip_mm
        x_r = min(tip_x_mm(driver, i) for i in right) - hand.r_tip_mm
        for fingers, limit in ((left, x_r), (right, x_l)):
            insert_along_table(driver, fingers, out.table_z_mm + dz, limit,
                               speed_mm_per_s=25.0, contact_torque_Nm=0.01)
        w_t = width()
        if abs(w_f - w_t) < tol_mm:
            w_t = w_f
        open_flat(driver)
        move_hand_to(driver, z0, speed_mm_per_s=60.0)
    log.records[-1:] = sub.records + log.records[-1:]
    return max(w_f, 0.0), max(w_t, 0.0)


def classify_failure(driver: HandDriver, q_empty: np.ndarray | None, tol_deg: float, /) -> Outcome:
    """``IN_HAND`` when the palm touches the object or a finger is held away from its empty
    closure by more than ``tol_deg``; else ``ON_TABLE``."""
    if driver.palm_contact():
        return Outcome.IN_HAND
    if q_empty is None:
        return Outcome.ON_TABLE
    dev = np.nanmax(np.abs(driver.joint_angles_rad() - q_empty))
    return Outcome.IN_HAND if dev > math.radians(tol_deg) else Outcome.ON_TABLE


def put_back(driver: HandDriver, z_home_mm: float, table_home_mm: float, log: PhaseLog, /, *,
             speed_mm_per_s: float = 60.0, contact_torque_Nm: float = 0.01,
             max_lower_mm: float = 40.0) -> None:
    """Phase ``put_back``: table slider back up; the hand comes down slowly until the fingers
    feel the table carry the object (joint torques change) or ``max_lower_mm``; the fingers open
    slowly; the hand returns to ``z_home_mm``."""
    with log.phase(driver, "put_back"):
        driver.move_table(table_home_mm, speed_mm_per_s=speed_mm_per_s)
        wait_until(driver, lambda: abs(driver.table_z_mm() - table_home_mm) < 0.5,
                   timeout_s=abs(driver.table_z_mm() - table_home_mm) / speed_mm_per_s + 1.0)
        driver.wait(0.2)
        tau0 = driver.joint_torques_Nm()
        z = driver.hand_z_mm()
        slow = 15.0
        driver.move_hand(z - max_lower_mm, speed_mm_per_s=slow)
        wait_until(driver, lambda: driver.palm_contact() or float(
            np.nanmax(np.abs(driver.joint_torques_Nm() - tau0))) > contact_torque_Nm,
            timeout_s=max_lower_mm / slow + 0.5)
        driver.move_hand(driver.hand_z_mm(), speed_mm_per_s=slow)
        open_flat(driver, rate_rad_per_s=0.5)
        move_hand_to(driver, z_home_mm, speed_mm_per_s=speed_mm_per_s)
        driver.wait(0.3)


def run_attempt(driver: HandDriver, strategy: Strategy, name: str, judge: Judge,
                q_empty: np.ndarray | None, tol_deg: float, reason: str = "") -> Attempt:
    """Run one strategy; judge it; classify a failure from sensors."""
    log = PhaseLog()
    t0 = driver.time_s()
    try:
        strategy.run(driver, log)
    except InvalidCommand as exc:
        # The strategy cannot continue on this object (e.g. an IK target out of reach): that is a
        # failed attempt, judged from the state the hand is in, not a crash of the executor.
        log.notes["aborted"] = str(exc)
    ok = bool(judge(driver))
    outcome = Outcome.SUCCESS if ok else classify_failure(driver, q_empty, tol_deg)
    return Attempt(name, outcome.value, ok, t0, driver.time_s(), tuple(log.records),
                   dict(log.notes), reason)


# ---------------------------------------------------------------------------------- executor
def run_flow(
    driver: HandDriver,
    factory: StrategyFactory,
    judge: Judge,
    /,
    *,
    options: ExecutorOptions | None = None,
    h_object_mm: float | None = None,
    widths_mm: tuple[float, float] | None = None,
    attempts_out: list[Attempt] | None = None,
) -> ExecutionResult:
    """Run the flow diagram until success or give-up.

    Args:
        driver: The hand (the object lies on the table below it).
        factory: Builds the strategy for a flow name and the measured H_object.
        judge: Success judgement of the final state of an attempt.
        options: Executor settings.
        h_object_mm: Skip the palm measurement and use this H_object [mm].
        widths_mm: Skip the width probe and use (W_f, W_t) [mm].
        attempts_out: If given, every finished attempt is also appended here (so that a caller
            keeps them when a time limit interrupts the run).
    """
    opt = options or ExecutorOptions()
    log = PhaseLog()
    z_home, t_home = driver.hand_z_mm(), driver.table_z_mm()
    try:
        h = measure_height(driver, log) if h_object_mm is None else float(h_object_mm)
    except InvalidCommand as exc:  # nothing under the palm: the object is not where it was
        h = float("nan")
        log_note = str(exc)
    else:
        log_note = ""
    if not (math.isfinite(h) and h > 0):
        # The object is gone from under the hand (e.g. pushed away by a failed attempt): the flow
        # diagram cannot start without a height, so this is a failure, not a crash.
        note = log_note or f"measured object height {h:.3g} mm is not positive"
        return ExecutionResult(False, (), ({"strategy": None, "reason": note},),
                               {"h_object_mm": None, "w_f_mm": None, "w_t_mm": None},
                               tuple(log.records))
    q_empty = None
    if opt.tau_grasp_Nm is not None:
        q_empty = calibrate_empty(driver, np.asarray(opt.tau_grasp_Nm, dtype=float), log)
    flow = FlowDiagram(driver.hand)
    w = widths_mm
    attempts: list[Attempt] = []
    step = flow.step(Measurement(h_object_mm=h))
    while not step.done and len(attempts) < opt.max_attempts:
        assert step.strategy is not None
        attempt = _attempt(driver, factory, judge, step, h, q_empty, opt.in_hand_tol_deg)
        attempts.append(attempt)
        if attempts_out is not None:
            attempts_out.append(attempt)
        outcome = Outcome(attempt.outcome)
        if outcome is not Outcome.SUCCESS:
            put_back(driver, z_home, t_home, log, speed_mm_per_s=opt.move_speed_mm_per_s)
        m = Measurement(outcome=outcome)
        if outcome is not Outcome.SUCCESS and w is None and step.strategy in (
                "direct", "sliding"):
            try:
                w = measure_widths(driver, h, log, tol_mm=opt.width_tol_mm)
            except InvalidCommand as exc:
                # The width probe is out of reach for this object: W_f, W_t stay unknown.
                log.notes["widths_unmeasured"] = str(exc)
        if w is not None:
            m = Measurement(w_f_mm=w[0], w_t_mm=w[1], outcome=outcome)
        try:
            step = flow.step(m)
        except TransferError as exc:
            # The flow diagram cannot decide without a measurement the hand could not make
            # (e.g. W_f and W_t): the robot gives up, and says why.
            gave_up = {"strategy": None, "block": None, "reason": f"gave up: {exc}", "done": True}
            break
    else:
        gave_up = None
    meas = {"h_object_mm": h, "w_f_mm": None if w is None else w[0],
            "w_t_mm": None if w is None else w[1]}
    trace = tuple(_step_dict(s) for s in flow.trace) + ((gave_up,) if gave_up else ())
    return ExecutionResult(bool(attempts and attempts[-1].success), tuple(attempts),
                           trace, meas, tuple(log.records))


def _attempt(driver: HandDriver, factory: StrategyFactory, judge: Judge, step: Step, h: float,
             q_empty: np.ndarray | None, tol_deg: float) -> Attempt:
    name = step.strategy or ""
    try:
        strategy = factory(name, h)
    except InvalidCommand as exc:  # the strategy is not available on this robot
        t = driver.time_s()
        return Attempt(name, Outcome.ON_TABLE.value, False, t, t, (),
                       {"unavailable": str(exc)}, step.reason)
    return run_attempt(driver, strategy, name, judge, q_empty, tol_deg, step.reason)


def _step_dict(step: Step) -> dict[str, Any]:
    return step.to_dict()
