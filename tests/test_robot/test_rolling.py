"""Rolling-based grasp (Sec. 2.3.4, group B_2, Fig. 2.17) on the simulated thesis hand."""

import pytest

from robot.exceptions import InvalidCommand
from robot.simulate import SimOptions, simulate
from robot.strategies.approach import ApproachParams
from robot.strategies.registry import STRATEGY_NAMES, make_strategy
from robot.strategies.rolling import RollingGrasp
from transfer import Column, Hand, section_from_height

HAND = Hand()


def _col(mu: float, h: float = 32.0) -> Column:
    return Column.from_mu(section_from_height("circle", h), mu)


def test_rolling_envelops_a_32mm_cylinder_under_large_friction():
    # mu = 1.3: the thesis' case where the wedge effect is blocked (Fig. 2.16) and the rolling
    # motion is the alternative (Fig. 2.17).
    col = _col(1.3)
    r = simulate(HAND, col, make_strategy("rolling", col, tau_norm=(2.0, 2.0)),
                 options=SimOptions(max_sim_s=15.0))
    assert r.status == "ok"
    assert [p.phase for p in r.phases] == ["open", "descend", "follow", "roll", "grasp",
                                           "table_down"]
    assert "roll" in r.lifted_in  # the roll itself detached the object
    assert r.success and r.outcome == "enveloped" and r.held
    assert r.I_b <= 1.2  # at the palm (a cylinder touching the palm has I_b = 1)
    assert r.object_xz_mm[1] > 16.0 + 25.0  # well above the lowered table


def test_rolling_is_registered_and_validates_its_parameters():
    assert "rolling" in STRATEGY_NAMES
    ap = ApproachParams(32.0)
    with pytest.raises(InvalidCommand, match="roll_deg"):
        RollingGrasp(ap, roll_deg=(0.0, 500.0))
    with pytest.raises(InvalidCommand, match="roll_rate"):
        RollingGrasp(ap, roll_rate_deg_per_s=0.0)
    with pytest.raises(InvalidCommand, match="normalised"):
        RollingGrasp(ap, tau_push_norm=-1.0)
    with pytest.raises(InvalidCommand, match="torque_ramp_s"):
        RollingGrasp(ap, torque_ramp_s=-0.1)
