"""transfer: from what was observed to robot strategies (dissertation chapters 2, 4, 5).

Pure functions and frozen dataclasses: hand and object descriptions, the guide-line map, the
strategy flow diagram, the Generalized Grasp Strategy, the enveloping-grasp success condition, the
SPCM lift conditions and stiffness sensing, and the robot ``Plan``. ``transfer`` never imports
``humanobs``.

Main entry points:

* :func:`make_column` (an object from shape, height and friction coefficient) and
  :meth:`Hand.preset` (``"thesis"``, ``"thesis-ch2"``) or :func:`load_hand` (a preset TOML).
* :func:`make_plan` - object + hand -> a :class:`Plan`: guide-line group, GGS and flow-diagram
  strategies, torque commands, SPCM ``k_theta`` and ``delta_theta_p`` (``scalegrasp plan``);
  :meth:`Plan.to_json` / :meth:`Plan.from_json`. ``robot.run_plan`` executes it.
* :func:`guideline_group` (Fig. 2.11), :class:`FlowDiagram` (Fig. 2.21), :func:`ggs_plan`
  (Fig. 5.2), :func:`success_indices` (eq. 2.1-2.3), :func:`lift_map` (Fig. 4.7) - the pieces.
* :class:`ObservedStrategy` - boundaries and SPCM ramp derived from human observations, given to
  :func:`make_plan` as ``observed=``; derived from an analysis folder by
  :func:`scalegrasp.derive_strategy` (``scalegrasp transfer``).

Units: lengths [mm], angles [deg] at the API (radians internally), forces [N], torques [N m],
joint stiffness [N m / rad], contact stiffness [N/mm], mass [kg].

Examples:
    Plan the grasp of a 20 mm cylinder (mu = 0.3) with the dissertation's hand:

    >>> import transfer
    >>> column = transfer.make_column("circle", h_object_mm=20.0, mu=0.3, mass_kg=0.04)
    >>> hand = transfer.Hand.preset("thesis")
    >>> transfer.guideline_group(column, hand).label      # size and shape group, Fig. 2.11
    'B1/D1'
    >>> plan = transfer.make_plan(column, hand)
    >>> plan.strategy_names                               # GGS choice, then flow fallbacks
    ('dam', 'sliding')
    >>> plan.spcm.region, plan.spcm.delta_theta_p_deg     # chosen inside the CSM lift region
    ('csm', 25.0)
    >>> transfer.Plan.from_json(plan.to_json()).strategy_names
    ('dam', 'sliding')
"""

from transfer.api import make_column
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
    "make_column",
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
