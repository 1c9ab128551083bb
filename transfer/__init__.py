"""transfer: from what was observed to robot strategies (dissertation chapters 2, 4, 5).

Pure functions and frozen dataclasses: hand and object descriptions, the guide-line map, the
strategy flow diagram, the Generalized Grasp Strategy, the enveloping-grasp success condition, the
SPCM lift conditions and stiffness sensing, and the robot ``Plan``. ``transfer`` never imports
``humanobs``.

Units: lengths [mm], angles [deg] at the API (radians internally), forces [N], torques [N m],
joint stiffness [N m / rad], contact stiffness [N/mm], mass [kg].
"""

from transfer.column import SHAPES, Circle, Column, Rectangle, RegularPolygon, section_from_height
from transfer.cones import boundary_direction, boundary_projector, in_cone, span_vectors
from transfer.csm import CSMOptions, CSMResult, csm_lift, grasp_matrix_t, solve_csm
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
from transfer.liftmap import LiftMap, lift_cell, lift_map
from transfer.observed import ObservedStrategy
from transfer.plan import Plan, make_plan
from transfer.presets import load_hand
from transfer.spcm import SPCMState, StartPosture, spcm_state, start_posture
from transfer.stiffness import (
    EquilibriumContact,
    equilibrium_contact,
    estimate_stiffness,
    stiffness_from_displacements,
)
from transfer.success import (
    HandPosture,
    ObjectPose,
    SuccessIndices,
    success_indices,
    worst_case_indices,
)
from transfer.sufficient import SufficientResult, sufficient_condition

__all__ = [
    "ObservedStrategy",
    "StartPosture",
    "SPCMState",
    "start_posture",
    "spcm_state",
    "span_vectors",
    "in_cone",
    "boundary_direction",
    "boundary_projector",
    "SufficientResult",
    "sufficient_condition",
    "CSMOptions",
    "CSMResult",
    "csm_lift",
    "solve_csm",
    "grasp_matrix_t",
    "LiftMap",
    "lift_map",
    "lift_cell",
    "EquilibriumContact",
    "equilibrium_contact",
    "estimate_stiffness",
    "stiffness_from_displacements",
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
