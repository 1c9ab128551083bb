"""DAM tip rotation and timing from analyze output (dissertation Sec. 3.2, Fig. 3.2(b)).

Used by :mod:`scalegrasp.derive` for the SPCM ramp; see its docstring for the mapping.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from scalegrasp.errors import ScalegraspError

TIP_ANGLES: tuple[str, ...] = ("theta_ia", "theta_ta")
WRIST_STILL_D = 0.1
"""The wrist is still while within this of its position at T_a [object diameters] ..."""
WRIST_STILL_MIN_MM = 1.0
"""... but at least this [mm] (as humanobs.events does)."""


def still_span(time_s: np.ndarray, wrist_mm: np.ndarray, t_ref_s: float, tol_mm: float, /
               ) -> tuple[int, int]:
    """Frames [i0, i1] around ``t_ref_s`` during which the wrist stays within ``tol_mm``.

    Args:
        time_s: (T,) increasing [s].
        wrist_mm: (T, 2) wrist position [mm] (NaN rows count as still).
        t_ref_s: Reference time (T_a) [s].
        tol_mm: Tolerance [mm].
    """
    i_ref = int(np.clip(np.searchsorted(time_s, t_ref_s), 0, len(time_s) - 1))
    dist = np.linalg.norm(wrist_mm - wrist_mm[i_ref], axis=1)
    far = np.nan_to_num(dist, nan=0.0) > tol_mm
    before = np.flatnonzero(far[:i_ref])
    after = np.flatnonzero(far[i_ref:])
    i0 = int(before[-1]) + 1 if before.size else 0
    i1 = i_ref + int(after[0]) - 1 if after.size else len(time_s) - 1
    return i0, max(i1, i_ref)


def rotation_timing(time_s: np.ndarray, angle_deg: np.ndarray, /) -> dict[str, float] | None:
    """Total rotation and its timing from a line through the 10-90 % part of the rotation.

    Args:
        time_s: (T,) [s].
        angle_deg: (T,) tip angle [deg] (NaN where unknown).

    Returns:
        rotation_deg (signed, last known minus first known), rate_deg_per_s, start_s and end_s
        (where the line is 0 and the total rotation), duration_s; None when fewer than 3 known
        samples, no rotation or a non-positive fitted rate.
    """
    ok = np.isfinite(angle_deg)
    if ok.sum() < 3:
        return None
    t, a = time_s[ok], angle_deg[ok] - angle_deg[ok][0]
    rot = float(a[-1])
    if abs(rot) < 1e-6:
        return None
    frac = a / rot
    j0 = int(np.argmax(frac >= 0.1))
    j1 = j0 + int(np.argmax(frac[j0:] >= 0.9))
    if j1 - j0 < 1:
        return None
    slope, icpt = np.polyfit(t[j0 : j1 + 1], frac[j0 : j1 + 1], 1)
    if not slope > 0:
        return None
    start, end = -icpt / slope, (1.0 - icpt) / slope
    return {"rotation_deg": rot, "rate_deg_per_s": float(abs(rot) * slope),
            "start_s": float(start), "end_s": float(end), "duration_s": float(end - start)}


def _still_window(trial_dir: Path, kin: pd.DataFrame, t_a_s: float, diameter_mm: float | None
                  ) -> tuple[int, int, str] | None:
    t = kin["time_s"].to_numpy(dtype=float)
    if {"wrist_x_mm", "wrist_y_mm"} <= set(kin.columns):
        tol = WRIST_STILL_MIN_MM
        if diameter_mm is not None and math.isfinite(diameter_mm):
            tol = max(WRIST_STILL_D * diameter_mm, WRIST_STILL_MIN_MM)
        wrist = kin[["wrist_x_mm", "wrist_y_mm"]].to_numpy(dtype=float)
        i0, i1 = still_span(t, wrist, t_a_s, tol)
        return i0, i1, "wrist columns of kinematics.csv"
    ev_path = trial_dir / "events.json"
    try:
        f = json.loads(ev_path.read_text(encoding="utf-8")).get("features", {})
        lo, hi = float(f["wrist_still_from_s"]), float(f["wrist_still_to_s"])
    except (OSError, ValueError, KeyError, TypeError, AttributeError):
        return None
    i0, i1 = int(np.searchsorted(t, lo)), int(np.searchsorted(t, hi, side="right")) - 1
    return i0, i1, "events.json wrist_still_from_s/to_s"


def dam_trial(trial_dir: str | Path, t_a_s: float, /, *, diameter_mm: float | None = None
              ) -> dict[str, Any]:
    """Tip rotation ranges and timing of one DAM trial.

    Args:
        trial_dir: ``DIR/<trial_id>`` with ``kinematics.csv``.
        t_a_s: T_a [s].
        diameter_mm: Object diameter (circumference / pi) [mm], for the wrist tolerance.

    Returns:
        ``{"ok": True, "delta_theta_ia_deg", "delta_theta_ta_deg", "amplitude_deg" (mean of the
        absolute rotations), "start_s", "end_s", "duration_s", "T_a_s", "T_a_fraction",
        "window_s", "window_from"}`` or ``{"ok": False, "reason": ...}``.

    Raises:
        ScalegraspError: ``kinematics.csv`` is unreadable or lacks time_s / tip angles.
    """
    d = Path(trial_dir)
    path = d / "kinematics.csv"
    if not path.is_file():
        return {"ok": False, "reason": f"{str(path)!r} not found"}
    try:
        kin = pd.read_csv(path)
    except (pd.errors.ParserError, pd.errors.EmptyDataError, UnicodeDecodeError) as exc:
        raise ScalegraspError(f"cannot read {str(path)!r}: {exc}") from None
    missing = [c for c in ("time_s", *TIP_ANGLES) if c not in kin.columns]
    if missing:
        raise ScalegraspError(f"{str(path)!r} lacks the columns {missing}")
    if not math.isfinite(t_a_s):
        return {"ok": False, "reason": "T_a_s is missing"}
    win = _still_window(d, kin, t_a_s, diameter_mm)
    if win is None:
        return {"ok": False, "reason": "no wrist columns and no wrist_still_* in events.json"}
    i0, i1, source = win
    t = kin["time_s"].to_numpy(dtype=float)[i0 : i1 + 1]
    out: dict[str, Any] = {"ok": True, "window_s": [float(t[0]), float(t[-1])],
                           "window_from": source, "T_a_s": float(t_a_s)}
    timings = []
    for col in TIP_ANGLES:
        r = rotation_timing(t, kin[col].to_numpy(dtype=float)[i0 : i1 + 1])
        if r is None:
            return {"ok": False, "reason": f"{col} does not rotate steadily in the window"}
        out[f"delta_{col}_deg"] = r["rotation_deg"]
        timings.append(r)
    start = float(np.mean([r["start_s"] for r in timings]))
    end = float(np.mean([r["end_s"] for r in timings]))
    out |= {"amplitude_deg": float(np.mean([abs(r["rotation_deg"]) for r in timings])),
            "start_s": start, "end_s": end, "duration_s": end - start,
            "T_a_fraction": (t_a_s - start) / (end - start)}
    return out


def dam_evidence(results_dir: Path, trials: pd.DataFrame, /, *, min_trials: int
                 ) -> tuple[float | None, float | None, dict[str, Any], list[str]]:
    """(delta_theta_p [deg] or None, ramp duration [s] or None, evidence, notes)."""
    dam = trials[trials["pattern"] == "dam"]
    per: dict[str, Any] = {}
    for _, row in dam.iterrows():
        circ = pd.to_numeric(row.get("object_circumference_mm"), errors="coerce")
        dia = float(circ) / math.pi if pd.notna(circ) else None
        t_a = pd.to_numeric(row["T_a_s"], errors="coerce")
        per[str(row["trial_id"])] = dam_trial(results_dir / str(row["trial_id"]),
                                              float(t_a) if pd.notna(t_a) else math.nan,
                                              diameter_mm=dia)
    good = [v for v in per.values() if v["ok"]]
    ev: dict[str, Any] = {"n_dam_trials": len(dam), "n_usable": len(good), "trials": per}
    notes = [f"DAM trial {k}: not used ({v['reason']})" for k, v in per.items() if not v["ok"]]
    if len(good) < min_trials:
        notes.append(f"SPCM ramp: too few DAM trials ({len(good)} usable of {len(dam)}; need "
                     f"{min_trials}): delta_theta_p from the lift map, thesis start 15 deg")
        return None, None, ev, notes
    amp = np.array([v["amplitude_deg"] for v in good])
    dur = np.array([v["duration_s"] for v in good])
    frac = np.array([v["T_a_fraction"] for v in good])

    def stats(x: np.ndarray) -> dict[str, Any]:
        q1, q3 = np.percentile(x, [25, 75])
        return {"median": float(np.median(x)), "min": float(x.min()), "max": float(x.max()),
                "iqr": [float(q1), float(q3)]}

    ev |= {"amplitude_deg": stats(amp), "duration_s": stats(dur), "T_a_fraction": stats(frac)}
    delta, duration = float(np.median(amp)), float(np.median(dur))
    if not (0.0 < delta <= 90.0 and duration > 0.0):
        notes.append(f"SPCM ramp: observed amplitude {delta:.1f} deg / duration {duration:.2f} s "
                     f"is outside (0, 90] deg / > 0 s: kept the defaults")
        return None, None, ev, notes
    notes.append(f"SPCM ramp: observed tip rotation {delta:.1f} deg (range {amp.min():.1f}-"
                 f"{amp.max():.1f}) over {duration:.2f} s in {len(good)} DAM trials; T_a at "
                 f"{np.median(frac):.0%} of the rotation -> delta_theta_p = {delta:.1f} deg, "
                 f"{delta / duration:.1f} deg/s from the thesis start 15 deg")
    return delta, duration, ev, notes
