"""Regrasping-based grasp (Fig. 2.18) on a column smaller than the fingertip."""

import pytest

from robot.exceptions import InvalidCommand
from robot.mujoco_hand import MujocoHand
from robot.simulate import run_strategy
from robot.strategies.approach import ApproachParams
from robot.strategies.base import PhaseLog
from robot.strategies.regrasping import RegraspingGrasp, RegraspParams, move_tips, tip_ad
from transfer import Column, Hand, section_from_height

HAND = Hand()


def test_move_tips_follows_the_commanded_line():
    h = MujocoHand(HAND, Column.from_mu(section_from_height("circle", 20.0), 0.5), time_limit_s=5)
    from robot.strategies.approach import open_fingers

    open_fingers(h, ApproachParams(20.0))
    h.wait(1.0)
    a, d = tip_ad(h, 0)
    hit = move_tips(h, {0: (a + 10.0, d - 5.0)}, speed_mm_per_s=40.0)
    assert hit == {0: False}
    assert tip_ad(h, 0) == pytest.approx((a + 10.0, d - 5.0), abs=0.3)


@pytest.mark.parametrize("rolling", [False, True])
def test_regrasping_picks_the_object_up_then_puts_it_on_the_hooking_finger(rolling):
    col = Column.from_mu(section_from_height("circle", 8.0), 0.4 if not rolling else 1.2)
    h = MujocoHand(HAND, col, time_limit_s=20.0)
    r = run_strategy(h, RegraspingGrasp(ApproachParams(8.0), rolling=rolling))
    assert r.status == "ok"
    names = [p.phase for p in r.phases]
    expected = ["open", "descend", "follow", "pick_up", "hook", "release", "swing", "insert"]
    expected += (["rolling"] if rolling else []) + ["grasp", "table_down"]
    assert names == expected
    assert r.notes["pick_up_held"] and r.lifted  # the two-finger pick-up lifted it off the table


def test_bad_parameters_are_rejected():
    with pytest.raises(InvalidCommand, match="hook_fraction"):
        RegraspParams(hook_fraction=2.0)
    assert RegraspingGrasp(ApproachParams(8.0), rolling=True).label == "regrasping_rolling"
    log = PhaseLog()
    assert log.records == []
