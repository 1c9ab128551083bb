"""Projection of lab-frame points onto the table plane: analytic cases and sign conventions."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from humanobs.exceptions import HumanobsError
from humanobs.formats import Projection, read_markers
from humanobs.formats.projection import axes_from_vectors, fit_plane_axes, project


def _rotation(axis: np.ndarray, angle_rad: float) -> np.ndarray:
    axis = axis / np.linalg.norm(axis)
    k = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return np.eye(3) + np.sin(angle_rad) * k + (1 - np.cos(angle_rad)) * k @ k


def test_lab_xz_plane_gives_x_along_lab_x_and_y_up() -> None:
    rng = np.random.default_rng(1)
    pts = np.column_stack([rng.uniform(-100, 100, 50), np.full(50, 7.0), rng.uniform(0, 200, 50)])
    x, y, n = fit_plane_axes(pts)
    np.testing.assert_allclose(x, [1, 0, 0], atol=1e-12)
    np.testing.assert_allclose(y, [0, 0, 1], atol=1e-12)
    np.testing.assert_allclose(n, [0, -1, 0], atol=1e-12)  # (x, y, n) right-handed
    np.testing.assert_allclose(project(pts, x, y), pts[:, [0, 2]], atol=1e-9)


def test_lab_yz_plane_sign_rule_falls_back_to_lab_y() -> None:
    pts = np.array([[3.0, 0, 0], [3.0, 10, 0], [3.0, 0, 10], [3.0, 5, 5]])
    x, y, _ = fit_plane_axes(pts)
    np.testing.assert_allclose(x, [0, 1, 0], atol=1e-12)  # x is perpendicular to lab X
    np.testing.assert_allclose(y, [0, 0, 1], atol=1e-12)


@pytest.mark.parametrize("tilt_deg", [0.0, 20.0, 45.0])
def test_tilted_plane_recovers_in_plane_distances_and_up(tilt_deg: float) -> None:
    # plane through the lab X axis, tilted about X by tilt_deg: up in the plane is (0, -s, c)
    rng = np.random.default_rng(2)
    uv = rng.uniform(-80, 80, (200, 2))
    t = np.deg2rad(tilt_deg)
    e1, e2 = np.array([1.0, 0, 0]), np.array([0.0, -np.sin(t), np.cos(t)])
    offset = np.array([10.0, 20.0, 30.0])
    pts = offset + uv[:, :1] * e1 + uv[:, 1:] * e2
    pts += rng.normal(0, 1e-3, (200, 1)) * np.cross(e1, e2)  # tiny noise off the plane
    x, y, n = fit_plane_axes(pts)
    np.testing.assert_allclose(x, e1, atol=1e-4)
    np.testing.assert_allclose(y, e2, atol=1e-4)
    np.testing.assert_allclose(np.cross(x, y), n, atol=1e-12)
    xy = project(pts, x, y)
    np.testing.assert_allclose(xy - xy.mean(0), uv - uv.mean(0), atol=1e-2)
    np.testing.assert_allclose(xy[:, 1] - uv[:, 1], offset @ e2, atol=1e-2)


def test_fit_is_rotation_equivariant_about_the_up_axis() -> None:
    rng = np.random.default_rng(4)
    pts = np.column_stack(
        [rng.uniform(0, 100, 60), rng.normal(0, 0.01, 60), rng.uniform(0, 90, 60)]
    )
    rot = _rotation(np.array([0, 0, 1.0]), np.deg2rad(30))
    x0, y0, _ = fit_plane_axes(pts)
    x1, y1, _ = fit_plane_axes(pts @ rot.T)
    np.testing.assert_allclose(x1, rot @ x0, atol=1e-9)
    np.testing.assert_allclose(y1, rot @ y0, atol=1e-9)
    np.testing.assert_allclose(y0, [0, 0, 1], atol=1e-3)
    np.testing.assert_allclose(project(pts @ rot.T, x1, y1), project(pts, x0, y0), atol=1e-6)


def test_given_axes_are_normalised_and_checked() -> None:
    x, y, n = axes_from_vectors((2, 0, 0), (0, 0, 5))
    np.testing.assert_allclose([x, y, n], [[1, 0, 0], [0, 0, 1], [0, -1, 0]])
    with pytest.raises(HumanobsError, match="perpendicular.*deg apart"):
        axes_from_vectors((1, 0, 0), (1, 0, 1))
    with pytest.raises(HumanobsError, match="both x_axis and y_axis"):
        Projection(x_axis=(1, 0, 0))
    with pytest.raises(HumanobsError, match="up_axis must be one of"):
        Projection(up_axis="w")


def test_degenerate_fits_are_errors() -> None:
    with pytest.raises(HumanobsError, match="on a line"):
        fit_plane_axes(np.array([[0, 0, 0], [1, 1, 1], [2, 2, 2.0]]))
    with pytest.raises(HumanobsError, match="at least 3"):
        fit_plane_axes(np.array([[0, 0, 0], [np.nan, 1, 1], [2, 2, 2.0]]))
    with pytest.raises(HumanobsError, match="perpendicular to the up axis 'z'"):
        fit_plane_axes(np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0.0], [1, 1, 0]]))


def test_fit_markers_choose_the_plane(tmp_path: Path) -> None:
    # hand markers in the lab XZ plane, an object marker far off it: fitting only the hand
    path = tmp_path / "t.trc"
    path.write_text(
        "PathFileType\t4\t(X/Y/Z)\tt.trc\nDataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\n"
        "100\t100\t2\t4\tmm\nFrame#\tTime\ta\t\t\tb\t\t\tc\t\t\tobj\t\t\n"
        "\t\tX1\tY1\tZ1\tX2\tY2\tZ2\tX3\tY3\tZ3\tX4\tY4\tZ4\n\n"
        "1\t0\t0\t5\t0\t10\t5\t0\t0\t5\t10\t50\t300\t20\n"
        "2\t0.01\t1\t5\t1\t11\t5\t1\t1\t5\t11\t50\t310\t20\n"
    )
    m = read_markers(path, projection=Projection(fit_markers=("a", "b", "c")))
    np.testing.assert_allclose(m.xy[0, :3], [[0, 0], [10, 0], [0, 10]], atol=1e-9)
    with pytest.raises(HumanobsError, match=r"t.trc: projection: fit_markers \['z'\]"):
        read_markers(path, projection=Projection(fit_markers=("z",)))
