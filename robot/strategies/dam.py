"""DAM by SPCM (Sec. 4.1-4.3, Fig. 4.8): after the approach, per finger joint 1 is compliant
(stiffness k_theta_i = k_theta * k_theta_scale_i about its current angle, with a bias torque),
joint 2
is locked and joint 3 is position-controlled along a ramp of delta_theta_p (15 -> 80 deg in the
thesis' experiment): the fingertip links roll the object up from the table (rolling-up phase) and
then slide under it (wedge-effect phase). After the ramp, constant torque control completes the
enveloping grasp; the table is then lowered to check the object is held.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from robot.driver import CompliantCommand, HandDriver, LockCommand, PositionCommand
from robot.exceptions import InvalidCommand
from robot.strategies.approach import ApproachParams, approach
from robot.strategies.base import PhaseLog, Strategy, check_positive, wait_until
from robot.strategies.finish import (
    ReleaseCheck,
    check_tau_norm,
    check_torque_ramp_s,
    table_down,
    torque_grasp,
)


@dataclass(frozen=True)
class DamGrasp(Strategy):
    """SPCM{k_theta, delta_theta_p} then constant torque.

    Attributes:
        approach: Approach-phase parameters (``theta_last_deg`` = start of the ramp, 15 deg).
        k_theta_Nm_per_rad: k_theta of the compliant joints [N m/rad] (finger i uses
            ``k_theta * hand.fingers[i].k_theta_scale``: k_theta1 = k_theta, k_theta2,3 =
            k_theta/2).
        delta_theta_p_deg: Angular displacement imparted at the position-controlled joint [deg].
        ramp_rate_deg_per_s: Speed of that ramp [deg/s].
        tau_bias_Nm: Bias torque of the compliant joint of finger 1 [N m] (scaled like k_theta).
        tau_norm: Normalised torques of the final constant-torque phase.
        mass_kg: Object mass used for the normalisation [kg].
        grasp_max_s: Longest time given to the torque phase to settle [s].
        torque_ramp_s: Soft start of the final constant torque command [s].
        release: The table-lowering check.
    """

    approach: ApproachParams
    k_theta_Nm_per_rad: float = 0.1
    delta_theta_p_deg: float = 65.0
    ramp_rate_deg_per_s: float = 60.0
    tau_bias_Nm: float = 0.0
    tau_norm: tuple[float, ...] = (2.0, 1.5)
    mass_kg: float = 0.04
    grasp_max_s: float = 3.0
    torque_ramp_s: float = 0.5
    release: ReleaseCheck = ReleaseCheck()

    name = "dam"

    def __post_init__(self) -> None:
        check_positive("k_theta_Nm_per_rad", self.k_theta_Nm_per_rad)
        check_positive("ramp_rate_deg_per_s", self.ramp_rate_deg_per_s)
        check_positive("mass_kg", self.mass_kg)
        check_positive("grasp_max_s", self.grasp_max_s)
        check_torque_ramp_s(self.torque_ramp_s)
        if not (math.isfinite(self.delta_theta_p_deg) and 0 < self.delta_theta_p_deg <= 120):
            raise InvalidCommand(
                f"`delta_theta_p_deg` must be in (0, 120] deg, got {self.delta_theta_p_deg!r}"
            )
        if not math.isfinite(self.tau_bias_Nm):
            raise InvalidCommand(f"`tau_bias_Nm` must be finite, got {self.tau_bias_Nm!r}")
        check_tau_norm(self.tau_norm)

    def run(self, driver: HandDriver, log: PhaseLog, /) -> None:
        out = approach(driver, self.approach, log)
        if not out.touched_table:
            return
        hand = driver.hand
        with log.phase(driver, "spcm"):
            q = driver.joint_angles_rad()
            rate = math.radians(self.ramp_rate_deg_per_s)
            dp = math.radians(self.delta_theta_p_deg)
            targets = {}
            for i, f in enumerate(hand.fingers):
                s, p = f.compliant_joint, f.position_joint
                k = self.k_theta_Nm_per_rad * f.k_theta_scale
                driver.command(
                    i, s, CompliantCommand(k, float(q[i, s]), self.tau_bias_Nm * f.k_theta_scale)
                )
                for j, mode in enumerate(f.spcm_modes):
                    if mode == "locked":
                        driver.command(i, j, LockCommand())
                targets[i] = float(q[i, p]) + dp
                driver.command(i, p, PositionCommand(targets[i], rate_rad_per_s=rate))

            def ramp_done() -> bool:
                qq = driver.joint_angles_rad()
                return all(
                    abs(qq[i, f.position_joint] - targets[i]) < math.radians(2.0)
                    for i, f in enumerate(hand.fingers)
                )

            log.notes["spcm_ramp_reached"] = wait_until(
                driver, ramp_done, timeout_s=dp / rate + 1.0
            )
            driver.wait(0.2)
        torque_grasp(driver, log, self.tau_norm, self.mass_kg, torque_ramp_s=self.torque_ramp_s,
                     grasp_max_s=self.grasp_max_s)
        table_down(driver, log, self.release)
