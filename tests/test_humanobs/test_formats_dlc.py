"""DeepLabCut CSV/HDF5 readers against the real files, read independently (csv module, h5py)."""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np
import pytest

from humanobs.exceptions import HumanobsError
from humanobs.formats import read_markers

from _formats_data import DLC_CSVS, REAL

MACK_CSV = REAL / "deeplabcut/CollectedData_Mackenzie.csv"
MACK_H5 = REAL / "deeplabcut/CollectedData_Mackenzie.h5"


def _raw_csv(path: Path, individual: str | None) -> dict[str, np.ndarray]:
    """{bodypart: (T, 2)} straight from the csv module (header rows located by their label)."""
    rows = list(csv.reader(path.open()))
    by = {r[0]: r for r in rows if r and r[0] in ("scorer", "individuals", "bodyparts", "coords")}
    data = [r for r in rows if r and r[0] not in by]
    out: dict[str, list] = {}
    for j, (part, coord) in enumerate(zip(by["bodyparts"], by["coords"])):
        if coord not in ("x", "y"):
            continue
        if "individuals" in by and by["individuals"][j] != individual:
            continue
        col = [float(r[j]) if j < len(r) and r[j] != "" else np.nan for r in data]
        out.setdefault(part, [None, None])["xy".index(coord)] = col
    return {k: np.array(v).T for k, v in out.items()}


@pytest.mark.parametrize("path", DLC_CSVS, ids=lambda p: p.name)
def test_every_real_dlc_csv_matches_the_csv_module(path: Path) -> None:
    m = read_markers(path, fps=30.0)
    header = [r[0] for r in csv.reader(path.open())][:4]
    individual = None
    if "individuals" in header:  # the default is the first individual
        individual = [c for c in list(csv.reader(path.open()))[1][1:] if c][0]
    raw = _raw_csv(path, individual)
    assert m.names == tuple(raw)
    for k, name in enumerate(m.names):
        np.testing.assert_array_equal(m.xy[:, k], raw[name])
        assert np.array_equal(m.visible[:, k], ~np.isnan(raw[name][:, 0]))
    assert m.units == "px" and m.source == "dlc_csv"
    # labels have no likelihood column: 1 where labelled, 0 where empty
    np.testing.assert_array_equal(m.likelihood, m.visible.astype(float))


def test_old_and_v2_headers_read_the_same() -> None:
    for stem in ("dlc_testdata", "madlc_testdata", "maudlc_testdata"):
        a = read_markers(REAL / f"sleap/{stem}.csv", fps=10.0)
        b = read_markers(REAL / f"sleap/{stem}_v2.csv", fps=10.0)
        assert a.names == b.names
        np.testing.assert_array_equal(a.xy, b.xy)
        np.testing.assert_array_equal(a.frame, b.frame)


def test_multi_animal_individual_selection() -> None:
    path = REAL / "sleap/maudlc_testdata.csv"
    first = read_markers(path, fps=10.0)
    two = read_markers(path, fps=10.0, individual="Animal2")
    single = read_markers(path, fps=10.0, individual="single")
    # values from the file: Animal2 A at img000 is (6, 7); unique part D at img001 is (22, 23)
    np.testing.assert_array_equal(first.xy[0, 0], [0, 1])
    np.testing.assert_array_equal(two.xy[0, 0], [6, 7])
    assert single.names == ("D", "E")
    np.testing.assert_array_equal(single.xy[1, 0], [22, 23])
    assert not single.visible[0].any()
    with pytest.raises(HumanobsError, match=r"maudlc_testdata.csv.*'Animal3'.*'Animal1', 'Anim"):
        read_markers(path, fps=10.0, individual="Animal3")


def test_h5_has_the_same_values_as_the_csv_and_as_h5py() -> None:
    h5py = pytest.importorskip("h5py")
    pytest.importorskip("tables")
    a = read_markers(MACK_CSV, fps=30.0)
    b = read_markers(MACK_H5, fps=30.0)
    assert a.names == b.names == ("Hand", "Finger1", "Tongue", "Joystick1", "Joystick2")
    np.testing.assert_allclose(b.xy, a.xy, rtol=0, atol=1e-9, equal_nan=True)
    np.testing.assert_array_equal(a.frame, b.frame)
    assert b.source == "dlc_h5"
    with h5py.File(MACK_H5) as f:  # the raw pytables block, no pandas
        table = f["df_with_missing/table"][:]
    raw = table["values_block_0"].reshape(len(table), 5, 2)
    np.testing.assert_array_equal(raw, b.xy)
    assert [s.decode() for s in table["index"][:2]] == [
        "labeled-data/reachingvideo1/img005.png", "labeled-data/reachingvideo1/img020.png"]
    np.testing.assert_array_equal(b.frame[:2], [5, 20])  # frame numbers from the image names
    np.testing.assert_allclose(b.time_s[:2], [5 / 30, 20 / 30])
    assert (~a.visible[:, 2]).sum() > 0  # Tongue is unlabelled in some images


def test_predictions_likelihood_threshold(tmp_path: Path) -> None:
    p = tmp_path / "videoDLC_resnet50.csv"
    p.write_text(
        "scorer,S,S,S,S,S,S\nbodyparts,tip,tip,tip,base,base,base\n"
        "coords,x,y,likelihood,x,y,likelihood\n"
        "0,10.5,20.5,0.99,1,2,0.59\n1,11.5,21.5,0.61,,,\n"
    )
    m = read_markers(p, fps=50.0)
    np.testing.assert_array_equal(m.frame, [0, 1])
    np.testing.assert_allclose(m.time_s, [0.0, 0.02])
    np.testing.assert_array_equal(m.visible, [[True, False], [True, False]])
    np.testing.assert_allclose(m.likelihood, [[0.99, 0.59], [0.61, 0.0]])
    assert np.isnan(m.xy[0, 1]).all() and np.isnan(m.xy[1, 1]).all()
    strict = read_markers(p, fps=50.0, min_likelihood=0.9)
    np.testing.assert_array_equal(strict.visible[:, 0], [True, False])
    frame = m.to_frame()
    assert list(frame.columns) == ["frame", "time_s", "marker", "x_px", "y_px", "visible",
                                   "likelihood"]
    assert frame["visible"].tolist() == [1, 0, 1, 0]
    assert frame["x_px"].tolist()[0] == 10.5 and np.isnan(frame["x_px"][1])


def test_aliases_rename_select_and_name_missing() -> None:
    m = read_markers(MACK_CSV, fps=30.0, aliases={"index_tip": "Finger1", "wrist": "Hand"})
    full = read_markers(MACK_CSV, fps=30.0)
    assert m.names == ("index_tip", "wrist")
    np.testing.assert_array_equal(m.xy[:, 0], full.xy[:, 1])
    with pytest.raises(HumanobsError, match=r"CollectedData_Mackenzie.csv.*'thumb' -> 'Thumb'.*"
                                            r"'Hand', 'Finger1', 'Tongue'"):
        read_markers(MACK_CSV, fps=30.0, aliases={"thumb": "Thumb"})


def test_bad_dlc_files_name_the_file(tmp_path: Path) -> None:
    with pytest.raises(HumanobsError, match="give fps"):
        read_markers(MACK_CSV)
    bad = tmp_path / "wrong_header.csv"
    bad.write_text("frame,x,y\n0,1,2\n")
    with pytest.raises(HumanobsError, match=r"wrong_header.csv: not a DeepLabCut CSV.*'scorer'"):
        read_markers(bad, fps=30.0)
    text = MACK_CSV.read_text()
    cut = tmp_path / "truncated.csv"
    cut.write_text(text[: text.index("\n", 2000)] + "\nlabeled-data/x/img999.png,12.5,oops\n")
    with pytest.raises(HumanobsError, match=r"truncated.csv: row \d+, column 3 \(Hand y\).*oops"):
        read_markers(cut, fps=30.0)
    with pytest.raises(HumanobsError, match=r"dlc_testdata.csv: individual='a' given.*single"):
        read_markers(REAL / "sleap/dlc_testdata.csv", fps=30.0, individual="a")
    h5 = tmp_path / "broken.h5"
    h5.write_bytes(MACK_H5.read_bytes()[:5000])
    with pytest.raises(HumanobsError, match="broken.h5: cannot read"):
        read_markers(h5, fps=30.0)
