"""``timestep_s`` of the sweeps (a convergence check: the same map at a finer integration step)."""

import pytest

import robot.simulate
from robot.exceptions import InvalidCommand
from robot.sweeps.common import sim_options
from robot.sweeps.objects import objects_sweep
from robot.sweeps.spcm import spcm_map
from robot.sweeps.torque_map import torque_map
from scalegrasp.cli import main


def test_sim_options_default_and_finer_step():
    assert sim_options(5.0).model.timestep_s == 0.001
    opt = sim_options(5.0, 0.0005)
    assert opt.model.timestep_s == 0.0005 and opt.max_sim_s == 5.0
    assert opt.control_period_s == 0.005


@pytest.mark.parametrize("bad, match", [
    (0.0015, "control"),        # 5 ms is not a whole number of 1.5 ms steps
    (0.003, "2 timesteps"),      # coarser than half the 4 ms contact time constant
    (-0.001, "positive"),
    (True, "positive"),
    (float("nan"), "positive"),
])
def test_sim_options_refuses_bad_steps(bad, match):
    with pytest.raises(InvalidCommand, match=match):
        sim_options(5.0, bad)


class _Stop(Exception):
    pass


@pytest.mark.parametrize("sweep", [
    lambda **kw: torque_map(grid=1, **kw),
    lambda **kw: spcm_map(grid=1, **kw),
    lambda **kw: objects_sweep("dam", shapes=("circle",), d_obj=(3.2,), surfaces=("paper",), **kw),
])
def test_every_sweep_passes_the_step_to_its_cells(monkeypatch, sweep):
    seen = []

    def fake_simulate(hand, column, strategy, /, *, options=None, video_path=None):
        seen.append(options.model.timestep_s)
        raise _Stop

    monkeypatch.setattr(robot.simulate, "simulate", fake_simulate)
    with pytest.raises(_Stop):
        sweep(timestep_s=0.0005)
    assert seen == [0.0005]


def test_a_bad_step_is_refused_before_any_cell_runs(tmp_path, capsys):
    code = main(["sweep", "spcm", "--grid", "1", "--timestep-s", "0.0015", "--workers", "1",
                 "--no-progress", "--csv", str(tmp_path / "s.csv"),
                 "--out", str(tmp_path / "s.png")])
    assert code == 2 and "timestep_s" in capsys.readouterr().err
    assert not (tmp_path / "s.csv").exists()
