"""The GGS executor and the strategy kit."""

import pytest

from robot.exceptions import InvalidCommand
from robot.mujoco_hand import MujocoHand
from robot.strategies.direct import DirectGrasp
from robot.strategies.dither import DitheredDam
from robot.strategies.ggs_executor import KIT_STRATEGIES, StrategyKit, run_ggs
from robot.strategies.initial_adjustment import InitialAdjustmentGrasp
from robot.strategies.regrasping import RegraspingGrasp
from robot.strategies.sliding import SlidingGrasp
from robot.success import judge
from robot.sweeps.objects import plan_kit
from transfer import Column, DitherParams, Hand, ggs_plan, section_from_height

HAND = Hand()


def test_kit_builds_every_named_strategy():
    kit = StrategyKit()
    types = {"direct": DirectGrasp, "sliding": SlidingGrasp, "dam": DitheredDam,
             "regrasping": RegraspingGrasp, "regrasping_rolling": RegraspingGrasp,
             "dam_rotating": InitialAdjustmentGrasp, "sliding_rotating": InitialAdjustmentGrasp,
             "direct_rotating": InitialAdjustmentGrasp,
             "regrasping_rotating": InitialAdjustmentGrasp}
    for name, cls in types.items():
        s = kit.make(name, 20.0)
        assert isinstance(s, cls), name
        if hasattr(s, "approach") and not isinstance(s, DirectGrasp):
            assert s.approach.h_object_mm == 20.0
    assert kit.make("dam_rotating", 20.0).then == "dam"
    assert set(types) | {"rolling"} == set(KIT_STRATEGIES)
    with pytest.raises(InvalidCommand, match="unknown strategy"):
        kit.make("juggle", 20.0)


@pytest.mark.parametrize("shape, h, chosen", [("hexagon", 24.0, "dam"),
                                              ("rectangle", 32.0, "dam_rotating")])
def test_ggs_grasps_by_the_branch_of_fig_5_2(shape, h, chosen):
    col = Column.from_mu(section_from_height(shape, h), 0.4)
    g = ggs_plan(col, HAND, dither=DitherParams(amplitude_deg=1.5))
    assert g.strategy == chosen
    d = MujocoHand(HAND, col, time_limit_s=30)
    # the plan's parameters (SPCM from the lift map, palm carry), as the sweep and replay run it
    res = run_ggs(d, g, plan_kit(col, HAND), lambda drv: judge(drv).success, h_object_mm=h)
    assert res.success and res.strategies == (chosen,)
    assert res.trace[0]["d_robot"] == pytest.approx(g.d_robot)
    assert res.attempts[0].outcome == "success"
