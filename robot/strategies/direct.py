"""Direct grasp (group A, Sec. 2.3.4, Fig. 2.13): the fingers are opened wide, the hand comes down
until the palm sensor turns ON, then constant torque control closes the fingers round the object and
the arm lifts it (here the hand mount rises); finally the table is lowered as well.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from robot.driver import HandDriver, PositionCommand
from robot.strategies.base import (
    PhaseLog,
    Strategy,
    apply_torques,
    check_positive,
    normalised_torques_Nm,
    wait_settled,
    wait_until,
)
from robot.strategies.finish import ReleaseCheck, check_tau_norm, table_down


@dataclass(frozen=True)
class DirectGrasp(Strategy):
    """Palm contact, constant torque, lift with the hand.

    Attributes:
        open_deg: Joint angles of the opened posture [deg] (joint 1, 2, 3).
        tau_norm: Normalised torques (as :class:`~robot.strategies.sliding.SlidingGrasp`).
        mass_kg: Object mass used for the normalisation [kg].
        descend_speed_mm_per_s: Hand speed while coming down [mm/s].
        max_descend_mm: Give up when the palm has not touched after this travel [mm].
        lift_mm: How far the hand rises with the object [mm].
        lift_speed_mm_per_s: Lift speed [mm/s].
        release: Table-lowering check after the lift.
    """

    open_deg: tuple[float, float, float] = (10.0, 10.0, 10.0)
    tau_norm: tuple[float, ...] = (2.0, 1.5)
    mass_kg: float = 0.04
    descend_speed_mm_per_s: float = 60.0
    max_descend_mm: float = 200.0
    lift_mm: float = 30.0
    lift_speed_mm_per_s: float = 40.0
    grasp_max_s: float = 3.0
    release: ReleaseCheck = ReleaseCheck()

    name = "direct"

    def __post_init__(self) -> None:
        check_tau_norm(self.tau_norm)
        for name in (
            "mass_kg",
            "descend_speed_mm_per_s",
            "max_descend_mm",
            "lift_mm",
            "lift_speed_mm_per_s",
            "grasp_max_s",
        ):
            check_positive(name, getattr(self, name))

    def run(self, driver: HandDriver, log: PhaseLog, /) -> None:
        hand = driver.hand
        with log.phase(driver, "open"):
            target = np.radians(self.open_deg)
            for i, f in enumerate(hand.fingers):
                for j in range(f.n_joints):
                    driver.command(i, j, PositionCommand(float(target[j]), rate_rad_per_s=4.0))
            wait_until(
                driver,
                lambda: float(np.nanmax(np.abs(driver.joint_angles_rad() - target))) < 0.01,
                timeout_s=2.0,
            )
        with log.phase(driver, "descend"):
            z0 = driver.hand_z_mm()
            driver.move_hand(z0 - self.max_descend_mm, speed_mm_per_s=self.descend_speed_mm_per_s)
            hit = wait_until(
                driver,
                driver.palm_contact,
                timeout_s=self.max_descend_mm / self.descend_speed_mm_per_s + 0.5,
            )
            driver.move_hand(driver.hand_z_mm(), speed_mm_per_s=self.descend_speed_mm_per_s)
            if not hit:
                log.notes["approach"] = "no palm contact"
                return
        with log.phase(driver, "grasp"):
            apply_torques(driver, normalised_torques_Nm(driver, self.tau_norm, self.mass_kg))
            log.notes["grasp_settled"] = wait_settled(driver, max_s=self.grasp_max_s)
        with log.phase(driver, "lift"):
            z = driver.hand_z_mm() + self.lift_mm
            driver.move_hand(z, speed_mm_per_s=self.lift_speed_mm_per_s)
            wait_until(
                driver,
                lambda: driver.hand_z_mm() > z - 0.5,
                timeout_s=self.lift_mm / self.lift_speed_mm_per_s + 1.0,
            )
            driver.wait(0.2)
        table_down(driver, log, self.release)
