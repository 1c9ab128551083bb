"""Human observation -> robot strategy: what the dissertation derives from its study, with evidence.

:func:`derive_strategy` reads a ``scalegrasp analyze`` output folder (``trials.csv`` and, for DAM
trials, ``<trial_id>/kinematics.csv``) and returns a :class:`transfer.observed.ObservedStrategy`:

* **Direct-grasp boundary** (Fig. 2.3: direct for ``1.0 <= d_h``): the ``d_h`` threshold that best
  separates ``direct`` (above) from every other pattern (below), i.e. maximises the agreement
  fraction; candidates are midpoints between neighbouring observed sizes (ties: the median
  candidate). Evidence: counts on each side, agreement, a seeded bootstrap 95 % interval.
* **Regrasping dominance** (``d_h < 0.5``): among the trials below the direct boundary, the
  threshold below which ``regrasping`` is the majority with the largest excess of regrasping over
  the other patterns (the same agreement maximisation, "regrasping below").
* Both are kept at the thesis value (1.0, 0.5) when there are too few trials (fewer than
  ``min_per_side`` on a side or of a class) or the data are contradictory: agreement below
  ``min_agreement`` (``min_agreement_regrasp``), the opposite rule agrees as well or better
  (non-monotonic in size), or regrasping is no majority below the threshold. The values are
  hand-agnostic normalised sizes, read as ``d_robot`` on the robot's guide-line map as Sec. 2.3
  does; the robot's own group-C boundary ``pi D_tip / L_r`` is reported next to them and used unless
  ``regrasp_boundary="observed"``.
* **Friction split** (sliding on paper only): in the mid range ``[regrasp_max_d, direct_min_d)``
  the sliding share on paper vs rubber, with counts and a one-sided Fisher exact test. Confirmed
  when ``p < alpha``; the robot's split stays the physical ``alpha < theta_btm`` test either way.
* **SPCM ramp** (ch. 3 -> Sec. 4.3): per DAM trial, the rotation of the absolute tip angles
  theta_ia and theta_ta while the wrist is still around T_a (wrist within ``max(0.1 D, 1 mm)`` of
  its position at T_a, D the object diameter; ``events.json``'s ``wrist_still_*`` when the wrist
  columns are missing). A line fitted to the 10-90 % part of each rotation gives its rate, start
  (line = 0) and end (line = total); T_a is reported as a fraction of that span. Mapping: the robot
  ramp amplitude ``delta_theta_p`` = median over trials of the mean |rotation| of the two tips
  (the position-controlled joint turns the tip link, Fig. 4.8 vs Fig. 3.2(b)); ramp duration =
  median rotation duration; the start stays the thesis 15 deg (a human joint angle is no robot
  joint angle). k_theta is not observable: :func:`transfer.plan.make_plan` chooses it from the lift
  map of the target object. Fewer than ``min_dam_trials`` DAM trials: defaults.
* **Initial adjustment** (Sec. 2.2.3): share of trials with it per shape; shapes with at least
  ``min_per_side`` trials and a share above ``adjustment_share`` adopt it.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from scalegrasp.derive_split import best_split, bootstrap_interval
from scalegrasp.errors import ScalegraspError
from transfer.hand import Hand
from transfer.observed import ObservedStrategy

REQUIRED_COLUMNS: tuple[str, ...] = ("trial_id", "status", "pattern", "d_h", "T_a_s",
                                     "initial_adjustment", "object_shape", "surface")
"""Columns of ``trials.csv`` that :func:`derive_strategy` needs."""


@dataclass(frozen=True)
class DeriveOptions:
    """Options of :func:`derive_strategy`.

    Attributes:
        min_per_side: Fewest trials on each side of a boundary (and of each class, each surface,
            each shape) for an observation to count.
        min_agreement: Lowest agreement fraction for the direct boundary [-].
        min_agreement_regrasp: Lowest agreement for the regrasping boundary [-] (the mid range
            mixes patterns 2-4 by the thesis' own account, so this is lower).
        n_boot: Bootstrap resamples for the boundary intervals.
        seed: Bootstrap seed.
        alpha: Level of the one-sided Fisher exact test of the friction split.
        min_dam_trials: Fewest usable DAM trials for the SPCM ramp.
        adjustment_share: A shape adopts the initial adjustment above this share [-].
        regrasp_boundary: "robot_tip" (pi D_tip / L_r) or "observed" for the robot's C boundary.
    """

    min_per_side: int = 3
    min_agreement: float = 0.8
    min_agreement_regrasp: float = 0.6
    n_boot: int = 1000
    seed: int = 0
    alpha: float = 0.05
    min_dam_trials: int = 3
    adjustment_share: float = 0.5
    regrasp_boundary: str = "robot_tip"

    def __post_init__(self) -> None:
        for name in ("min_per_side", "n_boot", "min_dam_trials"):
            v = getattr(self, name)
            if not isinstance(v, int) or v < 1:
                raise ScalegraspError(f"derive: `{name}` must be an integer >= 1, got {v!r}")
        for name in ("min_agreement", "min_agreement_regrasp", "alpha", "adjustment_share"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and 0.0 < v < 1.0):
                raise ScalegraspError(f"derive: `{name}` must be in (0, 1), got {v!r}")
        if not isinstance(self.seed, int) or self.seed < 0:
            raise ScalegraspError(f"derive: `seed` must be an integer >= 0, got {self.seed!r}")
        if self.regrasp_boundary not in ("robot_tip", "observed"):
            raise ScalegraspError(f"derive: `regrasp_boundary` must be 'robot_tip' or "
                                  f"'observed', got {self.regrasp_boundary!r}")


# --------------------------------------------------------------------------- reading


def _as_bool(v: Any) -> bool:
    if isinstance(v, str):
        return v.strip().lower() in ("true", "1", "yes")
    return bool(v) and not (isinstance(v, float) and math.isnan(v))


def read_trials(results_dir: str | Path, /) -> pd.DataFrame:
    """The ``ok`` trials of an analyze folder (``trials.csv``), checked.

    Returns:
        One row per ok trial; ``d_h`` float, ``initial_adjustment`` bool.

    Raises:
        ScalegraspError: folder or ``trials.csv`` missing or unreadable, required columns missing,
            no ok trial, or a non-finite / non-positive ``d_h`` (the message names the row).
    """
    root = Path(results_dir)
    if not root.is_dir():
        raise ScalegraspError(f"results folder {str(root)!r} does not exist (run `scalegrasp "
                              f"analyze MANIFEST --out DIR` first)")
    path = root / "trials.csv"
    if not path.is_file():
        raise ScalegraspError(f"{str(path)!r} not found: {str(root)!r} is not an analyze output")
    try:
        t = pd.read_csv(path)
    except (pd.errors.ParserError, pd.errors.EmptyDataError, UnicodeDecodeError) as exc:
        raise ScalegraspError(f"cannot read {str(path)!r}: {exc}") from None
    missing = [c for c in REQUIRED_COLUMNS if c not in t.columns]
    if missing:
        raise ScalegraspError(f"{str(path)!r} lacks the columns {missing} (required: "
                              f"{list(REQUIRED_COLUMNS)})")
    ok = t[t["status"].astype(str) == "ok"].copy()
    # A trial of a hand-only marker set is ok but has no pattern: it observes no grasp pattern.
    no_pattern = ok["pattern"].isna() | (ok["pattern"].astype(str).str.strip() == "")
    if no_pattern.any():
        warnings.warn(f"{str(path)!r}: {int(no_pattern.sum())} ok trial(s) without a pattern "
                      "(hand-only marker sets) are not observations of a grasp pattern and are "
                      "left out", stacklevel=2)
        ok = ok[~no_pattern]
    if ok.empty:
        raise ScalegraspError(f"{str(path)!r} has no trial with status 'ok' ({len(t)} rows)")
    ok["d_h"] = pd.to_numeric(ok["d_h"], errors="coerce")
    bad = ok[~np.isfinite(ok["d_h"].to_numpy(dtype=float)) | (ok["d_h"] <= 0)]
    if not bad.empty:
        r = bad.iloc[0]
        raise ScalegraspError(f"{str(path)!r}: trial {r['trial_id']!r} has d_h = {r['d_h']!r}; "
                              f"d_h must be a positive number")
    ok["initial_adjustment"] = ok["initial_adjustment"].map(_as_bool)
    ok["pattern"] = ok["pattern"].astype(str)
    return ok.reset_index(drop=True)


# --------------------------------------------------------------------------- evidence


def _boundary(d: np.ndarray, y: np.ndarray, *, above: bool, name: str, label: str,
              min_agreement: float, opt: DeriveOptions) -> tuple[float | None, dict, str]:
    ev: dict[str, Any] = {"n_trials": len(d), "n_class": int(y.sum()),
                          "n_other": int((~y).sum())}
    if min(ev["n_class"], ev["n_other"]) < opt.min_per_side:
        return None, ev, (f"{name}: too few trials ({ev['n_class']} {label}, {ev['n_other']} "
                          f"other; need {opt.min_per_side} of each)")
    s = best_split(d, y, above=above)
    if s is None:
        return None, ev, f"{name}: every trial has the same size"
    rev = best_split(d, y, above=not above)
    lo, hi, n_ok = bootstrap_interval(d, y, above=above, n_boot=opt.n_boot, seed=opt.seed)
    side = s.n_below if not above else s.n_above
    other = s.n_above if not above else s.n_below
    share_in = side[0] / max(sum(side), 1)
    share_out = other[0] / max(sum(other), 1)
    ev |= s.to_dict() | {"bootstrap_95": [lo, hi], "bootstrap_resamples": n_ok,
                         "reverse_rule_agreement": None if rev is None else rev.agreement,
                         "class_share_inside": share_in, "class_share_outside": share_out}
    counts = (f"{label} below/above: {s.n_below[0]}/{s.n_above[0]}, other below/above: "
              f"{s.n_below[1]}/{s.n_above[1]}")
    if min(sum(s.n_below), sum(s.n_above)) < opt.min_per_side:
        return None, ev, f"{name}: too few trials on one side of d = {s.threshold_d:.3f} ({counts})"
    if s.agreement < min_agreement:
        return None, ev, (f"{name}: contradictory (best agreement {s.agreement:.2f} < "
                          f"{min_agreement}; {counts})")
    if rev is not None and rev.agreement >= s.agreement:
        return None, ev, f"{name}: contradictory (the opposite rule agrees as well; {counts})"
    if share_in <= 0.5 or share_out >= share_in:
        return None, ev, (f"{name}: contradictory ({label} is not the majority on its side: "
                          f"{share_in:.0%} vs {share_out:.0%}; {counts})")
    ci = "" if lo is None else f", bootstrap 95 % [{lo:.3f}, {hi:.3f}]"
    return s.threshold_d, ev, (f"{name}: observed at d = {s.threshold_d:.3f} (between sizes "
                               f"{s.lower_d:.3f} and {s.upper_d:.3f}; agreement "
                               f"{s.agreement:.2f}{ci}; {counts})")


def friction_evidence(trials: pd.DataFrame, lo_d: float, hi_d: float, /,
                      opt: DeriveOptions) -> tuple[bool, dict, str]:
    """Sliding share on paper vs rubber for ``lo_d <= d_h < hi_d`` (see the module docstring)."""
    from scipy.stats import fisher_exact

    mid = trials[(trials["d_h"] >= lo_d) & (trials["d_h"] < hi_d)]
    ev: dict[str, Any] = {"d_range": [lo_d, hi_d]}
    for surf in ("paper", "rubber"):
        p = mid[mid["surface"] == surf]["pattern"]
        ev[surf] = {"n": len(p), **{f"n_{k}": int((p == k).sum())
                                     for k in ("sliding", "rolling", "regrasping", "dam")}}
        ev[surf]["sliding_share"] = ev[surf]["n_sliding"] / len(p) if len(p) else None
    pa, ru = ev["paper"], ev["rubber"]
    counts = (f"sliding on paper {pa['n_sliding']}/{pa['n']}, on rubber "
              f"{ru['n_sliding']}/{ru['n']}")
    if min(pa["n"], ru["n"]) < opt.min_per_side:
        return False, ev, f"friction split: too few mid-range trials ({counts})"
    table = [[pa["n_sliding"], pa["n"] - pa["n_sliding"]],
             [ru["n_sliding"], ru["n"] - ru["n_sliding"]]]
    p_value = float(fisher_exact(table, alternative="greater").pvalue)
    ev["fisher_p_one_sided"] = p_value
    if pa["sliding_share"] <= ru["sliding_share"]:
        return False, ev, f"friction split: contradictory (no more sliding on paper; {counts})"
    if p_value >= opt.alpha:
        return False, ev, f"friction split: not significant (Fisher p = {p_value:.3f}; {counts})"
    return True, ev, (f"friction split: observed, sliding only under small friction ({counts}; "
                      f"Fisher p = {p_value:.2g})")


def adjustment_evidence(trials: pd.DataFrame, /, opt: DeriveOptions
                        ) -> tuple[tuple[str, ...], dict, list[str]]:
    """Shapes adopting the initial adjustment, per-shape counts and notes."""
    ev: dict[str, Any] = {}
    shapes, notes = [], []
    for shape, g in sorted(trials.groupby("object_shape"), key=lambda kv: str(kv[0])):
        n, k = len(g), int(g["initial_adjustment"].sum())
        ev[str(shape)] = {"n": n, "n_adjustment": k, "share": k / n}
        if k / n > opt.adjustment_share and n >= opt.min_per_side:
            shapes.append(str(shape))
            notes.append(f"initial adjustment: observed for {shape} ({k}/{n})")
        elif k / n > opt.adjustment_share:
            notes.append(f"initial adjustment: {shape} {k}/{n}, too few trials")
    return tuple(shapes), ev, notes


# --------------------------------------------------------------------------- assembly


def derive_strategy(
    results_dir: str | Path, hand: Hand | None = None, /, *, options: DeriveOptions | None = None
) -> ObservedStrategy:
    """Derive the robot strategy from an analyze output folder (see the module docstring).

    Args:
        results_dir: ``scalegrasp analyze ... --out DIR`` folder.
        hand: The robot hand, for its own group-C boundary pi D_tip / L_r (default: the thesis
            hand). The derived values themselves do not depend on it.
        options: :class:`DeriveOptions` (thresholds, bootstrap seed).

    Returns:
        The strategy; ``sources`` says which fields were observed, ``evidence`` holds the counts
        and statistics, ``notes`` the reasons (also why a default was kept).

    Raises:
        ScalegraspError: the folder, ``trials.csv`` or its columns are missing, no trial is ok,
            or a DAM trial's ``kinematics.csv`` is unreadable.
    """
    from scalegrasp.derive_dam import dam_evidence

    opt = DeriveOptions() if options is None else options
    hand = Hand.thesis() if hand is None else hand
    root = Path(results_dir)
    trials = read_trials(root)
    d = trials["d_h"].to_numpy(dtype=float)
    pat = trials["pattern"].to_numpy(dtype=str)
    sources: dict[str, str] = {}
    notes: list[str] = []
    default = ObservedStrategy.defaults()

    a, ev_a, note = _boundary(d, pat == "direct", above=True, name="direct boundary",
                              label="direct", min_agreement=opt.min_agreement, opt=opt)
    notes.append(note if a is not None else f"{note}: kept d = {default.direct_min_d}")
    direct_min_d = default.direct_min_d if a is None else a
    sources["direct_min_d"] = "default" if a is None else "observed"

    small = d < direct_min_d
    r, ev_r, note = _boundary(d[small], pat[small] == "regrasping", above=False,
                              name="regrasping dominance", label="regrasping",
                              min_agreement=opt.min_agreement_regrasp, opt=opt)
    r_keep = default.regrasp_max_d
    if r is None and r_keep >= direct_min_d:  # the thesis 0.5 must stay below the A boundary
        r_keep = direct_min_d / 2.0
        note += " (0.5 is not below the direct boundary: half of it)"
    notes.append(note if r is not None else f"{note}: kept d = {r_keep:.3f}")
    regrasp_max_d = r_keep if r is None else r
    sources["regrasp_max_d"] = "default" if r is None else "observed"

    split_ok, ev_f, note = friction_evidence(trials, regrasp_max_d, direct_min_d, opt)
    notes.append(note if split_ok else f"{note}: kept the thesis friction split")
    sources["friction_split"] = "observed" if split_ok else "default"

    delta, duration, ev_dam, dam_notes = dam_evidence(root, trials,
                                                      min_trials=opt.min_dam_trials)
    notes += dam_notes
    if delta is not None:
        sources["delta_theta_p_deg"] = sources["ramp_duration_s"] = "observed"

    shapes, ev_ia, ia_notes = adjustment_evidence(trials, opt)
    notes += ia_notes or ["initial adjustment: observed for no shape with enough trials: "
                          "the beta-group-(c) shapes only"]
    if shapes:
        sources["adjustment_shapes"] = "observed"
    if opt.regrasp_boundary == "observed":
        sources["regrasp_boundary"] = "observed"
    b_tip = float(math.pi * hand.d_tip_mm / hand.l_r_mm)
    evidence = {
        "results_dir": str(root),
        "n_ok_trials": len(trials),
        "patterns": {str(k): int(v) for k, v in trials["pattern"].value_counts().sort_index()
                     .items()},
        "direct_boundary": ev_a,
        "regrasp_boundary": ev_r,
        "friction_split": ev_f,
        "dam": ev_dam,
        "initial_adjustment": ev_ia,
        "robot": {"hand": hand.name, "l_r_mm": hand.l_r_mm, "d_tip_mm": hand.d_tip_mm,
                  "tip_boundary_d": b_tip},
        "options": {k: getattr(opt, k) for k in DeriveOptions.__dataclass_fields__},
    }
    if opt.regrasp_boundary == "robot_tip":
        notes.append(f"group-C boundary of hand {hand.name!r}: pi D_tip / L_r = {b_tip:.3f} "
                     f"(robot-specific; the human regrasping boundary {regrasp_max_d:.3f} is "
                     f"evidence only)")
    return ObservedStrategy(
        direct_min_d=direct_min_d, regrasp_max_d=regrasp_max_d,
        regrasp_boundary=opt.regrasp_boundary, friction_split=True,
        theta_p_start_deg=default.theta_p_start_deg, delta_theta_p_deg=delta,
        ramp_duration_s=duration, adjustment_shapes=shapes, sources=sources,
        evidence=_jsonable(evidence), notes=tuple(notes),
    )


def _jsonable(x: Any) -> Any:
    """Plain JSON types; NaN / inf -> None."""
    if isinstance(x, dict):
        return {str(k): _jsonable(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_jsonable(v) for v in x]
    if isinstance(x, (bool, np.bool_)):
        return bool(x)
    if isinstance(x, (int, np.integer)):
        return int(x)
    if isinstance(x, (float, np.floating)):
        return float(x) if math.isfinite(x) else None
    return x


def read_strategy(path: str | Path, /) -> ObservedStrategy:
    """Read a strategy JSON (``scalegrasp transfer ... --out strategy.json``).

    Raises:
        ScalegraspError: the file is missing, not JSON or not a valid strategy (names the file).
    """
    from transfer.exceptions import TransferError

    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except OSError as exc:
        raise ScalegraspError(f"cannot read strategy file {str(p)!r}: "
                              f"{exc.strerror or exc}") from None
    try:
        return ObservedStrategy.from_json(text)
    except (TransferError, TypeError) as exc:
        raise ScalegraspError(f"strategy file {str(p)!r}: {exc}") from None


def summary_lines(strategy: ObservedStrategy, /, hand: Hand | None = None) -> list[str]:
    """A short human-readable account: each field, observed or default, and what changed."""
    hand = Hand.thesis() if hand is None else hand
    s, src = strategy, strategy.sources
    from transfer.column import section_from_height
    from transfer.geometry import needs_initial_adjustment

    added = [sh for sh in s.adjustment_shapes
             if not needs_initial_adjustment(section_from_height(sh, 20.0))]
    extra = f" + {', '.join(added)}" if added else ""
    ramp = ("from the lift map" if s.delta_theta_p_deg is None else
            f"{s.theta_p_start_deg:.0f} -> {s.theta_p_end_deg:.1f} deg")
    if s.ramp_duration_s is not None:
        ramp += f" over {s.ramp_duration_s:.2f} s"
    lines = [
        f"direct grasp from d = {s.direct_min_d:.3f} ({src['direct_min_d']}; thesis 1.0)",
        f"regrasping dominant below d = {s.regrasp_max_d:.3f} ({src['regrasp_max_d']}; "
        f"thesis 0.5); robot group-C boundary {s.c_boundary_d(hand):.3f} ({s.regrasp_boundary})",
        f"friction split B1/B2, C1/C2: {'yes' if s.friction_split else 'no'} "
        f"({src['friction_split']})",
        f"SPCM ramp: {ramp} ({src['delta_theta_p_deg']}; thesis 15 -> 80 deg); k_theta from "
        f"the lift map",
        f"initial adjustment for: beta group (c) (triangle, rectangle){extra} "
        f"({src['adjustment_shapes']}: {', '.join(s.adjustment_shapes) or 'none'})",
    ]
    changed = s.changed()
    lines.append("changed vs the defaults: " + (", ".join(changed) if changed else "nothing"))
    return lines
