"""The GGS after the DAM lift: the envelope closed from the palm outwards
(:func:`robot.strategies.base.close_proximal_first`) and the initial adjustment's pusher leaving
a tilted triangle (the object pose is read here, on the test side, never by the strategies)."""

import math
from dataclasses import replace

import numpy as np
import pytest

from robot.driver import JointMode
from robot.exceptions import InvalidCommand
from robot.mujoco_hand import MujocoHand
from robot.simulate import SimOptions, run_strategy
from robot.strategies.base import close_proximal_first, normalised_torques_Nm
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


def _run(shape: str, h_mm: float, surface: str, *, proximal_first: bool = True):
    col = _column(shape, h_mm, surface)
    _, strategy, _ = cell_strategy(col, HAND, "ggs")
    if not proximal_first:
        strategy = replace(strategy, carry=replace(strategy.carry, proximal_first=False))
    d = _driver(col)
    return run_strategy(d, strategy)


def test_rubber_cylinder_closed_from_the_palm_is_enveloped_more_tightly():
    # mu = 1.2, 16 mm: the palm carry brings it to the palm; a single torque ramp curls the
    # distal links in first and leaves the middle links off; palm-first closes them
    good = _run("circle", 16.0, "rubber")
    assert good.success and good.outcome == "enveloped"
    bad = _run("circle", 16.0, "rubber", proximal_first=False)
    assert bad.I_b < 1.1  # at the palm either way
    assert good.I_a < bad.I_a - 0.03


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
