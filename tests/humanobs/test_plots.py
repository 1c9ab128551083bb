"""Fig. 3.2-style trial panels."""

import json

import numpy as np
import pandas as pd
import pytest

from humanobs.exceptions import HumanobsError
from humanobs.plots import KINEMATICS_COLUMNS, _delta, plot_trial


def write_trial(trial_dir, *, t_a_s=1.5, with_markers=True):
    trial_dir.mkdir(parents=True)
    t = np.arange(90) / 30.0
    ramp = np.clip(t / 2.0, 0.0, 1.0)
    kin = {"frame": np.arange(90), "time_s": t}
    for i, c in enumerate(KINEMATICS_COLUMNS[2:9]):
        kin[c] = 10.0 * i + 20.0 * ramp
    rise = np.where(t > 1.5, t - 1.5, 0.0)
    kin.update(pB_x_mm=100.0 - 5.0 * rise, pB_y_mm=4.0 + 30.0 * rise, theta_B_deg=60.0 * rise)
    frame = pd.DataFrame(kin)
    frame.loc[10:12, "theta_i1"] = np.nan  # gaps must not break the plot
    if with_markers:
        for k, m in enumerate(["wrist", "index_mcp", "index_pip", "index_dip", "index_tip",
                               "thumb_mp", "thumb_ip", "thumb_tip", "object_center", "object_rim"]):
            frame[f"{m}_x_mm"] = 40.0 + 8.0 * k + ramp
            frame[f"{m}_y_mm"] = 90.0 - 8.0 * k + rise
    frame.to_csv(trial_dir / "kinematics.csv", index=False)
    (trial_dir / "events.json").write_text(json.dumps(
        {"pattern": "dam", "T_a_s": t_a_s, "initial_adjustment": False, "features": {}}))
    return trial_dir


def test_delta_is_change_from_first_finite_sample():
    assert np.allclose(_delta(np.array([np.nan, 2.0, 5.0])), [np.nan, 0.0, 3.0], equal_nan=True)
    assert np.isnan(_delta(np.array([np.nan, np.nan]))).all()


@pytest.mark.parametrize(("t_a_s", "with_markers"), [(1.5, True), (None, False)])
def test_plot_trial_writes_png(tmp_path, t_a_s, with_markers):
    trial = write_trial(tmp_path / "T01", t_a_s=t_a_s, with_markers=with_markers)
    out = tmp_path / "figs" / "trial.png"
    plot_trial(trial, out)
    data = out.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 20_000
    assert [p.name for p in out.parent.iterdir()] == ["trial.png"]


def test_missing_folder_or_files_are_clear_errors(tmp_path):
    with pytest.raises(HumanobsError, match="not a trial folder"):
        plot_trial(tmp_path / "nope", tmp_path / "x.png")
    trial = write_trial(tmp_path / "T01")
    (trial / "events.json").unlink()
    with pytest.raises(HumanobsError, match="events.json: file does not exist"):
        plot_trial(trial, tmp_path / "x.png")
    trial = write_trial(tmp_path / "T02")
    pd.read_csv(trial / "kinematics.csv").drop(columns="theta_B_deg").to_csv(
        trial / "kinematics.csv", index=False)
    with pytest.raises(HumanobsError, match="missing column.*theta_B_deg"):
        plot_trial(trial, tmp_path / "x.png")
    trial = write_trial(tmp_path / "T03")
    (trial / "events.json").write_text("{not json")
    with pytest.raises(HumanobsError, match="cannot read events"):
        plot_trial(trial, tmp_path / "x.png")
    assert not (tmp_path / "x.png").exists()
