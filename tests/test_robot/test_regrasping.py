"""Regrasping-based grasp (Fig. 2.18) on columns of group C (H below ~ D_tip .. 2 D_tip)."""

import pytest

from robot.exceptions import InvalidCommand
from robot.mujoco_hand import MujocoHand
from robot.simulate import run_strategy
from robot.strategies.approach import ApproachParams
from robot.strategies.base import PhaseLog
from robot.strategies.regrasping import RegraspingGrasp, RegraspParams
from robot.strategies.tips import move_tips, tip_ad
from transfer import Column, Hand, section_from_height

HAND = Hand()
PHASES = ["open", "descend", "follow", "pick_up", "hook", "release", "swing", "insert"]


def test_move_tips_follows_the_commanded_line():
    h = MujocoHand(HAND, Column.from_mu(section_from_height("circle", 20.0), 0.5), time_limit_s=5)
    from robot.strategies.approach import open_fingers

    open_fingers(h, ApproachParams(20.0))
    h.wait(1.0)
    a, d = tip_ad(h, 0)
    hit = move_tips(h, {0: (a + 10.0, d - 5.0)}, speed_mm_per_s=40.0)
    assert hit == {0: False}
    assert tip_ad(h, 0) == pytest.approx((a + 10.0, d - 5.0), abs=0.3)


def test_c1_regrasp_envelops_a_16mm_paper_cylinder():
    col = Column.from_mu(section_from_height("circle", 16.0), 0.4)
    h = MujocoHand(HAND, col, time_limit_s=20.0)
    r = run_strategy(h, RegraspingGrasp(ApproachParams(16.0)))
    assert [p.phase for p in r.phases] == PHASES + ["grasp", "table_down"]
    assert r.notes["pick_up_held"]
    assert "pick_up" in r.lifted_in  # the pinch itself detached the object from the table
    assert r.success, (r.outcome, r.I_a, r.I_b)
    assert abs(r.object_xz_mm[0]) < 3.0  # balanced pinch: no sideways push, no twist


def test_c2_palm_carry_brings_the_rubber_cylinder_to_the_palm():
    # Under mu 1.2 the object cannot slide up the links: without the palm carry (and with the
    # Group-B2 rolling motion) it stayed stuck on them 5-18 mm below the palm, I_b 2.5-4.6. The
    # palm carry brings the palm down to it (stopped by the palm ON/OFF sensor), so the final
    # grasp starts and ends with the object against the palm.
    col = Column.from_mu(section_from_height("circle", 8.0), 1.2)
    h = MujocoHand(HAND, col, time_limit_s=20.0)
    r = run_strategy(h, RegraspingGrasp(ApproachParams(8.0), rolling=True))
    assert r.status == "ok"
    assert [p.phase for p in r.phases] == PHASES + [
        "palm_descent", "cage_lift", "grasp", "table_down"]
    assert r.notes["pick_up_held"] and r.notes["palm_carry"] and r.held
    assert r.notes["palm_contact_after_grasp"]
    assert r.I_b <= 1.6, r.I_b  # at the palm (I_b 2.53 with the rolling motion)


def test_hexagon_resting_on_the_tips_counts_as_held():
    # A hexagon's corners lie at mid-height, above the fingertip centres (r_tip = 5 mm above the
    # table): its lower faces lean 30 deg, tan 30 = 0.58 > mu 0.4, so it wedges up out of the
    # squeeze and rests on the tips, loading them with only ~0.01 N m. The former 0.02 N m pinch
    # threshold called that a drop and stopped with the object 55 mm up (I_b 4.3).
    col = Column.from_mu(section_from_height("hexagon", 16.0), 0.4)
    h = MujocoHand(HAND, col, time_limit_s=20.0)
    r = run_strategy(h, RegraspingGrasp(ApproachParams(16.0)))
    assert r.notes["pick_up_held"]
    assert [p.phase for p in r.phases] == PHASES + ["grasp", "table_down"]
    assert r.held and r.notes["palm_contact_after_grasp"]
    assert r.I_b <= 1.2, r.I_b  # at the palm


def test_pinched_paper_triangle_is_not_lifted_and_the_check_says_so():
    # A triangle's faces lean 30 deg from the vertical: the pinch presses it into the table and
    # friction (mu 0.4 < tan 30 deg) cannot lift it, so the settled tips carry no load.
    col = Column.from_mu(section_from_height("triangle", 12.0), 0.4)
    h = MujocoHand(HAND, col, time_limit_s=20.0)
    r = run_strategy(h, RegraspingGrasp(ApproachParams(12.0)))
    assert r.notes["pick_up_held"] is False
    assert [p.phase for p in r.phases][-1] == "pick_up"
    assert not r.lifted


def test_bad_parameters_are_rejected():
    with pytest.raises(InvalidCommand, match="hook_deg"):
        RegraspParams(hook_deg=120.0)
    with pytest.raises(InvalidCommand, match="carry_depth_mm"):
        RegraspParams(carry_depth_mm=0.0)
    with pytest.raises(InvalidCommand, match="hold_torque_Nm"):
        RegraspParams(hold_torque_Nm=-1.0)
    with pytest.raises(InvalidCommand, match="c2_lift"):
        RegraspingGrasp(ApproachParams(8.0), rolling=True, c2_lift="slide")
    assert RegraspingGrasp(ApproachParams(8.0), rolling=True).label == "regrasping_rolling"
    log = PhaseLog()
    assert log.records == []
