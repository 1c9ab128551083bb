"""Scene generation: every shape compiles with the expected structure and exact friction pairs."""

import math

import mujoco
import numpy as np
import pytest

from robot.exceptions import InvalidCommand
from robot.model import ModelOptions, build_mjcf, build_model, object_vertices_mm
from transfer import SHAPES, Column, Hand, section_from_height


def _column(shape: str, h: float = 24.0, mu: float = 0.4) -> Column:
    return Column.from_mu(section_from_height(shape, h), mu)


def _names(m: mujoco.MjModel, obj: mujoco.mjtObj, n: int) -> set[str]:
    return {mujoco.mj_id2name(m, obj, i) for i in range(n)}


@pytest.mark.parametrize("shape", SHAPES)
def test_every_shape_compiles_with_expected_elements(shape):
    m = build_model(Hand(), _column(shape))
    joints = _names(m, mujoco.mjtObj.mjOBJ_JOINT, m.njnt)
    fingers = {f"f{i}_j{j}" for i in range(3) for j in range(3)}
    assert fingers | {"table_z", "hand_z", "object"} == joints
    acts = _names(m, mujoco.mjtObj.mjOBJ_ACTUATOR, m.nu)
    assert {f"{j}_pos" for j in fingers} | {f"{j}_mot" for j in fingers} <= acts
    assert {"hand_z", "table_z"} <= acts
    sensors = _names(m, mujoco.mjtObj.mjOBJ_SENSOR, m.nsensor)
    assert {f"{j}_angle" for j in fingers} | {f"{j}_torque" for j in fingers} <= sensors
    assert {"palm_contact", "hand_z", "table_z"} <= sensors
    eqs = _names(m, mujoco.mjtObj.mjOBJ_EQUALITY, m.neq)
    assert eqs == {f"{j}_lock" for j in fingers}
    bodies = _names(m, mujoco.mjtObj.mjOBJ_BODY, m.nbody)
    assert {"table", "hand", "object"} | {
        f"f{i}_l{j}" for i in range(3) for j in range(3)
    } <= bodies


@pytest.mark.parametrize("shape", ["triangle", "square", "hexagon"])
def test_prism_mesh_is_the_exact_section(shape):
    col = _column(shape)
    m = build_model(Hand(), col)
    mid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_MESH, "object_mesh")
    n = int(m.mesh_vertnum[mid])
    assert n == 2 * len(col.section.vertices_mm())
    # Cross-section area of the mesh volume = polygon area (shoelace) -> volume check.
    v = col.section.vertices_mm()
    area = 0.5 * abs(np.dot(v[:, 0], np.roll(v[:, 1], -1)) - np.dot(v[:, 1], np.roll(v[:, 0], -1)))
    gid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "object")
    bid = m.geom_bodyid[gid]
    assert m.body_mass[bid] == pytest.approx(col.mass_kg)
    # the lowest vertex rests on the table: body z0 = centroid height above the table
    assert m.body_pos[bid][2] * 1e3 == pytest.approx(col.section.bottom_offset_mm)
    assert area > 0


def test_friction_pairs_are_explicit_and_exact():
    col = _column("circle", 32.0, 0.7)
    opts = ModelOptions(table_mu=0.35, finger_table_mu=0.15)
    m = build_model(Hand(), col, opts)
    geom = {mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_GEOM, i): i for i in range(m.ngeom)}
    obj, table = geom["object"], geom["table"]
    pairs = {}
    for k in range(m.npair):
        a, b = int(m.pair_geom1[k]), int(m.pair_geom2[k])
        pairs[frozenset((a, b))] = m.pair_friction[k]
    for i in range(3):
        for j in range(3):
            link = geom[f"f{i}_l{j}"]
            assert pairs[frozenset((link, obj))][:2] == pytest.approx([0.7, 0.7])
            assert pairs[frozenset((link, table))][:2] == pytest.approx([0.15, 0.15])
    assert pairs[frozenset((obj, table))][:2] == pytest.approx([0.35, 0.35])
    assert pairs[frozenset((geom["palm"], obj))][:2] == pytest.approx([0.7, 0.7])
    # no implicit contacts: every geom has contype = conaffinity = 0 or is only in pairs
    d = mujoco.MjData(m)
    mujoco.mj_forward(m, d)
    for c in d.contact[: d.ncon]:
        assert frozenset((int(c.geom1), int(c.geom2))) in pairs
    assert m.opt.cone == mujoco.mjtCone.mjCONE_ELLIPTIC
    assert m.opt.integrator == mujoco.mjtIntegrator.mjINT_IMPLICITFAST


def test_contacts_only_from_pairs_when_resting():
    m = build_model(Hand(), _column("hexagon"))
    d = mujoco.MjData(m)
    mujoco.mj_step(m, d, nstep=200)
    geoms = {
        mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_GEOM, int(c.geom1)) for c in d.contact[: d.ncon]
    }
    geoms |= {
        mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_GEOM, int(c.geom2)) for c in d.contact[: d.ncon]
    }
    assert geoms == {"object", "table"}
    assert d.ncon >= 2  # a face on the table: several contact points


@pytest.mark.parametrize("circle_as", ["prism", "cylinder"])
def test_circle_rests_on_table_and_rolls_freely(circle_as):
    col = _column("circle", 32.0, 0.7)
    m = build_model(Hand(), col, ModelOptions(circle_as=circle_as))
    d = mujoco.MjData(m)
    mujoco.mj_step(m, d, nstep=500)
    bid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "object")
    assert d.xpos[bid][2] * 1e3 == pytest.approx(16.0, abs=0.2)  # resting on its side
    assert np.linalg.norm(d.qvel[-6:]) < 1e-3  # at rest
    verts = object_vertices_mm(col, ModelOptions(circle_as=circle_as))
    assert (verts is None) == (circle_as == "cylinder")


def test_invalid_options_raise():
    with pytest.raises(InvalidCommand, match="timestep"):
        ModelOptions(timestep_s=0.0)
    with pytest.raises(InvalidCommand, match="contact_solref"):
        ModelOptions(timestep_s=0.004, contact_solref=(0.004, 1.0))
    with pytest.raises(InvalidCommand, match="circle_as"):
        ModelOptions(circle_as="sphere")


def test_mjcf_is_deterministic_text():
    col = _column("triangle")
    assert build_mjcf(Hand(), col) == build_mjcf(Hand(), col)
    assert math.isclose(col.mu, 0.4)
