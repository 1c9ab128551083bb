"""Sliding-based grasp (group B_1, Sec. 2.3.4, Fig. 2.14): approach, then constant torque control on
every joint; the fingertips push into the gap under the object (wedge effect), the object slides
over
the links up to the palm while the links close round it. Then the table is lowered (slider) to check
the object is held.
"""

from __future__ import annotations

from dataclasses import dataclass

from robot.driver import HandDriver
from robot.strategies.approach import ApproachParams, approach
from robot.strategies.base import PhaseLog, Strategy, check_positive
from robot.strategies.finish import (  # ReleaseCheck, check_tau_norm: also imported from here
    ReleaseCheck,
    check_tau_norm,
    check_torque_ramp_s,
    table_down,
    torque_grasp,
)


@dataclass(frozen=True)
class SlidingGrasp(Strategy):
    """Approach + constant torque tau_j = tau_norm_j m_B g l_j (the last value repeats).

    Attributes:
        approach: Approach-phase parameters.
        tau_norm: Normalised torques (tau_1/(m_B g l_1), tau_2/(m_B g l_2)[, tau_3/(m_B g l_3)]).
        mass_kg: Object mass m_B used for the normalisation [kg] (known to the planner).
        grasp_max_s: Longest time given to the torque phase to settle [s].
        torque_ramp_s: Soft start of the constant torque command [s] (bumpless transfer from
            the approach's position control).
        release: The table-lowering check.
    """

    approach: ApproachParams
    tau_norm: tuple[float, ...] = (2.0, 1.5)
    mass_kg: float = 0.04
    grasp_max_s: float = 4.0
    torque_ramp_s: float = 0.5
    release: ReleaseCheck = ReleaseCheck()

    name = "sliding"

    def __post_init__(self) -> None:
        check_tau_norm(self.tau_norm)
        check_positive("mass_kg", self.mass_kg)
        check_positive("grasp_max_s", self.grasp_max_s)
        check_torque_ramp_s(self.torque_ramp_s)

    def run(self, driver: HandDriver, log: PhaseLog, /) -> None:
        out = approach(driver, self.approach, log)
        if not out.touched_table:
            return
        torque_grasp(driver, log, self.tau_norm, self.mass_kg, torque_ramp_s=self.torque_ramp_s,
                     grasp_max_s=self.grasp_max_s)
        log.notes["palm_contact_after_grasp"] = driver.palm_contact()
        table_down(driver, log, self.release)
