"""Trial events and features from kinematics: lift-off, T_a (DAM onset), initial adjustment.

Everything here works on one trial's kinematics table (the output of
:func:`humanobs.kinematics.compute_kinematics`, or a truth ``kinematics.csv``: it needs
``time_s``, ``pB_x_mm``, ``pB_y_mm``, ``theta_B_deg``, the tip-angle columns and
``<marker>_x_mm``/``_y_mm`` of the chains' root (wrist) and tip markers). Distances are normalised
by the object's equivalent diameter ``D = L_o / pi`` (:mod:`humanobs.objects`), "object diameters"
in DESIGN.md.

The table is not marked: its height is the object's initial centre height minus its centroid height
at rest (the object rests on a face in the first :data:`REST_WINDOW_S`). The *clearance* of the
object is the height of its lowest point above the table, from pB_y and the rotation
theta_B - theta_B0 of the known section; *lift-off* is the last time the clearance is below
:data:`LIFT_CLEARANCE_D` before it reaches its maximum, the *rise* runs from lift-off until the
clearance reaches 90 % of its maximum.

T_a (DAM, dissertation Sec. 3.2: the moment the object "suddenly starts to move up") is the
breakpoint of a continuous creep/rise model fitted to pB_y (:func:`fit_onset`), sub-frame. The few
samples at the corner are left out of the fit, so the zero-phase low-pass of
:mod:`humanobs.kinematics` (which rounds only the corner) does not shift it.

The initial adjustment (Sec. 2.2.3) is a rotation of the object about a bottom edge before the
fingers go under it: the pole of the object's motion from rest must lie on the table at an edge.

Frames where an object marker was not seen are bridged for the features (the centre from the rim
marker when only the rim is seen); rotation features over mostly-unseen windows are None. All
features are listed in :func:`trial_features`; :mod:`humanobs.patterns` classifies them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pandas as pd

from humanobs.exceptions import HumanobsError
from humanobs.markerset import DEFAULT_MARKER_SET, MarkerSet
from humanobs.onset import TA_MIN_POST_FRAMES, TA_MIN_SEGMENT_FRAMES, fit_onset  # noqa: F401 (re-export)
from humanobs.patterns import classify
from humanobs.signals import (
    _clearance,
    _first,
    _lift,
    _Signals,
    _signals,
)

# --- general
MAX_UNKNOWN_FRACTION = 0.2
"""A window-based feature is None when more than this fraction of its frames had no marker."""
MOVE_ONSET_D = 0.03
"""Object displacement from rest that marks the start of its motion [object diameters]."""
MOVE_ONSET_DEG = 3.0
"""Object rotation from rest that marks the start of its motion [deg]."""
# --- lift-off and rise
LIFT_WINDOW_S = 0.2
"""Lift-off window (object moving with the tips?): at most this long after lift-off [s]."""
SPEED_WINDOW_S = 0.2
"""Object speeds before/after the onset are measured over this long [s]."""
WRIST_STILL_D = 0.1
"""The wrist is still while within this of its position at the onset [object diameters] ..."""
WRIST_STILL_MIN_MM = 1.0
"""... but at least this [mm] (tracking noise)."""
# --- onset of the sudden rise (T_a)
TA_FIT_BEFORE_S = 1.0
"""T_a: the creep/rise fit window starts this long before the half-rise time [s] ..."""
TA_FIT_TOP_FRACTION = 0.98
"""... and ends when the clearance reaches this fraction of its maximum."""
TA_GAP_FRAMES = 3
"""T_a: samples this close to the breakpoint are left out of the fit (filter-rounded corner)."""
# --- initial adjustment
IA_MIN_ROTATION_DEG = 8.0
"""Initial adjustment: least rotation of the object before lift-off [deg]."""
IA_LEAD_S = 0.25
"""Initial adjustment: it must be done this long before lift-off (it precedes the insertion of
the fingers; an object rolled up turns right up to its lift-off) [s]."""
IA_PIVOT_HEIGHT_D = 0.15
"""Initial adjustment: the rotation pole must be within this of the table [object diameters]."""
IA_PIVOT_EDGE_D = 0.2
"""Initial adjustment: ... and within this of a bottom edge at rest [object diameters]."""


@dataclass(frozen=True)
class EventsResult:
    """Events and pattern of one trial.

    Attributes:
        pattern: One of :data:`humanobs.patterns.PATTERNS`, or None when there are no events to
            analyse (a hand-only marker set; ``reason`` says why).
        T_a_s: DAM onset of the sudden rise [s] for ``dam`` trials, else None.
        initial_adjustment: The object was rotated about an edge before lift-off (None with
            ``pattern``).
        features: Everything the decisions used (floats [units in the names], bools or None).
        reason: Why ``pattern`` is None, else None.
    """

    pattern: str | None
    T_a_s: float | None
    initial_adjustment: bool | None
    features: dict[str, float | bool | None] = field(default_factory=dict)
    reason: str | None = None

    def to_json(self) -> dict[str, Any]:
        """``{"pattern", "T_a_s", "initial_adjustment", "features"}`` (plus ``"reason"`` when
        there is one), NaN/inf replaced by None."""
        out: dict[str, Any] = {
            "pattern": self.pattern,
            "T_a_s": _clean(self.T_a_s),
            "initial_adjustment": (None if self.initial_adjustment is None
                                   else bool(self.initial_adjustment)),
            "features": {k: _clean(v) for k, v in self.features.items()},
        }
        if self.reason is not None:
            out["reason"] = self.reason
        return out


def _clean(v: Any) -> Any:
    if v is None or isinstance(v, bool | str):
        return v
    if isinstance(v, np.bool_):
        return bool(v)
    f = float(v)
    return f if math.isfinite(f) else None


def _linear_r2(t: np.ndarray, y: np.ndarray) -> float:
    if len(t) < 3 or np.ptp(y) == 0:
        return float("nan")
    res = y - np.polyval(np.polyfit(t, y, 1), t)
    return float(1.0 - np.sum(res**2) / np.sum((y - y.mean()) ** 2))


def _mostly_known(known: np.ndarray) -> bool:
    """True unless more than :data:`MAX_UNKNOWN_FRACTION` of a window was bridged over a gap."""
    return bool(known.size) and float(np.mean(~known)) <= MAX_UNKNOWN_FRACTION


def _onset(s: _Signals, c: np.ndarray, i_lift: int, i_top: int) -> float:
    half = _first(c >= 0.5 * c[i_top], i_lift) or i_top
    start = max(0, half - int(round(TA_FIT_BEFORE_S / s.dt)))
    end = _first(c >= TA_FIT_TOP_FRACTION * float(np.max(c)), i_lift) or i_top
    stop = min(len(c), max(end, i_top, half + TA_GAP_FRAMES + TA_MIN_POST_FRAMES) + 1)
    if stop - start < TA_MIN_SEGMENT_FRAMES + TA_MIN_POST_FRAMES + 2 * TA_GAP_FRAMES + 1:
        return float(s.t[i_lift])
    ok = s.pb_known[start:stop]
    if ok.sum() < TA_MIN_SEGMENT_FRAMES + TA_MIN_POST_FRAMES + 2:
        ok = np.ones_like(ok)
    t, y = s.t[start:stop][ok], s.pb[start:stop, 1][ok]
    try:
        return fit_onset(t, y, gap_frames=TA_GAP_FRAMES)[0]
    except HumanobsError:  # too few seen samples around the rise: fall back to lift-off
        return float(s.t[i_lift])


def _still_span(s: _Signals, i_ref: int, i_end: int) -> tuple[int, int]:
    """Frames around ``i_ref`` (up to ``i_end``) during which the wrist stays near its position."""
    tol = max(WRIST_STILL_D * s.d, WRIST_STILL_MIN_MM)
    far = ~(np.linalg.norm(s.wrist - s.wrist[i_ref], axis=1) <= tol)  # unknown wrist: not still
    before = np.flatnonzero(far[:i_ref])
    after = np.flatnonzero(far[i_ref : i_end + 1])
    i0 = int(before[-1]) + 1 if before.size else 0
    i1 = i_ref + int(after[0]) - 1 if after.size else i_end
    return i0, max(i1, i_ref)


def _tip_features(s: _Signals, ms: MarkerSet, i_on: int, i_top: int) -> dict[str, float | None]:
    """Tip-angle rotation while the wrist is still around the onset."""
    i0, i1 = _still_span(s, i_on, i_top)
    out: dict[str, float | None] = {
        "wrist_still_from_s": float(s.t[i0]), "wrist_still_to_s": float(s.t[i1]),
    }
    rots, r2s, prog = [], [], []
    for chain, ang in zip(ms.chains, s.tip_angles, strict=True):
        a = ang[i0 : i1 + 1] - ang[i0]
        rot = float(a[-1])
        out[f"{chain.tip_angle}_rotation_deg"] = rot
        rots.append(abs(rot))
        if not abs(rot) >= 1e-6:  # no rotation, or the tip angle is unknown
            continue
        frac = a / rot
        j0 = _first(frac >= 0.1) or 0
        j1 = _first(frac >= 0.9, j0) or len(a) - 1
        r2s.append(_linear_r2(s.t[i0 + j0 : i0 + j1 + 1], a[j0 : j1 + 1]))
        prog.append(float(frac[i_on - i0]))
    out["tip_rotation_min_deg"] = float(min(rots)) if np.isfinite(rots).all() else None
    out["tip_rotation_r2"] = float(np.nanmin(r2s)) if np.isfinite(r2s).any() else None
    out["tip_rotation_progress_at_onset"] = float(np.mean(prog)) if prog else None
    return out


def _rise_features(
    s: _Signals, c: np.ndarray, i_lift: int, i_top: int, i_on: int
) -> dict[str, float | None]:
    """Rise-window features; the rotation counts from the earlier of lift-off and onset (an object
    rolled up starts turning while its lowest point still touches the table)."""
    d = s.d
    w = slice(i_lift, i_top + 1)
    i_r = min(i_lift, i_on)
    d_ow = np.linalg.norm(s.pb - s.wrist, axis=1)
    rel = s.pb[:, 1] - s.wrist[:, 1]
    th_ok = _mostly_known(s.theta_b_known[i_r : i_top + 1])
    tip_h = np.mean([p[:, 1] for p in s.tips], axis=0) - s.table_y
    i_w = min(_first(c >= 0.5 * c[i_top], i_lift) or i_top,
              i_lift + max(2, int(round(LIFT_WINDOW_S / s.dt))))
    mid = np.mean(s.tips, axis=0)
    dp = float(np.linalg.norm(s.pb[i_w] - s.pb[i_lift]))
    drel = float(np.linalg.norm((s.pb[i_w] - mid[i_w]) - (s.pb[i_lift] - mid[i_lift])))
    return {
        "rise_dist_change_D": float(np.max(np.abs(d_ow[w] - d_ow[i_lift]))) / d,
        "rise_dtheta_B_deg": float(s.theta_b[i_top] - s.theta_b[i_r]) if th_ok else None,
        "rise_dtheta_B_max_deg": (
            float(np.max(np.abs(s.theta_b[i_r : i_top + 1] - s.theta_b[i_r]))) if th_ok else None
        ),
        "rise_rel_wrist_D": float(rel[i_top] - rel[i_lift]) / d,
        "rise_wrist_dy_D": float(s.wrist[i_top, 1] - s.wrist[i_lift, 1]) / d,
        "rise_tip_height_D": float(np.median(tip_h[w])) / d,
        "lift_with_tips_ratio": drel / dp if dp > 0 else None,
        "drawn_toward_wrist_D": float(d_ow[i_lift] - np.min(d_ow[i_lift:])) / d,
    }


def _creep_features(s: _Signals, i_on: int) -> dict[str, float]:
    n = max(2, int(round(SPEED_WINDOW_S / s.dt)))
    b0, a1 = max(0, i_on - n), min(len(s.t) - 1, i_on + n)
    v_before = float(np.linalg.norm(s.pb[i_on] - s.pb[b0])) / max(i_on - b0, 1)
    v_after = float(s.pb[a1, 1] - s.pb[i_on, 1]) / max(a1 - i_on, 1)
    return {
        "creep_D": float(np.linalg.norm(s.pb[i_on] - s.pb[0])) / s.d,
        "creep_dtheta_B_deg": float(s.theta_b[i_on] - s.theta_b[0]),
        "rise_speed_ratio": v_after / max(v_before, 1e-3 * s.d * s.dt),
    }


def _pole(p0: np.ndarray, p1: np.ndarray, rot_deg: float) -> np.ndarray:
    """Fixed point of the planar rigid motion taking point p0 to p1 while rotating by rot_deg."""
    r = math.radians(rot_deg)
    rm = np.array([[math.cos(r), -math.sin(r)], [math.sin(r), math.cos(r)]])
    return np.linalg.solve(np.eye(2) - rm, p1 - rm @ p0)


def _ia_stop(s: _Signals, lift: tuple[int, int, float] | None) -> int:
    """Last frame of the initial-adjustment window: IA_LEAD_S before lift-off (or the end)."""
    if lift is None:
        return len(s.t) - 1
    return max(0, lift[0] - int(round(IA_LEAD_S / s.dt)))


def _ia_features(s: _Signals, i_stop: int) -> dict[str, float | bool | None]:
    """Largest rotation before lift-off, the pole of that motion and the decision."""
    rot = s.theta_b[: i_stop + 1] - s.theta_b[0]
    known = s.theta_b_known[: i_stop + 1] & s.pb_known[: i_stop + 1]
    k = int(np.argmax(np.where(known, np.abs(rot), -1.0)))
    out: dict[str, float | bool | None] = {
        "ia_rotation_deg": float(rot[k]), "ia_pivot_height_D": None, "ia_pivot_edge_D": None,
        "initial_adjustment": False,
    }
    if abs(rot[k]) < MOVE_ONSET_DEG:
        return out
    pole = _pole(s.pb[0], s.pb[k], float(rot[k]))
    h = float(pole[1] - s.table_y) / s.d
    out["ia_pivot_height_D"] = h
    if s.geom.half_base_mm > 0:
        e = abs(abs(pole[0] - s.pb[0, 0]) - s.geom.half_base_mm) / s.d
        out["ia_pivot_edge_D"] = e
        out["initial_adjustment"] = bool(
            abs(rot[k]) >= IA_MIN_ROTATION_DEG and abs(h) <= IA_PIVOT_HEIGHT_D
            and e <= IA_PIVOT_EDGE_D
        )
    return out


_RISE_KEYS = (
    "rise_dist_change_D", "rise_dtheta_B_deg", "rise_dtheta_B_max_deg", "rise_rel_wrist_D",
    "rise_wrist_dy_D", "rise_tip_height_D", "lift_with_tips_ratio", "drawn_toward_wrist_D",
    "onset_s", "creep_D", "creep_dtheta_B_deg", "rise_speed_ratio", "wrist_still_from_s",
    "wrist_still_to_s", "tip_rotation_min_deg", "tip_rotation_r2",
    "tip_rotation_progress_at_onset",
)


def trial_features(
    kin: pd.DataFrame,
    /,
    *,
    object_shape: str,
    object_circumference_mm: float,
    marker_set: MarkerSet = DEFAULT_MARKER_SET,
) -> dict[str, float | bool | None]:
    """Every feature the pattern rules and the event detectors use.

    ``D`` is the object's equivalent diameter, "wrist" the root marker of the first chain, "tips"
    the last markers of the chains, tip angles the chains' tip-angle columns. The features after
    ``t_top_s`` are None when the object is never lifted.

    Features:
        object_diameter_mm, table_y_mm: D [mm] and the estimated table height [mm].
        t_move_s: the object first leaves its rest pose (MOVE_ONSET_D / MOVE_ONSET_DEG) [s].
        max_clearance_D: highest clearance [D]; t_lift_s, t_top_s: lift-off, end of the rise [s].
        ia_rotation_deg: largest object rotation up to IA_LEAD_S before lift-off [deg];
            ia_pivot_height_D: height of the pole of that motion above the table [D];
            ia_pivot_edge_D: distance of the pole from the nearest bottom edge at rest [D] (None
            for a circle: no edge);
            initial_adjustment: the decision (:func:`detect_initial_adjustment`).
        rise_dist_change_D: largest change of the object-wrist distance during the rise [D].
        rise_dtheta_B_deg: object rotation during the rise, counted from the earlier of lift-off
            and onset [deg]; rise_dtheta_B_max_deg: its largest absolute excursion [deg].
        rise_rel_wrist_D: rise of pB_y - wrist_y during the rise [D]; rise_wrist_dy_D: rise of
            the wrist itself [D]; rise_tip_height_D: median mean-fingertip height above the table
            during the rise [D].
        lift_with_tips_ratio: object motion relative to the tips' midpoint / object motion, from
            lift-off over LIFT_WINDOW_S or to half the rise (small: it moves with the tips).
        drawn_toward_wrist_D: largest decrease of the object-wrist distance after lift-off [D].
        onset_s: onset of the sudden rise (:func:`fit_onset` on pB_y) [s].
        creep_D, creep_dtheta_B_deg: object displacement [D] and rotation [deg] from rest until
            the onset; rise_speed_ratio: vertical object speed after the onset / object speed
            before it (SPEED_WINDOW_S each).
        wrist_still_from_s, wrist_still_to_s: the span around the onset during which the wrist
            stays still (WRIST_STILL_D); <tip angle>_rotation_deg: each tip angle's change over
            that span [deg]; tip_rotation_min_deg: the smallest absolute one; tip_rotation_r2:
            worst linear-fit R^2 over the 10-90 % of each rotation (steadiness);
            tip_rotation_progress_at_onset: mean fraction of the rotation done at the onset.
    """
    s = _signals(kin, object_shape, object_circumference_mm, marker_set)
    d = s.d
    c = _clearance(s)
    f: dict[str, float | bool | None] = {"object_diameter_mm": d, "table_y_mm": s.table_y}
    moved = (np.linalg.norm(s.pb - s.pb[0], axis=1) > MOVE_ONSET_D * d) | (
        np.abs(s.theta_b - s.theta_b[0]) > MOVE_ONSET_DEG
    )
    i_move = _first(moved)
    f["t_move_s"] = None if i_move is None else float(s.t[i_move])
    f["max_clearance_D"] = float(np.max(c)) / d
    lift = _lift(s, c)
    f["t_lift_s"] = None if lift is None else float(s.t[lift[0]])
    f["t_top_s"] = None if lift is None else float(s.t[lift[1]])
    f.update(_ia_features(s, _ia_stop(s, lift)))
    f.update(dict.fromkeys(_RISE_KEYS))
    for chain in marker_set.chains:
        f[f"{chain.tip_angle}_rotation_deg"] = None
    if lift is None:
        return f
    i_lift, i_top, _ = lift
    onset = _onset(s, c, i_lift, i_top)
    i_on = int(np.clip(round((onset - s.t[0]) / s.dt), 1, len(s.t) - 2))
    f["onset_s"] = onset
    f.update(_rise_features(s, c, i_lift, i_top, i_on))
    f.update(_creep_features(s, i_on))
    f.update(_tip_features(s, marker_set, i_on, i_top))
    return f


def detect_t_a(
    kin: pd.DataFrame,
    /,
    *,
    object_shape: str,
    object_circumference_mm: float,
    marker_set: MarkerSet = DEFAULT_MARKER_SET,
) -> float | None:
    """Onset of the object's sudden rise [s] (the DAM's T_a), or None if it never leaves the table.

    The onset is the breakpoint of a continuous creep/rise model (:func:`fit_onset`) fitted to pB_y
    from :data:`TA_FIT_BEFORE_S` before the half-rise time to the end of the rise; sub-frame. It is
    computed for any lifted trial; :func:`analyze_events` reports it only for ``dam`` trials.
    """
    s = _signals(kin, object_shape, object_circumference_mm, marker_set)
    c = _clearance(s)
    lift = _lift(s, c)
    return None if lift is None else _onset(s, c, lift[0], lift[1])


def detect_initial_adjustment(
    kin: pd.DataFrame,
    /,
    *,
    object_shape: str,
    object_circumference_mm: float,
    marker_set: MarkerSet = DEFAULT_MARKER_SET,
) -> bool:
    """True if the object was rotated about a bottom edge before lift-off.

    Criteria: a rotation of at least :data:`IA_MIN_ROTATION_DEG` before lift-off whose pole (the
    fixed point of the motion from rest) lies on the table (:data:`IA_PIVOT_HEIGHT_D`) at a bottom
    edge of the section (:data:`IA_PIVOT_EDGE_D`). A circle has no edge: always False.
    """
    s = _signals(kin, object_shape, object_circumference_mm, marker_set)
    c = _clearance(s)
    lift = _lift(s, c)
    return bool(_ia_features(s, _ia_stop(s, lift))["initial_adjustment"])


def analyze_events(
    kin: pd.DataFrame,
    /,
    *,
    object_shape: str,
    object_circumference_mm: float,
    marker_set: MarkerSet = DEFAULT_MARKER_SET,
) -> EventsResult:
    """Features, grasp pattern, T_a (``dam`` trials only) and initial adjustment of one trial.

    A hand-only marker set (no object markers) has no events: pattern, T_a_s and
    initial_adjustment are None and ``reason`` says so.

    Raises:
        HumanobsError: Missing columns, too few frames, object markers mostly unknown, bad object.
    """
    if not marker_set.has_object:
        return EventsResult(
            pattern=None, T_a_s=None, initial_adjustment=None,
            reason="hand-only marker set (no [object] table, no object markers): no object "
                   "motion to detect events or classify a grasp pattern from",
        )
    f = trial_features(
        kin, object_shape=object_shape, object_circumference_mm=object_circumference_mm,
        marker_set=marker_set,
    )
    pattern = classify(f)
    t_a = f["onset_s"] if pattern == "dam" else None
    return EventsResult(
        pattern=pattern,
        T_a_s=None if t_a is None else float(t_a),
        initial_adjustment=bool(f["initial_adjustment"]),
        features=f,
    )
