"""The GGS's palm-to-object motion after the DAM lift (robot.strategies.palm_carry.PalmCarry).

Under large friction (rubber, mu = 1.2) the lifted object sticks to the distal links and the
plain DAM closes the fingers round it well below the palm; bringing the palm down to it first
(fingertips kept in place, palm ON/OFF sensor) puts it against the palm before the torque phase.
"""

import pytest

from robot.exceptions import InvalidCommand
from robot.simulate import SimOptions, simulate
from robot.strategies.approach import ApproachParams
from robot.strategies.base import PhaseLog
from robot.strategies.dither import DitheredDam, SpcmRamp, dam_after_contact
from robot.strategies.finish import ReleaseCheck
from robot.strategies.ggs_executor import StrategyKit
from robot.strategies.palm_carry import PalmCarry
from robot.sweeps.objects import SURFACE_MU, cell_strategy
from transfer.column import Column, section_from_height
from transfer.hand import Hand


def _rubber(shape: str, h_mm: float) -> Column:
    return Column.from_mu(section_from_height(shape, h_mm), SURFACE_MU["rubber"], mass_kg=0.04,
                          surface="rubber")


def test_palm_carry_parameters_are_checked():
    with pytest.raises(InvalidCommand, match="descend_speed"):
        PalmCarry(descend_speed_mm_per_s=0.0)
    with pytest.raises(InvalidCommand, match="settle_s"):
        PalmCarry(settle_s=-1.0)
    with pytest.raises(InvalidCommand, match="object height"):
        dam_after_contact(None, PhaseLog(), SpcmRamp(), None, tau_norm=(2.0,), mass_kg=0.04,  # type: ignore[arg-type]
                          grasp_max_s=1.0, release=ReleaseCheck(), carry=PalmCarry())


def test_the_kit_passes_the_carry_to_both_dam_branches_and_the_sweep_turns_it_on():
    assert StrategyKit().carry is None
    kit = StrategyKit(carry=PalmCarry())
    dam = kit.make("dam", 24.0)
    assert isinstance(dam, DitheredDam) and dam.carry == PalmCarry()
    assert kit.make("dam_rotating", 24.0).carry == PalmCarry()  # type: ignore[attr-defined]
    _, dam_only, _ = cell_strategy(_rubber("circle", 24.0), Hand.thesis(), "dam")
    assert not hasattr(dam_only, "carry")  # Fig. 5.1's DAM is unchanged


def test_palm_carry_envelops_a_24mm_rubber_cylinder_that_the_plain_dam_holds_below_the_palm():
    hand = Hand.thesis()
    col = _rubber("circle", 24.0)
    _, ggs, _ = cell_strategy(col, hand, "ggs")
    assert isinstance(ggs, DitheredDam) and ggs.carry is not None
    opt = SimOptions(max_sim_s=40.0)
    with_carry = simulate(hand, col, ggs, options=opt)
    without = simulate(hand, col, DitheredDam(ggs.approach, ramp=ggs.ramp, dither=ggs.dither,
                                              tau_norm=ggs.tau_norm, mass_kg=ggs.mass_kg),
                       options=opt)
    # Without the carry the object is held, but its centre stays more than 1.6 H/2 below the
    # palm (the wedge effect is blocked: it sticks to the distal links).
    assert without.held and not without.success and without.I_b > 1.6
    # With it the palm finds the object (palm sensor), the cage carries it up and the torque
    # phase closes round it at the palm: I_b about 1 (the thesis' value for a cylinder).
    assert with_carry.notes["carry_stop"] == "palm"
    assert with_carry.notes["palm_contact_after_grasp"]
    assert with_carry.success and with_carry.I_b < 1.1
    names = [p.phase for p in with_carry.phases]
    assert names.index("spcm") < names.index("palm_descent") < names.index("cage_lift") \
        < names.index("grasp")
    # The descent never put the palm below the object's height above the table.
    assert 0.0 < with_carry.notes["carry_descent_mm"] < ApproachParams(24.0).palm_height_mm - 24.0
