import json
import math
import sys
import types

import numpy as np
import pytest

from transfer import (
    Column,
    Hand,
    InvalidParameter,
    Plan,
    Unreachable,
    make_plan,
    section_from_height,
)
from transfer.ggs import choose_spcm

HAND = Hand.thesis()
K = np.geomspace(0.01, 10.0, 31)
D = np.linspace(5.0, 85.0, 17)


def col(shape, h, mu=0.3, mass=0.04):
    return Column.from_mu(section_from_height(shape, h), mu, mass_kg=mass)


@pytest.fixture
def fake_liftmap(monkeypatch):
    """A stand-in for part B's transfer.liftmap with a known lift region."""
    calls = []

    def lift_map(hand, column, k_theta, delta_theta_p, *, kp_N_per_mm=None):
        calls.append(column)
        kk, dd = np.meshgrid(k_theta, delta_theta_p, indexing="ij")
        return types.SimpleNamespace(sufficient=(kk >= 0.1) & (dd >= 30.0),
                                     csm=(kk >= 0.05) & (dd >= 20.0))

    mod = types.ModuleType("transfer.liftmap")
    mod.lift_map = lift_map
    monkeypatch.setitem(sys.modules, "transfer.liftmap", mod)
    return calls


def test_choose_spcm_picks_interior_point():
    kk, dd = np.meshgrid(np.arange(21), np.arange(21), indexing="ij")
    region = (kk - 10) ** 2 + (dd - 10) ** 2 <= 36
    s = choose_spcm(region, np.zeros_like(region), np.arange(21.0) + 1, np.arange(21.0), HAND)
    assert (s.k_theta_Nm_per_rad, s.delta_theta_p_deg) == (11.0, 10.0)
    assert s.region == "sufficient" and s.margin_met
    assert s.clearance == pytest.approx(37**0.5 / 20)  # nearest outside cell: offset (6, 1)
    assert s.k_theta_per_finger_Nm_per_rad == (11.0, 5.5, 5.5)


def test_choose_spcm_falls_back_to_csm_and_reports_thin_regions():
    suff = np.zeros((5, 4), dtype=bool)
    csm = np.zeros((5, 4), dtype=bool)
    csm[2, 1] = True
    s = choose_spcm(suff, csm, np.arange(1.0, 6.0), np.arange(4.0), HAND, margin=0.3)
    assert s.region == "csm" and (s.k_theta_Nm_per_rad, s.delta_theta_p_deg) == (3.0, 1.0)
    assert not s.margin_met
    assert choose_spcm(suff, suff, np.arange(1.0, 6.0), np.arange(4.0), HAND) is None
    with pytest.raises(InvalidParameter, match="must be"):
        choose_spcm(suff, csm, np.arange(4.0), np.arange(4.0), HAND)


def test_plan_small_circle(fake_liftmap):
    p = make_plan(col("circle", 20), HAND, k_theta_grid_Nm_per_rad=tuple(K),
                  delta_theta_p_grid_deg=tuple(D))
    assert p.guideline.label == "B1/D1"
    assert p.strategy_names == ("dam", "sliding")
    assert p.strategies[0].source == "ggs" and p.strategies[1].block == "II"
    assert p.d_robot == pytest.approx(math.pi * 20 / 224)
    assert p.spcm is not None and p.spcm.region == "sufficient" and p.spcm.margin_met
    assert p.spcm.k_theta_Nm_per_rad >= 0.1 and p.spcm.delta_theta_p_deg >= 30.0
    assert p.adjustment is None
    # tau_j = norm_j * m_B g l_j
    assert p.torque.normalized == (20.0, 10.0, 10.0)
    assert p.torque.torque_Nm[0] == pytest.approx((20 * 0.04 * 9.81 * 0.040,
                                                   10 * 0.04 * 9.81 * 0.025,
                                                   10 * 0.04 * 9.81 * 0.025))


def test_plan_json_round_trip(fake_liftmap):
    p = make_plan(col("triangle", 20, mu=0.5), HAND)
    text = p.to_json()
    assert json.loads(text)["guideline"]["shape_group"] == "D2"
    assert Plan.from_json(text) == p
    with pytest.raises(InvalidParameter, match="version"):
        Plan.from_json(text.replace('"version": 1', '"version": 99'))
    with pytest.raises(InvalidParameter, match="JSON"):
        Plan.from_json("{")


def test_plan_triangle_has_adjustment(fake_liftmap):
    p = make_plan(col("triangle", 20), HAND)
    assert p.strategy_names == ("dam_rotating", "sliding", "sliding_rotating")
    a = p.adjustment
    side = 20 * 2 / math.sqrt(3)
    assert a.target_gap_mm == pytest.approx(12.0)
    assert a.target_tilt_deg == pytest.approx(math.degrees(math.asin(12 / side)))
    assert a.max_tilt_deg == pytest.approx(60.0) and a.push_height_mm == pytest.approx(20.0)


def test_plan_large_object_direct_no_spcm(fake_liftmap):
    p = make_plan(col("circle", 80), HAND)
    assert p.strategy_names == ("direct",) and p.spcm is None
    assert fake_liftmap == []  # the lift map is not needed for a direct grasp


def test_plan_high_friction_fallbacks(fake_liftmap):
    p = make_plan(col("circle", 32, mu=1.3), HAND)
    assert p.strategy_names == ("dam", "sliding", "rolling")
    p = make_plan(col("circle", 5, mu=1.3), HAND)
    assert p.strategy_names == ("dam", "regrasping", "regrasping_rolling")


def test_unreachable_and_bad_options():
    with pytest.raises(Unreachable, match="open hand"):
        make_plan(col("circle", 250), HAND)
    with pytest.raises(Unreachable, match="below the object's centroid"):
        make_plan(col("circle", 150), HAND)
    with pytest.raises(InvalidParameter, match="margin"):
        make_plan(col("circle", 20), HAND, margin=0.7)
    with pytest.raises(InvalidParameter, match="torque_norm"):
        make_plan(col("circle", 80), HAND, torque_norm=(1.0, 2.0))


def test_plan_with_part_b_lift_map():
    liftmap = pytest.importorskip("transfer.liftmap")
    c = col("circle", 20, mu=0.5)
    p = make_plan(c, HAND)
    assert p.spcm is not None
    # the chosen cell really lifts the object according to the lift map itself
    lm = liftmap.lift_map(HAND, c, np.array([p.spcm.k_theta_Nm_per_rad]),
                          np.array([p.spcm.delta_theta_p_deg]))
    region = lm.sufficient if p.spcm.region == "sufficient" else lm.csm
    assert bool(region[0, 0])
    # non-circular sections: the map of the circle of the same height, with a note
    p = make_plan(col("hexagon", 20), HAND)
    assert p.spcm is not None and any("circle of the same height" in n for n in p.notes)
