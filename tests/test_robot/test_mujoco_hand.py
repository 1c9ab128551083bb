"""Joint modes, sensors and stepping of MujocoHand against analytic expectations."""

import math

import mujoco
import numpy as np
import pytest

from robot.driver import (
    CompliantCommand,
    HandDriver,
    JointMode,
    LockCommand,
    PositionCommand,
    SimulationDiverged,
    TimeLimitReached,
    TorqueCommand,
)
from robot.exceptions import InvalidCommand
from robot.model import ModelOptions
from robot.mujoco_hand import MujocoHand
from transfer import Column, Hand, section_from_height

HAND = Hand()
COL = Column.from_mu(section_from_height("circle", 32.0), 0.7)


def _dof(h: MujocoHand, name: str) -> int:
    return int(h.model.jnt_dofadr[mujoco.mj_name2id(h.model, mujoco.mjtObj.mjOBJ_JOINT, name)])


def test_is_a_hand_driver():
    assert isinstance(MujocoHand(HAND, COL), HandDriver)


def test_torque_mode_static_torque_equals_command_against_the_table():
    h = MujocoHand(HAND, COL, options=ModelOptions(hand_z0_mm=60.0))
    tau = 0.03
    h.command(0, 1, LockCommand(0.0))
    h.command(0, 2, LockCommand(0.0))
    h.command(0, 0, TorqueCommand(tau))
    h.wait(1.0)
    q = h.joint_angles_rad()[0]
    # straight finger pressed on the table: tip centre at table + r_tip
    assert 90.0 * math.sin(q[0]) == pytest.approx(60.0 - 5.0, abs=0.3)
    assert h.joint_torques_Nm()[0, 0] == pytest.approx(tau, abs=1e-9)
    # the obstacle bears the whole commanded torque (contact torque at joint 1)
    assert h.data.qfrc_constraint[_dof(h, "f0_j0")] == pytest.approx(-tau, rel=0.02)
    assert abs(h.data.qvel[_dof(h, "f0_j0")]) < 1e-3


def test_compliant_mode_deflection_is_torque_over_stiffness():
    h = MujocoHand(HAND, COL)
    k, ref, bias = 0.2, 0.3, 0.02
    h.command(1, 0, CompliantCommand(k, ref, bias))
    h.wait(1.0)
    assert h.joint_angles_rad()[1, 0] == pytest.approx(ref + bias / k, abs=1e-4)
    load = -0.04
    h.data.qfrc_applied[_dof(h, "f1_j0")] = load
    h.wait(1.5)
    q = h.joint_angles_rad()[1, 0]
    assert q - (ref + bias / k) == pytest.approx(load / k, abs=2e-4)
    assert h.joint_torques_Nm()[1, 0] == pytest.approx(-load, abs=2e-4)
    assert h.joint_mode(1, 0) is JointMode.COMPLIANT


def test_locked_joint_keeps_its_angle_under_load_and_reads_the_reaction():
    h = MujocoHand(HAND, COL)
    h.command(2, 1, PositionCommand(0.5))
    h.wait(0.5)
    h.command(2, 1, LockCommand())
    q0 = h.joint_angles_rad()[2, 1]
    h.data.qfrc_applied[_dof(h, "f2_j1")] = 0.05
    h.wait(0.5)
    assert h.joint_angles_rad()[2, 1] == pytest.approx(q0, abs=2e-3)
    assert h.joint_torques_Nm()[2, 1] == pytest.approx(-0.05, rel=0.02)


def test_position_ramp_moves_at_the_rate_and_reaches_the_target():
    h = MujocoHand(HAND, COL)
    h.command(0, 2, PositionCommand(1.0, rate_rad_per_s=2.0))
    h.wait(0.25)
    assert h.joint_angles_rad()[0, 2] == pytest.approx(0.5, abs=0.05)
    h.wait(0.5)
    assert h.joint_angles_rad()[0, 2] == pytest.approx(1.0, abs=0.01)


def test_palm_contact_turns_on_when_the_palm_touches_the_object():
    h = MujocoHand(HAND, COL)
    h.move_hand(45.0, speed_mm_per_s=100.0)
    h.wait(1.5)
    assert not h.palm_contact()
    h.move_hand(25.0, speed_mm_per_s=50.0)
    h.wait(1.0)
    assert h.palm_contact()
    assert h.hand_z_mm() == pytest.approx(32.0, abs=1.5)  # the palm rests on the object's top


def test_table_slider_moves_and_reads_its_height():
    h = MujocoHand(HAND, COL)
    h.move_table(-10.0, speed_mm_per_s=20.0)
    h.wait(0.25)
    assert h.table_z_mm() == pytest.approx(-5.0, abs=0.5)
    h.wait(0.6)
    assert h.table_z_mm() == pytest.approx(-10.0, abs=0.1)
    r = h.read()
    assert r.table_z_mm == h.table_z_mm() and r.joint_angles_rad.shape == (3, 3)


def test_divergence_is_detected_not_crashed():
    h = MujocoHand(HAND, COL)
    h.wait(0.01)
    h.data.qvel[:] = np.nan
    with pytest.raises(SimulationDiverged):
        h.wait(0.01)


def test_time_limit():
    h = MujocoHand(HAND, COL, time_limit_s=0.05)
    with pytest.raises(TimeLimitReached):
        h.wait(1.0)
    assert h.time_s() == pytest.approx(0.05)
    assert h.sim_steps == 50


def test_invalid_commands():
    h = MujocoHand(HAND, COL)
    with pytest.raises(InvalidCommand, match="finger"):
        h.command(3, 0, TorqueCommand(0.1))
    with pytest.raises(InvalidCommand, match="joint"):
        h.command(0, 3, TorqueCommand(0.1))
    with pytest.raises(InvalidCommand, match="k_theta"):
        CompliantCommand(0.0, 0.0)
    with pytest.raises(InvalidCommand, match="rate"):
        PositionCommand(0.1, rate_rad_per_s=-1.0)
    with pytest.raises(InvalidCommand, match="control_period_s"):
        MujocoHand(HAND, COL, control_period_s=0.0025)
    with pytest.raises(InvalidCommand, match="speed"):
        h.move_table(-1.0, speed_mm_per_s=0.0)


def test_a_new_hand_has_its_initial_state_computed_before_the_first_step():
    """Body poses and sensors of the initial state exist at once (a render of a fresh hand is not
    black, a read before stepping is not a zero that was never measured)."""
    h = MujocoHand(HAND, COL)
    palm = mujoco.mj_name2id(h.model, mujoco.mjtObj.mjOBJ_BODY, "hand")
    assert palm >= 0
    # The palm sits at the scene's start height (an uncomputed MjData has every body at 0).
    assert h.data.xpos[palm][2] == pytest.approx(h.model.body_pos[palm][2], abs=1e-9)
    assert h.data.xpos[palm][2] > 0.01
    assert h.hand_z_mm() == pytest.approx(h.hand_z0_mm, abs=1e-6)
    assert h.sim_steps == 0
