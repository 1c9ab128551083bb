"""Writing one synthetic trial: video, ``init/`` and ``truth/`` files, the manifest row."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

import cv2
import numpy as np
import pandas as pd

from humanobs.exceptions import HumanobsError
from scalegrasp_common.io import write_csv, write_json, write_with
from humanobs.markerset import DEFAULT_MARKER_SET
from humanobs.synth.motion import MARKERS
from humanobs.synth.params import TrialParams
from humanobs.synth.trial import TrialPlan, iter_frames, plan_trial, truth_events

MANIFEST_COLUMNS: tuple[str, ...] = (
    "trial_id", "video", "mm_per_px", "hand_span_mm", "object_shape", "object_circumference_mm",
    "surface", "markers_init", "subject", "noise_sigma", "codec", "true_pattern",
    "true_initial_adjustment",
)
INIT_CLICK_PX = 1.5
"""Largest perturbation of the frame-0 positions in ``init/`` (a human click) [px]."""
_FLOAT = "%.6f"


def truth_markers(plan: TrialPlan, /) -> pd.DataFrame:
    """Long ``markers.csv`` table: frame, time_s, marker, x_px, y_px, visible (exact centres for
    every frame, also when hidden)."""
    t, m = plan.visible.shape
    return pd.DataFrame({
        "frame": np.repeat(np.arange(t), m),
        "time_s": np.repeat(plan.motion.times_s, m),
        "marker": np.tile(np.array(MARKERS, dtype=object), t),
        "x_px": plan.xy_px[..., 0].ravel(),
        "y_px": plan.xy_px[..., 1].ravel(),
        "visible": plan.visible.ravel().astype(int),
    })


def truth_kinematics(plan: TrialPlan, /) -> pd.DataFrame:
    """``kinematics.csv``: contract columns from the model plus every marker in table-frame mm."""
    mo = plan.motion
    cols: dict[str, Any] = {"frame": np.arange(len(mo.times_s)), "time_s": mo.times_s}
    for name in DEFAULT_MARKER_SET.angle_columns:
        cols[name] = mo.angles_deg[name]
    centre = MARKERS.index(DEFAULT_MARKER_SET.object_center)
    cols["pB_x_mm"] = plan.xy_mm[:, centre, 0]
    cols["pB_y_mm"] = plan.xy_mm[:, centre, 1]
    cols["theta_B_deg"] = mo.angles_deg["theta_B_deg"]
    for j, name in enumerate(MARKERS):
        cols[f"{name}_x_mm"] = plan.xy_mm[:, j, 0]
        cols[f"{name}_y_mm"] = plan.xy_mm[:, j, 1]
    return pd.DataFrame(cols)


def markers_init(plan: TrialPlan, /) -> pd.DataFrame:
    """``init/<trial_id>.csv``: frame-0 positions perturbed by up to :data:`INIT_CLICK_PX`."""
    rng = np.random.default_rng([plan.params.seed, 6])
    n = len(MARKERS)
    r = INIT_CLICK_PX * np.sqrt(rng.uniform(size=n))
    a = rng.uniform(0, 2 * np.pi, size=n)
    xy = plan.xy_px[0] + np.stack([r * np.cos(a), r * np.sin(a)], axis=-1)
    return pd.DataFrame({"marker": list(MARKERS), "x_px": np.round(xy[:, 0], 2),
                         "y_px": np.round(xy[:, 1], 2)})


def _write_video(plan: TrialPlan, path: Path, on_frame: Callable[[], None] | None) -> None:
    p = plan.params

    def writer(tmp: Path) -> None:
        vw = cv2.VideoWriter(str(tmp), cv2.VideoWriter_fourcc(*p.codec), p.fps,
                             (p.width_px, p.height_px))
        if not vw.isOpened():
            raise HumanobsError(f"{path}: OpenCV cannot write a {p.codec!r} video here")
        try:
            for frame in iter_frames(plan):
                vw.write(frame)
                if on_frame is not None:
                    on_frame()
        finally:
            vw.release()

    write_with(path, writer)


def write_trial(params: TrialParams, out_dir: str | Path, trial_id: str, /, *,
                on_frame: Callable[[], None] | None = None) -> dict[str, Any]:
    """Render one trial into ``out_dir`` (layout of ``scalegrasp synth``) and return its row.

    Writes ``videos/<trial_id>.avi|.mp4``, ``init/<trial_id>.csv`` and
    ``truth/<trial_id>/{markers.csv, kinematics.csv, events.json}``, each atomically.

    Args:
        params: The trial.
        out_dir: Root folder of the data set.
        trial_id: Name of the trial (file stem; letters, digits, ``_`` and ``-``).
        on_frame: Called after each encoded frame (progress).

    Returns:
        The manifest row (keys :data:`MANIFEST_COLUMNS`, paths relative to ``out_dir``).

    Raises:
        HumanobsError: Bad ``trial_id`` or the video cannot be written.
    """
    if not trial_id or not all(ch.isalnum() or ch in "_-" for ch in trial_id):
        raise HumanobsError(f"write_trial: `trial_id` must be letters, digits, '_' or '-', "
                            f"got {trial_id!r}")
    out = Path(out_dir)
    plan = plan_trial(params)
    video = Path("videos") / f"{trial_id}{params.video_suffix}"
    init = Path("init") / f"{trial_id}.csv"
    truth = out / "truth" / trial_id
    _write_video(plan, out / video, on_frame)
    write_csv(out / init, markers_init(plan))
    write_csv(truth / "markers.csv", truth_markers(plan), float_format=_FLOAT)
    write_csv(truth / "kinematics.csv", truth_kinematics(plan), float_format=_FLOAT)
    write_json(truth / "events.json", truth_events(plan))
    return {
        "trial_id": trial_id,
        "video": video.as_posix(),
        "mm_per_px": plan.mm_per_px,
        "hand_span_mm": params.hand_span_mm,
        "object_shape": params.shape,
        "object_circumference_mm": params.circumference_mm,
        "surface": params.surface,
        "markers_init": init.as_posix(),
        "subject": params.subject,
        "noise_sigma": params.noise_sigma,
        "codec": params.codec,
        "true_pattern": params.pattern,
        "true_initial_adjustment": bool(params.initial_adjustment),
    }
