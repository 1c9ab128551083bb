"""``scalegrasp plan`` -> ``scalegrasp replay`` end to end."""

import json

from scalegrasp.cli import main


def test_plan_then_replay_writes_a_result(tmp_path):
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


def test_replay_of_a_malformed_plan_is_a_user_error(tmp_path, capsys):
    bad = tmp_path / "plan.json"
    bad.write_text('{"version": 1}')
    out = tmp_path / "r.json"
    assert main(["replay", str(bad), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: ") and "plan.json" in err
    assert not out.exists()
