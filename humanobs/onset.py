"""Sub-frame onset of a sudden rise: breakpoint of a continuous creep/rise model (T_a, Sec. 3.2)."""

from __future__ import annotations

import math

import numpy as np

from humanobs.exceptions import HumanobsError

TA_MIN_SEGMENT_FRAMES = 3
"""T_a: fewest frames used before the breakpoint."""
TA_MIN_POST_FRAMES = 6
"""T_a: fewest frames used after it (more than the 4 parameters of the rise part)."""
TA_STEP_FRAMES = 0.05
"""T_a: grid step of the breakpoint refinement [frames] (the result is sub-frame)."""


def fit_onset(t: np.ndarray, y: np.ndarray, /, *, gap_frames: int = 0) -> tuple[float, float]:
    """Breakpoint of a continuous creep/rise model fitted by least squares.

    Model: ``y = c + a (t - tau)`` before ``tau`` and ``c + (a + b) u + q u^2 + k u^3`` with
    ``u = t - tau`` after it (continuous: a slope change, then any smooth rise profile); ``tau`` is
    searched on a grid of whole frames, then refined in :data:`TA_STEP_FRAMES` steps. Samples
    within ``gap_frames`` of ``tau`` are left out of the fit: a zero-phase Butterworth filter of
    order >= 2 passes polynomials up to degree 3 unchanged and only rounds the corner itself, so
    leaving out the corner makes the breakpoint insensitive to such filtering. At least
    :data:`TA_MIN_SEGMENT_FRAMES` samples are used before the breakpoint and
    :data:`TA_MIN_POST_FRAMES` after it.

    Args:
        t: (N,) times [s], evenly spaced.
        y: (N,) signal (e.g. pB_y [mm]).
        gap_frames: Half-width of the left-out corner [frames].

    Returns:
        (tau [s], residual RMS of the used samples [unit of y]).

    Raises:
        HumanobsError: Too few samples for the model.
    """
    dt = float(np.median(np.diff(t)))
    lo = t[0] + (TA_MIN_SEGMENT_FRAMES - 1 + gap_frames) * dt
    hi = t[-1] - (TA_MIN_POST_FRAMES - 1 + gap_frames) * dt
    if hi < lo:
        raise HumanobsError(f"fit_onset: {len(t)} samples are too few for the creep/rise model")

    def msr(taus: np.ndarray) -> np.ndarray:
        """Mean squared residual of the model for every breakpoint in ``taus`` (K,) -> (K,).

        All K least-squares fits are solved at once by batched QR; samples left out of a fit get
        zero rows (which do not change its solution) and are not counted in its mean.
        """
        u = t[None, :] - taus[:, None]  # (K, N)
        if gap_frames:
            use = np.abs(u) > (gap_frames - 1e-9) * dt
        else:
            use = np.ones(u.shape, dtype=bool)
        a = np.maximum(u, 0.0)
        mat = np.stack([np.ones_like(u), u, a, a**2, a**3], axis=2) * use[:, :, None]  # (K, N, 5)
        rhs = np.where(use, y[None, :], 0.0)  # (K, N)
        q, r = np.linalg.qr(mat)  # (K, N, 5), (K, 5, 5)
        coef = np.linalg.solve(r, np.einsum("knj,kn->kj", q, rhs)[:, :, None])[:, :, 0]
        res = np.einsum("knj,kj->kn", mat, coef) - rhs
        return np.sum(res**2, axis=1) / np.sum(use, axis=1)

    # coarse search in whole frames, then TA_STEP_FRAMES steps within +-1.5 frames of the best
    coarse = np.arange(lo, hi + 1e-12, dt)
    c_best = coarse[int(np.argmin(msr(coarse)))]
    fine = np.arange(max(lo, c_best - 1.5 * dt), min(hi, c_best + 1.5 * dt) + 1e-12,
                     TA_STEP_FRAMES * dt)
    errs = msr(fine)
    k = int(np.argmin(errs))
    return float(fine[k]), math.sqrt(float(errs[k]))
