"""TRC reader: the real (comma-separated, non-standard) pyomeca file and OpenSim-written TRC."""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np
import pytest

from humanobs.exceptions import HumanobsError
from humanobs.formats import Projection, read_markers

from _formats_data import REAL

PYOMECA = REAL / "pyomeca/markers.trc"
TABLE_XZ = Projection(x_axis=(1.0, 0.0, 0.0), y_axis=(0.0, 0.0, 1.0))


@pytest.mark.filterwarnings("ignore:.*NumFrames")
def test_real_comma_separated_trc_is_read_knowingly() -> None:
    with pytest.warns(UserWarning, match=r"markers.trc: comma-separated TRC \(non-standard"):
        m = read_markers(PYOMECA, projection=TABLE_XZ)
    rows = list(csv.reader(PYOMECA.open()))
    names = [c for c in rows[3][2:] if c]
    data = np.array([[float(c) for c in r[:155]] for r in rows[6:] if r and r[0]])
    assert m.names == tuple(names) and len(names) == 51
    assert m.fps == 100.0 and m.source == "trc" and m.units == "mm"
    np.testing.assert_array_equal(m.frame, data[:, 0].astype(int))
    np.testing.assert_allclose(m.time_s, data[:, 1])
    xyz = data[:, 2:].reshape(len(data), 51, 3)
    np.testing.assert_allclose(m.xyz_mm, xyz)
    np.testing.assert_allclose(m.xy, xyz[:, :, [0, 2]])  # given axes: table x = lab X, y = lab Z
    assert m.visible.all()


@pytest.mark.filterwarnings("ignore:.*comma-separated")
def test_real_trc_header_numframes_disagreement_warns() -> None:
    # the file says NumFrames 652 but holds 93 rows: read what is there, say so
    with pytest.warns(UserWarning, match=r"NumFrames is 652 but the file has 93 data rows"):
        m = read_markers(PYOMECA)
    assert m.xy.shape == (93, 51, 2)


def _opensim_trc(path: Path, units: str) -> np.ndarray:
    """Write a TRC with OpenSim's TRCFileAdapter; returns the (T, 2, 3) values written."""
    osim = pytest.importorskip("opensim")
    rng = np.random.default_rng(3)
    values = rng.uniform(-0.5, 1.5, (6, 2, 3))
    values[2, 1] = np.nan  # a gap
    table = osim.TimeSeriesTableVec3()
    table.setColumnLabels(["Finger1", "Hand"])
    for t, row in enumerate(values):
        table.appendRow(t / 120.0, osim.RowVectorVec3([osim.Vec3(*v) for v in row]))
    for key, value in (("DataRate", "120"), ("CameraRate", "120"), ("Units", units)):
        table.addTableMetaDataString(key, value)
    osim.TRCFileAdapter().write(table, str(path))
    return values


def test_opensim_written_trc_round_trip(tmp_path: Path) -> None:
    path = tmp_path / "trial.trc"
    values = _opensim_trc(path, "m")
    import opensim as osim

    back = osim.TimeSeriesTableVec3(str(path))  # OpenSim itself accepts the file
    assert back.getNumRows() == 6
    m = read_markers(path, aliases={"index_tip": "Finger1", "wrist": "Hand"}, projection=TABLE_XZ)
    assert m.names == ("index_tip", "wrist") and m.fps == 120.0
    np.testing.assert_array_equal(m.frame, np.arange(1, 7))
    np.testing.assert_allclose(m.time_s, np.arange(6) / 120.0, atol=1e-9)
    np.testing.assert_allclose(m.xyz_mm, values * 1000.0, rtol=1e-5, equal_nan=True)  # m -> mm
    assert not m.visible[2, 1] and m.visible.sum() == 11
    assert m.likelihood[2, 1] == 0.0 and m.likelihood[0, 0] == 1.0


def test_empty_and_zero_cells_are_missing(tmp_path: Path) -> None:
    path = tmp_path / "gaps.trc"
    header = ("PathFileType\t4\t(X/Y/Z)\tgaps.trc\n"
              "DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\n100\t100\t3\t2\tmm\n"
              "Frame#\tTime\tA\t\t\tB\t\t\n\t\tX1\tY1\tZ1\tX2\tY2\tZ2\n\n")
    path.write_text(header + "1\t0\t1\t2\t3\t4\t5\t6\n2\t0.01\t\t\t\t4\t5\t6\n"
                    "3\t0.02\t0\t0\t0\t4\t5\t6\n")
    m = read_markers(path, projection=TABLE_XZ)
    np.testing.assert_array_equal(m.visible[:, 0], [True, False, False])
    np.testing.assert_allclose(m.xy[0], [[1, 3], [4, 6]])


def test_bad_trc_files_name_the_file_and_line(tmp_path: Path) -> None:
    src = tmp_path / "ok.trc"
    _opensim_trc(src, "mm")
    text = src.read_text()
    cut = tmp_path / "truncated.trc"
    cut.write_text(text[: len(text) - 25])
    with pytest.raises(HumanobsError, match=r"truncated.trc: line \d+, marker '\w+': only some"):
        read_markers(cut)
    wrong = tmp_path / "wrong.trc"
    wrong.write_text("Frame#\tTime\n1\t0\n")
    with pytest.raises(HumanobsError, match=r"wrong.trc: line 1 must start with 'PathFileType'"):
        read_markers(wrong)
    units = tmp_path / "units.trc"
    units.write_text(text.replace("\tmm\t", "\tinch\t", 1))
    with pytest.raises(HumanobsError, match=r"units.trc: line 3: Units is 'inch'; valid: cm, m"):
        read_markers(units)
    with pytest.raises(HumanobsError, match=r"ok.trc: this format stores its own rate"):
        read_markers(src, fps=30.0)
