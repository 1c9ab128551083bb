"""humanobs: human grasp observation (dissertation chapters 2-3).

Side-view videos of a hand grasping a column object -> marker trajectories -> finger joint angles
and object pose -> events (DAM onset T_a, initial adjustment motion) -> grasp pattern (direct,
sliding, rolling, regrasping, DAM) -> classification maps over the normalised object size d_h.

Main entry points:

* :func:`analyze_video` - one video -> :class:`TrialResult` (pattern, T_a, initial adjustment,
  marker and kinematics tables, events); optionally writes the files of one ``analyze`` trial.
* :func:`read_manifest` - a manifest CSV -> one :class:`TrialSpec` (or row error) per trial. A
  whole manifest is analysed, in parallel, by :func:`scalegrasp.analyze_manifest`
  (``scalegrasp analyze``).
* :mod:`humanobs.synth` - synthetic recordings with ground truth; :mod:`humanobs.maps` and
  :mod:`humanobs.plots` - the classification map (Fig. 2.3) and trial panels (Fig. 3.2).

Conventions used throughout the package:

* Arrays of time series have time on axis 0 (``T`` frames).
* Image coordinates are pixels, x right, y down, pixel centres at integer coordinates (OpenCV).
* The table frame is millimetres, x right, y up:
  ``x_mm = x_px * mm_per_px`` and ``y_mm = (height_px - 1 - y_px) * mm_per_px``.
* Angles are degrees, unwrapped in time; see :mod:`humanobs.kinematics` for the joint-angle signs.

``humanobs`` never imports ``transfer`` or ``robot``. ``import humanobs`` is light: the analysis
(OpenCV, pandas) is imported on first use of :func:`analyze_video` or :class:`AnalyzeOptions`.

Examples:
    Analyse a synthetic recording of the dynamic adjustment motion (DAM) on a 63 mm cylinder:

    >>> import tempfile
    >>> from pathlib import Path
    >>> import humanobs
    >>> from humanobs.synth import TrialParams, write_trial
    >>> params = TrialParams(pattern="dam", shape="circle", surface="paper",
    ...                      circumference_mm=63.0, hand_span_mm=180.0, duration_s=3.0,
    ...                      width_px=320, height_px=240)
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     row = write_trial(params, tmp, "s01_c63")     # video + frame-0 marker positions
    ...     trial = humanobs.analyze_video(
    ...         Path(tmp) / row["video"], mm_per_px=row["mm_per_px"], hand_span_mm=180.0,
    ...         object_shape="circle", object_circumference_mm=63.0, surface="paper",
    ...         markers_init=Path(tmp) / row["markers_init"])
    >>> trial.pattern, round(trial.d_h, 2)
    ('dam', 0.35)
    >>> 1.0 < trial.T_a_s < 3.0                  # the onset of the sudden rise [s]
    True
    >>> list(trial.kinematics.columns[:4])
    ['frame', 'time_s', 'theta_i1', 'theta_i2']
"""

from __future__ import annotations

import importlib
from typing import Any

from humanobs.exceptions import (
    HumanobsError,
    ManifestError,
    MarkerInitError,
    MarkerSetError,
    TrackingError,
    TrialSpecError,
    VideoError,
)
from humanobs.manifest import TrialRowError, TrialSpec, read_manifest
from humanobs.markerset import DEFAULT_MARKER_SET, Chain, MarkerSet, load_marker_set

_LAZY = {
    "analyze_video": "humanobs.api",
    "analyze_markers": "humanobs.api",
    "read_markers": "humanobs.formats",
    "TrialResult": "humanobs.api",
    "AnalyzeOptions": "humanobs.pipeline",
    "KinematicsOptions": "humanobs.kinematics",
    "TrackerOptions": "humanobs.markers",
}


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        value = getattr(importlib.import_module(_LAZY[name]), name)
        globals()[name] = value  # resolve once
        return value
    raise AttributeError(f"module 'humanobs' has no attribute {name!r}")


__all__ = [
    "DEFAULT_MARKER_SET",
    "Chain",
    "HumanobsError",
    "ManifestError",
    "MarkerInitError",
    "MarkerSet",
    "MarkerSetError",
    "TrackingError",
    "TrialRowError",
    "TrialSpec",
    "TrialSpecError",
    "VideoError",
    "load_marker_set",
    "read_manifest",
    *_LAZY,
]
