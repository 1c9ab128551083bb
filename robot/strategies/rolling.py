"""Rolling-based grasp (group B_2, Sec. 2.3.4, Fig. 2.17): for a large contact friction, where the
wedge effect of the sliding-based grasp is blocked, the object is detached and lifted by a rolling
motion over the finger surfaces, then constant torque control completes the enveloping grasp.

Phases (sensors only: encoders and joint torques):

1. the approach phase (:mod:`robot.strategies.approach`): fingertips on the table, touching the
   object near its bottom;
2. ``roll``: joint 1 of every finger pushes with a constant torque (``tau_push_norm`` m_B g l_1,
   split like :func:`~robot.strategies.base.normalised_torques_Nm`) while joints 2 and 3 are
   position-controlled along ramps of ``roll_deg`` at ``roll_rate_deg_per_s``: the distal links
   turn inwards under the object. With enough friction the contacts stick, so the object rolls up
   over the fingertips onto the distal links and is carried towards the palm (Task 1 and 2:
   rolling motion); with little friction the links slip under the object instead;
3. ``grasp``: constant torque control (``tau_norm``, soft start), Task 3;
4. ``table_down``: the table slider is lowered to check that the object is held.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from robot.driver import HandDriver, PositionCommand, TorqueCommand
from robot.exceptions import InvalidCommand
from robot.strategies.approach import ApproachParams, approach
from robot.strategies.base import (
    PhaseLog,
    Strategy,
    check_positive,
    normalised_torques_Nm,
    wait_until,
)
from robot.strategies.finish import (
    ReleaseCheck,
    check_tau_norm,
    check_torque_ramp_s,
    table_down,
    torque_grasp,
)


@dataclass(frozen=True)
class RollingGrasp(Strategy):
    """Approach, rolling motion of the distal joints, constant torque.

    Attributes:
        approach: Approach-phase parameters.
        tau_norm: Normalised torques of the final constant torque phase (as
            :class:`~robot.strategies.sliding.SlidingGrasp`).
        tau_push_norm: Normalised torque tau_1 / (m_B g l_1) of joint 1 during the roll.
        roll_deg: Rotation of joints 2 and 3 during the roll [deg] (flexion > 0).
        roll_rate_deg_per_s: Speed of those ramps [deg/s].
        mass_kg: Object mass m_B used for the normalisation [kg].
        grasp_max_s: Longest time given to the torque phase to settle [s].
        torque_ramp_s: Soft start of the constant torque command [s].
        release: The table-lowering check.
    """

    approach: ApproachParams
    tau_norm: tuple[float, ...] = (2.0, 1.5)
    tau_push_norm: float = 1.0
    roll_deg: tuple[float, float] = (0.0, 80.0)
    roll_rate_deg_per_s: float = 40.0
    mass_kg: float = 0.04
    grasp_max_s: float = 4.0
    torque_ramp_s: float = 0.5
    release: ReleaseCheck = ReleaseCheck()

    name = "rolling"

    def __post_init__(self) -> None:
        check_tau_norm(self.tau_norm)
        check_tau_norm((self.tau_push_norm,))
        for name in ("mass_kg", "grasp_max_s", "roll_rate_deg_per_s"):
            check_positive(name, getattr(self, name))
        if len(self.roll_deg) != 2 or not all(
            math.isfinite(v) and -90.0 <= v <= 150.0 for v in self.roll_deg
        ):
            raise InvalidCommand(
                f"`roll_deg` must be two angles in [-90, 150] deg (joints 2, 3), got "
                f"{self.roll_deg!r}"
            )
        check_torque_ramp_s(self.torque_ramp_s)

    def run(self, driver: HandDriver, log: PhaseLog, /) -> None:
        out = approach(driver, self.approach, log)
        if not out.touched_table:
            return
        hand = driver.hand
        with log.phase(driver, "roll"):
            q = driver.joint_angles_rad()
            push = normalised_torques_Nm(driver, (self.tau_push_norm,), self.mass_kg)
            rate = math.radians(self.roll_rate_deg_per_s)
            targets: dict[tuple[int, int], float] = {}
            for i, f in enumerate(hand.fingers):
                driver.command(i, 0, TorqueCommand(float(push[i, 0])))
                for j in range(1, f.n_joints):
                    delta = math.radians(self.roll_deg[min(j - 1, len(self.roll_deg) - 1)])
                    targets[(i, j)] = float(q[i, j]) + delta
                    driver.command(i, j, PositionCommand(targets[(i, j)], rate_rad_per_s=rate))
            longest = max(abs(math.radians(v)) for v in self.roll_deg) / rate

            def ramp_done() -> bool:
                qq = driver.joint_angles_rad()
                return all(abs(qq[i, j] - t) < math.radians(3.0) for (i, j), t in targets.items())

            log.notes["roll_reached"] = wait_until(driver, ramp_done, timeout_s=longest + 1.0)
            driver.wait(0.2)
        torque_grasp(driver, log, self.tau_norm, self.mass_kg, torque_ramp_s=self.torque_ramp_s,
                     grasp_max_s=self.grasp_max_s)
        table_down(driver, log, self.release)
