"""The GGS palm carry starts over with the plain DAM when the object falls off the fingertips.

A 12 mm rectangle on paper is lifted only ~8 mm by the SPCM after the initial adjustment; during
the palm descent (fingertips fixed in the world, fingers folding) it falls back to the table, and
the palm comes down to the object's height above the table without the palm sensor turning ON
(``carry_stop`` ``floor``). Closing the fingers there grasps nothing; approaching again and running
the plain DAM from where the object lies grasps it.
"""

from dataclasses import replace

from robot.simulate import SimOptions, simulate
from robot.strategies.initial_adjustment import InitialAdjustmentGrasp
from robot.sweeps.objects import SURFACE_MU, cell_strategy
from transfer.column import Column, section_from_height
from transfer.hand import Hand


def test_the_retry_is_on_by_default_in_the_sweep():
    col = Column.from_mu(section_from_height("circle", 24.0), SURFACE_MU["rubber"],
                         mass_kg=0.04, surface="rubber")
    _, ggs, _ = cell_strategy(col, Hand.thesis(), "ggs")
    assert ggs.carry is not None and ggs.carry.retry_plain_if_lost  # type: ignore[attr-defined]


def test_a_lost_object_is_grasped_by_the_plain_dam_retry_and_not_without_it():
    hand = Hand.thesis()
    col = Column.from_mu(section_from_height("rectangle", 12.0), SURFACE_MU["paper"],
                         mass_kg=0.04, surface="paper")
    _, ggs, _ = cell_strategy(col, hand, "ggs")
    assert isinstance(ggs, InitialAdjustmentGrasp) and ggs.carry is not None
    opt = SimOptions(max_sim_s=40.0)
    without = simulate(hand, col, replace(ggs, carry=replace(ggs.carry, retry_plain_if_lost=False)),
                       options=opt)
    # The descent lost the object: the palm never touched it and nothing is held at the end.
    assert without.notes["carry_stop"] == "floor"
    assert not without.held and not without.success
    with_retry = simulate(hand, col, ggs, options=opt)
    assert with_retry.notes["carry_stop"] == "floor" and with_retry.notes["carry_retry"]
    names = [p.phase for p in with_retry.phases]
    # The hand goes back up, a second approach and SPCM follow the failed descent, and a single
    # torque phase closes the fingers after that second SPCM.
    assert names.count("spcm") == 2 and names.count("open") == 2 and names.count("grasp") == 1
    last_spcm = len(names) - 1 - names[::-1].index("spcm")
    assert names.index("palm_descent") < names.index("cage_lift") < last_spcm < names.index("grasp")
    assert with_retry.success and with_retry.notes["palm_contact_after_grasp"]
