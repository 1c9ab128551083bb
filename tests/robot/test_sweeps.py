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


def test_sliding_map_at_mu_07_holds_but_does_not_envelop(sliding_07, tmp_path):
    """Fig. 2.15 is NOT reproduced (docs/robot-reproduction.md): the simulated sliding grasp lifts
    and holds the cylinder in some cells, but never as an enveloping grasp."""
    f = sliding_07
    assert list(f.columns) == list(COLUMNS)
    assert len(f) == 9 and set(f["status"]) == {"ok"}
    assert f["held"].sum() >= 1
    assert f["success"].sum() == 0
    assert set(f.loc[f["held"] == 1, "outcome"]) <= {"fingertip"}
    png = plot_torque_map(f, tmp_path / "m.png")
    assert png.stat().st_size > 1000


def test_torque_map_is_deterministic_and_executor_independent(sliding_07):
    again = torque_map(mu=0.7, grid=3, tau_max=6.0, max_sim_s=12.0, map_fn=_half)
    assert again.to_csv(index=False) == sliding_07.to_csv(index=False)


def test_rolling_cell_succeeds_at_mu_13():
    f = torque_map(mu=1.3, strategy="rolling", grid=1, tau_max=2.0, max_sim_s=12.0)
    assert f.loc[0, "success"] == 1 and f.loc[0, "outcome"] == "enveloped"


def test_spcm_map_columns_and_trend(tmp_path):
    f = spcm_map(k_theta_Nm_per_rad=[0.01, 4.6], delta_theta_p_deg=[10.0], max_sim_s=12.0)
    assert list(f.columns) == list(SPCM_COLUMNS)
    lifted = dict(zip(f["k_theta_Nm_per_rad"], f["lifted"], strict=True))
    assert lifted == {0.01: 0, 4.6: 1}
    png = plot_spcm_map(f, tmp_path / "s.png", alpha_deg=5.0, h_object_mm=20.0)
    assert png.stat().st_size > 1000
