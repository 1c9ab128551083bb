import math

import numpy as np
import pytest

from transfer import Circle, Hand, InvalidObject, Rectangle, RegularPolygon, section_from_height
from transfer import geometry as geo

HAND = Hand.thesis()


@pytest.mark.parametrize("diameter", [6.0, 10.0, 20.0, 32.0, 80.0])
def test_theta_btm_circle_matches_closed_form(diameter):
    big_r, r = diameter / 2, 5.0
    expected = math.degrees(math.asin((big_r - r) / (big_r + r)))
    assert geo.theta_btm_deg(Circle(diameter), 10.0) == pytest.approx(expected, abs=1e-9)


def test_theta_btm_circle_contact_point_on_both_surfaces():
    c, n = geo.bottom_contact(Circle(32.0), 10.0, side=1)
    assert np.hypot(c[0], c[1] - 16.0) == pytest.approx(16.0)  # on the object
    tip = c - 5.0 * n
    assert tip[1] == pytest.approx(5.0)  # fingertip resting on the table
    assert np.linalg.norm(n) == pytest.approx(1.0)


@pytest.mark.parametrize(
    ("shape", "expected"), [("hexagon", 30.0), ("rectangle", 0.0), ("triangle", -30.0)]
)
def test_theta_btm_polygons_known_angles(shape, expected):
    # 30 mm high: the 10 mm fingertip touches the lower side face, not the vertex above it
    assert geo.theta_btm_deg(section_from_height(shape, 30.0), 10.0) == pytest.approx(expected)


def test_theta_btm_regular_polygon_formula():
    for n in (5, 6, 8, 12):
        sec = RegularPolygon(n, 30.0)
        assert geo.theta_btm_deg(sec, 10.0) == pytest.approx(90.0 - 360.0 / n)


def test_theta_btm_small_hexagon_hits_vertex():
    # H = 5 mm < fingertip radius: the tip touches the widest vertex from above its level
    assert geo.theta_btm_deg(section_from_height("hexagon", 5.0), 10.0) < 0


def test_inserted_tip_angle_circle():
    big_r, r = 2.5, 5.0
    expected = math.degrees(math.asin(big_r / (big_r + r)))
    assert geo.theta_btm_inserted_deg(Circle(5.0), 10.0) == pytest.approx(expected)


def test_simple_push_lifts_only_positive_theta():
    d = HAND.d_tip_mm
    assert geo.can_lift_by_push(Circle(20.0), d)
    assert geo.can_lift_by_push(section_from_height("hexagon", 30.0), d)
    assert not geo.can_lift_by_push(Rectangle(20.0, 20.0), d)
    assert not geo.can_lift_by_push(section_from_height("triangle", 20.0), d)
    assert not geo.can_lift_by_push(Circle(8.0), d)  # smaller than the fingertip


def test_beta_angles_regular_and_groups():
    assert geo.section_beta_angles_deg(section_from_height("hexagon", 20)) == pytest.approx(
        (120.0, 120.0)
    )
    assert geo.section_beta_angles_deg(section_from_height("triangle", 20)) == pytest.approx(
        (60.0, 60.0)
    )
    groups = {s: geo.beta_group(geo.section_beta_angles_deg(section_from_height(s, 20)))
              for s in ("circle", "hexagon", "rectangle", "triangle")}
    assert groups == {"circle": "a", "hexagon": "a", "rectangle": "c", "triangle": "c"}
    assert not geo.needs_initial_adjustment(Circle(20))
    assert geo.needs_initial_adjustment(Rectangle(30, 10))


def test_beta_general_convex_columns_fig_2_22():
    a = np.array([[0, 0], [10, 0], [12, 4], [-2, 4]])  # both > 90
    b = np.array([[0, 0], [10, 0], [14, 5], [0, 5]])  # 90 and 128.7
    c = np.array([[0, 0], [10, 0], [8, 4], [2, 4]])  # both 63.4
    assert geo.beta_group(geo.beta_angles_deg(a)) == "a"
    b1, b2 = geo.beta_angles_deg(b[::-1])  # orientation does not matter
    assert (b1, b2) == pytest.approx((90.0, 180 - math.degrees(math.atan2(5, 4))))
    assert geo.beta_group((b1, b2)) == "b"
    assert geo.beta_angles_deg(c) == pytest.approx((math.degrees(math.atan2(4, 2)),) * 2)
    assert geo.beta_group(geo.beta_angles_deg(c)) == "c"


def test_beta_rejects_vertex_resting_and_nonconvex():
    with pytest.raises(InvalidObject, match="rest on a face"):
        geo.beta_angles_deg(np.array([[0, 0], [5, 5], [0, 10], [-5, 5]]))
    with pytest.raises(InvalidObject, match="convex"):
        geo.beta_angles_deg(np.array([[0, 0], [10, 0], [5, 2], [5, 8]]))


def test_bottom_widths():
    h = 20.0
    wf, wt = geo.bottom_widths_mm(Circle(h))
    assert wf == 0.0 and wt == pytest.approx(2 * math.sqrt(100 - 25))
    wf, wt = geo.bottom_widths_mm(section_from_height("hexagon", h))
    s = h / math.sqrt(3)
    assert wf == pytest.approx(s) and wt == pytest.approx(s + 2 * 5 / math.tan(math.pi / 3))
    assert geo.round_bottom(wf, wt)
    wf, wt = geo.bottom_widths_mm(section_from_height("rectangle", h))
    assert wf == pytest.approx(wt) and not geo.round_bottom(wf, wt)
    wf, wt = geo.bottom_widths_mm(section_from_height("triangle", h))
    assert wf > wt and not geo.round_bottom(wf, wt)


def test_size_estimates():
    c = Circle(32.0)
    assert geo.d_robot_from_height(32.0, 224.0) == pytest.approx(
        geo.d_robot(c.circumference_mm, 224.0)
    )
    sq = section_from_height("square", 32.0)
    assert geo.d_robot_from_height(32.0, 224.0) < geo.d_robot(sq.circumference_mm, 224.0)
    assert geo.d_tip_boundary(HAND) == pytest.approx(math.pi * 10 / 224)
    tri = section_from_height("triangle", 30.0)
    assert geo.inscribed_diameter_worst_mm(30.0) == pytest.approx(tri.inscribed_diameter_mm)


def test_adjustment_tilt():
    sq = Rectangle(20.0, 20.0)
    assert geo.adjustment_tilt_deg(sq, 10.0) == pytest.approx(30.0)
    assert geo.theta_btm_after_adjustment_deg(sq, 10.0) == pytest.approx(60.0)
    assert geo.adjustment_tilt_deg(Rectangle(8.0, 8.0), 10.0) is None
    assert geo.adjustment_tilt_deg(Circle(20.0), 10.0) is None


def test_segment_distances():
    a, b = np.array([0.0, 0.0]), np.array([10.0, 0.0])
    assert geo.point_segment_distance(np.array([5.0, 3.0]), a, b) == pytest.approx(3.0)
    assert geo.point_segment_distance(np.array([13.0, 4.0]), a, b) == pytest.approx(5.0)
    c, d = np.array([5.0, -1.0]), np.array([5.0, 1.0])
    assert geo.segment_segment_distance(a, b, c, d) == 0.0
    pose = geo.ObjectPose(0.0, 10.0)
    sq = Rectangle(4.0, 4.0)
    assert geo.segment_section_distance(a, b, sq, pose) == pytest.approx(8.0)
    assert geo.segment_section_distance(a, b, Circle(4.0), pose) == pytest.approx(8.0)
