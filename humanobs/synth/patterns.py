"""Motion planners of the five grasp patterns (DESIGN.md "Grasp patterns", dissertation Ch. 2-3).

Each planner appends phases to a :class:`~humanobs.synth.timeline.Timeline` that starts with the
open hand of frame 0 (the table is y = 0, the object rests at x = 0) and returns facts about the
motion for ``events.json``. Amplitudes are drawn so that every pattern's signature holds with a
clear margin:

* direct: the object stays on the table until the hand has closed, then rises rigidly with the
  wrist;
* sliding: tips pushed under the object at table height, the object rises 0.45-0.85 diameters
  relative to the still wrist with < 8 deg rotation, sliding over the fingers;
* rolling: the object rolls up over the thumb, rotating 80-115 deg (centre travel = radius x angle);
* regrasping: pinched between the tips and lifted 12-25 mm, then drawn 0.8-1.2 diameters toward the
  palm while the fingers wrap round it;
* dam: tips on the lower sides, tip angles rotate steadily by 32-48 deg, the object creeps 1-2 mm
  and at T_a jumps 10-20 mm within 0.3-0.5 s rotating 20-36 deg (velocity discontinuous at T_a).
"""

from __future__ import annotations

import logging
from typing import Any

import numpy as np

from humanobs.synth.moves import (
    REACH,
    Ctx,
    add_initial_adjustment,
    adjusted_pose,
    contact,
    get,
    index_reach,
    lowest_joint_mm,
    make_state,
    max_wrist_y,
    natural,
    near,
    object_extent,
    start_state,
    thumb_reach,
    with_,
)
from humanobs.synth.timeline import IDX, Timeline, min_jerk

log = logging.getLogger(__name__)

_RIGID = ("wx", "wy", "ix", "iy", "tx", "ty", "cx", "cy")


def _translated(state: np.ndarray, dx: float, dy: float, fields: tuple[str, ...] = _RIGID
                ) -> np.ndarray:
    s = np.array(state, dtype=float)
    for f in fields:
        s[IDX[f]] += dx if f.endswith("x") else dy
    return s


def _object_relative(ctx: Ctx, start: np.ndarray, c_end: np.ndarray, th_end: float,
                     phi_i: tuple[float, float], phi_t: tuple[float, float],
                     end_angles: tuple[float, float], *, floor: bool = True):
    """Phase fn: object moves to (c_end, th_end) while the tips stay in contact with it at
    world directions interpolated between ``phi_i`` / ``phi_t``; wrist still. Where the start
    tips are not exactly on those contacts (a contact held above the table), the difference
    fades out over the phase, so the motion stays continuous."""
    c0 = get(start, "cx", "cy")
    th0 = float(start[IDX["th"]])
    a0 = get(start, "ia", "ta")
    d_i = get(start, "ix", "iy") - contact(ctx, c0, th0, phi_i[0], "index", floor=floor)
    d_t = get(start, "tx", "ty") - contact(ctx, c0, th0, phi_t[0], "thumb", floor=floor)

    def fn(u: np.ndarray) -> np.ndarray:
        p = min_jerk(u)
        out = np.repeat(start[None], len(u), axis=0)
        c = c0[None] + p[:, None] * (np.asarray(c_end) - c0)[None]
        th = th0 + p * (th_end - th0)
        out[:, IDX["cx"]], out[:, IDX["cy"]], out[:, IDX["th"]] = c[:, 0], c[:, 1], th
        for k in range(len(u)):
            pi = contact(ctx, c[k], th[k], phi_i[0] + p[k] * (phi_i[1] - phi_i[0]), "index",
                         floor=floor)
            pt = contact(ctx, c[k], th[k], phi_t[0] + p[k] * (phi_t[1] - phi_t[0]), "thumb",
                         floor=floor)
            out[k, IDX["ix"]], out[k, IDX["iy"]] = pi + (1.0 - p[k]) * d_i
            out[k, IDX["tx"]], out[k, IDX["ty"]] = pt + (1.0 - p[k]) * d_t
        out[:, IDX["ia"]] = a0[0] + p * (end_angles[0] - a0[0])
        out[:, IDX["ta"]] = a0[1] + p * (end_angles[1] - a0[1])
        return out

    return fn


def _end_angles(ctx: Ctx, start: np.ndarray, c_end: np.ndarray, th_end: float, phi_i: float,
                phi_t: float) -> tuple[float, float]:
    end = with_(start, cx=c_end[0], cy=c_end[1], th=th_end)
    pi = contact(ctx, c_end, th_end, phi_i, "index")
    pt = contact(ctx, c_end, th_end, phi_t, "thumb")
    end = natural(ctx, with_(end, ix=pi[0], iy=pi[1], tx=pt[0], ty=pt[1]), start)
    return float(end[IDX["ia"]]), float(end[IDX["ta"]])


def _angles_near(state: np.ndarray, ref: np.ndarray) -> np.ndarray:
    """``state`` with its tip angles shifted by multiples of 360 to within 180 of ``ref``'s."""
    return with_(state, ia=near(float(state[IDX["ia"]]), float(ref[IDX["ia"]])),
                 ta=near(float(state[IDX["ta"]]), float(ref[IDX["ta"]])))


class _Plan:
    """Shared scaffolding: rest pose, optional initial adjustment, frame-0 state, approach."""

    def __init__(self, ctx: Ctx, initial_adjustment: bool) -> None:
        self.ctx = ctx
        sec = ctx.section
        self.rest = np.array([0.0, float(sec.lowest_offset_mm(0.0))])
        self.adj = adjusted_pose(ctx, self.rest, ctx.u(16.0, 28.0)) if initial_adjustment else None
        self.center = self.adj.center if self.adj else self.rest
        self.theta = self.adj.theta if self.adj else 0.0
        self.psi = ctx.u(-4.0, 4.0)
        self.diameter = sec.diameter_mm
        self.info: dict[str, Any] = {}

    def begin(self, pre: np.ndarray) -> Timeline:
        """Timeline from the open hand through the approach (and adjustment) to ``pre``."""
        ctx = self.ctx
        first = pre
        s0 = start_state(ctx, first, self.rest)
        tl = Timeline(start=s0)
        tl.hold("start", ctx.u(0.25, 0.4))
        if self.adj is not None:
            add_initial_adjustment(ctx, tl, self.rest, self.adj)
            self.info["initial_adjustment_deg"] = self.adj.angle_deg
            tl.blend("approach", ctx.u(0.35, 0.45), _angles_near(pre, tl.state))
        else:
            tl.blend("approach", ctx.u(0.8, 1.0), _angles_near(pre, tl.state))
        return tl

    def wrist_above(self, c: np.ndarray, th: float, gap: float) -> np.ndarray:
        """Wrist position with the palm surface ``gap`` above the object's top at pose (c, th)."""
        top = float(c[1]) + self.ctx.section.highest_offset_mm(th)
        return np.array([c[0] + 2.0 * self.ctx.hand.scale, top + gap + self.ctx.palm_drop])

    def state(self, wrist: np.ndarray, pi: np.ndarray, pt: np.ndarray, c: np.ndarray, th: float,
              ref: np.ndarray | None = None) -> np.ndarray:
        """A state with natural tip angles."""
        s = make_state(wx=wrist[0], wy=wrist[1], psi=self.psi, ix=pi[0], iy=pi[1], ia=0.0,
                       tx=pt[0], ty=pt[1], ta=0.0, cx=c[0], cy=c[1], th=th)
        return natural(self.ctx, s, ref)


def plan_direct(ctx: Ctx, initial_adjustment: bool) -> tuple[Timeline, dict[str, Any]]:
    """Pattern-1: close round the object on the table, then lift it rigidly with the wrist."""
    p = _Plan(ctx, initial_adjustment)
    c, th = p.center, p.theta
    wrist = p.wrist_above(c, th, ctx.u(3.0, 8.0))
    jitter = ctx.u(0.0, 8.0)
    phi_i, phi_t = _feasible_side_contacts(ctx, wrist, p.psi, c, th, jitter)
    pi, pt = contact(ctx, c, th, phi_i, "index"), contact(ctx, c, th, phi_t, "thumb")
    # Small objects in a large hand: closed round the object from just above it, the long fingers
    # fold so far that a knuckle would go through the table (and out of the picture). Raise the
    # wrist until every finger joint clears the table, as a real hand does.
    for _ in range(40):
        depth = ctx.tip_h - lowest_joint_mm(ctx, p.state(wrist, pi, pt, c, th))
        if depth <= 0.0:
            break
        wrist = wrist + np.array([0.0, depth + 1.0])
        phi_i, phi_t = _feasible_side_contacts(ctx, wrist, p.psi, c, th, jitter)
        pi, pt = contact(ctx, c, th, phi_i, "index"), contact(ctx, c, th, phi_t, "thumb")
    out = ctx.u(8.0, 12.0)
    pre = p.state(wrist, contact(ctx, c, th, phi_i, "index", out),
                  contact(ctx, c, th, phi_t, "thumb", out), c, th)
    tl = p.begin(pre)
    tl.blend("close", ctx.u(0.45, 0.6), p.state(wrist, pi, pt, c, th, tl.state))
    tl.hold("settle", ctx.u(0.15, 0.25))
    lift = ctx.u(30.0, 48.0)
    tl.blend("rise", ctx.u(0.8, 1.0), _translated(tl.state, ctx.u(-6.0, 6.0), lift))
    tl.hold("end", ctx.u(0.35, 0.5))
    p.info.update(rise_phase="rise", lift_mm=lift, contact_phi_deg=[phi_i, phi_t])
    return tl, p.info


def _feasible_side_contacts(ctx: Ctx, wrist: np.ndarray, psi: float, c: np.ndarray, th: float,
                            jitter: float) -> tuple[float, float]:
    """Lowest side contacts (world directions, index left / thumb right) the fingers reach, each
    moved ``jitter`` [deg] up the object."""
    phi_i = phi_t = None
    for beta in np.arange(-10.0, 75.0, 5.0):
        if phi_i is None and index_reach(ctx, wrist, psi,
                                         contact(ctx, c, th, 180.0 - beta, "index")) < 0.9:
            phi_i = 180.0 - beta - jitter
        if phi_t is None and thumb_reach(ctx, wrist, psi,
                                         contact(ctx, c, th, beta, "thumb")) < 0.9:
            phi_t = beta + jitter
    return (phi_i if phi_i is not None else 110.0), (phi_t if phi_t is not None else 70.0)


def _fit_wrist(ctx: Ctx, p: _Plan, c_end: np.ndarray, th_end: float, gap: float,
               tips: tuple[np.ndarray, np.ndarray], reach: float = REACH,
               ) -> tuple[np.ndarray, float]:
    """Wrist above the object's final pose for fingers reaching ``tips``.

    As high as a natural finger posture wants (reach 0.8), but at least with the palm ``gap``
    above the final object and at most at the fingers' ``reach``; when both cannot hold, the palm
    may overlap the object's top by 0.15 diameters.

    Returns:
        The wrist position and the height [mm] still missing (> 0: the object must end that much
        lower).
    """
    need = p.wrist_above(c_end, th_end, gap)
    wx = float(need[0])
    y_nat = max_wrist_y(ctx, wx, p.psi, tips[0], tips[1], 0.8)
    y_max = max_wrist_y(ctx, wx, p.psi, tips[0], tips[1], reach)
    if need[1] <= y_max:
        return np.array([wx, min(max(y_nat, need[1]), y_max)]), 0.0
    floor = need[1] - gap - 0.15 * p.diameter
    if y_max >= floor:
        return np.array([wx, y_max]), 0.0
    return np.array([wx, floor]), float(floor - y_max)


def plan_sliding(ctx: Ctx, initial_adjustment: bool) -> tuple[Timeline, dict[str, Any]]:
    """Pattern-2: tips pushed into the gap under the object; it slides up over the fingers."""
    p = _Plan(ctx, initial_adjustment)
    c, th, d = p.center, p.theta, p.diameter
    x_min, x_max, _ = object_extent(ctx, c, th)
    hw = ctx.section.inradius_mm
    x_low = float(c[0])
    y_i, y_t = ctx.tip_h, 0.6 * ctx.hand.thumb_radii[1]
    out_i = np.array([x_min - ctx.rc_index - ctx.u(5.0, 8.0), y_i])
    out_t = np.array([x_max + ctx.rc_thumb + ctx.u(5.0, 8.0), y_t])
    in_i = np.array([x_low - ctx.u(0.28, 0.4) * hw, y_i])
    in_t = np.array([x_low + ctx.u(0.28, 0.4) * hw, y_t])
    end_i = in_i + np.array([ctx.u(0.05, 0.12) * hw, ctx.u(0.0, 2.0)])
    end_t = in_t + np.array([-ctx.u(0.05, 0.12) * hw, ctx.u(0.0, 2.0)])
    wedge = ctx.u(2.5, 4.0)
    rot = float(ctx.rng.choice([-1.0, 1.0])) * ctx.u(2.0, 7.0)
    dx = ctx.u(-2.0, 2.0)
    rise = ctx.u(0.6, 0.85) * d
    gap = ctx.u(1.0, 3.0)
    for _ in range(30):
        c_end = c + np.array([dx, wedge + rise])
        wrist, missing = _fit_wrist(ctx, p, c_end, th + rot, gap, (end_i, end_t))
        if missing <= 0.0 or rise <= 0.45 * d:
            break
        rise = max(rise - missing, 0.45 * d)
    pre = p.state(wrist, out_i, out_t, c, th)
    tl = p.begin(pre)
    c_w = c + np.array([0.0, wedge])
    tl.blend("insert", ctx.u(0.45, 0.6), p.state(wrist, in_i, in_t, c_w, th + 0.15 * rot,
                                                 tl.state))
    tl.blend("slide", ctx.u(1.0, 1.3), p.state(wrist, end_i, end_t, c_end, th + rot, tl.state))
    tl.hold("end", ctx.u(0.35, 0.5))
    p.info.update(rise_phase="slide", rise_mm=rise + wedge, rotation_deg=rot)
    return tl, p.info


def plan_rolling(ctx: Ctx, initial_adjustment: bool) -> tuple[Timeline, dict[str, Any]]:
    """Pattern-3: the object rolls up over the thumb toward the palm (CW, 80-115 deg): it moves
    along the thumb's contact tangent by radius x angle (meant for round sections: circles and
    hexagons; squares and triangles only approximately roll)."""
    p = _Plan(ctx, initial_adjustment)
    c, th = p.center, p.theta
    r_eq = ctx.section.circumference_mm / (2 * np.pi)
    roll = -ctx.u(80.0, 115.0)
    xi = ctx.u(48.0, 62.0)  # rolling path = tangent at the thumb contact (phi_t = xi - 90)
    phi_i0 = 180.0 + ctx.u(0.0, 10.0)
    pi = contact(ctx, c, th, phi_i0, "index")
    gap = ctx.u(1.0, 3.0)
    for _ in range(60):
        vdir = np.array([np.cos(np.radians(xi)), np.sin(np.radians(xi))])
        pt = contact(ctx, c, th, xi - 90.0, "thumb")
        length = r_eq * np.radians(-roll)
        c_end = c + length * vdir
        wrist, missing = _fit_wrist(ctx, p, c_end, th + roll, gap, (pi, pt))
        if missing <= 0.0:
            break
        if xi > 28.0:  # too high for the fingers: roll along a flatter path, then less far
            xi = max(xi - 3.0, 28.0)
        elif roll < -80.0:
            roll = min(roll + 5.0, -80.0)
        else:
            break
    pre = p.state(wrist, contact(ctx, c, th, phi_i0, "index", ctx.u(5.0, 8.0)), pt, c, th)
    tl = p.begin(pre)
    tl.blend("engage", ctx.u(0.25, 0.35), p.state(wrist, pi, pt, c, th, tl.state))
    start = tl.state
    c0, th0, a_i0 = c.copy(), th, float(start[IDX["ia"]])
    phi_i1 = phi_i0 + ctx.u(5.0, 12.0)
    end_pi = contact(ctx, c_end, th + roll, phi_i1, "index")
    a_i1 = float(natural(ctx, with_(start, ix=end_pi[0], iy=end_pi[1]), start)[IDX["ia"]])

    def roll_fn(u: np.ndarray) -> np.ndarray:
        q = min_jerk(u)
        out = np.repeat(start[None], len(u), axis=0)
        cc = c0[None] + (q * length)[:, None] * vdir[None]
        tt = th0 + roll * q
        # a polygon's corners never dip into the table
        cc[:, 1] = np.maximum(cc[:, 1], ctx.section.lowest_offset_mm(tt))
        out[:, IDX["cx"]], out[:, IDX["cy"]], out[:, IDX["th"]] = cc[:, 0], cc[:, 1], tt
        for k in range(len(u)):
            out[k, IDX["ix"]:IDX["iy"] + 1] = contact(ctx, cc[k], tt[k],
                                                      phi_i0 + q[k] * (phi_i1 - phi_i0), "index")
        out[:, IDX["ia"]] = a_i0 + q * (a_i1 - a_i0)
        # the thumb gives way along the path as the object rolls over it
        out[:, IDX["tx"]] += 0.4 * (cc[:, 0] - c0[0])
        out[:, IDX["ty"]] += 0.4 * (cc[:, 1] - c0[1])
        return out

    tl.add("roll", ctx.u(1.1, 1.4), roll_fn)
    wrap_i, wrap_t = ctx.u(212.0, 228.0), -ctx.u(60.0, 75.0)
    tl.blend("close", ctx.u(0.4, 0.5), p.state(
        wrist, contact(ctx, c_end, th + roll, wrap_i, "index"),
        contact(ctx, c_end, th + roll, wrap_t, "thumb"), c_end, th + roll, tl.state))
    tl.hold("end", ctx.u(0.3, 0.45))
    p.info.update(rise_phase="roll", rotation_deg=roll, roll_path_deg=xi, travel_mm=length)
    return tl, p.info


def plan_regrasping(ctx: Ctx, initial_adjustment: bool) -> tuple[Timeline, dict[str, Any]]:
    """Pattern-4: pinch between the tips and lift, then draw the object toward the palm."""
    p = _Plan(ctx, initial_adjustment)
    c, th, d = p.center, p.theta, p.diameter
    phi_i, phi_t = 180.0 + ctx.u(-12.0, 6.0), ctx.u(-6.0, 12.0)
    lift = ctx.u(12.0, 25.0)
    lift_dx = ctx.u(-3.0, 3.0)
    draw = ctx.u(0.85, 1.15) * d
    draw_dx = ctx.u(-0.08, 0.08) * d
    rot = ctx.u(-8.0, 8.0)
    gap = ctx.u(1.0, 3.0)
    pi, pt = contact(ctx, c, th, phi_i, "index"), contact(ctx, c, th, phi_t, "thumb")
    for _ in range(30):
        c_end = c + np.array([lift_dx + draw_dx, lift + draw])
        wrist, missing = _fit_wrist(ctx, p, c_end, th + rot, gap,
                                    (pi + [lift_dx, lift], pt + [lift_dx, lift]))
        if missing <= 0.0 or draw <= 0.8 * d:
            break
        draw = max(draw - missing, 0.8 * d)
    wrist_pinch = wrist - np.array([lift_dx, lift])
    pre_out = ctx.u(8.0, 11.0)
    pre = p.state(wrist_pinch, contact(ctx, c, th, phi_i, "index", pre_out),
                  contact(ctx, c, th, phi_t, "thumb", pre_out), c, th)
    tl = p.begin(pre)
    tl.blend("pinch", ctx.u(0.35, 0.45), p.state(wrist_pinch, pi, pt, c, th, tl.state))
    tl.blend("lift", ctx.u(0.55, 0.7), _translated(tl.state, lift_dx, lift))
    s = tl.state
    wrap_i, wrap_t = ctx.u(218.0, 235.0), -ctx.u(38.0, 55.0)
    ends = _end_angles(ctx, s, c_end, th + rot, wrap_i, wrap_t)
    tl.add("draw", ctx.u(0.9, 1.2), _object_relative(
        ctx, s, c_end, th + rot, (phi_i, wrap_i), (phi_t, wrap_t), ends, floor=False))
    tl.hold("end", ctx.u(0.35, 0.5))
    p.info.update(rise_phase="lift", lift_mm=lift, draw_mm=draw, draw_diameters=draw / d)
    return tl, p.info


def plan_dam(ctx: Ctx, initial_adjustment: bool) -> tuple[Timeline, dict[str, Any]]:
    """Detaching Assist Motion (Ch. 3); see :func:`humanobs.synth.dam.plan_dam`."""
    from humanobs.synth.dam import plan_dam as _plan

    return _plan(ctx, _Plan(ctx, initial_adjustment))


PLANNERS = {
    "direct": plan_direct,
    "sliding": plan_sliding,
    "rolling": plan_rolling,
    "regrasping": plan_regrasping,
    "dam": plan_dam,
}
