"""From :class:`TrialParams` to the exact motion of one trial: states -> joint angles -> markers.

Everything here is in the *motion frame* (mm, table surface at y = 0, object resting at x = 0);
:mod:`humanobs.synth.trial` places it in the image.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from humanobs.markerset import DEFAULT_MARKER_SET
from humanobs.synth.geometry import ColumnSection, HandModel, rotate, wrap_deg
from humanobs.synth.moves import Ctx
from humanobs.synth.params import TrialParams
from humanobs.synth.patterns import PLANNERS
from humanobs.synth.timeline import IDX

MARKERS: tuple[str, ...] = DEFAULT_MARKER_SET.names
"""Marker names in output order (the default marker set)."""


def unwrap_deg(a: np.ndarray) -> np.ndarray:
    """Unwrap a time series of angles, first value wrapped into (-180, 180] [deg]."""
    a = np.asarray(a, dtype=float)
    first = float(wrap_deg(a[0]))
    return np.degrees(np.unwrap(np.radians(a - a[0]))) + first


@dataclass(frozen=True)
class Motion:
    """Exact kinematics of one trial in the motion frame.

    Attributes:
        times_s: Frame times (T,) [s].
        states: Task-space states (T, N_STATE) (see :mod:`humanobs.synth.timeline`).
        xy_mm: Marker positions (T, M, 2) [mm], markers in :data:`MARKERS` order.
        angles_deg: Contract angle columns -> (T,) [deg] (theta_i1 .. theta_ta, theta_B_deg).
        cmc_deg: Thumb metacarpal swing (T,) [deg] (not a contract column).
        ik_error_mm: Distance of each tip from its target, max of both (T,) [mm].
        phases: (name, start_s, end_s) of every phase (time-scaled).
        info: Pattern facts for events.json.
        rim_radius_mm: Distance object_center -> object_rim [mm].
        rim_phase_deg: Angle of the rim marker at object rotation 0 [deg].
    """

    times_s: np.ndarray
    states: np.ndarray
    xy_mm: np.ndarray
    angles_deg: dict[str, np.ndarray]
    cmc_deg: np.ndarray
    ik_error_mm: np.ndarray
    phases: list[tuple[str, float, float]]
    info: dict[str, Any]
    rim_radius_mm: float
    rim_phase_deg: float


def _rim_placement(section: ColumnSection, rng: np.random.Generator) -> tuple[float, float]:
    """Distance from the centre [mm] and angle at rotation 0 [deg] of the rim marker: near the
    edge, toward a vertex on polygons (where there is most room)."""
    n = section.n_sides
    if n == 0:
        return float(rng.uniform(0.6, 0.75)) * section.inradius_mm, float(rng.uniform(-180, 180))
    frac = {3: (1.0, 1.2), 4: (0.75, 0.95), 6: (0.65, 0.8)}[n]
    upper = [a for a in -90.0 + 180.0 / n + 360.0 / n * np.arange(n) if np.sin(np.radians(a)) > 0]
    vertex = float(upper[int(rng.integers(len(upper)))])  # away from the gap under the bottom
    return (float(rng.uniform(*frac)) * section.inradius_mm,
            float(wrap_deg(vertex + rng.uniform(-5.0, 5.0))))


def rim_room_mm(section: ColumnSection, rim_radius_mm: float, rim_phase_deg: float) -> float:
    """Distance from the rim marker's centre to the nearest edge of the section [mm]."""
    p = rim_radius_mm * np.array([np.cos(np.radians(rim_phase_deg)),
                                  np.sin(np.radians(rim_phase_deg))])
    if section.n_sides == 0:
        return section.circumradius_mm - rim_radius_mm
    v = section.vertices(0.0)
    w = np.roll(v, -1, axis=0)
    e = w - v
    t = np.clip(((p - v) * e).sum(axis=1) / (e * e).sum(axis=1), 0.0, 1.0)
    return float(np.hypot(*(v + t[:, None] * e - p).T).min())


def solve_motion(params: TrialParams, rng: np.random.Generator) -> Motion:
    """Plan and solve the motion of a trial (deterministic for the generator's state).

    Args:
        params: The trial.
        rng: Random stream for the motion's amplitudes and timing.

    Returns:
        The exact kinematics at every frame.
    """
    hand = HandModel(params.hand_span_mm)
    section = ColumnSection(params.shape, params.circumference_mm)
    ctx = Ctx(hand=hand, section=section, rng=rng)
    timeline, info = PLANNERS[params.pattern](ctx, params.initial_adjustment)
    factor = params.duration_s * params.time_scale / timeline.nominal_duration_s
    times = np.arange(params.n_frames) / params.fps
    st = timeline.evaluate(times, factor)
    phases = timeline.boundaries(factor)

    w = st[:, [IDX["wx"], IDX["wy"]]]
    psi = st[:, IDX["psi"]]
    mcp = w + rotate(hand.index_mc, psi)
    ti = hand.index_ik(mcp, psi, st[:, [IDX["ix"], IDX["iy"]]], st[:, IDX["ia"]])
    cmc, tt = hand.thumb_ik(w, psi, st[:, [IDX["tx"], IDX["ty"]]], st[:, IDX["ta"]])
    pos = hand.forward(w, psi, ti, cmc, tt)
    err = np.maximum(
        np.hypot(*(pos["index_tip"] - st[:, [IDX["ix"], IDX["iy"]]]).T),
        np.hypot(*(pos["thumb_tip"] - st[:, [IDX["tx"], IDX["ty"]]]).T),
    )

    rim_r, rim_phase = _rim_placement(section, rng)
    center = st[:, [IDX["cx"], IDX["cy"]]]
    rim_angle = st[:, IDX["th"]] + rim_phase
    pos["object_center"] = center
    pos["object_rim"] = center + rim_r * np.stack(
        [np.cos(np.radians(rim_angle)), np.sin(np.radians(rim_angle))], axis=-1)
    xy = np.stack([pos[m] for m in MARKERS], axis=1)

    angles = {
        "theta_i1": ti[:, 0], "theta_i2": ti[:, 1], "theta_i3": ti[:, 2],
        "theta_t1": tt[:, 0], "theta_t2": tt[:, 1],
        "theta_ia": unwrap_deg(hand.index_mc_angle + psi + ti.sum(axis=1)),
        "theta_ta": unwrap_deg(-(hand.thumb_mc_angle + psi + cmc - tt.sum(axis=1))),
        "theta_B_deg": unwrap_deg(rim_angle),
    }
    info = dict(info)
    info["time_factor"] = factor
    return Motion(times_s=times, states=st, xy_mm=xy, angles_deg=angles, cmc_deg=cmc,
                  ik_error_mm=err, phases=phases, info=info, rim_radius_mm=rim_r,
                  rim_phase_deg=rim_phase)
