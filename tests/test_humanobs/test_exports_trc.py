"""TRC export: read back with OpenSim's TRCFileAdapter (when installable) and against the
format's documented header."""

from __future__ import annotations

import math

import numpy as np
import pytest

from humanobs.exports import write_trc

from _exports_data import FPS, HIDDEN, N_FRAMES, NAMES, kinematics_frame, markers_frame
from _exports_data import mm as truth_mm


@pytest.fixture(scope="module")
def trc_path(tmp_path_factory: pytest.TempPathFactory):
    path = tmp_path_factory.mktemp("trc") / "t.trc"
    write_trc(path, markers_frame(), kinematics_frame(), fps=FPS)
    return path


def test_header_follows_the_trc_format(trc_path) -> None:
    lines = trc_path.read_text().split("\n")
    assert lines[0].split("\t") == ["PathFileType", "4", "(X/Y/Z)", "t.trc"]
    keys = lines[1].split("\t")
    assert keys == ["DataRate", "CameraRate", "NumFrames", "NumMarkers", "Units", "OrigDataRate",
                    "OrigDataStartFrame", "OrigNumFrames"]
    meta = dict(zip(keys, lines[2].split("\t"), strict=True))
    assert float(meta["DataRate"]) == FPS and float(meta["CameraRate"]) == FPS
    assert int(meta["NumFrames"]) == N_FRAMES and int(meta["NumMarkers"]) == len(NAMES)
    assert meta["Units"] == "mm"
    assert lines[3].split("\t")[:2] == ["Frame#", "Time"]
    assert [c for c in lines[3].split("\t")[2:] if c] == list(NAMES)
    assert lines[3].split("\t")[2::3] == list(NAMES)
    assert lines[4].split("\t")[2:] == [f"{a}{j}" for j in range(1, 4) for a in "XYZ"]
    rows = [r.split("\t") for r in lines[6:] if r]
    assert len(rows) == N_FRAMES
    for f, row in enumerate(rows):
        assert len(row) == 2 + 3 * len(NAMES)
        assert int(row[0]) == f + 1 and float(row[1]) == pytest.approx(f / FPS, abs=1e-9)
        for j, m in enumerate(NAMES):
            cells = row[2 + 3 * j: 5 + 3 * j]
            if (f, m) in HIDDEN:
                assert cells == ["NaN", "NaN", "NaN"]
            else:
                np.testing.assert_allclose([float(c) for c in cells], [*truth_mm(f, j), 0.0],
                                           atol=1e-4)


def test_opensim_trcfileadapter_reads_the_values(trc_path) -> None:
    osim = pytest.importorskip("opensim", reason="opensim is not installed (pip install opensim)")
    table = osim.TimeSeriesTableVec3(str(trc_path))
    assert list(table.getColumnLabels()) == list(NAMES)
    assert float(table.getTableMetaDataAsString("DataRate")) == FPS
    assert table.getTableMetaDataAsString("Units") == "mm"
    assert table.getNumRows() == N_FRAMES
    times = table.getIndependentColumn()
    for f in range(N_FRAMES):
        assert times[f] == pytest.approx(f / FPS, abs=1e-9)
        for j, m in enumerate(NAMES):
            v = table.getDependentColumn(m)[f]
            got = [v.get(0), v.get(1), v.get(2)]
            if (f, m) in HIDDEN:
                assert all(math.isnan(g) for g in got)
            else:
                np.testing.assert_allclose(got, [*truth_mm(f, j), 0.0], atol=1e-4)
    markers = osim.TRCFileAdapter().read(str(trc_path))["markers"]
    assert markers.getNumRows() == N_FRAMES and markers.getNumColumns() == len(NAMES)
