"""scalegrasp.derive: boundaries, friction split, DAM ramp, initial adjustment from analyze output.

Most checks use hand-built analyze folders with known answers (a clean split between two object
sizes, a linear tip-rotation ramp, a 2x2 table with a closed-form Fisher p-value).
"""

import json
import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from scalegrasp.derive import (
    DeriveOptions,
    derive_strategy,
    read_strategy,
    read_trials,
    summary_lines,
)
from scalegrasp.derive_dam import dam_trial, rotation_timing
from scalegrasp.derive_split import best_split, bootstrap_interval
from scalegrasp.errors import ScalegraspError
from transfer.observed import ObservedStrategy

SIZES = (0.3, 0.4, 0.6, 0.8, 1.0, 1.3, 2.2)


def write_folder(root: Path, rows: list[dict], kin: dict[str, pd.DataFrame] | None = None) -> Path:
    base = {"status": "ok", "error": "", "T_a_s": math.nan, "initial_adjustment": False,
            "object_shape": "circle", "surface": "paper", "object_circumference_mm": 60.0}
    t = pd.DataFrame([base | {"trial_id": f"t{i:03d}"} | r for i, r in enumerate(rows)])
    root.mkdir(parents=True, exist_ok=True)
    t.to_csv(root / "trials.csv", index=False)
    for tid, frame in (kin or {}).items():
        (root / tid).mkdir(exist_ok=True)
        frame.to_csv(root / tid / "kinematics.csv", index=False)
    return root


def clean_rows() -> list[dict]:
    """Direct for d >= 1.0, sliding on paper / rolling on rubber at 0.6-0.8, regrasping below."""
    rows = []
    for d in SIZES:
        for k in range(4):
            surf = "paper" if k % 2 == 0 else "rubber"
            if d >= 1.0:
                p = "direct"
            elif d >= 0.5:
                p = "sliding" if surf == "paper" else "rolling"
            else:
                p = "regrasping"
            rows.append({"d_h": d * (1 + 0.01 * k), "pattern": p, "surface": surf})
    return rows


def ramp_kinematics(rot_i_deg: float, rot_t_deg: float, t0_s: float, t1_s: float,
                    fps: float = 30.0, t_end_s: float = 4.0, wrist_moves: bool = True
                    ) -> pd.DataFrame:
    """Tip angles ramping linearly over [t0, t1]; the wrist moves before 0.5 s, still after."""
    t = np.arange(0.0, t_end_s, 1.0 / fps)
    u = np.clip((t - t0_s) / (t1_s - t0_s), 0.0, 1.0)
    wrist_x = np.where(t < 0.5, 100.0 - 80.0 * (0.5 - t), 100.0) if wrist_moves else 100.0 + 0 * t
    # before the window the tips also move (the approach): that must not count
    pre = np.where(t < 0.5, 30.0 * (0.5 - t), 0.0)
    return pd.DataFrame({"frame": np.arange(len(t)), "time_s": t,
                         "theta_ia": -60.0 + rot_i_deg * u - pre, "theta_ta": 90.0 + rot_t_deg * u,
                         "wrist_x_mm": wrist_x, "wrist_y_mm": 150.0 + 0 * t})


def test_best_split_finds_a_clean_boundary_between_neighbouring_sizes():
    d = np.repeat(SIZES, 3)
    s = best_split(d, d >= 0.9, above=True)
    assert s.threshold_d == pytest.approx(0.9) and (s.lower_d, s.upper_d) == (0.8, 1.0)
    assert s.agreement == 1.0 and s.n_below == (0, 12) and s.n_above == (9, 0)
    s = best_split(d, d < 0.5, above=False)
    assert s.threshold_d == pytest.approx(0.5) and s.n_below == (6, 0)
    assert best_split(np.ones(4), np.array([1, 0, 1, 0], bool), above=True) is None


def test_best_split_counts_one_misclassified_trial():
    d = np.array([0.3, 0.4, 0.6, 0.8, 1.0, 1.3, 2.2])
    y = np.array([0, 1, 0, 0, 1, 1, 1], bool)  # a direct grasp at 0.4
    s = best_split(d, y, above=True)
    assert s.threshold_d == pytest.approx(0.9) and s.agreement == pytest.approx(6 / 7)
    assert s.n_below == (1, 3) and s.n_above == (3, 0)
    # a tie (direct at 0.6: t = 0.5 and t = 0.9 both 6/7): the lower median candidate
    y = np.array([0, 0, 1, 0, 1, 1, 1], bool)
    assert best_split(d, y, above=True).threshold_d == pytest.approx(0.5)


def test_bootstrap_is_seeded_and_brackets_a_clean_split():
    d = np.repeat(SIZES, 3)
    a = bootstrap_interval(d, d >= 0.9, above=True, n_boot=200, seed=3)
    assert a == bootstrap_interval(d, d >= 0.9, above=True, n_boot=200, seed=3)
    lo, hi, n = a
    # a resample without the 1.0 objects puts the boundary between 0.8 and 1.3 (1.05), one
    # without the 0.8 objects between 0.6 and 1.0 (0.8): the interval reflects that
    assert n > 150 and 0.7 <= lo <= 0.9 <= hi <= 1.05 + 1e-9


def test_rotation_timing_of_a_linear_ramp_is_exact():
    t = np.arange(0.0, 4.0, 1.0 / 30)
    a = 40.0 * np.clip((t - 1.0) / 2.0, 0.0, 1.0)
    r = rotation_timing(t, a)
    assert r["rotation_deg"] == pytest.approx(40.0)
    assert r["start_s"] == pytest.approx(1.0) and r["end_s"] == pytest.approx(3.0)
    assert r["rate_deg_per_s"] == pytest.approx(20.0)
    assert rotation_timing(t, np.zeros_like(t)) is None


def test_dam_trial_uses_the_wrist_still_window(tmp_path):
    (tmp_path / "x").mkdir()
    ramp_kinematics(40.0, -50.0, 1.0, 3.0).to_csv(tmp_path / "x" / "kinematics.csv", index=False)
    r = dam_trial(tmp_path / "x", 2.6, diameter_mm=20.0)
    assert r["ok"] and r["window_s"][0] == pytest.approx(0.5, abs=0.05)
    assert r["delta_theta_ia_deg"] == pytest.approx(40.0)  # the approach rotation is excluded
    assert r["delta_theta_ta_deg"] == pytest.approx(-50.0)
    assert r["amplitude_deg"] == pytest.approx(45.0)
    assert r["duration_s"] == pytest.approx(2.0) and r["T_a_fraction"] == pytest.approx(0.8)


def test_derive_clean_study(tmp_path):
    rows = clean_rows()
    kin = {}
    for j, (amp, dur) in enumerate(((40.0, 2.0), (44.0, 1.6), (50.0, 2.4))):
        tid = f"dam{j}"
        rows.append({"trial_id": tid, "d_h": 0.3, "pattern": "dam", "T_a_s": 1.0 + 0.8 * dur})
        kin[tid] = ramp_kinematics(amp, amp, 1.0, 1.0 + dur)
    rows += [{"d_h": 0.6, "pattern": "sliding", "object_shape": "triangle",
              "initial_adjustment": k < 3} for k in range(4)]
    root = write_folder(tmp_path / "res", rows, kin)
    s = derive_strategy(root, options=DeriveOptions(n_boot=200))
    ev = s.evidence["direct_boundary"]
    assert 0.8 * 1.03 < s.direct_min_d < 1.0 and ev["agreement"] == 1.0
    assert ev["below"] == {"class": 0, "other": 23} and ev["above"] == {"class": 12, "other": 0}
    assert 0.4 * 1.03 < s.regrasp_max_d < 0.6  # between the 0.4 and 0.6 objects
    assert s.sources["direct_min_d"] == s.sources["regrasp_max_d"] == "observed"
    # friction, sizes 0.6 and 0.8: sliding on paper 4 circles + 4 triangles of 8, on rubber 0
    # of 4 (all rolling): one-sided Fisher p = 1 / C(12, 4)
    f = s.evidence["friction_split"]
    assert f["paper"]["n_sliding"] == f["paper"]["n"] == 8 and f["rubber"]["n_sliding"] == 0
    assert f["rubber"]["n_rolling"] == f["rubber"]["n"] == 4
    assert s.sources["friction_split"] == "observed"
    assert f["fisher_p_one_sided"] == pytest.approx(1.0 / math.comb(12, 4))
    # DAM: amplitudes 40, 44, 50 over 2.0, 1.6, 2.4 s -> medians 44 deg and 2.0 s
    assert s.delta_theta_p_deg == pytest.approx(44.0) and s.ramp_duration_s == pytest.approx(2.0)
    assert s.evidence["dam"]["T_a_fraction"]["median"] == pytest.approx(0.8)
    assert s.theta_p_start_deg == 15.0 and s.sources["theta_p_start_deg"] == "default"
    # initial adjustment: triangles 3/4; circles 0/31
    assert s.adjustment_shapes == ("triangle",)
    assert s.evidence["initial_adjustment"]["triangle"] == {"n": 4, "n_adjustment": 3,
                                                            "share": 0.75}
    assert ObservedStrategy.from_json(s.to_json()) == s
    assert derive_strategy(root, options=DeriveOptions(n_boot=200)) == s  # deterministic
    text = "\n".join(summary_lines(s))
    assert "SPCM ramp: 15 -> 59.0 deg over 2.00 s (observed" in text
    assert "changed vs the defaults: direct_min_d, regrasp_max_d, delta_theta_p_deg" in text


def test_contradictory_and_sparse_data_keep_the_defaults(tmp_path):
    rng = np.random.default_rng(0)
    pats = ["direct", "sliding", "rolling", "regrasping"]
    rows = [{"d_h": float(d), "pattern": pats[int(rng.integers(0, 4))]}
            for d in np.repeat(SIZES, 4)]
    # make the direct grasp appear mostly for small objects: non-monotonic in size
    for r in rows:
        r["pattern"] = "direct" if r["d_h"] < 0.5 else ("sliding" if r["d_h"] < 1.0 else
                                                        r["pattern"])
    root = write_folder(tmp_path / "res", rows)
    s = derive_strategy(root, options=DeriveOptions(n_boot=50))
    assert s.direct_min_d == 1.0 and s.sources["direct_min_d"] == "default"
    assert any(n.startswith("direct boundary: contradictory") for n in s.notes)
    assert s.delta_theta_p_deg is None and any("too few DAM trials" in n for n in s.notes)
    sparse = write_folder(tmp_path / "sparse", [
        {"d_h": 1.3, "pattern": "direct"}, {"d_h": 2.2, "pattern": "direct"},
        {"d_h": 0.4, "pattern": "regrasping"}, {"d_h": 0.6, "pattern": "sliding"}])
    s = derive_strategy(sparse, options=DeriveOptions(n_boot=50))
    assert s.changed() == {}
    assert any("direct boundary: too few" in n for n in s.notes)
    assert any("regrasping dominance: too few" in n for n in s.notes)


def test_regrasping_without_a_majority_is_contradictory(tmp_path):
    rows = [{"d_h": d, "pattern": "direct"} for d in (1.0, 1.3, 2.2) for _ in range(3)]
    rows += [{"d_h": d, "pattern": p} for d in (0.3, 0.4, 0.6, 0.8)
             for p in ("regrasping", "rolling", "sliding")]
    s = derive_strategy(write_folder(tmp_path / "r", rows), options=DeriveOptions(n_boot=50))
    assert s.regrasp_max_d == 0.5 and s.sources["regrasp_max_d"] == "default"
    assert any(n.startswith("regrasping dominance: contradictory") for n in s.notes)


@pytest.mark.parametrize(
    ("setup", "message"),
    [
        ("missing", "does not exist"),
        ("empty", "trials.csv"),
        ("columns", r"lacks the columns \[.pattern."),
        ("no_ok", "no trial with status 'ok'"),
        ("bad_dh", "d_h must be a positive number"),
    ],
)
def test_read_trials_errors(tmp_path, setup, message):
    root = tmp_path / "res"
    if setup != "missing":
        root.mkdir()
    if setup == "columns":
        pd.DataFrame({"trial_id": ["a"], "status": ["ok"]}).to_csv(root / "trials.csv")
    if setup in ("no_ok", "bad_dh"):
        write_folder(root, [{"d_h": -1.0 if setup == "bad_dh" else 1.0, "pattern": "direct",
                             "status": "ok" if setup == "bad_dh" else "error"}])
    with pytest.raises(ScalegraspError, match=message):
        read_trials(root)


def test_read_strategy_names_the_file(tmp_path):
    p = tmp_path / "s.json"
    p.write_text(json.dumps({"version": 1, "direct_min_d": 0.2, "regrasp_max_d": 0.5}))
    with pytest.raises(ScalegraspError, match=r"s\.json.*must be below"):
        read_strategy(p)
    p.write_text("nope")
    with pytest.raises(ScalegraspError, match=r"s\.json.*invalid"):
        read_strategy(p)
    with pytest.raises(ScalegraspError, match="cannot read strategy file"):
        read_strategy(tmp_path / "none.json")


def test_derive_on_the_tiny_analysis(tiny_analysis):
    s = derive_strategy(tiny_analysis, options=DeriveOptions(n_boot=100))
    n_ok = int((pd.read_csv(tiny_analysis / "trials.csv")["status"] == "ok").sum())
    assert s.evidence["n_ok_trials"] == n_ok
    assert s.delta_theta_p_deg is None  # fewer than 3 DAM trials in 8
    assert s.evidence["dam"]["n_usable"] == s.evidence["dam"]["n_dam_trials"] >= 1
    for v in s.evidence["dam"]["trials"].values():
        assert 25.0 < v["amplitude_deg"] < 55.0  # the synthetic DAM rotates the tips 32-48 deg
        assert 0.0 < v["T_a_fraction"] < 1.0
    assert ObservedStrategy.from_json(s.to_json()) == s


def test_ok_trials_without_a_pattern_are_not_observations(tmp_path):
    """Hand-only trials are ok with an empty pattern: they must not count as a pattern 'nan'."""
    from scalegrasp.derive import read_trials

    (tmp_path / "trials.csv").write_text(
        "trial_id,status,error,pattern,d_h,T_a_s,initial_adjustment,object_shape,surface\n"
        "a,ok,,dam,0.3,1.2,False,circle,paper\n"
        "b,ok,,,0.5,,,circle,paper\n", encoding="utf-8")
    with pytest.warns(UserWarning, match="1 ok trial"):
        trials = read_trials(tmp_path)
    assert list(trials["trial_id"]) == ["a"]
    assert list(trials["pattern"]) == ["dam"]
