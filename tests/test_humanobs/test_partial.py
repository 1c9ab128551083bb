"""Outputs survive failure: a trial that fails after tracking is ``partial`` with its outputs kept,
``analyze`` exits 1 and counts it, ``--resume`` analyses it again, and map/derive skip it."""

from __future__ import annotations

from pathlib import Path

import pandas as pd
import pytest

import humanobs.events
from humanobs.exceptions import HumanobsError
from humanobs.manifest import TrialSpec, read_manifest
from humanobs.maps import pattern_counts
from humanobs.pipeline import AnalyzeOptions, analyze_trial, resume_row
from scalegrasp.cli import main
from scalegrasp.derive import read_trials


def _specs(manifest: Path) -> list[TrialSpec]:
    return [s for s in read_manifest(manifest) if isinstance(s, TrialSpec)]


@pytest.fixture
def events_fail_for(monkeypatch):
    """Make the events stage raise a user error for the trial ids put into the returned set."""
    real = humanobs.events.analyze_events
    failing: set[str] = set()

    def analyze_events(kin, **kw):
        if _current["trial_id"] in failing:
            raise HumanobsError("object markers mostly unknown (test)")
        return real(kin, **kw)

    _current: dict[str, str] = {"trial_id": ""}
    import humanobs.pipeline as pipeline

    real_run = pipeline._run

    def run(spec, trial_dir, options):
        _current["trial_id"] = spec.trial_id
        return real_run(spec, trial_dir, options)

    monkeypatch.setattr(humanobs.events, "analyze_events", analyze_events)
    monkeypatch.setattr(pipeline, "_run", run)
    return failing


def test_events_failure_keeps_markers_kinematics_and_labeled_video(tiny_synth, tiny_analysis,
                                                                   tmp_path, events_fail_for):
    spec = _specs(tiny_synth)[0]
    events_fail_for.add(spec.trial_id)
    out = tmp_path / "out"
    row = analyze_trial(spec, out, AnalyzeOptions(labeled_video=True))
    assert row["status"] == "partial"
    assert "events failed" in row["error"] and "object markers mostly unknown" in row["error"]
    assert str(tiny_synth) in row["error"]  # the manifest row is named, as for error rows
    assert row["pattern"] == "" and row["T_a_s"] is None
    trial = out / spec.trial_id
    for name in ("markers.csv", "kinematics.csv", "labeled.avi"):
        assert (trial / name).is_file() and (trial / name).stat().st_size > 0, name
    assert not (trial / "events.json").exists() and not (trial / "inputs.json").exists()
    # the kept outputs are the ones a successful run writes, byte for byte
    ok_dir = tiny_analysis / spec.trial_id
    for name in ("markers.csv", "kinematics.csv"):
        assert (trial / name).read_bytes() == (ok_dir / name).read_bytes(), name
    markers = pd.read_csv(trial / "markers.csv")
    assert row["n_frames"] == markers.frame.nunique() and row["fps"] > 0
    assert 0.0 < row["visible_fraction"] <= 1.0
    # a partial trial is not done: --resume analyses it again
    assert resume_row(spec, out, AnalyzeOptions(labeled_video=True)) is None


def test_kinematics_failure_keeps_markers_only(tiny_synth, tmp_path, monkeypatch):
    import humanobs.pipeline as pipeline

    def broken(*args, **kw):
        raise HumanobsError("too few frames (test)")

    monkeypatch.setattr(pipeline, "compute_kinematics", broken)
    spec = _specs(tiny_synth)[0]
    row = analyze_trial(spec, tmp_path / "out", AnalyzeOptions())
    assert row["status"] == "partial" and "kinematics failed" in row["error"]
    trial = tmp_path / "out" / spec.trial_id
    assert (trial / "markers.csv").is_file()
    assert not (trial / "kinematics.csv").exists() and not (trial / "events.json").exists()


def test_error_before_tracking_is_still_an_error_without_outputs(tiny_synth, tmp_path):
    spec = _specs(tiny_synth)[0]
    fields = {f: getattr(spec, f) for f in spec.__dataclass_fields__}
    row = analyze_trial(TrialSpec(**{**fields, "video": tmp_path / "none.avi"}), tmp_path / "o",
                        AnalyzeOptions())
    assert row["status"] == "error" and not (tmp_path / "o" / spec.trial_id).exists()


def test_analyze_exits_1_counts_partial_and_resume_reruns_it(tiny_synth, tmp_path, capsys,
                                                              events_fail_for):
    rows = pd.read_csv(tiny_synth, dtype=str, keep_default_na=False).iloc[:2]
    for col in ("video", "markers_init"):
        rows[col] = [str((tiny_synth.parent / v).resolve()) if v else v for v in rows[col]]
    manifest = tmp_path / "m.csv"
    rows.to_csv(manifest, index=False)
    bad = rows.trial_id.iloc[0]
    events_fail_for.add(bad)
    out = tmp_path / "out"
    assert main(["analyze", str(manifest), "--out", str(out)]) == 1
    captured = capsys.readouterr()
    table = out / "trials.csv"
    assert captured.out == f"analyze: 1 ok, 1 partial, 0 error of 2 trials -> {table}\n"
    assert "partial (outputs kept):" in captured.err and "events failed" in captured.err
    trials = pd.read_csv(table, keep_default_na=False)
    assert list(trials.status) == ["partial", "ok"]
    assert "events" in trials.error[0] and trials.pattern[0] == ""

    # the ok trial resumes, the partial one is analysed again (and now succeeds)
    events_fail_for.clear()
    assert main(["analyze", str(manifest), "--out", str(out), "--resume"]) == 0
    line = capsys.readouterr().out
    assert line == f"analyze: 2 ok, 0 partial, 0 error of 2 trials (1 resumed) -> {table}\n"
    assert (out / bad / "events.json").is_file() and (out / bad / "inputs.json").is_file()

    # map and derive count only ok rows: a partial row is not an observation
    trials = pd.read_csv(table, keep_default_na=False)
    only_ok = pattern_counts(trials.iloc[1:])
    trials.loc[0, "status"] = "partial"  # as analyze writes it: no pattern, no T_a_s
    trials.loc[0, "pattern"] = ""
    trials.loc[0, "error"] = "row 1: events failed: test"
    trials.to_csv(table, index=False)
    pd.testing.assert_frame_equal(pattern_counts(trials), only_ok)
    assert list(read_trials(out).trial_id.astype(str)) == [str(rows.trial_id.iloc[1])]
