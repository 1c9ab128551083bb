"""Initial adjustment motion (Fig. 2.20 / 5.3): tilt geometry and the rectangle it makes
graspable."""

import math

import pytest

from robot.exceptions import InvalidCommand
from robot.simulate import simulate
from robot.strategies.approach import ApproachParams
from robot.strategies.dither import DitheredDam
from robot.strategies.initial_adjustment import (
    AdjustmentMotion,
    InitialAdjustmentGrasp,
    tilt_for_advance_deg,
)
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


def test_small_tilt_is_advance_over_height():
    small = tilt_for_advance_deg(30.0, 20.0, 0.2)
    assert small == pytest.approx(math.degrees(0.2 / 20.0), rel=0.02)


def test_parameters_are_checked():
    with pytest.raises(InvalidCommand, match="target_tilt_deg"):
        AdjustmentMotion(target_tilt_deg=50.0, max_tilt_deg=40.0)
    with pytest.raises(InvalidCommand, match="continuation"):
        InitialAdjustmentGrasp(ApproachParams(32.0), then="fly")


def test_adjustment_lets_the_dam_grasp_a_rectangle_that_the_dam_alone_cannot():
    col = Column.from_mu(section_from_height("rectangle", 32.0), 0.4)
    plain = simulate(HAND, col, DitheredDam(ApproachParams(32.0)))
    adj = simulate(HAND, col, InitialAdjustmentGrasp(ApproachParams(32.0), then="dam"))
    assert plain.status == adj.status == "ok"
    assert not plain.success  # Fig. 2.19(b): pushing at the bottom gives no lifting force
    assert adj.success and adj.outcome == "enveloped"
    names = [p.phase for p in adj.phases]
    assert names[:6] == ["open", "descend", "follow", "find_p_top", "rotate", "insert"]
    assert adj.notes["p_top_found"] and adj.notes["adjust_rotated"]
    # the push stopped near the tilt that opens a 1.2 D_tip gap under the 32 mm face
    assert adj.notes["adjust_tilt_deg"] == pytest.approx(math.degrees(math.asin(12 / 32)), abs=3)
