"""DAM with dither recovery on jamming (dissertation Sec. 5.2, [47]).

The SPCM ramp (Sec. 4.2) is stepped here one control period at a time instead of by the driver's
set-point ramp, so that a jam can be seen and answered:

* jam: over the last ``jam_time_s`` the set-point of the position-controlled joints advanced but
  their encoder angles moved slower than ``jam_speed_deg_per_s`` while their torque rose (the
  object stopped and the servo winds up against it);
* dither: for ``duration_s`` a sinusoid of ``amplitude_deg`` at ``frequency_hz`` is added to every
  joint's reference (position set-point, compliant reference, lock angle), which lowers the
  equivalent friction; the ramp set-point restarts from the measured angle so that it does not wind
  up; then the ramp continues. After ``max_retries`` dithers the ramp gives up.

:class:`DitheredDam` is the DAM strategy with this ramp (approach, SPCM with dither, constant
torque, table-lowering check). Sensors only: encoders and joint torques.

Optional ``carry`` (:class:`robot.strategies.palm_carry.PalmCarry`, used by the GGS): the palm is
brought to the lifted object and the envelope closed at the palm (see that module).
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass

import numpy as np

from robot.driver import CompliantCommand, HandDriver, LockCommand, PositionCommand
from robot.exceptions import InvalidCommand
from robot.strategies.approach import ApproachParams, approach
from robot.strategies.base import (
    PhaseLog,
    Strategy,
    check_positive,
    close_proximal_first,
    lower_table,
    normalised_torques_Nm,
    ramp_torques,
    wait_settled,
)
from robot.strategies.finish import ReleaseCheck, check_tau_norm
from robot.strategies.palm_carry import PalmCarry, carry_to_palm, dither_torques
from transfer.ggs import DitherParams


@dataclass(frozen=True)
class SpcmRamp:
    """SPCM{k_theta, delta_theta_p} ramp.

    Attributes:
        k_theta_Nm_per_rad: k_theta [N m/rad] (finger i: ``k_theta * k_theta_scale_i``).
        delta_theta_p_deg: Turn of the position-controlled joints [deg].
        ramp_rate_deg_per_s: Ramp speed [deg/s].
        tau_bias_Nm: Bias torque of the compliant joints [N m] (scaled like k_theta).
        settle_s: Wait after the ramp [s].
    """

    k_theta_Nm_per_rad: float = 0.1
    delta_theta_p_deg: float = 65.0
    ramp_rate_deg_per_s: float = 60.0
    tau_bias_Nm: float = 0.0
    settle_s: float = 0.2

    def __post_init__(self) -> None:
        check_positive("k_theta_Nm_per_rad", self.k_theta_Nm_per_rad)
        check_positive("ramp_rate_deg_per_s", self.ramp_rate_deg_per_s)
        if not (math.isfinite(self.delta_theta_p_deg) and 0 < self.delta_theta_p_deg <= 120):
            raise InvalidCommand(
                f"`delta_theta_p_deg` must be in (0, 120] deg, got {self.delta_theta_p_deg!r}"
            )
        if not math.isfinite(self.tau_bias_Nm):
            raise InvalidCommand(f"`tau_bias_Nm` must be finite, got {self.tau_bias_Nm!r}")
        if not (math.isfinite(self.settle_s) and self.settle_s >= 0):
            raise InvalidCommand(f"`settle_s` must be >= 0, got {self.settle_s!r}")


@dataclass(frozen=True)
class SpcmReport:
    """What happened during the ramp.

    Attributes:
        reached: Every position-controlled joint reached the ramp's end (within 2 deg).
        jams: Number of jams detected.
        jam_times_s: Driver times of the jam detections [s].
        dither_s: Total time with dither applied [s].
    """

    reached: bool
    jams: int
    jam_times_s: tuple[float, ...]
    dither_s: float


class _JamDetector:
    """Sliding window over (set-point, angle, torque) of the position-controlled joints."""

    def __init__(self, n: int, dither: DitherParams) -> None:
        self.n = max(2, n)
        self.dither = dither
        self.buf: deque[tuple[np.ndarray, np.ndarray, np.ndarray]] = deque(maxlen=self.n)

    def reset(self) -> None:
        self.buf.clear()

    def push(self, sp: np.ndarray, q: np.ndarray, tau: np.ndarray) -> bool:
        self.buf.append((sp.copy(), q.copy(), np.abs(tau)))
        if len(self.buf) < self.n:
            return False
        (sp0, q0, t0), (sp1, q1, t1) = self.buf[0], self.buf[-1]
        window_s = self.dither.jam_time_s
        limit = math.radians(self.dither.jam_speed_deg_per_s) * window_s
        advancing = sp1 - sp0 > 2.0 * limit
        stalled = np.abs(q1 - q0) < limit
        rising = t1 > t0
        return bool(np.all(advancing & stalled & rising))


def spcm_phase(
    driver: HandDriver,
    ramp: SpcmRamp,
    /,
    *,
    dither: DitherParams | None = None,
) -> SpcmReport:
    """Run the SPCM ramp from the current posture (``dither=None``: no jam recovery).

    Finger ``i``: compliant joint ``s_i`` about its current angle with stiffness ``k_theta *
    k_theta_scale_i``, locked joints at their current angles, position-controlled joint ``p_i``
    ramped by ``delta_theta_p``.
    """
    hand = driver.hand
    q = driver.joint_angles_rad()
    rate = math.radians(ramp.ramp_rate_deg_per_s)
    dp = math.radians(ramp.delta_theta_p_deg)
    comp: dict[tuple[int, int], CompliantCommand] = {}
    locked: dict[tuple[int, int], float] = {}
    pos = [(i, f.position_joint) for i, f in enumerate(hand.fingers)]
    for i, f in enumerate(hand.fingers):
        s = f.compliant_joint
        k = ramp.k_theta_Nm_per_rad * f.k_theta_scale
        comp[(i, s)] = CompliantCommand(k, float(q[i, s]), ramp.tau_bias_Nm * f.k_theta_scale)
        driver.command(i, s, comp[(i, s)])
        for j, mode in enumerate(f.spcm_modes):
            if mode == "locked":
                locked[(i, j)] = float(q[i, j])
                driver.command(i, j, LockCommand(locked[(i, j)]))
    sp = np.array([float(q[i, p]) for i, p in pos])
    goal = sp + dp
    period = driver.control_period_s
    det = _JamDetector(
        round(dither.jam_time_s / period) + 1 if dither else 2, dither or DitherParams()
    )
    jams: list[float] = []
    dither_total = 0.0
    t_limit = driver.time_s() + dp / rate * 3.0 + 2.0
    if dither is not None:
        t_limit += (dither.max_retries + 1) * (dither.duration_s + dither.jam_time_s)

    def angles() -> np.ndarray:
        qq = driver.joint_angles_rad()
        return np.array([qq[i, p] for i, p in pos])

    while driver.time_s() < t_limit:
        qp = angles()
        if np.all(sp >= goal) and np.all(np.abs(qp - goal) < math.radians(2.0)):
            break
        sp = np.minimum(sp + rate * period, goal)
        for k, (i, p) in enumerate(pos):
            driver.command(i, p, PositionCommand(float(sp[k])))
        driver.wait(period)
        if dither is None:
            continue
        tau = driver.joint_torques_Nm()
        if not det.push(sp, angles(), np.array([tau[i, p] for i, p in pos])):
            continue
        jams.append(driver.time_s())
        if len(jams) > dither.max_retries:
            break
        base_sp = angles() + math.radians(1.0)
        sp = np.minimum(base_sp, goal)
        dither_total += _dither(driver, dither, pos, sp, comp, locked)
        det.reset()
    settle_end = driver.time_s() + ramp.settle_s
    while driver.time_s() < settle_end - 1e-9:
        driver.wait(period)
    reached = bool(np.all(np.abs(angles() - goal) < math.radians(2.0)))
    return SpcmReport(reached, len(jams), tuple(jams), dither_total)


def _dither(
    driver: HandDriver,
    dither: DitherParams,
    pos: list[tuple[int, int]],
    sp: np.ndarray,
    comp: dict[tuple[int, int], CompliantCommand],
    locked: dict[tuple[int, int], float],
) -> float:
    """Superimpose the sinusoid on every joint reference for ``duration_s``; returns the time."""
    amp = math.radians(dither.amplitude_deg)
    w = 2.0 * math.pi * dither.frequency_hz
    t0 = driver.time_s()
    period = driver.control_period_s
    while driver.time_s() - t0 < dither.duration_s - 1e-9:
        off = amp * math.sin(w * (driver.time_s() - t0 + period))
        for k, (i, p) in enumerate(pos):
            driver.command(i, p, PositionCommand(float(sp[k] + off)))
        for (i, j), c in comp.items():
            driver.command(
                i, j, CompliantCommand(c.k_theta_Nm_per_rad, c.theta_ref_rad + off, c.tau_bias_Nm)
            )
        for (i, j), th in locked.items():
            driver.command(i, j, LockCommand(th + off))
        driver.wait(period)
    for k, (i, p) in enumerate(pos):
        driver.command(i, p, PositionCommand(float(sp[k])))
    for (i, j), c in comp.items():
        driver.command(i, j, c)
    for (i, j), th in locked.items():
        driver.command(i, j, LockCommand(th))
    return driver.time_s() - t0


@dataclass(frozen=True)
class DitheredDam(Strategy):
    """DAM (SPCM then constant torque) whose ramp recovers from jams with a dither signal.

    Attributes:
        approach: Approach-phase parameters.
        ramp: SPCM parameters.
        dither: Jam detection and dither parameters (``None``: plain DAM ramp).
        tau_norm: Normalised torques of the constant-torque phase.
        mass_kg: Object mass used for the normalisation [kg].
        grasp_max_s: Longest time given to the torque phase to settle [s].
        release: The table-lowering check.
        carry: Bring the palm to the lifted object before the torque phase (``None``: no).
    """

    approach: ApproachParams
    ramp: SpcmRamp = SpcmRamp()
    dither: DitherParams | None = DitherParams()
    tau_norm: tuple[float, ...] = (2.0, 1.5)
    mass_kg: float = 0.04
    grasp_max_s: float = 3.0
    release: ReleaseCheck = ReleaseCheck()
    carry: PalmCarry | None = None

    name = "dam"

    def __post_init__(self) -> None:
        check_tau_norm(self.tau_norm)
        check_positive("mass_kg", self.mass_kg)
        check_positive("grasp_max_s", self.grasp_max_s)

    def run(self, driver: HandDriver, log: PhaseLog, /) -> None:
        out = approach(driver, self.approach, log)
        if not out.touched_table:
            return
        dam_after_contact(driver, log, self.ramp, self.dither, tau_norm=self.tau_norm,
                          mass_kg=self.mass_kg, grasp_max_s=self.grasp_max_s,
                          release=self.release, carry=self.carry,
                          h_object_mm=self.approach.h_object_mm, table_z_mm=out.table_z_mm,
                          retry_approach=self.approach)


def dam_after_contact(
    driver: HandDriver,
    log: PhaseLog,
    ramp: SpcmRamp,
    dither: DitherParams | None,
    /,
    *,
    tau_norm: tuple[float, ...],
    mass_kg: float,
    grasp_max_s: float,
    release: ReleaseCheck,
    torque_ramp_s: float = 0.5,
    carry: PalmCarry | None = None,
    h_object_mm: float | None = None,
    table_z_mm: float | None = None,
    retry_approach: ApproachParams | None = None,
) -> SpcmReport:
    """Phases ``spcm`` (with dither), with ``carry`` :func:`carry_to_palm`, ``grasp`` (constant
    torque reached along a ``torque_ramp_s`` [s] ramp; with ``carry.proximal_first`` joint by joint
    from the palm outwards, then ``carry.closure_dither``), ``table_down`` from the current
    posture.

    With ``carry.retry_plain_if_lost`` and ``retry_approach``: when the descent lost the object
    (``carry_stop`` ``floor``), :func:`robot.strategies.approach.approach` with ``retry_approach``
    and this function again without the carry (note ``carry_retry``).

    Raises:
        InvalidCommand: ``carry`` without ``h_object_mm`` [mm] and ``table_z_mm`` [mm].
    """
    if carry is not None and (h_object_mm is None or table_z_mm is None):
        raise InvalidCommand("`carry` needs the object height and the table height [mm]")
    with log.phase(driver, "spcm"):
        rep = spcm_phase(driver, ramp, dither=dither)
    log.notes["spcm_ramp_reached"] = rep.reached
    log.notes["jams"] = rep.jams
    log.notes["dither_s"] = rep.dither_s
    if carry is not None:
        carry_to_palm(driver, carry, log, h_object_mm=float(h_object_mm),  # type: ignore[arg-type]
                      table_z_mm=float(table_z_mm))  # type: ignore[arg-type]
        if (carry.retry_plain_if_lost and retry_approach is not None
                and log.notes["carry_stop"] == "floor"):
            log.notes["carry_retry"] = True
            out = approach(driver, retry_approach, log)
            if not out.touched_table:
                return rep
            return dam_after_contact(driver, log, ramp, dither, tau_norm=tau_norm,
                                     mass_kg=mass_kg, grasp_max_s=grasp_max_s, release=release,
                                     torque_ramp_s=torque_ramp_s)
    with log.phase(driver, "grasp"):
        # Soft start from the torques the SPCM servos were giving (no jolt at the mode switch,
        # as in robot.strategies.dam).
        tau = normalised_torques_Nm(driver, tau_norm, mass_kg)
        if carry is not None and carry.proximal_first:
            log.notes["closure_settled"] = "/".join(
                str(int(v)) for v in close_proximal_first(driver, tau, ramp_s=torque_ramp_s,
                                                         settle_max_s=carry.stage_settle_s))
            if carry.closure_dither is not None:
                log.notes["closure_dither_s"] = round(
                    dither_torques(driver, tau, carry.closure_dither), 3)
        else:
            ramp_torques(driver, tau, duration_s=torque_ramp_s)
        log.notes["grasp_settled"] = wait_settled(driver, max_s=grasp_max_s)
        log.notes["palm_contact_after_grasp"] = driver.palm_contact()
    with log.phase(driver, "table_down"):
        lower_table(driver, drop_mm=release.drop_mm, speed_mm_per_s=release.speed_mm_per_s,
                    hold_s=release.hold_s)
    return rep
