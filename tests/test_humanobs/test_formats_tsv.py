"""Qualisys TSV reader.

No real QTM export is shipped with scalegrasp's real-data collection, so the sample below was
written by hand following the layout of QTM's "Export to TSV" (header block NO_OF_FRAMES ...
MARKER_NAMES, TRAJECTORY_TYPES, the optional Frame/Time column-name row, then data; gaps as
empty cells or 0 0 0). The values are independent truth: the test states them directly.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from humanobs.exceptions import HumanobsError
from humanobs.formats import Projection, read_markers

HEADER = (
    "NO_OF_FRAMES\t4\nNO_OF_CAMERAS\t8\nNO_OF_MARKERS\t3\nFREQUENCY\t250\nNO_OF_ANALOG\t0\n"
    "ANALOG_FREQUENCY\t0\nDESCRIPTION\t--\nTIME_STAMP\t2024-03-05, 10:21:07.117\t1234.567\n"
    "DATA_INCLUDED\t3D\nMARKER_NAMES\tWRIST\tINDEX_TIP\tTHUMB_TIP\n"
    "TRAJECTORY_TYPES\tMeasured\tMeasured\tGap-filled\n"
)
COLUMNS = ("Frame\tTime\tWRIST X\tWRIST Y\tWRIST Z\tINDEX_TIP X\tINDEX_TIP Y\tINDEX_TIP Z\t"
           "THUMB_TIP X\tTHUMB_TIP Y\tTHUMB_TIP Z\n")
ROWS = [
    [101.5, -20.25, 300.0, 150.0, -20.0, 355.5, 140.0, -21.0, 330.0],
    [102.0, -20.0, 301.0, 151.0, -20.5, 356.0, 0.0, 0.0, 0.0],  # thumb: QTM's 0 0 0 gap
    [102.5, -19.5, 302.0, None, None, None, 141.0, -21.5, 331.0],  # index: empty gap
    [103.0, -19.0, 303.0, 152.0, -21.0, 357.0, 142.0, -22.0, 332.0],
]


def _write(path: Path, with_columns: bool) -> Path:
    lines = []
    for t, row in enumerate(ROWS):
        cells = ["" if v is None else f"{v:.3f}" for v in row]
        if with_columns:
            cells = [str(t + 1), f"{t / 250:.5f}"] + cells
        lines.append("\t".join(cells) + "\n")
    path.write_text(HEADER + (COLUMNS if with_columns else "") + "".join(lines))
    return path


@pytest.mark.parametrize("with_columns", [True, False])
def test_qtm_tsv_values_and_gaps(tmp_path: Path, with_columns: bool) -> None:
    path = _write(tmp_path / "trial_0001.tsv", with_columns)
    m = read_markers(path, projection=Projection(x_axis=(1, 0, 0), y_axis=(0, 0, 1)))
    assert m.names == ("WRIST", "INDEX_TIP", "THUMB_TIP")
    assert m.fps == 250.0 and m.source == "tsv" and m.units == "mm"
    np.testing.assert_array_equal(m.frame, [1, 2, 3, 4])
    np.testing.assert_allclose(m.time_s, np.arange(4) / 250.0)
    np.testing.assert_array_equal(m.visible, [[1, 1, 1], [1, 1, 0], [1, 0, 1], [1, 1, 1]])
    np.testing.assert_allclose(m.xy[0], [[101.5, 300.0], [150.0, 355.5], [140.0, 330.0]])
    np.testing.assert_allclose(m.xyz_mm[3, 2], [142.0, -22.0, 332.0])
    assert np.isnan(m.xy[1, 2]).all() and np.isnan(m.xy[2, 1]).all()
    np.testing.assert_array_equal(m.likelihood, m.visible.astype(float))
    frame = m.to_frame()
    assert frame.loc[(frame.frame == 2) & (frame.marker == "THUMB_TIP"), "visible"].item() == 0
    assert frame["x_mm"].iloc[0] == 101.5 and frame["x_px"].isna().all()


def test_bad_tsv_files_name_the_file(tmp_path: Path) -> None:
    good = _write(tmp_path / "good.tsv", True).read_text()
    cut = tmp_path / "truncated.tsv"
    cut.write_text(good[: good.rindex("\t", 0, len(good) - 30)])
    with pytest.raises(HumanobsError, match=r"truncated.tsv: line 16 has \d+ fields, expected 11"):
        read_markers(cut, projection=Projection(x_axis=(1, 0, 0), y_axis=(0, 0, 1)))
    short = tmp_path / "short.tsv"
    short.write_text(good.rsplit("\n", 2)[0] + "\n")
    with pytest.raises(HumanobsError, match=r"short.tsv: NO_OF_FRAMES is 4 but the file has 3"):
        read_markers(short)
    nohead = tmp_path / "noheader.tsv"
    nohead.write_text(good.replace("FREQUENCY\t250\n", ""))
    with pytest.raises(HumanobsError, match=r"noheader.tsv: the header has no FREQUENCY line"):
        read_markers(nohead)
    with pytest.raises(HumanobsError, match=r"good.tsv.*'thumb' -> 'Thumb'.*'WRIST', 'INDEX_TIP'"):
        read_markers(tmp_path / "good.tsv", aliases={"thumb": "Thumb"})
