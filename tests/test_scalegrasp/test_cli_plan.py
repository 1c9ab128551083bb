import json

import matplotlib.image as mpimg
import pandas as pd
import pytest

from scalegrasp.cli import main
from test_cli_provenance import assert_records_installed_versions


def test_plan_cli_writes_plan(tmp_path, capsys):
    out = tmp_path / "plan.json"
    rc = main(["plan", "--shape", "circle", "--h-object-mm", "20", "--mu", "0.3",
               "--mass-kg", "0.04", "--out", str(out)])
    assert rc == 0
    d = json.loads(out.read_text())
    assert d["guideline"]["size_group"] == "B1"
    assert d["strategies"][0]["name"] == "dam"
    assert d["column"]["section"] == {"type": "circle", "diameter_mm": 20.0}
    assert_records_installed_versions(d["provenance"], "scalegrasp plan")
    # one line: the object, the group and the strategies of the file, the file
    names = ", ".join(s["name"] for s in d["strategies"])
    group = f'{d["guideline"]["size_group"]}/{d["guideline"]["shape_group"]}'
    assert capsys.readouterr().out == (
        f"plan: circle H 20 mm, mu 0.3, 0.04 kg, hand thesis: group {group} -> {names} "
        f"-> {out}\n")


def test_plan_with_provenance_is_read_back_by_replay(tmp_path):
    from robot.replay import load_plan

    out = tmp_path / "plan.json"
    assert main(["plan", "--shape", "triangle", "--h-object-mm", "30", "--mu", "0.5",
                 "--out", str(out)]) == 0
    plan = load_plan(out)
    d = json.loads(out.read_text())
    d.pop("provenance")
    assert json.loads(plan.to_json()) == d


def test_plan_cli_with_hand_preset(tmp_path):
    from importlib.resources import files

    hand = files("scalegrasp.data") / "hands" / "thesis.toml"
    text = hand.read_text().replace("d_tip_mm = 10.0", "d_tip_mm = 8.0")
    p = tmp_path / "hand.toml"
    p.write_text(text)
    out = tmp_path / "plan.json"
    assert main(["plan", "--shape", "hexagon", "--h-object-mm", "80", "--mu", "0.5",
                 "--hand", str(p), "--out", str(out)]) == 0
    d = json.loads(out.read_text())
    assert d["hand"]["d_tip_mm"] == 8.0 and d["strategies"][0]["name"] == "direct"


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--shape", "circle", "--h-object-mm", "-2", "--mu", "0.3"], "h_object_mm"),
        (["--shape", "circle", "--h-object-mm", "20", "--mu", "0"], "`mu`"),
        (["--shape", "circle", "--h-object-mm", "250", "--mu", "0.3"], "cannot envelop"),
        (["--shape", "circle", "--h-object-mm", "20", "--mu", "0.3", "--hand", "/no/h.toml"],
         "cannot read hand preset"),
    ],
)
def test_plan_cli_errors(tmp_path, capsys, args, message):
    out = tmp_path / "plan.json"
    assert main(["plan", *args, "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: ") and message in err
    assert not out.exists()


def test_plan_bad_shape_is_a_usage_error_of_plan(tmp_path, capsys):
    out = tmp_path / "plan.json"
    assert main(["plan", "--shape", "blob", "--h-object-mm", "20", "--mu", "0.3",
                 "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("usage: scalegrasp plan ")
    assert "scalegrasp plan: error: argument --shape: unknown shape 'blob'" in err
    assert not out.exists()


def test_guideline_map_cli(tmp_path, capsys):
    fig, csv = tmp_path / "map.png", tmp_path / "map.csv"
    assert main(["guideline-map", "--out", str(fig), "--csv", str(csv)]) == 0
    img = mpimg.imread(fig)
    assert img.shape[0] > 500 and img.shape[1] > 800
    t = pd.read_csv(csv)
    assert len(t) == 24 and set(t["size_group"]) == {"A", "B1", "B2", "C1", "C2"}
    assert t["d_robot_max"].max() == 3.0
    assert capsys.readouterr().out == (
        f"guideline-map: hand thesis (D_tip 10 mm), {len(t)} regions over d_robot 0..3 "
        f"-> {fig}, {csv}\n")
    sidecar = json.loads((tmp_path / "map.csv.provenance.json").read_text())
    assert_records_installed_versions(sidecar, "scalegrasp guideline-map")


def test_guideline_map_cli_errors(tmp_path, capsys):
    assert main(["guideline-map", "--out", str(tmp_path / "m.txt")]) == 2
    assert "error: --out must end in" in capsys.readouterr().err
