import pytest

from transfer import Column, DitherParams, Hand, InvalidParameter, ggs_plan, section_from_height

HAND = Hand.thesis()


def plan(shape, h, **kw):
    return ggs_plan(Column.from_mu(section_from_height(shape, h), 0.3), HAND, **kw)


def test_large_object_direct_grasp():
    p = plan("circle", 80)  # d = 1.12 > 1
    assert p.strategy == "direct"
    assert p.phases == ("lower_until_palm_contact", "constant_torque")


def test_small_round_object_dam():
    p = plan("hexagon", 20)
    assert p.strategy == "dam" and not p.needs_initial_adjustment
    assert p.phases == ("approach", "spcm", "constant_torque")


@pytest.mark.parametrize("shape", ["triangle", "rectangle"])
def test_flat_bottom_gets_initial_adjustment_first(shape):
    p = plan(shape, 20)
    assert p.strategy == "dam_rotating"
    assert p.phases == ("approach", "initial_adjustment", "spcm", "constant_torque")
    assert "Fig. 5.3" in p.reason


def test_boundary_d_robot_one_is_dam():
    # Sec. 5.2: direct only when 1.0 < d_robot
    p = plan("circle", 50, d_robot=1.0)
    assert p.strategy == "dam"


def test_dither_parameters():
    d = DitherParams(amplitude_deg=1.0, frequency_hz=30.0, duration_s=0.2)
    assert plan("circle", 20, dither=d).dither == d
    with pytest.raises(InvalidParameter, match="amplitude_deg"):
        DitherParams(amplitude_deg=0.0)
    with pytest.raises(InvalidParameter, match="max_retries"):
        DitherParams(max_retries=-1)
