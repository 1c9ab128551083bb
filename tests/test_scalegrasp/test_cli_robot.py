"""End-to-end CLI: ``scalegrasp model export`` and ``scalegrasp simulate`` (+ headless video)."""

import json
import os
import subprocess
import sys

import mujoco
import pytest

from scalegrasp.cli import main
from test_cli_provenance import assert_records_installed_versions


def test_model_export_writes_a_loadable_scene(tmp_path, capsys):
    out = tmp_path / "scene.xml"
    rc = main(
        [
            "model",
            "export",
            "--shape",
            "hexagon",
            "--h-object-mm",
            "24",
            "--mu",
            "0.4",
            "--mass-kg",
            "0.05",
            "--out",
            str(out),
        ]
    )
    assert rc == 0
    m = mujoco.MjModel.from_xml_path(str(out))
    assert m.nu == 20 and m.npair == 27
    bid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "object")
    assert m.body_mass[bid] == pytest.approx(0.05)
    first = out.read_text().splitlines()[0]
    assert first.startswith("<!-- written by scalegrasp model export: ")
    assert f"mujoco {mujoco.__version__}" in first
    assert capsys.readouterr().out == (
        f"model export: hexagon H 24 mm, mu 0.4, 0.05 kg, hand thesis (D_tip 10 mm) -> {out} "
        f"(view: python -m mujoco.viewer --mjcf {out})\n")


def test_the_viewer_command_exists_in_the_installed_mujoco():
    """The command the summary line (and README) names: MuJoCo's viewer takes ``--mjcf``."""
    proc = subprocess.run([sys.executable, "-m", "mujoco.viewer", "--help"],
                          capture_output=True, text=True, check=False)
    assert proc.returncode == 0, proc.stderr
    assert "--mjcf" in proc.stdout


def test_model_export_rejects_a_bad_shape(tmp_path, capsys):
    rc = main(
        [
            "model",
            "export",
            "--shape",
            "blob",
            "--h-object-mm",
            "24",
            "--mu",
            "0.4",
            "--out",
            str(tmp_path / "x.xml"),
        ]
    )
    assert rc == 2
    err = capsys.readouterr().err
    assert err.startswith("usage: scalegrasp model export ")
    assert "scalegrasp model export: error: argument --shape: unknown shape 'blob'" in err
    assert not (tmp_path / "x.xml").exists()


def test_simulate_writes_the_result_json(tmp_path, capsys):
    out = tmp_path / "result.json"
    rc = main(
        [
            "simulate",
            "--shape",
            "circle",
            "--h-object-mm",
            "32",
            "--mu",
            "0.7",
            "--strategy",
            "rolling",
            "--tau-norm",
            "2.0",
            "1.5",
            "--out",
            str(out),
        ]
    )
    assert rc == 0
    res = json.loads(out.read_text())
    for key in (
        "success",
        "status",
        "outcome",
        "I_a",
        "I_b",
        "L_gap_mm",
        "lifted",
        "phases",
        "sim_steps",
        "wall_s",
    ):
        assert key in res
    assert res["status"] == "ok" and res["success"] is True and res["outcome"] == "enveloped"
    assert res["phases"][0]["phase"] == "open" and res["sim_steps"] > 1000
    assert_records_installed_versions(res["provenance"], "scalegrasp simulate")
    line = capsys.readouterr().out
    assert line.startswith("simulate: circle H 32 mm, mu 0.7, 0.04 kg, hand thesis: rolling grasp: "
                           "succeeded (enveloped): the object was lifted and is held enveloped")
    assert line.endswith(f"; I_a {res['I_a']:.2f}, I_b {res['I_b']:.2f} -> {out}\n")
    assert line.count("\n") == 1


def test_every_outcome_of_the_judgement_has_a_meaning():
    from robot.success import OUTCOMES
    from scalegrasp.commands.simulate import OUTCOME_MEANINGS

    assert set(OUTCOME_MEANINGS) == {*OUTCOMES, "unknown"}  # unknown: a diverged run


def test_simulate_failure_line_says_what_the_failure_means(tmp_path, capsys):
    """README's old example: the sliding grasp of a 32 mm cylinder ends on the fingertips."""
    out = tmp_path / "r.json"
    assert main(["simulate", "--shape", "circle", "--h-object-mm", "32", "--mu", "0.7",
                 "--strategy", "sliding", "--out", str(out)]) == 0
    res = json.loads(out.read_text())
    line = capsys.readouterr().out
    assert res["success"] is False and res["status"] == "ok"
    # the line states the judgement of the file, in words
    meaning = {"fingertip": "stayed on the fingertips, not enveloped",
               "dropped": "fell out of the hand", "on_table": "never left the table"}
    assert f"sliding grasp: failed ({res['outcome']}): " in line
    assert meaning[res["outcome"]] in line


def _dam_args(out, *extra: str, mu: str = "0.1") -> list[str]:
    return ["simulate", "--shape", "circle", "--h-object-mm", "20", "--mu", mu,
            "--strategy", "dam", *extra, "--out", str(out)]


def test_simulate_timeout_and_bad_parameters(tmp_path, capsys):
    out = tmp_path / "r.json"
    assert main(_dam_args(out, "--max-sim-s", "0.2")) == 0
    assert json.loads(out.read_text())["status"] == "timeout"
    assert ("dam grasp: failed (timeout): the strategy did not finish within --max-sim-s 0.2 s"
            in capsys.readouterr().out)
    rc = main(_dam_args(out, "--delta-theta-p-deg", "-5"))
    assert rc == 2 and "delta_theta_p" in capsys.readouterr().err
    assert main(_dam_args(out, mu="-1")) == 2


def test_simulate_renders_a_headless_video(tmp_path):
    video, out = tmp_path / "run.mp4", tmp_path / "r.json"
    env = {k: v for k, v in os.environ.items() if k != "MUJOCO_GL"}  # the CLI picks egl
    proc = subprocess.run(
        [
            sys.executable,
            "-m",
            "scalegrasp",
            "simulate",
            "--shape",
            "circle",
            "--h-object-mm",
            "32",
            "--mu",
            "0.7",
            "--strategy",
            "sliding",
            "--max-sim-s",
            "0.3",
            "--video",
            str(video),
            "--out",
            str(out),
        ],
        env=env,
        capture_output=True,
        text=True,
        check=False,
    )
    assert proc.returncode == 0, proc.stderr
    import cv2

    cap = cv2.VideoCapture(str(video))
    assert int(cap.get(cv2.CAP_PROP_FRAME_COUNT)) >= 8  # 0.3 s at 30 fps
    ok, frame = cap.read()
    assert ok and frame.shape == (480, 640, 3) and frame.std() > 5  # a real picture


def test_simulate_runs_the_regrasping_grasp(tmp_path):
    # Group C_1 (d_robot < pi D_tip / L_r): 16 mm cylinder on paper, Fig. 2.18's phases.
    out = tmp_path / "r.json"
    rc = main(["simulate", "--shape", "circle", "--h-object-mm", "16", "--mu", "0.4",
               "--strategy", "regrasping", "--out", str(out)])
    assert rc == 0
    r = json.loads(out.read_text())
    phases = [p["phase"] for p in r["phases"]]
    assert phases[-5:] == ["release", "swing", "insert", "grasp", "table_down"]
    assert r["success"] is True and r["status"] == "ok"


def test_model_export_takes_a_hand_preset(tmp_path, capsys):
    """--hand thesis-ch2: the Ch. 2 hand's 6 mm fingertips and links (radius 3 mm) in the scene."""
    out = tmp_path / "scene.xml"
    base = ["model", "export", "--shape", "circle", "--h-object-mm", "32", "--mu", "0.7"]
    assert main([*base, "--hand", "thesis-ch2", "--out", str(out)]) == 0
    m = mujoco.MjModel.from_xml_path(str(out))
    gid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "f0_l2")
    assert m.geom_size[gid][0] == pytest.approx(0.003)
    assert main([*base, "--hand", "thumb", "--out", str(tmp_path / "x.xml")]) == 2
    assert "unknown hand 'thumb'" in capsys.readouterr().err
