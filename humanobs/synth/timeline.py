"""Motion timelines: a sequence of phases, each mapping its normalised time u in [0, 1] to states.

A state is one row of :data:`STATE_FIELDS` (task-space targets of the hand and the object pose);
the inverse kinematics in :mod:`humanobs.synth.motion` turns it into joint angles. A phase starts
where the previous one ended (checked when it is added), so the motion is continuous.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

STATE_FIELDS: tuple[str, ...] = (
    "wx", "wy", "psi",          # wrist position [mm], hand orientation [deg]
    "ix", "iy", "ia",           # index tip position [mm], distal-link direction (CCW) [deg]
    "tx", "ty", "ta",           # thumb tip position [mm], distal-link direction (CCW) [deg]
    "cx", "cy", "th",           # object centroid [mm], object rotation (CCW) [deg]
)
IDX = {name: k for k, name in enumerate(STATE_FIELDS)}
N_STATE = len(STATE_FIELDS)

PhaseFn = Callable[[np.ndarray], np.ndarray]
"""u (n,) in [0, 1] -> states (n, N_STATE)."""


def min_jerk(u: np.ndarray) -> np.ndarray:
    """Minimum-jerk profile 10u^3 - 15u^4 + 6u^5 (zero velocity and acceleration at both ends)."""
    u = np.clip(u, 0.0, 1.0)
    return u**3 * (10.0 + u * (-15.0 + 6.0 * u))


def burst(u: np.ndarray) -> np.ndarray:
    """Sudden-onset profile 1 - (1 - u)^3: velocity 3 at u = 0 (a jump), smooth stop at u = 1."""
    u = np.clip(u, 0.0, 1.0)
    return 1.0 - (1.0 - u) ** 3


def steady(u: np.ndarray, *, edge: float = 0.12) -> np.ndarray:
    """Constant-velocity ramp from 0 to 1 with smooth (quadratic-velocity) start and stop."""
    u = np.clip(u, 0.0, 1.0)
    e = edge
    v = 1.0 / (1.0 - e)  # plateau velocity so that the area is 1
    out = np.where(
        u < e, v * u**2 / (2 * e),
        np.where(u > 1 - e, 1.0 - v * (1 - u) ** 2 / (2 * e), v * (u - e / 2)),
    )
    return out


def blend_fn(start: np.ndarray, end: np.ndarray,
             profile: Callable[[np.ndarray], np.ndarray] = min_jerk) -> PhaseFn:
    """Phase moving every state field from ``start`` to ``end`` along ``profile``."""
    start = np.asarray(start, dtype=float)
    end = np.asarray(end, dtype=float)

    def fn(u: np.ndarray) -> np.ndarray:
        p = profile(np.asarray(u, dtype=float))[:, None]
        return start[None] + p * (end - start)[None]

    return fn


@dataclass(frozen=True)
class Phase:
    """One phase of the motion.

    Attributes:
        name: Label (written to events.json).
        duration_s: Nominal duration [s] (before the trial's uniform time scaling).
        fn: u in [0, 1] -> states.
    """

    name: str
    duration_s: float
    fn: PhaseFn


@dataclass
class Timeline:
    """Builder and evaluator of a sequence of phases."""

    start: np.ndarray
    phases: list[Phase] = field(default_factory=list)

    @property
    def state(self) -> np.ndarray:
        """State at the end of the last phase (N_STATE,)."""
        if not self.phases:
            return np.array(self.start, dtype=float)
        return self.phases[-1].fn(np.array([1.0]))[0]

    def add(self, name: str, duration_s: float, fn: PhaseFn) -> None:
        """Append a phase; it must start at the current end state."""
        if duration_s <= 0:
            raise ValueError(f"phase {name!r}: duration must be > 0, got {duration_s}")
        first = fn(np.array([0.0]))[0]
        gap = np.abs(first - self.state)
        if gap.max() > 1e-6:
            bad = STATE_FIELDS[int(np.argmax(gap))]
            raise ValueError(f"phase {name!r} does not start at the current state ({bad} jumps)")
        self.phases.append(Phase(name, float(duration_s), fn))

    def blend(self, name: str, duration_s: float, end: np.ndarray,
              profile: Callable[[np.ndarray], np.ndarray] = min_jerk) -> None:
        """Append a phase moving linearly (in ``profile`` time) to the state ``end``."""
        self.add(name, duration_s, blend_fn(self.state, end, profile))

    def hold(self, name: str, duration_s: float) -> None:
        """Append a still phase."""
        self.blend(name, duration_s, self.state)

    @property
    def nominal_duration_s(self) -> float:
        """Sum of the nominal phase durations [s]."""
        return sum(p.duration_s for p in self.phases)

    def boundaries(self, factor: float) -> list[tuple[str, float, float]]:
        """(name, start, end) of each phase with every duration multiplied by ``factor`` [s]."""
        out = []
        t = 0.0
        for p in self.phases:
            out.append((p.name, t, t + p.duration_s * factor))
            t += p.duration_s * factor
        return out

    def evaluate(self, times_s: np.ndarray, factor: float) -> np.ndarray:
        """States (T, N_STATE) at ``times_s`` with durations scaled by ``factor``; times after the
        end give the final state."""
        times_s = np.asarray(times_s, dtype=float)
        out = np.empty((len(times_s), N_STATE))
        out[:] = self.state
        for phase, (_name, t0, t1) in zip(self.phases, self.boundaries(factor), strict=True):
            sel = (times_s >= t0) & (times_s < t1)
            if sel.any():
                out[sel] = phase.fn((times_s[sel] - t0) / (t1 - t0))
        return out
