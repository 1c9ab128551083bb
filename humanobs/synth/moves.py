"""Building blocks shared by the grasp-pattern planners: states, natural postures, contacts,
the open start pose and the initial adjustment motion (dissertation Sec. 2.2.3)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from humanobs.synth.geometry import ColumnSection, HandModel, rotate, wrap_deg
from humanobs.synth.timeline import IDX, N_STATE, Timeline, min_jerk

# Reach limit of a finger target as a fraction of the finger's full length.
REACH = 0.94


@dataclass
class Ctx:
    """What every planner needs: the hand, the object's section and the trial's random stream."""

    hand: HandModel
    section: ColumnSection
    rng: np.random.Generator

    @property
    def tip_h(self) -> float:
        """Height of a tip marker when the fingertip touches the table [mm]."""
        return 0.6 * self.hand.index_radii[2]

    @property
    def rc_index(self) -> float:
        """Radial clearance object boundary -> index tip marker in contact [mm]."""
        return 0.55 * self.hand.index_radii[2]

    @property
    def rc_thumb(self) -> float:
        """Radial clearance object boundary -> thumb tip marker in contact [mm]."""
        return 0.55 * self.hand.thumb_radii[1]

    @property
    def palm_drop(self) -> float:
        """Height of the wrist above the palm surface (hand upright) [mm]."""
        return -0.5 * float(self.hand.index_mc[1] + self.hand.thumb_mc[1]) + self.hand.palm_radius

    def u(self, lo: float, hi: float) -> float:
        """A uniform draw in [lo, hi]."""
        return float(self.rng.uniform(lo, hi))


def make_state(**fields: float) -> np.ndarray:
    """A state vector from named fields (all of :data:`STATE_FIELDS` required)."""
    s = np.full(N_STATE, np.nan)
    for k, v in fields.items():
        s[IDX[k]] = v
    if np.isnan(s).any():
        raise ValueError(f"make_state: missing fields in {sorted(fields)}")
    return s


def with_(state: np.ndarray, **fields: float) -> np.ndarray:
    """A copy of ``state`` with some fields replaced."""
    s = np.array(state, dtype=float)
    for k, v in fields.items():
        s[IDX[k]] = v
    return s


def get(state: np.ndarray, *names: str) -> np.ndarray:
    """Fields of a state as an array."""
    return np.array([state[IDX[n]] for n in names])


def near(angle_deg: float, ref_deg: float) -> float:
    """``angle_deg`` shifted by a multiple of 360 to lie within 180 of ``ref_deg``."""
    return ref_deg + float(wrap_deg(angle_deg - ref_deg))


def mcp_of(ctx: Ctx, wrist: np.ndarray, psi: float) -> np.ndarray:
    """Index MCP position for a wrist pose [mm]."""
    return np.asarray(wrist, dtype=float) + rotate(ctx.hand.index_mc, psi)


def mp_of(ctx: Ctx, wrist: np.ndarray, psi: float) -> np.ndarray:
    """Thumb MP position for a wrist pose with the CMC at 0 [mm]."""
    return np.asarray(wrist, dtype=float) + rotate(ctx.hand.thumb_mc, psi)


def natural(ctx: Ctx, state: np.ndarray, ref: np.ndarray | None = None) -> np.ndarray:
    """``state`` with the tip angles of the natural posture for its tip positions (kept within
    180 deg of ``ref``'s tip angles when given)."""
    w, psi = get(state, "wx", "wy"), float(state[IDX["psi"]])
    ia = ctx.hand.natural_index_angle(mcp_of(ctx, w, psi), psi, get(state, "ix", "iy"))
    ta = ctx.hand.natural_thumb_angle(w, psi, get(state, "tx", "ty"))
    if ref is not None:
        ia = near(ia, float(ref[IDX["ia"]]))
        ta = near(ta, float(ref[IDX["ta"]]))
    return with_(state, ia=ia, ta=ta)


def lowest_joint_mm(ctx: Ctx, state: np.ndarray) -> float:
    """Height of the lowest finger joint marker (index mcp..dip, thumb mp, ip; not the tips) of
    the posture ``state`` [mm]."""
    w = get(state, "wx", "wy")[None]
    psi = np.array([state[IDX["psi"]]])
    mcp = w + rotate(ctx.hand.index_mc, psi)
    ti = ctx.hand.index_ik(mcp, psi, get(state, "ix", "iy")[None], np.array([state[IDX["ia"]]]))
    cmc, tt = ctx.hand.thumb_ik(w, psi, get(state, "tx", "ty")[None],
                                np.array([state[IDX["ta"]]]))
    m = ctx.hand.forward(w, psi, ti, cmc, tt)
    return float(min(m[k][0, 1] for k in ("index_mcp", "index_pip", "index_dip", "thumb_mp",
                                          "thumb_ip")))


def index_reach(ctx: Ctx, wrist: np.ndarray, psi: float, tip: np.ndarray) -> float:
    """Distance mcp -> tip as a fraction of the index length [-]."""
    return float(np.hypot(*(tip - mcp_of(ctx, wrist, psi))) / sum(ctx.hand.index_links))


def thumb_reach(ctx: Ctx, wrist: np.ndarray, psi: float, tip: np.ndarray) -> float:
    """Distance mp -> tip as a fraction of the thumb length (CMC at 0) [-]."""
    return float(np.hypot(*(tip - mp_of(ctx, wrist, psi))) / sum(ctx.hand.thumb_links))


def max_wrist_y(ctx: Ctx, wrist_x: float, psi: float, index_tip: np.ndarray,
                thumb_tip: np.ndarray, reach: float = REACH) -> float:
    """Highest wrist height from which both tips are within ``reach`` of full length [mm]."""
    out = np.inf
    for off, tip, length in (
        (rotate(ctx.hand.index_mc, psi), index_tip, sum(ctx.hand.index_links)),
        (rotate(ctx.hand.thumb_mc, psi), thumb_tip, sum(ctx.hand.thumb_links)),
    ):
        dx = wrist_x + off[0] - tip[0]
        lim = reach * length
        dy = np.sqrt(max(lim**2 - dx**2, 0.0))
        out = min(out, tip[1] + dy - off[1])
    return float(out)


def reach_toward(base: np.ndarray, target: np.ndarray, length_mm: float) -> np.ndarray:
    """``target``, or the point at ``length_mm`` from ``base`` toward it if farther [mm]."""
    v = np.asarray(target, dtype=float) - base
    d = float(np.hypot(*v))
    return np.asarray(target, dtype=float) if d <= length_mm else base + v * (length_mm / d)


def contact(ctx: Ctx, center: np.ndarray, theta: float, phi: float, finger: str,
            extra_mm: float = 0.0, floor: bool = True) -> np.ndarray:
    """Tip marker position touching the object along world direction ``phi`` [mm]; with ``floor``
    it is kept at least :attr:`Ctx.tip_h` above the table."""
    rc = ctx.rc_index if finger == "index" else ctx.rc_thumb
    p = ctx.section.tip_point(np.asarray(center, dtype=float), theta, phi, rc + extra_mm)
    if floor:
        p[1] = max(p[1], ctx.tip_h)
    return p


def object_extent(ctx: Ctx, center: np.ndarray, theta: float) -> tuple[float, float, float]:
    """(x_min, x_max, y_max) of the object outline at a pose [mm]."""
    v = ctx.section.vertices(theta) + np.asarray(center, dtype=float)
    return float(v[:, 0].min()), float(v[:, 0].max()), float(v[:, 1].max())


def open_state(ctx: Ctx, wrist: np.ndarray, psi: float, openness: float, center: np.ndarray,
               theta: float) -> np.ndarray:
    """The open hand of frame 0 (fingers extended and spread by ``openness`` in [0, 1])."""
    o = float(np.clip(openness, 0.0, 1.0))
    ti = np.array([[-6.0 - 16.0 * o, 10.0 - 6.0 * o, 5.0 - 4.0 * o]])
    tt = np.array([[-14.0 - 18.0 * o, 8.0 - 6.0 * o]])
    w = np.asarray(wrist, dtype=float)[None]
    m = ctx.hand.forward(w, np.array([psi]), ti, np.zeros(1), tt)
    ia = ctx.hand.index_mc_angle + psi + ti.sum()
    ta = ctx.hand.thumb_mc_angle + psi - tt.sum()
    return make_state(wx=w[0, 0], wy=w[0, 1], psi=psi, ix=m["index_tip"][0, 0],
                      iy=m["index_tip"][0, 1], ia=ia, tx=m["thumb_tip"][0, 0],
                      ty=m["thumb_tip"][0, 1], ta=ta, cx=center[0], cy=center[1], th=theta)


def start_state(ctx: Ctx, first_target: np.ndarray, rest_center: np.ndarray) -> np.ndarray:
    """Frame-0 state: the open hand above the approach target, tips clear of the object."""
    x_min, x_max, top = object_extent(ctx, rest_center, 0.0)
    half = 0.5 * (x_max - x_min)
    openness = np.clip((half - 12.0) / 45.0, 0.0, 1.0) + ctx.u(-0.1, 0.1)
    psi = float(first_target[IDX["psi"]]) + ctx.u(-3.0, 3.0)
    w = get(first_target, "wx", "wy") + np.array([ctx.u(-12.0, 12.0), ctx.u(22.0, 36.0)])
    margin = max(ctx.hand.index_radii[2], ctx.hand.thumb_radii[1]) + 4.0
    for _ in range(200):
        s = open_state(ctx, w, psi, openness, rest_center, 0.0)
        clear = True
        for name in ("i", "t"):
            tip = get(s, f"{name}x", f"{name}y")
            inside_x = x_min - margin < tip[0] < x_max + margin
            if (inside_x and tip[1] < top + margin) or tip[1] < margin + 4.0:
                clear = False
        if clear:
            return s
        w = w + np.array([0.0, 2.0])
    return s


@dataclass(frozen=True)
class AdjustResult:
    """Object pose after the initial adjustment motion."""

    center: np.ndarray
    theta: float
    angle_deg: float
    pivot: np.ndarray


def adjusted_pose(ctx: Ctx, rest_center: np.ndarray, angle_deg: float) -> AdjustResult:
    """Object pose after rotating CW by ``angle_deg`` about its bottom-right vertex."""
    v = ctx.section.vertices(0.0) + rest_center
    low = v[np.isclose(v[:, 1], v[:, 1].min(), atol=1e-6)]
    pivot = low[np.argmax(low[:, 0])]
    center = pivot + rotate(rest_center - pivot, -angle_deg)
    return AdjustResult(center=center, theta=-angle_deg, angle_deg=angle_deg, pivot=pivot)


def add_initial_adjustment(ctx: Ctx, tl: Timeline, rest_center: np.ndarray,
                           adj: AdjustResult) -> None:
    """Append the initial adjustment motion: the index pushes the object near its top so that it
    rotates about the bottom-right edge (which stays on the table), then slides into the gap."""
    sec = ctx.section
    v = sec.vertices(0.0)  # object frame, flat bottom
    bottom = v[np.isclose(v[:, 1], v[:, 1].min(), atol=1e-6)]
    v_bl = bottom[np.argmin(bottom[:, 0])]
    # push point on the upper part of the left face, with that face's outward normal
    phi = {"triangle": ctx.u(112.0, 122.0), "rectangle": ctx.u(150.0, 158.0)}.get(
        sec.shape, ctx.u(140.0, 150.0))
    q = float(sec.radial_mm(phi, 0.0)) * np.array([np.cos(np.radians(phi)),
                                                    np.sin(np.radians(phi))])
    sector = 360.0 / sec.n_sides
    nu = -90.0 + sector * np.round((phi + 90.0) / sector)
    n_left = np.array([np.cos(np.radians(nu)), np.sin(np.radians(nu))])
    s0 = tl.state
    push0 = rest_center + q + ctx.rc_index * n_left
    reach_pt = push0 + 5.0 * n_left
    psi = float(s0[IDX["psi"]])
    _, x_max, top = object_extent(ctx, rest_center, 0.0)
    wx = float(rest_center[0]) - 0.1 * sec.circumradius_mm
    thumb_want = np.array([x_max + ctx.rc_thumb + 10.0, rest_center[1]])
    wy = max(top + 3.0 + ctx.palm_drop,
             max_wrist_y(ctx, wx, psi, reach_pt, thumb_want, reach=0.85))
    wrist = np.array([wx, wy])
    thumb = reach_toward(mp_of(ctx, wrist, psi), thumb_want, 0.85 * sum(ctx.hand.thumb_links))
    pre = natural(ctx, with_(s0, wx=wrist[0], wy=wrist[1], ix=reach_pt[0], iy=reach_pt[1],
                             tx=thumb[0], ty=thumb[1]), s0)
    tl.blend("ia_reach", ctx.u(0.45, 0.6), pre)
    at_contact = natural(ctx, with_(pre, ix=push0[0], iy=push0[1]), pre)
    tl.blend("ia_contact", ctx.u(0.2, 0.3), at_contact)

    c_rest, th0, pivot, alpha = np.asarray(rest_center, float), 0.0, adj.pivot, adj.angle_deg
    start = tl.state
    w0, t0 = get(start, "wx", "wy"), get(start, "tx", "ty")

    def push(u: np.ndarray) -> np.ndarray:
        p = min_jerk(u)
        th = th0 - alpha * p
        c = pivot + rotate(c_rest - pivot, th - th0)
        tip = c + rotate(q + ctx.rc_index * n_left, th)
        w = w0 + 0.5 * (tip - push0)
        out = np.repeat(start[None], len(u), axis=0)
        out[:, IDX["cx"]], out[:, IDX["cy"]], out[:, IDX["th"]] = c[:, 0], c[:, 1], th
        out[:, IDX["ix"]], out[:, IDX["iy"]] = tip[:, 0], tip[:, 1]
        out[:, IDX["ia"]] = start[IDX["ia"]] - 0.3 * alpha * p
        out[:, IDX["wx"]], out[:, IDX["wy"]] = w[:, 0], w[:, 1]
        out[:, IDX["tx"]] = t0[0] + (w[:, 0] - w0[0])
        out[:, IDX["ty"]] = t0[1] + (w[:, 1] - w0[1])
        return out

    tl.add("ia_push", ctx.u(0.55, 0.75), push)
    # slide the index tip into the gap under the raised bottom-left edge
    bl = adj.center + rotate(v_bl, adj.theta)
    gap = np.array([bl[0] + 0.3 * (pivot[0] - bl[0]), ctx.tip_h])
    s1 = tl.state
    w1, t1 = get(s1, "wx", "wy"), get(s1, "tx", "ty")
    # lower the hand toward the gap (thumb carried along) until the index reaches it
    length = sum(ctx.hand.index_links)
    mcp_goal = gap + 0.8 * length * np.array([np.cos(np.radians(110.0)),
                                              np.sin(np.radians(110.0))])
    w_goal = mcp_goal - rotate(ctx.hand.index_mc, psi)
    lo, hi = 0.0, 1.0
    if index_reach(ctx, w1, psi, gap) > 0.9:
        for _ in range(30):
            mid = 0.5 * (lo + hi)
            if index_reach(ctx, w1 + mid * (w_goal - w1), psi, gap) > 0.9:
                lo = mid
            else:
                hi = mid
    else:
        hi = 0.0
    w2 = w1 + hi * (w_goal - w1)
    t2 = t1 + (w2 - w1)
    tl.blend("ia_insert", ctx.u(0.35, 0.45), natural(
        ctx, with_(s1, ix=gap[0], iy=gap[1], wx=w2[0], wy=w2[1], tx=t2[0], ty=t2[1]), s1))
