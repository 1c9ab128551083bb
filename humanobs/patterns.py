"""Grasp-pattern classification from trial features (dissertation Sec. 2.2.2 and 3.2; DESIGN.md
"Grasp patterns").

The rules are transparent conditions on the features of :func:`humanobs.events.trial_features`
(distances in object diameters ``D``, angles in degrees); every threshold is a module constant.
In :data:`RULE_ORDER`:

* ``dam``: while the wrist stays still, both tip angles rotate (>= DAM_MIN_TIP_ROTATION_DEG)
  steadily (linear-fit R^2 >= DAM_MIN_R2); the object rises relative to the wrist
  (>= RISE_REL_WRIST_MIN_D), suddenly (its speed just after the onset is >= DAM_MIN_SPEED_RATIO
  times its creep speed before it) and with rotation (>= DAM_MIN_RISE_ROTATION_DEG);
* ``direct``: during the rise the object-wrist distance changes < DIRECT_MAX_DIST_CHANGE_D and the
  object turns < DIRECT_MAX_DTHETA_DEG: it moves rigidly with the wrist;
* ``rolling``: the object rises relative to the wrist (>= RISE_REL_WRIST_MIN_D) and turns
  > ROLLING_MIN_DTHETA_DEG;
* ``regrasping``: the object leaves the table with the tips (its motion relative to the tips'
  midpoint is <= REGRASP_MAX_TIPS_RATIO of its own motion), then is drawn toward the wrist by
  > REGRASP_MIN_DRAWN_D;
* ``sliding``: the object rises relative to the wrist, the fingertips stay near the table
  (<= SLIDING_MAX_TIP_HEIGHT_D) and it turns < SLIDING_MAX_DTHETA_DEG.

The thresholds named in DESIGN.md (0.15 D and 15 deg for direct, 20 deg for sliding, 45 deg for
rolling, 0.5 D for regrasping) are used as given; the others were set between the ranges the
patterns produce on the synthetic study (``bench/pattern_accuracy.py``), with margin on both sides.

:func:`classify` returns the first pattern, in the order of :data:`RULE_ORDER`, whose conditions
all hold. If none does (an ambiguous or failed trial) it returns the pattern with the largest share
of satisfied conditions (ties in :data:`RULE_ORDER`). :func:`explain` lists every condition with
its value, so a user can see why a pattern was (not) chosen.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass

from humanobs.exceptions import HumanobsError

PATTERNS: tuple[str, ...] = ("direct", "sliding", "rolling", "regrasping", "dam")
"""The grasp patterns (DESIGN.md)."""
RULE_ORDER: tuple[str, ...] = ("dam", "direct", "rolling", "regrasping", "sliding")
"""Order in which the rules are tried (most specific first)."""

DIRECT_MAX_DIST_CHANGE_D = 0.15
"""direct: largest object-wrist distance change during the rise [object diameters]."""
DIRECT_MAX_DTHETA_DEG = 15.0
"""direct: largest object rotation during the rise [deg]."""
SLIDING_MAX_DTHETA_DEG = 20.0
"""sliding: largest object rotation during the rise [deg]."""
SLIDING_MAX_TIP_HEIGHT_D = 0.35
"""sliding: fingertips' median height above the table during the rise [object diameters]."""
ROLLING_MIN_DTHETA_DEG = 45.0
"""rolling: least object rotation during the rise [deg]."""
RISE_REL_WRIST_MIN_D = 0.15
"""sliding/rolling/dam: least rise of the object relative to the wrist [object diameters]."""
REGRASP_MAX_TIPS_RATIO = 0.15
"""regrasping: largest object motion relative to the tips / object motion at lift-off."""
REGRASP_MIN_DRAWN_D = 0.5
"""regrasping: least approach of the object toward the wrist after lift-off [object diameters]."""
DAM_MIN_TIP_ROTATION_DEG = 15.0
"""dam: least rotation of each tip angle [deg]."""
DAM_MIN_R2 = 0.9
"""dam: least linear-fit R^2 of the tip-angle rotation (steadiness)."""
DAM_MIN_RISE_ROTATION_DEG = 10.0
"""dam: least object rotation during the rise ("suddenly rises with rotation") [deg]."""
DAM_MIN_SPEED_RATIO = 3.0
"""dam: least ratio of the object's speed after the onset to its creep speed before it."""


@dataclass(frozen=True)
class Condition:
    """One condition of a rule, evaluated on a trial's features.

    Attributes:
        text: What is checked, e.g. ``"|rise_dtheta_B_max_deg| < 15"``.
        value: The feature value (None when unknown: the condition fails).
        ok: Whether it holds.
    """

    text: str
    value: float | None
    ok: bool


def _num(features: Mapping[str, object], key: str) -> float | None:
    v = features.get(key)
    if v is None or isinstance(v, bool):
        return None
    try:
        f = float(v)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        raise HumanobsError(f"feature {key!r} must be a number or None, got {v!r}") from None
    return f if f == f else None


def _cond(features: Mapping[str, object], key: str, op: str, limit: float) -> Condition:
    v = _num(features, key)
    absolute = op.startswith("|")
    cmp = op.lstrip("|")
    tests: dict[str, Callable[[float, float], bool]] = {
        "<": lambda a, b: a < b, "<=": lambda a, b: a <= b,
        ">": lambda a, b: a > b, ">=": lambda a, b: a >= b,
    }
    text = f"|{key}| {cmp} {limit:g}" if absolute else f"{key} {cmp} {limit:g}"
    if v is None:
        return Condition(text, None, False)
    return Condition(text, v, tests[cmp](abs(v) if absolute else v, limit))


def explain(features: Mapping[str, object], /) -> dict[str, list[Condition]]:
    """Every rule's conditions evaluated on ``features``, keyed by pattern in :data:`RULE_ORDER`."""
    f = features
    rules = {
        "dam": [
            _cond(f, "tip_rotation_min_deg", ">=", DAM_MIN_TIP_ROTATION_DEG),
            _cond(f, "tip_rotation_r2", ">=", DAM_MIN_R2),
            _cond(f, "rise_dtheta_B_deg", "|>=", DAM_MIN_RISE_ROTATION_DEG),
            _cond(f, "rise_rel_wrist_D", ">=", RISE_REL_WRIST_MIN_D),
            _cond(f, "rise_speed_ratio", ">=", DAM_MIN_SPEED_RATIO),
        ],
        "regrasping": [
            _cond(f, "lift_with_tips_ratio", "<=", REGRASP_MAX_TIPS_RATIO),
            _cond(f, "drawn_toward_wrist_D", ">", REGRASP_MIN_DRAWN_D),
        ],
        "direct": [
            _cond(f, "rise_dist_change_D", "<", DIRECT_MAX_DIST_CHANGE_D),
            _cond(f, "rise_dtheta_B_max_deg", "|<", DIRECT_MAX_DTHETA_DEG),
        ],
        "rolling": [
            _cond(f, "rise_rel_wrist_D", ">=", RISE_REL_WRIST_MIN_D),
            _cond(f, "rise_dtheta_B_deg", "|>", ROLLING_MIN_DTHETA_DEG),
        ],
        "sliding": [
            _cond(f, "rise_rel_wrist_D", ">=", RISE_REL_WRIST_MIN_D),
            _cond(f, "rise_tip_height_D", "<=", SLIDING_MAX_TIP_HEIGHT_D),
            _cond(f, "rise_dtheta_B_max_deg", "|<", SLIDING_MAX_DTHETA_DEG),
        ],
    }
    return {name: rules[name] for name in RULE_ORDER}


def classify(features: Mapping[str, object], /) -> str:
    """The grasp pattern of a trial (one of :data:`PATTERNS`), by the rules of the module docstring.

    Args:
        features: Output of :func:`humanobs.events.trial_features` (missing keys count as unknown).

    Returns:
        The first pattern in :data:`RULE_ORDER` whose conditions all hold, else the one with the
        largest share of satisfied conditions.
    """
    rules = explain(features)
    for name in RULE_ORDER:
        if all(c.ok for c in rules[name]):
            return name
    share = {n: sum(c.ok for c in rules[n]) / len(rules[n]) for n in RULE_ORDER}
    return max(RULE_ORDER, key=lambda n: share[n])
