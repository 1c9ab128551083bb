"""The Generalized Grasp Strategy (dissertation Sec. 5.2, Fig. 5.2, Fig. 5.3).

With the object size known (vision, Sec. 5.2): ``d_robot > 1`` -> the direct grasp (Sec. 2.3.4:
lower the hand until the palm touches, then constant torque); ``d_robot <= 1`` -> DAM implemented as
SPCM (ch. 4), preceded by the initial adjustment motion when the section needs it (beta group (c):
triangle, rectangle; Fig. 5.3), and followed by constant torque control for the final envelope.
When the object stops during the DAM (jamming), a small dither signal on every joint lowers the
equivalent friction (Sec. 5.2, [47]).

The module also holds the parameter records the strategies need (constant torque, approach, initial
adjustment, SPCM), which :func:`transfer.plan.make_plan` fills in.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from transfer import geometry as geo
from transfer.column import Column
from transfer.exceptions import InvalidParameter, Unreachable
from transfer.hand import Hand

if TYPE_CHECKING:
    from transfer.observed import ObservedStrategy

GGS_STRATEGIES: tuple[str, ...] = ("direct", "dam", "dam_rotating")


@dataclass(frozen=True)
class DitherParams:
    """Dither recovery on jamming (Sec. 5.2).

    Attributes:
        amplitude_deg: Amplitude of the sinusoid added to every joint reference [deg].
        frequency_hz: Its frequency [Hz].
        duration_s: How long it is applied after a jam is detected [s].
        jam_speed_deg_per_s: Jam detection: the position-controlled joints still move but the
            object-contact joints are slower than this [deg/s] ...
        jam_time_s: ... for this long [s].
        max_retries: How many times dither is applied before the attempt is declared failed.
    """

    amplitude_deg: float = 2.0
    frequency_hz: float = 20.0
    duration_s: float = 0.5
    jam_speed_deg_per_s: float = 1.0
    jam_time_s: float = 0.3
    max_retries: int = 3

    def __post_init__(self) -> None:
        for name in ("amplitude_deg", "frequency_hz", "duration_s", "jam_speed_deg_per_s",
                     "jam_time_s"):
            v = getattr(self, name)
            if v is None or not (math.isfinite(v) and v > 0):
                raise InvalidParameter(f"dither `{name}` must be positive, got {v!r}")
        if not (isinstance(self.max_retries, int) and self.max_retries >= 0):
            raise InvalidParameter(
                f"`max_retries` must be an integer >= 0, got {self.max_retries!r}"
            )


@dataclass(frozen=True)
class GGSPlan:
    """The GGS decision for one object.

    Attributes:
        strategy: "direct", "dam" or "dam_rotating" (DAM with the initial adjustment motion).
        phases: Ordered phase names the robot executes.
        d_robot: The size used for the decision.
        needs_initial_adjustment: Beta group (c).
        dither: Recovery parameters (used by the DAM strategies).
        reason: Why, with the numbers.
    """

    strategy: str
    phases: tuple[str, ...]
    d_robot: float
    needs_initial_adjustment: bool
    dither: DitherParams
    reason: str

    def __post_init__(self) -> None:
        if self.strategy not in GGS_STRATEGIES:
            raise InvalidParameter(f"GGS strategy must be one of {GGS_STRATEGIES}")


def ggs_plan(
    column: Column,
    hand: Hand,
    /,
    *,
    dither: DitherParams | None = None,
    d_robot: float | None = None,
    observed: ObservedStrategy | None = None,
) -> GGSPlan:
    """Choose the GGS branch (Fig. 5.2) for ``column``.

    Args:
        column: The object.
        hand: The hand.
        dither: Dither parameters (default :class:`DitherParams`).
        d_robot: Override the size (e.g. the palm-sensor estimate pi H / L_r); default the true
            L_o / L_r, as from vision in Sec. 5.2.
        observed: A strategy from human observation: its ``direct_min_d`` replaces the 1.0
            boundary, and its ``adjustment_shapes`` add the initial adjustment for those shapes
            when the section has a resting face to tilt about. None: the thesis GGS.
    """
    dither = DitherParams() if dither is None else dither
    d = geo.d_robot(column.circumference_mm, hand.l_r_mm) if d_robot is None else float(d_robot)
    if not (math.isfinite(d) and d > 0):
        raise InvalidParameter(f"`d_robot` must be positive, got {d_robot!r}")
    adjust = geo.needs_initial_adjustment(column.section)
    observed_adjust = (
        observed is not None and not adjust and observed.uses_adjustment(column.shape)
        and geo.adjustment_tilt_deg(column.section, hand.d_tip_mm) is not None
    )
    adjust = adjust or observed_adjust
    a_bound = 1.0 if observed is None else float(observed.direct_min_d)
    a_txt = "1.0" if a_bound == 1.0 else f"{a_bound:.3f} (observed)"
    if d > a_bound:
        return GGSPlan(
            "direct",
            ("lower_until_palm_contact", "constant_torque"),
            d,
            adjust,
            dither,
            f"d_robot = {d:.3f} > {a_txt}: direct grasp (Fig. 5.2)",
        )
    phases = ["approach"]
    if adjust:
        phases.append("initial_adjustment")
    phases += ["spcm", "constant_torque"]
    beta = geo.section_beta_angles_deg(column.section)
    why = f"d_robot = {d:.3f} <= {a_txt}: DAM (SPCM)"
    if observed_adjust:
        why += f"; initial adjustment first (observed in humans for {column.shape})"
    elif adjust:
        why += (
            f"; beta = ({beta[0]:.0f}, {beta[1]:.0f}) deg, group (c): initial adjustment first "
            "(Fig. 5.3)"
        )
    why += "; dither on jamming"
    return GGSPlan("dam_rotating" if adjust else "dam", tuple(phases), d, adjust, dither, why)


# --------------------------------------------------------------------------- strategy parameters

G_M_PER_S2 = 9.81


@dataclass(frozen=True)
class TorqueCommand:
    """Constant torque control (Task 3; Sec. 2.3.3, Fig. 2.15).

    Attributes:
        normalized: ``tau_j / (m_B g l_j)`` per joint [-] (the same for every finger).
        torque_Nm: Per finger, per joint torque [N m].
    """

    normalized: tuple[float, ...]
    torque_Nm: tuple[tuple[float, ...], ...]


def torque_command(column: Column, hand: Hand, normalized: tuple[float, ...], /) -> TorqueCommand:
    """Torques ``tau_ij = normalized_j * m_B g l_ij`` [N m] (l in metres)."""
    norm = tuple(float(v) for v in normalized)
    n_j = max(f.n_joints for f in hand.fingers)
    if len(norm) != n_j or not all(math.isfinite(v) and v > 0 for v in norm):
        raise InvalidParameter(f"`torque_norm` must be {n_j} positive numbers, got {normalized!r}")
    w = column.mass_kg * G_M_PER_S2
    tau = tuple(
        tuple(norm[j] * w * f.link_lengths_mm[j] / 1000.0 for j in range(f.n_joints))
        for f in hand.fingers
    )
    return TorqueCommand(norm, tau)


@dataclass(frozen=True)
class ApproachParams:
    """Approach phase (Sec. 2.3.4, Fig. 2.14(a)-(b)): fingertips down to the table, then along it.

    Attributes:
        side_clearance_mm: Lateral clearance between fingertip and object when lowering [mm].
        descent_speed_mm_per_s: Hand lowering speed [mm/s].
        table_contact_torque_Nm: Joint-torque change that signals table contact [N m].
        slide_speed_mm_per_s: Fingertip speed along the table [mm/s].
        object_contact_torque_Nm: Joint-torque change that signals object contact [N m].
    """

    side_clearance_mm: float = 10.0
    descent_speed_mm_per_s: float = 20.0
    table_contact_torque_Nm: float = 0.01
    slide_speed_mm_per_s: float = 5.0
    object_contact_torque_Nm: float = 0.01

    def __post_init__(self) -> None:
        for name, v in self.__dict__.items():
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                raise InvalidParameter(f"approach `{name}` must be positive, got {v!r}")


@dataclass(frozen=True)
class AdjustmentParams:
    """Initial adjustment motion (Sec. 2.3.5, Fig. 2.20): tilt about a bottom edge with one finger.

    Attributes:
        push_finger: Index of the pushing finger.
        push_height_mm: Height of the push point p_top above the table [mm] (the top, Fig. 2.23(c)).
        pivot_side: +1 = rotate about the right bottom edge (push from the left), -1 the left one.
        target_gap_mm: Height of the lifted edge that lets a fingertip in [mm] (1.2 D_tip).
        target_tilt_deg: Tilt that gives ``target_gap_mm`` [deg].
        max_tilt_deg: Tilt where the centroid passes over the pivot (the object would fall) [deg].
    """

    push_finger: int
    push_height_mm: float
    pivot_side: int
    target_gap_mm: float
    target_tilt_deg: float
    max_tilt_deg: float


def adjustment_params(
    column: Column, hand: Hand, /, *, gap_factor: float = 1.2, force: bool = False
) -> AdjustmentParams | None:
    """Initial adjustment parameters for beta-group-(c) sections; None when not needed.

    Args:
        column: The object.
        hand: The hand.
        gap_factor: Gap to open, in fingertip diameters.
        force: Compute them for any section with a resting face (an initial adjustment observed
            in humans for that shape), not only for beta group (c); a circle still gives None.

    Raises:
        Unreachable: the gap needs a tilt beyond the toppling angle (resting face too short).
    """
    sec = column.section
    if not geo.needs_initial_adjustment(sec) and not (
        force and geo.bottom_face_length_mm(sec) > 0.0
    ):
        return None
    b = geo.bottom_face_length_mm(sec)
    gap = gap_factor * hand.d_tip_mm
    max_tilt = math.degrees(math.atan2(b / 2.0, sec.bottom_offset_mm))
    if gap >= b or math.degrees(math.asin(gap / b)) >= max_tilt:
        raise Unreachable(
            f"the initial adjustment cannot open a {gap:.1f} mm gap under the {column.shape} "
            f"(resting face {b:.1f} mm; the object topples at {max_tilt:.0f} deg)"
        )
    left = next(i for i, f in enumerate(hand.fingers) if f.side < 0)
    return AdjustmentParams(left, sec.height_mm, +1, gap, math.degrees(math.asin(gap / b)),
                            max_tilt)


@dataclass(frozen=True)
class SPCMParams:
    """SPCM{k_theta, delta_theta_p} for the DAM (Sec. 4.2, Fig. 4.7).

    Attributes:
        k_theta_Nm_per_rad: k_theta [N m/rad]; finger i uses ``k_theta_scale_i * k_theta``.
        k_theta_per_finger_Nm_per_rad: The per-finger values [N m/rad].
        delta_theta_p_deg: Total turn of the position-controlled joints [deg].
        theta_p_start_deg: Where the ramp starts [deg].
        ramp_rate_deg_per_s: Ramp speed [deg/s].
        region: "sufficient" (eq. 4.17) or "csm" (Sec. 4.2.3) - the region the choice lies in;
            "override" for values a user set (``sweep objects --delta-theta-p-deg``).
        clearance: Normalised distance of the choice from the region boundary [-].
        margin_met: clearance >= the requested margin.
    """

    k_theta_Nm_per_rad: float
    k_theta_per_finger_Nm_per_rad: tuple[float, ...]
    delta_theta_p_deg: float
    theta_p_start_deg: float
    ramp_rate_deg_per_s: float
    region: str
    clearance: float
    margin_met: bool


def choose_spcm(
    sufficient: np.ndarray,
    csm: np.ndarray,
    k_grid_Nm_per_rad: np.ndarray,
    delta_grid_deg: np.ndarray,
    hand: Hand,
    /,
    *,
    margin: float = 0.1,
    theta_p_start_deg: float = 15.0,
    ramp_rate_deg_per_s: float = 20.0,
    delta_theta_p_deg: float | None = None,
) -> SPCMParams | None:
    """Pick the most interior point of the lift region of a k_theta-delta_theta_p map.

    With ``delta_theta_p_deg`` (an observed ramp amplitude, which must be a value of
    ``delta_grid_deg``) only k_theta is chosen: the most interior point of the region on that
    column of the map; None when the column holds no lifting cell.

    The region is the sufficient one (guaranteed lift, eq. 4.17) when it is not empty, else the CSM
    one. Distances are measured on the grid with both axes normalised to [0, 1] (cells outside the
    grid count as outside the region); the point farthest from the boundary is chosen (ties: the
    smallest k_theta, then the smallest delta_theta_p). None when both regions are empty.

    Args:
        sufficient: (K, D) bool.
        csm: (K, D) bool.
        k_grid_Nm_per_rad: (K,) increasing [N m/rad].
        delta_grid_deg: (D,) increasing [deg].
        hand: For the per-finger k_theta scales.
        margin: Required clearance [-].
        theta_p_start_deg: Ramp start [deg].
        ramp_rate_deg_per_s: Ramp speed [deg/s].
        delta_theta_p_deg: Fixed delta_theta_p [deg] (None: chosen from the map).
    """
    from scipy import ndimage

    suff = np.asarray(sufficient, dtype=bool)
    cs = np.asarray(csm, dtype=bool)
    k = np.asarray(k_grid_Nm_per_rad, dtype=float)
    dg = np.asarray(delta_grid_deg, dtype=float)
    if suff.shape != (len(k), len(dg)) or cs.shape != suff.shape:
        raise InvalidParameter(
            f"lift map arrays must be ({len(k)}, {len(dg)}), got {suff.shape} and {cs.shape}"
        )
    if len(k) < 2 or len(dg) < 2 or np.any(np.diff(k) <= 0) or np.any(np.diff(dg) <= 0):
        raise InvalidParameter("the k_theta and delta_theta_p grids must be increasing, >= 2 each")
    for name, v in (("theta_p_start_deg", theta_p_start_deg),
                    ("ramp_rate_deg_per_s", ramp_rate_deg_per_s)):
        if not math.isfinite(v) or (name == "ramp_rate_deg_per_s" and v <= 0):
            raise InvalidParameter(f"`{name}` must be finite (rate positive), got {v!r}")
    col = slice(None)
    if delta_theta_p_deg is not None:
        hit = np.flatnonzero(np.isclose(dg, float(delta_theta_p_deg), rtol=0.0, atol=1e-9))
        if hit.size != 1:
            raise InvalidParameter(f"`delta_theta_p_deg` = {delta_theta_p_deg!r} is not a value "
                                   f"of the delta_theta_p grid {dg.tolist()}")
        col = slice(int(hit[0]), int(hit[0]) + 1)
    region, name = (suff, "sufficient") if suff[:, col].any() else (cs, "csm")
    if not region[:, col].any():
        return None
    padded = np.pad(region, 1, constant_values=False)
    dist = ndimage.distance_transform_edt(
        padded, sampling=(1.0 / (len(k) - 1), 1.0 / (len(dg) - 1))
    )[1:-1, 1:-1]
    dist = np.where(region, dist, -1.0)
    restricted = np.full_like(dist, -2.0)
    restricted[:, col] = dist[:, col]
    i, j = np.unravel_index(int(np.argmax(restricted)), dist.shape)
    k_sel = float(k[i])
    return SPCMParams(
        k_theta_Nm_per_rad=k_sel,
        k_theta_per_finger_Nm_per_rad=tuple(f.k_theta_scale * k_sel for f in hand.fingers),
        delta_theta_p_deg=float(dg[j]),
        theta_p_start_deg=float(theta_p_start_deg),
        ramp_rate_deg_per_s=float(ramp_rate_deg_per_s),
        region=name,
        clearance=float(dist[i, j]),
        margin_met=bool(dist[i, j] >= margin),
    )
