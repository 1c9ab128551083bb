"""Size thresholds between grasp patterns: agreement maximisation and a bootstrap interval.

Pure functions over arrays, used by :mod:`scalegrasp.derive`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np


@dataclass(frozen=True)
class Split:
    """A size threshold for one class (``cls`` predicted above, or below, ``threshold_d``).

    Attributes:
        threshold_d: The threshold [-] (midpoint of ``lower_d`` and ``upper_d``).
        lower_d: Largest observed size below it [-]; upper_d: smallest above it [-].
        agreement: Fraction of trials the rule classifies right [-].
        n_below: (class, other) counts below; n_above: (class, other) counts above.
    """

    threshold_d: float
    lower_d: float
    upper_d: float
    agreement: float
    n_below: tuple[int, int]
    n_above: tuple[int, int]

    def to_dict(self) -> dict[str, Any]:
        return {"threshold_d": self.threshold_d, "between_d": [self.lower_d, self.upper_d],
                "agreement": self.agreement,
                "below": {"class": self.n_below[0], "other": self.n_below[1]},
                "above": {"class": self.n_above[0], "other": self.n_above[1]}}


def best_split(d: np.ndarray, y: np.ndarray, /, *, above: bool) -> Split | None:
    """The size threshold that best predicts ``y`` as ``d >= t`` (above) or ``d < t`` (below).

    Args:
        d: (N,) sizes [-].
        y: (N,) bool, membership of the class.
        above: Direction of the rule.

    Returns:
        The split maximising agreement (ties: the median candidate); None with fewer than two
        distinct sizes.
    """
    d = np.asarray(d, dtype=float)
    y = np.asarray(y, dtype=bool)
    if d.shape != y.shape or d.ndim != 1:
        raise ValueError(f"best_split: d and y must be (N,) arrays, got {d.shape} and {y.shape}")
    order = np.argsort(d, kind="stable")
    d, y = d[order], y[order]
    cuts = np.flatnonzero(np.diff(d) > 0)  # split after index i
    if cuts.size == 0:
        return None
    pos_below = np.cumsum(y)[cuts]
    n_below = cuts + 1
    neg_below = n_below - pos_below
    pos_tot, neg_tot = int(y.sum()), int((~y).sum())
    pos_above, neg_above = pos_tot - pos_below, neg_tot - neg_below
    right = (pos_above + neg_below) if above else (pos_below + neg_above)
    best = np.flatnonzero(right == right.max())
    k = int(best[(len(best) - 1) // 2])
    i = int(cuts[k])
    return Split(float((d[i] + d[i + 1]) / 2.0), float(d[i]), float(d[i + 1]),
                 float(right[k] / len(d)), (int(pos_below[k]), int(neg_below[k])),
                 (int(pos_above[k]), int(neg_above[k])))


def bootstrap_interval(
    d: np.ndarray, y: np.ndarray, /, *, above: bool, n_boot: int, seed: int
) -> tuple[float | None, float | None, int]:
    """95 % percentile interval of the :func:`best_split` threshold over trial resamples.

    Returns:
        (low, high, number of usable resamples); (None, None, 0) when none is usable.
    """
    rng = np.random.default_rng(seed)
    d, y = np.asarray(d, dtype=float), np.asarray(y, dtype=bool)
    out = []
    for _ in range(n_boot):
        idx = rng.integers(0, len(d), len(d))
        if y[idx].all() or not y[idx].any():
            continue
        s = best_split(d[idx], y[idx], above=above)
        if s is not None:
            out.append(s.threshold_d)
    if not out:
        return None, None, 0
    lo, hi = np.percentile(out, [2.5, 97.5])
    return float(lo), float(hi), len(out)
