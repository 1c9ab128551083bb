"""``scalegrasp compare`` end to end on two trials of the tiny analysis (short simulations)."""

from __future__ import annotations

import shutil
from pathlib import Path

import pandas as pd
import pytest

from scalegrasp.cli import main
from scalegrasp.compare import (
    COMPARISON_COLUMNS,
    METHODS,
    SUMMARY_COLUMNS,
    CompareOptions,
    make_tasks,
    robot_column,
    run_compare_task,
    select_trials,
)
from scalegrasp.errors import ScalegraspError
from transfer.hand import Hand


@pytest.fixture(scope="module")
def two_trials(tiny_analysis: Path, tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A results folder with the two smallest objects of the tiny analysis, plus one trial whose
    surface is unknown to the robot (its runs must become error rows, not stop the others)."""
    trials = pd.read_csv(tiny_analysis / "trials.csv")
    ok = trials[trials["status"] == "ok"].sort_values(["d_h", "trial_id"])
    keep = ok.head(2).copy()
    bad = ok.iloc[[0]].copy()
    bad["trial_id"] = "zz_bad_surface"
    bad["surface"] = "wood"
    out = tmp_path_factory.mktemp("cmp_results")
    for tid in keep["trial_id"]:
        shutil.copytree(tiny_analysis / tid, out / tid)
    shutil.copytree(tiny_analysis / keep["trial_id"].iloc[0], out / "zz_bad_surface")
    pd.concat([keep, bad]).to_csv(out / "trials.csv", index=False)
    return out


def test_compare_writes_table_summary_and_figure(two_trials: Path, tmp_path: Path,
                                                 capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "cmp"
    assert main(["compare", str(two_trials), "--out", str(out), "--max-sim-s", "20",
                 "--no-progress"]) == 0
    printed = capsys.readouterr().out
    assert "master_slave" in printed and "total:" in printed
    cmp = pd.read_csv(out / "comparison.csv")
    assert tuple(cmp.columns) == COMPARISON_COLUMNS
    assert len(cmp) == 3 * len(METHODS)
    assert set(cmp["method"]) == set(METHODS)
    good = cmp[cmp["trial_id"] != "zz_bad_surface"]
    assert set(good["status"]) <= {"ok", "timeout", "unstable", "unreachable", "aborted"}
    assert (good["d_robot"] - good["d_h"]).abs().max() < 1e-9  # same normalised size
    assert (good["wall_s"] > 0).all() and (good["sim_s"] <= 20.0 + 1e-6).all()
    bad = cmp[cmp["trial_id"] == "zz_bad_surface"]
    assert list(bad["status"]) == ["error"] * len(METHODS)
    assert bad["message"].str.contains("wood").all()
    summ = pd.read_csv(out / "summary.csv")
    assert tuple(summ.columns) == SUMMARY_COLUMNS
    rates = summ["success_rate"].dropna()
    assert ((rates >= 0) & (rates <= 1)).all()
    assert int(summ["n"].sum()) == len(good)
    assert int(summ["n_error"].sum()) == len(bad)
    assert (summ["n_success"] <= summ["n"]).all()
    png = (out / "comparison.png").read_bytes()
    assert png[:8] == b"\x89PNG\r\n\x1a\n" and len(png) > 10_000


def test_master_slave_run_is_deterministic(two_trials: Path) -> None:
    trials = select_trials(pd.read_csv(two_trials / "trials.csv")).head(1)
    opt = CompareOptions(max_sim_s=8.0, methods=("master_slave",))
    task = make_tasks(two_trials, trials, Hand.thesis(), opt)[0]
    a, b = run_compare_task(task), run_compare_task(task)
    a.pop("wall_s"), b.pop("wall_s")
    assert pd.Series(a).equals(pd.Series(b))  # NaN-aware, every field identical
    assert a["method"] == "master_slave" and a["status"] in ("ok", "timeout", "unstable")


def test_robot_object_has_the_trials_normalised_size() -> None:
    hand = Hand.thesis()
    col = robot_column("hexagon", "rubber", 0.5, hand)
    assert col.circumference_mm == pytest.approx(0.5 * 224.0)
    assert col.mu == pytest.approx(1.2) and col.mass_kg == pytest.approx(0.04)


def test_select_trials_limits_each_class() -> None:
    base = {"status": "ok", "d_h": 0.5, "object_shape": "circle", "surface": "paper",
            "object_circumference_mm": 70.0}
    trials = pd.DataFrame([base | {"trial_id": f"t{i}"} for i in (3, 1, 2)]
                          + [base | {"trial_id": "t9", "surface": "rubber"},
                             base | {"trial_id": "t0", "status": "error"}])
    sel = select_trials(trials, max_trials_per_class=2)
    assert list(sel["trial_id"]) == ["t1", "t2", "t9"]
    with pytest.raises(ScalegraspError, match="surface"):
        select_trials(trials.drop(columns=["surface"]))


def test_missing_results_dir_is_a_user_error(tmp_path: Path,
                                             capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["compare", str(tmp_path / "nope"), "--out", str(tmp_path / "o")]) == 2
    assert "trials.csv" in capsys.readouterr().err
