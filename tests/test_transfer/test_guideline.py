import math

import pytest

from transfer import Column, Hand, guideline_group, section_from_height
from transfer.guideline import GROUP_STRATEGIES, GuidelineGroup, map_regions

HAND = Hand.thesis()
B = math.pi * 10 / 224  # pi D_tip / L_r = 0.140


def group(shape, h, mu):
    return guideline_group(Column.from_mu(section_from_height(shape, h), mu), HAND)


@pytest.mark.parametrize(
    ("shape", "h", "mu", "label", "strategy"),
    [
        ("circle", 80, 0.3, "A/D1", "direct"),  # d = 1.12
        ("circle", 80, 1.3, "A/D1", "direct"),  # friction does not matter for A
        ("circle", 32, 0.3, "B1/D1", "sliding"),  # alpha 16.7 < theta_btm 31.6
        ("circle", 32, 1.3, "B2/D1", "rolling"),  # Fig. 2.16: sliding blocked at mu = 1.3
        ("hexagon", 30, 0.3, "B1/D1", "sliding"),  # theta_btm = 30
        ("hexagon", 30, 0.7, "B2/D1", "rolling"),
        ("circle", 5, 0.3, "C1/D1", "regrasping"),  # d = 0.07 < 0.14
        ("circle", 5, 1.3, "C2/D1", "regrasping_rolling"),
        ("triangle", 20, 0.3, "B1/D2", "sliding_rotating"),
        ("rectangle", 30, 0.3, "B1/D2", "sliding_rotating"),
        ("rectangle", 80, 0.3, "A/D2", "direct_rotating"),
        ("triangle", 5, 0.3, "C2/D2", "regrasping_rolling"),  # no fingertip gap can be made
    ],
)
def test_table_2_1_groups(shape, h, mu, label, strategy):
    g = group(shape, h, mu)
    assert g.label == label
    assert g.strategy == strategy
    assert label.split("/")[0] in g.reason and f"{g.d_robot:.3f}" in g.reason


def test_boundaries_are_inclusive_as_in_fig_2_11():
    # a circle with H = D_tip sits exactly on pi D_tip / L_r -> group B
    g = group("circle", 10.0, 0.05)
    assert g.d_robot == pytest.approx(B)
    assert g.size_group.startswith("B")
    # L_o = L_r -> group A
    g = group("circle", 224 / math.pi, 0.3)
    assert g.d_robot == pytest.approx(1.0) and g.size_group == "A"


def test_frictionless_limit_is_small_friction_whenever_theta_positive():
    for shape in ("circle", "hexagon", "rectangle", "triangle"):
        g = group(shape, 30, 1e-6)
        assert g.friction_small, shape
        assert g.size_group == "B1"


def test_numbers_are_data_and_round_trip():
    g = group("circle", 32, 0.7)
    assert g.theta_btm_deg == pytest.approx(math.degrees(math.asin(11 / 21)))
    assert g.alpha_deg == pytest.approx(math.degrees(math.atan(0.7)))
    assert not g.friction_small  # 35.0 >= 31.6
    assert GuidelineGroup.from_dict(g.to_dict()) == g
    assert g.description == f"{GROUP_STRATEGIES['B2']}, {GROUP_STRATEGIES['D1']}"


def test_map_regions_cover_both_panels():
    rows = map_regions(HAND)
    assert len(rows) == 2 * 4 * 3
    small = {(r["shape"], r["d_robot_min"]): r["label"] for r in rows if r["friction_small"]}
    large = {(r["shape"], r["d_robot_min"]): r["label"] for r in rows if not r["friction_small"]}
    assert small[("circle", 0.0)] == "C1/D1" and large[("circle", 0.0)] == "C2/D1"
    assert small[("triangle", B)] == "B1/D2" and large[("hexagon", B)] == "B2/D1"
    assert small[("rectangle", 1.0)] == "A/D2"


def test_ch2_hand_puts_fig_2_15_in_the_sliding_group_and_fig_2_16_in_the_rolling_group():
    """Sec. 2.3.3-2.3.4: the 32 mm cylinder is a sliding-grasp object (B1, alpha < theta_btm) at
    mu = 0.7 (Fig. 2.15) and a rolling-grasp object (B2) at mu = 1.3 (Fig. 2.16, 2.17). The Ch. 2
    hand's fingertip (not given in the thesis) is chosen so that this holds; the Ch. 4 model's
    10 mm tip makes both B2."""
    import math

    from transfer.column import Column, section_from_height
    from transfer.geometry import theta_btm_deg
    from transfer.guideline import guideline_group
    from transfer.hand import Hand

    sec = section_from_height("circle", 32.0)
    ch2 = Hand.thesis_ch2()
    theta = theta_btm_deg(sec, ch2.d_tip_mm)
    assert math.degrees(math.atan(0.7)) < theta <= math.degrees(math.atan(1.3))
    # midway between the two friction angles, within a degree
    assert abs(theta - (math.degrees(math.atan(0.7)) + math.degrees(math.atan(1.3))) / 2) < 1.0
    groups = {mu: guideline_group(Column.from_mu(sec, mu, mass_kg=0.04), ch2) for mu in (0.7, 1.3)}
    assert (groups[0.7].label, groups[0.7].strategy) == ("B1/D1", "sliding")
    assert (groups[1.3].label, groups[1.3].strategy) == ("B2/D1", "rolling")
    g10 = guideline_group(Column.from_mu(sec, 0.7, mass_kg=0.04), Hand.thesis())
    assert g10.strategy == "rolling"
