"""Success judgement of a simulated run (ground truth allowed here, as the thesis' vision would).

A run succeeds when, at the end (after the table slider has been lowered):

* the object is held: it touches the hand and not the table (``gt_*`` contact sensors), and
* the enveloping-grasp condition of eq. 2.1-2.3 holds (:func:`transfer.success.success_indices`,
  with p_B and the encoder angles).

Outcome classes of the final state:

* ``enveloped``: held and eq. 2.1 satisfied (success);
* ``fingertip``: held, but not enveloped (e.g. pinched between the fingertips);
* ``dropped``: the object was off the table at some time but is not held at the end;
* ``on_table``: the object never left the table.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import mujoco
import numpy as np

from robot.mujoco_hand import MujocoHand
from transfer.exceptions import TransferError
from transfer.success import HandPosture, ObjectPose, success_indices

OUTCOMES: tuple[str, ...] = ("enveloped", "fingertip", "dropped", "on_table")


class ContactTrace:
    """Observer recording, once per control period, whether the object touches the table and the
    hand (ground-truth contact sensors). Install with ``driver.add_observer(trace)``."""

    def __init__(self, driver: MujocoHand, /) -> None:
        m = driver.model

        def adr(name: str) -> int:
            return int(m.sensor_adr[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SENSOR, name)])

        self._a_table, self._a_hand = adr("gt_object_table"), adr("gt_object_hand")
        self.time_s: list[float] = []
        self.on_table: list[bool] = []
        self.on_hand: list[bool] = []

    def __call__(self, driver: MujocoHand) -> None:
        sd = driver.data.sensordata
        self.time_s.append(float(driver.data.time))
        self.on_table.append(bool(sd[self._a_table] > 0))
        self.on_hand.append(bool(sd[self._a_hand] > 0))

    @property
    def ever_off_table(self) -> bool:
        """The object lost contact with the table for at least 3 consecutive periods."""
        return self.first_off_table_s is not None

    def off_table_between(self, t_start_s: float, t_end_s: float, /, *, periods: int = 3) -> bool:
        """The object was off the table for ``periods`` consecutive samples with times in
        ``[t_start_s, t_end_s]`` [s]."""
        run = 0
        for t, on in zip(self.time_s, self.on_table, strict=True):
            if t < t_start_s - 1e-9 or t > t_end_s + 1e-9:
                run = 0
                continue
            run = 0 if on else run + 1
            if run >= periods:
                return True
        return False

    @property
    def first_off_table_s(self) -> float | None:
        """Time [s] at which the object first left the table for at least 3 consecutive periods
        (the start of that run); ``None`` if it never did."""
        run = 0
        for k, on in enumerate(self.on_table):
            run = 0 if on else run + 1
            if run >= 3:
                return self.time_s[k - 2]
        return None


@dataclass(frozen=True)
class Judgement:
    """Success judgement of the final state.

    Attributes:
        success: Held and enveloped.
        outcome: One of :data:`OUTCOMES`.
        held: The object touches the hand and not the table.
        lifted: The object was off the table at some time during the run.
        I_a, I_b, L_gap_mm: Eq. 2.2, 2.3 and the fingertip gap [mm] (NaN if not computable).
        object_xz_mm: Final p_B (x, z) [mm] relative to the table surface.
        object_theta_deg: Final object rotation in the x-z plane [deg].
        details: Extra values from :func:`transfer.success.success_indices`.
    """

    success: bool
    outcome: str
    held: bool
    lifted: bool
    I_a: float
    I_b: float
    L_gap_mm: float
    object_xz_mm: tuple[float, float]
    object_theta_deg: float
    details: dict[str, Any] = field(default_factory=dict)


def object_pose(driver: MujocoHand, /) -> ObjectPose:
    """Ground-truth planar pose of the object: p_B (x, z) [mm] and rotation [deg]."""
    m, d = driver.model, driver.data
    bid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "object")
    p = d.xpos[bid] * 1e3
    rot = d.xmat[bid].reshape(3, 3)
    theta = math.degrees(math.atan2(rot[2, 0], rot[0, 0]))
    return ObjectPose(float(p[0]), float(p[2]), theta)


def judge(driver: MujocoHand, trace: ContactTrace | None = None, /) -> Judgement:
    """Judge the driver's current (final) state.

    Args:
        driver: The simulated hand after the strategy ran.
        trace: The contact trace recorded during the run (for ``lifted`` / ``dropped``); without it
            only the final state counts.
    """
    hand = driver.hand
    q = driver.joint_angles_rad()
    posture = HandPosture(
        tuple(tuple(float(v) for v in q[i, : f.n_joints]) for i, f in enumerate(hand.fingers)),
        driver.hand_z_mm() - driver.palm_offset_mm,
        0.0,
    )
    try:
        pose: ObjectPose | None = object_pose(driver)
    except TransferError:  # non-finite state (diverged run)
        pose = None
    z_table = driver.table_z_mm()
    if trace is not None and trace.on_table:
        on_table, on_hand = trace.on_table[-1], trace.on_hand[-1]
        lifted = trace.ever_off_table
    else:
        probe = ContactTrace(driver)
        probe(driver)
        on_table, on_hand = probe.on_table[-1], probe.on_hand[-1]
        lifted = not on_table
    held = on_hand and not on_table
    finite = pose is not None and bool(np.all(np.isfinite(q[~np.isnan(q)])))
    if finite and pose is not None:
        si = success_indices(posture, pose, driver.column, hand)
        i_a, i_b, gap, env, details = si.I_a, si.I_b, si.L_gap_mm, si.success, dict(si.details)
    else:
        i_a = i_b = gap = math.nan
        env, details = False, {}
    if held:
        outcome = "enveloped" if env else "fingertip"
    else:
        outcome = "dropped" if lifted else "on_table"
    return Judgement(
        success=bool(held and env),
        outcome=outcome,
        held=bool(held),
        lifted=bool(lifted or held),
        I_a=float(i_a),
        I_b=float(i_b),
        L_gap_mm=float(gap),
        object_xz_mm=(pose.x_mm, pose.z_mm - z_table) if pose else (math.nan, math.nan),
        object_theta_deg=pose.theta_deg if pose else math.nan,
        details=details,
    )
