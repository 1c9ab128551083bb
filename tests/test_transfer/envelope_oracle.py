"""Independent oracle for the ideal-envelope search: the best I_a of finger 0 over a joint grid,
feasibility (object, palm box, link 3 vs link 1) by point sampling along the links, so it does
not share the search's exact segment distances."""

import numpy as np

from transfer.envelope import JOINT_LIMIT_DEG, PALM_THICKNESS_MM
from transfer.hand import Hand
from transfer.kinematics import joint_positions

THESIS = Hand.thesis()
R = THESIS.r_tip_mm


def brute_force_best_i_a(col, pose, step_deg, *, self_contact=True):
    """Smallest I_a of finger 0 over a ``step_deg`` grid of feasible postures (0.05 mm slack)."""
    f = THESIS.fingers[0]
    ax = np.radians(np.arange(0.0, JOINT_LIMIT_DEG + 1e-9, step_deg))
    qs = np.stack(np.meshgrid(ax, ax, ax, indexing="ij"), axis=-1).reshape(-1, 3)
    pts = joint_positions(f, qs, z_palm_mm=0.0)
    t = np.linspace(0.0, 1.0, 60)[None, None, :, None]
    samples = pts[:, :-1, None, :] + t * (pts[:, 1:, None, :] - pts[:, :-1, None, :])
    dist = np.linalg.norm(samples - pose.p_xz, axis=-1)  # (N, 3, 60)
    h = col.h_object_mm
    ok = np.all(dist.min(axis=-1) >= h / 2 + R - 0.05, axis=-1)
    lo, hi = np.array([-22.0, 0.0]), np.array([22.0, PALM_THICKNESS_MM])
    clamp = np.linalg.norm(np.maximum(np.maximum(lo - samples[:, 1:], 0.0),
                                      samples[:, 1:] - hi), axis=-1)
    ok &= clamp.min(axis=(-1, -2)) >= R - 0.05
    if self_contact:
        # link-3 samples against link 1 (point to segment by projection)
        a, b = pts[:, None, 0, :], pts[:, None, 1, :]
        p = samples[:, 2]
        s = np.clip(np.sum((p - a) * (b - a), -1) / np.sum((b - a) ** 2, -1), 0.0, 1.0)
        d13 = np.linalg.norm(p - (a + s[..., None] * (b - a)), axis=-1).min(axis=-1)
        ok &= d13 >= 2 * R - 0.05
    i_a = np.sum(np.abs(h / 2 - (dist.min(axis=-1) - R)), axis=-1) / h
    return float(i_a[ok].min())
