"""The strategy-flow-diagram executor on the simulated hand."""

import numpy as np
import pytest

from robot.driver import HandDriver
from robot.exceptions import InvalidCommand
from robot.mujoco_hand import MujocoHand
from robot.strategies.approach import ApproachParams
from robot.strategies.base import PhaseLog, Strategy
from robot.strategies.flow_executor import ExecutorOptions, measure_height, run_flow
from robot.strategies.ggs_executor import StrategyKit
from robot.success import judge, object_pose
from transfer import Column, Hand, section_from_height

HAND = Hand()


class Idle(Strategy):
    name = "idle"

    def run(self, driver: HandDriver, log: PhaseLog, /) -> None:
        with log.phase(driver, "idle"):
            driver.wait(0.05)


def test_palm_measurement_gives_the_object_height():
    for shape, h in (("circle", 32.0), ("rectangle", 24.0)):
        d = MujocoHand(HAND, Column.from_mu(section_from_height(shape, h), 0.5), time_limit_s=10)
        z0 = d.hand_z_mm()
        assert measure_height(d, PhaseLog()) == pytest.approx(h, abs=0.6)
        assert d.hand_z_mm() == pytest.approx(z0, abs=0.5)


def test_scripted_failures_walk_the_flow_diagram_in_order():
    d = MujocoHand(HAND, Column.from_mu(section_from_height("rectangle", 32.0), 0.5),
                   time_limit_s=60)
    made = []

    def factory(name, h):
        made.append((name, h))
        return Idle()

    res = run_flow(d, factory, lambda drv: False, h_object_mm=32.0, widths_mm=(32.0, 32.0))
    order = ["sliding", "sliding_rotating", "regrasping", "regrasping_rotating", "direct",
             "direct_rotating"]
    assert res.strategies == tuple(order) and [m[0] for m in made] == order
    assert all(a.outcome == "on_table" for a in res.attempts)
    assert not res.success and res.trace[-1]["done"] and res.trace[-1]["success"] is False
    assert "block II exhausted -> block III" in res.trace[2]["reason"]
    assert sum(p.phase == "put_back" for p in res.phases) == len(order)


def test_the_flow_stops_at_the_first_success():
    d = MujocoHand(HAND, Column.from_mu(section_from_height("circle", 32.0), 0.5), time_limit_s=30)
    calls = iter([False, True])
    res = run_flow(d, lambda n, h: Idle(), lambda drv: next(calls), h_object_mm=32.0,
                   widths_mm=(25.0, 31.0))
    assert res.strategies == ("sliding", "rolling") and res.success
    assert res.trace[1]["reason"].startswith("sliding failed (on_table)")
    assert res.trace[-1] == {"strategy": None, "block": "II", "reason": "rolling succeeded",
                             "done": True, "success": True}


def test_high_friction_sliding_fails_is_put_back_and_the_flow_switches_to_rolling():
    col = Column.from_mu(section_from_height("circle", 32.0), 1.3)  # Fig. 2.16: no sliding
    d = MujocoHand(HAND, col, time_limit_s=60)
    kit = StrategyKit(approach=ApproachParams(32.0))
    opt = ExecutorOptions(tau_grasp_Nm=tuple(map(tuple, kit.torques_Nm(d).tolist())),
                          max_attempts=1)
    res = run_flow(d, kit.make, lambda drv: judge(drv).success, options=opt)
    assert res.measurements["h_object_mm"] == pytest.approx(32.0, abs=0.6)
    (first,) = res.attempts
    assert first.strategy == "sliding" and not first.success
    assert first.outcome == "in_hand"  # pinched between the fingertips, not enveloped
    w_f, w_t = res.measurements["w_f_mm"], res.measurements["w_t_mm"]
    assert w_f < w_t  # a round bottom, probed by the fingertips
    assert res.trace[1]["strategy"] == "rolling"
    assert "W_f < W_t" in res.trace[1]["reason"]
    # the object was put back on the table and the hand went home
    assert object_pose(d).z_mm == pytest.approx(16.0, abs=1.0)
    assert np.isfinite(d.hand_z_mm())


class _StillDriver:
    """Just enough of a HandDriver for run_attempt: a hand that never touches anything."""

    def __init__(self):
        self.t = 0.0

    def time_s(self):
        return self.t

    def palm_contact(self):
        return False

    def joint_angles_rad(self):
        return np.zeros((3, 3))


class _UnreachableStrategy:
    name = "direct"

    def run(self, driver, log):
        driver.t += 1.0
        raise InvalidCommand("fingertip target (a=40.9, d=82.9) mm is out of reach")


def test_a_strategy_that_cannot_continue_is_a_failed_attempt_not_a_crash():
    from robot.strategies.flow_executor import run_attempt

    attempt = run_attempt(_StillDriver(), _UnreachableStrategy(), "direct", lambda d: False,
                          None, 8.0)
    assert not attempt.success
    assert attempt.outcome == "on_table"
    assert "out of reach" in attempt.notes["aborted"]


def test_flow_gives_up_with_a_reason_when_the_width_probe_is_out_of_reach():
    """An 80 mm hexagon: the direct grasp fails, the W_f/W_t probe posture is out of reach, so the
    flow diagram cannot choose the next block; the run ends as a failure with the reason in the
    trace (it used to abort with an exception)."""
    from robot.replay import ReplayOptions, replay
    from transfer.plan import make_plan

    col = Column.from_mu(section_from_height("hexagon", 80.0), 0.4)
    res = replay(make_plan(col, Hand.thesis()), options=ReplayOptions(max_sim_s=40.0))
    assert res["status"] == "ok" and not res["success"]
    assert res["trace"][-1]["reason"].startswith("gave up: W_f and W_t are needed")
