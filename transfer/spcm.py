"""Self-Posture Changing Motion geometry (dissertation Sec. 4.1, eq. 4.1-4.4; Sec. 3.3 for the DAM).

Frames and conventions are those of :mod:`transfer.hand`: world x across the palm, y along the
object's axis, z up, table z = 0; finger ``i`` moves in the plane ``y = base_y_mm``; joint angles
are relative, positive = flexion. Everything here is evaluated with the object **fixed** on the
table, as in the thesis (Sec. 4.2.2: "under the assumption that the object does not move").

Modelling choices (the thesis is not explicit about them):

* Object: a circular column (radius ``R = H_object / 2``) lying on the table, its axis along y at
  ``x = x_B`` (the middle between the leftmost and rightmost finger bases), ``z = R``. Only circular
  sections are supported (the thesis' SPCM simulation uses a cylinder).
* Fingers: every link is a capsule of radius ``r = D_tip / 2`` around its axis segment; the
  contacting link ``h_i`` is the last link (Sec. 4.2.4: joint 3 is position-controlled and the
  fingertip link touches the object). Contact = the distance from the object axis to the last link's
  axis segment equals ``R + r``; the contact is on the link's side when the closest point is inside
  the segment and on the hemispherical fingertip when it is the segment's end
  (``SPCMState.on_tip``).
* Start posture (:class:`StartPosture`, the DAM start: "tips in contact near the bottom, fingers
  upright"): every locked joint at ``locked_deg`` (default 0: links 1 and 2 in line); the fingertip
  centre at height ``tip_height_mm`` (default ``r``: the fingertip rests on the table) touching the
  object with the fingertip itself at the lowest point a fingertip on the table can reach, i.e. the
  contact normal is inclined ``theta_btm`` above the horizontal, ``sin(theta_btm) = (R - r)/(R +
  r)`` (Fig. 2.12); the position-controlled joint is chosen so that the last link leans ``theta_btm
  + tip_tilt_deg`` (default 5 deg) from the vertical towards the object, so that the fingertip and
  not the side of the link touches. The reference finger (the first one) fixes the palm height
  ``z_palm_mm`` and its compliant joint angle; every other finger closes its compliant joint until
  its last link touches. Palm height and initial joint angles are thus functions of ``H_object``
  (:func:`start_posture`); for the thesis hand: H = 10 mm: (98.7, 0, -3.7) deg, palm 94.2 mm; H = 20
  mm: (87.8, 0, 26.7) deg, palm 92.7 mm; H = 30 mm: (81.5, 0, 43.5) deg, palm 89.8 mm. An explicit
  ``position_deg`` (e.g. 15 deg, where the experiment of Sec. 4.3 starts) is also accepted; then the
  last link's side may touch first. Why the default: with a fixed ``position_deg`` a larger object
  makes the fingers more upright, so its initial contact normal can be *lower* than a smaller
  object's, and the sufficient regions of Fig. 4.7(b) are not nested; with the fingertip at
  theta_btm they are (theta_btm grows with H).
* SPCM{k_theta, dtheta_p}: the position-controlled joint turns by ``dtheta_p``; the compliant joint
  turns by ``dtheta_s`` such that the last link keeps touching the (fixed) object (eq. 4.2-4.4); the
  locked joints do not move. Then ``tau_s = tau_bias = -k_theta_i * dtheta_s`` (Sec. 4.2.2, zero at
  the start). Positive ``dtheta_p`` (flexion) pushes into the object, so ``dtheta_s < 0`` and
  ``tau_s > 0`` (the compliant joint pushes the finger towards the object).
* Finger-table contact is not modelled (the thesis only considers finger-object contacts); the
  fingertip's height is reported in :attr:`SPCMState.tip_z_mm` so callers can see when the virtual
  fingertip would go below the table.

Contact quantities (3D, world frame): ``contact_mm`` the contact point, ``normal`` the finger's
outward unit normal there ``n_CFi`` (pointing into the object; the object's is ``n_CBi = -n_CFi``),
``jac_mm`` the column ``J_i = d p_C / d theta_s`` [mm/rad] of the contact point fixed on the link,
so ``tau_si = J_i^t f_ci`` for the force ``f_ci`` [N] the finger applies to the object (tau in [N
mm]). ``J_i`` has no y component: the y component of a contact force produces no compliant-joint
torque.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq

from transfer.column import Circle, Column
from transfer.exceptions import InvalidObject, InvalidParameter, Unreachable
from transfer.hand import Finger, Hand
from transfer.kinematics import joint_positions

_NEWTON_STEPS = 30
_HOMOTOPY_STEPS = 6
_TOL_MM = 1e-9


@dataclass(frozen=True)
class StartPosture:
    """Where the hand is at the start of the SPCM (see the module docstring).

    Attributes:
        locked_deg: Angle of every locked joint (relative) [deg].
        position_deg: Initial angle of the position-controlled joint (relative) [deg]; ``None`` =
            chosen so that the last link leans ``tip_tilt_deg`` more than the contact normal
            (``theta_btm`` when the fingertip rests on the table), so that the fingertip itself
            touches the object.
        tip_height_mm: Height of the reference fingertip's centre above the table [mm]; ``None`` =
            the fingertip radius (the fingertip rests on the table).
        tip_tilt_deg: See ``position_deg`` [deg] (> 0).
    """

    locked_deg: float = 0.0
    position_deg: float | None = None
    tip_height_mm: float | None = None
    tip_tilt_deg: float = 5.0

    def __post_init__(self) -> None:
        for name in ("locked_deg", "position_deg"):
            value = getattr(self, name)
            if name == "position_deg" and value is None:
                continue
            if value is None or not math.isfinite(value) or not -180.0 < value < 180.0:
                raise InvalidParameter(f"`{name}` must be in (-180, 180) deg, got {value!r}")
        if self.tip_height_mm is not None and not (
            math.isfinite(self.tip_height_mm) and self.tip_height_mm >= 0
        ):
            raise InvalidParameter(
                f"`tip_height_mm` must be >= 0 [mm] or None, got {self.tip_height_mm!r}"
            )
        if self.tip_tilt_deg is None or not (0.0 < self.tip_tilt_deg < 60.0):
            raise InvalidParameter(
                f"`tip_tilt_deg` must be in (0, 60) deg, got {self.tip_tilt_deg!r}"
            )


@dataclass(frozen=True)
class HandPosture:
    """The start posture of the hand around the object.

    Attributes:
        q_rad: (n, m) relative joint angles of every finger [rad].
        z_palm_mm: Height of the finger base joints above the table [mm].
        object_center_xz_mm: (2,) object axis position (x, z) [mm].
        object_radius_mm: Object radius R [mm].
        link_radius_mm: Link / fingertip radius r [mm].
    """

    q_rad: np.ndarray
    z_palm_mm: float
    object_center_xz_mm: np.ndarray
    object_radius_mm: float
    link_radius_mm: float


@dataclass(frozen=True)
class SPCMState:
    """The hand after SPCM{., dtheta_p} with the object fixed, for a batch of D rotations.

    Attributes:
        delta_theta_p_rad: (D,) rotation of the position-controlled joints [rad].
        delta_theta_s_rad: (D, n) rotation of the compliant joints [rad] (NaN where not solved).
        q_rad: (D, n, m) joint angles [rad].
        contact_mm: (D, n, 3) contact points (x, y, z) [mm].
        normal: (D, n, 3) finger outward unit normals n_CFi at the contacts.
        jac_mm: (D, n, 3) J_i = d p_C / d theta_s [mm/rad].
        tip_z_mm: (D, n) height of the fingertip centres [mm].
        on_tip: (D, n) True when the contact is on the hemispherical fingertip.
        valid: (D, n) True where the contact constraint was solved and the finger pushes on the
            object only with its last link.
        posture: The start posture.
    """

    delta_theta_p_rad: np.ndarray
    delta_theta_s_rad: np.ndarray
    q_rad: np.ndarray
    contact_mm: np.ndarray
    normal: np.ndarray
    jac_mm: np.ndarray
    tip_z_mm: np.ndarray
    on_tip: np.ndarray
    valid: np.ndarray
    posture: HandPosture

    def tau_s_Nmm(self, k_theta_Nm_per_rad: float | np.ndarray, hand: Hand, /) -> np.ndarray:
        """Compliant joint torques ``tau_s = -k_theta_i dtheta_s`` [N mm].

        Args:
            k_theta_Nm_per_rad: scalar or (K,) base stiffness k_theta [N m / rad];
                k_theta_i = k_theta_scale_i * k_theta.
            hand: The hand (for the per-finger scales).

        Returns:
            (..., D, n) torques [N mm] (a leading K axis when ``k_theta`` is an array).
        """
        scale = np.array([f.k_theta_scale for f in hand.fingers])
        k = np.asarray(k_theta_Nm_per_rad, dtype=float)[..., None, None] * 1e3
        return -k * scale * self.delta_theta_s_rad


def _require_circle(column: Column) -> float:
    if not isinstance(column.section, Circle):
        raise InvalidObject(
            f"the SPCM analysis supports circular columns only, got a {column.shape!r} section"
        )
    return column.section.diameter_mm / 2.0


def _object_center(hand: Hand, big_r: float) -> np.ndarray:
    xs = [f.base_x_mm for f in hand.fingers]
    return np.array([(min(xs) + max(xs)) / 2.0, big_r])


def _segment_closest(
    p0: np.ndarray, p1: np.ndarray, c: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Closest point of segments p0-p1 (..., 2) to c (2,): (foot, distance, at_end)."""
    d = p1 - p0
    length2 = np.sum(d * d, axis=-1)
    t = np.sum((c - p0) * d, axis=-1) / length2
    at_end = t >= 1.0
    t = np.clip(t, 0.0, 1.0)
    foot = p0 + t[..., None] * d
    return foot, np.linalg.norm(c - foot, axis=-1), at_end


def _last_link(finger: Finger, q: np.ndarray, z_palm: float) -> tuple[np.ndarray, np.ndarray]:
    pts = joint_positions(finger, q, z_palm_mm=z_palm)
    return pts[..., -2, :], pts[..., -1, :]


def _joint_column(finger: Finger, q: np.ndarray, z_palm: float, joint: int, p: np.ndarray):
    """(..., 2) d p / d q_joint for points p (..., 2) fixed on links beyond ``joint``."""
    pts = joint_positions(finger, q, z_palm_mm=z_palm)
    r = p - pts[..., joint, :]
    s = finger.side
    return np.stack([s * r[..., 1], -s * r[..., 0]], axis=-1)


def start_posture(
    hand: Hand, column: Column, /, posture: StartPosture | None = None
) -> HandPosture:
    """The DAM start posture: every last link touching the object near its bottom.

    Args:
        hand: The hand (each finger needs one compliant and one position-controlled joint).
        column: A circular column lying on the table.
        posture: Placement parameters (default :class:`StartPosture`).

    Returns:
        The posture (joint angles, palm height, object placement).

    Raises:
        InvalidObject: The section is not a circle.
        Unreachable: A finger cannot touch the object in the requested posture.
    """
    posture = StartPosture() if posture is None else posture
    big_r = _require_circle(column)
    r = hand.r_tip_mm
    centre = _object_center(hand, big_r)
    z_tip = r if posture.tip_height_mm is None else posture.tip_height_mm
    if abs(centre[1] - z_tip) >= big_r + r:
        raise Unreachable(
            f"a fingertip at height {z_tip:.2f} mm cannot touch an object of diameter "
            f"{2 * big_r:.2f} mm lying on the table"
        )
    if posture.position_deg is None:
        return _posture_with_tip_contact(hand, column, posture, centre, big_r, r, z_tip)
    return _posture(hand, posture, posture.position_deg, centre, big_r, r, z_tip)


def _posture_with_tip_contact(
    hand: Hand, column: Column, posture: StartPosture, centre, big_r: float, r: float, z_tip: float
) -> HandPosture:
    """Solve the position-joint angle so the last link leans psi + tip_tilt from the vertical."""
    psi = math.asin((centre[1] - z_tip) / (big_r + r))  # contact normal elevation (theta_btm)
    target = math.pi / 2 + psi + math.radians(posture.tip_tilt_deg)

    def lean(position_deg: float) -> float:
        q = _posture(hand, posture, position_deg, centre, big_r, r, z_tip, only_first=True)
        return float(np.sum(q.q_rad[0])) - target

    grid = np.linspace(-60.0, 120.0, 19)
    values = []
    for p in grid:
        try:
            values.append(lean(float(p)))
        except Unreachable:
            values.append(np.nan)
    v = np.array(values)
    for k in range(len(grid) - 1):
        if np.isfinite(v[k]) and np.isfinite(v[k + 1]) and v[k] * v[k + 1] <= 0:
            p = brentq(lean, grid[k], grid[k + 1], xtol=1e-10)
            return _posture(hand, posture, p, centre, big_r, r, z_tip)
    raise Unreachable(
        "no position-joint angle makes the first finger's last link lean "
        f"{math.degrees(target) - 90:.1f} deg from the vertical while touching the "
        f"{column.shape} of diameter {2 * big_r:.1f} mm; give `position_deg` explicitly"
    )


def _posture(
    hand: Hand,
    posture: StartPosture,
    position_deg: float,
    centre: np.ndarray,
    big_r: float,
    r: float,
    z_tip: float,
    *,
    only_first: bool = False,
) -> HandPosture:
    qs: list[np.ndarray] = []
    z_palm: float | None = None
    for i, finger in enumerate(hand.fingers):
        base_q = np.where(
            np.array(finger.spcm_modes) == "locked", math.radians(posture.locked_deg), 0.0
        )
        base_q[finger.position_joint] = math.radians(position_deg)
        q_of = _angle_setter(base_q, finger.compliant_joint)
        if i == 0:
            gap = _reference_gap(finger, q_of, centre, big_r + r, z_tip)
        else:
            gap = _fixed_palm_gap(finger, q_of, centre, big_r + r, z_palm)
        theta = _close_until_contact(gap, finger, q_of, i)
        q = q_of(np.array(theta))
        if i == 0:
            z_palm = z_tip - float(joint_positions(finger, q, z_palm_mm=0.0)[-1, 1])
        qs.append(q)
        if only_first:
            break
    assert z_palm is not None
    return HandPosture(
        q_rad=np.stack(qs),
        z_palm_mm=z_palm,
        object_center_xz_mm=centre,
        object_radius_mm=big_r,
        link_radius_mm=r,
    )


def _angle_setter(base_q: np.ndarray, joint: int):
    def q_of(theta: np.ndarray) -> np.ndarray:
        theta = np.asarray(theta, dtype=float)
        q = np.broadcast_to(base_q, theta.shape + base_q.shape).copy()
        q[..., joint] = theta
        return q

    return q_of


def _reference_gap(finger: Finger, q_of, centre: np.ndarray, rr: float, z_tip: float):
    """Gap of the last link when the palm height keeps the fingertip at ``z_tip``."""

    def gap(theta):
        q = q_of(theta)
        pts = joint_positions(finger, q, z_palm_mm=0.0)
        pts = (
            pts
            + np.stack([np.zeros_like(pts[..., -1, 1]), z_tip - pts[..., -1, 1]], -1)[..., None, :]
        )
        return _segment_closest(pts[..., -2, :], pts[..., -1, :], centre)[1] - rr

    return gap


def _fixed_palm_gap(finger: Finger, q_of, centre: np.ndarray, rr: float, z_palm: float):
    def gap(theta):
        pts = joint_positions(finger, q_of(theta), z_palm_mm=z_palm)
        return _segment_closest(pts[..., -2, :], pts[..., -1, :], centre)[1] - rr

    return gap


def _close_until_contact(gap, finger: Finger, q_of, index: int) -> float:
    """Flex the compliant joint from open until the last link first touches the object."""
    grid = np.radians(np.linspace(-30.0, 200.0, 461))
    values = gap(grid)
    tips = joint_positions(finger, q_of(grid), z_palm_mm=0.0)[:, -1, 1]
    for k in range(len(grid) - 1):
        if values[k] > 0 >= values[k + 1] and tips[k + 1] < 0:
            # the first touch with the fingertip below the base: a downward (DAM) posture
            return float(
                brentq(lambda t: float(gap(np.array(t))), grid[k], grid[k + 1], xtol=1e-13)
            )
    raise Unreachable(
        f"finger {index + 1} cannot touch the object with its last link in the requested start "
        "posture; try another `locked_deg`/`position_deg`/`tip_height_mm`"
    )


def _last_link_gap(
    hand: Hand, posture: HandPosture, q: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """For q (D, n, m): gap (D, n) [mm], d gap / d theta_s (D, n), foot (D, n, 2), at_end."""
    c = posture.object_center_xz_mm
    rr = posture.object_radius_mm + posture.link_radius_mm
    gaps, slopes, feet, ends = [], [], [], []
    for i, finger in enumerate(hand.fingers):
        pts = joint_positions(finger, q[:, i, :], z_palm_mm=posture.z_palm_mm)
        foot, dist, at_end = _segment_closest(pts[:, -2, :], pts[:, -1, :], c)
        n_cf = (c - foot) / dist[:, None]
        r = foot - pts[:, finger.compliant_joint, :]
        # d foot / d theta_s = side * (r_z, -r_x); d gap = -n_cf . d foot
        slope = -finger.side * (n_cf[:, 0] * r[:, 1] - n_cf[:, 1] * r[:, 0])
        gaps.append(dist - rr)
        slopes.append(slope)
        feet.append(foot)
        ends.append(at_end)
    return np.stack(gaps, 1), np.stack(slopes, 1), np.stack(feet, 1), np.stack(ends, 1)


def spcm_state(
    hand: Hand,
    column: Column,
    delta_theta_p_rad: np.ndarray,
    /,
    *,
    posture: StartPosture | HandPosture | None = None,
) -> SPCMState:
    """Solve SPCM{., dtheta_p} with the object fixed (eq. 4.2-4.4), batched over dtheta_p.

    Every finger's position-controlled joint turns by ``dtheta_p`` (the same for all fingers, as in
    Sec. 4.2.4); each compliant joint turns by the ``dtheta_s`` that keeps the last link touching
    the object. Solved by Newton's method along a homotopy from the start posture (so the solution
    is the branch connected to it).

    Args:
        hand: The hand.
        column: A circular column on the table.
        delta_theta_p_rad: (D,) rotations of the position-controlled joints [rad].
        posture: A :class:`StartPosture` (placement rule) or an explicit :class:`HandPosture`.

    Returns:
        The batched :class:`SPCMState`.

    Raises:
        InvalidObject: The section is not a circle.
        InvalidParameter: ``delta_theta_p_rad`` is not a finite 1-D array.
        Unreachable: The start posture cannot be built.
    """
    dtp = np.atleast_1d(np.asarray(delta_theta_p_rad, dtype=float))
    if dtp.ndim != 1 or not np.all(np.isfinite(dtp)):
        raise InvalidParameter(
            f"`delta_theta_p_rad` must be a finite 1-D array [rad], got shape {dtp.shape}"
        )
    _require_circle(column)
    if not isinstance(posture, HandPosture):
        posture = start_posture(hand, column, posture)
    n = hand.n_fingers
    m = posture.q_rad.shape[1]
    p_idx = np.array([f.position_joint for f in hand.fingers])
    s_idx = np.array([f.compliant_joint for f in hand.fingers])
    fingers = np.arange(n)
    dts = np.zeros((dtp.size, n))
    q = np.broadcast_to(posture.q_rad, (dtp.size, n, m)).copy()
    for step in range(1, _HOMOTOPY_STEPS + 1):
        q[:, fingers, p_idx] = posture.q_rad[fingers, p_idx] + dtp[:, None] * step / _HOMOTOPY_STEPS
        for _ in range(_NEWTON_STEPS):
            q[:, fingers, s_idx] = posture.q_rad[fingers, s_idx] + dts
            gap, slope, _, _ = _last_link_gap(hand, posture, q)
            safe = np.where(np.abs(slope) > 1e-9, slope, np.nan)
            dts = dts - np.clip(gap / safe, -0.2, 0.2)
            if not np.any(np.abs(gap) > 1e-11):  # NaN (failed) entries stop iterating too
                break
    q[:, fingers, s_idx] = posture.q_rad[fingers, s_idx] + dts
    gap, slope, foot, at_end = _last_link_gap(hand, posture, q)
    valid = np.isfinite(dts) & (np.abs(gap) < 1e-7) & (slope < 0)
    valid &= _only_last_link_touches(hand, posture, q)
    c = posture.object_center_xz_mm
    n2 = (c - foot) / np.linalg.norm(c - foot, axis=-1, keepdims=True)
    contact2 = c - posture.object_radius_mm * n2
    ys = np.array([f.base_y_mm for f in hand.fingers])
    contact = np.stack([contact2[..., 0], np.broadcast_to(ys, gap.shape), contact2[..., 1]], -1)
    normal = np.stack([n2[..., 0], np.zeros_like(gap), n2[..., 1]], -1)
    jac = np.zeros_like(contact)
    tip_z = np.zeros_like(gap)
    for i, finger in enumerate(hand.fingers):
        col = _joint_column(
            finger, q[:, i, :], posture.z_palm_mm, finger.compliant_joint, contact2[:, i, :]
        )
        jac[:, i, 0], jac[:, i, 2] = col[..., 0], col[..., 1]
        tip_z[:, i] = joint_positions(finger, q[:, i, :], z_palm_mm=posture.z_palm_mm)[:, -1, 1]
    bad = ~valid
    dts = np.where(np.abs(dts) < 1e-12, 0.0, dts)  # round-off of the start posture's contact
    dts = np.where(bad, np.nan, dts)
    return SPCMState(
        delta_theta_p_rad=dtp,
        delta_theta_s_rad=dts,
        q_rad=q,
        contact_mm=contact,
        normal=normal,
        jac_mm=jac,
        tip_z_mm=tip_z,
        on_tip=at_end,
        valid=valid,
        posture=posture,
    )


def _only_last_link_touches(hand: Hand, posture: HandPosture, q: np.ndarray) -> np.ndarray:
    """(D, n) True where no link but the last one penetrates the object."""
    c = posture.object_center_xz_mm
    rr = posture.object_radius_mm + posture.link_radius_mm
    ok = np.ones(q.shape[:2], dtype=bool)
    for i, finger in enumerate(hand.fingers):
        pts = joint_positions(finger, q[:, i, :], z_palm_mm=posture.z_palm_mm)
        for j in range(finger.n_joints - 1):
            _, dist, _ = _segment_closest(pts[:, j, :], pts[:, j + 1, :], c)
            ok[:, i] &= dist > rr - _TOL_MM
    return ok
