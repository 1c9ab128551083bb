"""Retarget a recorded human grasp onto the robot hand joint by joint (the master-slave baseline,
dissertation Sec. 1.2, Fig. 1.3).

Input: one trial's ``kinematics.csv`` of ``scalegrasp analyze`` (relative joint angles in [deg],
flexion positive; marker positions in the table frame [mm]). Output: a
:class:`robot.strategies.master_slave.JointTrajectory` for :class:`~robot.strategies.master_slave.
MasterSlave`. The retargeting choices, all deliberate and kept simple (a master-slave system sends
the joint angles it measures; it knows nothing of the task):

* **Which finger drives which.** In the videos the index is on the left of the object and the thumb
  on the right (``docs/design.md``). The index drives every robot finger on the left of the palm
  (``side == -1``; finger 1 of the thesis hand), the thumb every finger on the right (``side ==
  +1``; the two opposing fingers 2 and 3). The angle signs need no mirroring: the recordings
  measure index angles CCW-positive and thumb angles CW-positive, and the robot's joint axes are
  side-dependent (:mod:`transfer.kinematics`), so flexion is positive and closes inwards on both.
* **Joint zero.** A human relative angle is measured from the previous segment; for the first
  joint (MCP / thumb MP) that is the metacarpal (wrist -> MCP), so a straight human finger points
  along the back of the hand, i.e. down towards the object in the grasps recorded. The robot's
  zero is the finger opened horizontally, and pointing down is ``q_1 = 90 deg``. So ``q_1 =
  theta_1 + base_offset_deg`` (90): the metacarpal plays the role of the robot palm's downward
  normal. With a vertical metacarpal every robot link then points exactly like the corresponding
  phalanx (tested). The palm's own tilt is not transferred: the robot palm cannot tilt.
* **Joint counts.** The index has three joints (MCP, PIP, DIP) -> robot joints 1, 2, 3 one to one.
  The thumb has two (MP, IP) for the robot's three: joint 1 <- MP; the IP flexion is shared by the
  remaining robot joints (``thumb_last="split"``, default: ``q_2 = q_3 = theta_t2 / 2``), so the
  robot's last link keeps the direction of the thumb's distal phalanx (the sum of the relative
  angles is preserved) and the distal pair curls like one phalanx. ``"zero"`` puts it all on
  ``q_2`` (``q_3 = 0``: the distal pair is one straight link), ``"copy"`` repeats it (``q_2 = q_3
  = theta_t2``, curling more than the thumb). The same rule folds any human/robot joint-count
  mismatch: extra robot joints share the last human angle; extra human angles are summed into the
  last robot joint.
* **Joint limits.** Targets are clipped to the robot's joint range (``joint_range_deg``, the
  scene's limits) so that no servo pushes against a stop.
* **Scale.** Link lengths are not copied (the robot's are its own); only the wrist's vertical
  motion is scaled, by ``s = robot finger length / human index length`` (mean robot finger length
  from :class:`transfer.hand.Hand`; human MCP -> tip length from the markers, the median over the
  frames of the summed segment lengths). Horizontal wrist motion is dropped: the robot hand mount
  only moves vertically.
* **Start.** The robot's base-joint plane plays the human MCP level (mean height of ``index_mcp``
  and ``thumb_mp``): it starts at ``s`` times the human MCP height above the table in the first
  frame (the table from the object resting there: ``pB_y`` minus its centroid height), the hand
  placed over the object (the robot object is centred under the palm). If the first posture would
  put a link into the object or the table there, or on the way down to it from the driver's start
  height, the start is raised to the lowest height that is clear (``start_clearance_mm``): the
  operator places the hand, nothing is sensed.
* **Time.** Real time, from the first frame; NaN samples (lost markers) are filled by linear
  interpolation in time (held at the ends).

This is the ``joint_copy`` baseline of ``scalegrasp compare``; :mod:`scalegrasp.retarget_position`
is the stronger ``position_retarget`` one (links placed where the human's are, scaled to the
robot's size, replayed contact-aware).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pandas as pd

from robot.model import default_hand_z0_mm
from robot.strategies.master_slave import JointTrajectory
from scalegrasp.errors import ScalegraspError
from transfer.column import Circle, Column
from transfer.hand import Hand
from transfer.kinematics import joint_positions

INDEX_ANGLES: tuple[str, ...] = ("theta_i1", "theta_i2", "theta_i3")
THUMB_ANGLES: tuple[str, ...] = ("theta_t1", "theta_t2")
INDEX_CHAIN: tuple[str, ...] = ("index_mcp", "index_pip", "index_dip", "index_tip")
THUMB_CHAIN: tuple[str, ...] = ("thumb_mp", "thumb_ip", "thumb_tip")
THUMB_LAST_RULES: tuple[str, ...] = ("split", "zero", "copy")


@dataclass(frozen=True)
class RetargetOptions:
    """Retargeting choices (see the module docstring).

    Attributes:
        base_offset_deg: Robot joint-1 angle of a straight human finger [deg] (90: pointing down).
        thumb_last: How the last human angle fills extra robot joints: one of
            :data:`THUMB_LAST_RULES`.
        joint_range_deg: (lower, upper) robot joint range the targets are clipped to [deg].
        start_clearance_mm: Least clearance of the links from the object and table at the start
            [mm].
        start_step_mm: Resolution of the start-height search [mm].
    """

    base_offset_deg: float = 90.0
    thumb_last: str = "split"
    joint_range_deg: tuple[float, float] = (-60.0, 150.0)
    start_clearance_mm: float = 3.0
    start_step_mm: float = 0.5

    def __post_init__(self) -> None:
        if self.base_offset_deg is None or not math.isfinite(self.base_offset_deg):
            raise ScalegraspError(f"`base_offset_deg` must be finite, got {self.base_offset_deg!r}")
        if self.thumb_last not in THUMB_LAST_RULES:
            raise ScalegraspError(f"unknown `thumb_last` rule {self.thumb_last!r}; valid: "
                                  f"{', '.join(THUMB_LAST_RULES)}")
        lo, hi = self.joint_range_deg
        if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
            raise ScalegraspError(f"`joint_range_deg` must be (lower, upper), got {(lo, hi)}")
        if not (math.isfinite(self.start_clearance_mm) and self.start_clearance_mm >= 0):
            raise ScalegraspError(
                f"`start_clearance_mm` must be >= 0, got {self.start_clearance_mm!r}"
            )
        if not (math.isfinite(self.start_step_mm) and self.start_step_mm > 0):
            raise ScalegraspError(f"`start_step_mm` must be > 0, got {self.start_step_mm!r}")


@dataclass(frozen=True)
class Retargeted:
    """A retargeted trial.

    Attributes:
        trajectory: What :class:`~robot.strategies.master_slave.MasterSlave` replays.
        length_scale: ``s`` = robot finger length / human index length.
        human_index_mm: Human index length MCP -> tip [mm].
        human_thumb_mm: Human thumb length MP -> tip [mm].
        desired_start_z_mm: ``s`` times the human MCP height above the table [mm].
        start_z_mm: The start height used (raised when the desired one was not clear) [mm].
    """

    trajectory: JointTrajectory
    length_scale: float
    human_index_mm: float
    human_thumb_mm: float
    desired_start_z_mm: float
    start_z_mm: float


def kinematics_column(kin: pd.DataFrame, name: str, /) -> np.ndarray:
    """Column ``name`` of a kinematics table as floats, NaN gaps filled by linear interpolation in
    the row order (held at the ends).

    Raises:
        ScalegraspError: the column is missing or has no finite value.
    """
    if name not in kin.columns:
        raise ScalegraspError(f"kinematics table has no column {name!r} (needed for retargeting)")
    v = pd.to_numeric(kin[name], errors="coerce").to_numpy(dtype=float)
    ok = np.isfinite(v)
    if not ok.any():
        raise ScalegraspError(f"kinematics column {name!r} has no finite value")
    if not ok.all():
        idx = np.arange(v.size)
        v = np.interp(idx, idx[ok], v[ok])
    return v


def fold_angles(human_rad: np.ndarray, n_robot: int, /, *, rule: str = "split") -> np.ndarray:
    """Map ``n_h`` human relative joint angles onto ``n_robot`` robot joints.

    The first ``min(n_h, n_robot) - 1`` angles are copied one to one. With more robot joints the
    last human angle fills the rest by ``rule`` (``split``: shared equally; ``zero``: on the first
    of them, the others 0; ``copy``: repeated). With fewer, the extra human angles are summed into
    the last robot joint.

    Args:
        human_rad: (T, n_h) relative joint angles [rad].
        n_robot: Number of robot joints (>= 1).
        rule: One of :data:`THUMB_LAST_RULES`.

    Returns:
        (T, n_robot) robot joint angles [rad].
    """
    h = np.asarray(human_rad, dtype=float)
    if h.ndim != 2 or h.shape[1] < 1:
        raise ScalegraspError(f"`human_rad` must be (T, n_h) with n_h >= 1, got {h.shape}")
    if n_robot < 1:
        raise ScalegraspError(f"`n_robot` must be >= 1, got {n_robot}")
    if rule not in THUMB_LAST_RULES:
        raise ScalegraspError(f"unknown rule {rule!r}; valid: {', '.join(THUMB_LAST_RULES)}")
    n_h = h.shape[1]
    out = np.zeros((h.shape[0], n_robot))
    if n_robot <= n_h:
        out[:, : n_robot - 1] = h[:, : n_robot - 1]
        out[:, n_robot - 1] = h[:, n_robot - 1 :].sum(axis=1)
        return out
    out[:, : n_h - 1] = h[:, : n_h - 1]
    rest = n_robot - n_h + 1
    last = h[:, n_h - 1]
    if rule == "split":
        out[:, n_h - 1 :] = (last / rest)[:, None]
    elif rule == "zero":
        out[:, n_h - 1] = last
    else:
        out[:, n_h - 1 :] = last[:, None]
    return out


def retarget_angles(
    kin: pd.DataFrame, hand: Hand, /, *, options: RetargetOptions | None = None
) -> np.ndarray:
    """Robot joint targets from the human joint angles (module docstring: sides, zero, counts).

    Args:
        kin: Kinematics table with :data:`INDEX_ANGLES` and :data:`THUMB_ANGLES` [deg].
        hand: The robot hand.
        options: Retargeting choices.

    Returns:
        (T, n_fingers, n_joints) joint targets [rad], NaN for joints a finger does not have.
    """
    opt = options or RetargetOptions()
    off = math.radians(opt.base_offset_deg)
    lo, hi = np.radians(opt.joint_range_deg)
    chains = {
        -1: np.radians(np.column_stack([kinematics_column(kin, c) for c in INDEX_ANGLES])),
        +1: np.radians(np.column_stack([kinematics_column(kin, c) for c in THUMB_ANGLES])),
    }
    n_t = len(kin)
    out = np.full((n_t, hand.n_fingers, max(f.n_joints for f in hand.fingers)), np.nan)
    for i, f in enumerate(hand.fingers):
        q = fold_angles(chains[f.side], f.n_joints, rule=opt.thumb_last)
        q[:, 0] += off
        out[:, i, : f.n_joints] = np.clip(q, lo, hi)
    return out


def chain_length_mm(kin: pd.DataFrame, markers: tuple[str, ...], /) -> float:
    """Median over the frames of the summed segment lengths along ``markers`` [mm]."""
    total = np.zeros(len(kin))
    for a, b in zip(markers[:-1], markers[1:], strict=True):
        dx = kinematics_column(kin, f"{b}_x_mm") - kinematics_column(kin, f"{a}_x_mm")
        dy = kinematics_column(kin, f"{b}_y_mm") - kinematics_column(kin, f"{a}_y_mm")
        total += np.hypot(dx, dy)
    length = float(np.median(total))
    if not length > 0:
        raise ScalegraspError(f"chain {'->'.join(markers)} has zero length in the kinematics")
    return length


def human_table_y_mm(kin: pd.DataFrame, centroid_height_mm: float, /, *, frames: int = 5) -> float:
    """Table height in the recording's frame [mm]: the object's centre ``pB_y_mm`` at rest (median
    of the first ``frames`` frames) minus its centroid height above the table ``centroid_height_mm``
    (see :class:`humanobs.objects.ObjectGeometry`)."""
    py = kinematics_column(kin, "pB_y_mm")[: max(1, frames)]
    return float(np.median(py)) - float(centroid_height_mm)


def _point_clearance_mm(column: Column, xz_mm: np.ndarray) -> np.ndarray:
    """Signed distance of points (..., 2) (x, z above the table) from the object resting centred
    at x = 0 (negative inside) [mm]; a lower bound outside polygons (conservative)."""
    sec = column.section
    c = np.array([0.0, sec.bottom_offset_mm])
    p = xz_mm - c
    if isinstance(sec, Circle):
        return np.hypot(p[..., 0], p[..., 1]) - sec.diameter_mm / 2.0
    v = np.asarray(sec.vertices_mm(), dtype=float)
    e = np.roll(v, -1, axis=0) - v
    n = np.column_stack([e[:, 1], -e[:, 0]]) / np.hypot(e[:, 0], e[:, 1])[:, None]
    n *= np.where(np.sum(n * v, axis=1) < 0, -1.0, 1.0)[:, None]  # outward (centroid inside)
    h = np.sum(n * v, axis=1)
    return np.max(p @ n.T - h, axis=-1)


def start_is_clear(
    hand: Hand, column: Column, q_rad: np.ndarray, z_mm: float, /, *, clearance_mm: float
) -> bool:
    """No link (capsule of diameter D_tip) of posture ``q_rad`` (n_fingers, n_joints) [rad] at
    base-joint height ``z_mm`` comes within ``clearance_mm`` of the object or the table, and the
    palm clears the object top."""
    pts, rad = [], []
    s = np.linspace(0.0, 1.0, 9)[:, None]
    for i, f in enumerate(hand.fingers):
        joints = joint_positions(f, np.asarray(q_rad[i, : f.n_joints], dtype=float), z_palm_mm=z_mm)
        for a, b in zip(joints[:-1], joints[1:], strict=True):
            pts.append(a + s * (b - a))
            rad.append(np.full(s.shape[0], hand.r_tip_mm))
    half = hand.palm_width_mm / 2.0
    pts.append(np.column_stack([np.linspace(-half, half, 9), np.full(9, z_mm)]))
    rad.append(np.zeros(9))
    p, r = np.concatenate(pts), np.concatenate(rad)
    if np.any(p[:, 1] - r < clearance_mm):
        return False
    return bool(np.all(_point_clearance_mm(column, p) >= r + clearance_mm))


def clear_start_height_mm(
    hand: Hand,
    column: Column,
    q_rad: np.ndarray,
    desired_z_mm: float,
    /,
    *,
    z_high_mm: float,
    clearance_mm: float = 3.0,
    step_mm: float = 0.5,
) -> float:
    """The lowest height >= ``desired_z_mm`` such that the posture ``q_rad`` is clear there and on
    the whole way down from ``z_high_mm`` (scanned every ``step_mm``) [mm]."""
    z_high = max(float(z_high_mm), float(desired_z_mm))
    zs = np.append(np.arange(z_high, desired_z_mm, -step_mm), desired_z_mm)
    last_clear = z_high
    for z in zs:
        if not start_is_clear(hand, column, q_rad, float(z), clearance_mm=clearance_mm):
            return float(last_clear)
        last_clear = float(z)
    return float(max(desired_z_mm, last_clear))


def retarget(
    kin: pd.DataFrame,
    hand: Hand,
    column: Column,
    /,
    *,
    human_table_y_mm: float,
    options: RetargetOptions | None = None,
    z_high_mm: float | None = None,
) -> Retargeted:
    """Turn one trial's human kinematics into a master-slave trajectory for ``hand``.

    Args:
        kin: The trial's kinematics table (``kinematics.csv``): ``time_s``, the joint angles
            [deg], ``wrist_y_mm`` and the finger marker positions [mm].
        hand: The robot hand.
        column: The robot's object (for the start height only).
        human_table_y_mm: Table height in the recording's frame [mm] (:func:`human_table_y_mm`).
        options: Retargeting choices.
        z_high_mm: The driver's start height [mm] (default
            :func:`robot.model.default_hand_z0_mm`).

    Raises:
        ScalegraspError: a needed column is missing or empty, or fewer than 2 frames.
    """
    opt = options or RetargetOptions()
    if len(kin) < 2:
        raise ScalegraspError(f"kinematics table has {len(kin)} frame(s); need at least 2")
    t = kinematics_column(kin, "time_s")
    q = retarget_angles(kin, hand, options=opt)
    index_mm = chain_length_mm(kin, INDEX_CHAIN)
    thumb_mm = chain_length_mm(kin, THUMB_CHAIN)
    robot_mm = float(np.mean([f.length_mm for f in hand.fingers]))
    s = robot_mm / index_mm
    wrist = kinematics_column(kin, "wrist_y_mm")
    dz = s * (wrist - wrist[0])
    mcp0 = 0.5 * (kinematics_column(kin, "index_mcp_y_mm")[0]
                  + kinematics_column(kin, "thumb_mp_y_mm")[0])
    desired = s * (mcp0 - float(human_table_y_mm))
    z_high = default_hand_z0_mm(hand, column) if z_high_mm is None else float(z_high_mm)
    z0 = clear_start_height_mm(hand, column, q[0], desired, z_high_mm=z_high,
                               clearance_mm=opt.start_clearance_mm, step_mm=opt.start_step_mm)
    traj = JointTrajectory(time_s=t - t[0], joint_rad=q, hand_dz_mm=dz, start_z_mm=z0)
    return Retargeted(traj, s, index_mm, thumb_mm, float(desired), float(z0))
