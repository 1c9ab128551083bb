"""Sliding-based grasp (group B_1, Sec. 2.3.4, Fig. 2.14): approach, then constant torque control on
every joint; the fingertips push into the gap under the object (wedge effect), the object slides
over
the links up to the palm while the links close round it. Then the table is lowered (slider) to check
the object is held.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from robot.driver import HandDriver
from robot.exceptions import InvalidCommand
from robot.strategies.approach import ApproachParams, approach
from robot.strategies.base import (
    PhaseLog,
    Strategy,
    check_positive,
    lower_table,
    normalised_torques_Nm,
    ramp_torques,
    wait_settled,
)


@dataclass(frozen=True)
class ReleaseCheck:
    """The final check: lower the table by ``drop_mm`` at ``speed_mm_per_s``, wait ``hold_s``."""

    drop_mm: float = 25.0
    speed_mm_per_s: float = 50.0
    hold_s: float = 0.5

    def __post_init__(self) -> None:
        for name in ("drop_mm", "speed_mm_per_s"):
            check_positive(name, getattr(self, name))
        if not (math.isfinite(self.hold_s) and self.hold_s >= 0):
            raise InvalidCommand(f"`hold_s` must be >= 0, got {self.hold_s!r}")


def check_tau_norm(tau_norm: tuple[float, ...]) -> None:
    if not 1 <= len(tau_norm) <= 3:
        raise InvalidCommand(f"`tau_norm` needs 1 to 3 values (joints 1..3), got {tau_norm!r}")
    for t in tau_norm:
        if t is None or not (math.isfinite(t) and 0 <= t <= 100):
            raise InvalidCommand(f"normalised torques must be in [0, 100], got {tau_norm!r}")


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
        if not (math.isfinite(self.torque_ramp_s) and self.torque_ramp_s >= 0):
            raise InvalidCommand(f"`torque_ramp_s` must be >= 0, got {self.torque_ramp_s!r}")

    def run(self, driver: HandDriver, log: PhaseLog, /) -> None:
        out = approach(driver, self.approach, log)
        if not out.touched_table:
            return
        with log.phase(driver, "grasp"):
            tau = normalised_torques_Nm(driver, self.tau_norm, self.mass_kg)
            ramp_torques(driver, tau, duration_s=self.torque_ramp_s)
            log.notes["grasp_settled"] = wait_settled(driver, max_s=self.grasp_max_s)
            log.notes["palm_contact_after_grasp"] = driver.palm_contact()
        with log.phase(driver, "table_down"):
            r = self.release
            lower_table(driver, drop_mm=r.drop_mm, speed_mm_per_s=r.speed_mm_per_s, hold_s=r.hold_s)
