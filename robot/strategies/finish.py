"""The end every enveloping strategy shares: the constant-torque grasp phase and the
table-lowering check (Sec. 2.3: "the object is still held when the table is lowered").
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

from robot.driver import HandDriver
from robot.exceptions import InvalidCommand
from robot.strategies.base import (
    PhaseLog,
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


def check_tau_norm(tau_norm: Sequence[float], /) -> None:
    """Normalised torques: 1 to 3 values (joints 1..3, the last repeats), each in [0, 100]."""
    if not 1 <= len(tau_norm) <= 3:
        raise InvalidCommand(f"`tau_norm` needs 1 to 3 values (joints 1..3), got {tau_norm!r}")
    for t in tau_norm:
        if t is None or not (math.isfinite(t) and 0 <= t <= 100):
            raise InvalidCommand(f"normalised torques must be in [0, 100], got {tau_norm!r}")


def check_torque_ramp_s(value: float, /) -> None:
    """The soft start of constant torque control must be a finite duration >= 0 [s]."""
    if not (math.isfinite(value) and value >= 0):
        raise InvalidCommand(f"`torque_ramp_s` must be >= 0, got {value!r}")


def torque_grasp(
    driver: HandDriver,
    log: PhaseLog,
    tau_norm: Sequence[float],
    mass_kg: float,
    /,
    *,
    torque_ramp_s: float,
    grasp_max_s: float,
) -> None:
    """Phase ``grasp``: constant torque tau_j = tau_norm_j m_B g l_j on every joint, started
    softly over ``torque_ramp_s`` from the torque the joints already give (no jolt when the mode
    switches), then wait until the hand settles (at most ``grasp_max_s``; note
    ``grasp_settled``)."""
    with log.phase(driver, "grasp"):
        tau = normalised_torques_Nm(driver, tuple(tau_norm), mass_kg)
        ramp_torques(driver, tau, duration_s=torque_ramp_s)
        log.notes["grasp_settled"] = wait_settled(driver, max_s=grasp_max_s)


def table_down(driver: HandDriver, log: PhaseLog, release: ReleaseCheck, /) -> None:
    """Phase ``table_down``: lower the table (slider) so only the hand can hold the object."""
    with log.phase(driver, "table_down"):
        lower_table(driver, drop_mm=release.drop_mm, speed_mm_per_s=release.speed_mm_per_s,
                    hold_s=release.hold_s)
