import math

import numpy as np
import pytest

from transfer import (
    Column,
    Finger,
    Hand,
    HandPosture,
    InvalidParameter,
    ObjectPose,
    section_from_height,
    success_indices,
    worst_case_indices,
)
from transfer.success import can_envelop, envelop_posture, fingertip_gap_mm

THESIS = Hand.thesis()
# Analytic hand: palm 30 mm, two fingers of links 25 + 20 mm, D_tip 10 mm. With q = (90, 90) deg
# link 1 hangs vertically at x = -15 and link 2 runs horizontally at z = -25: both are tangent to a
# circle of radius 10 centred at (0, -10), which also touches the palm.
MODES = ("compliant", "position")
BOX = Hand(
    fingers=(Finger((25.0, 20.0), -1, -15.0, spcm_modes=MODES),
             Finger((25.0, 20.0), 1, 15.0, spcm_modes=MODES)),
    d_tip_mm=10.0, l_r_mm=120.0, palm_width_mm=30.0, name="box",
)
BOX_CLOSED = HandPosture(((math.pi / 2, math.pi / 2),) * 2, 0.0)


def col(shape, h, mu=0.3):
    return Column.from_mu(section_from_height(shape, h), mu)


def test_cylinder_touching_all_links_and_palm():
    si = success_indices(BOX_CLOSED, ObjectPose(0.0, -10.0), col("circle", 20), BOX)
    assert si.I_a == pytest.approx(0.0, abs=1e-12)
    assert si.I_b == pytest.approx(1.0)
    assert si.L_gap_mm == 0.0  # the two second links overlap
    assert si.success
    np.testing.assert_allclose(si.details["L_aij_mm"], [[10.0, 10.0], [10.0, 10.0]])


def test_square_in_the_same_envelope_is_also_zero():
    si = success_indices(BOX_CLOSED, ObjectPose(0.0, -10.0), col("square", 20), BOX)
    assert si.I_a == pytest.approx(0.0, abs=1e-12) and si.I_b == pytest.approx(1.0)


def test_triangle_hand_computed():
    # H = 30: every link surface is 10 mm from p_B -> |15 - 10| / 30 = 1/6 per link
    si = success_indices(BOX_CLOSED, ObjectPose(0.0, -10.0), col("triangle", 30), BOX)
    assert si.I_a == pytest.approx(1 / 3)
    assert si.I_b == pytest.approx(10 / 15)
    assert si.details["I_ai"] == pytest.approx([1 / 3, 1 / 3])


def test_open_hand_gap_and_crossing_links():
    open_ = HandPosture(((0.0, 0.0),) * 2, 0.0)
    gap, pairs = fingertip_gap_mm(BOX, open_)
    assert gap == pytest.approx(120.0 - 10.0) and pairs == {"0-1": pytest.approx(110.0)}
    crossed = HandPosture(((math.radians(120), math.radians(60)),) * 2, 0.0)
    assert fingertip_gap_mm(BOX, crossed)[0] == 0.0


def test_thresholds_are_parameters():
    pose = ObjectPose(0.0, -10.0)
    assert not success_indices(BOX_CLOSED, pose, col("triangle", 30), BOX, i_ae=0.3).success
    assert not success_indices(BOX_CLOSED, pose, col("triangle", 30), BOX, i_be=0.5).success
    with pytest.raises(InvalidParameter, match="i_ae"):
        success_indices(BOX_CLOSED, pose, col("circle", 20), BOX, i_ae=-1.0)


@pytest.mark.parametrize("shape", ["circle", "hexagon", "rectangle", "triangle"])
@pytest.mark.parametrize("h", [10.0, 30.0, 50.0])
def test_firm_envelope_of_every_shipped_shape_is_accepted(shape, h):
    ok, si = can_envelop(col(shape, h), THESIS)
    assert ok, (si.I_a, si.I_b, si.L_gap_mm)


def test_closing_round_a_cylinder_touches_every_link():
    c = col("circle", 30)
    post = envelop_posture(c, THESIS)
    si = success_indices(post, ObjectPose(0.0, -15.0), c, THESIS)
    assert si.I_a < 1e-6 and si.I_b == pytest.approx(1.0)


def _pinch(h):
    # straight fingers whose fingertips touch the cylinder's sides
    phi = math.pi - math.acos((h / 2 + 5.0 - 22.0) / 90.0)
    return HandPosture(((phi, 0.0, 0.0),) * 3, 0.0), -90.0 * math.sin(phi)


@pytest.mark.parametrize("h", [10.0, 20.0, 40.0])
def test_fingertip_pinch_is_rejected(h):
    post, z = _pinch(h)
    si = success_indices(post, ObjectPose(0.0, z), col("circle", h), THESIS)
    assert not si.success and si.I_b > 4.0
    assert not worst_case_indices(post, h, THESIS).success


def test_object_left_on_the_table_is_rejected():
    c = col("circle", 20)
    post = envelop_posture(c, THESIS, z_palm_mm=80.0, object_pose=ObjectPose(0.0, 70.0))
    si = success_indices(post, ObjectPose(0.0, 10.0), c, THESIS)  # the object stayed on the table
    assert not si.success and si.I_b == pytest.approx(7.0)


def test_worst_case_bounds_the_true_indices():
    c = col("circle", 30)
    post = envelop_posture(c, THESIS)
    true = success_indices(post, ObjectPose(0.0, -15.0), c, THESIS)
    wc = worst_case_indices(post, 30.0, THESIS)
    assert wc.details["n_candidates"] > 0
    assert wc.I_a >= true.I_a and wc.I_b >= true.I_b
    assert wc.success  # eq. 2.4 with its defaults


def test_worst_case_known_circle_shrinks_to_the_centre():
    wc = worst_case_indices(BOX_CLOSED, 20.0, BOX, inscribed_diameter_mm=18.0, step_mm=0.1)
    assert 0 < wc.details["n_candidates"]
    assert wc.I_b <= 1.0 + 0.11 and wc.I_a <= 0.25
    x, z = wc.details["argmax_I_b_xz_mm"]
    assert abs(x) <= 1.0 and -12.0 <= z <= -8.0


def test_worst_case_empty_candidate_area():
    wc = worst_case_indices(BOX_CLOSED, 40.0, BOX, inscribed_diameter_mm=40.0)
    assert wc.details["V_pB_empty"] and not wc.success and math.isinf(wc.I_a)


def test_posture_validation():
    with pytest.raises(InvalidParameter, match="fingers"):
        success_indices(HandPosture(((0.0, 0.0),), 0.0), ObjectPose(0, 0), col("circle", 20), BOX)
    with pytest.raises(InvalidParameter, match="q_rad"):
        success_indices(HandPosture(((0.0,), (0.0, 0.0)), 0.0), ObjectPose(0, 0),
                        col("circle", 20), BOX)
    with pytest.raises(InvalidParameter):
        ObjectPose(math.nan, 0.0)
