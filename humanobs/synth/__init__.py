"""Synthetic recordings with ground truth (the project's own test and demo data).

``synthesize(out_dir, n_trials=40, seed=0)`` renders a whole synthetic human study (dissertation
Sec. 2.2 and Ch. 3): side-view videos of a planar hand (index on the left, thumb on the right,
wrist above) grasping a column seen end-on, with round markers at the joints and on the object's
end face, plus the exact truth (marker centres for every frame, joint angles, object pose, pattern,
T_a, initial adjustment). Layout::

    OUTDIR/manifest.csv                  trial_id, video, mm_per_px, hand_span_mm, object_shape,
                                         object_circumference_mm, surface, markers_init, subject,
                                         noise_sigma, codec, true_pattern, true_initial_adjustment
    OUTDIR/videos/<trial_id>.avi|.mp4    MJPG | mp4v
    OUTDIR/init/<trial_id>.csv           marker, x_px, y_px (frame 0, perturbed <= 1.5 px)
    OUTDIR/truth/<trial_id>/markers.csv      frame, time_s, marker, x_px, y_px, visible
    OUTDIR/truth/<trial_id>/kinematics.csv   frame, time_s, theta_*, pB_*, theta_B_deg, <m>_x/y_mm
    OUTDIR/truth/<trial_id>/events.json      pattern, T_a_s, initial_adjustment, t_lift_s, ...

One trial from explicit parameters: ``write_trial(TrialParams(...), out_dir, trial_id)``;
``plan_trial`` + ``iter_frames`` give the truth and the frames before encoding. ``time_scale``
slows the whole motion down, ``hold_s`` appends still frames (the first frames stay identical).
"""

from humanobs.synth.geometry import NOMINAL_SPAN_MM, ColumnSection, HandModel
from humanobs.synth.motion import MARKERS, Motion, solve_motion
from humanobs.synth.params import CODECS, PATTERNS, SHAPES, SURFACES, TrialParams
from humanobs.synth.study import (
    NOMINAL_DH,
    REFERENCE_SPAN_MM,
    choose_pattern,
    plan_study,
    synthesize,
)
from humanobs.synth.trial import LIFT_THRESHOLD_MM, TrialPlan, iter_frames, plan_trial, truth_events
from humanobs.synth.writer import (
    MANIFEST_COLUMNS,
    markers_init,
    truth_kinematics,
    truth_markers,
    write_trial,
)

__all__ = [
    "CODECS",
    "LIFT_THRESHOLD_MM",
    "MANIFEST_COLUMNS",
    "MARKERS",
    "NOMINAL_DH",
    "NOMINAL_SPAN_MM",
    "PATTERNS",
    "REFERENCE_SPAN_MM",
    "SHAPES",
    "SURFACES",
    "ColumnSection",
    "HandModel",
    "Motion",
    "TrialParams",
    "TrialPlan",
    "choose_pattern",
    "iter_frames",
    "markers_init",
    "plan_study",
    "plan_trial",
    "solve_motion",
    "synthesize",
    "truth_events",
    "truth_kinematics",
    "truth_markers",
    "write_trial",
]
