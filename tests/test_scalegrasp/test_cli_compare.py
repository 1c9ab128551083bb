"""``scalegrasp compare`` end to end on two trials of the tiny analysis (short simulations)."""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from scalegrasp.cli import main
from scalegrasp.compare import (
    BIN_SUMMARY_COLUMNS,
    COMPARISON_COLUMNS,
    METHODS,
    OUTCOME_COUNT_COLUMNS,
    OUTCOME_LABELS,
    SUMMARY_COLUMNS,
    CompareOptions,
    count_outcomes,
    d_h_bin,
    make_tasks,
    outcome_label,
    robot_column,
    run_compare_task,
    select_trials,
    summarize_by_bin,
    why_text,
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
    assert "joint_copy" in printed and "position_retarget" in printed and "total:" in printed
    cmp = pd.read_csv(out / "comparison.csv", keep_default_na=False, na_values=[""])
    assert tuple(cmp.columns) == COMPARISON_COLUMNS
    assert len(cmp) == 3 * len(METHODS)
    assert set(cmp["method"]) == set(METHODS)
    good = cmp[cmp["trial_id"] != "zz_bad_surface"]
    assert set(good["status"]) <= {"ok", "timeout", "unstable", "unreachable", "aborted"}
    assert (good["d_robot"] - good["d_h"]).abs().max() < 1e-9  # same normalised size
    assert (good["wall_s"] > 0).all() and (good["sim_s"] <= 20.0 + 1e-6).all()
    assert set(cmp["outcome_label"]) <= set(OUTCOME_LABELS)
    assert (cmp["why"].str.len() > 10).all()  # every run explained
    assert ((good["outcome_label"] == "enveloped") == good["success"].astype(bool)).all()
    assert set(good["d_h_bin"]) <= {"small", "medium", "large"}
    pr = good[good["method"] == "position_retarget"]
    assert (pr["retarget_s"] > 0).all() and (pr["tip_error_mm"] >= 0).all()
    bad = cmp[cmp["trial_id"] == "zz_bad_surface"]
    assert list(bad["status"]) == ["error"] * len(METHODS)
    assert list(bad["outcome_label"]) == ["error"] * len(METHODS)
    assert bad["message"].str.contains("wood").all()
    summ = pd.read_csv(out / "summary.csv")
    assert tuple(summ.columns) == SUMMARY_COLUMNS
    rates = summ["success_rate"].dropna()
    assert ((rates >= 0) & (rates <= 1)).all()
    assert int(summ["n"].sum()) == len(good)
    assert int(summ["n_error"].sum()) == len(bad)
    assert (summ["n_success"] <= summ["n"]).all()
    by_bin = pd.read_csv(out / "summary_by_bin.csv")
    assert tuple(by_bin.columns) == BIN_SUMMARY_COLUMNS
    assert int(by_bin["n"].sum()) == len(good) and int(by_bin["n_error"].sum()) == len(bad)
    outcomes = pd.read_csv(out / "outcomes.csv")
    assert tuple(outcomes.columns) == OUTCOME_COUNT_COLUMNS
    assert int(outcomes["n"].sum()) == len(cmp)
    png = (out / "comparison.png").read_bytes()
    assert png[:8] == b"\x89PNG\r\n\x1a\n" and len(png) > 10_000
    assert (out / "comparison.pdf").read_bytes()[:5] == b"%PDF-"


@pytest.mark.parametrize("method", ["joint_copy", "position_retarget"])
def test_baseline_runs_are_deterministic(two_trials: Path, method: str) -> None:
    trials = select_trials(pd.read_csv(two_trials / "trials.csv")).head(1)
    opt = CompareOptions(max_sim_s=8.0, methods=(method,))
    task = make_tasks(two_trials, trials, Hand.thesis(), opt)[0]
    a, b = run_compare_task(task), run_compare_task(task)
    for r in (a, b):
        r.pop("wall_s"), r.pop("retarget_s")
    assert pd.Series(a).equals(pd.Series(b))  # NaN-aware, every field identical
    assert a["method"] == method and a["status"] in ("ok", "timeout", "unstable")
    assert a["outcome_label"] in OUTCOME_LABELS and a["why"]


def test_d_h_bins_follow_the_dissertation() -> None:
    """Sec. 2.2.2: small 0.26 <= d_h < 0.5, medium 0.5 <= d_h < 1.0, large 1.0 <= d_h < 2.8."""
    assert [d_h_bin(d) for d in (0.2, 0.26, 0.499, 0.5, 0.999, 1.0, 2.79, 3.0)] == [
        "small", "small", "small", "medium", "medium", "large", "large", "large"]
    assert d_h_bin(float("nan")) == ""


@pytest.mark.parametrize(("row", "label"), [
    ({"status": "ok", "outcome": "enveloped", "success": True}, "enveloped"),
    ({"status": "ok", "outcome": "fingertip", "success": False}, "held_not_enveloped"),
    ({"status": "ok", "outcome": "dropped"}, "dropped"),
    ({"status": "ok", "outcome": "on_table", "object_dx_mm": -118.0}, "pushed_away"),
    ({"status": "ok", "outcome": "on_table", "object_dx_mm": 3.0}, "not_lifted"),
    ({"status": "ok", "outcome": "on_table", "object_dx_mm": 0.0, "_touched": False},
     "untouched"),
    ({"status": "unreachable"}, "unreachable"),
    ({"status": "timeout", "outcome": "fingertip"}, "timeout"),
    ({"status": "weird"}, "error"),
])
def test_outcome_labels(row: dict, label: str) -> None:
    assert outcome_label(row) == label


def test_why_explains_the_failed_condition() -> None:
    row = {"status": "ok", "outcome": "on_table", "object_dx_mm": -118.0,
           "_reason": "I_a = 19.80 > I_ae = 0.95; finger(s) [0, 1, 2] do not reach below p_B"}
    why = why_text(row)
    assert "pushed 118 mm" in why and "do not reach below the object's centre" in why
    far = why_text({"status": "ok", "outcome": "fingertip", "tip_error_mm": 12.3})
    assert "12 mm" in far


def test_bin_summary_and_outcome_counts_add_up() -> None:
    rows = [{"d_h_bin": b, "object_shape": sh, "method": m, "status": st, "success": ok,
             "outcome_label": lab}
            for b, sh, m, st, ok, lab in [
                ("small", "circle", "transfer", "ok", True, "enveloped"),
                ("small", "circle", "transfer", "ok", False, "dropped"),
                ("small", "circle", "joint_copy", "ok", False, "pushed_away"),
                ("large", "hexagon", "joint_copy", "error", False, "error")]]
    cmp = pd.DataFrame(rows)
    by_bin = summarize_by_bin(cmp)
    got = {(r.d_h_bin, r.method): (r.n, r.n_success, r.n_error, r.outcomes)
           for r in by_bin.itertuples()}
    assert got[("small", "transfer")] == (2, 1, 0, "enveloped:1;dropped:1")
    assert got[("large", "joint_copy")] == (0, 0, 1, "error:1")
    assert list(by_bin["method"][:2]) == ["joint_copy", "transfer"]  # METHODS order
    counts = count_outcomes(cmp)
    assert int(counts["n"].sum()) == len(cmp)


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


def test_figure_of_many_classes_has_readable_labels_and_counts() -> None:
    """28 object classes (the issue's case): grouped by d_h bin and shape, tick labels do not
    overlap, every bar carries its k/n and both panels have legends."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    from scalegrasp.compare import comparison_figure

    rng = np.random.default_rng(0)
    shapes = ["circle", "hexagon", "rectangle", "triangle"]
    rows = []
    for i in range(28):
        d, shape = float(rng.uniform(0.26, 2.7)), shapes[i % 4]
        for m in METHODS:
            lab = str(rng.choice(["enveloped", "held_not_enveloped", "dropped", "pushed_away"]))
            rows.append({"d_h_bin": d_h_bin(d), "object_shape": shape, "method": m,
                         "status": "ok", "success": lab == "enveloped", "outcome_label": lab})
    cmp = pd.DataFrame(rows)
    by_bin = summarize_by_bin(cmp)
    fig = comparison_figure(by_bin, count_outcomes(cmp))
    renderer = FigureCanvasAgg(fig).get_renderer()
    fig.draw(renderer)
    ax, bx = fig.axes[:2]
    for axis in (ax, bx):
        boxes = [t.get_window_extent(renderer) for t in axis.get_xticklabels() if t.get_text()]
        assert len(boxes) >= 3
        for a, b in zip(boxes[:-1], boxes[1:], strict=True):
            assert a.x1 <= b.x0 + 0.5  # left to right, no overlap
        assert axis.get_legend() is not None
    counts = {t.get_text() for t in ax.texts if "/" in t.get_text()}
    expected = {f"{r.n_success}/{r.n}" for r in by_bin.itertuples()}
    assert expected <= counts
    assert len(ax.get_legend().get_texts()) == len(METHODS)
