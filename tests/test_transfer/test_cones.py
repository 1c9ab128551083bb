"""Friction cones: L-faced polyhedral approximation (Fig. 4.2) and boundary projection (eq.
4.31)."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from transfer import InvalidParameter
from transfer.cones import (
    boundary_direction,
    boundary_projector,
    in_cone,
    span_vectors,
    tangent_frame,
)

N = np.array([0.6, 0.0, 0.8])


def test_tangent_frame_is_orthonormal():
    n = np.array([[0.6, 0.0, 0.8], [0.0, 1.0, 0.0], [0.0, 0.0, -1.0]])
    t1, t2 = tangent_frame(n)
    for a, b in ((n, t1), (n, t2), (t1, t2)):
        np.testing.assert_allclose(np.sum(a * b, -1), 0.0, atol=1e-12)
    np.testing.assert_allclose(np.linalg.norm(t1, axis=-1), 1.0)
    np.testing.assert_allclose(np.linalg.det(np.stack([t1, t2, n], -1)), 1.0)


@pytest.mark.parametrize("n_faces", [3, 4, 8, 17])
def test_span_vectors_lie_on_the_cone(n_faces):
    alpha = math.radians(20.0)
    v = span_vectors(N, alpha, n_faces)
    assert v.shape == (n_faces, 3)
    np.testing.assert_allclose(np.linalg.norm(v, axis=-1), 1.0)
    np.testing.assert_allclose(v @ N, math.cos(alpha))
    assert in_cone(v, np.broadcast_to(N, v.shape), alpha).all()


def _inscribed_half_angle(alpha, n_faces, azimuth):
    """Largest angle from the axis, at the given azimuth, still inside the polyhedral cone."""
    v = span_vectors(N, alpha, n_faces)
    faces = np.cross(v, np.roll(v, -1, axis=0))  # inward normals of the faces
    t1, t2 = tangent_frame(N)
    lo, hi = 0.0, math.pi / 2
    for _ in range(60):
        mid = (lo + hi) / 2
        d = math.cos(mid) * N + math.sin(mid) * (math.cos(azimuth) * t1 + math.sin(azimuth) * t2)
        lo, hi = (mid, hi) if np.all(faces @ d >= 0) else (lo, mid)
    return lo


def test_polyhedral_cone_approaches_the_circular_cone():
    alpha = math.radians(30.0)
    previous = 0.0
    for n_faces in (4, 8, 16, 64, 256):
        # the worst azimuth is half-way between two ridges
        worst = _inscribed_half_angle(alpha, n_faces, math.pi / n_faces)
        assert worst == pytest.approx(math.atan(math.tan(alpha) * math.cos(math.pi / n_faces)))
        assert _inscribed_half_angle(alpha, n_faces, 0.0) == pytest.approx(alpha)  # on a ridge
        assert worst > previous
        previous = worst
    assert alpha - previous < 1e-4


def test_frictionless_limit_collapses_to_the_normal():
    v = span_vectors(N, 0.0, 8)
    np.testing.assert_allclose(v, np.broadcast_to(N, v.shape))
    np.testing.assert_allclose(boundary_direction(np.array([1.0, 0.3, 0.2]), N, 0.0), N)


def test_in_cone():
    alpha = math.radians(10.0)
    assert in_cone(N, N, alpha)
    assert in_cone(np.zeros(3), N, alpha)  # no force: trivially admissible
    assert not in_cone(-N, N, alpha)
    t1, _ = tangent_frame(N)
    inside = math.cos(math.radians(9.9)) * N + math.sin(math.radians(9.9)) * t1
    outside = math.cos(math.radians(10.1)) * N + math.sin(math.radians(10.1)) * t1
    assert in_cone(3.0 * inside, N, alpha) and not in_cone(3.0 * outside, N, alpha)


@settings(max_examples=60, deadline=None)
@given(
    f=st.lists(st.floats(-5, 5), min_size=3, max_size=3),
    alpha_deg=st.floats(1.0, 60.0),
)
def test_boundary_direction_is_the_nearest_boundary_ray(f, alpha_deg):
    f = np.array(f)
    alpha = math.radians(alpha_deg)
    ft = f - (f @ N) * N
    if np.linalg.norm(ft) < 1e-6:
        return
    e = boundary_direction(f, N, alpha)
    assert np.linalg.norm(e) == pytest.approx(1.0)
    assert e @ N == pytest.approx(math.cos(alpha))  # on the boundary (eq. 4.31)
    rays = span_vectors(N, alpha, 720)
    assert e @ f >= np.max(rays @ f) - 1e-9 * np.linalg.norm(f)  # the closest ray to f
    u = boundary_projector(f, N, alpha)
    np.testing.assert_allclose(u @ u, u, atol=1e-12)
    assert np.linalg.matrix_rank(u) == 1


def test_bad_parameters():
    with pytest.raises(InvalidParameter, match="n_faces"):
        span_vectors(N, 0.1, 2)
    with pytest.raises(InvalidParameter, match="friction angle"):
        span_vectors(N, math.radians(95.0), 8)
