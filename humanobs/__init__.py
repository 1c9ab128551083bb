"""humanobs: human grasp observation.

Side-view videos of a hand grasping a column object -> marker trajectories -> finger joint angles
and
object pose -> events (DAM onset T_a, initial adjustment motion) -> grasp pattern -> classification
maps
(dissertation chapters 2-3).

Conventions used throughout the package:

* Arrays of time series have time on axis 0 (``T`` frames).
* Image coordinates are pixels, x right, y down, pixel centres at integer coordinates (OpenCV).
* The table frame is millimetres, x right, y up:
  ``x_mm = x_px * mm_per_px`` and ``y_mm = (height_px - 1 - y_px) * mm_per_px``.
* Angles are degrees, unwrapped in time; see :mod:`humanobs.kinematics` for the joint-angle signs.

``humanobs`` never imports ``transfer`` or ``robot``.
"""

from humanobs.exceptions import (
    HumanobsError,
    ManifestError,
    MarkerInitError,
    MarkerSetError,
    TrackingError,
    TrialSpecError,
    VideoError,
)
from humanobs.markerset import DEFAULT_MARKER_SET, Chain, MarkerSet, load_marker_set

__all__ = [
    "DEFAULT_MARKER_SET",
    "Chain",
    "HumanobsError",
    "ManifestError",
    "MarkerInitError",
    "MarkerSet",
    "MarkerSetError",
    "TrackingError",
    "TrialSpecError",
    "VideoError",
    "load_marker_set",
]
