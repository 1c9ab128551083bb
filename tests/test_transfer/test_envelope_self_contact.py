"""Ideal envelopes respect the finger's own self-contact: link 3 never passes through link 1."""

import math

import numpy as np
import pytest
from envelope_oracle import brute_force_best_i_a

from transfer.column import Column, section_from_height
from transfer.envelope import (
    IDEAL_CONTACT_LINKS,
    IDEAL_ENVELOPE_TABLE,
    JOINT_LIMIT_DEG,
    close_fingers,
    ideal_contact_links,
    ideal_envelope_extremes,
    required_contact_links,
    self_contact_distance,
    self_contact_pairs,
    top_at_palm_pose,
)
from transfer.geometry import segment_segment_distance
from transfer.hand import Finger, Hand
from transfer.kinematics import joint_positions
from transfer.success import HandPosture, success_indices

THESIS = Hand.thesis()
R = THESIS.r_tip_mm


def _cross(u, v):
    return u[..., 0] * v[..., 1] - u[..., 1] * v[..., 0]


def test_segment_segment_distance_analytic():
    p = np.array
    cases = [
        # parallel, 3 apart, overlapping in x
        (p([0.0, 0.0]), p([10.0, 0.0]), p([2.0, 3.0]), p([12.0, 3.0]), 3.0),
        # crossing
        (p([0.0, 0.0]), p([10.0, 10.0]), p([0.0, 10.0]), p([10.0, 0.0]), 0.0),
        # collinear with a gap of 4
        (p([0.0, 0.0]), p([10.0, 0.0]), p([14.0, 0.0]), p([20.0, 0.0]), 4.0),
        # collinear, overlapping
        (p([0.0, 0.0]), p([10.0, 0.0]), p([5.0, 0.0]), p([20.0, 0.0]), 0.0),
        # T: the end of cd 2 above the middle of ab
        (p([0.0, 0.0]), p([10.0, 0.0]), p([5.0, 2.0]), p([5.0, 9.0]), 2.0),
        # end to end, 3-4-5
        (p([0.0, 0.0]), p([1.0, 0.0]), p([4.0, 4.0]), p([9.0, 4.0]), 5.0),
        # sharing an end point
        (p([0.0, 0.0]), p([5.0, 0.0]), p([5.0, 0.0]), p([5.0, 7.0]), 0.0),
        # the lines cross, the segments do not: nearest points are ends (10, 0) and (12, 2)
        (p([0.0, 0.0]), p([10.0, 0.0]), p([12.0, 2.0]), p([20.0, 10.0]), math.hypot(2.0, 2.0)),
    ]
    for a, b, c, d, want in cases:
        assert float(segment_segment_distance(a, b, c, d)) == pytest.approx(want, abs=1e-12)
        assert float(segment_segment_distance(c, d, a, b)) == pytest.approx(want, abs=1e-12)
    # broadcast: (N, 2) against (N, 2)
    a, b, c, d = (np.stack(x) for x in zip(*[cs[:4] for cs in cases], strict=True))
    np.testing.assert_allclose(segment_segment_distance(a, b, c, d), [cs[4] for cs in cases],
                               atol=1e-12)


def test_self_contact_pairs_are_the_links_not_sharing_a_joint():
    assert self_contact_pairs(2) == ()
    assert self_contact_pairs(3) == ((0, 2),)
    assert self_contact_pairs(4) == ((0, 2), (0, 3), (1, 3))


def _unit_finger():
    return Finger((40.0, 25.0, 25.0), 1, 0.0, spcm_modes=("compliant", "locked", "position"))


@pytest.mark.parametrize(
    ("q_deg", "want_mm"),
    [
        ((0.0, 0.0, 0.0), 25.0),  # straight: link 2 between them
        ((0.0, 90.0, 90.0), 25.0),  # link 3 folded back parallel to link 1, 25 below it
        ((0.0, 120.0, 60.0), 25.0 * math.sin(math.radians(60.0))),
        ((0.0, 150.0, 30.0), 12.5),  # parallel, 25 sin 30 below: the capsules just clear
        ((0.0, 150.0, 90.0), 0.0),  # link 3 crosses link 1
        ((30.0, 150.0, 90.0), 0.0),  # the same, whole finger turned
    ],
)
def test_self_contact_distance_analytic(q_deg, want_mm):
    f = _unit_finger()
    pts = joint_positions(f, np.radians(q_deg), z_palm_mm=0.0)
    assert float(self_contact_distance(pts)) == pytest.approx(want_mm, abs=1e-9)


def test_self_contact_distance_to_the_base_joint():
    # q = (0, 150, 60): link 3 runs from J3 up-and-back and passes the base joint (0, 0)
    # beside link 1's end: the distance is that of the base point to link 3's line.
    f = _unit_finger()
    q = np.radians([0.0, 150.0, 60.0])
    pts = joint_positions(f, q, z_palm_mm=0.0)
    j3 = np.array([40.0 + 25.0 * math.cos(math.radians(150.0)),
                   -25.0 * math.sin(math.radians(150.0))])
    u3 = np.array([math.cos(math.radians(210.0)), -math.sin(math.radians(210.0))])
    np.testing.assert_allclose(pts[2], j3, atol=1e-12)
    want = abs(float(_cross(u3, -j3)))  # base joint to the line of link 3
    assert 0.0 < want < 2 * R
    assert float(self_contact_distance(pts)) == pytest.approx(want, abs=1e-9)
    # vectorised: (N, m + 1, 2) -> (N,)
    many = joint_positions(f, np.stack([q, np.zeros(3)]), z_palm_mm=0.0)
    np.testing.assert_allclose(self_contact_distance(many), [want, 25.0], atol=1e-9)


def test_the_scene_collides_exactly_the_self_contact_pairs():
    """robot.model's scene: link 1 and link 3 of a finger touch when their centre lines are
    closer than D_tip; adjacent links and different fingers never do."""
    mujoco = pytest.importorskip("mujoco")
    from robot.model import build_model, link_name

    col = Column.from_mu(section_from_height("circle", 12.0), 0.7)
    m = build_model(THESIS, col)
    d = mujoco.MjData(m)
    obj = m.jnt_qposadr[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, "object")]
    geom = {mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, link_name(i, j)): (i, j)
            for i in range(len(THESIS.fingers)) for j in range(3)}
    rng = np.random.default_rng(3)
    qs = np.vstack([np.radians([[124.0, 116.0, 149.0], [0.0, 150.0, 60.0], [0.0, 150.0, 30.0],
                                [136.0, 61.0, 125.0]]),
                    rng.uniform(0.0, math.radians(JOINT_LIMIT_DEG), (40, 3))])
    seen_overlap = seen_clear = 0
    for q in qs:
        for i in range(len(THESIS.fingers)):
            for j in range(3):
                jid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, f"f{i}_j{j}")
                d.qpos[m.jnt_qposadr[jid]] = q[j]
        d.qpos[obj + 2] = -1.0  # object far below, out of reach
        mujoco.mj_forward(m, d)
        link_contacts = {}
        for c in d.contact[: d.ncon]:
            if c.geom1 in geom and c.geom2 in geom:
                (i1, j1), (i2, j2) = sorted((geom[c.geom1], geom[c.geom2]))
                assert i1 == i2 and (j1, j2) in self_contact_pairs(3)
                link_contacts[i1] = min(link_contacts.get(i1, 0.0), c.dist * 1e3)
        for i, f in enumerate(THESIS.fingers):
            gap = float(self_contact_distance(joint_positions(f, q, z_palm_mm=0.0)))
            if gap < THESIS.d_tip_mm - 0.1:
                assert i in link_contacts
                if gap > 0.1:  # partial overlap: the scene's penetration is the capsules'
                    assert link_contacts[i] == pytest.approx(gap - THESIS.d_tip_mm, abs=0.05)
                seen_overlap += 1
            elif gap > THESIS.d_tip_mm + 0.1:
                assert i not in link_contacts
                seen_clear += 1
    assert seen_overlap >= 3 and seen_clear >= 3



@pytest.mark.parametrize("h_mm", [12.0, 16.0])
def test_small_cylinder_ideal_is_the_best_self_contact_free_envelope(h_mm):
    col = Column.from_mu(section_from_height("circle", h_mm), 0.7)
    pose = top_at_palm_pose(col.section, 0.0)
    q = close_fingers(col, THESIS, pose, n_samples=120)
    for f, qf in zip(THESIS.fingers, q, strict=True):
        pts = joint_positions(f, np.asarray(qf), z_palm_mm=0.0)
        assert float(self_contact_distance(pts)) >= THESIS.d_tip_mm - 1e-6
    si = success_indices(HandPosture(q, 0.0), pose, col, THESIS)
    free = brute_force_best_i_a(col, pose, 5.0, self_contact=True)
    blind = brute_force_best_i_a(col, pose, 5.0, self_contact=False)
    # As good as an independent 5 deg grid search with the self-contact (up to its 0.05 mm
    # tolerance) ...
    assert si.I_a <= free + 0.01
    # ... and the self-contact binds: folding link 3 through link 1 would do better.
    assert blind < free - 0.05
    assert si.I_a > blind + 0.05


def test_self_contact_rows_recompute():
    """Rows the self-contact rule changed: the 12 mm circle's largest ideal I_a (0.656 when link 3
    could pass through link 1) and the 16 mm circle's link count (its best posture touches with
    none, so the judgement asks for one link up to 16 mm)."""
    rows = {h: i_a for h, i_a, _ in IDEAL_ENVELOPE_TABLE["circle"]}
    i_a, _, _ = ideal_envelope_extremes("circle", 12.0, hand=THESIS)
    assert rows[12.0] == pytest.approx(i_a, abs=2e-3)
    assert i_a > 0.656 + 0.2
    assert dict(IDEAL_CONTACT_LINKS["circle"])[16.0] == ideal_contact_links("circle", 16.0) == 0
    assert required_contact_links("circle", 16.0) == 1
    assert required_contact_links("circle", 18.0) == 2
