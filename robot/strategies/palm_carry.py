"""The GGS's palm-to-object motion after the DAM lift and the envelope closure at the palm.

After the DAM lift (:mod:`robot.strategies.dither`) the palm is brought to the object instead of
the object to the palm. Under large friction (rubber) the object sticks to the distal links and the
constant-torque phase closes the fingers round it 1-7 H/2 below the palm: it cannot slide up the
links (the wedge effect blocked by friction, Sec. 2.3.4). So the hand slider comes down while every
fingertip is kept where it is in the world (closed-form IK, distal joint fixed): the object stays
resting on the fingertips and the fingers fold round it, until the palm ON/OFF sensor reports the
object's top. The object, caged between palm and fingertips, is then carried back up by the same
distance (the table clearance the approach had), and constant torque closes the envelope with the
object already at the palm, link by link from the palm outwards (``PalmCarry.proximal_first``,
:func:`robot.strategies.base.close_proximal_first`): one ramp on every joint curled the unloaded
distal links in first, and they pushed the object off the palm or left the proximal links standing
off it. That closure stalls short of the torque equilibrium: with the object at the palm every
finger touches it with its fingertip only, and the tip friction holds the finger in a posture where
links 1-2 stand 10-13 mm off (12-16 mm objects; the joints then creep at a few deg/s under the soft
contacts). Without friction the constant torques would drive the finger to the feasible posture of
largest ``tau . q`` (no link in the object, the palm or, as in the scene, link 3 in link 1; joints
<= 150 deg), which for a 12 / 16 mm circle at the palm has links 1 and 3 on the object and the
distal joint near its limit (I_ai 1.12 / 0.73, within I_ae 1.45 / 1.15; where the closure stalls
I_a is 1.75 / 1.28). So, as the GGS does when the DAM jams (Sec. 5.2: "apply small vibration signal
(dither signal) to each joint, so that we can reduce the equivalent contact friction"), the
constant torques are dithered for ``PalmCarry.closure_dither.duration_s`` (:func:`dither_torques`,
+-30 % at 20 Hz) and then held constant (the thesis' constant torque control at the end). If the
object falls off the fingertips during the descent (small objects lifted only a few mm: the palm
reaches the object's height above the table without the palm sensor turning ON),
``PalmCarry.retry_plain_if_lost`` starts over with the approach and the plain DAM from where the
object now lies.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from robot.driver import HandDriver, PositionCommand
from robot.exceptions import InvalidCommand
from robot.strategies.base import PhaseLog, apply_torques, check_positive, hold_position, wait_until
from robot.strategies.planar import ik_tip_fixed_distal, tip_position_ad


@dataclass(frozen=True)
class TorqueDither:
    """Dither on the constant torques at the end of the palm-outwards closure (module docstring).

    Attributes:
        rel_amplitude: Amplitude of the sinusoid as a fraction of each joint's torque [-] (in
            (0, 1]: the torque never reverses).
        frequency_hz: Its frequency [Hz] (the plan's :class:`transfer.ggs.DitherParams` 20 Hz).
        duration_s: How long it is applied [s].
    """

    rel_amplitude: float = 0.3
    frequency_hz: float = 20.0
    duration_s: float = 1.0

    def __post_init__(self) -> None:
        check_positive("frequency_hz", self.frequency_hz)
        check_positive("duration_s", self.duration_s)
        if not (math.isfinite(self.rel_amplitude) and 0 < self.rel_amplitude <= 1):
            raise InvalidCommand(
                f"`rel_amplitude` must be in (0, 1], got {self.rel_amplitude!r}"
            )


def dither_torques(driver: HandDriver, tau_Nm: np.ndarray, dither: TorqueDither, /) -> float:
    """Constant torque control with a dither: every joint gets ``tau (1 + a sin(2 pi f t))``
    for ``dither.duration_s``, then exactly ``tau_Nm`` again.

    Args:
        driver: The hand (every joint should already be under torque control).
        tau_Nm: (n_fingers, n_joints) constant torques [N m] (NaN where a finger has fewer
            joints).
        dither: Amplitude, frequency and duration.

    Returns:
        The time the dither was applied [s].
    """
    tau = np.asarray(tau_Nm, dtype=float)
    w = 2.0 * math.pi * dither.frequency_hz
    t0 = driver.time_s()
    period = driver.control_period_s
    while driver.time_s() - t0 < dither.duration_s - 1e-9:
        k = 1.0 + dither.rel_amplitude * math.sin(w * (driver.time_s() - t0 + period))
        apply_torques(driver, tau * k)
        driver.wait(period)
    apply_torques(driver, tau)
    return driver.time_s() - t0


@dataclass(frozen=True)
class PalmCarry:
    """The palm-to-object motion after the DAM lift (module docstring).

    Attributes:
        descend_speed_mm_per_s: Hand speed while the palm comes down to the object [mm/s] (slow:
            quasi-static, the fingertips carry the object's weight while the fingers fold).
        lift_speed_mm_per_s: Hand speed while the caged object is carried back up [mm/s].
        settle_s: Wait after each motion [s].
        proximal_first: Close the envelope link by link from the palm outwards
            (:func:`robot.strategies.base.close_proximal_first`) instead of one torque ramp on
            every joint: with the object caged at the palm, the proximal links then press it
            against the palm before the distal links curl under it.
        stage_settle_s: Longest wait for each stage of that closure [s].
        retry_plain_if_lost: When the descent ends on the floor (the palm came down to the
            object's height above the table without the palm sensor turning ON: the object fell
            off the fingertips), approach again and run the plain DAM (SPCM, then one torque
            ramp, no carry) instead of closing the fingers on nothing.
    """

    descend_speed_mm_per_s: float = 10.0
    lift_speed_mm_per_s: float = 20.0
    settle_s: float = 0.1
    proximal_first: bool = True
    stage_settle_s: float = 1.0
    retry_plain_if_lost: bool = True
    closure_dither: TorqueDither | None = TorqueDither()

    def __post_init__(self) -> None:
        check_positive("descend_speed_mm_per_s", self.descend_speed_mm_per_s)
        check_positive("lift_speed_mm_per_s", self.lift_speed_mm_per_s)
        check_positive("stage_settle_s", self.stage_settle_s)
        if not (math.isfinite(self.settle_s) and self.settle_s >= 0):
            raise InvalidCommand(f"`settle_s` must be >= 0, got {self.settle_s!r}")


def carry_to_palm(
    driver: HandDriver,
    carry: PalmCarry,
    log: PhaseLog,
    /,
    *,
    h_object_mm: float,
    table_z_mm: float,
) -> bool:
    """Phases ``palm_descent`` and ``cage_lift`` (module docstring).

    The descent stops at palm contact, when a fingertip target leaves the finger's reach, or when
    the palm is ``h_object_mm`` above the table (the object, lifted or not, cannot be lower).

    Returns:
        True when the palm touched the object.
    """
    hand = driver.hand
    q = driver.joint_angles_rad()
    z0 = driver.hand_z_mm()
    tips = {i: tip_position_ad(f, q[i, : f.n_joints]) for i, f in enumerate(hand.fingers)}
    last = {i: float(q[i, f.n_joints - 1]) for i, f in enumerate(hand.fingers)}
    z_min = table_z_mm + h_object_mm
    step = carry.descend_speed_mm_per_s * driver.control_period_s
    why = "floor"
    with log.phase(driver, "palm_descent"):
        for i in range(hand.n_fingers):
            hold_position(driver, i)
        z = z0
        while z - step > z_min:
            if driver.palm_contact():
                why = "palm"
                break
            try:
                targets = [ik_tip_fixed_distal(f, tips[i][0], tips[i][1] - (z0 - z + step),
                                               theta_last_rad=last[i])
                           for i, f in enumerate(hand.fingers)]
            except InvalidCommand:
                why = "reach"
                break
            z -= step
            driver.move_hand(z, speed_mm_per_s=2.0 * carry.descend_speed_mm_per_s)
            for i, (q1, q2) in enumerate(targets):
                driver.command(i, 0, PositionCommand(q1))
                driver.command(i, 1, PositionCommand(q2))
            driver.wait(driver.control_period_s)
        driver.move_hand(driver.hand_z_mm(), speed_mm_per_s=carry.descend_speed_mm_per_s)
        driver.wait(carry.settle_s)
    down = z0 - driver.hand_z_mm()
    log.notes["carry_stop"] = why
    log.notes["carry_descent_mm"] = round(down, 2)
    with log.phase(driver, "cage_lift"):
        driver.move_hand(z0, speed_mm_per_s=carry.lift_speed_mm_per_s)
        wait_until(driver, lambda: abs(driver.hand_z_mm() - z0) < 0.5,
                   timeout_s=down / carry.lift_speed_mm_per_s + 1.0)
        driver.wait(carry.settle_s)
    return why == "palm"
