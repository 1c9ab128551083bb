"""Calibration tables of the success judgement, computed from reachable ideal envelopes.

Regenerated with :func:`transfer.envelope.ideal_envelope_table` and
:func:`transfer.envelope.ideal_contact_links` on the thesis hand (``Hand.thesis()``,
``n_samples=120``); tests/test_robot/test_success_judgement.py and
tests/test_transfer/test_envelope_self_contact.py recompute some rows of each.

Session 3: recomputed with the finger's self-contact. The MuJoCo scene (``robot.model``) keeps the
default collision filter, so link 1 and link 3 of a finger collide (a closed 12 mm grasp reported
them 1.35-3.9 mm deep in each other); the posture search used to fold link 3 through link 1 for
objects of 6-18 mm (12 mm circle: q = (124, 116, 149) deg). Now the distal link must stay
``D_tip`` off link 1 (:func:`transfer.envelope.self_contact_distance`), which raises the small
sizes' ideal I_a (12 mm circle 0.656 -> 0.987, 16 mm 0.380 -> 0.547) and changes some link counts
(the best 16 mm circle / hexagon and 14 mm square postures touch with no link: the judgement then
asks for one). Every row from 22 mm up is unchanged (circle and hexagon from 18 mm, rectangle from
20 mm): those envelopes never needed the palm-avoiding search. I_b is unchanged (it depends on the
pose only).
"""

from __future__ import annotations

#: Largest feasible ideal (I_a, I_b) per shape and size: rows (H_object [mm], I_a, I_b) over
#: :func:`transfer.envelope.calibration_poses`, values rounded to 0.001.
IDEAL_ENVELOPE_TABLE: dict[str, tuple[tuple[float, float, float], ...]] = {
    "circle": (
        (6.0, 2.264, 1.600), (8.0, 1.563, 1.600), (10.0, 1.216, 1.600), (12.0, 0.987, 1.600),
        (14.0, 0.821, 1.600), (16.0, 0.547, 1.600), (18.0, 0.226, 1.600), (20.0, 0.098, 1.600),
        (22.0, 0.040, 1.600), (24.0, 0.000, 1.600), (28.0, 0.000, 1.600), (32.0, 0.000, 1.600),
    ),
    "hexagon": (
        (6.0, 2.318, 1.755), (8.0, 1.708, 1.755), (10.0, 1.351, 1.755), (12.0, 1.129, 1.755),
        (14.0, 0.910, 1.755), (16.0, 0.547, 1.755), (18.0, 0.297, 1.755), (20.0, 0.235, 1.755),
        (22.0, 0.201, 1.755), (24.0, 0.201, 1.755), (28.0, 0.213, 1.755), (32.0, 0.219, 1.755),
    ),
    "rectangle": (
        (6.0, 2.631, 2.014), (8.0, 1.957, 2.014), (10.0, 1.619, 2.014), (12.0, 1.378, 2.014),
        (14.0, 0.963, 2.014), (16.0, 0.659, 2.014), (18.0, 0.578, 2.014), (20.0, 0.555, 2.014),
        (22.0, 0.548, 2.014), (24.0, 0.585, 2.014), (28.0, 0.592, 2.014), (32.0, 0.613, 2.014),
    ),
    # 6-28 mm (16 mm now gives I_ae 1.55, so the rows must reach the per-shape floor, 18 mm).
    # 32 mm is left out, so it is clamped to the 28 mm row (the floor): its largest ideal I_a is
    # 0.661 (60 deg, top 0.1 H below the palm, the plain link-by-link closure, identical before
    # the self-contact rule), above the 0.52 the per-shape floor 1.3 was set on; open question.
    "triangle": (
        (6.0, 2.569, 1.933), (8.0, 1.852, 1.933), (10.0, 1.505, 1.933), (12.0, 1.224, 1.933),
        (14.0, 0.914, 1.933), (16.0, 0.752, 1.933), (18.0, 0.505, 1.933), (20.0, 0.438, 1.933),
        (22.0, 0.476, 1.933), (24.0, 0.450, 1.933), (28.0, 0.495, 1.933),
    ),
}
IDEAL_ENVELOPE_TABLE["square"] = IDEAL_ENVELOPE_TABLE["rectangle"]

#: Links of the least-touching finger of the reachable ideal envelope (surface gap <= 1.5 mm) at
#: the most favourable pose (centred, unrotated, top at the palm): rows (H_object [mm], count).
#: The best-I_a posture of a small object need not touch with two links (the palm keeps the
#: distal links off it), so the judgement cannot ask for more than this.
IDEAL_CONTACT_LINKS: dict[str, tuple[tuple[float, int], ...]] = {
    "circle": (
        (6.0, 2), (8.0, 2), (10.0, 2), (12.0, 2), (14.0, 2), (16.0, 0), (18.0, 2), (20.0, 3),
        (22.0, 3), (24.0, 3), (28.0, 3), (32.0, 3),
    ),
    "hexagon": (
        (6.0, 2), (8.0, 2), (10.0, 2), (12.0, 2), (14.0, 2), (16.0, 0), (18.0, 3), (20.0, 2),
        (22.0, 3), (24.0, 3), (28.0, 3), (32.0, 3),
    ),
    "rectangle": (
        (6.0, 2), (8.0, 2), (10.0, 2), (12.0, 2), (14.0, 0), (16.0, 3), (18.0, 3), (20.0, 3),
        (22.0, 3), (24.0, 3), (28.0, 2), (32.0, 3),
    ),
    "triangle": (
        (6.0, 2), (8.0, 2), (10.0, 2), (12.0, 1), (14.0, 3), (16.0, 3), (18.0, 3), (20.0, 2),
        (22.0, 2), (24.0, 2), (28.0, 2), (32.0, 3),
    ),
}
IDEAL_CONTACT_LINKS["square"] = IDEAL_CONTACT_LINKS["rectangle"]

#: The same at every calibration rotation (:data:`transfer.envelope.CALIBRATION_ROTATIONS_DEG`,
#: top at the palm, centred), from 16 mm up (below, the palm-avoiding search takes about a minute
#: per rotated pose and the unrotated rows apply): rows (H_object [mm], ((rotation [deg], count),
#: ...)).
IDEAL_CONTACT_LINKS_ROTATED: dict[str, tuple[tuple[float, tuple[tuple[float, int], ...]], ...]] = {
    "hexagon": (
        (16.0, ((0.0, 0), (15.0, 0), (30.0, 3))), (18.0, ((0.0, 3), (15.0, 3), (30.0, 3))),
        (20.0, ((0.0, 2), (15.0, 3), (30.0, 3))), (22.0, ((0.0, 3), (15.0, 3), (30.0, 3))),
        (24.0, ((0.0, 3), (15.0, 3), (30.0, 3))), (28.0, ((0.0, 3), (15.0, 3), (30.0, 3))),
        (32.0, ((0.0, 3), (15.0, 3), (30.0, 3))),
    ),
    "rectangle": (
        (16.0, ((0.0, 3), (15.0, 3), (30.0, 2), (45.0, 3))),
        (18.0, ((0.0, 3), (15.0, 3), (30.0, 3), (45.0, 3))),
        (20.0, ((0.0, 3), (15.0, 3), (30.0, 3), (45.0, 3))),
        (22.0, ((0.0, 3), (15.0, 3), (30.0, 3), (45.0, 3))),
        (24.0, ((0.0, 3), (15.0, 3), (30.0, 3), (45.0, 3))),
        (28.0, ((0.0, 2), (15.0, 2), (30.0, 2), (45.0, 3))),
        (32.0, ((0.0, 3), (15.0, 2), (30.0, 2), (45.0, 2))),
    ),
    "triangle": (
        (16.0, ((0.0, 3), (15.0, 3), (30.0, 0), (45.0, 0), (60.0, 1))),
        (18.0, ((0.0, 3), (15.0, 3), (30.0, 2), (45.0, 0), (60.0, 2))),
        (20.0, ((0.0, 2), (15.0, 2), (30.0, 3), (45.0, 1), (60.0, 0))),
        (22.0, ((0.0, 2), (15.0, 2), (30.0, 3), (45.0, 0), (60.0, 1))),
        (24.0, ((0.0, 2), (15.0, 2), (30.0, 2), (45.0, 3), (60.0, 1))),
        (28.0, ((0.0, 2), (15.0, 2), (30.0, 2), (45.0, 2), (60.0, 2))),
        (32.0, ((0.0, 3), (15.0, 2), (30.0, 2), (45.0, 2), (60.0, 3))),
    ),
}
IDEAL_CONTACT_LINKS_ROTATED["square"] = IDEAL_CONTACT_LINKS_ROTATED["rectangle"]
