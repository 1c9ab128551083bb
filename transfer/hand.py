"""Robot hand descriptions (dissertation Sec. 2.3, Fig. 2.8, Fig. 2.10, Fig. 4.6).

World frame Sigma_R (used by every ``transfer`` analysis): x horizontal across the palm, y along the
object's axis, z up; the table is z = 0. The hand is planar per finger (assumption A2-2): finger
``i``
moves in the x-z plane ``y = base_y_mm``, its base joint on the palm at ``x = base_x_mm``. Joint
angles
are relative (link ``j`` w.r.t. link ``j-1``), in [rad] inside the package; all zero = the finger
fully
open, pointing horizontally away from the palm (so the open fingertip distance is
``palm_width + 2 * finger length = L_r``); positive = flexion, turning the finger down towards the
table and then inwards. Fingers with ``side = -1`` sit on the left (negative x), ``side = +1`` on
the
right. See :mod:`transfer.kinematics`.

All lengths in [mm], torques in [N m], stiffness in [N m / rad].
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Literal

from transfer.exceptions import InvalidHand

JointMode = Literal["compliant", "locked", "position"]
JOINT_MODES: tuple[str, ...] = ("compliant", "locked", "position")


@dataclass(frozen=True)
class Finger:
    """One planar finger.

    Attributes:
        link_lengths_mm: Length of each link from the base outwards [mm].
        side: -1 = left of the palm (closes towards +x), +1 = right (closes towards -x).
        base_x_mm: Base joint position across the palm [mm] (palm frame).
        base_y_mm: Base position along the object axis (y) [mm].
        spcm_modes: Joint control mode per joint during SPCM (Sec. 4.2.4 default: compliant, locked,
            position-controlled).
        k_theta_scale: This finger's share of the SPCM stiffness: k_theta_i = k_theta_scale *
        k_theta.
    """

    link_lengths_mm: tuple[float, ...]
    side: int
    base_x_mm: float
    base_y_mm: float = 0.0
    spcm_modes: tuple[str, ...] = ("compliant", "locked", "position")
    k_theta_scale: float = 1.0

    def __post_init__(self) -> None:
        if self.link_lengths_mm is None or len(self.link_lengths_mm) < 2:
            raise InvalidHand(
                f"`link_lengths_mm` needs at least 2 links, got {self.link_lengths_mm!r}"
            )
        for length in self.link_lengths_mm:
            if not (math.isfinite(length) and length > 0):
                raise InvalidHand(f"link lengths must be positive [mm], got {self.link_lengths_mm}")
        if self.side not in (-1, 1):
            raise InvalidHand(f"`side` must be -1 (left) or +1 (right), got {self.side!r}")
        if len(self.spcm_modes) != len(self.link_lengths_mm):
            raise InvalidHand(
                f"`spcm_modes` needs one mode per joint ({len(self.link_lengths_mm)}), "
                f"got {self.spcm_modes}"
            )
        for mode in self.spcm_modes:
            if mode not in JOINT_MODES:
                raise InvalidHand(f"unknown joint mode {mode!r}; valid: {', '.join(JOINT_MODES)}")
        if self.spcm_modes.count("compliant") != 1 or self.spcm_modes.count("position") != 1:
            raise InvalidHand(
                "SPCM needs exactly one compliant and one position-controlled joint per finger, "
                f"got {self.spcm_modes}"
            )
        if self.spcm_modes.index("compliant") > self.spcm_modes.index("position"):
            raise InvalidHand(
                "the compliant joint must be closer to the base than the position-controlled joint "
                f"(Sec. 4.1, p_i > s_i), got {self.spcm_modes}"
            )
        if not (math.isfinite(self.k_theta_scale) and self.k_theta_scale > 0):
            raise InvalidHand(f"`k_theta_scale` must be positive, got {self.k_theta_scale}")

    @property
    def n_joints(self) -> int:
        return len(self.link_lengths_mm)

    @property
    def length_mm(self) -> float:
        return float(sum(self.link_lengths_mm))

    @property
    def compliant_joint(self) -> int:
        """Index s_i of the compliant joint (0-based)."""
        return self.spcm_modes.index("compliant")

    @property
    def position_joint(self) -> int:
        """Index p_i of the position-controlled joint (0-based)."""
        return self.spcm_modes.index("position")


def _thesis_fingers() -> tuple[Finger, ...]:
    links = (40.0, 25.0, 25.0)
    return (
        Finger(links, side=-1, base_x_mm=-22.0, base_y_mm=0.0, k_theta_scale=1.0),
        Finger(links, side=+1, base_x_mm=22.0, base_y_mm=-20.0, k_theta_scale=0.5),
        Finger(links, side=+1, base_x_mm=22.0, base_y_mm=20.0, k_theta_scale=0.5),
    )


@dataclass(frozen=True)
class Hand:
    """A multi-fingered robot hand (planar fingers on a flat palm).

    The default is the dissertation's hand: 3 identical fingers with links 40/25/25 mm, fingertip
    diameter D_tip = 10 mm, fingertip distance when open L_r = 224 mm (Sec. 5.3), one finger
    opposing
    two, palm width 44 mm (so that 2 * 90 mm + 44 mm = L_r). SPCM roles per Sec. 4.2.4: first joint
    compliant, second locked, third position-controlled; k_theta1 = k_theta, k_theta2 = k_theta3 =
    k_theta / 2.

    Attributes:
        fingers: The fingers.
        d_tip_mm: Fingertip (and link) diameter D_tip [mm].
        l_r_mm: Distance between the fingertips when the hand is open, L_r [mm].
        palm_width_mm: Width of the palm across the fingers' plane [mm].
        palm_depth_mm: Extent of the palm along the object axis [mm].
        name: Preset name, for reports.
    """

    fingers: tuple[Finger, ...] = field(default_factory=_thesis_fingers)
    d_tip_mm: float = 10.0
    l_r_mm: float = 224.0
    palm_width_mm: float = 44.0
    palm_depth_mm: float = 60.0
    name: str = "thesis"

    def __post_init__(self) -> None:
        if self.fingers is None or len(self.fingers) < 2:
            raise InvalidHand(f"a hand needs at least 2 fingers, got {self.fingers!r}")
        sides = {f.side for f in self.fingers}
        if sides != {-1, 1}:
            raise InvalidHand("a hand needs fingers on both sides of the palm (side -1 and +1)")
        for name, value in (
            ("d_tip_mm", self.d_tip_mm),
            ("l_r_mm", self.l_r_mm),
            ("palm_width_mm", self.palm_width_mm),
            ("palm_depth_mm", self.palm_depth_mm),
        ):
            if value is None or not (math.isfinite(value) and value > 0):
                raise InvalidHand(f"`{name}` must be a positive number [mm], got {value!r}")
        if self.d_tip_mm >= min(min(f.link_lengths_mm) for f in self.fingers):
            raise InvalidHand(
                f"`d_tip_mm` ({self.d_tip_mm}) must be smaller than the shortest link"
            )

    @property
    def n_fingers(self) -> int:
        return len(self.fingers)

    @property
    def r_tip_mm(self) -> float:
        """Fingertip radius D_tip / 2 [mm]."""
        return self.d_tip_mm / 2.0

    @classmethod
    def thesis(cls) -> Hand:
        """The dissertation's three-fingered hand (the default): the Ch. 4 simulation model
        (Sec. 4.4, Fig. 4.6: links 40/25/25 mm, D_tip = 10 mm), also used for Ch. 5."""
        return cls()

    @classmethod
    def thesis_ch2(cls) -> Hand:
        """The Ch. 2 experimental hand (Sec. 2.3.2, Fig. 2.10) of the torque maps, Fig. 2.15-2.17.

        Sec. 2.3.2 gives its links (40/25/25 mm) but not its fingertip. The diameter follows from
        the chapter's own guide-line map (Sec. 2.3.3): friction is "small" when alpha < theta_btm,
        and Fig. 2.15 (mu = 0.7, alpha = 35.0 deg) is the small-friction sliding grasp of a 32 mm
        cylinder while Fig. 2.16 (mu = 1.3, alpha = 52.4 deg) is not. With the fingertip on the
        table, sin(theta_btm) = (R - r) / (R + r), so 35.0 < theta_btm <= 52.4 deg needs
        3.7 mm <= D_tip < 8.7 mm; the 10 mm tip of the Ch. 4 model gives 31.6 deg, i.e. "large
        friction" at mu = 0.7. D_tip = 6 mm (theta_btm = 43.2 deg) sits midway between the two
        friction angles (43.7 deg). Everything else is :meth:`thesis`.
        """
        return cls(d_tip_mm=6.0, name="thesis-ch2")

    @classmethod
    def preset(cls, name: str, /) -> Hand:
        """The hand called ``name`` (:data:`HAND_PRESETS`).

        Raises:
            InvalidHand: unknown name.
        """
        if name == "thesis":
            return cls.thesis()
        if name == "thesis-ch2":
            return cls.thesis_ch2()
        raise InvalidHand(f"unknown hand {name!r}; valid: {', '.join(HAND_PRESETS)}")


HAND_PRESETS: tuple[str, ...] = ("thesis", "thesis-ch2")
