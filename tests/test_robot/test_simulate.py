"""Strategies, success judgement and run statuses on the simulated hand (short, deterministic)."""

import math

import mujoco
import numpy as np
import pytest

from robot.driver import HandDriver
from robot.exceptions import InvalidCommand, RenderError
from robot.mujoco_hand import MujocoHand
from robot.simulate import SimOptions, run_strategy, simulate
from robot.strategies.approach import ApproachParams, approach
from robot.strategies.base import PhaseLog, Strategy, normalised_torques_Nm
from robot.strategies.planar import ik_tip_fixed_distal, tip_position_ad
from robot.strategies.registry import make_strategy
from robot.success import OUTCOMES, judge
from transfer import Column, Hand, section_from_height

HAND = Hand()


def _col(shape="circle", h=32.0, mu=0.7):
    return Column.from_mu(section_from_height(shape, h), mu)


class Idle(Strategy):
    """Does nothing for a while (the object stays on the table)."""

    name = "idle"

    def run(self, driver: HandDriver, log: PhaseLog, /) -> None:
        with log.phase(driver, "idle"):
            driver.wait(0.3)


def test_ik_round_trips_through_forward_kinematics():
    f = HAND.fingers[0]
    for a, d, th in [(10.0, 70.0, 0.26), (-5.0, 40.0, 0.5), (30.0, 60.0, 0.0)]:
        q1, q2 = ik_tip_fixed_distal(f, a, d, theta_last_rad=th)
        assert tip_position_ad(f, np.array([q1, q2, th])) == pytest.approx((a, d), abs=1e-9)
    with pytest.raises(InvalidCommand, match="reach"):
        ik_tip_fixed_distal(f, 100.0, 100.0, theta_last_rad=0.0)


def test_normalised_torques_follow_fig_2_15():
    h = MujocoHand(HAND, _col())
    tau = normalised_torques_Nm(h, (2.0, 1.5), 0.04)
    mg = 0.04 * 9.81
    assert tau[0] == pytest.approx([2.0 * mg * 0.040, 1.5 * mg * 0.025, 1.5 * mg * 0.025])
    assert tau[1] == pytest.approx(tau[0] / 2)  # the two opposing fingers share


def test_approach_ends_with_the_fingertips_on_the_table():
    h = MujocoHand(HAND, _col(), time_limit_s=5.0)
    log = PhaseLog()
    out = approach(h, ApproachParams(32.0), log)
    assert out.touched_table and all(out.touched_object)
    assert [r.phase for r in log.records] == ["open", "descend", "follow"]
    assert out.table_z_mm == pytest.approx(0.0, abs=0.5)  # estimated from encoders + slider
    m, d = h.model, h.data
    for i, f in enumerate(HAND.fingers):
        bid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, f"f{i}_l2")
        tip = d.xpos[bid] + d.xmat[bid].reshape(3, 3) @ np.array([f.side * 0.025, 0, 0])
        assert tip[2] * 1e3 - HAND.r_tip_mm == pytest.approx(0.0, abs=1.0)
    # the fingertip reached the object: a link is in contact with it
    obj = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "object")
    touching = {
        int(c.geom1) if int(c.geom2) == obj else int(c.geom2)
        for c in d.contact[: d.ncon]
        if obj in (int(c.geom1), int(c.geom2))
    }
    names = {mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_GEOM, g) for g in touching}
    assert {"f0_l2", "f1_l2", "f2_l2"} <= names


def test_sliding_grasp_lifts_a_32mm_cylinder_but_only_scoops_it():
    """The simulated wedge scoops the object up on the distal links (held, I_b ~ 1) without the
    links enclosing it, which the envelope verdict rejects (docs/robot-reproduction.md)."""
    r = simulate(HAND, _col(), make_strategy("sliding", _col(), tau_norm=(2.0, 4.0)))
    assert r.status == "ok"
    assert r.lifted and r.held and not r.success and r.outcome == "fingertip"
    assert [p.phase for p in r.phases] == ["open", "descend", "follow", "grasp", "table_down"]
    assert r.object_xz_mm[1] > 16.0 + 20.0  # well above the (lowered) table


def test_rolling_grasp_envelops_a_32mm_cylinder():
    r = simulate(HAND, _col(), make_strategy("rolling", _col(), tau_norm=(2.0, 1.5)))
    assert r.status == "ok"
    assert r.success and r.outcome == "enveloped" and r.held and r.lifted
    assert r.I_b <= 1.6 and r.L_gap_mm < 32.0
    assert [p.phase for p in r.phases] == [
        "open", "descend", "follow", "roll", "grasp", "table_down"]


def test_weak_torques_do_not_count_as_success():
    r = simulate(HAND, _col(), make_strategy("sliding", _col(), tau_norm=(1.0, 1.0)))
    assert r.status == "ok" and not r.success
    assert r.outcome in ("fingertip", "dropped", "on_table")
    assert r.I_b > 1.6 or r.I_a > 1.0 or r.L_gap_mm >= 32.0


def test_direct_grasp_of_a_large_cylinder():
    col = _col("circle", 80.0, 0.7)
    r = simulate(HAND, col, make_strategy("direct", col))
    assert r.status == "ok" and r.success and r.outcome == "enveloped"
    assert "lift" in [p.phase for p in r.phases]


def test_object_left_on_the_table_is_on_table():
    h = MujocoHand(HAND, _col(), time_limit_s=2.0)
    r = run_strategy(h, Idle())
    assert r.status == "ok" and r.outcome == "on_table" and not r.success and not r.lifted
    assert judge(h).outcome in OUTCOMES


def test_identical_runs_are_bit_identical():
    col = _col("hexagon", 24.0, 0.4)
    runs = [
        simulate(HAND, col, make_strategy("sliding", col), options=SimOptions(max_sim_s=3.0))
        for _ in range(2)
    ]
    a, b = (r.to_dict() for r in runs)
    a.pop("wall_s")
    b.pop("wall_s")
    assert a == b


def test_diverging_run_reports_unstable():
    h = MujocoHand(HAND, _col(), time_limit_s=5.0)

    def poison(drv: MujocoHand) -> None:
        if drv.time_s() > 0.2:
            drv.data.qacc[:] = np.nan
            drv.data.qvel[:] = np.nan

    h.add_observer(poison)
    r = run_strategy(h, make_strategy("sliding", _col()))
    assert r.status == "unstable" and not r.success and r.outcome == "unknown"
    assert math.isnan(r.I_a)
    assert r.sim_time_s < 0.3


def test_too_short_time_limit_reports_timeout():
    r = simulate(HAND, _col(), make_strategy("sliding", _col()), options=SimOptions(max_sim_s=0.5))
    assert r.status == "timeout" and not r.success
    assert r.sim_time_s == pytest.approx(0.5)
    assert r.phases[-1].t_end_s == pytest.approx(0.5)


def test_invalid_strategy_parameters():
    col = _col()
    with pytest.raises(InvalidCommand, match="unknown strategy"):
        make_strategy("juggle", col)
    with pytest.raises(InvalidCommand, match="dam"):
        make_strategy("sliding", col, k_theta_Nm_per_rad=0.1)
    with pytest.raises(InvalidCommand, match="tau_norm|normalised"):
        make_strategy("sliding", col, tau_norm=(1.0, -2.0))
    with pytest.raises(InvalidCommand, match="k_theta"):
        make_strategy("dam", col, k_theta_Nm_per_rad=0.0)
    with pytest.raises(InvalidCommand, match="delta_theta_p"):
        make_strategy("dam", col, delta_theta_p_deg=500.0)
    with pytest.raises(InvalidCommand, match="max_sim_s"):
        SimOptions(max_sim_s=0.0)


def test_render_error_when_no_gl_backend(monkeypatch, tmp_path):
    def broken(*args, **kwargs):
        raise mujoco.FatalError("an OpenGL platform library has not been loaded")

    monkeypatch.setattr(mujoco, "Renderer", broken)
    with pytest.raises(RenderError, match="MUJOCO_GL"):
        simulate(HAND, _col(), Idle(), video_path=tmp_path / "run.mp4")
    assert not (tmp_path / "run.mp4").exists()
