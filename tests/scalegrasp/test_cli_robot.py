"""End-to-end CLI: ``scalegrasp model export`` and ``scalegrasp simulate`` (+ headless video)."""

import json
import os
import subprocess
import sys

import mujoco
import pytest

from scalegrasp.cli import main


def test_model_export_writes_a_loadable_scene(tmp_path):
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
    assert "unknown shape 'blob'" in capsys.readouterr().err
    assert not (tmp_path / "x.xml").exists()


def test_simulate_writes_the_result_json(tmp_path):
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


def _dam_args(out, *extra: str, mu: str = "0.1") -> list[str]:
    return ["simulate", "--shape", "circle", "--h-object-mm", "20", "--mu", mu,
            "--strategy", "dam", *extra, "--out", str(out)]


def test_simulate_timeout_and_bad_parameters(tmp_path, capsys):
    out = tmp_path / "r.json"
    assert main(_dam_args(out, "--max-sim-s", "0.2")) == 0
    assert json.loads(out.read_text())["status"] == "timeout"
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
