"""DeepLabCut CSV export read back with pandas (as DeepLabCut reads it) and with sleap-io."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from humanobs.exceptions import HumanobsError
from humanobs.exports import write_dlc

from _exports_data import HIDDEN, N_FRAMES, NAMES, markers_frame, px


def _read(path) -> pd.DataFrame:
    return pd.read_csv(path, header=[0, 1, 2], index_col=0)


@pytest.mark.parametrize("with_likelihood", [False, True])
def test_pandas_reads_pixels_and_likelihood(tmp_path, with_likelihood) -> None:
    path = write_dlc(tmp_path / "t_DLC.csv", markers_frame(likelihood=with_likelihood))
    df = _read(path)
    assert list(df.columns.names) == ["scorer", "bodyparts", "coords"]
    assert set(df.columns.get_level_values(0)) == {"scalegrasp"}
    assert list(df.columns.get_level_values(1)[::3]) == list(NAMES)
    assert list(df.columns.get_level_values(2)) == ["x", "y", "likelihood"] * len(NAMES)
    assert list(df.index) == list(range(N_FRAMES))
    for f in range(N_FRAMES):
        for j, m in enumerate(NAMES):
            x, y, lik = (df.loc[f, ("scalegrasp", m, c)] for c in ("x", "y", "likelihood"))
            hidden = (f, m) in HIDDEN
            if hidden:
                assert np.isnan(x) and np.isnan(y)
            else:
                np.testing.assert_allclose([x, y], px(f, j), atol=1e-4)
            if with_likelihood:
                assert lik == pytest.approx(0.05 if hidden else 0.9 - 0.1 * j, abs=1e-9)
            else:
                assert lik == (0.0 if hidden else 1.0)


def test_sleap_io_reads_it(tmp_path) -> None:
    sio = pytest.importorskip("sleap_io")
    path = write_dlc(tmp_path / "t_DLC.csv", markers_frame())
    # sleap-io's DLC reader keeps only the rows whose image it finds beside the CSV (it is a
    # labelled-data reader); the row labels of an analysis CSV are frame numbers, so provide them.
    for f in range(N_FRAMES):
        (tmp_path / str(f)).write_bytes(b"")
    labels = sio.load_dlc(str(path), config=False)
    nodes = [n.name for n in labels.skeletons[0].nodes]
    assert sorted(nodes) == sorted(NAMES)
    assert len(labels.labeled_frames) == N_FRAMES
    for lf in labels.labeled_frames:
        pts = lf.instances[0].numpy()
        for k, m in enumerate(nodes):
            f, j = lf.frame_idx, NAMES.index(m)
            if (f, m) in HIDDEN:
                assert np.isnan(pts[k]).all()
            else:
                np.testing.assert_allclose(pts[k], px(f, j), atol=1e-4)


def test_markers_without_pixels_are_refused(tmp_path) -> None:
    m = markers_frame()
    m[["x_px", "y_px"]] = np.nan
    with pytest.raises(HumanobsError, match="pixel"):
        write_dlc(tmp_path / "t_DLC.csv", m)
    with pytest.raises(HumanobsError, match="visible"):
        write_dlc(tmp_path / "t_DLC.csv", m.drop(columns=["visible"]))
    assert not list(tmp_path.iterdir())
