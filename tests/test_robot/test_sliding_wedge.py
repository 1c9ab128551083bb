"""The simulated wedge effect obeys rigid-body statics (why Fig. 2.15 needs the Ch. 2 hand).

Fingertips resting on the table push the 32 mm cylinder horizontally with the distal joints
locked (a rigid wedge driven by joint 1). Sliding up over the two tips needs the contact force
tilted by the friction angle alpha below the contact normal (theta_btm above the horizontal):
the lift is 2 F tan(theta_btm - alpha) for a horizontal push F per side, so the wedge starts only
when ``F > m g / (2 tan(theta_btm - alpha))`` and never when alpha >= theta_btm (self-locking).
For the 10 mm tip of the Ch. 4 model theta_btm = 31.6 deg, so mu = 0.7 (alpha 35 deg) is
self-locking for rigid bodies; for the Ch. 2 hand's 6 mm tip (:meth:`Hand.thesis_ch2`) theta_btm =
43.2 deg: mu = 0.7 slides above the threshold, mu = 1.3 (alpha 52.4 deg) is self-locking.
Measured (docs/robot-reproduction.md): at mu = 0.3 the onset lies between 1.1 and 1.5 times that
threshold; at mu = 0.7 the tips stay blocked up to a push of 3 N per side (the map's largest
tau_1 / (m_B g l_1) = 6 gives 1.35 N) and only the soft contacts let a 4 N push start the wedge.
"""

import math
from dataclasses import dataclass

import mujoco
import pytest

from robot.driver import HandDriver, LockCommand, TorqueCommand
from robot.mujoco_hand import MujocoHand
from robot.simulate import run_strategy
from robot.strategies.approach import ApproachParams, approach
from robot.strategies.base import G_M_PER_S2, PhaseLog, Strategy, normalised_torques_Nm
from robot.strategies.planar import tip_position_ad
from robot.success import object_pose
from transfer.column import Column, section_from_height
from transfer.geometry import theta_btm_deg
from transfer.hand import Hand

HAND = Hand.thesis()
HAND_CH2 = Hand.thesis_ch2()
H_MM, MASS_KG = 32.0, 0.04


@dataclass(frozen=True)
class RigidWedge(Strategy):
    """Approach, then joints 2 and 3 locked and joint 1 torque giving a horizontal tip push.

    ``push_N`` is the horizontal force per side (split like the torques, 1 : 1/2 : 1/2);
    ``tau1_norm`` instead applies the map's normalised joint-1 torque.
    """

    push_N: float | None = None
    tau1_norm: float | None = None
    push_s: float = 1.5
    name = "rigid_wedge"

    def run(self, driver: HandDriver, log: PhaseLog, /) -> None:
        approach(driver, ApproachParams(h_object_mm=H_MM), log)
        q = driver.joint_angles_rad()
        with log.phase(driver, "wedge"):
            tau_map = normalised_torques_Nm(driver, (self.tau1_norm or 0.0,), MASS_KG)
            for i, f in enumerate(driver.hand.fingers):
                driver.command(i, 1, LockCommand())
                driver.command(i, 2, LockCommand())
                depth_m = tip_position_ad(f, q[i])[1] * 1e-3
                tau = (f.k_theta_scale * self.push_N * depth_m if self.push_N is not None
                       else float(tau_map[i, 0]))
                driver.command(i, 0, TorqueCommand(tau))
            driver.wait(self.push_s)


def _rise_mm(mu: float, strategy: RigidWedge, hand: Hand = HAND) -> float:
    col = Column.from_mu(section_from_height("circle", H_MM), mu, mass_kg=MASS_KG)
    drv = MujocoHand(hand, col, time_limit_s=6.0)
    mujoco.mj_forward(drv.model, drv.data)
    z0 = object_pose(drv).z_mm
    r = run_strategy(drv, strategy)
    assert r.status == "ok"
    return object_pose(drv).z_mm - z0


def _f_min_N(mu: float, hand: Hand = HAND) -> float:
    theta = math.radians(theta_btm_deg(section_from_height("circle", H_MM), hand.d_tip_mm))
    return MASS_KG * G_M_PER_S2 / (2.0 * math.tan(theta - math.atan(mu)))


def test_theta_btm_of_the_32mm_cylinder():
    assert theta_btm_deg(section_from_height("circle", H_MM), HAND.d_tip_mm) == pytest.approx(
        math.degrees(math.asin(11.0 / 21.0)), abs=1e-6)


def test_wedge_lifts_above_the_static_threshold_at_low_friction():
    assert _rise_mm(0.3, RigidWedge(push_N=1.5 * _f_min_N(0.3))) > 10.0


def test_wedge_is_blocked_below_the_static_threshold():
    assert _rise_mm(0.3, RigidWedge(push_N=0.7 * _f_min_N(0.3))) < 1.0


def test_wedge_is_blocked_at_mu_07_over_the_maps_torque_range():
    assert math.atan(0.7) > math.radians(
        theta_btm_deg(section_from_height("circle", H_MM), HAND.d_tip_mm))
    assert _rise_mm(0.7, RigidWedge(tau1_norm=6.0)) < 1.0


def test_ch2_hand_wedge_slides_at_mu_07_above_the_static_threshold_only():
    assert _rise_mm(0.7, RigidWedge(push_N=1.5 * _f_min_N(0.7, HAND_CH2)), HAND_CH2) > 10.0
    assert _rise_mm(0.7, RigidWedge(push_N=0.7 * _f_min_N(0.7, HAND_CH2)), HAND_CH2) < 1.0


def test_ch2_hand_wedge_is_self_locking_at_mu_13():
    assert math.atan(1.3) > math.radians(
        theta_btm_deg(section_from_height("circle", H_MM), HAND_CH2.d_tip_mm))
    assert _rise_mm(1.3, RigidWedge(push_N=3.0), HAND_CH2) < 1.0
