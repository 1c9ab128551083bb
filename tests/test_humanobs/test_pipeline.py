"""humanobs.pipeline on the tiny synthetic set: outputs, error rows, resume records."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from test_import_pipeline import write_trc

from humanobs.manifest import TrialSpec, read_manifest
from humanobs.markerset import DEFAULT_MARKER_SET
from humanobs.patterns import PATTERNS
from humanobs.pipeline import (
    ANALYSIS_VERSION_KEYS,
    MANIFEST_OUTPUT_COLUMNS,
    RESULT_COLUMNS,
    AnalyzeOptions,
    analyze_trial,
    resume_row,
)

MARKERS_COLUMNS = ["frame", "time_s", "marker", "x_px", "y_px", "visible"]
KINEMATICS_COLUMNS = [
    "frame", "time_s", "theta_i1", "theta_i2", "theta_i3", "theta_t1", "theta_t2", "theta_ia",
    "theta_ta", "pB_x_mm", "pB_y_mm", "theta_B_deg",
]


def test_trials_table_has_one_row_per_manifest_row_in_order(tiny_synth, tiny_analysis):
    manifest = pd.read_csv(tiny_synth, dtype=str, keep_default_na=False)
    trials = pd.read_csv(tiny_analysis / "trials.csv", dtype={"trial_id": str})
    assert list(trials.trial_id) == list(manifest.trial_id)
    assert list(trials.columns[: len(RESULT_COLUMNS)]) == list(RESULT_COLUMNS)
    for col in (*MANIFEST_OUTPUT_COLUMNS, *manifest.columns):
        assert col in trials.columns, col
    assert set(trials.status) <= {"ok", "error"}
    assert (trials.status == "ok").sum() >= len(trials) - 1, trials.error.tolist()
    np.testing.assert_allclose(
        trials.d_h, trials.object_circumference_mm / trials.hand_span_mm, rtol=1e-12)
    ok = trials[trials.status == "ok"]
    assert set(ok.pattern) <= set(PATTERNS)
    assert ok.error.isna().all()
    assert ((ok.visible_fraction > 0) & (ok.visible_fraction <= 1)).all()
    assert (ok.n_frames > 0).all() and (ok.fps > 0).all()
    # T_a only for dam trials
    assert ok.loc[ok.pattern != "dam", "T_a_s"].isna().all()
    assert ok.loc[ok.pattern == "dam", "T_a_s"].notna().all()


def test_per_trial_outputs_follow_the_contract(tiny_analysis):
    trials = pd.read_csv(tiny_analysis / "trials.csv", dtype={"trial_id": str})
    for row in trials[trials.status == "ok"].itertuples():
        d = tiny_analysis / row.trial_id
        markers = pd.read_csv(d / "markers.csv")
        assert list(markers.columns) == MARKERS_COLUMNS
        assert set(markers.visible.unique()) <= {0, 1}
        hidden = markers.visible == 0
        assert markers.loc[hidden, ["x_px", "y_px"]].isna().all().all()
        assert markers.loc[~hidden, ["x_px", "y_px"]].notna().all().all()
        assert markers.frame.nunique() == row.n_frames
        kin = pd.read_csv(d / "kinematics.csv")
        assert list(kin.columns[: len(KINEMATICS_COLUMNS)]) == KINEMATICS_COLUMNS
        assert len(kin) == row.n_frames
        np.testing.assert_allclose(kin.time_s, kin.frame / row.fps)
        events = json.loads((d / "events.json").read_text())
        assert set(events) == {"pattern", "T_a_s", "initial_adjustment", "features"}
        assert events["pattern"] == row.pattern
        assert isinstance(events["initial_adjustment"], bool)
        assert events["T_a_s"] is None or math.isclose(events["T_a_s"], row.T_a_s)
        inputs = json.loads((d / "inputs.json").read_text())
        assert len(inputs["inputs"]["video_sha256"]) == 64
        assert set(inputs["inputs"]["versions"]) == set(ANALYSIS_VERSION_KEYS)
        assert inputs["inputs"]["versions"]["numpy"] == np.__version__
        assert set(inputs["outputs"]) == {"markers.csv", "kinematics.csv", "events.json"}
    leftovers = [p for p in tiny_analysis.rglob("*") if ".tmp" in p.name or p.name.startswith(".")]
    assert leftovers == []


def _first_spec(manifest: Path) -> TrialSpec:
    return next(s for s in read_manifest(manifest) if isinstance(s, TrialSpec))


def test_analyze_trial_never_raises_for_user_errors(tiny_synth, tmp_path):
    spec = _first_spec(tiny_synth)
    missing = TrialSpec(**{**_fields(spec), "video": tmp_path / "none.avi"})
    row = analyze_trial(missing, tmp_path / "out", AnalyzeOptions())
    assert row["status"] == "error"
    assert str(tmp_path / "none.avi") in row["error"] and "does not exist" in row["error"]
    assert str(tiny_synth) in row["error"] and "row 1" in row["error"]
    assert row["pattern"] == "" and row["d_h"] == pytest.approx(spec.d_h)
    assert not (tmp_path / "out" / spec.trial_id).exists()


def _fields(spec: TrialSpec) -> dict:
    return {f: getattr(spec, f) for f in spec.__dataclass_fields__}


def test_resume_row_detects_changes(tiny_synth, tmp_path):
    spec = _first_spec(tiny_synth)
    init = tmp_path / "init.csv"
    init.write_bytes(spec.markers_init.read_bytes())
    spec = TrialSpec(**{**_fields(spec), "markers_init": init})
    out = tmp_path / "out"
    opts = AnalyzeOptions()
    assert resume_row(spec, out, opts) is None  # nothing stored yet
    row = analyze_trial(spec, out, opts)
    assert row["status"] == "ok", row["error"]
    again = resume_row(spec, out, opts)
    assert again == row
    # values that do not change the analysis are taken from the current row
    relabeled = TrialSpec(**{**_fields(spec), "label": "new",
                             "hand_span_mm": 2 * spec.hand_span_mm})
    r2 = resume_row(relabeled, out, opts)
    assert r2 is not None and r2["label"] == "new" and r2["d_h"] == pytest.approx(spec.d_h / 2)
    # changed options, inputs or outputs -> re-analysis needed
    from humanobs.kinematics import KinematicsOptions

    slower = AnalyzeOptions(kinematics=KinematicsOptions(cutoff_hz=4.0))
    assert resume_row(spec, out, slower) is None
    assert resume_row(TrialSpec(**{**_fields(spec), "mm_per_px": spec.mm_per_px * 1.01}), out,
                      opts) is None
    assert resume_row(spec, out, AnalyzeOptions(labeled_video=True)) is None
    kin = out / spec.trial_id / "kinematics.csv"
    kin.write_text(kin.read_text() + "\n")
    assert resume_row(spec, out, opts) is None
    init.write_text(init.read_text() + "\n")
    assert resume_row(spec, out, opts) is None


def test_resume_row_needs_the_same_library_versions(tiny_synth, tmp_path, monkeypatch):
    import humanobs.pipeline as pipeline

    spec, out, opts = _first_spec(tiny_synth), tmp_path / "out", AnalyzeOptions()
    assert analyze_trial(spec, out, opts)["status"] == "ok"
    assert resume_row(spec, out, opts) is not None
    real = pipeline.versions()
    for key, other in (("opencv", "4.8.0.76"), ("scalegrasp", "0.0.1"), ("numpy", "1.26.4")):
        monkeypatch.setattr(pipeline, "versions", lambda k=key, v=other: {**real, k: v})
        assert resume_row(spec, out, opts) is None, key
    # MuJoCo does not take part in the analysis: another MuJoCo keeps the result
    monkeypatch.setattr(pipeline, "versions", lambda: {**real, "mujoco": "0.0"})
    assert resume_row(spec, out, opts) is not None


def test_failed_reanalysis_removes_stale_outputs(tiny_synth, tmp_path):
    spec = _first_spec(tiny_synth)
    out = tmp_path / "out"
    assert analyze_trial(spec, out, AnalyzeOptions())["status"] == "ok"
    bad_init = tmp_path / "bad.csv"
    bad_init.write_text("marker,x_px,y_px\nwrist,abc,1\n")
    row = analyze_trial(TrialSpec(**{**_fields(spec), "markers_init": bad_init}), out,
                        AnalyzeOptions())
    assert row["status"] == "error" and "not a number" in row["error"]
    assert not (out / spec.trial_id).exists()
    assert resume_row(spec, out, AnalyzeOptions()) is None


def _truth_trc_spec(tiny_synth: Path, tmp_path: Path) -> TrialSpec:
    """A TrialSpec analysing the first trial's truth as a TRC file (table plane = lab x-z)."""
    manifest = pd.read_csv(tiny_synth, dtype=str, keep_default_na=False)
    row = manifest.iloc[0]
    kin = pd.read_csv(tiny_synth.parent / "truth" / row.trial_id / "kinematics.csv")
    names = DEFAULT_MARKER_SET.names
    xyz = np.stack([kin[[f"{n}_x_mm" for n in names]].to_numpy(),
                    np.full((len(kin), len(names)), 40.0),
                    kin[[f"{n}_y_mm" for n in names]].to_numpy()], axis=-1)
    trc = tmp_path / "t.trc"
    write_trc(trc, xyz, np.ones(xyz.shape[:2], dtype=bool), names, 30.0)
    return TrialSpec(trial_id="imp", video=None, markers=trc, mm_per_px=None,
                     hand_span_mm=float(row.hand_span_mm), object_shape=row.object_shape,
                     object_circumference_mm=float(row.object_circumference_mm),
                     surface=row.surface)


def test_markers_trial_records_the_marker_file_and_resumes(tiny_synth, tmp_path):
    spec = _truth_trc_spec(tiny_synth, tmp_path)
    options = AnalyzeOptions(labeled_video=True)  # no video: no labeled.avi, not an error
    row = analyze_trial(spec, tmp_path / "out", options)
    assert row["status"] == "ok", row["error"]
    assert row["fps"] == 30.0 and row["markers"] == str(spec.markers) and row["mm_per_px"] == ""
    d = tmp_path / "out" / "imp"
    assert not (d / "labeled.avi").exists()
    inputs = json.loads((d / "inputs.json").read_text())
    assert inputs["inputs"]["markers_sha256"] == _sha(spec.markers)
    assert inputs["inputs"]["video_sha256"] is None
    assert set(inputs["outputs"]) == {"markers.csv", "kinematics.csv", "events.json"}
    assert resume_row(spec, tmp_path / "out", options) == row
    spec.markers.write_text(spec.markers.read_text().replace("\t30\t", "\t25\t", 1))
    assert resume_row(spec, tmp_path / "out", options) is None  # the marker file changed


def test_markers_trial_with_missing_file_is_an_error_row(tiny_synth, tmp_path):
    spec = _truth_trc_spec(tiny_synth, tmp_path)
    spec.markers.unlink()
    row = analyze_trial(spec, tmp_path / "out", AnalyzeOptions())
    assert row["status"] == "error" and str(spec.markers) in row["error"]
    assert "no such marker file" in row["error"]
    assert not (tmp_path / "out" / "imp").exists()


def _sha(path: Path) -> str:
    import hashlib

    return hashlib.sha256(path.read_bytes()).hexdigest()


HAND_ONLY_TOML = """\
[chains.index]
sign = 1
markers = ["wrist", "index_mcp", "index_pip", "index_dip", "index_tip"]
joint_angles = ["theta_i1", "theta_i2", "theta_i3"]
tip_angle = "theta_ia"

[chains.thumb]
sign = -1
markers = ["wrist", "thumb_mp", "thumb_ip", "thumb_tip"]
joint_angles = ["theta_t1", "theta_t2"]
tip_angle = "theta_ta"
"""
"""The default marker set without its [object] table."""


def test_hand_only_marker_set_gives_hand_kinematics_and_null_events(tiny_synth, tiny_analysis,
                                                                    tmp_path):
    spec = _first_spec(tiny_synth)
    ms = tmp_path / "hand.toml"
    ms.write_text(HAND_ONLY_TOML, encoding="utf-8")
    init = pd.read_csv(spec.markers_init)
    hand_init = tmp_path / "hand_init.csv"
    init[~init.marker.isin(["object_center", "object_rim"])].to_csv(hand_init, index=False)
    hand = TrialSpec(**{**_fields(spec), "marker_set": ms, "markers_init": hand_init})
    row = analyze_trial(hand, tmp_path / "out", AnalyzeOptions())
    assert row["status"] == "ok", row["error"]
    assert row["pattern"] == "" and row["T_a_s"] is None and row["initial_adjustment"] is None
    trial = tmp_path / "out" / spec.trial_id
    events = json.loads((trial / "events.json").read_text())
    assert events["pattern"] is None and events["T_a_s"] is None
    assert "no object" in events["reason"] or "hand-only" in events["reason"]
    kin = pd.read_csv(trial / "kinematics.csv")
    ref = pd.read_csv(tiny_analysis / spec.trial_id / "kinematics.csv")
    # the hand's angles are those of the full set (the same hand markers, tracked the same way)
    for col in DEFAULT_MARKER_SET.angle_columns:
        np.testing.assert_allclose(kin[col], ref[col], atol=1e-6, err_msg=col)
    assert kin[["pB_x_mm", "pB_y_mm", "theta_B_deg"]].isna().all().all()
    markers = pd.read_csv(trial / "markers.csv")
    assert set(markers.marker) == {m for m in DEFAULT_MARKER_SET.names if "object" not in m}
    # --resume takes the stored hand-only row
    assert resume_row(hand, tmp_path / "out", AnalyzeOptions()) == row


def test_hand_only_marker_set_without_markers_init_is_an_error_naming_the_set(tiny_synth,
                                                                              tmp_path):
    spec = _first_spec(tiny_synth)
    ms = tmp_path / "hand.toml"
    ms.write_text(HAND_ONLY_TOML, encoding="utf-8")
    hand = TrialSpec(**{**_fields(spec), "marker_set": ms, "markers_init": None})
    row = analyze_trial(hand, tmp_path / "out", AnalyzeOptions())
    assert row["status"] == "error" and str(ms) in row["error"] and "markers_init" in row["error"]
