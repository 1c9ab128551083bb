"""What a simulated grasp's outcome means, in words (one vocabulary for the CLI and the report).

The outcome labels are :data:`robot.success.OUTCOMES` (``enveloped``, ``fingertip``, ``dropped``,
``on_table``) plus ``unknown`` for a run whose simulation diverged. The envelope indices I_a, I_b
and the fingertip gap L_gap describe the hand around the object, so they mean something only when
the object is held between the fingers (``enveloped`` or ``fingertip``); for ``dropped`` and
``on_table`` they measure the distance to an object lying elsewhere (I_a in the thousands) and are
shown as "—".

Examples:
    >>> outcome_line({"success": True, "outcome": "enveloped", "status": "ok"})
    'grasped (enveloped)'
    >>> outcome_line({"success": False, "outcome": "dropped", "status": "ok"})
    'failed (dropped): the object was lifted but fell out of the hand'
"""

from __future__ import annotations

import math
from typing import Any

#: Outcome label -> what it means.
OUTCOME_MEANING: dict[str, str] = {
    "enveloped": "held after the table was lowered, wrapped by the fingers (eq. 2.1 holds): "
                 "success",
    "fingertip": "held, but between the fingertips rather than enveloped (eq. 2.1 fails)",
    "dropped": "the object was lifted but fell out of the hand",
    "on_table": "the object never left the table",
    "unknown": "the simulation diverged, so the final state cannot be judged",
}

#: Run status -> what it means (a status other than ``ok`` is a failure whatever the outcome).
STATUS_MEANING: dict[str, str] = {
    "ok": "the strategy ran to its end",
    "timeout": "the simulated-time limit was reached before the strategy finished",
    "unstable": "the simulation diverged (non-finite state)",
    "error": "the run raised an error",
}

#: Outcomes for which I_a, I_b and L_gap describe a hand around the object.
HELD_OUTCOMES: frozenset[str] = frozenset({"enveloped", "fingertip"})

#: Short legend of the enveloping-grasp condition (dissertation eq. 2.1-2.3).
INDEX_LEGEND: dict[str, str] = {
    "I_a": "eq. 2.2: for each finger, the sum over its links of |H_object/2 - L_aij| / H_object "
           "(L_aij: distance from the object's centre p_B to link j); I_a is the largest over "
           "the fingers. 0 = every link touches a cylinder; success needs I_a <= I_ae of the "
           "shape and size.",
    "I_b": "eq. 2.3: L_b / (H_object/2), the distance from the palm to p_B relative to the "
           "object's half size; 1 = the object touches the palm; success needs I_b <= I_be.",
    "L_gap_mm": "the gap between the fingertips [mm]; success needs L_gap < H_object, so that "
                "the object cannot fall between them.",
}


def held(outcome: Any) -> bool:
    """True when I_a, I_b and L_gap mean something for this outcome."""
    return str(outcome) in HELD_OUTCOMES


def index_text(value: Any, outcome: Any, /, *, fmt: str = ".3g") -> str:
    """A cell showing I_a / I_b / L_gap: the number when the object is held, else
    ``"— (outcome)"``."""
    if not held(outcome):
        return f"— ({outcome})" if isinstance(outcome, str) and outcome else "—"
    try:
        v = float(value)
    except (TypeError, ValueError):
        return "—"
    return format(v, fmt) if math.isfinite(v) else "—"


def outcome_line(result: dict[str, Any], /) -> str:
    """``"grasped (enveloped)"`` or ``"failed (<label>): <what it means>"`` for a result dict
    (keys ``success``, ``outcome``, ``status``)."""
    outcome = str(result.get("outcome") or "unknown")
    status = str(result.get("status") or "ok")
    if result.get("success"):
        return f"grasped ({outcome})"
    if status != "ok":
        return f"failed ({status}): {STATUS_MEANING.get(status, status)}; final state {outcome}"
    return f"failed ({outcome}): {OUTCOME_MEANING.get(outcome, outcome)}"
