"""The master-slave strategy follows a given trajectory (encoders and hand slider track it)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from robot.exceptions import InvalidCommand
from robot.mujoco_hand import MujocoHand
from robot.simulate import run_strategy
from robot.strategies.master_slave import JointTrajectory, MasterSlave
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
