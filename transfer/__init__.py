"""transfer: from what was observed to robot strategies (dissertation chapters 2, 4, 5).

Pure functions and frozen dataclasses: hand and object descriptions, the guide-line map, the strategy
flow diagram, the Generalized Grasp Strategy, the enveloping-grasp success condition, the SPCM lift
conditions and stiffness sensing, and the robot ``Plan``. ``transfer`` never imports ``humanobs``.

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
from transfer.hand import Finger, Hand

__all__ = [
    "SHAPES",
    "Circle",
    "Column",
    "Finger",
    "Hand",
    "InvalidHand",
    "InvalidObject",
    "InvalidParameter",
    "Rectangle",
    "RegularPolygon",
    "TransferError",
    "Unreachable",
    "section_from_height",
]
