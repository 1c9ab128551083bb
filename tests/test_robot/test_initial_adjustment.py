"""Initial adjustment motion (Fig. 2.20 / 5.3): tilt geometry and the rectangle it makes
graspable."""

import math
from dataclasses import dataclass

import numpy as np
import pytest
from sim_spread import describe, run_spread

from robot.exceptions import InvalidCommand
from robot.simulate import simulate
from robot.strategies.adjust_geometry import max_advance_tilt_deg, tilt_for_advance_deg
from robot.strategies.approach import ApproachParams, approach
from robot.strategies.base import Strategy
from robot.strategies.initial_adjustment import (
    AdjustmentMotion,
    InitialAdjustmentGrasp,
    initial_adjustment,
)
from robot.success import object_pose
from transfer import Column, Hand, section_from_height

HAND = Hand()


@pytest.mark.parametrize(
    "w, h, phi_deg", [(32.0, 26.0, 10.0), (32.0, 26.0, 22.0), (20.0, 30.0, 5.0)]
)
def test_tilt_inverts_the_face_position_of_a_box_turning_about_its_far_edge(w, h, phi_deg):
    phi = math.radians(phi_deg)
    # the turned near face: through the corner (w cos phi, w sin phi), direction (-sin, cos)
    t = (h - w * math.sin(phi)) / math.cos(phi)
    x = w * math.cos(phi) - t * math.sin(phi)
    assert tilt_for_advance_deg(w, h, w - x) == pytest.approx(phi_deg, abs=1e-6)
    assert tilt_for_advance_deg(w, h, 0.0) == 0.0


def _face_advance_mm(w: float, h: float, phi_deg: float) -> float:
    """Advance of the turned near face at height h, from the face line (independent geometry)."""
    phi = math.radians(phi_deg)
    t = (h - w * math.sin(phi)) / math.cos(phi)
    return w - (w * math.cos(phi) - t * math.sin(phi))


@pytest.mark.parametrize("phi_deg", [5.0, 15.0, 26.0, 40.0])
def test_tilt_is_found_on_the_rising_branch_when_the_push_is_below_the_width(phi_deg):
    # w = 24, h = 17: the advance rises to asin(17/24) = 45.1 deg, then falls (5.45 mm at 60 deg)
    w, h = 24.0, 17.0
    assert _face_advance_mm(w, h, 60.0) < _face_advance_mm(w, h, 45.0)
    assert tilt_for_advance_deg(w, h, _face_advance_mm(w, h, phi_deg)) == pytest.approx(
        phi_deg, abs=1e-6)


def test_advance_of_5_5mm_on_a_24_by_17_push_is_a_moderate_tilt_not_60_deg():
    tilt = tilt_for_advance_deg(24.0, 17.0, 5.5)
    assert tilt == pytest.approx(25.4, abs=0.3)
    assert _face_advance_mm(24.0, 17.0, tilt) == pytest.approx(5.5, abs=1e-6)


@pytest.mark.parametrize("w, h", [(24.0, 17.0), (32.0, 10.0), (16.0, 9.0)])
def test_advance_beyond_the_maximum_returns_the_tilt_of_the_maximum(w, h):
    grid = np.linspace(0.0, 60.0, 60001)
    adv = np.array([_face_advance_mm(w, h, g) for g in grid])
    phi_max = float(grid[int(np.argmax(adv))])
    assert max_advance_tilt_deg(w, h) == pytest.approx(phi_max, abs=2e-3)
    assert tilt_for_advance_deg(w, h, float(adv.max()) + 1.0) == pytest.approx(phi_max, abs=2e-3)


def test_push_above_the_width_is_monotonic_up_to_60_deg():
    assert max_advance_tilt_deg(20.0, 30.0) == 60.0
    assert tilt_for_advance_deg(20.0, 30.0, 1e3) == pytest.approx(60.0)


def test_small_tilt_is_advance_over_height():
    small = tilt_for_advance_deg(30.0, 20.0, 0.2)
    assert small == pytest.approx(math.degrees(0.2 / 20.0), rel=0.02)


def test_parameters_are_checked():
    with pytest.raises(InvalidCommand, match="target_tilt_deg"):
        AdjustmentMotion(target_tilt_deg=50.0, max_tilt_deg=40.0)
    with pytest.raises(InvalidCommand, match="push_path"):
        AdjustmentMotion(push_path="sideways")
    with pytest.raises(InvalidCommand, match="insert_torque_Nm"):
        AdjustmentMotion(insert_torque_Nm=0.0)
    with pytest.raises(InvalidCommand, match="continuation"):
        InitialAdjustmentGrasp(ApproachParams(32.0), then="fly")


def test_adjustment_lets_the_dam_grasp_a_rectangle_that_the_dam_alone_rarely_does():
    """24 mm paper rectangle, make_plan's parameters as in the objects sweep (Fig. 5.1 / 5.5),
    plain DAM vs the GGS with the initial adjustment, in five perturbed scenes (nominal, object
    +-0.5 mm in x, mass +-2 %; :mod:`sim_spread`).

    Fig. 2.19(b): pushing a rectangle at the bottom gives no lifting force. In the simulation the
    plain DAM's SPCM does lift the light box, but it mostly ends in a fingertip grasp (I_a
    0.84-1.18). Whether a plain run envelops is chaotic: 0 / 5 on MuJoCo 4.0.1 and 4.1.0, 2 / 5
    on 4.2.0, where the nominal run is one of the two (I_a 0.76), which failed the old
    single-run ``assert not plain.success``. The GGS enveloped 5 / 5 on every version (I_a
    0.72-0.75, tilt 30.06-30.19 deg).

    Asserted: the GGS envelops at least 4 of 5 runs and at least 2 more than the plain DAM, and
    its nominal run goes through the adjustment's phases and stops near the tilt that opens a
    1.2 D_tip gap under the 24 mm face. Catches an adjustment that no longer makes the rectangle
    graspable, a GGS that skips it, and a DAM that grasps this rectangle as reliably by itself
    (then the adjustment buys nothing and Fig. 5.5's filled marks would be wrong).
    """
    from robot.sweeps.objects import cell_strategy

    col = Column.from_mu(section_from_height("rectangle", 24.0), 0.4)
    hand = Hand.thesis()
    chosen, ggs, _ = cell_strategy(col, hand, "ggs")
    assert chosen == "dam_rotating" and isinstance(ggs, InitialAdjustmentGrasp)
    plain = run_spread("rectangle", 24.0, "paper", "dam")
    adj = run_spread("rectangle", 24.0, "paper", "ggs")
    msg = f"plain DAM: {describe(plain)} | GGS: {describe(adj)}"
    assert all(r.status == "ok" for r in plain + adj), msg
    n_plain = sum(r.success and r.outcome == "enveloped" for r in plain)
    n_adj = sum(r.success and r.outcome == "enveloped" for r in adj)
    assert n_adj >= 4 and n_adj - n_plain >= 2, msg
    nominal = adj[0]
    names = [p.phase for p in nominal.phases]
    assert names[:6] == ["open", "descend", "follow", "find_p_top", "rotate", "insert"]
    assert nominal.notes["p_top_found"] and nominal.notes["adjust_rotated"]
    # the push stopped near the tilt that opens a 1.2 D_tip gap under the 24 mm face
    assert nominal.notes["adjust_tilt_deg"] == pytest.approx(math.degrees(math.asin(12 / 24)),
                                                             abs=3)


@dataclass(frozen=True)
class _AdjustOnly(Strategy):
    """Approach and initial adjustment only; records the true pose after it (test side)."""

    h_mm: float
    poses: list
    name = "adjust_only"

    def run(self, driver, log, /):  # noqa: ANN001, ANN201
        out = approach(driver, ApproachParams(self.h_mm), log)
        self.poses.append(object_pose(driver))
        log.notes["outcome"] = initial_adjustment(driver, out, self.h_mm, AdjustmentMotion(), log)
        self.poses.append(object_pose(driver))


@pytest.mark.parametrize("shape", ["rectangle", "triangle"])
def test_the_object_really_pivots_and_rests_on_the_inserted_finger(shape):
    # Fig. 2.20: the object turns about its far bottom edge (it used to slide towards the stop
    # finger and fall back flat once the pusher left); ground truth from the simulator.
    poses: list = []
    res = simulate(HAND, Column.from_mu(section_from_height(shape, 24.0), 0.4),
                   _AdjustOnly(24.0, poses))
    adj = res.notes["outcome"]
    assert adj.rotated and res.notes["adjust_stop_yield_mm"] < 0.5
    start, end = poses
    assert abs(start.theta_deg) < 1.0
    assert abs(end.theta_deg) > 20.0  # still tilted: propped on the fingertip in the gap
