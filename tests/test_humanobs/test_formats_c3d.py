"""C3D reader on the real pyomeca / Kinetics Toolkit files, against ezc3d's raw arrays."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from humanobs.exceptions import HumanobsError
from humanobs.formats import Projection, read_markers
from humanobs.formats.projection import fit_plane_axes, project

from _formats_data import C3DS, REAL, SHARED

ezc3d = pytest.importorskip("ezc3d")

# the lab's up axis of each recording (OptiTrack is y-up)
UP = {"markers_points.c3d": "z", "walkingOptiTrack.c3d": "y", "sample_static.c3d": "z"}


@pytest.mark.parametrize("path", C3DS, ids=lambda p: p.name)
def test_every_real_c3d_matches_ezc3d(path: Path) -> None:
    m = read_markers(path, projection=Projection(up_axis=UP[path.name]))
    c = ezc3d.c3d(str(path))
    raw = np.transpose(c["data"]["points"][:3], (2, 1, 0))
    resid = c["data"]["meta_points"]["residuals"][0].T
    scale = {"mm": 1.0, "m": 1000.0}[c["parameters"]["POINT"]["UNITS"]["value"][0]]
    missing = (resid < 0) | np.isnan(raw).any(axis=2)
    assert m.names == tuple(c["parameters"]["POINT"]["LABELS"]["value"])
    assert m.fps == pytest.approx(c["parameters"]["POINT"]["RATE"]["value"][0])
    np.testing.assert_allclose(m.time_s, np.arange(raw.shape[0]) / m.fps)
    np.testing.assert_array_equal(m.visible, ~missing)
    np.testing.assert_allclose(m.xyz_mm[~missing], raw[~missing] * scale)
    assert np.isnan(m.xy[missing]).all() and np.isnan(m.xyz_mm[missing]).all()
    np.testing.assert_array_equal(m.likelihood, (~missing).astype(float))
    # the table coordinates are the projection on the fitted plane of the same points
    x, y, _ = fit_plane_axes(raw * scale, up_axis=UP[path.name])
    np.testing.assert_allclose(m.xy[~missing], project(raw * scale, x, y)[~missing])
    assert m.units == "mm" and m.source == "c3d"
    frame = m.to_frame()
    assert frame["x_px"].isna().all() and {"x_mm", "y_mm", "likelihood"} <= set(frame.columns)


def test_real_c3ds_have_missing_samples_and_metres() -> None:
    # negative residuals in the OptiTrack file, NaN gaps in the static file (stored in metres)
    walk = read_markers(REAL / "kineticstoolkit/walkingOptiTrack.c3d",
                        projection=Projection(up_axis="y"))
    assert (~walk.visible).sum() == 2996
    static = read_markers(REAL / "kineticstoolkit/sample_static.c3d")
    assert static.fps == pytest.approx(69.9, abs=1e-4)
    assert 100 < np.nanmax(np.abs(static.xyz_mm)) < 5000  # metres became millimetres


def test_trimmed_pyomeca_copy_equals_the_original() -> None:
    original = SHARED / "pyomeca/markers_analogs.c3d"
    if not original.is_file():
        pytest.skip("the untrimmed original is only in /work/shared/realdata")
    a = read_markers(original)
    b = read_markers(REAL / "pyomeca/markers_points.c3d")
    assert a.names == b.names and a.fps == b.fps
    np.testing.assert_array_equal(a.xyz_mm, b.xyz_mm)


def test_all_zero_samples_are_missing(tmp_path: Path) -> None:
    c = ezc3d.c3d()
    c["parameters"]["POINT"]["RATE"]["value"] = [200.0]
    c["parameters"]["POINT"]["LABELS"]["value"] = ["wrist", "index_tip", "thumb_tip"]
    pts = np.ones((4, 3, 5))
    pts[:3] = np.random.default_rng(0).uniform(10, 100, (3, 3, 5))
    pts[:3, 1, 2] = 0.0  # a system's "missing" zeros
    c["data"]["points"] = pts
    c.write(str(tmp_path / "zeros.c3d"))
    m = read_markers(tmp_path / "zeros.c3d", aliases={"tip": "index_tip", "w": "wrist"})
    assert m.names == ("tip", "w") and m.fps == 200.0
    np.testing.assert_array_equal(m.visible[:, 0], [True, True, False, True, True])
    np.testing.assert_allclose(m.xyz_mm[0, 1], pts[:3, 0, 0], rtol=1e-6)


def test_bad_c3d_names_the_file(tmp_path: Path) -> None:
    bad = tmp_path / "truncated.c3d"
    bad.write_bytes((REAL / "kineticstoolkit/walkingOptiTrack.c3d").read_bytes()[:700])
    with pytest.raises(HumanobsError, match=r"truncated.c3d: cannot read as C3D"):
        read_markers(bad)
    with pytest.raises(HumanobsError, match=r"OptiTrack.c3d: .*perpendicular to the up axis"):
        read_markers(REAL / "kineticstoolkit/walkingOptiTrack.c3d")  # y-up lab, default z
    with pytest.raises(HumanobsError, match=r"sample_static.c3d: individual applies"):
        read_markers(REAL / "kineticstoolkit/sample_static.c3d", individual="a")
