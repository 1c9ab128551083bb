"""The words for outcome labels: every label the judgement can return is explained, and the
envelope indices are hidden exactly when the object is not between the fingers."""

from __future__ import annotations

import doctest

import scalegrasp.outcomes as outcomes
from robot.success import OUTCOMES
from scalegrasp.outcomes import OUTCOME_MEANING, index_text, outcome_line


def test_every_outcome_of_the_judgement_is_explained():
    assert set(OUTCOMES) <= set(OUTCOME_MEANING)
    assert set(outcomes.HELD_OUTCOMES) <= set(OUTCOMES)


def test_indices_show_only_for_a_held_object():
    assert index_text(0.3216, "enveloped") == "0.322"
    assert index_text(0.9, "fingertip", fmt=".2f") == "0.90"
    assert index_text(21711.5, "dropped") == "— (dropped)"
    assert index_text(2.0, "on_table") == "— (on_table)"
    assert index_text(float("nan"), "enveloped") == "—"
    assert index_text(None, None) == "—"


def test_summary_words_for_success_failure_and_timeout():
    assert outcome_line({"success": True, "outcome": "enveloped", "status": "ok"}) == \
        "grasped (enveloped)"
    assert outcome_line({"success": False, "outcome": "fingertip", "status": "ok"}) == \
        f"failed (fingertip): {OUTCOME_MEANING['fingertip']}"
    line = outcome_line({"success": False, "outcome": "on_table", "status": "timeout"})
    assert line.startswith("failed (timeout): the simulated-time limit") and "on_table" in line
    assert doctest.testmod(outcomes).failed == 0
