"""`scalegrasp demo --quick --render`: the report, its files and the tables behind it.

One quick demo run (with the video of one grasp) is shared by the tests of this module (about
two minutes on one core).
"""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
from html.parser import HTMLParser
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from scalegrasp.cli import main
from scalegrasp.report import Layout, build_report
from scalegrasp.report_figures import (
    accuracy_tables,
    extract_frames,
    frame_times,
    plot_frames,
    plot_success_map,
    success_summary,
)


class _Links(HTMLParser):
    def __init__(self) -> None:
        super().__init__()
        self.links: list[str] = []
        self.images: list[str] = []

    def handle_starttag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        a = dict(attrs)
        if tag == "a" and a.get("href"):
            self.links.append(str(a["href"]))
        if tag == "img" and a.get("src"):
            self.images.append(str(a["src"]))


def _run_demo(out: Path) -> subprocess.CompletedProcess:
    """The CLI in a fresh process, as a user runs it: MuJoCo picks its OpenGL backend when first
    imported, and other tests in this process may have imported it without ``MUJOCO_GL``."""
    env = {k: v for k, v in os.environ.items() if k != "MUJOCO_GL"}  # the CLI picks egl
    proc = subprocess.run(
        [sys.executable, "-m", "scalegrasp", "demo", "--out", str(out), "--quick", "--render",
         "--workers", "1"], env=env, capture_output=True, text=True, check=False)
    assert proc.returncode == 0, proc.stderr[-3000:]
    return proc


@pytest.fixture(scope="module")
def demo(tmp_path_factory):
    out = tmp_path_factory.mktemp("demo") / "out"
    _run_demo(out)
    return Layout(out)


def _image_ok(path: Path) -> None:
    import matplotlib.image as mpimg

    img = mpimg.imread(path)
    assert img.ndim == 3 and img.shape[0] >= 100 and img.shape[1] >= 100, path
    rgb = img[..., :3].astype(float)
    assert float(rgb.std()) > 0.02, f"{path} looks blank"


def test_index_links_resolve_and_images_open(demo):
    text = demo.index.read_text(encoding="utf-8")
    parser = _Links()
    parser.feed(text)
    assert parser.links and parser.images
    assert "&lt;a href" not in text  # no link shown as escaped text
    for ref in parser.links + parser.images:
        assert not re.match(r"^[a-z]+:", ref) and not ref.startswith("/"), ref  # relative only
        assert (demo.root / ref).is_file(), ref
    for ref in parser.images:
        _image_ok(demo.root / ref)
    for section in ("1. Human observation", "2. Transfer", "3. Robot",
                    "4. Strategy transfer vs the baselines",
                    "5. Run info"):
        assert section in text
    # every figure the issue asks for is in the page
    for path in (demo.map_png, demo.trial_png, demo.guideline_png, demo.spcm_png,
                 demo.success_png):
        assert demo.rel(path) in parser.images, path
    # the rendered grasp: its frames and the video are in the page
    assert demo.rel(demo.frames_png) in parser.images and demo.rel(demo.video) in parser.links
    assert f'<video controls muted preload="metadata" width="640" src="{demo.rel(demo.video)}"' \
        in text
    assert not [p for p in demo.root.rglob("*") if ".tmp" in p.name]


def test_human_tables_are_sane(demo):
    counts = pd.read_csv(demo.map_csv)
    assert (counts["n_subjects"] >= 0).all() and counts["n_subjects"].sum() >= 1
    assert (counts["d_h_mean"] > 0).all()
    per = pd.read_csv(demo.accuracy_csv)
    assert len(per) == 5 and (per["d_h"] > 0).all()
    summary = pd.read_csv(demo.accuracy_summary_csv).iloc[0]
    assert 0.0 <= summary["pattern_accuracy"] <= 1.0
    assert summary["n_ok"] <= summary["n_trials"] == 5
    confusion = pd.read_csv(demo.confusion_csv)
    counts_only = confusion.drop(columns=["true_pattern", "recall"])
    assert (counts_only.to_numpy() >= 0).all()
    assert counts_only.to_numpy().sum() == summary["n_ok"]
    recall = confusion["recall"].dropna()
    assert ((recall >= 0) & (recall <= 1)).all()
    # the quick set has one trial of each pattern (synth's fixed allocation)
    assert sorted(per["true_pattern"]) == sorted(["direct", "sliding", "rolling", "regrasping",
                                                   "dam"])


def test_transfer_and_robot_tables_are_sane(demo):
    plans = pd.read_csv(demo.plans_csv)
    assert len(plans) == 4 and (plans["d_obj"] > 0).all() and (plans["d_robot"] > 0).all()
    assert set(plans["surface"]) == {"paper", "rubber"}
    for pid in plans["id"]:
        assert (demo.plans_dir / f"{pid}.json").is_file()
    spcm = pd.read_csv(demo.spcm_summary_csv)
    for col in ("sufficient_fraction", "csm_fraction"):
        assert spcm[col].between(0, 1).all()
    cells = pd.read_csv(demo.spcm_csv)
    assert set(cells["sufficient"]) <= {0, 1} and (cells["k_theta_Nm_per_rad"] > 0).all()
    results = pd.read_csv(demo.results_csv)
    assert len(results) == 4 and set(results["success"]) <= {0, 1}
    assert set(results["status"]) <= {"ok", "timeout", "unstable", "error"}
    summary = pd.read_csv(demo.success_summary_csv)
    assert summary["success_rate"].between(0, 1).all()
    total = summary[summary["shape"] == "all"].iloc[0]
    assert total["n"] == 4 and total["n_success"] == results["success"].sum()
    info = json.loads(demo.run_json.read_text())
    assert info["seed"] == 0 and info["quick"] is True and info["total_wall_s"] > 0
    assert {s["stage"] for s in info["stages"]} >= {"synthesize", "analyze", "plan", "simulate"}
    assert all(s["wall_s"] >= 0 for s in info["stages"])


_G_M_PER_S2 = 9.81
_LINKS_MM = (40.0, 25.0, 25.0)  # the thesis hand


def test_plans_csv_names_group_and_torques_of_every_plan(demo):
    plans = pd.read_csv(demo.plans_csv, keep_default_na=False)
    assert len(plans) == 4 and (plans["error"] == "").all()
    for _, row in plans.iterrows():
        raw = json.loads((demo.plans_dir / f"{row['id']}.json").read_text())
        g = raw["guideline"]
        assert re.fullmatch(r"(A|B1|B2|C1|C2)/(D1|D2)", row["group"])
        assert row["group"] == f"{g['size_group']}/{g['shape_group']}"
        # tau_j = tau_norm_j * m_B g l_j for every joint (Sec. 2.3's normalisation)
        tau_norm = [float(v) for v in row["tau_norm"].split(" / ")]
        m_kg = raw["column"]["mass_kg"]
        expected = [t * m_kg * _G_M_PER_S2 * l / 1000.0 for t, l in zip(tau_norm, _LINKS_MM,
                                                                         strict=True)]
        fingers = [[float(v) for v in f.split(" / ")] for f in row["tau_Nm"].split("; ")]
        assert fingers and all(f == pytest.approx(expected, abs=1e-4) for f in fingers)
        assert row["strategies"].split(" > ") == [s["name"] for s in raw["strategies"]]
        if row["strategies"].startswith("dam"):
            assert float(row["k_theta_Nm_per_rad"]) > 0 and float(row["delta_theta_p_deg"]) > 0


def test_run_json_and_report_record_the_versions(demo):
    import importlib.metadata as md

    import cv2
    import mujoco

    info = json.loads(demo.run_json.read_text())
    v = info["provenance"]["versions"]
    assert info["provenance"]["command"] == "scalegrasp demo"
    assert v["mujoco"] == mujoco.__version__ and v["numpy"] == np.__version__
    assert v["opencv"].startswith(cv2.__version__) and v["scalegrasp"] == md.version("scalegrasp")
    assert all(s["cpu_s"] >= 0 for s in info["stages"]) and info["total_cpu_s"] > 0
    text = demo.index.read_text(encoding="utf-8")
    assert f"MuJoCo {mujoco.__version__}, numpy {np.__version__}, OpenCV {v['opencv']}" in text


def test_report_has_headline_legend_and_collapsed_tables(demo):
    from robot.success import OUTCOMES

    text = demo.index.read_text(encoding="utf-8")
    results = pd.read_csv(demo.results_csv)
    head = text[text.index('<div class="headline">'):]
    head = head[:head.index("</div>")]
    assert f"Strategy transfer grasped {int(results['success'].sum())} of 4 simulated" in head
    legend = text[text.index("How to read the results"):text.index("1. Human observation")]
    for name in ("I_a", "I_b", "L_gap_mm", *OUTCOMES):
        assert name in legend, name
    runs = pd.read_csv(demo.comparison_csv)
    if len(runs) > 12:  # a long table is collapsed
        assert re.search(r"<details><summary>every comparison run: \d+ rows", text)


def test_demo_video_is_h264_and_rendering_does_not_change_the_grasp(demo):
    import av
    import cv2

    from robot.replay import ReplayOptions, replay
    from transfer.plan import Plan

    with av.open(str(demo.video)) as container:
        assert container.streams.video[0].codec_context.name == "h264"
    cap = cv2.VideoCapture(str(demo.video))
    n = 0
    while cap.read()[0]:
        n += 1
    rendered = json.loads((demo.root / "robot" / "render.json").read_text())["result"]
    assert n == int(rendered["sim_time_s"] * 20.0 + 1e-6) + 1  # 20 frames per simulated second
    # the sweep's result for the object is the rendered run; an unrendered replay agrees
    plan = Plan.from_dict(json.loads((demo.plans_dir / "circle-d2.4-paper.json").read_text()))
    plain = replay(plan, options=ReplayOptions(max_sim_s=60.0))
    for key in ("success", "strategy", "sim_steps", "outcome", "I_a", "I_b"):
        assert plain[key] == rendered[key], key
    frames = pd.read_csv(demo.frames_csv)
    assert len(frames) >= 2 and frames["frame"].max() < n


def test_comparison_tables_when_available(demo):
    info = json.loads(demo.run_json.read_text())
    if info["compare"]["status"] != "ok":
        assert "Not available: the comparison" in demo.index.read_text()
        return
    summary = pd.read_csv(demo.comparison_summary_csv)
    if "success_rate" in summary.columns:
        assert summary["success_rate"].dropna().between(0, 1).all()
    _image_ok(demo.comparison_png)
    runs = pd.read_csv(demo.comparison_csv)
    text = demo.index.read_text(encoding="utf-8")
    for method in dict.fromkeys(runs["method"]):  # the headline counts every method
        n = int((runs["method"] == method).sum())
        assert re.search(rf"{method} \d+/{n}\b", text), method


def test_rerun_reuses_unchanged_results(demo):
    mtime = demo.video.stat().st_mtime_ns
    _run_demo(demo.root)
    info = json.loads(demo.run_json.read_text())
    assert info["render"] == {"status": "ok", "object": "circle-d2.4-paper", "message": "reused"}
    assert demo.video.stat().st_mtime_ns == mtime
    by = {s["stage"]: s for s in info["stages"]}
    assert by["synthesize"]["status"] == "reused"
    assert "5 reused" in by["analyze"]["note"]
    results = pd.read_csv(demo.results_csv)
    stored = results["status"] != "error"  # a run that raised is tried again
    assert stored.any() and results.loc[stored, "reused"].eq(1).all()
    assert by["compare"]["status"] in ("reused", "skipped")


def test_demo_rejects_bad_arguments(tmp_path, capsys):
    assert main(["demo", "--out", str(tmp_path / "x"), "--trials", "0"]) == 2
    assert "--trials" in capsys.readouterr().err
    f = tmp_path / "file"
    f.write_text("")
    assert main(["demo", "--out", str(f), "--quick"]) == 2


# ------------------------------------------------------------------ report pieces on their own


def test_accuracy_tables_count_hits_and_t_a_error(tmp_path):
    truth = tmp_path / "truth"
    for tid, t_a in (("a", 2.0), ("b", None), ("c", 1.5)):
        (truth / tid).mkdir(parents=True)
        (truth / tid / "events.json").write_text(json.dumps({"T_a_s": t_a}))
    trials = pd.DataFrame({
        "trial_id": ["a", "b", "c", "d"], "status": ["ok", "ok", "ok", "error"],
        "pattern": ["dam", "direct", "regrasping", None],
        "true_pattern": ["dam", "sliding", "dam", "direct"], "d_h": [0.3, 0.7, 0.4, 1.2],
        "T_a_s": [2.25, None, None, None], "object_shape": "circle", "surface": "paper",
    })
    per, confusion, summary = accuracy_tables(trials, truth)
    assert per["correct"].tolist() == [1, 0, 0, 0]
    assert per.loc[0, "T_a_error_s"] == pytest.approx(0.25)
    s = summary.iloc[0]
    assert s["n_ok"] == 3 and s["pattern_accuracy"] == pytest.approx(1 / 3, abs=1e-3)
    assert s["n_dam_true"] == 2 and s["T_a_detected"] == 1
    assert s["T_a_mae_s"] == pytest.approx(0.25)
    conf = confusion.set_index("true_pattern")
    assert conf.loc["dam", "dam"] == 1 and conf.loc["dam", "regrasping"] == 1
    assert conf.loc["sliding", "direct"] == 1 and conf.loc["dam", "recall"] == 0.5
    assert conf.loc["direct"].drop("recall").sum() == 0  # error rows are not counted


def test_success_summary_and_map(tmp_path):
    results = pd.DataFrame({
        "shape": ["circle", "circle", "triangle", "triangle"], "d_obj": [1.2, 2.4, 1.2, 2.4],
        "surface": ["paper", "paper", "paper", "rubber"], "mu": [0.4, 0.4, 0.4, 1.2],
        "success": [1, 0, 1, 0], "status": ["ok", "ok", "ok", "error"],
        "executed": ["dam", "sliding", "dam_rotating", ""],
    })
    s = success_summary(results).set_index(["surface", "shape"])
    assert s.loc[("paper", "circle"), "success_rate"] == 0.5
    assert s.loc[("paper", "triangle"), "success_rate"] == 1.0
    assert s.loc[("all", "all"), "n"] == 4 and s.loc[("all", "all"), "n_success"] == 2
    path = plot_success_map(results, tmp_path / "m.png")
    _image_ok(path)


def test_frame_times_and_extraction(tmp_path):
    import cv2

    phases = [{"phase": "open", "t_start_s": 0.0}, {"phase": "descend", "t_start_s": 0.5},
              {"phase": "descend", "t_start_s": 0.7}, {"phase": "grasp", "t_start_s": 1.0}]
    marks = frame_times(phases, 1.5)
    assert marks == [(0.0, "open"), (0.5, "descend"), (1.0, "grasp"), (1.5, "end")]
    assert len(frame_times(phases * 5, 9.0, max_frames=4)) == 4
    # a 2 s video at 10 fps whose brightness encodes the frame number
    video = tmp_path / "v.avi"
    w = cv2.VideoWriter(str(video), cv2.VideoWriter_fourcc(*"MJPG"), 10.0, (160, 120))
    for k in range(20):
        img = np.full((120, 160, 3), 10 * k, np.uint8)
        img[:10, :10] = 255
        w.write(img)
    w.release()
    frames = extract_frames(video, marks, tmp_path / "frames", root=tmp_path)
    assert frames["frame"].tolist() == [0, 5, 10, 15]
    for f, k in zip(frames["file"], frames["frame"], strict=True):
        img = cv2.imread(str(tmp_path / f))
        assert abs(float(img[60, 80].mean()) - 10 * k) < 8
    _image_ok(plot_frames(frames, tmp_path, tmp_path / "sheet.png", title="t"))


def test_render_choice_prefers_the_default_object_then_a_dam_success():
    from scalegrasp.demo_robot import render_choice

    frame = pd.DataFrame({"id": ["circle-d2.4-paper", "hexagon-d4-paper", "circle-d8-paper"],
                          "success": [0, 1, 1], "executed": ["sliding", "dam", "direct"]})
    assert render_choice(frame) == "hexagon-d4-paper"
    frame.loc[0, "success"] = 1
    assert render_choice(frame) == "circle-d2.4-paper"
    frame["executed"] = "direct"
    frame.loc[0, "success"] = 0
    assert render_choice(frame) == "hexagon-d4-paper"
    assert render_choice(frame.assign(success=0)) is None


def test_report_says_not_available_for_missing_artefacts(tmp_path):
    lay = Layout(tmp_path)
    index = build_report(lay, {"seed": 3, "trials": 0})
    text = index.read_text()
    assert "Not available: the analysis did not run" in text
    assert "Not available: the comparison" in text
    assert text.count("Not available") >= 5


def test_report_shows_a_dash_for_indices_of_objects_not_held(tmp_path):
    lay = Layout(tmp_path)
    lay.results_csv.parent.mkdir(parents=True)
    rows = [{"id": f"circle-d{k}-paper", "shape": "circle", "surface": "paper", "d_obj": k,
             "success": int(k % 2 == 0), "outcome": "enveloped" if k % 2 == 0 else "dropped",
             "status": "ok", "I_a": 0.1234 if k % 2 == 0 else 21711.5, "I_b": 0.9}
            for k in range(1, 21)]
    pd.DataFrame(rows).to_csv(lay.results_csv, index=False)
    lay.comparison_csv.parent.mkdir(parents=True)
    pd.DataFrame({"method": ["joint_copy", "joint_copy", "transfer", "transfer"],
                  "success": [False, False, True, False],
                  "outcome": ["dropped", "on_table", "enveloped", "fingertip"],
                  "I_a": [3.0e4, 2.0, 0.2, 0.9], "why": ["fell", "untouched", "", "tips"]}
                 ).to_csv(lay.comparison_csv, index=False)
    text = build_report(lay, {"seed": 0, "trials": 1, "compare": {"status": "ok"}}).read_text()
    assert "— (dropped)" in text and "0.1234" in text
    assert "2.171e+04" not in text and "21711" not in text and "3e+04" not in text
    assert "Strategy transfer grasped 10 of 20 simulated objects" in text
    assert "joint_copy 0/2, transfer 1/2" in text
    # the 20-row table is collapsed, the 4-row comparison is not
    assert re.search(r"<details><summary>every simulated grasp[^<]*: 20 rows", text)
    assert "<details><summary>every comparison run" not in text
