"""The enveloping-grasp judgement (Sec. 2.3.1): ideal envelopes pass, scoop holds do not."""

import math

import pytest

from robot.exceptions import InvalidCommand
from robot.model import ModelOptions
from robot.success import envelope_verdict, link_gaps_mm
from transfer.column import Column, section_from_height
from transfer.envelope import (
    I_A_TOLERANCE,
    IDEAL_CONTACT_LINKS,
    IDEAL_CONTACT_LINKS_ROTATED,
    IDEAL_ENVELOPE_TABLE,
    JOINT_LIMIT_DEG,
    PALM_THICKNESS_MM,
    close_fingers,
    ideal_contact_links,
    ideal_envelope_extremes,
    required_contact_links,
    top_at_palm_pose,
)
from transfer.geometry import ObjectPose
from transfer.hand import Hand
from transfer.success import (
    ENVELOPE_THRESHOLDS,
    I_AE_DEFAULT,
    I_BE_DEFAULT,
    HandPosture,
    default_thresholds,
    envelop_posture,
    success_indices,
)

HAND = Hand.thesis()

# Final states recorded from simulations (robot.simulate on the thesis hand, world frame, palm
# height = hand slider - palm offset): encoder angles [rad], palm height [mm], p_B [mm] / [deg].
# Sliding grasp, 32 mm cylinder, mu = 1.3, tau_norm (2, 4): the object rides on the distal links;
# finger 0 touches it with its distal link only, its links 1 and 2 stand 8 mm off (I_a = 0.50,
# I_b = 1.05). The shape-independent I_ae = 1.0 called this an envelope.
SCOOP = (
    ((1.15649, 1.82094, 1.9571), (1.47297, 0.67276, 2.16514), (1.47297, 0.67276, 2.16514)),
    74.7032,
    (2.6195, 57.8495, -45.856),
)
# DAM with the plan's SPCM (k_theta 3.16 N m/rad, delta_theta_p 25 deg) and torques, 16 mm
# cylinder, mu = 0.4: the object against the palm, links 1 and 3 of every finger on it, the middle
# links 11 mm off (I_a = 0.71).
DAM_16MM = (
    ((2.2347, 1.13739, 1.9535), (2.22093, 1.16026, 1.92423), (2.22093, 1.16026, 1.92423)),
    74.7025,
    (0.0768, 66.9554, 107.635),
)


def _column(shape: str, h_mm: float) -> Column:
    return Column.from_mu(section_from_height(shape, h_mm), 0.7, mass_kg=0.04)


def _state(rec):
    q, z_palm, pose = rec
    return HandPosture(q, z_palm), ObjectPose(*pose)


def _ideal(shape: str, h_mm: float, theta_deg: float, drop_frac: float):
    """Link-by-link envelope with the object's (rotated) top at the palm, lowered by a fraction
    of H."""
    col = _column(shape, h_mm)
    v = col.section.vertices_mm()
    if v is None:
        top = h_mm / 2
    else:
        c, s = math.cos(math.radians(theta_deg)), math.sin(math.radians(theta_deg))
        top = float((v[:, 0] * s + v[:, 1] * c).max())
    pose = ObjectPose(0.0, -top - drop_frac * h_mm, theta_deg)
    return col, envelop_posture(col, HAND, object_pose=pose, n_samples=120), pose


@pytest.mark.parametrize(
    ("shape", "h_mm", "theta_deg", "drop_frac"),
    [
        ("circle", 8.0, 0.0, 0.0), ("circle", 16.0, 0.0, 0.3), ("circle", 32.0, 0.0, 0.15),
        ("hexagon", 12.0, 30.0, 0.0), ("hexagon", 24.0, 0.0, 0.3),
        ("rectangle", 8.0, 15.0, 0.3), ("rectangle", 32.0, 30.0, 0.0),
        ("triangle", 16.0, 0.0, 0.3), ("triangle", 32.0, 60.0, 0.15),
    ],
)
def test_ideal_envelopes_pass_with_the_shape_thresholds(shape, h_mm, theta_deg, drop_frac):
    col, post, pose = _ideal(shape, h_mm, theta_deg, drop_frac)
    v = envelope_verdict(post, pose, col, HAND)
    i_ae, i_be = default_thresholds(shape, h_mm)
    assert v.details["I_ae"] == i_ae and v.details["I_be"] == i_be  # the size's thresholds
    # Eq. 2.1 holds, with the tolerance above the ideal value that I_A_TOLERANCE promises.
    assert v.I_a <= i_ae - I_A_TOLERANCE + 0.05 + 1e-9 or i_ae == ENVELOPE_THRESHOLDS[shape][0]
    assert v.I_a <= i_ae and v.I_b <= i_be + 1e-9 and v.L_gap_mm < h_mm
    assert v.details["fingers_below_pB"]
    if all(n >= 2 for n in v.details["links_in_contact"]):
        assert v.enveloped, v.reason


@pytest.mark.parametrize(
    ("shape", "h_mm"),
    [("circle", 8.0), ("circle", 16.0), ("circle", 32.0), ("hexagon", 32.0),
     ("rectangle", 20.0), pytest.param("hexagon", 10.0, marks=pytest.mark.slow)],
)
def test_table_recomputes(shape, h_mm):
    """The committed table is what closing the hand over the calibration poses gives."""
    rows = {h: (i_a, i_b) for h, i_a, i_b in IDEAL_ENVELOPE_TABLE[shape]}
    i_a, i_b, gap = ideal_envelope_extremes(shape, h_mm, hand=HAND)
    assert rows[h_mm][0] == pytest.approx(i_a, abs=2e-3)
    assert rows[h_mm][1] == pytest.approx(i_b, abs=2e-3)
    assert gap < h_mm
    want_ae = math.ceil((i_a + I_A_TOLERANCE) / 0.05 - 1e-6) * 0.05
    want_be = math.ceil(i_b / 0.05 - 1e-6) * 0.05
    base_ae, base_be = ENVELOPE_THRESHOLDS[shape]
    got_ae, got_be = default_thresholds(shape, h_mm)
    assert got_ae == pytest.approx(max(base_ae, want_ae))
    assert got_be == pytest.approx(max(base_be, want_be))
    if h_mm >= 32.0:  # large objects never meet the palm: today's per-shape values
        assert (got_ae, got_be) == (base_ae, base_be)


@pytest.mark.parametrize(("shape", "h_mm"), [("circle", 12.0), ("circle", 24.0),
                                            ("rectangle", 20.0), ("hexagon", 32.0)])
def test_contact_link_table_recomputes(shape, h_mm):
    rows = dict(IDEAL_CONTACT_LINKS[shape])
    assert rows[h_mm] == ideal_contact_links(shape, h_mm, hand=HAND)


def test_required_contact_links_never_exceed_the_ideal_and_grow_with_size():
    for shape, rows in IDEAL_CONTACT_LINKS.items():
        heights = [h for h, _ in rows] + [7.0, 17.0, 40.0]
        need = {h: required_contact_links(shape, h) for h in sorted(heights)}
        for h, n in rows:
            # never more than the ideal touches with, but at least one link (a finger must
            # touch what it holds, even where the best-I_a posture touches with none)
            assert 1 <= need[h] <= max(1, min(2, n))
        values = [need[h] for h in sorted(need)]
        assert values == sorted(values)  # a larger object is never judged more leniently
    assert required_contact_links("circle", 32.0) == 2  # the scoop rule for large objects
    # the ideal 16 mm envelope touches with no link, so circles up to 16 mm need one
    assert required_contact_links("circle", 12.0) == 1
    assert required_contact_links("polygon5", 12.0) == 2 and required_contact_links("circle") == 2


@pytest.mark.parametrize(("shape", "h_mm"), [("triangle", 32.0), ("rectangle", 24.0),
                                            ("hexagon", 28.0)])
def test_rotated_contact_link_table_recomputes(shape, h_mm):
    rows = dict(IDEAL_CONTACT_LINKS_ROTATED[shape])
    col = Column.from_mu(section_from_height(shape, h_mm), 0.7)
    for rot, n in rows[h_mm]:
        pose = top_at_palm_pose(col.section, rot)
        post = HandPosture(close_fingers(col, HAND, pose, n_samples=120), 0.0)
        gaps = link_gaps_mm(post, pose, col, HAND)
        assert n == min(sum(g <= 1.5 for g in fg) for fg in gaps), (shape, h_mm, rot)


def test_required_links_follow_the_objects_rotation():
    # a 24 mm triangle with a face towards the palm (60 deg): the proximal links stand off the
    # slanted faces even in the reachable ideal envelope, which touches with one link
    assert required_contact_links("triangle", 24.0) == 2
    assert required_contact_links("triangle", 24.0, theta_deg=60.0) == 1
    assert required_contact_links("triangle", 24.0, theta_deg=-60.0) == 1  # mirror image
    assert required_contact_links("triangle", 24.0, theta_deg=180.0) == 1  # 180 = 60 + 120
    assert required_contact_links("triangle", 24.0, theta_deg=5.0) == 2
    assert required_contact_links("triangle", 32.0, theta_deg=60.0) == 2
    assert required_contact_links("circle", 24.0, theta_deg=60.0) == 2
    for shape, rows in IDEAL_CONTACT_LINKS_ROTATED.items():
        for rot, _ in rows[0][1]:
            need = [required_contact_links(shape, h, theta_deg=rot) for h, _ in rows]
            assert need == sorted(need) and min(need) >= 1, (shape, rot)


def test_limits_match_the_simulated_hand():
    opt = ModelOptions()
    assert opt.joint_range_deg[1] == JOINT_LIMIT_DEG and opt.joint_range_deg[0] <= 0.0
    assert opt.palm_thickness_mm == PALM_THICKNESS_MM


def test_small_cylinder_with_its_best_envelope_passes_eq_2_1():
    """8 mm: the palm keeps the distal links off the object, the old I_ae = 0.75 rejected even
    the best reachable envelope; the size's threshold accepts it."""
    col, post, pose = _ideal("circle", 8.0, 0.0, 0.0)
    si = success_indices(post, pose, col, HAND)
    assert si.I_a > ENVELOPE_THRESHOLDS["circle"][0]
    assert si.I_a <= default_thresholds("circle", 8.0)[0]


def test_a_cylinder_envelope_touching_every_link_has_ia_zero_ib_one():
    """The thesis' statement: contact with all links and the palm gives I_a = 0, I_b = 1 (for a
    cylinder large enough that the links wrap it outside the palm: 24 mm, not 20 mm)."""
    col, post, pose = _ideal("circle", 24.0, 0.0, 0.0)
    v = envelope_verdict(post, pose, col, HAND)
    assert v.I_a == pytest.approx(0.0, abs=1e-3) and v.I_b == pytest.approx(1.0, abs=1e-6)


def test_recorded_scoop_hold_is_not_an_envelope():
    post, pose = _state(SCOOP)
    col = _column("circle", 32.0)
    old = success_indices(post, pose, col, HAND)  # eq. 2.1 with I_ae = 1.0, I_be = 1.6
    assert old.success and 0.45 < old.I_a < 0.55 and old.I_b < 1.1
    v = envelope_verdict(post, pose, col, HAND)
    assert not v.enveloped
    assert v.details["links_in_contact"][0] == 1
    assert "finger(s) [0]" in v.reason and "fewer than 2 links" in v.reason


def test_recorded_dam_envelope_of_a_small_cylinder_passes():
    post, pose = _state(DAM_16MM)
    v = envelope_verdict(post, pose, _column("circle", 16.0), HAND)
    assert v.enveloped, v.reason
    assert v.I_b < 1.05 and v.L_gap_mm == 0.0
    assert all(n >= 2 for n in v.details["links_in_contact"])


def test_hand_above_the_object_and_open_hand_fail():
    col = _column("circle", 32.0)
    # Fingers closed round an object that is not there: the object 40 mm lower, on the table.
    _, post, pose = _ideal("circle", 32.0, 0.0, 0.0)
    low = ObjectPose(pose.x_mm, pose.z_mm - 40.0, 0.0)
    v = envelope_verdict(post, low, col, HAND)
    assert not v.enveloped and "I_b" in v.reason
    # A hand resting on top of the object: eq. 2.1's I_b holds, but no finger reaches below p_B.
    flat = HandPosture(((0.0, 0.0, 0.0),) * 3, 0.0)  # open: every link horizontal
    top = ObjectPose(0.0, -16.0, 0.0)
    v = envelope_verdict(flat, top, col, HAND, thresholds=(50.0, 50.0))
    assert not v.enveloped and "do not reach below p_B" in v.reason


def test_default_thresholds_and_bad_options():
    assert default_thresholds("circle") == ENVELOPE_THRESHOLDS["circle"]
    assert default_thresholds("circle")[0] < default_thresholds("hexagon")[0]
    assert default_thresholds("hexagon")[0] < default_thresholds("triangle")[0]
    assert default_thresholds("polygon5") == (I_AE_DEFAULT, I_BE_DEFAULT)
    post, pose = _state(SCOOP)
    with pytest.raises(InvalidCommand, match="min_links_in_contact"):
        envelope_verdict(post, pose, _column("circle", 32.0), HAND, min_links_in_contact=-1)
    with pytest.raises(InvalidCommand, match="contact_tol_mm"):
        envelope_verdict(post, pose, _column("circle", 32.0), HAND, contact_tol_mm=math.nan)
