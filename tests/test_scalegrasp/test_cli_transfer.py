"""``scalegrasp transfer`` and ``--strategy`` on ``scalegrasp plan`` / ``scalegrasp replay``."""

import json

import pandas as pd
import pytest

from scalegrasp.cli import main
from test_cli_provenance import assert_records_installed_versions, sidecar
from transfer.observed import ObservedStrategy


def test_transfer_on_the_tiny_analysis(tiny_analysis, tmp_path, capsys):
    out = tmp_path / "strategy.json"
    assert main(["transfer", str(tiny_analysis), "--out", str(out)]) == 0
    s = ObservedStrategy.from_json(out.read_text())  # the strict reader: no extra key inside
    assert s.evidence["results_dir"] == str(tiny_analysis)
    assert_records_installed_versions(sidecar(out), "scalegrasp transfer")
    assert set(s.sources) >= {"direct_min_d", "delta_theta_p_deg", "adjustment_shapes"}
    text = capsys.readouterr().out
    assert "changed vs the defaults:" in text and "SPCM ramp:" in text
    assert "too few DAM trials" in text  # 8 trials hold fewer than 3 DAM trials


def test_transfer_with_hand_and_observed_c_boundary(tiny_analysis, tmp_path):
    from importlib.resources import files

    hand = files("scalegrasp.data") / "hands" / "thesis.toml"
    p = tmp_path / "hand.toml"
    p.write_text(hand.read_text().replace("d_tip_mm = 10.0", "d_tip_mm = 8.0"))
    out = tmp_path / "s.json"
    assert main(["transfer", str(tiny_analysis), "--hand", str(p), "--regrasp-boundary",
                 "observed", "--out", str(out)]) == 0
    d = json.loads(out.read_text())
    assert d["regrasp_boundary"] == "observed" and d["sources"]["regrasp_boundary"] == "observed"
    assert d["evidence"]["robot"]["d_tip_mm"] == 8.0


@pytest.mark.parametrize(
    ("setup", "message"),
    [
        ("missing", "does not exist"),
        ("empty", "not found"),
        ("columns", "lacks the columns"),
        ("no_ok", "no trial with status 'ok'"),
    ],
)
def test_transfer_errors(tmp_path, capsys, setup, message):
    res = tmp_path / "res"
    if setup != "missing":
        res.mkdir()
    if setup == "columns":
        pd.DataFrame({"trial_id": ["a"], "status": ["ok"], "d_h": [1.0]}).to_csv(
            res / "trials.csv", index=False)
    if setup == "no_ok":
        pd.DataFrame({"trial_id": ["a"], "status": ["error"], "error": ["x"], "pattern": [""],
                      "d_h": [1.0], "T_a_s": [None], "initial_adjustment": [False],
                      "object_shape": ["circle"], "surface": ["paper"]}).to_csv(
            res / "trials.csv", index=False)
    out = tmp_path / "s.json"
    assert main(["transfer", str(res), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: ") and message in err
    assert not out.exists()


def _strategy(tmp_path, **kw) -> str:
    p = tmp_path / "strategy.json"
    p.write_text(ObservedStrategy(**kw).to_json())
    return str(p)


def test_plan_with_strategy_changes_the_choice(tmp_path):
    args = ["plan", "--shape", "circle", "--h-object-mm", "20", "--mu", "0.3"]
    base, obs = tmp_path / "base.json", tmp_path / "obs.json"
    assert main([*args, "--out", str(base)]) == 0
    # d_robot = 0.28: DAM by default; the direct grasp from d = 0.25 on with this strategy
    strat = _strategy(tmp_path, direct_min_d=0.25, regrasp_max_d=0.2,
                      sources={"direct_min_d": "observed"})
    assert main([*args, "--strategy", strat, "--out", str(obs)]) == 0
    b, o = json.loads(base.read_text()), json.loads(obs.read_text())
    assert b["strategies"][0]["name"] == "dam" and "observed" not in b
    assert o["strategies"][0]["name"] == "direct" and o["guideline"]["size_group"] == "A"
    assert o["observed"]["direct_min_d"] == 0.25


@pytest.mark.parametrize(
    ("content", "message"),
    [
        ("{bad", "invalid"),
        ('{"version": 1, "delta_theta_p_deg": 400}', "delta_theta_p_deg"),
        (None, "cannot read strategy file"),
    ],
)
def test_plan_and_replay_with_a_bad_strategy(tmp_path, capsys, content, message):
    strat = tmp_path / "bad_strategy.json"
    if content is not None:
        strat.write_text(content)
    out = tmp_path / "plan.json"
    assert main(["plan", "--shape", "circle", "--h-object-mm", "20", "--mu", "0.3",
                 "--strategy", str(strat), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: ") and "bad_strategy.json" in err and message in err
    assert not out.exists()
    assert main(["plan", "--shape", "circle", "--h-object-mm", "20", "--mu", "0.3",
                 "--out", str(out)]) == 0
    res = tmp_path / "r.json"
    assert main(["replay", str(out), "--strategy", str(strat), "--out", str(res)]) == 2
    assert "bad_strategy.json" in capsys.readouterr().err and not res.exists()


def test_replay_with_strategy_replans_with_the_observed_ramp(tmp_path):
    plan = tmp_path / "plan.json"
    assert main(["plan", "--shape", "circle", "--h-object-mm", "32", "--mu", "0.7",
                 "--out", str(plan)]) == 0
    strat = _strategy(tmp_path, delta_theta_p_deg=42.5, ramp_duration_s=1.7)
    out = tmp_path / "result.json"
    assert main(["replay", str(plan), "--strategy", strat, "--mode", "ggs", "--max-sim-s", "40",
                 "--out", str(out)]) == 0
    r = json.loads(out.read_text())
    assert r["strategy_file"] == strat and r["replanned_strategies"][0] == "dam"
    assert r["status"] == "ok" and r["attempts"][0]["strategy"] == "dam"
    assert r["success"] is True  # 42.5 deg lies in this object's lift region (k_theta from it)
