"""DAM by SPCM lifts a 20 mm cylinder (alpha = 5 deg) inside transfer's sufficient region
(Sec. 4.2.4, Fig. 4.7, 4.9) and does not with a tiny k_theta."""

import numpy as np
import pytest

from robot.simulate import SimOptions, simulate
from robot.strategies.registry import make_strategy
from robot.sweeps.spcm import column_for
from transfer import Hand

HAND = Hand()
COL = column_for(5.0, 20.0, 0.04)


def _sufficient_cell() -> tuple[float, float]:
    liftmap = pytest.importorskip("transfer.liftmap")
    k = np.geomspace(0.5, 10.0, 8)
    d = np.arange(5.0, 40.0, 5.0)
    lm = liftmap.lift_map(HAND, COL, k, d)
    ok = np.argwhere(np.asarray(lm.sufficient))
    if len(ok) == 0:
        pytest.skip("transfer's sufficient condition has no cell on this grid")
    # the cell nearest the middle of the sufficient region
    i, j = ok[len(ok) // 2]
    return float(k[i]), float(d[j])


def _run(k: float, d: float):
    return simulate(HAND, COL, make_strategy("dam", COL, k_theta_Nm_per_rad=k,
                                             delta_theta_p_deg=d),
                    options=SimOptions(max_sim_s=15.0))


def test_dam_lifts_inside_the_sufficient_region():
    k, d = _sufficient_cell()
    r = _run(k, d)
    assert r.status == "ok"
    assert "spcm" in r.lifted_in, f"k_theta={k}, dtheta_p={d}: not lifted during SPCM"
    assert r.success and r.outcome == "enveloped"


def test_dam_with_a_tiny_stiffness_does_not_lift():
    # k_theta = 0.01 N m/rad: the compliant joint gives way, the fingertips cannot push the
    # object up (far below every lift boundary of Fig. 4.7).
    r = _run(0.01, 10.0)
    assert r.status == "ok"
    assert "spcm" not in r.lifted_in
    assert not r.success
