"""The master-slave strategy follows a given trajectory (encoders and hand slider track it)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from robot.exceptions import InvalidCommand
from robot.mujoco_hand import MujocoHand
from robot.simulate import run_strategy
from robot.strategies.master_slave import ContactHold, JointTrajectory, MasterSlave
from transfer.column import Column, section_from_height
from transfer.hand import Hand


def _trajectory(start_z_mm: float) -> JointTrajectory:
    """1.2 s of sinusoidal joint motion in the air while the hand comes down by 20 mm."""
    t = np.arange(0.0, 1.2 + 1e-9, 1.0 / 30.0)  # video-rate samples
    base = np.array([0.8, 0.3, 0.2])
    amp = np.array([0.3, 0.25, 0.2])
    q = base + amp * np.sin(2 * math.pi * 0.8 * t)[:, None]
    joint = np.repeat(q[:, None, :], 3, axis=1)
    joint[:, 1:, 0] += 0.1  # the opposing fingers differ a little
    return JointTrajectory(time_s=t, joint_rad=joint, hand_dz_mm=-20.0 * t / t[-1],
                           start_z_mm=start_z_mm)


class _Recorder:
    def __init__(self) -> None:
        self.t: list[float] = []
        self.q: list[np.ndarray] = []
        self.z: list[float] = []

    def __call__(self, driver: MujocoHand) -> None:
        self.t.append(driver.time_s())
        self.q.append(driver.joint_angles_rad())
        self.z.append(driver.hand_z_mm())


def test_encoders_and_hand_track_the_trajectory() -> None:
    hand = Hand.thesis()
    column = Column.from_mu(section_from_height("circle", 20.0), 0.5)
    driver = MujocoHand(hand, column, time_limit_s=10.0)
    start_z = driver.hand_z_mm() + 10.0  # fingers stay in the air, far above the object
    traj = _trajectory(start_z)
    rec = _Recorder()
    driver.add_observer(rec)
    res = run_strategy(driver, MasterSlave(traj))
    assert res.status == "ok"
    assert [p.phase for p in res.phases] == ["place", "follow", "hold", "table_down"]
    follow = res.phases[1]
    assert follow.t_end_s - follow.t_start_s == pytest.approx(traj.duration_s, abs=0.011)
    t = np.array(rec.t)
    inside = (t > follow.t_start_s + 0.02) & (t <= follow.t_end_s + 1e-9)
    elapsed = t[inside] - follow.t_start_s
    q_want, dz_want = traj.at(elapsed)
    q_got = np.array(rec.q)[inside]
    # the encoders follow within a few degrees (servo lag of about one control period) ...
    assert float(np.max(np.abs(q_got - q_want))) < math.radians(3.0)
    # ... and really move with the targets (a strategy that holds still would fail here)
    assert float(np.ptp(q_got[:, 0, 0])) > 0.5
    z_got = np.array(rec.z)[inside]
    assert float(np.max(np.abs(z_got - (start_z + dz_want)))) < 1.0
    assert driver.table_z_mm() < -20.0  # the final check lowered the table
    assert res.notes["track_err_max_deg"] < 3.0


def test_trajectory_interpolates_linearly() -> None:
    traj = JointTrajectory(time_s=np.array([1.0, 2.0]), joint_rad=np.zeros((2, 1, 2)) + [[[0.0,
                           1.0]], [[1.0, 3.0]]], hand_dz_mm=np.array([0.0, -10.0]))
    q, dz = traj.at(np.array([0.0, 0.25, 5.0]))
    np.testing.assert_allclose(q[:, 0, 0], [0.0, 0.25, 1.0])
    np.testing.assert_allclose(q[:, 0, 1], [1.0, 1.5, 3.0])
    np.testing.assert_allclose(dz, [0.0, -2.5, -10.0])
    assert traj.duration_s == pytest.approx(1.0)
    assert not traj.joint_rad.flags.writeable


@pytest.mark.parametrize("bad", [
    {"time_s": np.array([0.0, 0.0])},
    {"joint_rad": np.zeros((3, 3, 3))},
    {"hand_dz_mm": np.array([0.0, np.nan])},
    {"start_z_mm": math.inf},
])
def test_bad_trajectories_are_rejected(bad: dict) -> None:
    kw = {"time_s": np.array([0.0, 1.0]), "joint_rad": np.zeros((2, 3, 3)),
          "hand_dz_mm": np.zeros(2)} | bad
    with pytest.raises(InvalidCommand):
        JointTrajectory(**kw)


def test_wrong_hand_shape_is_rejected() -> None:
    hand = Hand.thesis()
    driver = MujocoHand(hand, Column.from_mu(section_from_height("circle", 20.0), 0.5))
    traj = JointTrajectory(time_s=np.array([0.0, 1.0]), joint_rad=np.zeros((2, 2, 3)),
                           hand_dz_mm=np.zeros(2))
    with pytest.raises(InvalidCommand, match="2 fingers"):
        run_strategy(driver, MasterSlave(traj))


def _closing(reopen: bool) -> JointTrajectory:
    """All fingers pointing down beside a 40 mm cylinder curl their distal joints onto it in
    0.8 s (and, with ``reopen``, open again from 1.5 s to 2.1 s)."""
    t = np.arange(0.0, (2.4 if reopen else 1.5) + 1e-9, 1.0 / 30.0)
    s = np.clip(t / 0.8, 0.0, 1.0)
    if reopen:
        s = np.where(t > 1.5, np.clip(1.0 - (t - 1.5) / 0.6, 0.0, 1.0), s)
    q = np.stack([np.full_like(t, math.pi / 2), math.radians(80.0) * s,
                  math.radians(60.0) * s], axis=-1)
    return JointTrajectory(time_s=t, joint_rad=np.repeat(q[:, None, :], 3, axis=1),
                           hand_dz_mm=np.zeros_like(t), start_z_mm=125.0)


class _ForceRecorder:
    def __init__(self) -> None:
        self.t: list[float] = []
        self.tau: list[np.ndarray] = []
        self.q: list[np.ndarray] = []
        self.x: list[float] = []

    def __call__(self, driver: MujocoHand) -> None:
        from robot.success import object_pose

        self.t.append(driver.time_s())
        self.tau.append(driver.joint_torques_Nm())
        self.q.append(driver.joint_angles_rad())
        self.x.append(object_pose(driver).x_mm)


def _run_closing(contact: ContactHold | None, reopen: bool = False) -> tuple:
    hand = Hand.thesis()
    driver = MujocoHand(hand, Column.from_mu(section_from_height("circle", 40.0), 0.5),
                        time_limit_s=10.0)
    rec = _ForceRecorder()
    driver.add_observer(rec)
    res = run_strategy(driver, MasterSlave(_closing(reopen), contact=contact))
    follow = next(p for p in res.phases if p.phase == "follow")
    t = np.array(rec.t)
    inside = t <= follow.t_end_s + 1e-9
    return res, np.array(rec.tau)[inside], np.array(rec.q)[inside], np.array(rec.x)[inside]


def test_contact_hold_presses_with_a_bounded_torque_instead_of_pushing_through() -> None:
    """Plain position control drives the links through the contact at the torque limit and
    flings the object away; contact-aware following detects the blocked joint from its torque
    sensor and presses with the normalised torque (tau_norm * m g l, k_theta_scale share)."""
    plain, tau_p, _, x_p = _run_closing(None)
    hold = ContactHold()
    aware, tau_a, _, x_a = _run_closing(hold)
    assert float(np.abs(tau_p).max()) == pytest.approx(0.5, abs=0.01)  # the actuator limit
    assert float(np.abs(x_p).max()) > 200.0  # pushed far away
    assert aware.notes["contact_joints"] >= 1
    press_max = max(hold.tau_norm) * hold.mass_kg * 9.81 * 0.040  # link 1 is the longest
    assert float(np.abs(tau_a[-20:]).max()) <= press_max + 1e-9  # pressing, bounded
    assert float(np.abs(x_a).max()) < 0.25 * float(np.abs(x_p).max())


def test_contact_hold_releases_when_the_master_opens() -> None:
    res, _, q, _ = _run_closing(ContactHold(), reopen=True)
    assert res.notes["contact_joints"] >= 1
    assert res.notes["contact_joints_at_end"] == 0  # back to position control
    np.testing.assert_allclose(q[-1][:, 1:], 0.0, atol=math.radians(3.0))  # followed it open


def test_contact_hold_rejects_bad_settings() -> None:
    with pytest.raises(InvalidCommand):
        ContactHold(periods=0)
    with pytest.raises(InvalidCommand):
        ContactHold(tau_norm=())
    with pytest.raises(InvalidCommand):
        MasterSlave(_closing(False), contact="yes")  # type: ignore[arg-type]
