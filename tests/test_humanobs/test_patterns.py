"""humanobs.patterns: the rules on hand-made feature sets (one per DESIGN.md definition)."""

from __future__ import annotations

import pytest

from humanobs import HumanobsError
from humanobs import patterns as P
from humanobs.patterns import PATTERNS, RULE_ORDER, classify, explain

# Features of a trial that satisfies no rule at all (object never lifted, hand idle).
NEUTRAL = {
    "tip_rotation_min_deg": 0.0, "tip_rotation_r2": None,
    "rise_rel_wrist_D": None, "rise_speed_ratio": None, "lift_with_tips_ratio": None,
    "drawn_toward_wrist_D": None, "rise_dist_change_D": None, "rise_dtheta_B_max_deg": None,
    "rise_dtheta_B_deg": None, "rise_tip_height_D": None,
}
TYPICAL = {
    "direct": {"rise_dist_change_D": 0.05, "rise_dtheta_B_max_deg": 3.0, "rise_dtheta_B_deg": 2.0,
               "rise_rel_wrist_D": 0.02, "lift_with_tips_ratio": 0.05, "drawn_toward_wrist_D": 0.03,
               "rise_tip_height_D": 0.9},
    "sliding": {"rise_rel_wrist_D": 0.8, "rise_tip_height_D": 0.05, "rise_dtheta_B_max_deg": 6.0,
                "rise_dtheta_B_deg": 5.0, "rise_dist_change_D": 0.8, "lift_with_tips_ratio": 1.0,
                "drawn_toward_wrist_D": 0.8},
    "rolling": {"rise_rel_wrist_D": 0.7, "rise_dtheta_B_deg": -70.0, "rise_dtheta_B_max_deg": 70.0,
                "rise_tip_height_D": 0.4, "rise_dist_change_D": 0.7, "lift_with_tips_ratio": 0.8,
                "drawn_toward_wrist_D": 0.7},
    "regrasping": {"lift_with_tips_ratio": 0.05, "drawn_toward_wrist_D": 0.9,
                   "rise_dist_change_D": 0.9, "rise_dtheta_B_max_deg": 2.0, "rise_rel_wrist_D": 0.9,
                   "rise_tip_height_D": 1.2, "rise_dtheta_B_deg": 1.0},
    "dam": {"tip_rotation_min_deg": 30.0, "tip_rotation_r2": 0.99, "rise_rel_wrist_D": 0.6,
            "rise_speed_ratio": 12.0, "rise_dtheta_B_max_deg": 25.0, "rise_dtheta_B_deg": 25.0,
            "rise_tip_height_D": 0.1, "rise_dist_change_D": 0.6, "lift_with_tips_ratio": 1.0,
            "drawn_toward_wrist_D": 0.6},
}


def test_patterns_tuple_and_rule_order_cover_each_other():
    assert PATTERNS == ("direct", "sliding", "rolling", "regrasping", "dam")
    assert sorted(RULE_ORDER) == sorted(PATTERNS)
    assert list(explain(NEUTRAL)) == list(RULE_ORDER)


@pytest.mark.parametrize("pattern", PATTERNS)
def test_typical_features_give_their_pattern(pattern):
    f = {**NEUTRAL, **TYPICAL[pattern]}
    assert classify(f) == pattern
    assert all(c.ok for c in explain(f)[pattern])


def test_direct_thresholds_are_the_design_values():
    base = {**NEUTRAL, **TYPICAL["direct"]}
    assert classify({**base, "rise_dist_change_D": P.DIRECT_MAX_DIST_CHANGE_D - 1e-6}) == "direct"
    assert classify({**base, "rise_dist_change_D": 0.16, "rise_rel_wrist_D": 0.16}) != "direct"
    assert not all(c.ok for c in explain({**base, "rise_dtheta_B_max_deg": -16.0})["direct"])
    assert (P.DIRECT_MAX_DIST_CHANGE_D, P.DIRECT_MAX_DTHETA_DEG) == (0.15, 15.0)
    assert (P.SLIDING_MAX_DTHETA_DEG, P.ROLLING_MIN_DTHETA_DEG, P.REGRASP_MIN_DRAWN_D) == (
        20.0, 45.0, 0.5)


def test_rotation_separates_sliding_from_rolling():
    base = {**NEUTRAL, **TYPICAL["sliding"]}
    assert classify(base) == "sliding"
    rolled = {**base, "rise_dtheta_B_deg": 50.0, "rise_dtheta_B_max_deg": 50.0}
    assert classify(rolled) == "rolling"


def test_regrasping_needs_both_tip_lift_and_draw():
    base = {**NEUTRAL, **TYPICAL["regrasping"]}
    assert classify({**base, "drawn_toward_wrist_D": 0.4}) != "regrasping"
    assert classify({**base, "lift_with_tips_ratio": 0.6}) != "regrasping"


def test_dam_needs_tip_rotation_with_still_wrist_steadiness_sudden_rise_and_rotation():
    # a DAM-like trial whose rotation during the rise is small enough for sliding too
    base = {**NEUTRAL, **TYPICAL["dam"], "rise_dtheta_B_max_deg": 12.0, "rise_dtheta_B_deg": 12.0}
    assert classify(base) == "dam"  # dam is tried before sliding
    assert classify({**base, "tip_rotation_min_deg": 5.0}) == "sliding"
    assert classify({**base, "tip_rotation_r2": 0.5}) == "sliding"
    assert classify({**base, "rise_speed_ratio": 1.2}) == "sliding"
    assert classify({**base, "rise_dtheta_B_max_deg": 5.0, "rise_dtheta_B_deg": -5.0}) == "sliding"
    # unknown rotation (object rim lost during the rise) leaves dam the best-supported pattern
    assert classify({**base, "rise_dtheta_B_max_deg": None, "rise_dtheta_B_deg": None}) == "dam"


def test_fallback_takes_the_rule_with_most_conditions_met_and_unknowns_fail():
    # No lift at all: every condition fails; the first pattern of RULE_ORDER is returned.
    assert classify(NEUTRAL) == RULE_ORDER[0]
    conds = explain(NEUTRAL)
    assert all(not c.ok for c in conds["direct"]) and conds["direct"][0].value is None
    # sliding 2/3 (rotation too large for sliding, too small for rolling) beats rolling 1/2.
    f = {**NEUTRAL, **TYPICAL["sliding"], "rise_dtheta_B_max_deg": 30.0, "rise_dtheta_B_deg": 30.0}
    assert classify(f) == "sliding"


def test_bad_feature_value_is_a_clear_error():
    with pytest.raises(HumanobsError, match="rise_dist_change_D"):
        classify({**NEUTRAL, "rise_dist_change_D": "abc"})


def test_rolling_is_tried_before_regrasping():
    # an object rolled up over the thumb also approaches the wrist; its large rotation decides
    rolled = {**NEUTRAL, **TYPICAL["rolling"], "lift_with_tips_ratio": 0.1}
    assert classify(rolled) == "rolling"
    assert all(c.ok for c in explain(rolled)["regrasping"])
