"""`scalegrasp spcm-map`: outputs, columns, several alpha/H values, K_P files and their errors."""

import pandas as pd
import pytest

from scalegrasp.cli import main


def test_single_map_writes_figure_and_csv(tmp_path, capsys):
    out = tmp_path / "map.png"
    assert main(["spcm-map", "--out", str(out), "--grid", "12"]) == 0
    frame = pd.read_csv(tmp_path / "map.csv")
    assert list(frame.columns) == ["k_theta_Nm_per_rad", "delta_theta_p_deg", "sufficient", "csm"]
    assert len(frame) == 144
    assert set(frame["csm"].unique()) <= {0, 1} and frame["csm"].sum() > 0
    assert out.stat().st_size > 10_000 and out.read_bytes()[:4] == b"\x89PNG"
    assert "spcm-map: 1 map(s)" in capsys.readouterr().out


def test_several_values_add_columns(tmp_path):
    csv = tmp_path / "t.csv"
    argv = [
        "spcm-map",
        "--alpha-deg",
        "5",
        "30",
        "--h-object-mm",
        "16",
        "24",
        "--grid",
        "8",
        "--k-theta-range",
        "0.5",
        "10",
        "--delta-theta-p-range",
        "0",
        "30",
        "--out",
        str(tmp_path / "m.png"),
        "--csv",
        str(csv),
    ]
    assert main(argv) == 0
    frame = pd.read_csv(csv)
    assert list(frame.columns[:2]) == ["alpha_deg", "h_object_mm"]
    assert len(frame) == 4 * 64
    by = frame.groupby(["alpha_deg", "h_object_mm"])["sufficient"].sum()
    assert by.loc[(30.0, 24.0)] == 0 and by.loc[(5.0, 24.0)] > 0  # Fig. 4.9: none at 30 deg
    assert frame["k_theta_Nm_per_rad"].min() == pytest.approx(0.5)


def test_kp_matrix_file(tmp_path):
    kp = tmp_path / "kp.csv"
    kp.write_text("1, 0.5, 0.8\n0.5, 1, 0.5\n0.8, 0.5, 1\n")
    assert (
        main(["spcm-map", "--kp-matrix", str(kp), "--grid", "6", "--out", str(tmp_path / "c.png")])
        == 0
    )
    assert (tmp_path / "c.csv").exists()


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("1 2 3\n4 5 6\n", "3x3"),
        ("1 2 x\n4 5 6\n7 8 9\n", "non-numeric"),
        ("1 0 0\n0 -1 0\n0 0 1\n", "positive definite"),
    ],
)
def test_bad_kp_matrix_names_the_file(tmp_path, capsys, text, message):
    bad = tmp_path / "bad_kp.txt"
    bad.write_text(text)
    assert main(["spcm-map", "--kp-matrix", str(bad), "--out", str(tmp_path / "x.png")]) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: ") and "bad_kp.txt" in err and message in err
    assert not (tmp_path / "x.png").exists()


def test_missing_kp_file_and_bad_ranges(tmp_path, capsys):
    out = str(tmp_path / "x.png")
    assert main(["spcm-map", "--kp-matrix", str(tmp_path / "nope.csv"), "--out", out]) == 2
    assert "nope.csv" in capsys.readouterr().err
    assert main(["spcm-map", "--k-theta-range", "2", "1", "--out", out]) == 2
    assert "--k-theta-range" in capsys.readouterr().err
