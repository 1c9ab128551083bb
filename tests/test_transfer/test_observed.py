"""ObservedStrategy: validation, JSON, and its hooks into the guide-line map, GGS and plan."""

import json
import math

import numpy as np
import pytest

from transfer import Hand
from transfer.column import Column, section_from_height
from transfer.exceptions import InvalidParameter
from transfer.ggs import adjustment_params, choose_spcm, ggs_plan
from transfer.guideline import guideline_group, map_regions
from transfer.liftmap import lift_map
from transfer.observed import ObservedStrategy
from transfer.plan import Plan, make_plan

HAND = Hand.thesis()  # L_r = 224 mm, D_tip = 10 mm: pi D_tip / L_r = 0.140


def col(shape: str, h_mm: float, mu: float) -> Column:
    return Column.from_mu(section_from_height(shape, h_mm), mu, mass_kg=0.04, length_mm=100.0)


def circle_at(d_robot: float, mu: float) -> Column:
    """A circle whose L_o / L_r is exactly ``d_robot``."""
    return col("circle", d_robot * HAND.l_r_mm / math.pi, mu)


def test_defaults_and_json_round_trip():
    s = ObservedStrategy(direct_min_d=0.9, delta_theta_p_deg=40.0, ramp_duration_s=2.0,
                         adjustment_shapes=("square", "triangle"),
                         sources={"direct_min_d": "observed"}, evidence={"n": 3},
                         notes=("a",))
    assert s.adjustment_shapes == ("rectangle", "triangle")  # canonical, sorted
    assert s.sources["direct_min_d"] == "observed" and s.sources["regrasp_max_d"] == "default"
    back = ObservedStrategy.from_json(s.to_json())
    assert back == s
    assert s.ramp_rate_deg_per_s(20.0) == 20.0 and s.theta_p_end_deg == 55.0
    assert ObservedStrategy().ramp_rate_deg_per_s(7.0) == 7.0
    assert set(s.changed()) == {"direct_min_d", "delta_theta_p_deg", "ramp_duration_s",
                                "adjustment_shapes"}
    assert ObservedStrategy.defaults().changed() == {}


@pytest.mark.parametrize(
    ("kw", "message"),
    [
        ({"direct_min_d": 0.4, "regrasp_max_d": 0.5}, "must be below"),
        ({"direct_min_d": -1.0}, "direct_min_d"),
        ({"regrasp_boundary": "palm"}, "regrasp_boundary"),
        ({"delta_theta_p_deg": 120.0}, "delta_theta_p_deg"),
        ({"ramp_duration_s": 0.0}, "ramp_duration_s"),
        ({"adjustment_shapes": ("blob",)}, "adjustment_shapes"),
        ({"sources": {"direct_min_d": "guessed"}}, "sources"),
        ({"version": 7}, "version"),
        ({"friction_split": 1}, "friction_split"),
    ],
)
def test_validation(kw, message):
    with pytest.raises(InvalidParameter, match=message):
        ObservedStrategy(**kw)


def test_from_json_rejects_bad_documents():
    with pytest.raises(InvalidParameter, match="invalid"):
        ObservedStrategy.from_json("{not json")
    with pytest.raises(InvalidParameter, match="unknown keys"):
        ObservedStrategy.from_dict({"version": 1, "direct_min": 1.0})
    with pytest.raises(InvalidParameter, match="version"):
        ObservedStrategy.from_dict({"direct_min_d": 1.0})
    with pytest.raises(InvalidParameter, match="JSON object"):
        ObservedStrategy.from_json("[1, 2]")


SHAPES_SIZES = [("circle", 20, 0.3), ("circle", 32, 0.7), ("triangle", 25, 0.3),
                ("rectangle", 15, 0.9), ("hexagon", 80, 0.5), ("circle", 8, 0.2)]


@pytest.mark.parametrize(("shape", "h", "mu"), SHAPES_SIZES)
def test_default_strategy_leaves_the_map_and_ggs_unchanged(shape, h, mu):
    c = col(shape, h, mu)
    assert guideline_group(c, HAND, observed=ObservedStrategy()) == guideline_group(c, HAND)
    assert ggs_plan(c, HAND, observed=ObservedStrategy()) == ggs_plan(c, HAND)


def test_default_strategy_leaves_the_plan_unchanged():
    c = col("circle", 20, 0.3)
    a = make_plan(c, HAND).to_dict()
    b = make_plan(c, HAND, observed=ObservedStrategy()).to_dict()
    assert "observed" not in a and b.pop("observed") == ObservedStrategy().to_dict()
    assert a == b
    assert map_regions(HAND, observed=ObservedStrategy()) == map_regions(HAND)


def test_observed_direct_boundary_moves_group_a():
    c = circle_at(0.95, 0.3)
    assert guideline_group(c, HAND).size_group.startswith("B")
    assert ggs_plan(c, HAND).strategy == "dam"
    s = ObservedStrategy(direct_min_d=0.9)
    g = guideline_group(c, HAND, observed=s)
    assert g.size_group == "A" and g.strategy == "direct" and "0.900" in g.reason
    assert ggs_plan(c, HAND, observed=s).strategy == "direct"
    # just below the observed boundary: B again
    assert guideline_group(circle_at(0.89, 0.3), HAND, observed=s).size_group.startswith("B")


def test_observed_regrasp_boundary_replaces_the_tip_boundary_only_when_asked():
    c = circle_at(0.3, 0.3)  # 0.140 <= 0.3 < 1: group B on the thesis map
    assert guideline_group(c, HAND).size_group == "B1"
    kept = ObservedStrategy(regrasp_max_d=0.45)  # robot_tip: evidence only
    assert guideline_group(c, HAND, observed=kept).size_group == "B1"
    used = ObservedStrategy(regrasp_max_d=0.45, regrasp_boundary="observed")
    g = guideline_group(c, HAND, observed=used)
    assert g.size_group.startswith("C") and g.d_tip_boundary == 0.45
    assert used.c_boundary_d(HAND) == 0.45
    assert kept.c_boundary_d(HAND) == pytest.approx(math.pi * 10.0 / 224.0)
    with pytest.raises(InvalidParameter, match="not below"):
        guideline_group(c, Hand.thesis(), observed=ObservedStrategy(direct_min_d=0.1,
                                                                   regrasp_max_d=0.05))


def test_no_friction_split_always_takes_the_easier_strategy():
    c = circle_at(0.5, 2.0)  # alpha = 63 deg: large friction -> B2 rolling
    assert guideline_group(c, HAND).size_group == "B2"
    g = guideline_group(c, HAND, observed=ObservedStrategy(friction_split=False))
    assert g.size_group == "B1" and g.strategy == "sliding"
    assert g.friction_small is False  # the physical test is still reported


def test_observed_adjustment_shapes_add_but_never_remove():
    hexa = col("hexagon", 60, 0.3)  # resting face 34.6 mm: a 12 mm gap at 20 deg tilt
    assert guideline_group(hexa, HAND).shape_group == "D1"
    s = ObservedStrategy(adjustment_shapes=("hexagon",))
    g = guideline_group(hexa, HAND, observed=s)
    assert g.shape_group == "D2" and "observed in humans" in g.reason
    ggs = ggs_plan(hexa, HAND, observed=s)
    assert ggs.strategy == "dam_rotating" and ggs.phases[1] == "initial_adjustment"
    assert adjustment_params(hexa, HAND) is None
    adj = adjustment_params(hexa, HAND, force=True)
    assert adj is not None and 0 < adj.target_tilt_deg < adj.max_tilt_deg
    plan = make_plan(hexa, HAND, observed=s)
    assert plan.adjustment == adj and plan.strategies[0].name == "dam_rotating"
    # a circle has no resting face: an observed adjustment cannot apply
    circ = col("circle", 20, 0.3)
    assert guideline_group(circ, HAND, observed=ObservedStrategy(adjustment_shapes=("circle",))
                           ).shape_group == "D1"
    assert ggs_plan(circ, HAND, observed=ObservedStrategy(adjustment_shapes=("circle",))
                    ).strategy == "dam"
    # geometry needs it for the triangle; an observation without triangles keeps it
    tri = col("triangle", 25, 0.3)
    assert ggs_plan(tri, HAND, observed=ObservedStrategy(adjustment_shapes=())
                    ).needs_initial_adjustment


def test_choose_spcm_at_a_fixed_delta():
    k = np.array([0.1, 0.2, 0.4, 0.8, 1.6])
    dg = np.array([10.0, 20.0, 30.0, 40.0])
    region = np.zeros((5, 4), dtype=bool)
    region[1:5, 1] = True  # column 20 deg: k 0.2 .. 1.6
    region[0:3, 3] = True  # column 40 deg: k 0.1 .. 0.4
    empty = np.zeros_like(region)
    s = choose_spcm(region, empty, k, dg, HAND, delta_theta_p_deg=40.0)
    assert s.delta_theta_p_deg == 40.0 and s.k_theta_Nm_per_rad == 0.2  # middle of 0.1..0.4
    s = choose_spcm(region, empty, k, dg, HAND, delta_theta_p_deg=20.0)
    assert s.delta_theta_p_deg == 20.0 and s.k_theta_Nm_per_rad in (0.4, 0.8)
    assert choose_spcm(region, empty, k, dg, HAND, delta_theta_p_deg=10.0) is None
    with pytest.raises(InvalidParameter, match="not a value"):
        choose_spcm(region, empty, k, dg, HAND, delta_theta_p_deg=25.0)


def test_plan_uses_the_observed_ramp_and_picks_k_theta_from_the_lift_map():
    c = col("circle", 32, 0.7)
    s = ObservedStrategy(delta_theta_p_deg=42.5, ramp_duration_s=1.7, theta_p_start_deg=12.0)
    plan = make_plan(c, HAND, observed=s)
    sp = plan.spcm
    assert sp.delta_theta_p_deg == 42.5 and sp.theta_p_start_deg == 12.0
    assert sp.ramp_rate_deg_per_s == pytest.approx(42.5 / 1.7)
    # the chosen k_theta lifts the object at the observed delta (independent map evaluation)
    lm = lift_map(HAND, c, np.array([sp.k_theta_Nm_per_rad]), np.array([42.5]))
    assert bool(np.asarray(lm.sufficient | lm.csm)[0, 0])
    assert any("from observation" in n for n in plan.notes)
    back = Plan.from_json(plan.to_json())
    assert back.observed == s.to_dict() and back.spcm == sp
    assert json.loads(plan.to_json())["observed"]["delta_theta_p_deg"] == 42.5


def test_plan_falls_back_to_the_map_when_the_observed_delta_does_not_lift():
    c = col("circle", 20, 0.3)  # lifts only for delta_theta_p <= 35 deg on this map
    default = make_plan(c, HAND)
    plan = make_plan(c, HAND, observed=ObservedStrategy(delta_theta_p_deg=60.0))
    assert plan.spcm.delta_theta_p_deg == default.spcm.delta_theta_p_deg
    assert plan.spcm.k_theta_Nm_per_rad == default.spcm.k_theta_Nm_per_rad
    assert any("does not lift" in n for n in plan.notes)
