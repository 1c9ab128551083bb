"""``scalegrasp export``: every ok trial of an analysis, read back with independent readers and
compared with markers.csv / kinematics.csv."""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from scalegrasp.cli import main

ezc3d = pytest.importorskip("ezc3d")


@pytest.fixture(scope="module")
def exported(tiny_analysis: Path, tmp_path_factory: pytest.TempPathFactory):
    out = tmp_path_factory.mktemp("export")
    assert main(["export", str(tiny_analysis), "--format", "all", "--out", str(out)]) == 0
    return out


def _trials(analysis: Path) -> pd.DataFrame:
    return pd.read_csv(analysis / "trials.csv", dtype={"trial_id": str})


def _wide(markers: pd.DataFrame, col: str, names: list[str]) -> np.ndarray:
    return markers.pivot(index="frame", columns="marker", values=col)[names].to_numpy(float)


def test_every_ok_trial_in_every_format_with_summary_line(tiny_analysis, tmp_path, capsys) -> None:
    trials = _trials(tiny_analysis)
    ok = trials.loc[trials["status"] == "ok", "trial_id"].tolist()
    assert ok
    assert main(["export", str(tiny_analysis), "--format", "all", "--out", str(tmp_path)]) == 0
    assert capsys.readouterr().out.strip() == (
        f"export: {len(ok)} trials -> {tmp_path} (c3d, trc, dlc)")
    expected = {f"{t}{s}" for t in ok for s in (".c3d", ".trc", "_DLC.csv")}
    assert {p.name for p in tmp_path.iterdir()} == expected


def test_c3d_matches_kinematics_and_visibility(tiny_analysis, exported) -> None:
    n_hidden = 0
    for row in _trials(tiny_analysis).itertuples():
        markers = pd.read_csv(tiny_analysis / row.trial_id / "markers.csv")
        kin = pd.read_csv(tiny_analysis / row.trial_id / "kinematics.csv")
        names = list(pd.unique(markers["marker"]))
        c3d = ezc3d.c3d(str(exported / f"{row.trial_id}.c3d"))
        point = c3d["parameters"]["POINT"]
        labels = list(point["LABELS"]["value"])
        assert labels[:len(names)] == names
        assert float(point["RATE"]["value"][0]) == pytest.approx(row.fps)
        angles = list(point["ANGLES"]["value"])
        assert labels[len(names):] == angles and "theta_i1" in angles and "theta_B_deg" in angles
        pts = c3d["data"]["points"]
        res = c3d["data"]["meta_points"]["residuals"][0]
        visible = _wide(markers, "visible", names).T > 0
        n_hidden += int((~visible).sum())
        for j, m in enumerate(names):
            assert (res[j][~visible[j]] == -1).all()
            seen = visible[j]
            np.testing.assert_allclose(pts[0, j, seen], kin[f"{m}_x_mm"].to_numpy()[seen],
                                       atol=1e-4)
            np.testing.assert_allclose(pts[1, j, seen], kin[f"{m}_y_mm"].to_numpy()[seen],
                                       atol=1e-4)
            assert (pts[2, j, seen] == 0).all()
        for k, a in enumerate(angles):
            np.testing.assert_allclose(pts[0, len(names) + k], kin[a].to_numpy(), atol=1e-4)
    assert n_hidden > 0  # the set has hidden samples, so residual -1 was exercised


def test_trc_read_by_opensim_matches_kinematics(tiny_analysis, exported) -> None:
    osim = pytest.importorskip("opensim", reason="opensim is not installed (pip install opensim)")
    for row in _trials(tiny_analysis).itertuples():
        markers = pd.read_csv(tiny_analysis / row.trial_id / "markers.csv")
        kin = pd.read_csv(tiny_analysis / row.trial_id / "kinematics.csv")
        names = list(pd.unique(markers["marker"]))
        table = osim.TimeSeriesTableVec3(str(exported / f"{row.trial_id}.trc"))
        assert list(table.getColumnLabels()) == names
        assert float(table.getTableMetaDataAsString("DataRate")) == pytest.approx(row.fps)
        np.testing.assert_allclose(list(table.getIndependentColumn()),
                                   kin["time_s"].to_numpy(), atol=1e-9)
        visible = _wide(markers, "visible", names) > 0
        for j, m in enumerate(names):
            col = table.getDependentColumn(m)
            got = np.array([[col[i].get(0), col[i].get(1), col[i].get(2)]
                            for i in range(table.getNumRows())])
            want = kin[[f"{m}_x_mm", f"{m}_y_mm"]].to_numpy()
            seen = visible[:, j]
            np.testing.assert_allclose(got[seen, :2], want[seen], atol=1e-4)
            assert (got[seen, 2] == 0).all() and np.isnan(got[~seen]).all()


def test_dlc_read_by_pandas_and_sleap_io_matches_markers(tiny_analysis, exported,
                                                         tmp_path) -> None:
    sio = pytest.importorskip("sleap_io")
    for row in _trials(tiny_analysis).itertuples():
        markers = pd.read_csv(tiny_analysis / row.trial_id / "markers.csv")
        names = list(pd.unique(markers["marker"]))
        path = exported / f"{row.trial_id}_DLC.csv"
        df = pd.read_csv(path, header=[0, 1, 2], index_col=0)
        visible = _wide(markers, "visible", names) > 0
        lik_want = (_wide(markers, "likelihood", names) if "likelihood" in markers.columns
                    else visible.astype(float))
        for j, m in enumerate(names):
            x = df[("scalegrasp", m, "x")].to_numpy()
            y = df[("scalegrasp", m, "y")].to_numpy()
            seen = visible[:, j]
            np.testing.assert_allclose(x[seen], _wide(markers, "x_px", names)[seen, j], atol=1e-4)
            np.testing.assert_allclose(y[seen], _wide(markers, "y_px", names)[seen, j], atol=1e-4)
            assert np.isnan(x[~seen]).all() and np.isnan(y[~seen]).all()
            np.testing.assert_allclose(df[("scalegrasp", m, "likelihood")].to_numpy(),
                                       lik_want[:, j], atol=1e-9)
        # sleap-io keeps the rows whose image it finds beside the CSV; give it one per frame
        here = tmp_path / row.trial_id
        here.mkdir()
        shutil.copy(path, here / path.name)
        for f in df.index:
            (here / str(f)).write_bytes(b"")
        labels = sio.load_dlc(str(here / path.name), config=False)
        nodes = [n.name for n in labels.skeletons[0].nodes]
        assert sorted(nodes) == sorted(names)
        assert len(labels.labeled_frames) == len(df)
        xy = np.stack([_wide(markers, "x_px", names), _wide(markers, "y_px", names)], axis=-1)
        for lf in labels.labeled_frames:
            pts = lf.instances[0].numpy()
            for k, m in enumerate(nodes):
                j = names.index(m)
                if visible[lf.frame_idx, j]:
                    np.testing.assert_allclose(pts[k], xy[lf.frame_idx, j], atol=1e-4)
                else:
                    assert np.isnan(pts[k]).all()


def test_repeated_format_writes_only_those(tiny_analysis, tmp_path, capsys) -> None:
    assert main(["export", str(tiny_analysis), "--format", "dlc", "--format", "trc",
                 "--out", str(tmp_path)]) == 0
    assert "(trc, dlc)" in capsys.readouterr().out
    assert {p.suffix for p in tmp_path.iterdir()} == {".trc", ".csv"}


def test_error_rows_skipped_and_unexportable_trial_exits_1(tiny_analysis, tmp_path,
                                                           capsys) -> None:
    analysis = tmp_path / "an"
    shutil.copytree(tiny_analysis, analysis)
    trials = _trials(analysis)
    ids = trials["trial_id"].tolist()
    trials.loc[0, "status"] = "error"
    trials.loc[1, "status"] = "partial"
    trials.to_csv(analysis / "trials.csv", index=False)
    (analysis / ids[2] / "kinematics.csv").unlink()
    out = tmp_path / "out"
    assert main(["export", str(analysis), "--format", "c3d", "--out", str(out)]) == 1
    captured = capsys.readouterr()
    assert captured.out.strip() == (
        f"export: {len(ids) - 2} trials -> {out} (c3d); 1 skipped (error); 1 failed")
    assert ids[2] in captured.err and "kinematics.csv" in captured.err
    assert {p.name for p in out.iterdir()} == {f"{t}.c3d" for t in ids[1:] if t != ids[2]}


def test_missing_trials_table_and_bad_format_exit_2(tmp_path, capsys) -> None:
    assert main(["export", str(tmp_path), "--format", "c3d", "--out", str(tmp_path / "o")]) == 2
    assert "trials.csv" in capsys.readouterr().err
    assert main(["export", str(tmp_path), "--format", "bvh", "--out", str(tmp_path / "o")]) == 2
    assert "bvh" in capsys.readouterr().err


def test_missing_ezc3d_is_a_user_error(tiny_analysis, tmp_path, monkeypatch, capsys) -> None:
    import sys

    monkeypatch.setitem(sys.modules, "ezc3d", None)
    assert main(["export", str(tiny_analysis), "--format", "c3d", "--out", str(tmp_path)]) == 2
    assert "pip install 'scalegrasp[formats]'" in capsys.readouterr().err
    assert not list(tmp_path.iterdir())
