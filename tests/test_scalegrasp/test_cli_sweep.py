"""``scalegrasp sweep``: subcommands, CSV columns, workers=2 identical to workers=1."""

import pandas as pd
import pytest

from scalegrasp.cli import build_parser, main
from test_cli_provenance import assert_records_installed_versions, sidecar


def test_subcommands_exist():
    p = build_parser()
    for kind in ("torque-map", "spcm"):
        args = p.parse_args(["sweep", kind, "--csv", "a.csv", "--out", "a.png"])
        assert args.sweep_kind == kind and args.workers is None
    args = p.parse_args(["sweep", "objects", "--strategy", "dam", "--csv", "a.csv",
                         "--out", "a.png", "--workers", "3"])
    assert args.sweep_kind == "objects" and args.workers == 3


def test_bad_arguments_are_user_errors(tmp_path, capsys):
    code = main(["sweep", "torque-map", "--strategy", "juggle", "--grid", "1", "--workers", "1",
                 "--no-progress", "--csv", str(tmp_path / "m.csv"), "--out",
                 str(tmp_path / "m.png")])
    assert code == 2 and "juggle" in capsys.readouterr().err
    code = main(["sweep", "spcm", "--workers", "0", "--csv", str(tmp_path / "s.csv"),
                 "--out", str(tmp_path / "s.png")])
    assert code == 2 and "workers" in capsys.readouterr().err
    assert not (tmp_path / "m.csv").exists()


@pytest.mark.parametrize("kind", ["torque-map"])
def test_workers_do_not_change_the_csv(tmp_path, kind, capsys):
    out = {}
    for w in (1, 2):
        csv = tmp_path / f"m{w}.csv"
        code = main(["sweep", kind, "--mu", "0.7", "--grid", "2", "--tau-max", "4",
                     "--max-sim-s", "4", "--workers", str(w), "--no-progress",
                     "--csv", str(csv), "--out", str(tmp_path / f"m{w}.png")])
        assert code == 0
        out[w] = csv.read_text()
        assert (tmp_path / f"m{w}.png").stat().st_size > 1000
    assert out[1] == out[2]
    frame = pd.read_csv(tmp_path / "m1.csv")
    assert {"tau1_norm", "tau2_norm", "success", "outcome", "I_a", "I_b"} <= set(frame.columns)
    assert len(frame) == 4
    lines = capsys.readouterr().out.splitlines()
    assert lines[0] == (f"sweep torque-map (sliding, circle H 32 mm, mu 0.7, hand thesis-ch2): "
                        f"{int(frame.success.sum())} / 4 cells grasped -> {tmp_path / 'm1.csv'}, "
                        f"{tmp_path / 'm1.png'}")
    assert_records_installed_versions(sidecar(tmp_path / "m1.csv"), "scalegrasp sweep torque-map")


def test_spcm_cli_writes_the_columns(tmp_path, capsys):
    csv = tmp_path / "s.csv"
    code = main(["sweep", "spcm", "--k-theta", "0.01", "--delta-theta-p", "10",
                 "--max-sim-s", "3", "--workers", "1", "--no-progress", "--csv", str(csv),
                 "--out", str(tmp_path / "s.png")])
    assert code == 0
    frame = pd.read_csv(csv)
    assert {"k_theta_Nm_per_rad", "delta_theta_p_deg", "lifted", "success"} <= set(frame.columns)
    assert capsys.readouterr().out == (
        f"sweep spcm (alpha 5 deg, H 20 mm): {int(frame.lifted.sum())} / 1 cells lifted by the "
        f"DAM, {int(frame.success.sum())} grasped -> {csv}, {tmp_path / 's.png'}\n")
    assert_records_installed_versions(sidecar(csv), "scalegrasp sweep spcm")


def test_objects_cli_subset_and_spcm_override(tmp_path, capsys):
    """``sweep objects`` runs a chosen subset of the grid, and ``--delta-theta-p-deg`` reaches
    every cell (recorded in the CSV as region ``override``); a bad override is a user error."""
    csv = tmp_path / "o.csv"
    code = main(["sweep", "objects", "--strategy", "dam", "--shapes", "circle", "--d-obj", "3.2",
                 "--surfaces", "paper", "--delta-theta-p-deg", "65", "--workers", "1",
                 "--no-progress", "--csv", str(csv), "--out", str(tmp_path / "o.png")])
    assert code == 0
    frame = pd.read_csv(csv)
    assert len(frame) == 1
    row = frame.loc[0]
    assert (row["shape"], row["surface"], row["d_obj"]) == ("circle", "paper", 3.2)
    assert row["delta_theta_p_deg"] == 65.0 and row["spcm_region"] == "override"
    assert (tmp_path / "o.png").stat().st_size > 1000
    out = capsys.readouterr().out
    assert "sweep objects (dam):" in out and "/ 1 cells as Fig. 5.1 states" in out
    assert out.endswith(f" -> {csv}, {tmp_path / 'o.png'}\n")
    assert_records_installed_versions(sidecar(csv), "scalegrasp sweep objects")
    code = main(["sweep", "objects", "--strategy", "dam", "--delta-theta-p-deg", "500",
                 "--workers", "1", "--no-progress", "--csv", str(tmp_path / "b.csv"),
                 "--out", str(tmp_path / "b.png")])
    assert code == 2 and "delta_theta_p_deg" in capsys.readouterr().err
    assert not (tmp_path / "b.csv").exists()
