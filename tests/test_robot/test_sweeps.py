"""Sweeps: grids, columns, determinism and the trends of Fig. 2.15 / 2.17 on small grids."""

import numpy as np
import pytest

from robot.exceptions import InvalidCommand
from robot.sweeps.common import SweepError, run_cells, serial_map
from robot.sweeps.spcm import COLUMNS as SPCM_COLUMNS
from robot.sweeps.spcm import default_axes, plot_spcm_map, spcm_map
from robot.sweeps.torque_map import COLUMNS, plot_torque_map, torque_axis, torque_map


def test_axes():
    assert torque_axis(3, 6.0) == pytest.approx([2.0, 4.0, 6.0])
    k, d = default_axes(4)
    assert k[0] == pytest.approx(0.01) and k[-1] == pytest.approx(10.0)
    assert np.diff(np.log(k)) == pytest.approx(np.full(3, np.log(1000.0) / 3))
    assert d == pytest.approx([5.0, 25.0, 45.0, 65.0])
    with pytest.raises(InvalidCommand, match="grid"):
        torque_axis(0, 6.0)
    with pytest.raises(InvalidCommand, match="strategy"):
        torque_map(strategy="juggle")
    with pytest.raises(InvalidCommand, match="alpha_deg"):
        spcm_map(alpha_deg=95.0)


def _half(fn, items):
    """A map_fn running the tasks in reverse order (as a pool may) and restoring the order."""
    return [fn(x) for x in items[::-1]][::-1]


def test_run_cells_reports_a_failed_cell():
    with pytest.raises(SweepError, match="failed"):
        run_cells(lambda t: "TaskError: boom", [{"a": 1}], serial_map)


@pytest.fixture(scope="module")
def sliding_07():
    return torque_map(mu=0.7, grid=3, tau_max=6.0, max_sim_s=12.0)


def test_sliding_map_succeeds_at_mu_07_where_tau1_is_large(sliding_07, tmp_path):
    """Fig. 2.15 (Ch. 2 hand, the default): at mu = 0.7 the wedge lifts the cylinder into an
    enveloping grasp over a region of large tau_1 (full grid in docs/robot-reproduction.md)."""
    f = sliding_07
    assert list(f.columns) == list(COLUMNS)
    assert len(f) == 9 and set(f["status"]) == {"ok"} and set(f["hand"]) == {"thesis-ch2"}
    ok = f[f["success"] == 1]
    assert len(ok) >= 3
    assert set(ok["outcome"]) == {"enveloped"}
    assert (ok["tau1_norm"] >= 4.0).all()
    assert f.loc[f["tau1_norm"] == 2.0, "success"].sum() == 0
    png = plot_torque_map(f, tmp_path / "m.png")
    assert png.stat().st_size > 1000


def test_sliding_map_has_no_success_at_mu_13(sliding_07):
    """Fig. 2.16: under mu = 1.3 the wedge is blocked; the same cells end held below the palm."""
    f = torque_map(mu=1.3, grid=3, tau_max=6.0, max_sim_s=12.0)
    assert f["success"].sum() == 0
    won = sliding_07.loc[sliding_07["success"] == 1, ["tau1_norm", "tau2_norm"]]
    same = f.merge(won, on=["tau1_norm", "tau2_norm"])
    assert set(same["outcome"]) == {"fingertip"}


def test_sliding_fails_at_mu_07_with_the_ch4_models_10mm_tip():
    """With D_tip = 10 mm theta_btm (31.6 deg) < alpha (35 deg): mu = 0.7 is "large friction"
    and the wedge cannot start (tests/test_robot/test_sliding_wedge.py)."""
    from transfer.hand import Hand

    f = torque_map(mu=0.7, grid=2, tau_max=6.0, max_sim_s=12.0, hand=Hand.thesis())
    assert set(f["hand"]) == {"thesis"} and f["success"].sum() == 0
    assert f.loc[(f["tau1_norm"] == 6.0) & (f["tau2_norm"] == 6.0), "outcome"].item() == (
        "fingertip")


def test_torque_map_is_deterministic_and_executor_independent(sliding_07):
    again = torque_map(mu=0.7, grid=3, tau_max=6.0, max_sim_s=12.0, map_fn=_half)
    assert again.to_csv(index=False) == sliding_07.to_csv(index=False)


def test_rolling_succeeds_at_mu_13_where_the_sliding_grasp_fails():
    """Fig. 2.17: under mu = 1.3 the rolling-based grasp envelops the cylinder (tau_1 >= tau_2 on
    the full grid), where the sliding grasp of the same cells fails (Fig. 2.16)."""
    f = torque_map(mu=1.3, strategy="rolling", grid=2, tau_max=4.0, max_sim_s=12.0)
    ok = f[f["success"] == 1]
    assert len(ok) >= 2 and set(ok["outcome"]) == {"enveloped"}
    assert f.loc[(f["tau1_norm"] == 4.0) & (f["tau2_norm"] == 2.0), "success"].item() == 1
    sliding = torque_map(mu=1.3, grid=1, tau_max=4.0, max_sim_s=12.0)
    assert sliding.loc[0, "success"] == 0


def test_spcm_map_columns_and_trend(tmp_path):
    f = spcm_map(k_theta_Nm_per_rad=[0.01, 4.6], delta_theta_p_deg=[10.0], max_sim_s=12.0)
    assert list(f.columns) == list(SPCM_COLUMNS)
    lifted = dict(zip(f["k_theta_Nm_per_rad"], f["lifted"], strict=True))
    assert lifted == {0.01: 0, 4.6: 1}
    png = plot_spcm_map(f, tmp_path / "s.png", alpha_deg=5.0, h_object_mm=20.0)
    assert png.stat().st_size > 1000
