"""Triangles under the GGS (Fig. 5.5): the initial adjustment pushes a triangle at its top, keeps
the inserter from wedging it over, and the 16 mm triangle on paper is enveloped.

Before, the p_top search touched the triangle's face 30 deg from the vertical below its middle; the
arc push then slid the tip up the face (a 16 mm triangle turned 4 deg for an estimated 40 deg) and
the object fell back flat in ``insert``.
"""

import math
from dataclasses import dataclass, field

import pytest

from robot.exceptions import InvalidCommand
from robot.simulate import SimOptions, simulate
from robot.strategies.adjust_geometry import wedge_distance_mm
from robot.strategies.approach import ApproachParams, approach
from robot.strategies.base import Strategy
from robot.strategies.initial_adjustment import (
    AdjustmentMotion,
    initial_adjustment,
)
from robot.success import object_pose
from robot.sweeps.objects import SURFACE_MU, run_object_cell
from transfer import Column, Hand, section_from_height

HAND = Hand.thesis()
OLD = AdjustmentMotion(top_push_lean_deg=None, insert_max_tilt_deg=None)


@pytest.mark.parametrize("tilt_deg", [10.0, 30.0, 45.0, 60.0, 89.0])
def test_wedge_distance_puts_the_tip_on_the_tilted_bottom_face(tilt_deg):
    r = 5.0
    u = wedge_distance_mm(r, tilt_deg)
    phi = math.radians(tilt_deg)
    # the tip centre (u, r) is r away from the face line through the pivot at angle phi ...
    assert abs(u * math.sin(phi) - r * math.cos(phi)) == pytest.approx(r, abs=1e-9)
    # ... and touches it on the face (foot of the perpendicular beyond the pivot)
    assert u * math.cos(phi) + r * math.sin(phi) > 0.0


def test_wedge_distance_shrinks_with_the_tilt_and_is_checked():
    assert wedge_distance_mm(5.0, 45.0) == pytest.approx(5.0 / math.tan(math.radians(22.5)))
    u30, u45, u60 = (wedge_distance_mm(5.0, t) for t in (30.0, 45.0, 60.0))
    assert u30 > u45 > u60
    with pytest.raises(InvalidCommand, match="tilt_deg"):
        wedge_distance_mm(5.0, 0.0)
    with pytest.raises(InvalidCommand, match="r_tip_mm"):
        wedge_distance_mm(0.0, 30.0)
    with pytest.raises(InvalidCommand, match="insert_max_tilt_deg"):
        AdjustmentMotion(insert_max_tilt_deg=95.0)
    with pytest.raises(InvalidCommand, match="top_push_lean_deg"):
        AdjustmentMotion(top_push_lean_deg=0.0)


@dataclass(frozen=True)
class _AdjustOnly(Strategy):
    """Approach and the adjustment; records the true pose and rotation matrix after it."""

    h_mm: float
    motion: AdjustmentMotion
    after: list = field(default_factory=list)
    name = "adjust_only"

    def run(self, driver, log, /):  # noqa: ANN001, ANN201
        out = approach(driver, ApproachParams(self.h_mm), log)
        log.notes["outcome"] = initial_adjustment(driver, out, self.h_mm, self.motion, log)
        import mujoco

        bid = mujoco.mj_name2id(driver.model, mujoco.mjtObj.mjOBJ_BODY, "object")
        self.after.append((object_pose(driver), driver.data.xmat[bid].reshape(3, 3).copy()))


def _adjust(shape: str, h_mm: float, motion: AdjustmentMotion):  # noqa: ANN202
    strat = _AdjustOnly(h_mm, motion)
    col = Column.from_mu(section_from_height(shape, h_mm), SURFACE_MU["paper"], mass_kg=0.04)
    res = simulate(HAND, col, strat, options=SimOptions(max_sim_s=15.0))
    assert res.status == "ok"
    return res, strat.after[-1]


def test_the_lean_of_the_near_face_is_measured_from_the_encoders():
    # an equilateral triangle's faces lean 30 deg from the vertical, a square's 0 deg
    tri, _ = _adjust("triangle", 16.0, AdjustmentMotion())
    box, _ = _adjust("rectangle", 24.0, AdjustmentMotion())
    assert tri.notes["adjust_face_lean_deg"] == pytest.approx(30.0, abs=3.0)
    assert tri.notes["adjust_push_at_top"] is True
    assert abs(box.notes["adjust_face_lean_deg"]) < 5.0
    assert "adjust_push_at_top" not in box.notes


def test_a_16mm_triangle_pushed_at_its_top_stays_tilted_in_the_finger_plane():
    res, (pose, rot) = _adjust("triangle", 16.0, AdjustmentMotion())
    assert res.notes["adjust_rotated"] and res.notes["adjust_insert_limit"] == "wedge"
    # tilted on the inserted fingertips, below the 60 deg where it topples over its far edge
    assert 25.0 < abs(pose.theta_deg) < 55.0
    assert rot[1, 1] > 0.99  # no twist about another axis (it did at 62 deg)
    assert res.notes["adjust_pusher_follows"] is True


def test_without_the_top_push_the_16mm_triangle_falls_back_flat():
    res, (pose, _) = _adjust("triangle", 16.0, OLD)
    # the push "reached" its tilt on the encoders, but the tip had slid up the face
    assert res.notes["adjust_rotated"] and res.notes["adjust_tilt_deg"] > 35.0
    assert abs(pose.theta_deg) < 5.0


def test_the_ggs_envelops_the_16mm_triangle_on_paper():
    row = run_object_cell({"strategy": "ggs", "shape": "triangle", "surface": "paper",
                           "mu": SURFACE_MU["paper"], "d_obj": 1.6, "mass_kg": 0.04,
                           "max_sim_s": 40.0})
    assert row["chosen"] == "dam_rotating"
    assert row["success"] and row["outcome"] == "enveloped"
    assert row["lifted_in"].startswith("insert+spcm")
