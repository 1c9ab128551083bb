"""The GGS after the DAM lift: the envelope closed from the palm outwards
(:func:`robot.strategies.base.close_proximal_first`) and the initial adjustment's pusher leaving
a tilted triangle (the object pose is read here, on the test side, never by the strategies)."""

import math
from dataclasses import replace
from typing import Any

import numpy as np
import pytest
from sim_spread import describe, run_spread

from robot.driver import JointMode
from robot.exceptions import InvalidCommand
from robot.mujoco_hand import MujocoHand
from robot.simulate import SimOptions, run_strategy
from robot.strategies.base import apply_torques, close_proximal_first, normalised_torques_Nm
from robot.strategies.palm_carry import TorqueDither, dither_torques
from robot.success import object_pose
from robot.sweeps.objects import SURFACE_MU, cell_strategy
from transfer import Column, Hand, section_from_height

HAND = Hand.thesis()


def _column(shape: str, h_mm: float, surface: str) -> Column:
    return Column.from_mu(section_from_height(shape, h_mm), SURFACE_MU[surface], mass_kg=0.04,
                          surface=surface)


def _driver(col: Column) -> MujocoHand:
    opt = SimOptions(max_sim_s=40.0)
    return MujocoHand(HAND, col, options=opt.model, control_period_s=opt.control_period_s,
                      position_kp_Nm_per_rad=opt.position_kp_Nm_per_rad,
                      time_limit_s=opt.max_sim_s)


def test_closure_moves_the_links_in_order_from_the_palm():
    # fingers open in free space, far above the object: stage j may only move joints <= j
    d = _driver(_column("circle", 16.0, "paper"))
    qs: list[np.ndarray] = []
    d.add_observer(lambda drv: qs.append(drv.joint_angles_rad().copy()))
    d.wait(0.2)
    tau = normalised_torques_Nm(d, (20.0, 10.0, 10.0), 0.04)
    q0 = d.joint_angles_rad().copy()
    n0 = len(qs)
    settled = close_proximal_first(d, tau, ramp_s=0.1, settle_max_s=0.4)
    assert len(settled) == 3
    path = np.array(qs[n0:])
    # per stage (ramp 0.1 s + up to 0.4 s), find where each joint first moved by 3 deg
    first = [int(np.argmax(np.abs(path[:, :, j] - q0[:, j]).max(axis=1) > math.radians(3.0)))
             for j in range(3)]
    assert 0 < first[0] < first[1] < first[2]
    for i, f in enumerate(HAND.fingers):
        for j in range(f.n_joints):
            assert d.joint_mode(i, j) is JointMode.TORQUE


def test_closure_rejects_a_wrong_torque_array():
    d = _driver(_column("circle", 16.0, "paper"))
    with pytest.raises(InvalidCommand, match="shape"):
        close_proximal_first(d, np.zeros((2, 3)))
    with pytest.raises(InvalidCommand, match="ramp_s"):
        close_proximal_first(d, np.zeros((3, 3)), ramp_s=-1.0)


def test_torque_dither_oscillates_about_the_constant_torques_and_ends_on_them():
    # fingers in free space: tau (1 + a sin 2 pi f t) for the duration, then exactly tau
    d = _driver(_column("circle", 16.0, "paper"))
    tau = normalised_torques_Nm(d, (2.0, 1.0, 1.0), 0.04)
    apply_torques(d, tau)
    d.wait(0.05)
    seen: list[np.ndarray] = []
    d.add_observer(lambda drv: seen.append(drv.joint_torques_Nm().copy()))
    dither = TorqueDither(rel_amplitude=0.4, frequency_hz=10.0, duration_s=0.5)
    spent = dither_torques(d, tau, dither)
    assert spent == pytest.approx(0.5, abs=d.control_period_s)
    ratio = np.array([t[0, 0] / tau[0, 0] for t in seen])
    assert ratio.max() == pytest.approx(1.4, abs=0.02)
    assert ratio.min() == pytest.approx(0.6, abs=0.02)
    # 10 Hz for 0.5 s: 5 periods, 10 crossings of the constant torque (+-1 at the ends)
    crossings = int(np.sum(np.diff(np.sign(ratio - 1.0)) != 0))
    assert 8 <= crossings <= 11
    d.wait(d.control_period_s)
    np.testing.assert_allclose(d.joint_torques_Nm(), tau, rtol=1e-6, atol=1e-9)
    for i, f in enumerate(HAND.fingers):
        for j in range(f.n_joints):
            assert d.joint_mode(i, j) is JointMode.TORQUE


@pytest.mark.parametrize("amp", [0.0, 1.5, float("nan")])
def test_torque_dither_amplitude_is_checked(amp: float):
    with pytest.raises(InvalidCommand, match="rel_amplitude"):
        TorqueDither(rel_amplitude=amp)


def _run(shape: str, h_mm: float, surface: str, *, proximal_first: bool = True,
         closure_dither: bool = True):
    col = _column(shape, h_mm, surface)
    _, strategy, _ = cell_strategy(col, HAND, "ggs")
    if not proximal_first:
        strategy = replace(strategy, carry=replace(strategy.carry, proximal_first=False))
    if not closure_dither:
        strategy = replace(strategy, carry=replace(strategy.carry, closure_dither=None))
    d = _driver(col)
    return run_strategy(d, strategy)


def test_rubber_cylinder_closed_from_the_palm_is_enveloped_more_tightly():
    # mu = 1.2, 16 mm: the palm carry brings it to the palm; a single torque ramp curls the
    # distal links in first and leaves the middle links off; palm-first closes them.
    # One run suffices: over five perturbed scenes (sim_spread.FIVE) on MuJoCo 4.0.1-4.2.0 both
    # were enveloped every time, palm-first I_a 0.740-0.742, single ramp 0.814-0.874.
    good = _run("circle", 16.0, "rubber")
    assert good.success and good.outcome == "enveloped"
    bad = _run("circle", 16.0, "rubber", proximal_first=False)
    assert bad.I_b < 1.1  # at the palm either way
    assert good.I_a < bad.I_a - 0.03


def test_dithered_closure_envelops_the_16mm_paper_circle_and_never_leaves_it_looser():
    """16 mm paper circle, GGS with and without the closure dither, in five perturbed scenes
    (nominal, object +-0.5 mm in x, mass +-2 %; :mod:`sim_spread`).

    Chaotic contact: after the palm-outwards closure the fingers either stall with the tips on
    the object and links 1-2 of finger 0 off it (I_a 1.11-1.32) or reach the torque equilibrium
    with link 1 on it (I_a 0.72-0.81). The perturbation decides the branch, with or without the
    dither. On MuJoCo 4.0.1 / 4.1.0 the dither moved the nominal run from 1.29 to 0.81, on 4.2.0
    it did not (1.14 -> 1.11), which failed the old single-run check ``I_a < stalled - 0.3``.
    Means over the five runs, dither vs none: 0.96 vs 1.15 (4.0.1 and 4.1.0), 1.00 vs 1.00
    (4.2.0); the dithered closure enveloped 5 / 5 on every version.

    Asserted: with the dither at least 4 of 5 runs are enveloped, each ran the whole 1 s dither,
    every run ends at the palm, and the dither never leaves the links looser on average: mean I_a
    with it <= mean without + 0.1 (0.1 ~ one run of five moving from the equilibrium branch to
    the stall, 0.45 / 5). Catches a dither that shakes the object off the fingers or out of the
    palm, one that is not applied, and a closure that no longer envelops this cell. That the
    dither unsticks a stall is checked deterministically on the 12 mm hexagon (next test).
    """
    stalled = run_spread("circle", 16.0, "paper", "ggs", modify=_without_dither)
    dithered = run_spread("circle", 16.0, "paper", "ggs")
    msg = f"stalled: {describe(stalled)} | dithered: {describe(dithered)}"
    assert all(r.I_b < 1.1 for r in stalled + dithered), msg  # at the palm either way
    assert sum(r.success and r.outcome == "enveloped" for r in dithered) >= 4, msg
    assert all(r.notes["closure_dither_s"] == pytest.approx(1.0, abs=0.01) for r in dithered)
    assert all("closure_dither_s" not in r.notes for r in stalled)
    mean_dithered = float(np.mean([r.I_a for r in dithered]))
    mean_stalled = float(np.mean([r.I_a for r in stalled]))
    assert mean_dithered <= mean_stalled + 0.1, msg


def _without_dither(strategy: Any) -> Any:
    return replace(strategy, carry=replace(strategy.carry, closure_dither=None))


def test_dithered_closure_envelops_the_12mm_paper_hexagon_and_the_stalled_one_does_not():
    # The dither unsticking a stall. One run suffices: over five perturbed scenes
    # (sim_spread.FIVE) on MuJoCo 4.0.1-4.2.0 the stalled closure always ended on the fingertips
    # (I_a 2.14-2.59, I_b <= 1.06) and the dithered one was always enveloped (I_a 1.06-1.18).
    stalled = _run("hexagon", 12.0, "paper", closure_dither=False)
    assert stalled.I_b < 1.2 and not stalled.success
    res = _run("hexagon", 12.0, "paper")
    assert res.success and res.I_a < stalled.I_a - 0.5


def test_tilted_triangle_stays_on_the_inserted_finger():
    # 24 mm on rubber: after `insert` the pusher came down outside the near face, so the
    # triangle still rests tilted on its far edge and the inserted finger (it used to land on
    # the raised edge and push it flat); the DAM's SPCM then lifts it from there
    col = _column("triangle", 24.0, "rubber")
    _, strategy, _ = cell_strategy(col, HAND, "ggs")
    d = _driver(col)
    poses: list[tuple[float, float]] = []
    d.add_observer(lambda drv: poses.append((drv.time_s(), object_pose(drv).theta_deg)))
    res = run_strategy(d, strategy)
    assert res.notes["adjust_rotated"]
    ins = next(p for p in res.phases if p.phase == "insert")
    theta_end = next(th for t, th in poses if t >= ins.t_end_s - 1e-9)
    assert abs(theta_end) > 15.0
    assert "spcm" in res.lifted_in


def test_tilted_triangle_is_enveloped():
    # 32 mm on paper (never grasped before the palm-first closure, Fig. 5.5: it is)
    res = _run("triangle", 32.0, "paper")
    assert res.success and res.outcome == "enveloped"
