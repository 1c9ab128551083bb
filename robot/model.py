"""MJCF scene generated in code from ``transfer``'s :class:`Hand` and :class:`Column`.

The scene (all MuJoCo quantities in SI units: m, kg, N, N m):

* ``table``: a box whose top face is the table surface, on a vertical slide joint ``table_z`` driven
  by a position actuator (the thesis' one-axis slider).
* ``hand``: the hand mount on a vertical slide joint ``hand_z`` (position actuator); its origin is
the
  plane of the finger base joints, which is also the palm's lower face (``palm_offset_mm`` = 0).
* finger ``i``, link ``j``: body ``f{i}_l{j}`` with hinge ``f{i}_j{j}`` (axis ``(0, side, 0)`` so
that
  a positive angle is flexion, :mod:`transfer.hand`) and a capsule of diameter ``D_tip`` from joint
  to
  joint; the end cap of the last link is the fingertip. Links are gravity-compensated
  (``gravcomp``).
* per joint: a position actuator ``f{i}_j{j}_pos`` (compliant and position modes: gains are set at
  run time), a motor ``f{i}_j{j}_mot`` (torque mode) and a joint equality ``f{i}_j{j}_lock``
  (locked mode, toggled with ``eq_active``); sensors ``f{i}_j{j}_angle`` (jointpos, the encoder) and
  ``f{i}_j{j}_torque`` (jointactuatorfrc, the torque sensor).
* ``object``: the column lying along y, as an exact convex prism mesh extruded from the section's
  vertices (a circle becomes a many-sided prism, or optionally a cylinder primitive), free joint.
* the contacts that carry the grasp are explicit ``<pair>`` elements, so every friction is exact
  (no max-rule; MuJoCo does not generate a listed geom pair a second time): links-object and
  palm-object with ``mu = column.mu``, links-table, object-table, palm-table, distal links-palm.
  The geoms keep the default contype/conaffinity, so pairs not listed still collide dynamically
  where they can meet: link 1 and link 3 of the same finger (adjacent links are parent and child,
  filtered; fingers are 20 mm apart). ``transfer.envelope``'s ideal envelopes respect that
  self-contact. ``palm_contact`` is a contact sensor palm/object (``found``: ON/OFF); the
  ``gt_*`` contact sensors (object-table, object-hand) are ground truth for the success judgement
  only, never for strategies.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from robot.exceptions import InvalidCommand
from transfer.column import Circle, Column
from transfer.hand import Hand


@dataclass(frozen=True)
class ModelOptions:
    """Physical and numerical settings of the generated scene.

    Attributes:
        timestep_s: Integration step [s].
        link_mass_kg: Mass of every finger link [kg] (gravity-compensated).
        joint_damping_Nms_per_rad: Viscous damping of the finger joints [N m s/rad] (gear train
            and the velocity feedback of the joint controllers). The default makes the fingers
            quasi-static, as the thesis' wire-driven hand is: damping, not link inertia, limits
            their speed (a constant torque of 0.05 N m turns a free joint at ~2.5 rad/s).
        damping_by_share: Scale finger ``i``'s joint damping by its ``k_theta_scale`` (thesis
            hand: 1, 1/2, 1/2), like its torque share (:func:`robot.strategies.base.
            normalised_torques_Nm`): the two fingers that together oppose one then move exactly
            as their mirror image does, instead of half as fast.
        armature_kgm2: Reflected rotor inertia of the finger joints [kg m^2].
        joint_range_deg: (lower, upper) limit of every finger joint [deg].
        max_joint_torque_Nm: Actuator torque saturation of the finger joints [N m].
        table_mu: Friction object-table.
        finger_table_mu: Friction finger link-table.
        palm_mu: Friction palm-object; ``None`` = ``column.mu``.
        contact_solref: (time constant [s], damping ratio) of every contact.
        contact_stiffness_N_per_mm: If given, finger-object contacts use this normal stiffness per
            contact point [N/mm] (direct solref, see :func:`direct_solref`); otherwise taken from
            ``column.kp_N_per_mm[2][2]`` when ``use_column_kp`` is set.
        use_column_kp: Use the column's K_P (zz entry) as the finger-object contact stiffness.
        impratio: Frictional-to-normal impedance ratio (elliptic cones).
        noslip_iterations: MuJoCo noslip solver iterations (0 = off).
        circle_sides: Number of prism sides that stand in for a circle (``circle_as == "prism"``).
        circle_as: ``"prism"`` or ``"cylinder"`` (MuJoCo cylinder primitive).
        hand_z0_mm: Initial height of the finger base joints [mm]; ``None`` = high enough that the
            fingers clear the object in any posture.
        palm_thickness_mm: Palm box thickness [mm].
        hand_kp_N_per_m: Stiffness of the hand-mount servo [N/m].
        table_kp_N_per_m: Stiffness of the table-slider servo [N/m].
    """

    timestep_s: float = 0.001
    link_mass_kg: float = 0.01
    joint_damping_Nms_per_rad: float = 0.02
    damping_by_share: bool = True
    armature_kgm2: float = 2e-4
    joint_range_deg: tuple[float, float] = (-60.0, 150.0)
    max_joint_torque_Nm: float = 0.5
    table_mu: float = 0.3
    finger_table_mu: float = 0.2
    palm_mu: float | None = None
    contact_solref: tuple[float, float] = (0.004, 1.0)
    contact_stiffness_N_per_mm: float | None = None
    use_column_kp: bool = False
    impratio: float = 10.0
    noslip_iterations: int = 0
    circle_sides: int = 48
    circle_as: str = "prism"
    hand_z0_mm: float | None = None
    palm_thickness_mm: float = 10.0
    hand_kp_N_per_m: float = 3000.0
    table_kp_N_per_m: float = 20000.0

    def __post_init__(self) -> None:
        positive = {
            "timestep_s": self.timestep_s,
            "link_mass_kg": self.link_mass_kg,
            "armature_kgm2": self.armature_kgm2,
            "max_joint_torque_Nm": self.max_joint_torque_Nm,
            "impratio": self.impratio,
            "palm_thickness_mm": self.palm_thickness_mm,
            "hand_kp_N_per_m": self.hand_kp_N_per_m,
            "table_kp_N_per_m": self.table_kp_N_per_m,
        }
        for name, value in positive.items():
            if value is None or not (math.isfinite(value) and value > 0):
                raise InvalidCommand(f"model option `{name}` must be positive, got {value!r}")
        for name, value in (
            ("joint_damping_Nms_per_rad", self.joint_damping_Nms_per_rad),
            ("table_mu", self.table_mu),
            ("finger_table_mu", self.finger_table_mu),
        ):
            if value is None or not (math.isfinite(value) and value >= 0):
                raise InvalidCommand(f"model option `{name}` must be >= 0, got {value!r}")
        if self.timestep_s > 0.005:
            raise InvalidCommand(f"`timestep_s` must be <= 0.005 s, got {self.timestep_s}")
        tc, zeta = self.contact_solref
        if not (tc >= 2 * self.timestep_s and zeta > 0):
            raise InvalidCommand(
                f"`contact_solref` time constant must be >= 2 timesteps ({2 * self.timestep_s} s) "
                f"and damping ratio > 0, got {self.contact_solref}"
            )
        lo, hi = self.joint_range_deg
        if not lo < hi:
            raise InvalidCommand(f"`joint_range_deg` must be (lower, upper), got {lo, hi}")
        if self.circle_as not in ("prism", "cylinder"):
            raise InvalidCommand(
                f"`circle_as` must be 'prism' or 'cylinder', got {self.circle_as!r}"
            )
        if not (isinstance(self.circle_sides, int) and self.circle_sides >= 8):
            raise InvalidCommand(
                f"`circle_sides` must be an integer >= 8, got {self.circle_sides!r}"
            )
        if self.noslip_iterations < 0:
            raise InvalidCommand(f"`noslip_iterations` must be >= 0, got {self.noslip_iterations}")
        stiff = self.contact_stiffness_N_per_mm
        if stiff is not None and not stiff > 0:
            raise InvalidCommand(f"`contact_stiffness_N_per_mm` must be positive, got {stiff}")


# --------------------------------------------------------------------------------------- names
def joint_name(finger: int, joint: int) -> str:
    return f"f{finger}_j{joint}"


def link_name(finger: int, joint: int) -> str:
    return f"f{finger}_l{joint}"


def palm_offset_mm(hand: Hand) -> float:
    """Distance from the finger base joints' plane down to the palm surface [mm]: 0, the palm
    surface contains the base joints (the convention of :mod:`transfer.success`)."""
    return 0.0


def default_hand_z0_mm(hand: Hand, column: Column) -> float:
    """A start height at which the fingers clear the object in any posture [mm]."""
    return column.h_object_mm + max(f.length_mm for f in hand.fingers) + hand.d_tip_mm + 5.0


def object_vertices_mm(column: Column, options: ModelOptions) -> np.ndarray | None:
    """(n, 2) section vertices (x, z) about the centroid [mm]; ``None`` for a cylinder primitive.

    A circle becomes a regular ``circle_sides``-gon whose vertices lie on the circle, rotated so
    that
    one face is at the bottom.
    """
    section = column.section
    if isinstance(section, Circle):
        if options.circle_as == "cylinder":
            return None
        n = options.circle_sides
        ang = -math.pi / 2 - math.pi / n + 2 * math.pi * np.arange(n) / n
        return section.diameter_mm / 2.0 * np.column_stack([np.cos(ang), np.sin(ang)])
    return np.asarray(section.vertices_mm(), dtype=float)


def object_bottom_mm(column: Column, options: ModelOptions) -> float:
    """Depth of the object's lowest point below its centroid [mm]."""
    v = object_vertices_mm(column, options)
    return column.section.bottom_offset_mm if v is None else float(-v[:, 1].min())


def direct_solref(
    stiffness_N_per_mm: float, m_eff_kg: float, d: float = 0.9
) -> tuple[float, float]:
    """Direct-form solref ``(-S, -D)`` giving a normal contact stiffness of ``stiffness_N_per_mm``
    per contact under constant impedance ``d``: ``K = S m_eff d / (1 - d)``; D for critical damping.
    """
    k_N_per_m = stiffness_N_per_mm * 1e3
    s = k_N_per_m * (1.0 - d) / (d * m_eff_kg)
    return (-s, -2.0 * math.sqrt(s))


# ----------------------------------------------------------------------------------------- MJCF
def _f(x: float) -> str:
    return f"{x:.9g}"


def _v(*xs: float) -> str:
    return " ".join(_f(x) for x in xs)


def build_mjcf(hand: Hand, column: Column, options: ModelOptions | None = None, /) -> str:
    """The MJCF text of the scene (see the module docstring for names and layout).

    Args:
        hand: Hand description.
        column: Object description (mu = ``column.mu`` on the finger-object pairs).
        options: Physical and numerical settings.

    Returns:
        MJCF XML string; loads with ``mujoco.MjModel.from_xml_string``.
    """
    opt = options or ModelOptions()
    mm = 1e-3
    r = hand.r_tip_mm * mm
    h = column.h_object_mm
    z0 = (opt.hand_z0_mm if opt.hand_z0_mm is not None else default_hand_z0_mm(hand, column)) * mm
    palm_mu = column.mu if opt.palm_mu is None else opt.palm_mu
    mu = column.mu
    half_len = column.length_mm / 2.0 * mm
    lo, hi = opt.joint_range_deg
    tc, zeta = opt.contact_solref
    solref = _v(tc, zeta)
    stiff = opt.contact_stiffness_N_per_mm
    if stiff is None and opt.use_column_kp and column.kp_matrix is not None:
        stiff = float(column.kp_matrix[2, 2])
    obj_solref, obj_solimp = solref, "0.9 0.95 0.001 0.5 2"
    if stiff is not None:
        obj_solref = _v(*direct_solref(stiff, column.mass_kg))
        obj_solimp = "0.9 0.9 0.001 0.5 2"
    tmax = opt.max_joint_torque_Nm

    verts = object_vertices_mm(column, opt)
    bottom = object_bottom_mm(column, opt) * mm
    asset, obj_geom = "", ""
    common = f'name="object" mass="{_f(column.mass_kg)}" rgba="0.85 0.55 0.2 1"'
    if verts is None:
        obj_geom = (
            f'<geom {common} type="cylinder" size="{_v(column.h_object_mm / 2 * mm, half_len)}" '
            f'euler="90 0 0"/>'
        )
    else:
        pts = []
        for y in (-half_len, half_len):
            for x, z in verts * mm:
                pts.extend((x, y, z))
        asset = f'<asset><mesh name="object_mesh" vertex="{_v(*pts)}"/></asset>'
        obj_geom = f'<geom {common} type="mesh" mesh="object_mesh"/>'

    palm_w, palm_d = hand.palm_width_mm * mm, hand.palm_depth_mm * mm
    palm_t = opt.palm_thickness_mm * mm
    palm_z = -palm_offset_mm(hand) * mm + palm_t / 2
    span = max(abs(f.base_x_mm) + f.length_mm for f in hand.fingers) * mm + 0.05

    fingers_xml = []
    actuators, equalities, sensors, pairs = [], [], [], []
    lock_solref = "0.004 1"
    for i, finger in enumerate(hand.fingers):
        xml = ""
        closing = ""
        damping = opt.joint_damping_Nms_per_rad * (
            finger.k_theta_scale if opt.damping_by_share else 1.0
        )
        for j, length in enumerate(finger.link_lengths_mm):
            jn, ln = joint_name(i, j), link_name(i, j)
            pos = (
                _v(finger.base_x_mm * mm, finger.base_y_mm * mm, 0)
                if j == 0
                else _v(finger.side * finger.link_lengths_mm[j - 1] * mm, 0, 0)
            )
            end = finger.side * length * mm
            xml += (
                f'<body name="{ln}" pos="{pos}" gravcomp="1">'
                f'<joint name="{jn}" type="hinge" axis="0 {finger.side} 0" range="{_v(lo, hi)}" '
                f'damping="{_f(damping)}" '
                f'armature="{_f(opt.armature_kgm2)}"/>'
                f'<geom name="{ln}" type="capsule" fromto="0 0 0 {_f(end)} 0 0" size="{_f(r)}" '
                f'mass="{_f(opt.link_mass_kg)}" rgba="0.3 0.4 0.7 1"/>'
            )
            closing += "</body>"
            actuators.append(
                f'<position name="{jn}_pos" joint="{jn}" kp="0" kv="0" '
                f'forcerange="{_v(-tmax, tmax)}"/>'
                f'<motor name="{jn}_mot" joint="{jn}" gear="1" forcerange="{_v(-tmax, tmax)}"/>'
            )
            equalities.append(
                f'<joint name="{jn}_lock" joint1="{jn}" polycoef="0 0 0 0 0" active="false" '
                f'solref="{lock_solref}"/>'
            )
            sensors.append(
                f'<jointpos name="{jn}_angle" joint="{jn}"/>'
                f'<jointactuatorfrc name="{jn}_torque" joint="{jn}"/>'
            )
            pairs.append(
                f'<pair geom1="{ln}" geom2="object" condim="3" '
                f'friction="{_v(mu, mu, 0.005, 1e-4, 1e-4)}" '
                f'solref="{obj_solref}" solimp="{obj_solimp}"/>'
                f'<pair geom1="{ln}" geom2="table" condim="3" '
                f'friction="{_v(opt.finger_table_mu, opt.finger_table_mu, 0.005, 1e-4, 1e-4)}" '
                f'solref="{solref}"/>'
            )
            if j >= 1:
                pairs.append(
                    f'<pair geom1="{ln}" geom2="palm" condim="3" '
                    f'friction="0.2 0.2 0.005 1e-4 1e-4" '
                    f'solref="{solref}"/>'
                )
        fingers_xml.append(xml + closing)

    pairs.append(
        f'<pair geom1="object" geom2="table" condim="3" '
        f'friction="{_v(opt.table_mu, opt.table_mu, 0.005, 1e-4, 1e-4)}" solref="{solref}"/>'
        f'<pair geom1="palm" geom2="object" condim="3" '
        f'friction="{_v(palm_mu, palm_mu, 0.005, 1e-4, 1e-4)}" solref="{solref}"/>'
        f'<pair geom1="palm" geom2="table" condim="3" friction="0.3 0.3 0.005 1e-4 1e-4" '
        f'solref="{solref}"/>'
    )
    sensors.append(
        '<jointpos name="hand_z" joint="hand_z"/><jointpos name="table_z" joint="table_z"/>'
        '<contact name="palm_contact" geom1="palm" geom2="object" data="found"/>'
        '<contact name="gt_object_table" geom1="object" geom2="table" data="found"/>'
        '<contact name="gt_object_hand" geom1="object" subtree2="hand" data="found"/>'
    )
    table_half = (span, max(half_len, palm_d / 2) + 0.05, 0.01)
    cam_dist = 3.0 * span
    return f"""<mujoco model="scalegrasp_{hand.name}_{column.shape}">
  <compiler angle="degree" autolimits="true"/>
  <option timestep="{_f(opt.timestep_s)}" integrator="implicitfast" solver="Newton" cone="elliptic"
          impratio="{_f(opt.impratio)}" iterations="100" ls_iterations="50"
          noslip_iterations="{opt.noslip_iterations}">
    <flag autoreset="disable"/>
  </option>
  <visual><global offwidth="640" offheight="480"/></visual>
  {asset}
  <worldbody>
    <light pos="0 -0.3 0.6" dir="0 0.4 -1" diffuse="0.8 0.8 0.8"/>
    <camera name="side" pos="{_v(0, -cam_dist, h * mm)}" xyaxes="1 0 0 0 0 1" fovy="45"/>
    <body name="table" gravcomp="1">
      <joint name="table_z" type="slide" axis="0 0 1" range="-0.2 0.2" damping="1"/>
      <geom name="table" type="box" size="{_v(*table_half)}" pos="0 0 -0.01" mass="1"
            rgba="0.7 0.7 0.7 1"/>
    </body>
    <body name="hand" pos="{_v(0, 0, z0)}" gravcomp="1">
      <joint name="hand_z" type="slide" axis="0 0 1" range="-0.5 0.5" damping="1"/>
      <geom name="palm" type="box" size="{_v(palm_w / 2, palm_d / 2, palm_t / 2)}"
            pos="{_v(0, 0, palm_z)}" mass="0.2" rgba="0.5 0.5 0.55 1"/>
      {"".join(fingers_xml)}
    </body>
    <body name="object" pos="{_v(0, 0, bottom)}">
      <freejoint name="object"/>
      {obj_geom}
    </body>
  </worldbody>
  <contact>{"".join(pairs)}</contact>
  <equality>{"".join(equalities)}</equality>
  <actuator>
    {"".join(actuators)}
    <position name="hand_z" joint="hand_z" kp="{_f(opt.hand_kp_N_per_m)}" dampratio="1"/>
    <position name="table_z" joint="table_z" kp="{_f(opt.table_kp_N_per_m)}" dampratio="1"/>
  </actuator>
  <sensor>{"".join(sensors)}</sensor>
</mujoco>
"""


def build_model(hand: Hand, column: Column, options: ModelOptions | None = None, /):  # noqa: ANN201
    """Compile the scene: returns a ``mujoco.MjModel``."""
    import mujoco

    return mujoco.MjModel.from_xml_string(build_mjcf(hand, column, options))
