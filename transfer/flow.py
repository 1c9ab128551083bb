"""The strategy flow diagram (dissertation Sec. 2.3.6, Fig. 2.21) as an executable state machine.

Input is what the hand measured: ``H_object`` from the palm sensor (so ``d_robot ~ pi H / L_r``),
the widths ``W_f`` (bottom) and ``W_t`` (a bit higher), and the outcome of the last attempt
(success / object still on the table / object in the hand). Output is the next strategy, following
Easier-Strategy-Comes-First:

* block I (``d ~ >= 1``): direct grasp; if it fails and ``W_f >= W_t`` (triangle or rectangle):
  direct grasp with rotating motion. Failure -> block II ("the object is small for the direct
  grasp").
* block II (``pi D_tip / L_r <= d < 1``): sliding; on failure ``W_f < W_t`` -> rolling (the friction
  must be large), ``W_f >= W_t`` -> sliding with rotating motion. Both fail -> block I or III by
  size: I when ``d >= block_ii_split`` (default the midpoint between the two boundaries), else III.
* block III (``d < pi D_tip / L_r``): regrasping; failure with the object in the hand -> regrasping
  with rolling motion (friction too large to slide to the palm); object still on the table ->
  regrasping with rotating motion (triangular or rectangular); all fail -> block II.

Every block is entered at most once and no strategy is repeated, so the machine stops after at most
8 attempts: it gives up when every applicable strategy has failed. The trace is a list of frozen
:class:`Step` records.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, replace
from enum import StrEnum

from transfer.exceptions import InvalidParameter
from transfer.geometry import round_bottom
from transfer.hand import Hand

STRATEGY_BLOCK: dict[str, str] = {
    "direct": "I",
    "direct_rotating": "I",
    "sliding": "II",
    "rolling": "II",
    "sliding_rotating": "II",
    "regrasping": "III",
    "regrasping_rolling": "III",
    "regrasping_rotating": "III",
}
STRATEGIES: tuple[str, ...] = tuple(STRATEGY_BLOCK)
BLOCK_ENTRY: dict[str, str] = {"I": "direct", "II": "sliding", "III": "regrasping"}


class Outcome(StrEnum):
    """Result of one attempt, as the hand's sensors judge it."""

    SUCCESS = "success"
    ON_TABLE = "on_table"
    IN_HAND = "in_hand"


@dataclass(frozen=True)
class Measurement:
    """What the hand knows before choosing (any field may be None when not measured (yet)).

    Attributes:
        h_object_mm: Object height from the palm sensor [mm] (needed for the first choice).
        w_f_mm: Width at the bottom [mm].
        w_t_mm: Width a bit higher [mm].
        outcome: Result of the last attempt (None before the first attempt).
    """

    h_object_mm: float | None = None
    w_f_mm: float | None = None
    w_t_mm: float | None = None
    outcome: Outcome | None = None

    def __post_init__(self) -> None:
        for name in ("h_object_mm", "w_f_mm", "w_t_mm"):
            v = getattr(self, name)
            if v is not None and not (math.isfinite(v) and v >= 0):
                raise InvalidParameter(f"`{name}` must be a non-negative number [mm], got {v!r}")
        if self.h_object_mm is not None and self.h_object_mm <= 0:
            raise InvalidParameter(f"`h_object_mm` must be positive, got {self.h_object_mm!r}")
        if self.outcome is not None and not isinstance(self.outcome, Outcome):
            object.__setattr__(self, "outcome", Outcome(self.outcome))


@dataclass(frozen=True)
class Step:
    """One decision of the flow diagram.

    Attributes:
        strategy: The strategy to try next (None when finished).
        block: "I", "II" or "III" (the block of ``strategy``, or of the last one when finished).
        reason: Why, with the numbers.
        done: True when the flow has finished (success or gave up).
        success: True/False when done, None otherwise.
    """

    strategy: str | None
    block: str | None
    reason: str
    done: bool = False
    success: bool | None = None

    def to_dict(self) -> dict[str, object]:
        return {"strategy": self.strategy, "block": self.block, "reason": self.reason,
                "done": self.done, "success": self.success}


@dataclass(frozen=True)
class FlowState:
    """Immutable state: what is known and what was tried."""

    l_r_mm: float
    d_tip_mm: float
    block_ii_split: float
    h_object_mm: float | None = None
    w_f_mm: float | None = None
    w_t_mm: float | None = None
    tried: tuple[str, ...] = ()
    blocks_done: tuple[str, ...] = ()
    finished: bool = False

    @property
    def d_estimate(self) -> float | None:
        """pi H_object / L_r (Sec. 2.3.6)."""
        return None if self.h_object_mm is None else math.pi * self.h_object_mm / self.l_r_mm

    @property
    def d_tip_boundary(self) -> float:
        return math.pi * self.d_tip_mm / self.l_r_mm


def start(hand: Hand, /, *, block_ii_split: float | None = None) -> FlowState:
    """Initial state for ``hand``; ``block_ii_split`` defaults to ``(pi D_tip / L_r + 1) / 2``."""
    b = math.pi * hand.d_tip_mm / hand.l_r_mm
    split = (b + 1.0) / 2.0 if block_ii_split is None else float(block_ii_split)
    if not b <= split <= 1.0:
        raise InvalidParameter(f"`block_ii_split` must be in [{b:.3f}, 1.0], got {split!r}")
    return FlowState(hand.l_r_mm, hand.d_tip_mm, split)


def _merge(state: FlowState, m: Measurement) -> FlowState:
    return replace(
        state,
        h_object_mm=m.h_object_mm if m.h_object_mm is not None else state.h_object_mm,
        w_f_mm=m.w_f_mm if m.w_f_mm is not None else state.w_f_mm,
        w_t_mm=m.w_t_mm if m.w_t_mm is not None else state.w_t_mm,
    )


def _round(state: FlowState, why: str) -> bool:
    if state.w_f_mm is None or state.w_t_mm is None:
        raise InvalidParameter(f"W_f and W_t are needed {why}; measure them and pass them in")
    return round_bottom(state.w_f_mm, state.w_t_mm)


def _widths(state: FlowState) -> str:
    return f"W_f = {state.w_f_mm:.1f} mm, W_t = {state.w_t_mm:.1f} mm"


def _in_block(state: FlowState, last: str, outcome: Outcome) -> tuple[str | None, str]:
    """Next untried strategy inside the block of ``last`` after it failed with ``outcome``."""
    cand: str | None = None
    why = ""
    if last == "direct":
        if not _round(state, "after a failed direct grasp"):
            cand, why = "direct_rotating", f"{_widths(state)}: W_f >= W_t, triangle or rectangle"
    elif last == "sliding":
        if _round(state, "after a failed sliding based grasp"):
            cand, why = "rolling", f"{_widths(state)}: W_f < W_t, so the friction must be large"
        else:
            cand, why = "sliding_rotating", f"{_widths(state)}: W_f >= W_t, triangle or rectangle"
    elif last == "regrasping":
        if outcome is Outcome.IN_HAND:
            cand, why = "regrasping_rolling", "object in the hand: friction too large to slide"
        else:
            cand, why = "regrasping_rotating", "object still on the table: triangle or rectangle"
    elif last == "regrasping_rolling" and outcome is Outcome.ON_TABLE:
        cand, why = "regrasping_rotating", "object still on the table: triangle or rectangle"
    elif last == "regrasping_rotating" and outcome is Outcome.IN_HAND:
        cand, why = "regrasping_rolling", "object in the hand: friction too large to slide"
    if cand is not None and cand in state.tried:
        return None, ""
    return cand, why


def _block_order_after(state: FlowState, block: str) -> list[str]:
    d = state.d_estimate
    assert d is not None
    if block == "I":
        order = ["II", "III"]
    elif block == "II":
        order = ["I", "III"] if d >= state.block_ii_split else ["III", "I"]
    else:
        order = ["II", "I"]
    return [b for b in order if b not in state.blocks_done]


def _decide(state: FlowState, m: Measurement) -> tuple[Step, FlowState]:
    if state.finished:
        raise InvalidParameter("the flow diagram has already finished; start a new one")
    state = _merge(state, m)
    if not state.tried:
        d = state.d_estimate
        if d is None:
            raise InvalidParameter("`h_object_mm` (palm sensor) is needed for the first choice")
        b = state.d_tip_boundary
        block = "I" if d >= 1.0 else ("II" if d >= b else "III")
        strat = BLOCK_ENTRY[block]
        why = f"d_robot ~ pi H / L_r = {d:.3f} (boundaries {b:.3f}, 1.0): block {block}"
        return Step(strat, block, why), replace(state, tried=(strat,))
    last = state.tried[-1]
    block = STRATEGY_BLOCK[last]
    if m.outcome is None:
        raise InvalidParameter(f"the outcome of {last!r} is needed to choose the next strategy")
    if m.outcome is Outcome.SUCCESS:
        step = Step(None, block, f"{last} succeeded", done=True, success=True)
        return step, replace(state, finished=True)
    cand, why = _in_block(state, last, m.outcome)
    if cand is not None:
        step = Step(cand, block, f"{last} failed ({m.outcome.value}); {why}")
        return step, replace(state, tried=state.tried + (cand,))
    done = state.blocks_done + (block,)
    state = replace(state, blocks_done=done)
    for nxt in _block_order_after(state, block):
        strat = BLOCK_ENTRY[nxt]
        if strat in state.tried:
            continue
        why = f"{last} failed ({m.outcome.value}); block {block} exhausted -> block {nxt}"
        if block == "I":
            why += " (the object is too small for the direct grasp)"
        elif block == "II":
            why += f" (d_robot ~ {state.d_estimate:.3f}, split {state.block_ii_split:.3f})"
        return Step(strat, nxt, why), replace(state, tried=state.tried + (strat,))
    step = Step(
        None, block, f"{last} failed ({m.outcome.value}); all applicable strategies failed: "
        f"{', '.join(state.tried)}", done=True, success=False,
    )
    return step, replace(state, finished=True)


def next_strategy(state: FlowState, measurement: Measurement, /) -> Step:
    """The next step from ``state`` given the latest ``measurement`` (pure)."""
    return _decide(state, measurement)[0]


def advance(state: FlowState, measurement: Measurement, /) -> tuple[FlowState, Step]:
    """Like :func:`next_strategy`, also returning the updated state."""
    step, new = _decide(state, measurement)
    return new, step


class FlowDiagram:
    """Stateful wrapper: feed measurements, read steps; ``trace`` keeps every step."""

    def __init__(self, hand: Hand, /, *, block_ii_split: float | None = None) -> None:
        self.state = start(hand, block_ii_split=block_ii_split)
        self.trace: list[Step] = []

    @property
    def done(self) -> bool:
        return self.state.finished

    def step(self, measurement: Measurement, /) -> Step:
        self.state, step = advance(self.state, measurement)
        self.trace.append(step)
        return step

    def run(self, first: Measurement, attempt: Callable[[str], Measurement], /) -> list[Step]:
        """Run to the end: ``attempt(strategy)`` executes a strategy and returns a Measurement."""
        step = self.step(first)
        while not step.done:
            assert step.strategy is not None
            step = self.step(attempt(step.strategy))
        return self.trace
