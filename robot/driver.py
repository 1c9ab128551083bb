"""The ``HandDriver`` interface: everything a grasp strategy may read from or command to a hand.

Strategies (``robot.strategies``) talk only to this interface, so the MuJoCo hand
(:class:`robot.mujoco_hand.MujocoHand`) and a hardware driver are interchangeable. It mirrors the
dissertation's hand (Sec. 2.3.2): an encoder and a torque sensor per joint, an ON/OFF tactile sensor
on the palm, a table on a vertical slider, and a hand mount that can move vertically.

Conventions: fingers and joints are 0-based (finger ``i`` = ``hand.fingers[i]``, joint ``j`` from
the
base outwards); joint angles in [rad] (0 = finger open horizontally, positive = flexion, see
:mod:`transfer.hand`); joint torques in [N m] (positive = flexion); heights in [mm] in the world
frame
(z up, the table surface is z = 0 at the start).
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass, field
from typing import Protocol, runtime_checkable

import numpy as np

from robot.exceptions import InvalidCommand, RobotError
from transfer.hand import Hand


class JointMode(enum.Enum):
    """Control mode of one joint."""

    TORQUE = "torque"
    POSITION = "position"
    COMPLIANT = "compliant"
    LOCKED = "locked"


class SimulationDiverged(RobotError):
    """The simulation became numerically unstable (NaN state or MuJoCo bad-acceleration)."""


class TimeLimitReached(RobotError):
    """The driver's time limit was reached (the run is stopped with status ``timeout``)."""


def _check_finite(name: str, value: float) -> None:
    if value is None or not math.isfinite(value):
        raise InvalidCommand(f"`{name}` must be a finite number, got {value!r}")


@dataclass(frozen=True)
class TorqueCommand:
    """Constant torque control: the joint applies ``tau_Nm`` [N m] whatever its angle."""

    tau_Nm: float

    def __post_init__(self) -> None:
        _check_finite("tau_Nm", self.tau_Nm)

    @property
    def mode(self) -> JointMode:
        return JointMode.TORQUE


@dataclass(frozen=True)
class PositionCommand:
    """Position control towards ``target_rad`` [rad].

    Attributes:
        target_rad: Target joint angle [rad].
        rate_rad_per_s: The set-point moves towards the target at this rate [rad/s]; ``None`` = the
            set-point jumps to the target at once.
    """

    target_rad: float
    rate_rad_per_s: float | None = None

    def __post_init__(self) -> None:
        _check_finite("target_rad", self.target_rad)
        if self.rate_rad_per_s is not None and not (
            math.isfinite(self.rate_rad_per_s) and self.rate_rad_per_s > 0
        ):
            raise InvalidCommand(
                f"`rate_rad_per_s` must be a positive number or None, got {self.rate_rad_per_s!r}"
            )

    @property
    def mode(self) -> JointMode:
        return JointMode.POSITION


@dataclass(frozen=True)
class CompliantCommand:
    """Compliance control: ``tau = tau_bias - k_theta (theta - theta_ref)`` (eq. 4.23).

    Attributes:
        k_theta_Nm_per_rad: Joint stiffness k_theta [N m/rad] (> 0).
        theta_ref_rad: Reference angle [rad].
        tau_bias_Nm: Bias torque at the reference angle [N m].
    """

    k_theta_Nm_per_rad: float
    theta_ref_rad: float
    tau_bias_Nm: float = 0.0

    def __post_init__(self) -> None:
        _check_finite("theta_ref_rad", self.theta_ref_rad)
        _check_finite("tau_bias_Nm", self.tau_bias_Nm)
        k = self.k_theta_Nm_per_rad
        if k is None or not (math.isfinite(k) and k > 0):
            raise InvalidCommand(f"`k_theta_Nm_per_rad` must be a positive number, got {k!r}")

    @property
    def mode(self) -> JointMode:
        return JointMode.COMPLIANT


@dataclass(frozen=True)
class LockCommand:
    """Lock the joint at ``theta_rad`` [rad] (``None`` = where it is now)."""

    theta_rad: float | None = None

    def __post_init__(self) -> None:
        if self.theta_rad is not None:
            _check_finite("theta_rad", self.theta_rad)

    @property
    def mode(self) -> JointMode:
        return JointMode.LOCKED


JointCommand = TorqueCommand | PositionCommand | CompliantCommand | LockCommand


@dataclass(frozen=True)
class SensorReading:
    """One snapshot of every sensor.

    Attributes:
        time_s: Driver time [s].
        joint_angles_rad: (n_fingers, n_joints) encoder angles [rad].
        joint_torques_Nm: (n_fingers, n_joints) torque sensor outputs [N m].
        palm_contact: ON/OFF palm tactile sensor.
        hand_z_mm: Height of the finger base joints (hand mount) [mm].
        table_z_mm: Height of the table surface [mm].
    """

    time_s: float
    joint_angles_rad: np.ndarray = field(repr=False)
    joint_torques_Nm: np.ndarray = field(repr=False)
    palm_contact: bool
    hand_z_mm: float
    table_z_mm: float

    def __post_init__(self) -> None:
        a, t = self.joint_angles_rad, self.joint_torques_Nm
        if a.ndim != 2 or a.shape != t.shape:
            raise RobotError(
                f"joint angle {a.shape} and torque {t.shape} arrays must both be (fingers, joints)"
            )


@runtime_checkable
class HandDriver(Protocol):
    """What a strategy may use. All methods are cheap reads or commands; only :meth:`wait`
    advances time (simulation steps or real time)."""

    @property
    def hand(self) -> Hand:
        """The hand description (geometry the robot knows about itself)."""
        ...

    @property
    def control_period_s(self) -> float:
        """Period [s] at which commands take effect and sensors refresh."""
        ...

    def time_s(self) -> float:
        """Driver time [s] since the start."""
        ...

    def read(self) -> SensorReading:
        """All sensors at once."""
        ...

    def joint_angles_rad(self) -> np.ndarray:
        """(n_fingers, n_joints) encoder angles [rad]."""
        ...

    def joint_torques_Nm(self) -> np.ndarray:
        """(n_fingers, n_joints) torque sensor outputs [N m]."""
        ...

    def palm_contact(self) -> bool:
        """ON/OFF palm tactile sensor."""
        ...

    def hand_z_mm(self) -> float:
        """Height of the hand mount (finger base joints) [mm]."""
        ...

    def table_z_mm(self) -> float:
        """Height of the table surface [mm]."""
        ...

    def joint_mode(self, finger: int, joint: int, /) -> JointMode:
        """Current control mode of one joint."""
        ...

    def command(self, finger: int, joint: int, cmd: JointCommand, /) -> None:
        """Put one joint into the command's mode with the command's parameters.

        Raises:
            InvalidCommand: bad finger/joint index or command.
        """
        ...

    def move_hand(self, z_mm: float, /, *, speed_mm_per_s: float) -> None:
        """Move the hand mount vertically to ``z_mm`` at ``speed_mm_per_s`` (returns at once)."""
        ...

    def move_table(self, z_mm: float, /, *, speed_mm_per_s: float) -> None:
        """Move the table slider to ``z_mm`` at ``speed_mm_per_s`` (returns at once)."""
        ...

    def wait(self, duration_s: float, /) -> None:
        """Let ``duration_s`` [s] pass (at least one control period).

        Raises:
            TimeLimitReached: the driver's time limit was reached.
            SimulationDiverged: (simulation only) the state became unstable.
        """
        ...


def check_joint_index(hand: Hand, finger: int, joint: int) -> None:
    """Raise :class:`InvalidCommand` unless ``(finger, joint)`` exists on ``hand``."""
    if not (isinstance(finger, int | np.integer) and 0 <= finger < hand.n_fingers):
        raise InvalidCommand(f"`finger` must be in [0, {hand.n_fingers - 1}], got {finger!r}")
    n = hand.fingers[finger].n_joints
    if not (isinstance(joint, int | np.integer) and 0 <= joint < n):
        raise InvalidCommand(f"`joint` of finger {finger} must be in [0, {n - 1}], got {joint!r}")
