"""``scalegrasp plan`` -> ``scalegrasp replay`` end to end: result, provenance, summary line, and
the H.264 video that browsers play."""

import json
import math
import os
import subprocess
import sys

from scalegrasp.cli import main
from scalegrasp_common.provenance import versions


def test_plan_then_replay_writes_a_result(tmp_path, capsys):
    plan = tmp_path / "plan.json"
    assert main(["plan", "--shape", "circle", "--h-object-mm", "32", "--mu", "0.7",
                 "--out", str(plan)]) == 0
    out = tmp_path / "result.json"
    assert main(["replay", str(plan), "--mode", "ggs", "--max-sim-s", "40",
                 "--out", str(out)]) == 0
    r = json.loads(out.read_text())
    assert r["status"] == "ok" and r["success"] is True
    assert r["attempts"][0]["strategy"] == "dam" and r["plan"] == str(plan)
    assert {"I_a", "I_b", "L_gap_mm", "lifted", "phases", "sim_steps", "wall_s", "trace"} <= set(r)
    assert r["provenance"]["command"] == "scalegrasp replay"
    v = r["provenance"]["versions"]
    assert v == versions() and v["mujoco"] and v["numpy"] and v["opencv"] and v["scalegrasp"]
    line = capsys.readouterr().out.strip().splitlines()[-1]
    assert line == f"replay: circle H=32 mm -> dam: grasped (enveloped), {out}"


def test_replay_of_a_malformed_plan_is_a_user_error(tmp_path, capsys):
    bad = tmp_path / "plan.json"
    bad.write_text('{"version": 1}')
    out = tmp_path / "r.json"
    assert main(["replay", str(bad), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: ") and "plan.json" in err
    assert not out.exists()


def _replay_video(tmp_path, max_sim_s: str):
    from scalegrasp.cli import main

    plan = tmp_path / "plan.json"
    assert main(["plan", "--shape", "circle", "--h-object-mm", "20", "--mu", "0.4",
                 "--out", str(plan)]) == 0
    video, out = tmp_path / "run.mp4", tmp_path / "result.json"
    env = {k: v for k, v in os.environ.items() if k != "MUJOCO_GL"}  # the CLI picks egl
    proc = subprocess.run(
        [sys.executable, "-m", "scalegrasp", "replay", str(plan), "--max-sim-s", max_sim_s,
         "--video", str(video), "--out", str(out)],
        env=env, capture_output=True, text=True, check=False)
    return proc, video, out


def test_replay_video_is_h264_with_one_frame_per_period(tmp_path):
    import av
    import cv2

    proc, video, out = _replay_video(tmp_path, "0.5")
    assert proc.returncode == 0, proc.stderr
    result = json.loads(out.read_text())
    # a frame at every multiple of 1/30 s up to the end of the run (both ends included)
    expected = math.floor(result["sim_time_s"] * 30.0 + 1e-6) + 1
    assert expected == 16
    with av.open(str(video)) as container:
        stream = container.streams.video[0]
        assert stream.codec_context.name == "h264"
        assert stream.codec_context.pix_fmt == "yuv420p"
        assert (stream.width, stream.height) == (640, 480)
    data = video.read_bytes()
    assert data[4:8] == b"ftyp"
    assert 0 < data.find(b"moov") < data.find(b"mdat")  # +faststart: the index comes first
    cap = cv2.VideoCapture(str(video))
    frames = []
    ok, img = cap.read()
    while ok:
        frames.append(img)
        ok, img = cap.read()
    assert len(frames) == expected
    assert frames[0].shape == (480, 640, 3) and frames[-1].std() > 5  # a real picture
    # per-frame progress on stderr, and one summary line that says what the failure means
    assert f"{expected}/{expected}" in proc.stderr and "frame" in proc.stderr
    line = proc.stdout.strip().splitlines()[-1]
    assert line.startswith("replay: circle H=20 mm -> ")
    assert "failed (timeout): the simulated-time limit was reached" in line
    assert result["provenance"]["command"] == "scalegrasp replay"
    assert not list(tmp_path.glob(".*tmp*"))


def test_video_suffix_must_be_a_video_format(tmp_path, capsys):
    from scalegrasp.cli import main

    plan = tmp_path / "plan.json"
    assert main(["plan", "--shape", "circle", "--h-object-mm", "20", "--mu", "0.4",
                 "--out", str(plan)]) == 0
    bad = tmp_path / "run.gif"
    rc = main(["replay", str(plan), "--max-sim-s", "0.1", "--video", str(bad),
               "--out", str(tmp_path / "r.json")])
    err = capsys.readouterr().err
    assert rc == 2 and "run.gif" in err and ".mp4" in err and not bad.exists()
