"""Jam detection and dither on the SPCM ramp: a scripted driver whose position-controlled joints
stall at a fixed angle (a jammed object) until a dither makes them move again."""

import math

import numpy as np
import pytest

from robot.driver import (
    CompliantCommand,
    JointMode,
    LockCommand,
    PositionCommand,
    SensorReading,
    TorqueCommand,
)
from robot.strategies.dither import SpcmRamp, spcm_phase
from transfer import DitherParams, Hand

HAND = Hand()


class JamHand:
    """Kinematic stand-in for the hand: every joint follows its reference at once, except that the
    position-controlled joints cannot pass ``jam_rad`` until a dither has been applied; the torque
    sensor of a stalled joint reads ``kp (set-point - angle)``."""

    control_period_s = 0.005

    def __init__(self, jam_rad: float, kp: float = 10.0) -> None:
        self.hand = HAND
        self.t = 0.0
        self.q = np.zeros((3, 3))
        self.q[:, 2] = math.radians(15.0)
        self.ref = self.q.copy()
        self.modes = np.full((3, 3), JointMode.POSITION)
        self.jam_rad, self.kp = jam_rad, kp
        self.released = False
        self.refs: list[np.ndarray] = []

    def time_s(self) -> float:
        return self.t

    def joint_angles_rad(self) -> np.ndarray:
        return self.q.copy()

    def joint_torques_Nm(self) -> np.ndarray:
        return self.kp * (self.ref - self.q)

    def palm_contact(self) -> bool:
        return False

    def hand_z_mm(self) -> float:
        return 100.0

    def table_z_mm(self) -> float:
        return 0.0

    def read(self) -> SensorReading:
        return SensorReading(self.t, self.q.copy(), self.joint_torques_Nm(), False, 100.0, 0.0)

    def joint_mode(self, finger: int, joint: int, /) -> JointMode:
        return self.modes[finger, joint]

    def command(self, finger: int, joint: int, cmd, /) -> None:
        if isinstance(cmd, PositionCommand):
            self.ref[finger, joint] = cmd.target_rad
        elif isinstance(cmd, CompliantCommand):
            self.ref[finger, joint] = cmd.theta_ref_rad
        elif isinstance(cmd, LockCommand):
            lock = cmd.theta_rad
            self.ref[finger, joint] = self.q[finger, joint] if lock is None else lock
        elif not isinstance(cmd, TorqueCommand):
            raise AssertionError(cmd)
        self.modes[finger, joint] = cmd.mode

    def move_hand(self, z_mm: float, /, *, speed_mm_per_s: float) -> None: ...

    def move_table(self, z_mm: float, /, *, speed_mm_per_s: float) -> None: ...

    def wait(self, duration_s: float, /) -> None:
        for _ in range(max(1, math.ceil(duration_s / self.control_period_s - 1e-9))):
            self.t += self.control_period_s
            # a dither oscillation below the current reference frees the jam
            if not self.released and self.refs and len(self.refs) > 4:
                r = np.array(self.refs[-4:])[:, :, 2]
                if np.any(np.diff(r, axis=0) < -1e-4):
                    self.released = True
            self.refs.append(self.ref.copy())
            new = self.ref.copy()
            if not self.released:
                new[:, 2] = np.minimum(new[:, 2], self.jam_rad)
            self.q = new


def test_a_jam_triggers_a_dither_of_the_planned_amplitude_and_the_ramp_then_finishes():
    d = DitherParams(amplitude_deg=2.0, frequency_hz=20.0, duration_s=0.2, jam_time_s=0.1)
    h = JamHand(jam_rad=math.radians(40.0))
    rep = spcm_phase(h, SpcmRamp(delta_theta_p_deg=65.0, ramp_rate_deg_per_s=100.0), dither=d)
    assert rep.jams == 1
    assert rep.dither_s == pytest.approx(0.2, abs=0.006)
    assert rep.reached
    # during the dither the position reference oscillates by +-amplitude about its hold value
    t_jam = rep.jam_times_s[0]
    k0 = round(t_jam / h.control_period_s)
    k1 = k0 + round(0.2 / h.control_period_s)
    r = np.degrees(np.array([x[0, 2] for x in h.refs[k0 + 1 : k1]]))
    # a 20 Hz sinusoid sampled every 5 ms peaks at sin(72 deg) of its amplitude
    k = np.arange(40)
    p2p = 2.0 * 2.0 * np.max(np.sin(2 * np.pi * 20.0 * k * h.control_period_s))
    assert r.max() - r.min() == pytest.approx(p2p, abs=0.05)
    # the compliant joint's reference is dithered as well (the same sinusoid)
    c = np.degrees(np.array([x[0, 0] for x in h.refs[k0 + 1 : k1]]))
    assert c.max() - c.min() == pytest.approx(p2p, abs=0.05)


def test_without_dither_the_jammed_ramp_does_not_reach_its_end():
    h = JamHand(jam_rad=math.radians(40.0))
    rep = spcm_phase(h, SpcmRamp(delta_theta_p_deg=65.0, ramp_rate_deg_per_s=100.0), dither=None)
    assert rep.jams == 0 and not rep.reached
    assert math.degrees(h.q[0, 2]) == pytest.approx(40.0)


def test_the_ramp_gives_up_after_max_retries():
    class Stuck(JamHand):
        def wait(self, duration_s: float, /) -> None:  # never released
            self.released = False
            super().wait(duration_s)
            self.released = False

    d = DitherParams(duration_s=0.05, jam_time_s=0.05, max_retries=2)
    h = Stuck(jam_rad=math.radians(30.0))
    rep = spcm_phase(h, SpcmRamp(ramp_rate_deg_per_s=100.0), dither=d)
    assert rep.jams == 3 and not rep.reached
    assert rep.dither_s == pytest.approx(2 * 0.05, abs=0.011)
