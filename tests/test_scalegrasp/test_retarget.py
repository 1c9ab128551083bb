"""Retargeting human kinematics onto the robot hand, checked on analytic postures."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest

from humanobs.kinematics import joint_angles
from humanobs.markerset import DEFAULT_MARKER_SET
from scalegrasp.errors import ScalegraspError
from scalegrasp.retarget import (
    RetargetOptions,
    clear_start_height_mm,
    fold_angles,
    retarget,
    retarget_angles,
    start_is_clear,
)
from transfer.column import Column, section_from_height
from transfer.hand import Hand
from transfer.kinematics import joint_positions, link_directions

INDEX_MM = (30.0, 20.0, 18.0)
THUMB_MM = (32.0, 28.0)
WRIST = np.array([0.0, 200.0])
INDEX_MCP = np.array([0.0, 150.0])  # metacarpals vertical: straight fingers point down
THUMB_MP = np.array([0.0, 160.0])


def _down_ccw(phi: np.ndarray) -> np.ndarray:
    """Unit vector of (0, -1) turned CCW by ``phi`` [rad] (index flexion)."""
    return np.stack([np.sin(phi), -np.cos(phi)], axis=-1)


def _down_cw(phi: np.ndarray) -> np.ndarray:
    """Unit vector of (0, -1) turned CW by ``phi`` [rad] (thumb flexion)."""
    return np.stack([-np.sin(phi), -np.cos(phi)], axis=-1)


def human_kinematics(index_deg: np.ndarray, thumb_deg: np.ndarray,
                     wrist_dy_mm: np.ndarray | None = None, fps: float = 50.0) -> pd.DataFrame:
    """A kinematics table built from marker positions of an analytic posture sequence.

    Args:
        index_deg: (T, 3) relative index angles (MCP, PIP, DIP) [deg], CCW = flexion.
        thumb_deg: (T, 2) relative thumb angles (MP, IP) [deg], CW = flexion.
        wrist_dy_mm: (T,) vertical hand displacement [mm].
    """
    n = index_deg.shape[0]
    dy = np.zeros(n) if wrist_dy_mm is None else wrist_dy_mm
    shift = np.stack([np.zeros(n), dy], axis=-1)
    pos: dict[str, np.ndarray] = {"wrist": WRIST + shift}
    p = INDEX_MCP + shift
    pos["index_mcp"] = p
    phi = np.cumsum(np.radians(index_deg), axis=1)
    for j, name in enumerate(("index_pip", "index_dip", "index_tip")):
        p = p + INDEX_MM[j] * _down_ccw(phi[:, j])
        pos[name] = p
    p = THUMB_MP + shift
    pos["thumb_mp"] = p
    phi = np.cumsum(np.radians(thumb_deg), axis=1)
    for j, name in enumerate(("thumb_ip", "thumb_tip")):
        p = p + THUMB_MM[j] * _down_cw(phi[:, j])
        pos[name] = p
    pos["object_center"] = np.tile([0.0, 20.0], (n, 1))
    pos["object_rim"] = np.tile([10.0, 20.0], (n, 1))
    names = DEFAULT_MARKER_SET.names
    xy = np.stack([pos[m] for m in names], axis=1)
    cols = joint_angles(xy, DEFAULT_MARKER_SET)
    kin = pd.DataFrame({"frame": np.arange(n), "time_s": np.arange(n) / fps})
    for c in ("theta_i1", "theta_i2", "theta_i3", "theta_t1", "theta_t2"):
        kin[c] = cols[c]
    kin["pB_x_mm"], kin["pB_y_mm"] = pos["object_center"].T
    for m in names:
        kin[f"{m}_x_mm"], kin[f"{m}_y_mm"] = pos[m].T
    return kin


def _column(h_mm: float = 30.0) -> Column:
    return Column.from_mu(section_from_height("circle", h_mm), 0.5)


def test_straight_human_fingers_point_robot_fingers_down() -> None:
    hand = Hand.thesis()
    kin = human_kinematics(np.zeros((2, 3)), np.zeros((2, 2)))
    q = retarget_angles(kin, hand)
    np.testing.assert_allclose(q[:, :, 0], math.pi / 2, atol=1e-9)
    np.testing.assert_allclose(q[:, :, 1:], 0.0, atol=1e-9)
    for i, f in enumerate(hand.fingers):
        tip = joint_positions(f, q[0, i], z_palm_mm=100.0)[-1]
        np.testing.assert_allclose(tip, [f.base_x_mm, 100.0 - f.length_mm], atol=1e-9)


def test_robot_links_point_like_the_human_phalanges() -> None:
    """With vertical metacarpals each robot link points as the human phalanx it copies: the index
    (left) -> finger 1 link by link; the thumb (right) -> fingers 2, 3: the first link like the
    proximal phalanx, the last like the distal one (IP split over joints 2 and 3)."""
    rng = np.random.default_rng(3)
    index = np.column_stack([rng.uniform(-20, 60, 20), rng.uniform(0, 70, 20),
                             rng.uniform(0, 50, 20)])
    thumb = np.column_stack([rng.uniform(-20, 50, 20), rng.uniform(0, 60, 20)])
    kin = human_kinematics(index, thumb)
    hand = Hand.thesis()
    q = retarget_angles(kin, hand)
    phi_i = np.cumsum(np.radians(index), axis=1)
    phi_t = np.cumsum(np.radians(thumb), axis=1)
    for i, f in enumerate(hand.fingers):
        u = link_directions(f, q[:, i, : f.n_joints])
        if f.side == -1:
            np.testing.assert_allclose(u, _down_ccw(phi_i), atol=1e-9)
        else:
            np.testing.assert_allclose(u[:, 0], _down_cw(phi_t[:, 0]), atol=1e-9)
            np.testing.assert_allclose(u[:, 2], _down_cw(phi_t[:, 1]), atol=1e-9)
            np.testing.assert_allclose(q[:, i, 1], q[:, i, 2], atol=1e-12)


def test_index_flexion_closes_the_left_finger_inwards() -> None:
    hand = Hand.thesis()
    kin = human_kinematics(np.tile([30.0, 0.0, 0.0], (2, 1)), np.tile([30.0, 0.0], (2, 1)))
    q = retarget_angles(kin, hand)
    for i, f in enumerate(hand.fingers):
        tip = joint_positions(f, q[0, i], z_palm_mm=0.0)[-1]
        assert (tip[0] - f.base_x_mm) * f.side < 0  # the tip moved towards the palm centre


@pytest.mark.parametrize(("rule", "expected"), [
    ("split", [10.0, 20.0, 20.0]), ("zero", [10.0, 40.0, 0.0]), ("copy", [10.0, 40.0, 40.0])])
def test_fold_two_human_joints_onto_three(rule: str, expected: list[float]) -> None:
    out = fold_angles(np.array([[10.0, 40.0]]), 3, rule=rule)
    np.testing.assert_allclose(out[0], expected)


def test_fold_more_human_joints_sums_into_the_last() -> None:
    np.testing.assert_allclose(fold_angles(np.array([[10.0, 20.0, 30.0]]), 2)[0], [10.0, 50.0])
    np.testing.assert_allclose(fold_angles(np.array([[10.0, 20.0, 30.0]]), 3)[0], [10, 20, 30])


def test_targets_are_clipped_to_the_joint_range() -> None:
    kin = human_kinematics(np.tile([80.0, 100.0, 0.0], (2, 1)), np.zeros((2, 2)))
    q = np.degrees(retarget_angles(kin, Hand.thesis(), options=RetargetOptions(
        joint_range_deg=(-60.0, 150.0))))
    assert q[0, 0, 0] == pytest.approx(150.0)  # 90 + 80 = 170 -> 150
    assert q[0, 0, 1] == pytest.approx(100.0)


def test_hand_motion_is_scaled_by_finger_length() -> None:
    dy = np.linspace(0.0, -40.0, 30)
    kin = human_kinematics(np.zeros((30, 3)), np.zeros((30, 2)), wrist_dy_mm=dy)
    hand = Hand.thesis()
    rt = retarget(kin, hand, _column(), human_table_y_mm=0.0, z_high_mm=400.0)
    s = 90.0 / sum(INDEX_MM)
    assert rt.length_scale == pytest.approx(s)
    assert rt.human_index_mm == pytest.approx(sum(INDEX_MM))
    assert rt.human_thumb_mm == pytest.approx(sum(THUMB_MM))
    np.testing.assert_allclose(rt.trajectory.hand_dz_mm, s * dy, atol=1e-9)
    np.testing.assert_allclose(rt.trajectory.time_s, np.arange(30) / 50.0)
    # start: s x the mean MCP height above the table (clear: the fingers point down, far above)
    assert rt.desired_start_z_mm == pytest.approx(s * 155.0)
    assert rt.start_z_mm == pytest.approx(rt.desired_start_z_mm)


def test_start_is_raised_until_the_first_posture_clears_the_object() -> None:
    hand, col = Hand.thesis(), _column(60.0)
    q = np.full((3, 3), 0.0)
    q[:, 0] = math.pi / 2  # fingers straight down: tips at x = +-22 mm, over the object (R = 30)
    z = clear_start_height_mm(hand, col, q, 50.0, z_high_mm=300.0, clearance_mm=3.0, step_mm=0.5)
    # lowest clear: tip centre 30 + 5 + 3 mm from the circle's centre (30 mm up), 90 mm below z
    z_exact = 30.0 + math.sqrt(38.0**2 - 22.0**2) + 90.0
    assert z_exact <= z <= z_exact + 0.5
    assert start_is_clear(hand, col, q, z, clearance_mm=3.0)
    assert not start_is_clear(hand, col, q, z - 0.5, clearance_mm=3.0)


def test_nan_samples_are_filled_and_missing_columns_rejected() -> None:
    kin = human_kinematics(np.tile([10.0, 20.0, 30.0], (5, 1)), np.zeros((5, 2)))
    kin.loc[2, "theta_i2"] = np.nan
    q = retarget_angles(kin, Hand.thesis())
    assert np.degrees(q[2, 0, 1]) == pytest.approx(20.0)
    with pytest.raises(ScalegraspError, match="theta_t2"):
        retarget_angles(kin.drop(columns=["theta_t2"]), Hand.thesis())
    with pytest.raises(ScalegraspError, match="thumb_last"):
        RetargetOptions(thumb_last="mirror")
