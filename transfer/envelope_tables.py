"""Calibration tables of the success judgement, computed from reachable ideal envelopes.

Regenerated with :func:`transfer.envelope.ideal_envelope_table` and
:func:`transfer.envelope.ideal_contact_links` on the thesis hand (``Hand.thesis()``,
``n_samples=120``); tests/robot/test_success_judgement.py recomputes some rows of each.
"""

from __future__ import annotations

#: Largest feasible ideal (I_a, I_b) per shape and size: rows (H_object [mm], I_a, I_b) over
#: :func:`transfer.envelope.calibration_poses`, values rounded to 0.001.
IDEAL_ENVELOPE_TABLE: dict[str, tuple[tuple[float, float, float], ...]] = {
    "circle": (
        (6.0, 1.309, 1.600), (8.0, 0.916, 1.600), (10.0, 0.755, 1.600), (12.0, 0.656, 1.600),
        (14.0, 0.508, 1.600), (16.0, 0.380, 1.600), (18.0, 0.226, 1.600), (20.0, 0.098, 1.600),
        (22.0, 0.040, 1.600), (24.0, 0.000, 1.600), (28.0, 0.000, 1.600), (32.0, 0.000, 1.600),
    ),
    "hexagon": (
        (6.0, 1.485, 1.755), (8.0, 1.129, 1.755), (10.0, 0.971, 1.755), (12.0, 0.834, 1.755),
        (14.0, 0.655, 1.755), (16.0, 0.470, 1.755), (18.0, 0.297, 1.755), (20.0, 0.235, 1.755),
        (22.0, 0.201, 1.755), (24.0, 0.201, 1.755), (28.0, 0.213, 1.755), (32.0, 0.219, 1.755),
    ),
    "rectangle": (
        (6.0, 1.784, 2.014), (8.0, 1.349, 2.014), (10.0, 1.125, 2.014), (12.0, 0.905, 2.014),
        (14.0, 0.687, 2.014), (16.0, 0.589, 2.014), (18.0, 0.522, 2.014), (20.0, 0.555, 2.014),
        (22.0, 0.548, 2.014), (24.0, 0.585, 2.014), (28.0, 0.592, 2.014), (32.0, 0.613, 2.014),
    ),
    # 8-16 mm only (the rotated-triangle searches take minutes per height); beyond 16 mm the
    # table is clamped to its last row, whose I_ae is the per-shape floor already.
    "triangle": (
        (8.0, 1.304, 1.933), (10.0, 1.030, 1.933), (12.0, 0.842, 1.933), (16.0, 0.529, 1.933),
    ),
}
IDEAL_ENVELOPE_TABLE["square"] = IDEAL_ENVELOPE_TABLE["rectangle"]

#: Links of the least-touching finger of the reachable ideal envelope (surface gap <= 1.5 mm) at
#: the most favourable pose (centred, unrotated, top at the palm): rows (H_object [mm], count).
#: The best-I_a posture of a small object need not touch with two links (the palm keeps the
#: distal links off it), so the judgement cannot ask for more than this.
IDEAL_CONTACT_LINKS: dict[str, tuple[tuple[float, int], ...]] = {
    "circle": (
        (6.0, 2), (8.0, 1), (10.0, 2), (12.0, 1), (14.0, 1), (16.0, 1), (18.0, 2), (20.0, 3),
        (22.0, 3), (24.0, 3), (28.0, 3), (32.0, 3),
    ),
    "hexagon": (
        (6.0, 2), (8.0, 2), (10.0, 1), (12.0, 2), (14.0, 2), (16.0, 2), (18.0, 3), (20.0, 2),
        (22.0, 3), (24.0, 3), (28.0, 3), (32.0, 3),
    ),
    "rectangle": (
        (6.0, 2), (8.0, 2), (10.0, 2), (12.0, 2), (14.0, 2), (16.0, 2), (18.0, 2), (20.0, 3),
        (22.0, 3), (24.0, 3), (28.0, 2), (32.0, 3),
    ),
    "triangle": (
        (6.0, 2), (8.0, 2), (10.0, 2), (12.0, 2), (14.0, 2), (16.0, 3), (18.0, 3), (20.0, 2),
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
        (16.0, ((0.0, 2), (15.0, 0), (30.0, 3))), (18.0, ((0.0, 3), (15.0, 3), (30.0, 3))),
        (20.0, ((0.0, 2), (15.0, 3), (30.0, 3))), (22.0, ((0.0, 3), (15.0, 3), (30.0, 3))),
        (24.0, ((0.0, 3), (15.0, 3), (30.0, 3))), (28.0, ((0.0, 3), (15.0, 3), (30.0, 3))),
        (32.0, ((0.0, 3), (15.0, 3), (30.0, 3))),
    ),
    "rectangle": (
        (16.0, ((0.0, 2), (15.0, 2), (30.0, 2), (45.0, 3))),
        (18.0, ((0.0, 2), (15.0, 2), (30.0, 3), (45.0, 3))),
        (20.0, ((0.0, 3), (15.0, 3), (30.0, 3), (45.0, 3))),
        (22.0, ((0.0, 3), (15.0, 3), (30.0, 3), (45.0, 3))),
        (24.0, ((0.0, 3), (15.0, 3), (30.0, 3), (45.0, 3))),
        (28.0, ((0.0, 2), (15.0, 2), (30.0, 2), (45.0, 3))),
        (32.0, ((0.0, 3), (15.0, 2), (30.0, 2), (45.0, 2))),
    ),
    "triangle": (
        (16.0, ((0.0, 3), (15.0, 2), (30.0, 1), (45.0, 2), (60.0, 2))),
        (18.0, ((0.0, 3), (15.0, 3), (30.0, 2), (45.0, 0), (60.0, 0))),
        (20.0, ((0.0, 2), (15.0, 2), (30.0, 2), (45.0, 1), (60.0, 0))),
        (22.0, ((0.0, 2), (15.0, 2), (30.0, 3), (45.0, 0), (60.0, 1))),
        (24.0, ((0.0, 2), (15.0, 2), (30.0, 2), (45.0, 3), (60.0, 1))),
        (28.0, ((0.0, 2), (15.0, 2), (30.0, 2), (45.0, 2), (60.0, 2))),
        (32.0, ((0.0, 3), (15.0, 2), (30.0, 2), (45.0, 2), (60.0, 3))),
    ),
}
IDEAL_CONTACT_LINKS_ROTATED["square"] = IDEAL_CONTACT_LINKS_ROTATED["rectangle"]
