"""Position retargeting of a recorded human grasp onto the robot hand (the strong master-slave
baseline, after dex-retargeting's position retargeting: Qin et al., "AnyTeleop", RSS 2023).

:mod:`scalegrasp.retarget` copies joint angles; this module instead makes the robot's links go
where the human's go. Per video frame ``t`` it solves

    min_{q, z}  sum_k w_k^2 |p_k(q, z) - k_s P_k(t)|^2               (keypoint positions)
              + w_s^2 |q - q(t-1)|^2 + w_z^2 (z - z(t-1))^2          (smoothness, t > 0)
              + w_c^2 sum_j max(0, r + m - c_j(q, z))^2              (no penetration)

subject to the joint limits ``lo <= q <= hi``, with :func:`scipy.optimize.least_squares` (bounded
trust region, warm-started from the previous frame; the first frame from the joint copy).

* **Frame and scale.** Human points (image plane, y up, [mm]) are taken relative to the object's
  start position on the table: ``X = k_s (x - pB_x(0))``, ``Z = k_s (y - y_table)``, with
  ``k_s = L_robot / L_o`` the ratio of the robot object's circumference to the human object's.
  As the robot object has the trial's normalised size (``d_robot = d_h``), ``k_s = L_r / L_h``: the
  scaled human scene has exactly the robot's object in it, so matching positions in this frame
  makes the robot fingertips go where the human fingertips go *relative to the object*. The robot
  palm cannot move sideways: it stays centred over the object's start position (x = 0).
* **Keypoints.** As :mod:`scalegrasp.retarget` maps fingers (index -> fingers on the left,
  ``side == -1``; thumb -> the opposing fingers, ``side == +1``): index MCP/PIP/DIP/tip -> robot
  base joint / joint 2 / joint 3 / fingertip; thumb MP/IP/tip -> base joint / joint 2 /
  fingertip. Fingertips weigh ``w_tip``, middle joints ``w_link``, the base joint ``w_base`` (it
  ties the palm height ``z`` to the human MCP level; the robot's short fingers trade it for reach).
* **Surface matching.** The markers sit on the human finger's centre line, a half-thickness
  ``r_h`` (``human_finger_radius_mm``) from its surface; the robot's links are thinner (``r =
  D_tip / 2``). Aiming the robot's centre lines at the scaled human's would leave them ``k_s r_h -
  r`` off the object where the human touches it, so every keypoint is moved along the object's
  normal to the clearance ``r + margin + max(0, d - k_s r_h)`` (``d``: its scaled clearance):
  the robot's link surface goes where the human's finger surface is.
* **Penetration.** Points along every link (capsules of radius D_tip / 2) and the palm face must
  keep ``margin_mm`` from the object, at its recorded (scaled) pose, and from the table. This is
  not in dex-retargeting; without it a position servo drives links through the object and pushes
  it away (the joint copy's main failure mode).
* **Start and time.** As the joint copy: real time from the first frame; the hand starts at
  the first frame's optimised palm height, raised (the whole height trajectory with it) only if
  that posture is not clear of the object on the way down
  (:func:`scalegrasp.retarget.clear_start_height_mm`). Cost: about 10 ms of CPU per frame
  (analytic Jacobian, at most ``max_nfev`` evaluations per frame; fingers that coincide in the
  x-z plane, the thesis hand's fingers 2 and 3, are solved once), ~1.2 s for a 130-frame trial.
* **Execution.** The trajectory is replayed by :class:`robot.strategies.master_slave.MasterSlave`
  with :class:`~robot.strategies.master_slave.ContactHold`: contact-aware timing from the robot's
  own joint-torque sensors (press with a bounded torque instead of driving through a contact).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, replace

import numpy as np
import pandas as pd
from scipy.optimize import least_squares

from robot.model import default_hand_z0_mm
from robot.strategies.master_slave import JointTrajectory
from scalegrasp.errors import ScalegraspError
from scalegrasp.retarget import (
    INDEX_ANGLES,
    INDEX_CHAIN,
    THUMB_ANGLES,
    THUMB_CHAIN,
    RetargetOptions,
    kinematics_column,
    clear_start_height_mm,
    retarget_angles,
)
from transfer.column import Circle, Column
from transfer.hand import Finger, Hand

#: Robot joint-point index (0 = base joint, m = fingertip) -> human marker, per finger side.
KEYPOINTS: dict[int, tuple[tuple[int, str], ...]] = {
    -1: ((0, INDEX_CHAIN[0]), (1, INDEX_CHAIN[1]), (2, INDEX_CHAIN[2]), (-1, INDEX_CHAIN[3])),
    +1: ((0, THUMB_CHAIN[0]), (1, THUMB_CHAIN[1]), (-1, THUMB_CHAIN[2])),
}


@dataclass(frozen=True)
class PositionRetargetOptions:
    """Weights and limits of the position retargeting (module docstring).

    Attributes:
        w_tip: Weight of the fingertip position errors [-].
        w_link: Weight of the middle-joint position errors [-].
        w_base: Weight of the base-joint position error (palm height) [-].
        smooth_mm_per_rad: Smoothness weight w_s on joint changes from the previous frame: a
            change of 1 rad costs as much as a position error of this many mm [mm/rad].
        smooth_z: Smoothness weight w_z on the palm-height change [-].
        w_contact: Weight w_c of the penetration penalty [-] (0 = off).
        margin_mm: Clearance the links keep from the object and the table [mm].
        human_finger_radius_mm: Half-thickness of a human finger [mm] (the markers sit on its
            centre line; adult index 7.5-10 mm), for the surface matching; 0 = aim the robot's
            link centre lines at the human's.
        samples_per_link: Points per link checked for penetration (>= 2: both ends).
        joint_range_deg: (lower, upper) joint limits [deg] (the scene's).
        z_range_mm: (lower, upper) bounds of the base-joint height above the table [mm].
        start_clearance_mm: As :class:`scalegrasp.retarget.RetargetOptions`.
        tol: ``ftol``/``xtol``/``gtol`` of each frame's solve.
        max_nfev: Function-evaluation budget of each frame's solve.
    """

    w_tip: float = 1.0
    w_link: float = 0.5
    w_base: float = 0.2
    smooth_mm_per_rad: float = 5.0
    smooth_z: float = 0.2
    w_contact: float = 5.0
    margin_mm: float = 1.0
    human_finger_radius_mm: float = 8.5
    samples_per_link: int = 5
    joint_range_deg: tuple[float, float] = (-60.0, 150.0)
    z_range_mm: tuple[float, float] = (5.0, 400.0)
    start_clearance_mm: float = 3.0
    tol: float = 1e-6
    max_nfev: int = 30

    def __post_init__(self) -> None:
        for name in ("w_tip", "w_link", "w_base", "smooth_mm_per_rad", "smooth_z", "w_contact",
                     "margin_mm", "start_clearance_mm", "human_finger_radius_mm"):
            v = getattr(self, name)
            if v is None or not (math.isfinite(v) and v >= 0):
                raise ScalegraspError(f"`{name}` must be a number >= 0, got {v!r}")
        if self.w_tip <= 0:
            raise ScalegraspError(f"`w_tip` must be > 0, got {self.w_tip!r}")
        if isinstance(self.samples_per_link, bool) or int(self.samples_per_link) < 2:
            raise ScalegraspError(
                f"`samples_per_link` must be >= 2, got {self.samples_per_link!r}")
        if not (math.isfinite(self.tol) and 0 < self.tol < 1):
            raise ScalegraspError(f"`tol` must be in (0, 1), got {self.tol!r}")
        if isinstance(self.max_nfev, bool) or int(self.max_nfev) < 1:
            raise ScalegraspError(f"`max_nfev` must be >= 1, got {self.max_nfev!r}")
        for name in ("joint_range_deg", "z_range_mm"):
            lo, hi = getattr(self, name)
            if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
                raise ScalegraspError(f"`{name}` must be (lower, upper), got {(lo, hi)}")


@dataclass(frozen=True)
class HumanTargets:
    """Scaled human keypoints and object poses in the robot's frame (x across, z up, table = 0).

    Attributes:
        time_s: (T,) sample times [s].
        points_mm: Marker name -> (T, 2) scaled positions [mm].
        object_xz_mm: (T, 2) scaled object centroid [mm].
        object_dtheta_rad: (T,) object rotation since the first frame [rad].
        scale: ``k_s`` [-].
    """

    time_s: np.ndarray
    points_mm: dict[str, np.ndarray]
    object_xz_mm: np.ndarray
    object_dtheta_rad: np.ndarray
    scale: float


@dataclass(frozen=True)
class PositionRetargeted:
    """A position-retargeted trial.

    Attributes:
        trajectory: What :class:`~robot.strategies.master_slave.MasterSlave` replays.
        scale: ``k_s`` = robot object circumference / human object circumference [-].
        z_palm_mm: (T,) optimised base-joint height per frame [mm].
        tip_error_mm: (T, n_fingers) distance of each robot fingertip from its scaled human
            fingertip [mm].
        penetration_mm: (T,) deepest link penetration into the object or table beyond the margin,
            0 when clear [mm].
        start_z_mm: Start height used (raised when the first posture was not clear) [mm].
        solve_s: Wall time of the optimisation [s].
    """

    trajectory: JointTrajectory
    scale: float
    z_palm_mm: np.ndarray
    tip_error_mm: np.ndarray
    penetration_mm: np.ndarray
    start_z_mm: float
    solve_s: float


def human_targets(kin: pd.DataFrame, /, *, scale: float, human_table_y_mm: float) -> HumanTargets:
    """The human keypoints and object pose of ``kin`` in the robot's frame (module docstring).

    Args:
        kin: Kinematics table (``kinematics.csv``): ``time_s``, ``pB_x_mm``, ``pB_y_mm``,
            ``theta_B_deg`` and ``<marker>_x_mm`` / ``<marker>_y_mm`` of the finger chains.
        scale: ``k_s`` (> 0).
        human_table_y_mm: Table height in the recording's frame [mm].

    Raises:
        ScalegraspError: a needed column is missing or empty, or a bad scale.
    """
    if not (math.isfinite(scale) and scale > 0):
        raise ScalegraspError(f"`scale` must be positive, got {scale!r}")
    x0 = float(kinematics_column(kin, "pB_x_mm")[0])
    y0 = float(human_table_y_mm)
    pts = {}
    for name in dict.fromkeys(INDEX_CHAIN + THUMB_CHAIN):
        pts[name] = scale * np.column_stack([kinematics_column(kin, f"{name}_x_mm") - x0,
                                             kinematics_column(kin, f"{name}_y_mm") - y0])
    obj = scale * np.column_stack([kinematics_column(kin, "pB_x_mm") - x0,
                                   kinematics_column(kin, "pB_y_mm") - y0])
    if "theta_B_deg" in kin.columns and np.isfinite(
            pd.to_numeric(kin["theta_B_deg"], errors="coerce")).any():
        th = np.radians(np.unwrap(kinematics_column(kin, "theta_B_deg"), period=360.0))
        dth = th - th[0]
    else:
        dth = np.zeros(len(kin))
    return HumanTargets(kinematics_column(kin, "time_s"), pts, obj, dth, float(scale))


def surface_matched(targets: HumanTargets, column: Column, hand: Hand, /, *,
                    human_finger_radius_mm: float, margin_mm: float) -> HumanTargets:
    """``targets`` with every keypoint moved along the object's normal so that the robot's link
    surface goes where the human finger's surface is (module docstring, *Surface matching*)."""
    k = targets.scale
    r_robot = hand.r_tip_mm + margin_mm
    out = {}
    for name, p in targets.points_mm.items():
        q = np.empty_like(p)
        for t in range(p.shape[0]):
            d, g = _signed_clearance_mm(column, targets.object_xz_mm[t],
                                        float(targets.object_dtheta_rad[t]), p[t : t + 1])
            want = r_robot + max(0.0, float(d[0]) - k * human_finger_radius_mm)
            q[t] = p[t] + (want - float(d[0])) * g[0]
        out[name] = q
    return HumanTargets(targets.time_s, out, targets.object_xz_mm, targets.object_dtheta_rad,
                        targets.scale)


def _faces(column: Column, dtheta_rad: float) -> tuple[np.ndarray, np.ndarray] | None:
    """Outward unit normals (F, 2) and offsets (F,) of the section's faces turned by
    ``dtheta_rad`` (CCW) about its centroid; ``None`` for a circle."""
    sec = column.section
    if isinstance(sec, Circle):
        return None
    v = np.asarray(sec.vertices_mm(), dtype=float)
    c, s = math.cos(dtheta_rad), math.sin(dtheta_rad)
    v = v @ np.array([[c, s], [-s, c]])
    e = np.roll(v, -1, axis=0) - v
    n = np.column_stack([e[:, 1], -e[:, 0]]) / np.hypot(e[:, 0], e[:, 1])[:, None]
    n *= np.where(np.sum(n * v, axis=1) < 0, -1.0, 1.0)[:, None]  # outward (centroid inside)
    return n, np.sum(n * v, axis=1)


def _signed_clearance_mm(column: Column, center_xz: np.ndarray, dtheta_rad: float,
                         p: np.ndarray, /, *,
                         faces: tuple[np.ndarray, np.ndarray] | None = None,
                         ) -> tuple[np.ndarray, np.ndarray]:
    """Signed distance of points (N, 2) from the object (negative inside) [mm] and its gradient
    (N, 2); exact for a circle and inside a polygon, a lower bound outside it (the largest face
    distance, whose gradient is that face's outward normal). ``faces``: :func:`_faces` of the
    same rotation, if already computed."""
    d = p - center_xz
    if isinstance(column.section, Circle):
        r = np.hypot(d[:, 0], d[:, 1])
        g = d / np.maximum(r, 1e-9)[:, None]
        return r - column.section.diameter_mm / 2.0, g
    n, h = faces if faces is not None else _faces(column, dtheta_rad)  # type: ignore[misc]
    face = d @ n.T - h
    k = np.argmax(face, axis=-1)
    return face[np.arange(face.shape[0]), k], n[k]


class _Frame:
    """Residuals and their Jacobian for one frame, all fingers at once; the unknowns are
    ``x = [q of every joint (finger by finger) [rad], z_palm [mm]]``. :meth:`set_frame` fixes
    the frame's targets, then :meth:`fun` / :meth:`jac` evaluate at ``x`` (shared, cached)."""

    def __init__(self, hand: Hand, column: Column | None, opt: PositionRetargetOptions) -> None:
        self.hand, self.column, self.opt = hand, column, opt
        self.fingers: list[Finger] = list(hand.fingers)
        self.slices, k = [], 0
        for f in self.fingers:
            self.slices.append(slice(k, k + f.n_joints))
            k += f.n_joints
        self.n_q = k
        n_x = k + 1
        s = np.linspace(0.0, 1.0, int(opt.samples_per_link))
        self._lengths = [np.asarray(f.link_lengths_mm, dtype=float) for f in self.fingers]
        self._link = [np.repeat(np.arange(f.n_joints), s.size) for f in self.fingers]
        self._frac = [np.tile(s, f.n_joints)[:, None] for f in self.fingers]
        self._dep = [np.arange(f.n_joints)[None, :] < (lk + 1)[:, None] for f, lk in
                     zip(self.fingers, self._link, strict=True)]
        half = hand.palm_width_mm / 2.0
        self.palm_x = np.linspace(-half, half, 5)
        self._jpalm = np.zeros((self.palm_x.size, n_x))
        self._jpalm[:, -1] = 1.0
        self._smooth = np.diag(np.append(np.full(k, opt.smooth_mm_per_rad), opt.smooth_z))
        self._key: bytes | None = None
        self._cache: tuple[np.ndarray, np.ndarray] | None = None
        self.set_frame([[] for _ in self.fingers], None, np.zeros(2), 0.0)

    def set_frame(self, targets: list[list[tuple[int, np.ndarray, float]]],
                  x_prev: np.ndarray | None, obj_xz: np.ndarray, dtheta: float) -> None:
        """Fix the frame: per finger ``(point index, target (2,) [mm], weight)`` triples, the
        previous frame's solution (``None``: no smoothness term) and the object pose."""
        self._tg = []
        for f, tg in zip(self.fingers, targets, strict=True):
            if tg:
                idx = np.array([i % (f.n_joints + 1) for i, _, _ in tg])
                self._tg.append((idx, np.array([t for _, t, _ in tg], dtype=float),
                                 np.array([w for _, _, w in tg], dtype=float),
                                 np.arange(f.n_joints)[None, :] < idx[:, None]))
            else:
                self._tg.append(None)
        self.x_prev = None if x_prev is None else np.array(x_prev, dtype=float)
        self.obj_xz, self.dtheta = np.asarray(obj_xz, dtype=float), float(dtheta)
        self._faces = None if self.column is None else _faces(self.column, self.dtheta)
        self._key = None

    def joints(self, f_i: int, x: np.ndarray) -> np.ndarray:
        """(m + 1, 2) joint and fingertip positions of finger ``f_i`` [mm]."""
        f = self.fingers[f_i]
        phi = np.cumsum(x[self.slices[f_i]])
        seg = self._lengths[f_i][:, None] * np.column_stack([f.side * np.cos(phi), -np.sin(phi)])
        out = np.empty((f.n_joints + 1, 2))
        out[0] = (f.base_x_mm, x[-1])
        out[1:] = out[0] + np.cumsum(seg, axis=0)
        return out

    def points(self, x: np.ndarray) -> list[np.ndarray]:
        return [self.joints(i, x) for i in range(len(self.fingers))]

    def _point_jac(self, f_i: int, joints: np.ndarray, p: np.ndarray,
                   on: np.ndarray) -> np.ndarray:
        """(N, 2, n_x) Jacobian of points ``p`` (N, 2) moving with the joints of finger ``f_i``
        flagged in ``on`` (N, m) and with z (``joints``: its (m + 1, 2) joint positions)."""
        f, sl = self.fingers[f_i], self.slices[f_i]
        jac = np.zeros((p.shape[0], 2, self.n_q + 1))
        r = p[:, None, :] - joints[None, :-1, :]  # (N, m, 2) from every joint
        jac[:, 0, sl] = np.where(on, f.side * r[..., 1], 0.0)
        jac[:, 1, sl] = np.where(on, -f.side * r[..., 0], 0.0)
        jac[:, 1, -1] = 1.0
        return jac

    def evaluate(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Residual vector (R,) and Jacobian (R, n_x) at ``x`` for the frame set."""
        opt = self.opt
        n_x = self.n_q + 1
        res: list[np.ndarray] = []
        jacs: list[np.ndarray] = []
        samples, sample_jac = [], []
        for f_i in range(len(self.fingers)):
            pts = self.joints(f_i, x)
            tg = self._tg[f_i]
            if tg is not None:
                idx, target, w, on = tg
                p = pts[idx]
                res.append((w[:, None] * (p - target)).ravel())
                jacs.append((w[:, None, None] * self._point_jac(f_i, pts, p, on))
                            .reshape(-1, n_x))
            if opt.w_contact > 0:
                lk = self._link[f_i]
                p = pts[lk] + self._frac[f_i] * (pts[lk + 1] - pts[lk])
                samples.append(p)
                sample_jac.append(self._point_jac(f_i, pts, p, self._dep[f_i]))
        if self.x_prev is not None:
            res.append(self._smooth.diagonal() * (x - self.x_prev))
            jacs.append(self._smooth)
        if opt.w_contact > 0:
            wc, r_link = opt.w_contact, self.hand.r_tip_mm + opt.margin_mm
            p = np.concatenate(samples)
            jp = np.concatenate(sample_jac)
            gap = p[:, 1] - r_link  # the table
            on = gap < 0
            res.append(wc * np.where(on, -gap, 0.0))
            jacs.append(np.where(on[:, None], -wc * jp[:, 1, :], 0.0))
            if self.column is not None:
                c, g = _signed_clearance_mm(self.column, self.obj_xz, self.dtheta, p,
                                            faces=self._faces)
                gap = c - r_link
                on = gap < 0
                res.append(wc * np.where(on, -gap, 0.0))
                jacs.append(np.where(on[:, None], -wc * np.einsum("nk,nkx->nx", g, jp), 0.0))
                palm = np.column_stack([self.palm_x, np.full(self.palm_x.size, x[-1])])
                c, g = _signed_clearance_mm(self.column, self.obj_xz, self.dtheta, palm,
                                            faces=self._faces)
                gap = c - opt.margin_mm
                on = gap < 0
                res.append(wc * np.where(on, -gap, 0.0))
                jacs.append(np.where(on[:, None], -wc * g[:, 1:2] * self._jpalm, 0.0))
        return np.concatenate(res), np.concatenate(jacs, axis=0)

    def _eval_cached(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        key = x.tobytes()
        if key != self._key or self._cache is None:
            self._cache = self.evaluate(x)
            self._key = key
        return self._cache

    def fun(self, x: np.ndarray) -> np.ndarray:
        return self._eval_cached(x)[0]

    def jac(self, x: np.ndarray) -> np.ndarray:
        return self._eval_cached(x)[1]

    def penetration_mm(self, x: np.ndarray) -> float:
        """Deepest penetration beyond the margin [mm] (0 when clear) for the frame set."""
        w = self.opt.w_contact
        if w <= 0:
            return 0.0
        saved = (self._tg, self.x_prev)
        self._tg, self.x_prev = [None] * len(self.fingers), None
        try:
            r, _ = self.evaluate(x)
        finally:
            self._tg, self.x_prev = saved
            self._key = None
        return float(r.max(initial=0.0)) / w


def _frame_targets(hand: Hand, tg: HumanTargets, t: int,
                   opt: PositionRetargetOptions) -> list[list[tuple[int, np.ndarray, float]]]:
    out = []
    for f in hand.fingers:
        rows = []
        for idx, marker in KEYPOINTS[f.side]:
            w = opt.w_base if idx == 0 else opt.w_tip if idx == -1 else opt.w_link
            if idx > 0 and idx >= f.n_joints:  # a finger with fewer joints: no middle point
                continue
            if w > 0:
                rows.append((idx, tg.points_mm[marker][t], w))
        out.append(rows)
    return out


def solve_postures(
    hand: Hand,
    targets: HumanTargets,
    /,
    *,
    column: Column | None = None,
    options: PositionRetargetOptions | None = None,
    q_init_rad: np.ndarray | None = None,
    z_init_mm: float | None = None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Solve the per-frame problem of the module docstring for every frame.

    Args:
        hand: The robot hand.
        targets: Scaled human keypoints and object poses (:func:`human_targets`).
        column: The robot object (for the penetration penalty; ``None`` = only the table).
        options: Weights and limits.
        q_init_rad: (n_fingers, n_joints) warm start of the first frame [rad] (default: every
            joint at 0 but the base joints at 90 deg: fingers pointing down).
        z_init_mm: Warm start of the first frame's base-joint height [mm] (default: the base
            keypoints' mean height).

    Returns:
        ``(q_rad (T, n_fingers, n_joints), z_palm_mm (T,), tip_error_mm (T, n_fingers),
        penetration_mm (T,))``; NaN for joints a finger does not have.
    """
    reps: list[int] = []  # fingers that move in the same plane line alike (thesis: 2 and 3)
    rep_of = []
    for f in hand.fingers:
        key = (f.side, f.base_x_mm, f.link_lengths_mm)
        same = [k for k, r in enumerate(reps) if (hand.fingers[r].side, hand.fingers[r].base_x_mm,
                                                   hand.fingers[r].link_lengths_mm) == key]
        if same:
            rep_of.append(same[0])
        else:
            rep_of.append(len(reps))
            reps.append(len(rep_of) - 1)
    small = replace(hand, fingers=tuple(hand.fingers[r] for r in reps))
    q0 = None if q_init_rad is None else np.asarray(q_init_rad, dtype=float)[reps]
    q, z, tip, pen = _solve_distinct(small, targets, column=column, options=options,
                                     q_init_rad=q0, z_init_mm=z_init_mm)
    return q[:, rep_of], z, tip[:, rep_of], pen


def _solve_distinct(hand: Hand, targets: HumanTargets, /, *, column: Column | None,
                    options: PositionRetargetOptions | None, q_init_rad: np.ndarray | None,
                    z_init_mm: float | None) -> tuple[np.ndarray, np.ndarray, np.ndarray,
                                                      np.ndarray]:
    """:func:`solve_postures` for a hand whose fingers all differ."""
    opt = options or PositionRetargetOptions()
    fr = _Frame(hand, column, opt)
    n_t = targets.time_s.size
    n_j = max(f.n_joints for f in hand.fingers)
    lo_q, hi_q = np.radians(opt.joint_range_deg)
    lo = np.append(np.full(fr.n_q, lo_q), opt.z_range_mm[0])
    hi = np.append(np.full(fr.n_q, hi_q), opt.z_range_mm[1])
    x = np.empty(fr.n_q + 1)
    for f, sl, i in zip(fr.fingers, fr.slices, range(hand.n_fingers), strict=True):
        if q_init_rad is None:
            q0 = np.zeros(f.n_joints)
            q0[0] = math.pi / 2
        else:
            q0 = np.asarray(q_init_rad, dtype=float)[i, : f.n_joints]
        x[sl] = q0
    if z_init_mm is None:
        z_init_mm = float(np.mean([targets.points_mm[m][0, 1] for m in
                                   (INDEX_CHAIN[0], THUMB_CHAIN[0])]))
    x[-1] = z_init_mm
    x = np.clip(x, lo + 1e-12, hi - 1e-12)
    q_out = np.full((n_t, hand.n_fingers, n_j), np.nan)
    z_out = np.empty(n_t)
    tip_err = np.empty((n_t, hand.n_fingers))
    pen = np.empty(n_t)
    x_prev: np.ndarray | None = None
    for t in range(n_t):
        tg = _frame_targets(hand, targets, t, opt)
        obj, dth = targets.object_xz_mm[t], float(targets.object_dtheta_rad[t])
        fr.set_frame(tg, x_prev, obj, dth)
        sol = least_squares(fr.fun, x, jac=fr.jac, bounds=(lo, hi), method="trf",
                            ftol=opt.tol, xtol=opt.tol, gtol=opt.tol, max_nfev=int(opt.max_nfev))
        x = np.clip(sol.x, lo, hi)
        x_prev = x.copy()
        pts = fr.points(x)
        for i, (f, sl) in enumerate(zip(fr.fingers, fr.slices, strict=True)):
            q_out[t, i, : f.n_joints] = x[sl]
            tip_marker = KEYPOINTS[f.side][-1][1]
            tip_err[t, i] = float(np.hypot(*(pts[i][-1] - targets.points_mm[tip_marker][t])))
        z_out[t] = x[-1]
        pen[t] = fr.penetration_mm(x)
    return q_out, z_out, tip_err, pen


def position_retarget(
    kin: pd.DataFrame,
    hand: Hand,
    column: Column,
    /,
    *,
    human_table_y_mm: float,
    human_circumference_mm: float,
    options: PositionRetargetOptions | None = None,
    z_high_mm: float | None = None,
) -> PositionRetargeted:
    """Turn one trial's human kinematics into a position-retargeted trajectory for ``hand``.

    Args:
        kin: The trial's kinematics table (``kinematics.csv``).
        hand: The robot hand.
        column: The robot object (the trial's object at d_robot = d_h).
        human_table_y_mm: Table height in the recording's frame [mm]
            (:func:`scalegrasp.retarget.human_table_y_mm`).
        human_circumference_mm: The human object's circumference L_o [mm] (``k_s`` =
            ``column.circumference_mm / human_circumference_mm``).
        options: Weights and limits.
        z_high_mm: The driver's start height [mm] (default
            :func:`robot.model.default_hand_z0_mm`).

    Raises:
        ScalegraspError: a needed column is missing or empty, fewer than 2 frames, or a bad
            circumference.
    """
    opt = options or PositionRetargetOptions()
    if len(kin) < 2:
        raise ScalegraspError(f"kinematics table has {len(kin)} frame(s); need at least 2")
    if human_circumference_mm is None or not (math.isfinite(human_circumference_mm)
                                              and human_circumference_mm > 0):
        raise ScalegraspError(
            f"`human_circumference_mm` must be positive, got {human_circumference_mm!r}")
    t0 = time.perf_counter()
    scale = column.circumference_mm / float(human_circumference_mm)
    tg = human_targets(kin, scale=scale, human_table_y_mm=human_table_y_mm)
    if opt.human_finger_radius_mm > 0:
        tg = surface_matched(tg, column, hand, human_finger_radius_mm=opt.human_finger_radius_mm,
                             margin_mm=opt.margin_mm)
    q_copy = None  # warm start of the first frame: the joint copy, when the angles are there
    if all(c in kin.columns for c in INDEX_ANGLES + THUMB_ANGLES):
        q_copy = retarget_angles(kin.iloc[:1], hand,
                                 options=RetargetOptions(joint_range_deg=opt.joint_range_deg))[0]
    q, z, tip_err, pen = solve_postures(hand, tg, column=column, options=opt, q_init_rad=q_copy)
    z_high = default_hand_z0_mm(hand, column) if z_high_mm is None else float(z_high_mm)
    z0 = clear_start_height_mm(hand, column, q[0], float(z[0]), z_high_mm=z_high,
                               clearance_mm=min(opt.start_clearance_mm, opt.margin_mm))
    t = tg.time_s
    traj = JointTrajectory(time_s=t - t[0], joint_rad=q, hand_dz_mm=z - z[0], start_z_mm=z0)
    return PositionRetargeted(traj, float(scale), z, tip_err, pen, float(z0),
                              time.perf_counter() - t0)
