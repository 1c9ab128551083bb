"""Position retargeting, checked on human keypoints that are exactly a scaled robot posture."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest

from scalegrasp.errors import ScalegraspError
from scalegrasp.retarget_position import (
    HumanTargets,
    PositionRetargetOptions,
    _Frame,
    _signed_clearance_mm,
    human_targets,
    position_retarget,
    solve_postures,
    surface_matched,
)
from transfer.column import Column, section_from_height
from transfer.hand import Hand
from transfer.kinematics import joint_positions

INDEX = ("index_mcp", "index_pip", "index_dip", "index_tip")
THUMB = ("thumb_mp", "thumb_ip", "thumb_tip")


def _postures(n: int) -> tuple[np.ndarray, np.ndarray]:
    """A smooth closing motion (T, 3 fingers, 3 joints) [rad] and a descending palm (T,) [mm];
    the two opposing fingers (same x-z geometry) take the same posture."""
    s = np.linspace(0.0, 1.0, n)[:, None]
    left = np.radians([40.0, 10.0, 5.0]) + s * np.radians([45.0, 40.0, 30.0])
    right = np.radians([30.0, 20.0, 10.0]) + s * np.radians([50.0, 30.0, 40.0])
    q = np.stack([left, right, right], axis=1)
    return q, 160.0 - 40.0 * s[:, 0]


def _robot_points(hand: Hand, q: np.ndarray, z: np.ndarray) -> dict[str, np.ndarray]:
    """The robot's joint points, named as the human markers they stand for (robot frame)."""
    p0 = joint_positions(hand.fingers[0], q[:, 0], z_palm_mm=0.0) + np.stack(
        [np.zeros_like(z), z], axis=-1)[:, None, :]
    p1 = joint_positions(hand.fingers[1], q[:, 1], z_palm_mm=0.0) + np.stack(
        [np.zeros_like(z), z], axis=-1)[:, None, :]
    out = {m: p0[:, j] for j, m in enumerate(INDEX)}
    out |= {"thumb_mp": p1[:, 0], "thumb_ip": p1[:, 1], "thumb_tip": p1[:, 3]}
    return out


def _targets(hand: Hand, q: np.ndarray, z: np.ndarray, scale: float = 1.0) -> HumanTargets:
    n = q.shape[0]
    return HumanTargets(np.arange(n) / 30.0, _robot_points(hand, q, z),
                        np.tile([0.0, 10.0], (n, 1)), np.zeros(n), scale)


def test_a_scaled_robot_posture_is_recovered_exactly() -> None:
    hand = Hand.thesis()
    q, z = _postures(12)
    opt = PositionRetargetOptions(smooth_mm_per_rad=0.0, smooth_z=0.0)
    q_got, z_got, tip_err, pen = solve_postures(hand, _targets(hand, q, z), options=opt,
                                                q_init_rad=q[0] + 0.1, z_init_mm=z[0] + 5.0)
    np.testing.assert_allclose(q_got, q, atol=1e-6)
    np.testing.assert_allclose(z_got, z, atol=1e-6)
    assert float(tip_err.max()) < 1e-6
    assert float(pen.max()) == 0.0  # far above the table, no object


def test_with_smoothness_a_held_posture_is_still_exact() -> None:
    """The smoothness term pulls towards the previous frame: at a held exact posture it is zero
    at the solution, so the default weights recover it too."""
    hand = Hand.thesis()
    q, z = _postures(2)
    q, z = np.repeat(q[1:], 6, axis=0), np.repeat(z[1:], 6)
    q_got, z_got, _, _ = solve_postures(hand, _targets(hand, q, z), q_init_rad=q[0] - 0.1,
                                        z_init_mm=z[0] - 5.0)
    np.testing.assert_allclose(q_got, q, atol=1e-6)
    np.testing.assert_allclose(z_got, z, atol=1e-6)


def test_end_to_end_from_a_kinematics_table_with_the_object_scale() -> None:
    """Human markers = the robot posture shrunk by k_s (the object circumference ratio) and
    shifted into the recording's frame; the trajectory recovers the posture and palm height."""
    hand = Hand.thesis()
    column = Column.from_mu(section_from_height("circle", 20.0), 0.5)
    human_circ = column.circumference_mm / 1.4  # k_s = 1.4
    q, z = _postures(10)
    pts = _robot_points(hand, q, z)
    x0, table_y = 300.0, 50.0
    kin = pd.DataFrame({"time_s": np.arange(10) / 30.0,
                        "pB_x_mm": x0, "pB_y_mm": table_y + 10.0 / 1.4, "theta_B_deg": 0.0})
    for m, p in pts.items():
        kin[f"{m}_x_mm"] = x0 + p[:, 0] / 1.4
        kin[f"{m}_y_mm"] = table_y + p[:, 1] / 1.4
    opt = PositionRetargetOptions(smooth_mm_per_rad=0.0, smooth_z=0.0, human_finger_radius_mm=0.0)
    rt = position_retarget(kin, hand, column, human_table_y_mm=table_y,
                           human_circumference_mm=human_circ, options=opt)
    assert rt.scale == pytest.approx(1.4)
    np.testing.assert_allclose(rt.trajectory.joint_rad, q, atol=1e-5)
    np.testing.assert_allclose(rt.z_palm_mm, z, atol=1e-5)
    np.testing.assert_allclose(rt.trajectory.hand_dz_mm, z - z[0], atol=1e-5)
    assert rt.start_z_mm == pytest.approx(z[0], abs=1e-5)  # the first posture is clear
    with pytest.raises(ScalegraspError, match="human_circumference_mm"):
        position_retarget(kin, hand, column, human_table_y_mm=table_y, human_circumference_mm=0)
    with pytest.raises(ScalegraspError, match="index_tip_x_mm"):
        position_retarget(kin.drop(columns=["index_tip_x_mm"]), hand, column,
                          human_table_y_mm=table_y, human_circumference_mm=human_circ)


def test_joint_limits_are_respected() -> None:
    """Targets from a posture beyond the range: the solution stays inside, at the bound."""
    hand = Hand.thesis()
    q = np.tile(np.radians([60.0, 100.0, 100.0]), (1, 3, 1))
    z = np.array([200.0])
    opt = PositionRetargetOptions(joint_range_deg=(-10.0, 80.0))
    q_got, _, _, _ = solve_postures(hand, _targets(hand, q, z), options=opt)
    assert np.all(q_got >= math.radians(-10.0) - 1e-12)
    assert np.all(q_got <= math.radians(80.0) + 1e-12)
    assert float(q_got[0, 0, 1]) == pytest.approx(math.radians(80.0), abs=1e-6)


def test_smoothness_trades_tracking_for_smaller_steps() -> None:
    hand = Hand.thesis()
    q, z = _postures(30)
    tg = _targets(hand, q, z)
    rng = np.random.default_rng(4)
    noisy = {m: p + rng.normal(0.0, 2.0, p.shape) for m, p in tg.points_mm.items()}
    tg = HumanTargets(tg.time_s, noisy, tg.object_xz_mm, tg.object_dtheta_rad, 1.0)
    steps, errors = [], []
    for w in (0.0, 20.0, 200.0):
        opt = PositionRetargetOptions(smooth_mm_per_rad=w, smooth_z=w / 20.0)
        q_got, _, tip, _ = solve_postures(hand, tg, options=opt, q_init_rad=q[0],
                                          z_init_mm=z[0])
        steps.append(float(np.sum(np.diff(q_got, axis=0) ** 2)))
        errors.append(float(np.mean(tip)))
    assert steps[0] > steps[1] > steps[2]
    assert errors[0] < errors[1] < errors[2]


def test_links_are_kept_out_of_the_object() -> None:
    """Fingertip targets inside the object: with the penalty the links stop at its surface."""
    hand = Hand.thesis()
    column = Column.from_mu(section_from_height("circle", 40.0), 0.5)
    q, z = _postures(2)
    q, z = q[1:], z[1:] - 40.0
    tg = _targets(hand, q, z)
    tips = np.concatenate([tg.points_mm["index_tip"], tg.points_mm["thumb_tip"]])
    center = np.array([0.0, 20.0])
    tg = HumanTargets(tg.time_s, tg.points_mm, np.array([[0.0, 20.0]]), np.zeros(1), 1.0)
    d, _ = _signed_clearance_mm(column, center, 0.0, tips)
    assert float(d.min()) < hand.r_tip_mm  # the targets would put a link into it
    q_off, z_off, _, _ = solve_postures(hand, tg, column=column, q_init_rad=q[0],
                                        z_init_mm=z[0], options=PositionRetargetOptions(
                                            w_contact=0.0))
    q_on, z_on, _, pen_on = solve_postures(hand, tg, column=column, q_init_rad=q[0],
                                           z_init_mm=z[0])
    fr = _Frame(hand, column, PositionRetargetOptions())
    fr.set_frame([[] for _ in hand.fingers], None, center, 0.0)
    depth_off = fr.penetration_mm(np.append(q_off[0].ravel(), z_off[0]))
    depth_on = fr.penetration_mm(np.append(q_on[0].ravel(), z_on[0]))
    assert depth_on == pytest.approx(float(pen_on[0]))
    # penetration counts from the margin (1 mm): without the penalty the links go deep into the
    # object, with it their surface stays outside
    assert depth_off > 5.0
    assert depth_on < PositionRetargetOptions().margin_mm


def test_surface_matching_puts_the_robot_surface_where_the_human_surface_is() -> None:
    hand = Hand.thesis()
    column = Column.from_mu(section_from_height("circle", 40.0), 0.5)
    center = np.array([0.0, 20.0])
    pts = {"index_tip": np.array([[-20.0 - 12.0, 20.0], [-20.0 - 30.0, 20.0]])}
    tg = HumanTargets(np.array([0.0, 0.1]), pts, np.tile(center, (2, 1)), np.zeros(2), 1.5)
    out = surface_matched(tg, column, hand, human_finger_radius_mm=8.0, margin_mm=1.0)
    d, _ = _signed_clearance_mm(column, center, 0.0, out.points_mm["index_tip"])
    # touching human (clearance 12 mm = k_s r_h): the robot link surface touches (+ margin);
    # 30 mm away: 30 - 12 mm more
    np.testing.assert_allclose(d, [5.0 + 1.0, 5.0 + 1.0 + 18.0], atol=1e-9)
    np.testing.assert_allclose(out.points_mm["index_tip"][:, 1], 20.0)  # along the normal


def test_jacobian_matches_finite_differences() -> None:
    hand = Hand.thesis()
    rng = np.random.default_rng(1)
    for shape in ("circle", "hexagon", "triangle"):
        column = Column.from_mu(section_from_height(shape, 40.0), 0.5)
        fr = _Frame(hand, column, PositionRetargetOptions(margin_mm=3.0))
        x = np.append(rng.uniform(0.3, 1.2, 9), 42.0)
        tg = [[(0, np.array([-20.0, 60.0]), 0.2), (1, np.array([-40.0, 30.0]), 0.5),
               (-1, np.array([-25.0, 10.0]), 1.0)],
              [(0, np.array([20.0, 60.0]), 0.2), (-1, np.array([25.0, 10.0]), 1.0)],
              [(-1, np.array([25.0, 12.0]), 1.0)]]
        fr.set_frame(tg, x + 0.05, np.array([1.0, column.section.bottom_offset_mm]), 0.2)
        r, jac = fr.evaluate(x)
        assert np.count_nonzero(r[-60:]) > 0  # some penetration terms are active
        num = np.zeros_like(jac)
        for i in range(x.size):
            e = np.zeros_like(x)
            e[i] = 1e-6
            num[:, i] = (fr.evaluate(x + e)[0] - fr.evaluate(x - e)[0]) / 2e-6
        np.testing.assert_allclose(jac, num, atol=1e-5)


def test_human_targets_scale_about_the_objects_start() -> None:
    kin = pd.DataFrame({"time_s": [0.0, 0.1], "pB_x_mm": [100.0, 104.0],
                        "pB_y_mm": [30.0, 40.0], "theta_B_deg": [10.0, 25.0]})
    for i, m in enumerate(INDEX + THUMB):
        kin[f"{m}_x_mm"] = [100.0 + i, 102.0 + i]
        kin[f"{m}_y_mm"] = [80.0, 70.0]
    tg = human_targets(kin, scale=2.0, human_table_y_mm=20.0)
    np.testing.assert_allclose(tg.points_mm["index_mcp"], [[0.0, 120.0], [4.0, 100.0]])
    np.testing.assert_allclose(tg.object_xz_mm, [[0.0, 20.0], [8.0, 40.0]])
    np.testing.assert_allclose(tg.object_dtheta_rad, [0.0, math.radians(15.0)])
    with pytest.raises(ScalegraspError, match="scale"):
        human_targets(kin, scale=-1.0, human_table_y_mm=20.0)


def test_bad_options_are_rejected() -> None:
    with pytest.raises(ScalegraspError, match="w_tip"):
        PositionRetargetOptions(w_tip=0.0)
    with pytest.raises(ScalegraspError, match="joint_range_deg"):
        PositionRetargetOptions(joint_range_deg=(10.0, -10.0))
    with pytest.raises(ScalegraspError, match="samples_per_link"):
        PositionRetargetOptions(samples_per_link=1)
