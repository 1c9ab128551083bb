"""One trial's object and hand signals for event detection (used by :mod:`humanobs.events`).

Gaps in the kinematics are bridged linearly; the table height is the object's initial centre height
minus its centroid height at rest; the *clearance* is the height of the object's lowest point above
the table; lift-off and the rise are defined on it (see :mod:`humanobs.events`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

from humanobs.exceptions import HumanobsError
from humanobs.markerset import MarkerSet
from humanobs.objects import ObjectGeometry, object_geometry

REST_WINDOW_S = 0.1
"""The first this many seconds are the object's initial rest (table height, rest pose) [s]."""
LIFT_CLEARANCE_D = 0.04
"""Clearance (lowest point above the table) that counts as off the table [object diameters]."""
LIFT_MIN_D = 0.15
"""Maximum clearance below which the object is considered never lifted [object diameters]."""
RISE_TOP_FRACTION = 0.9
"""The rise ends when the clearance first reaches this fraction of its maximum."""


@dataclass(frozen=True)
class _Signals:
    """One trial's signals, NaN-free (gaps linearly bridged). Shapes: t (T,), 2-D points (T, 2)."""

    t: np.ndarray
    pb: np.ndarray
    theta_b: np.ndarray
    wrist: np.ndarray
    tips: tuple[np.ndarray, ...]
    tip_angles: tuple[np.ndarray, ...]
    geom: ObjectGeometry
    table_y: float
    pb_known: np.ndarray
    theta_b_known: np.ndarray

    @property
    def d(self) -> float:
        return self.geom.equivalent_diameter_mm

    @property
    def dt(self) -> float:
        return float(np.median(np.diff(self.t)))


def _bridge(x: np.ndarray, name: str, *, required: bool = True) -> np.ndarray:
    """Linear interpolation over unknown frames (held at the ends). An object column known in
    fewer than half the frames is an error; a hand column known in fewer than 2 stays NaN."""
    x = np.asarray(x, dtype=float)
    ok = np.isfinite(x)
    if required and ok.sum() < max(3, len(x) // 2):
        raise HumanobsError(
            f"kinematics: column {name!r} is known in only {int(ok.sum())} of {len(x)} frames; "
            "too few to analyse the trial"
        )
    if ok.sum() < 2:
        return np.full(len(x), np.nan)
    idx = np.arange(len(x))
    return np.interp(idx, idx[ok], x[ok])


def _centre_from_rim(kin: pd.DataFrame, ms: MarkerSet) -> np.ndarray:
    """(T, 2) object centre [mm]; where only the rim marker is known, the rim plus the centre-rim
    offset interpolated from the frames where both are known (i.e. assuming the object does not
    turn while its centre marker is hidden). NaN where neither is known."""
    pb = kin[["pB_x_mm", "pB_y_mm"]].to_numpy(dtype=float)
    cols = [f"{ms.object_rim}_x_mm", f"{ms.object_rim}_y_mm"]
    if not all(c in kin.columns for c in cols):
        return pb
    rim = kin[cols].to_numpy(dtype=float)
    ok_c, ok_r = np.isfinite(pb).all(axis=1), np.isfinite(rim).all(axis=1)
    both, fill = np.flatnonzero(ok_c & ok_r), np.flatnonzero(~ok_c & ok_r)
    if both.size == 0 or fill.size == 0:
        return pb
    out = pb.copy()
    for k in range(2):
        out[fill, k] = rim[fill, k] + np.interp(fill, both, pb[both, k] - rim[both, k])
    return out


def _signals(kin: pd.DataFrame, shape: str, circumference_mm: float, ms: MarkerSet) -> _Signals:
    geom = object_geometry(shape, circumference_mm)
    root = ms.chains[0].markers[0]
    tips = [c.markers[-1] for c in ms.chains]
    need = ["time_s", "pB_x_mm", "pB_y_mm", "theta_B_deg", *(c.tip_angle for c in ms.chains)]
    need += [f"{m}_{a}_mm" for m in (root, *tips) for a in "xy"]
    missing = [c for c in need if c not in kin.columns]
    if missing:
        raise HumanobsError(f"kinematics table lacks columns {missing}")
    if len(kin) < 10:
        raise HumanobsError(f"kinematics table has {len(kin)} frames; at least 10 are needed")

    def col(c: str) -> np.ndarray:
        return _bridge(kin[c].to_numpy(dtype=float), c, required=False)

    def pt(m: str) -> np.ndarray:
        return np.column_stack([col(f"{m}_x_mm"), col(f"{m}_y_mm")])

    t = kin["time_s"].to_numpy(dtype=float)
    centre = _centre_from_rim(kin, ms)
    pb = np.column_stack([_bridge(centre[:, 0], "pB_x_mm"), _bridge(centre[:, 1], "pB_y_mm")])
    n_rest = max(3, int(round(REST_WINDOW_S / float(np.median(np.diff(t))))) + 1)
    table_y = float(np.median(pb[:n_rest, 1])) - geom.centroid_height_mm
    return _Signals(
        t=t, pb=pb, theta_b=_bridge(kin["theta_B_deg"].to_numpy(dtype=float), "theta_B_deg"),
        wrist=pt(root), tips=tuple(pt(m) for m in tips),
        tip_angles=tuple(col(c.tip_angle) for c in ms.chains), geom=geom, table_y=table_y,
        pb_known=np.isfinite(kin[["pB_x_mm", "pB_y_mm"]].to_numpy(dtype=float)).all(axis=1),
        theta_b_known=np.isfinite(kin["theta_B_deg"].to_numpy(dtype=float)),
    )


def _clearance(s: _Signals) -> np.ndarray:
    rot = s.theta_b - s.theta_b[0]
    return s.pb[:, 1] - s.table_y - s.geom.depth_below_centroid_mm(rot)


def _first(mask: np.ndarray, start: int = 0) -> int | None:
    idx = np.flatnonzero(mask[start:])
    return None if idx.size == 0 else int(idx[0]) + start


def _lift(s: _Signals, c: np.ndarray) -> tuple[int, int, float] | None:
    """(lift-off frame, rise-end frame, max clearance [mm]) or None if never lifted."""
    top = int(np.argmax(c))
    cmax = float(c[top])
    if cmax < LIFT_MIN_D * s.d:
        return None
    low = np.flatnonzero(c[: top + 1] <= LIFT_CLEARANCE_D * s.d)
    i_lift = int(low[-1]) if low.size else 0
    i_top = _first(c >= RISE_TOP_FRACTION * cmax, i_lift) or top
    return i_lift, max(i_top, i_lift + 1), cmax
