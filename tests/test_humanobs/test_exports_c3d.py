"""C3D export read back with ezc3d (an independent reader)."""

from __future__ import annotations

import sys

import numpy as np
import pytest

from humanobs.exceptions import HumanobsError
from humanobs.exports import write_c3d

from _exports_data import FPS, HIDDEN, N_FRAMES, NAMES, angle_b, kinematics_frame, markers_frame
from _exports_data import mm as truth_mm

ezc3d = pytest.importorskip("ezc3d")


@pytest.fixture(scope="module")
def c3d(tmp_path_factory: pytest.TempPathFactory):
    path = tmp_path_factory.mktemp("c3d") / "t.c3d"
    write_c3d(path, markers_frame(), kinematics_frame(), fps=FPS)
    return ezc3d.c3d(str(path))


def test_labels_rate_units_and_angle_group(c3d) -> None:
    point = c3d["parameters"]["POINT"]
    assert list(point["LABELS"]["value"]) == [*NAMES, "theta_1", "theta_B_deg"]
    assert list(point["ANGLES"]["value"]) == ["theta_1", "theta_B_deg"]
    assert list(point["ANGLE_UNITS"]["value"]) == ["deg"]
    assert list(point["UNITS"]["value"]) == ["mm"]
    assert float(point["RATE"]["value"][0]) == FPS
    assert c3d["header"]["points"]["frame_rate"] == FPS
    assert c3d["data"]["points"].shape == (4, len(NAMES) + 2, N_FRAMES)


def test_marker_points_in_table_mm_with_z0_and_residual_minus1_where_hidden(c3d) -> None:
    pts = c3d["data"]["points"]
    res = c3d["data"]["meta_points"]["residuals"][0]
    for f in range(N_FRAMES):
        for j, m in enumerate(NAMES):
            if (f, m) in HIDDEN:
                assert res[j, f] == -1
                assert np.isnan(pts[:3, j, f]).all()
            else:
                assert res[j, f] >= 0
                np.testing.assert_allclose(pts[:2, j, f], truth_mm(f, j), atol=1e-4)
                assert pts[2, j, f] == 0.0


def test_angles_in_x_in_degrees_residual_minus1_where_nan(c3d) -> None:
    pts = c3d["data"]["points"]
    res = c3d["data"]["meta_points"]["residuals"][0]
    k1, kb = len(NAMES), len(NAMES) + 1
    np.testing.assert_allclose(pts[0, k1], 5.0 + np.arange(N_FRAMES), atol=1e-4)
    for f in range(N_FRAMES):
        if np.isnan(angle_b(f)):
            assert res[kb, f] == -1 and np.isnan(pts[0, kb, f])
        else:
            assert pts[0, kb, f] == pytest.approx(angle_b(f), abs=1e-4)
            assert pts[1, kb, f] == 0.0 and pts[2, kb, f] == 0.0


def test_missing_ezc3d_names_the_install_command(tmp_path, monkeypatch) -> None:
    monkeypatch.setitem(sys.modules, "ezc3d", None)
    with pytest.raises(HumanobsError, match=r"pip install 'scalegrasp\[formats\]'"):
        write_c3d(tmp_path / "t.c3d", markers_frame(), kinematics_frame(), fps=FPS)
    assert not (tmp_path / "t.c3d").exists()


def test_bad_inputs_are_user_errors(tmp_path) -> None:
    with pytest.raises(HumanobsError, match="fps"):
        write_c3d(tmp_path / "t.c3d", markers_frame(), kinematics_frame(), fps=0)
    with pytest.raises(HumanobsError, match="tip_x_mm"):
        write_c3d(tmp_path / "t.c3d", markers_frame(),
                  kinematics_frame().drop(columns=["tip_x_mm"]), fps=FPS)
    assert not list(tmp_path.iterdir())


def test_reimported_export_has_the_markers_not_the_angle_points(tmp_path) -> None:
    """Our own reader takes the exported markers back, in the table frame, without the ANGLES."""
    from humanobs.formats import Projection, read_markers

    path = tmp_path / "t.c3d"
    write_c3d(path, markers_frame(), kinematics_frame(), fps=FPS)
    # The export is the table frame with z = 0: table x is lab x, table y is lab y.
    back = read_markers(path, projection=Projection(x_axis=(1, 0, 0), y_axis=(0, 1, 0)))
    assert back.names == tuple(NAMES)
    assert back.fps == FPS
    assert back.xy.shape == (N_FRAMES, len(NAMES), 2)
