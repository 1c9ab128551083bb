"""k_theta x delta_theta_p lift maps: the dissertation's statements (Sec. 4.2.4, Fig. 4.7, 4.9,
4.12) and the batched map against the literal per-cell path."""

import functools

import numpy as np
import pytest

from transfer import Circle, Column, Hand, InvalidObject, InvalidParameter, Rectangle
from transfer.liftmap import LiftMap, lift_cell, lift_map
from transfer.spcm import spcm_state, start_posture

HAND = Hand.thesis()
K = np.geomspace(0.2, 20.0, 40)
D = np.linspace(0.0, 40.0, 41)
COUPLED = np.array([[1.0, 0.5, 0.8], [0.5, 1.0, 0.5], [0.8, 0.5, 1.0]])


@functools.cache
def _map(alpha=5.0, h_mm=20.0, kp=100.0):
    kp_arg = COUPLED * float(kp[len("coupled") :]) if isinstance(kp, str) else kp
    return lift_map(HAND, Column(Circle(h_mm), alpha_deg=alpha), K, D, kp_N_per_mm=kp_arg)


def _contained(lm: LiftMap, h_mm: float) -> np.ndarray:
    """Sufficient cells clear of the boundary that the CSM does not lift.

    The rigid-contact sufficient condition ignores the contact compliance: in the CSM the compliant
    joint relaxes and pushes with ``J^t K_P J / (k_theta + J^t K_P J)`` of the rigid torque, which
    raises the CSM boundary by the factor ``1 + k_theta / (J^t K_P J)`` (about 0.2 % at K_P = 100
    N/mm and k_theta = 2 N m/rad). "Clear" = twice that plus 0.3 % (the alpha -> 0 limit).
    """
    st = spcm_state(HAND, Column(Circle(h_mm), alpha_deg=lm.alpha_deg), np.radians(D))
    jkj = 100.0 * np.sum(st.jac_mm[:, 0] ** 2, axis=-1)  # K_P = 100 I, finger 1 (k_theta_1 = k)
    margin = 0.003 + 2.0 * 1e3 * K[:, None] / jkj[None, :]
    clear = K[:, None] > (1.0 + margin) * lm.k_theta_star_Nm_per_rad[None, :]
    return lm.sufficient & clear & ~lm.csm


@pytest.mark.parametrize("alpha", [0.01, 5.0, 15.0, 30.0])
@pytest.mark.parametrize("h_mm", [12.0, 20.0, 30.0])
def test_statement_1_csm_region_contains_the_sufficient_region(alpha, h_mm):
    """Fig. 4.7(a): the CSM boundary is always below the sufficient one (up to the contact
    compliance the rigid sufficient condition ignores, see :func:`_contained`)."""
    lm = _map(alpha, h_mm)
    assert not _contained(lm, h_mm).any()
    if alpha >= 1.0:  # (at alpha -> 0 the two regions coincide up to boundary cells)
        assert lm.csm.sum() > lm.sufficient.sum()


def test_statement_2_boundaries_converge_as_alpha_goes_to_zero():
    lm = _map(0.01)
    assert lm.sufficient.sum() > 50
    differ = np.sum(lm.sufficient != lm.csm)
    assert differ <= 0.03 * lm.sufficient.sum()
    cols = np.isfinite(lm.k_theta_star_Nm_per_rad) & (lm.k_theta_star_Nm_per_rad < K[-1])
    ratio = lm.csm_boundary_Nm_per_rad()[cols] / lm.k_theta_star_Nm_per_rad[cols]
    step = K[1] / K[0]
    assert np.all((ratio > 1 / step) & (ratio < 1.01 * step))  # within one grid step
    # and the gap is larger for a larger friction angle
    wide = _map(15.0)
    assert np.sum(wide.csm & ~wide.sufficient) > 3 * np.sum(lm.csm & ~lm.sufficient)


def test_statement_3_region_grows_with_the_object_size():
    sizes = (10.0, 12.0, 16.0, 20.0, 24.0, 30.0)
    maps = [_map(5.0, h) for h in sizes]
    suff = [m.sufficient.sum() for m in maps]
    csm = [m.csm.sum() for m in maps]
    assert suff[-1] > suff[-2] > suff[-3] > suff[-4] > 0  # H = 16 ... 30 mm
    assert all(a <= b for a, b in zip(suff, suff[1:], strict=False))
    assert all(a < b for a, b in zip(csm, csm[1:], strict=False))
    for small, large in zip(maps, maps[1:], strict=False):
        assert not (small.sufficient & ~large.sufficient).any()  # nested
        outside = np.sum(small.csm & ~large.csm)
        assert outside <= 0.05 * max(small.csm.sum(), 1)  # nearly nested (boundary cells)


def test_statement_4_large_friction_no_sufficient_region_but_a_large_csm_region():
    lm = _map(30.0)
    assert not lm.sufficient.any()
    assert np.all(np.isinf(lm.k_theta_star_Nm_per_rad))
    assert lm.csm.sum() > 0.25 * lm.csm.size
    assert lm.csm.sum() > 2 * _map(5.0).sufficient.sum()


def test_statement_5_contact_stiffness_changes_the_region():
    base = _map(5.0, 20.0, 100.0)
    areas = {kp: _map(5.0, 20.0, kp).csm.sum() for kp in (10.0, 1.0, 0.5, 0.1)}
    for kp in (1.0, 0.5, 0.1):
        assert np.any(_map(5.0, 20.0, kp).csm != base.csm)
    assert base.csm.sum() >= areas[10.0] > areas[1.0] > areas[0.5] > areas[0.1]
    # a very soft object cannot be lifted at all: the push is limited by K_P x penetration, so
    # the rigid-contact sufficient region is no longer inside the CSM region
    assert areas[0.1] == 0 and base.sufficient.any()
    for kp in ("coupled1", "coupled0.5"):
        coupled = _map(5.0, 20.0, kp)
        assert np.any(coupled.csm != base.csm)
        assert np.array_equal(coupled.sufficient, base.sufficient)  # rigid: K_P-independent
    assert np.any(_map(5.0, 20.0, "coupled1").csm != _map(5.0, 20.0, 1.0).csm)


def test_batched_map_equals_the_literal_per_cell_path():
    column = Column(Circle(20.0), alpha_deg=5.0)
    k, d = np.geomspace(0.5, 15.0, 7), np.array([2.0, 8.0, 14.0, 22.0, 30.0])
    lm = lift_map(HAND, column, k, d)
    posture = start_posture(HAND, column)
    for i, kk in enumerate(k):
        for j, dd in enumerate(d):
            assert lift_cell(HAND, column, kk, dd, posture=posture) == (
                lm.sufficient[i, j],
                lm.csm[i, j],
            )


def test_to_frame_and_container():
    lm = _map(5.0)
    frame = lm.to_frame()
    assert list(frame.columns) == ["k_theta_Nm_per_rad", "delta_theta_p_deg", "sufficient", "csm"]
    assert len(frame) == K.size * D.size
    assert set(frame["sufficient"].unique()) <= {0, 1} and frame["csm"].sum() == lm.csm.sum()
    row = frame.iloc[D.size + 3]
    assert row["k_theta_Nm_per_rad"] == K[1] and row["delta_theta_p_deg"] == D[3]
    assert row["csm"] == int(lm.csm[1, 3])
    with pytest.raises(ValueError):
        lm.csm[0, 0] = True  # read-only
    assert lm.kp_N_per_mm == ((100.0, 0.0, 0.0), (0.0, 100.0, 0.0), (0.0, 0.0, 100.0))


def test_errors():
    column = Column(Circle(20.0), alpha_deg=5.0)
    with pytest.raises(InvalidParameter, match="k_theta_Nm_per_rad"):
        lift_map(HAND, column, np.array([0.0, 1.0]), D)
    with pytest.raises(InvalidParameter, match="kp_N_per_mm"):
        lift_map(HAND, column, K, D, kp_N_per_mm=-np.eye(3))
    with pytest.raises(InvalidObject):
        lift_map(HAND, Column(Rectangle(20.0, 20.0), alpha_deg=5.0), K, D)
