"""Shape x size x surface sweeps (Fig. 5.1 / 5.5) on a tiny grid."""

import pandas as pd
import pytest
from sim_spread import FIVE, HAND, column, driver

from robot.exceptions import InvalidCommand
from robot.simulate import run_strategy
from robot.strategies.dam import DamGrasp
from robot.success import ContactTrace, object_pose
from robot.sweeps.objects import (
    SURFACE_MU,
    cell_strategy,
    fig51_agreement,
    fig51_expected,
    objects_sweep,
    plot_objects,
)
from transfer.column import Circle, Column
from transfer.hand import Hand
from transfer.plan import make_plan


def test_dam_with_plan_parameters_grasps_small_circles_but_never_triangles(tmp_path):
    """Fig. 5.1's trend on a tiny grid: with the lift map's SPCM parameters the DAM envelops a
    16 mm cylinder on paper (the fixed k_theta = 0.1 N m/rad did not even lift it), while the
    triangle is not grasped at either size."""
    calls = []

    def serial(fn, tasks):
        calls.append(len(tasks))
        return [fn(t) for t in tasks]

    dam = objects_sweep("dam", shapes=("circle", "triangle"), d_obj=(1.6, 3.2),
                        surfaces=("paper",), map_fn=serial)
    assert calls == [4]
    assert list(dam.columns[:4]) == ["strategy", "shape", "surface", "mu"]
    by = dam.set_index(["shape", "d_obj"])
    assert by.loc[("circle", 1.6), "success"] and by.loc[("circle", 3.2), "success"]
    assert not by.loc[("triangle", 1.6), "success"]
    assert not by.loc[("triangle", 3.2), "success"]
    assert "spcm" in by.loc[("circle", 1.6), "lifted_in"]
    assert by.loc[("circle", 3.2), "h_object_mm"] == 32.0
    assert by.loc[("circle", 3.2), "mu"] == pytest.approx(SURFACE_MU["paper"])
    # The cell ran the plan's SPCM choice, not the strategy defaults.
    plan = make_plan(Column.from_mu(Circle(16.0), SURFACE_MU["paper"], mass_kg=0.04),
                     Hand.thesis())
    assert by.loc[("circle", 1.6), "k_theta_Nm_per_rad"] == pytest.approx(
        plan.spcm.k_theta_Nm_per_rad, rel=1e-5)
    assert by.loc[("circle", 1.6), "delta_theta_p_deg"] == plan.spcm.delta_theta_p_deg
    png = plot_objects(dam, tmp_path / "fig.png")
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_ggs_adds_the_initial_adjustment_for_the_rectangle():
    """32 mm paper rectangle: the sweep's GGS cell chooses the DAM with the initial adjustment
    and envelops it; the adjustment only tilts the box and props it on the inserted finger, and
    the DAM's SPCM lifts it.

    The old check ``lifted_in.startswith("spcm")`` read one trajectory: while the finger slides
    in under the raised edge, the box hops off the table for a few control periods (7-15 of the
    1424 periods of the 7.1 s insert, measured in five perturbed scenes on MuJoCo 4.0.1, 4.1.0
    and 4.2.0). Three of them in a row count as "lifted in insert"; that happened in 2-3 of the
    five runs on each version, and in the nominal one on 4.2.0 only. In all 15 runs the box was
    on the table at the end of the insert, tilted 36.8-37.1 deg, then lifted in the SPCM phase.

    Asserted for five perturbed scenes (nominal, +-0.5 mm, mass +-2 %; ground truth read on the
    test side): the box touches the table at the end of the insert, is still tilted by more
    than 20 deg, was off the table for at most 40 periods (0.2 s) of the insert, is lifted in
    the SPCM phase, and at least 4 of 5 runs are enveloped. Catches an insertion that carries
    the box (lifts it itself, or drops it flat), and a GGS that no longer envelops it.
    """
    ggs = objects_sweep("ggs", shapes=("rectangle",), d_obj=(3.2,), surfaces=("paper",))
    row = ggs.loc[0]
    assert row["chosen"] == "dam_rotating" and bool(row["success"])
    assert "spcm" in row["lifted_in"].split("+")
    enveloped = 0
    for p in FIVE:
        col = column("rectangle", 32.0, "paper", mass_kg=0.04 * p.mass_scale)
        _, strategy, _ = cell_strategy(col, HAND, "ggs")
        d = driver(col, p)
        trace = ContactTrace(d)
        d.add_observer(trace)
        poses: list[tuple[float, float]] = []
        d.add_observer(lambda drv, poses=poses: poses.append((drv.time_s(),
                                                              object_pose(drv).theta_deg)))
        res = run_strategy(d, strategy)
        ins = next(ph for ph in res.phases if ph.phase == "insert")
        on = [o for t, o in zip(trace.time_s, trace.on_table, strict=True)
              if ins.t_start_s - 1e-9 <= t <= ins.t_end_s + 1e-9]
        theta_end = next(th for t, th in poses if t >= ins.t_end_s - 1e-9)
        what = (f"{p}: on table at insert end {on[-1]}, off {on.count(False)} / {len(on)}, "
                f"theta {theta_end:.1f} deg, lifted_in {res.lifted_in}")
        assert on[-1] and on.count(False) <= 40 and abs(theta_end) > 20.0, what
        assert "spcm" in res.lifted_in, what
        enveloped += bool(res.success and res.outcome == "enveloped")
    assert enveloped >= 4


def test_bad_arguments():
    with pytest.raises(InvalidCommand, match="sweep strategy"):
        objects_sweep("sliding")
    with pytest.raises(InvalidCommand, match="surface"):
        objects_sweep("dam", surfaces=("glass",))
    with pytest.raises(InvalidCommand, match="shape"):
        objects_sweep("dam", shapes=("blob",))
    with pytest.raises(InvalidCommand, match="delta_theta_p_deg"):
        objects_sweep("dam", delta_theta_p_deg=0.0)
    with pytest.raises(InvalidCommand, match="k_theta_Nm_per_rad"):
        objects_sweep("dam", k_theta_Nm_per_rad=-1.0)
    with pytest.raises(InvalidCommand, match="mass_kg"):
        objects_sweep("dam", mass_kg=0.0)


def test_spcm_override_replaces_the_plan_choice_and_keeps_the_rest():
    """``delta_theta_p_deg`` / ``k_theta_Nm_per_rad`` replace the lift map's SPCM choice in the
    strategy a cell runs (DAM and the GGS's DAM ramp); torques and everything else stay the
    plan's."""
    hand = Hand.thesis()
    col = Column.from_mu(Circle(16.0), SURFACE_MU["paper"], mass_kg=0.04)
    plan = make_plan(col, hand)
    assert plan.spcm.delta_theta_p_deg != 65.0
    _, dam, info = cell_strategy(col, hand, "dam", delta_theta_p_deg=65.0)
    assert isinstance(dam, DamGrasp)
    assert dam.delta_theta_p_deg == 65.0
    assert dam.k_theta_Nm_per_rad == pytest.approx(plan.spcm.k_theta_Nm_per_rad)
    assert dam.ramp_rate_deg_per_s == plan.spcm.ramp_rate_deg_per_s
    assert info["spcm_region"] == "override" and info["delta_theta_p_deg"] == 65.0
    _, dam_k, info_k = cell_strategy(col, hand, "dam", k_theta_Nm_per_rad=0.5)
    assert dam_k.k_theta_Nm_per_rad == 0.5
    assert dam_k.delta_theta_p_deg == plan.spcm.delta_theta_p_deg
    _, ggs, _ = cell_strategy(col, hand, "ggs", delta_theta_p_deg=65.0)
    ramps = [v for v in vars(ggs).values() if hasattr(v, "delta_theta_p_deg")]
    assert ramps and all(r.delta_theta_p_deg == 65.0 for r in ramps)
    _, plain, info_plain = cell_strategy(col, hand, "dam")
    assert plain.delta_theta_p_deg == plan.spcm.delta_theta_p_deg
    assert info_plain["spcm_region"] == plan.spcm.region


def test_fig51_reference_follows_the_thesis_text():
    """Sec. 5.1: circles above d_obj 0.7, hexagons above 0.9, rectangles above 1.2, never a
    triangle ("larger than": the limit itself fails)."""
    assert fig51_expected("circle", 0.8) and not fig51_expected("circle", 0.7)
    assert not fig51_expected("hexagon", 0.8) and fig51_expected("hexagon", 1.2)
    assert not fig51_expected("rectangle", 1.2) and fig51_expected("square", 1.6)
    assert not any(fig51_expected("triangle", d) for d in (0.8, 1.6, 3.2, 10.0))
    with pytest.raises(InvalidCommand, match="no shape"):
        fig51_expected("star", 1.0)
    frame = pd.DataFrame({"shape": ["circle", "rectangle", "triangle", "hexagon"],
                          "d_obj": [0.8, 0.8, 3.2, 2.4], "success": [True, True, False, False],
                          "surface": "paper", "strategy": "dam"})
    # circle 0.8 grasped (as stated), rectangle 0.8 grasped (stated: fails), triangle failed
    # (as stated), hexagon 2.4 failed (stated: grasped)
    assert fig51_agreement(frame) == (2, 4)
