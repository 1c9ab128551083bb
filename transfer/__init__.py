"""transfer: from what was observed to robot strategies (dissertation chapters 2, 4, 5).

Pure functions and frozen dataclasses: hand and object descriptions, the guide-line map, the
strategy flow diagram, the Generalized Grasp Strategy, the enveloping-grasp success condition, the
SPCM lift conditions and stiffness sensing, and the robot ``Plan``. ``transfer`` never imports
``humanobs``.

Units: lengths [mm], angles [deg] at the API (radians internally), forces [N], torques [N m],
joint stiffness [N m / rad], contact stiffness [N/mm], mass [kg].
"""

from transfer.column import SHAPES, Circle, Column, Rectangle, RegularPolygon, section_from_height
from transfer.exceptions import (
    InvalidHand,
    InvalidObject,
    InvalidParameter,
    TransferError,
    Unreachable,
)
from transfer.flow import FlowDiagram, FlowState, Measurement, Outcome, Step, next_strategy
from transfer.geometry import (
    beta_group,
    bottom_widths_mm,
    can_lift_by_push,
    d_robot,
    d_robot_from_height,
    needs_initial_adjustment,
    section_beta_angles_deg,
    theta_btm_deg,
)
from transfer.ggs import DitherParams, GGSPlan, ggs_plan
from transfer.guideline import GuidelineGroup, guideline_group
from transfer.hand import Finger, Hand
from transfer.plan import Plan, make_plan
from transfer.presets import load_hand
from transfer.success import (
    HandPosture,
    ObjectPose,
    SuccessIndices,
    success_indices,
    worst_case_indices,
)

__all__ = [
    "SHAPES",
    "Circle",
    "Column",
    "DitherParams",
    "Finger",
    "FlowDiagram",
    "FlowState",
    "GGSPlan",
    "GuidelineGroup",
    "Hand",
    "HandPosture",
    "InvalidHand",
    "InvalidObject",
    "InvalidParameter",
    "Measurement",
    "ObjectPose",
    "Outcome",
    "Plan",
    "Rectangle",
    "RegularPolygon",
    "Step",
    "SuccessIndices",
    "TransferError",
    "Unreachable",
    "beta_group",
    "bottom_widths_mm",
    "can_lift_by_push",
    "d_robot",
    "d_robot_from_height",
    "ggs_plan",
    "guideline_group",
    "load_hand",
    "make_plan",
    "needs_initial_adjustment",
    "next_strategy",
    "section_beta_angles_deg",
    "section_from_height",
    "success_indices",
    "theta_btm_deg",
    "worst_case_indices",
]
