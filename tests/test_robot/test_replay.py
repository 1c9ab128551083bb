"""Replaying a transfer Plan on the simulated hand."""

import json

import pytest

from robot.exceptions import InvalidCommand
from robot.replay import ReplayOptions, kit_from_plan, load_plan, replay
from transfer import Column, Hand, section_from_height
from transfer.ggs import ApproachParams
from transfer.plan import make_plan

FAST = ApproachParams(descent_speed_mm_per_s=60.0, slide_speed_mm_per_s=25.0)


@pytest.fixture(scope="module")
def hexagon_plan():
    col = Column.from_mu(section_from_height("hexagon", 24.0), 0.4)
    return make_plan(col, Hand(), approach=FAST)


def test_kit_takes_the_plans_parameters(hexagon_plan):
    kit = kit_from_plan(hexagon_plan)
    assert kit.tau_norm == hexagon_plan.torque.normalized
    assert kit.approach.follow_speed_mm_per_s == 25.0
    assert kit.ramp.k_theta_Nm_per_rad == hexagon_plan.spcm.k_theta_Nm_per_rad
    assert kit.ramp.delta_theta_p_deg == hexagon_plan.spcm.delta_theta_p_deg
    assert kit.dither == hexagon_plan.dither


def test_replay_runs_the_ggs_choice_and_reports_like_simulate(hexagon_plan):
    r = replay(hexagon_plan, options=ReplayOptions(max_sim_s=40.0))
    assert hexagon_plan.strategies[0].name == "dam"
    assert r["status"] == "ok" and r["success"] and r["outcome"] == "enveloped"
    for key in ("I_a", "I_b", "L_gap_mm", "lifted", "phases", "sim_steps", "wall_s", "trace"):
        assert key in r
    assert [a["strategy"] for a in r["attempts"]] == ["dam"]
    assert r["trace"][0]["source"] == "ggs"
    names = [p["phase"] for p in r["phases"]]
    assert names[:3] == ["open", "descend", "follow"] and "spcm" in names
    json.dumps(r)  # JSON-ready


def test_a_short_time_limit_gives_timeout_with_the_fields(hexagon_plan):
    r = replay(hexagon_plan, options=ReplayOptions(max_sim_s=1.0))
    assert r["status"] == "timeout" and not r["success"]
    assert r["sim_time_s"] == pytest.approx(1.0, abs=0.01)
    assert "I_a" in r and r["outcome"] in ("on_table", "dropped", "fingertip", "enveloped")


def test_bad_plan_files_are_reported_by_name(tmp_path, hexagon_plan):
    with pytest.raises(InvalidCommand, match="cannot read plan file .*missing.json"):
        load_plan(tmp_path / "missing.json")
    bad = tmp_path / "bad.json"
    bad.write_text("{not json")
    with pytest.raises(InvalidCommand, match="bad.json.*not a valid plan"):
        load_plan(bad)
    d = hexagon_plan.to_dict()
    del d["column"]
    part = tmp_path / "part.json"
    part.write_text(json.dumps(d))
    with pytest.raises(InvalidCommand, match="part.json.*column"):
        load_plan(part)
    ok = tmp_path / "ok.json"
    ok.write_text(hexagon_plan.to_json())
    assert load_plan(ok).strategy_names == hexagon_plan.strategy_names
    with pytest.raises(InvalidCommand, match="replay mode"):
        ReplayOptions(mode="sideways")
