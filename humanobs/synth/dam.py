"""The Detaching Assist Motion planner (dissertation Ch. 3, Fig. 3.2-3.3).

Tips touch the cylinder's lower sides; with the wrist still, the distal links rotate steadily
inward by 32-48 deg (rolling-up phase) while the object creeps 1-2 mm; at T_a (the start of the
wedge phase) the tips slip and the object jumps 10-20 mm within 0.3-0.5 s rotating 20-36 deg: its
vertical velocity is discontinuous at T_a (profile 1 - (1 - u)^3).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from humanobs.synth.geometry import rotate
from humanobs.synth.moves import Ctx, contact, get, with_
from humanobs.synth.patterns import _Plan
from humanobs.synth.timeline import IDX, Timeline, burst, steady


def plan_dam(ctx: Ctx, p: _Plan) -> tuple[Timeline, dict[str, Any]]:
    """Detaching Assist Motion: steady tip rotation, creep, sudden rise at T_a.

    Args:
        ctx: Hand, object and random stream.
        p: The shared scaffolding (rest pose, hand orientation).

    Returns:
        The timeline and the facts for events.json (``t_a_phase`` names the phase starting at T_a).
    """
    c, th = p.center, p.theta
    r = ctx.section.circumradius_mm
    phi_i0, phi_t0 = 180.0 + ctx.u(18.0, 26.0), -ctx.u(18.0, 26.0)
    rot_tip = ctx.u(32.0, 48.0)
    rot_tip_t = rot_tip * ctx.u(0.85, 1.15)
    creep, creep_rot = ctx.u(1.0, 2.0), ctx.u(0.5, 1.5)
    jump, sign = ctx.u(10.0, 20.0), float(ctx.rng.choice([-1.0, 1.0]))
    jump_rot = sign * ctx.u(20.0, 36.0)
    creep_rot *= sign
    slide_in = ctx.u(1.0, 3.0)
    d_roll, d_jump = ctx.u(1.1, 1.7), ctx.u(0.3, 0.5)
    pi0, pt0 = contact(ctx, c, th, phi_i0, "index"), contact(ctx, c, th, phi_t0, "thumb")
    palm_min = float(c[1]) + r + creep + jump + 2.0 + ctx.palm_drop
    wrist, a_i0, a_t0 = _dam_posture(ctx, p.psi, pi0, pt0, rot_tip, rot_tip_t, palm_min)
    pre = with_(p.state(wrist, contact(ctx, c, th, phi_i0, "index", 5.0),
                        contact(ctx, c, th, phi_t0, "thumb", 5.0), c, th), ia=a_i0, ta=a_t0)
    tl = p.begin(pre)
    tl.blend("contact", ctx.u(0.35, 0.45), with_(tl.state, ix=pi0[0], iy=pi0[1], tx=pt0[0],
                                                  ty=pt0[1]))
    start = tl.state
    a_i0, a_t0 = float(start[IDX["ia"]]), float(start[IDX["ta"]])
    frac = d_roll / (d_roll + d_jump)
    dphi = ctx.u(8.0, 14.0)

    def rollup(u: np.ndarray) -> np.ndarray:
        out = np.repeat(start[None], len(u), axis=0)
        g = steady(u * frac)
        cy = c[1] + creep * u
        tt = th + creep_rot * u
        out[:, IDX["cy"]], out[:, IDX["th"]] = cy, tt
        out[:, IDX["ia"]] = a_i0 + rot_tip * g
        out[:, IDX["ta"]] = a_t0 - rot_tip_t * g
        for k in range(len(u)):
            ck = np.array([c[0], cy[k]])
            out[k, IDX["ix"]:IDX["iy"] + 1] = contact(ctx, ck, tt[k], phi_i0 + dphi * u[k],
                                                      "index")
            out[k, IDX["tx"]:IDX["ty"] + 1] = contact(ctx, ck, tt[k], phi_t0 - dphi * u[k],
                                                      "thumb")
        return out

    tl.add("rollup", d_roll, rollup)
    s = tl.state
    tips = get(s, "ix", "iy", "tx", "ty")
    c_a, th_a = get(s, "cx", "cy"), float(s[IDX["th"]])
    dx = ctx.u(-2.0, 2.0)

    def wedge(u: np.ndarray) -> np.ndarray:
        out = np.repeat(s[None], len(u), axis=0)
        g = burst(u)
        h = steady(frac + u * (1.0 - frac))
        out[:, IDX["cx"]] = c_a[0] + dx * g
        out[:, IDX["cy"]] = c_a[1] + jump * g
        out[:, IDX["th"]] = th_a + jump_rot * g
        out[:, IDX["ia"]] = a_i0 + rot_tip * h
        out[:, IDX["ta"]] = a_t0 - rot_tip_t * h
        out[:, IDX["ix"]] = tips[0] + slide_in * g
        out[:, IDX["tx"]] = tips[2] - slide_in * g
        return out

    tl.add("wedge", d_jump, wedge)
    tl.hold("end", ctx.u(0.4, 0.6))
    p.info.update(rise_phase="wedge", t_a_phase="wedge", tip_rotation_deg=[rot_tip, rot_tip_t],
                  creep_mm=creep, jump_mm=jump, jump_rotation_deg=jump_rot)
    return tl, p.info


_INDEX_RANGE = (np.array([-25.0, 0.0, -30.0]), np.array([75.0, 100.0, 85.0]))
_THUMB_RANGE = (np.array([-45.0, -10.0, -30.0]), np.array([75.0, 95.0, 30.0]))  # t1, t2, cmc


def _range_penalty(q: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    return (np.maximum(lo - q, 0.0) ** 2 + np.maximum(q - hi, 0.0) ** 2).sum(axis=-1)


def _dam_posture(ctx: Ctx, psi: float, tip_i: np.ndarray, tip_t: np.ndarray, rot_i: float,
                 rot_t: float, wrist_y_min: float) -> tuple[np.ndarray, float, float]:
    """Fixed wrist and starting distal angles for the DAM: the tips rotate inward by ``rot_i`` /
    ``rot_t`` starting as upright as comfortable joint ranges allow, the wrist never moving.

    A grid search: wrists x index start angles and wrists x thumb start angles, each scored at
    the start, middle and end of the rotation.
    """
    hand = ctx.hand
    x0 = 0.5 * float(tip_i[0] + tip_t[0])
    gx, gy = np.meshgrid(x0 + np.arange(-6.0, 24.1, 3.0),
                         np.arange(wrist_y_min, wrist_y_min + 60.0, 2.0))
    walls = np.stack([gx.ravel(), gy.ravel()], axis=-1)  # (W, 2)
    steps = np.array([0.0, 0.5, 1.0])

    def score(finger: str, starts: np.ndarray, rot: float) -> np.ndarray:
        nw, na, ns = len(walls), len(starts), len(steps)
        w = np.repeat(walls, na * ns, axis=0)
        sgn = 1.0 if finger == "index" else -1.0
        a = np.tile(np.repeat(starts, ns) + sgn * rot * np.tile(steps, na), nw)
        ps = np.full(len(w), psi)
        if finger == "index":
            tip = np.broadcast_to(tip_i, w.shape)
            q = hand.index_ik(w + rotate(hand.index_mc, ps), ps, tip, a)
            pos = hand.forward(w, ps, q, np.zeros(len(w)), np.zeros((len(w), 2)))["index_tip"]
            pen = _range_penalty(q, *_INDEX_RANGE)
        else:
            tip = np.broadcast_to(tip_t, w.shape)
            cmc, q = hand.thumb_ik(w, ps, tip, a, follow=False)
            pos = hand.forward(w, ps, np.zeros((len(w), 3)), cmc, q)["thumb_tip"]
            pen = _range_penalty(np.column_stack([q, cmc]), *_THUMB_RANGE)
        pen = pen + 100.0 * np.hypot(*(pos - tip).T) ** 2
        upright = 0.01 * (np.repeat(starts, ns) + 90.0) ** 2 / ns
        return (pen + np.tile(upright, nw)).reshape(nw, na, ns).sum(axis=-1)

    starts_i = np.arange(-100.0, -39.0, 4.0)
    starts_t = np.arange(-80.0, -141.0, -4.0)
    si = score("index", starts_i, rot_i)  # (W, A)
    st = score("thumb", starts_t, rot_t)
    total = si.min(axis=1) + st.min(axis=1)
    k = int(np.argmin(total))
    return walls[k], float(starts_i[np.argmin(si[k])]), float(starts_t[np.argmin(st[k])])


