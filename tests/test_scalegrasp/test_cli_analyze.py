"""`scalegrasp analyze`, `map`, `plot-trial` and the batch executor (the demo: test_demo_report.py).

The end-to-end tests share one tiny synthetic set (tests/conftest.py) analysed once per session.
"""

from __future__ import annotations

import math
import re
import shutil
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from scalegrasp.batch import TaskError, run_tasks
from scalegrasp.cli import main
from scalegrasp.errors import ScalegraspError
from test_cli_provenance import assert_records_installed_versions, sidecar

# ---------------------------------------------------------------- batch executor


@pytest.mark.parametrize("workers", [1, 2])
def test_run_tasks_keeps_order_and_isolates_failures(workers):
    items = [16.0, -1.0, 9.0, 4.0, -4.0, 1.0]
    out = run_tasks(math.sqrt, items, workers=workers, progress=False)
    assert out[0] == 4.0 and out[2] == 3.0 and out[3] == 2.0 and out[5] == 1.0
    for i in (1, 4):
        assert isinstance(out[i], TaskError)
        assert out[i].index == i and out[i].exc_type == "ValueError"
        assert "math domain error" in str(out[i])


def test_run_tasks_accepts_an_external_executor():
    with ThreadPoolExecutor(max_workers=3) as ex:
        out = run_tasks(abs, [-3, 2, -1], executor=ex, progress=False)
    assert out == [3, 2, 1]


def test_run_tasks_empty_and_bad_workers():
    assert run_tasks(abs, [], workers=2, progress=False) == []
    for bad in (0, -1, 1.5, True):
        with pytest.raises(ScalegraspError, match="workers"):
            run_tasks(abs, [1], workers=bad, progress=False)


def test_run_tasks_progress_goes_to_stderr(capsys):
    run_tasks(abs, [1, 2, 3], desc="things", progress=True)
    captured = capsys.readouterr()
    assert captured.out == "" and "things" in captured.err


# ---------------------------------------------------------------- manifest-level errors


def test_analyze_missing_required_column_exits_nonzero(tmp_path, capsys):
    manifest = tmp_path / "manifest.csv"
    manifest.write_text("trial_id,video,mm_per_px,hand_span_mm,object_shape,surface\n"
                        "t1,v.avi,0.5,180,circle,paper\n")
    code = main(["analyze", str(manifest), "--out", str(tmp_path / "out")])
    err = capsys.readouterr().err
    assert code == 2
    assert err.startswith("error: ") and str(manifest) in err
    assert "object_circumference_mm" in err
    assert not (tmp_path / "out" / "trials.csv").exists()


def test_analyze_missing_manifest_exits_nonzero(tmp_path, capsys):
    code = main(["analyze", str(tmp_path / "none.csv"), "--out", str(tmp_path / "out")])
    assert code == 2 and "does not exist" in capsys.readouterr().err


def test_analyze_bad_workers_and_options(tmp_path, capsys):
    manifest = tmp_path / "manifest.csv"
    manifest.write_text("trial_id,video,mm_per_px,hand_span_mm,object_shape,"
                        "object_circumference_mm,surface\n")
    assert main(["analyze", str(manifest), "--out", str(tmp_path / "o"), "--workers", "0"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("usage: scalegrasp analyze ") and "argument --workers" in err
    assert main(["analyze", str(manifest), "--out", str(tmp_path / "o"),
                 "--max-gap-frames", "-2"]) == 2
    assert "max_gap_frames" in capsys.readouterr().err


# ---------------------------------------------------------------- end to end on the tiny set


def _manifest_rows(manifest: Path) -> pd.DataFrame:
    return pd.read_csv(manifest, dtype=str, keep_default_na=False)


def _absolute(rows: pd.DataFrame, base: Path) -> pd.DataFrame:
    rows = rows.copy()
    for col in ("video", "markers_init", "marker_set"):
        if col in rows:
            rows[col] = [str(base / v) if v and not Path(v).is_absolute() else v
                         for v in rows[col]]
    return rows


def _bad_manifest(tiny_synth: Path, tmp: Path) -> tuple[Path, dict[str, tuple[str, str]]]:
    """The tiny manifest (absolute paths) plus one bad row per kind of user error.

    Returns the manifest and {trial_id: (file named in the error, regex the error must match)}.
    """
    base = tiny_synth.parent
    rows = _absolute(_manifest_rows(tiny_synth), base)
    tmpl = rows.iloc[0].to_dict()
    bad = tmp / "bad"
    bad.mkdir()
    rng = np.random.default_rng(0)
    (bad / "corrupt.avi").write_bytes(rng.integers(0, 256, 20_000, dtype=np.uint8).tobytes())
    (bad / "empty.avi").write_bytes(b"")
    import cv2

    writer = cv2.VideoWriter(str(bad / "noframes.avi"), cv2.VideoWriter_fourcc(*"MJPG"), 30.0,
                             (64, 48))
    writer.release()  # a valid container without a single frame
    (bad / "malformed.csv").write_text("this is, not\na markers file\n")
    init = pd.read_csv(tmpl["markers_init"])
    init.loc[init.marker == "index_tip", "marker"] = "pinky_tip"
    init.to_csv(bad / "unknown.csv", index=False)
    (bad / "set.toml").write_text("chains = 3\n")
    cases = {
        "bad_missing_video": ({"video": str(bad / "nope.avi")},
                              (bad / "nope.avi", "does not exist")),
        "bad_corrupt_video": ({"video": str(bad / "corrupt.avi")},
                              (bad / "corrupt.avi", "cannot open|corrupt|not a video")),
        "bad_empty_video": ({"video": str(bad / "empty.avi")}, (bad / "empty.avi", "empty")),
        "bad_noframes_video": ({"video": str(bad / "noframes.avi")},
                               (bad / "noframes.avi", "no (decodable )?frames")),
        "bad_missing_init": ({"markers_init": str(bad / "nope.csv")},
                             (bad / "nope.csv", "does not exist")),
        "bad_malformed_init": ({"markers_init": str(bad / "malformed.csv")},
                               (bad / "malformed.csv", "missing column")),
        "bad_unknown_marker": ({"markers_init": str(bad / "unknown.csv")},
                               (bad / "unknown.csv", "unknown marker.*pinky_tip")),
        "bad_marker_set": ({"marker_set": str(bad / "set.toml")},
                           (bad / "set.toml", "marker set")),
        "bad_number": ({"mm_per_px": "abc"}, (tmp / "manifest.csv", "'mm_per_px'")),
        "bad_circumference": ({"object_circumference_mm": "-5"},
                              (tmp / "manifest.csv", "'object_circumference_mm'")),
        "bad_shape": ({"object_shape": "oval"}, (tmp / "manifest.csv", "unknown shape 'oval'")),
    }
    extra = [{**tmpl, "trial_id": tid, **change} for tid, (change, _) in cases.items()]
    all_rows = pd.concat([rows.iloc[:2], pd.DataFrame(extra), rows.iloc[2:3]], ignore_index=True)
    manifest = tmp / "manifest.csv"
    all_rows.to_csv(manifest, index=False)
    return manifest, {tid: (str(f), frag) for tid, (_, (f, frag)) in cases.items()}


def test_every_bad_trial_kind_is_an_error_row_and_the_rest_completes(tiny_synth, tmp_path,
                                                                     capsys):
    manifest, expected = _bad_manifest(tiny_synth, tmp_path)
    out = tmp_path / "out"
    assert main(["analyze", str(manifest), "--out", str(out)]) == 1  # some trials failed
    captured = capsys.readouterr()
    trials = pd.read_csv(out / "trials.csv", dtype={"trial_id": str}, keep_default_na=False)
    assert list(trials.trial_id) == list(_manifest_rows(manifest).trial_id)
    for row in trials.itertuples():
        if row.trial_id in expected:
            path, fragment = expected[row.trial_id]
            assert row.status == "error", row.trial_id
            assert path in row.error and re.search(fragment, row.error), row.error
            assert str(manifest) in row.error, row.error
            assert not (out / row.trial_id).exists()
        else:
            assert row.status == "ok", row.error
            assert (out / row.trial_id / "kinematics.csv").is_file()
    n_bad, n = len(expected), len(trials)
    table = out / "trials.csv"
    assert captured.out == (f"analyze: {n - n_bad} ok, 0 partial, {n_bad} error of {n} trials "
                            f"-> {table}\n")
    assert "error:" in captured.err
    assert (f"analyze: {n_bad} of {n} trials ended in error or partial (exit status 1"
            in captured.err)


def test_exit_status_1_when_every_trial_fails(tiny_synth, tmp_path, capsys):
    """A batch where nothing could be analysed must not look like success to a script."""
    rows = _absolute(_manifest_rows(tiny_synth), tiny_synth.parent).iloc[:2].copy()
    rows["video"] = [str(tmp_path / f"missing{i}.avi") for i in range(len(rows))]
    manifest = tmp_path / "m.csv"
    rows.to_csv(manifest, index=False)
    out = tmp_path / "out"
    assert main(["analyze", str(manifest), "--out", str(out)]) == 1
    captured = capsys.readouterr()
    table = out / "trials.csv"
    assert captured.out == f"analyze: 0 ok, 0 partial, 2 error of 2 trials -> {table}\n"
    assert "does not exist" in captured.err
    trials = pd.read_csv(out / "trials.csv")
    assert list(trials.status) == ["error", "error"]


def test_exit_status_0_only_when_every_trial_is_ok(tiny_synth, tiny_analysis, tmp_path, capsys):
    trials = pd.read_csv(tiny_analysis / "trials.csv")
    assert (trials.status == "ok").all()  # the fixture's run returned 0
    rows = _absolute(_manifest_rows(tiny_synth), tiny_synth.parent).iloc[:1]
    manifest = tmp_path / "m.csv"
    rows.to_csv(manifest, index=False)
    assert main(["analyze", str(manifest), "--out", str(tmp_path / "o")]) == 0
    captured = capsys.readouterr()
    table = tmp_path / "o" / "trials.csv"
    assert captured.out == f"analyze: 1 ok, 0 partial, 0 error of 1 trials -> {table}\n"
    assert "error" not in captured.err


def test_workers_2_gives_identical_outputs(tiny_synth, tiny_analysis, tmp_path):
    out = tmp_path / "w2"
    assert main(["analyze", str(tiny_synth), "--out", str(out), "--workers", "2"]) == 0
    files1 = sorted(p.relative_to(tiny_analysis) for p in tiny_analysis.rglob("*") if p.is_file())
    files2 = sorted(p.relative_to(out) for p in out.rglob("*") if p.is_file())
    assert files1 == files2 and len(files1) > 4
    for rel in files1:
        assert (tiny_analysis / rel).read_bytes() == (out / rel).read_bytes(), rel


def test_resume_skips_unchanged_and_reanalyzes_changed_markers_init(tiny_synth, tmp_path, capsys):
    rows = _absolute(_manifest_rows(tiny_synth), tiny_synth.parent).iloc[:3].copy()
    for i, src in enumerate(rows.markers_init):
        dst = tmp_path / f"init{i}.csv"
        shutil.copyfile(src, dst)
        rows.iloc[i, rows.columns.get_loc("markers_init")] = str(dst)
    manifest = tmp_path / "manifest.csv"
    rows.to_csv(manifest, index=False)
    out = tmp_path / "out"
    assert main(["analyze", str(manifest), "--out", str(out)]) == 0
    ids = list(rows.trial_id)
    table1 = (out / "trials.csv").read_bytes()

    def stamps() -> dict[str, int]:
        return {f"{t}/{n}": (out / t / n).stat().st_mtime_ns for t in ids
                for n in ("inputs.json", "markers.csv", "kinematics.csv", "events.json")}

    before = stamps()
    capsys.readouterr()
    assert main(["analyze", str(manifest), "--out", str(out), "--resume"]) == 0
    assert "3 resumed" in capsys.readouterr().out
    assert stamps() == before
    assert (out / "trials.csv").read_bytes() == table1
    # move one marker of trial 1 by half a pixel: only that trial is analysed again
    init = pd.read_csv(tmp_path / "init1.csv")
    init.loc[0, "x_px"] += 0.5
    init.to_csv(tmp_path / "init1.csv", index=False)
    assert main(["analyze", str(manifest), "--out", str(out), "--resume"]) == 0
    assert "2 resumed" in capsys.readouterr().out
    after = stamps()
    for key in before:
        assert (after[key] == before[key]) == (not key.startswith(f"{ids[1]}/")), key
    # without --resume everything is analysed again
    assert main(["analyze", str(manifest), "--out", str(out)]) == 0
    assert "resumed" not in capsys.readouterr().out
    assert all(stamps()[k] != after[k] for k in after)


def test_unexpected_exception_becomes_an_error_row(tiny_synth, tmp_path, monkeypatch):
    import humanobs.pipeline

    real = humanobs.pipeline.analyze_trial
    first_id = _manifest_rows(tiny_synth).trial_id[0]

    def flaky(spec, out_dir, options):
        if spec.trial_id == first_id:
            raise RuntimeError("boom")
        return real(spec, out_dir, options)

    monkeypatch.setattr(humanobs.pipeline, "analyze_trial", flaky)
    rows = _absolute(_manifest_rows(tiny_synth), tiny_synth.parent).iloc[:2]
    manifest = tmp_path / "m.csv"
    rows.to_csv(manifest, index=False)
    assert main(["analyze", str(manifest), "--out", str(tmp_path / "o")]) == 1
    trials = pd.read_csv(tmp_path / "o" / "trials.csv", keep_default_na=False)
    assert list(trials.status) == ["error", "ok"]
    assert "internal error" in trials.error[0] and "RuntimeError: boom" in trials.error[0]


def test_map_counts_agree_with_trials_table(tiny_analysis, tmp_path, capsys):
    out = tmp_path / "figs" / "map.png"
    assert main(["map", str(tiny_analysis / "trials.csv"), "--out", str(out)]) == 0
    assert "map:" in capsys.readouterr().out
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and out.stat().st_size > 20_000
    counts = pd.read_csv(out.with_suffix(".csv"))
    assert list(counts.columns) == ["object_shape", "surface", "object_circumference_mm",
                                    "d_h_mean", "pattern", "n_subjects"]
    trials = pd.read_csv(tiny_analysis / "trials.csv", dtype={"subject": str})
    ok = trials[trials.status == "ok"]
    expected: dict[tuple, set] = {}
    for r in ok.itertuples():
        key = (r.object_shape, r.surface, float(r.object_circumference_mm), r.pattern)
        expected.setdefault(key, set()).add(r.subject)
    got = {(r.object_shape, r.surface, float(r.object_circumference_mm), r.pattern): r.n_subjects
           for r in counts.itertuples()}
    for key, subjects in expected.items():
        assert got[key] == len(subjects), key
    assert sum(got.values()) == sum(len(s) for s in expected.values())
    n_objects = len({k[:3] for k in expected})
    assert len(counts) == n_objects * counts.pattern.nunique()
    # the figure style may add a vector copy beside the PNG (scalegrasp_common.figstyle)
    names = {p.name for p in out.parent.iterdir()} - {"map.pdf"}
    assert names == {"map.csv", "map.csv.provenance.json", "map.png"}
    assert_records_installed_versions(sidecar(out.with_suffix(".csv")), "scalegrasp map")


def test_map_explicit_csv_and_errors(tiny_analysis, tmp_path, capsys):
    assert main(["map", str(tiny_analysis / "trials.csv"), "--out", str(tmp_path / "m.png"),
                 "--csv", str(tmp_path / "counts.csv")]) == 0
    assert (tmp_path / "counts.csv").is_file()
    broken = tmp_path / "broken.csv"
    pd.read_csv(tiny_analysis / "trials.csv").drop(columns=["pattern", "d_h"]).to_csv(
        broken, index=False)
    capsys.readouterr()
    assert main(["map", str(broken), "--out", str(tmp_path / "x.png")]) == 2
    err = capsys.readouterr().err
    assert str(broken) in err and "pattern" in err and "d_h" in err
    assert main(["map", str(tmp_path / "none.csv"), "--out", str(tmp_path / "x.png")]) == 2
    assert "does not exist" in capsys.readouterr().err
    assert not (tmp_path / "x.png").exists()


def test_plot_trial_command(tiny_analysis, tmp_path, capsys):
    trials = pd.read_csv(tiny_analysis / "trials.csv", dtype={"trial_id": str})
    tid = trials.loc[trials.status == "ok", "trial_id"].iloc[0]
    out = tmp_path / "trial.png"
    assert main(["plot-trial", str(tiny_analysis / tid), "--out", str(out)]) == 0
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and out.stat().st_size > 20_000
    assert main(["plot-trial", str(tiny_analysis / "nope"), "--out", str(out)]) == 2
    assert "not a trial folder" in capsys.readouterr().err


def test_labeled_video_and_resume_with_it(tiny_synth, tmp_path, capsys):
    from humanobs.video import probe_video

    rows = _absolute(_manifest_rows(tiny_synth), tiny_synth.parent).iloc[:1]
    manifest = tmp_path / "m.csv"
    rows.to_csv(manifest, index=False)
    out = tmp_path / "o"
    assert main(["analyze", str(manifest), "--out", str(out)]) == 0
    tid = rows.trial_id.iloc[0]
    assert not (out / tid / "labeled.avi").exists()
    capsys.readouterr()
    # asking for the labeled video now needs a new analysis
    assert main(["analyze", str(manifest), "--out", str(out), "--resume", "--labeled-video"]) == 0
    assert "resumed" not in capsys.readouterr().out
    trials = pd.read_csv(out / "trials.csv")
    info = probe_video(out / tid / "labeled.avi")
    assert info.n_frames == trials.n_frames[0]
    src = probe_video(rows.video.iloc[0])
    assert (info.width_px, info.height_px) == (src.width_px, src.height_px)
    # a run without --labeled-video can reuse it
    assert main(["analyze", str(manifest), "--out", str(out), "--resume"]) == 0
    assert "1 resumed" in capsys.readouterr().out
    assert not [p for p in out.rglob("*") if ".tmp" in p.name]
