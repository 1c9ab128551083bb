"""Every result file records the versions that produced it; ``--resume`` heeds them.

:func:`assert_records_installed_versions` is shared by the other ``test_cli_*`` modules: it reads
the installed versions on its own (module ``__version__`` / distribution metadata), not through
``scalegrasp_common.provenance``.
"""

from __future__ import annotations

import json
from importlib import metadata
from pathlib import Path

import pandas as pd

from scalegrasp.cli import main


def installed_versions() -> dict[str, str]:
    """The versions a result must record, read independently of scalegrasp_common.provenance."""
    import mujoco
    import numpy

    import scalegrasp

    return {"scalegrasp": scalegrasp.__version__, "mujoco": mujoco.__version__,
            "numpy": numpy.__version__, "opencv": metadata.version("opencv-python-headless"),
            "scipy": metadata.version("scipy"), "pandas": metadata.version("pandas")}


def assert_records_installed_versions(block: dict, command: str | None = None) -> None:
    """``block`` is a provenance block (of ``command``) holding the installed versions."""
    if command is not None:
        assert block["command"] == command
    for key, version in installed_versions().items():
        assert block["versions"][key] == version, key


def sidecar(path: Path) -> dict:
    """The ``<file>.provenance.json`` beside ``path``."""
    return json.loads(path.with_name(path.name + ".provenance.json").read_text())


# ---------------------------------------------------------------- analyze


def test_trials_csv_and_every_inputs_json_record_the_versions(tiny_analysis):
    assert_records_installed_versions(sidecar(tiny_analysis / "trials.csv"), "scalegrasp analyze")
    trials = pd.read_csv(tiny_analysis / "trials.csv", dtype={"trial_id": str})
    ok = trials[trials.status == "ok"]
    assert len(ok) > 0
    want = installed_versions()
    for tid in ok.trial_id:
        recorded = json.loads((tiny_analysis / tid / "inputs.json").read_text())
        versions = recorded["inputs"]["versions"]
        for key in ("scalegrasp", "numpy", "opencv", "scipy", "pandas"):
            assert versions[key] == want[key], (tid, key)
        assert "mujoco" not in versions  # the human analysis never simulates


def test_resume_reanalyses_a_trial_analysed_with_other_versions(tiny_synth, tmp_path, capsys):
    rows = pd.read_csv(tiny_synth, dtype=str, keep_default_na=False).iloc[:2].copy()
    for col in [c for c in ("video", "markers_init", "marker_set") if c in rows]:
        rows[col] = [str(tiny_synth.parent / v) if v else v for v in rows[col]]
    manifest = tmp_path / "m.csv"
    rows.to_csv(manifest, index=False)
    out = tmp_path / "out"
    assert main(["analyze", str(manifest), "--out", str(out)]) == 0
    old, kept = rows.trial_id.iloc[0], rows.trial_id.iloc[1]
    # trial `old` as an earlier numpy would have left it
    inputs = out / old / "inputs.json"
    record = json.loads(inputs.read_text())
    record["inputs"]["versions"]["numpy"] = "1.26.0"
    inputs.write_text(json.dumps(record))
    stamp_old = (out / old / "kinematics.csv").stat().st_mtime_ns
    stamp_kept = (out / kept / "kinematics.csv").stat().st_mtime_ns
    capsys.readouterr()
    assert main(["analyze", str(manifest), "--out", str(out), "--resume"]) == 0
    assert "(1 resumed)" in capsys.readouterr().out
    assert (out / old / "kinematics.csv").stat().st_mtime_ns != stamp_old
    assert (out / kept / "kinematics.csv").stat().st_mtime_ns == stamp_kept
    record = json.loads(inputs.read_text())
    assert record["inputs"]["versions"]["numpy"] == installed_versions()["numpy"]


# ---------------------------------------------------------------- spcm-map (and its --hand)


def test_spcm_map_csv_sidecar_and_hand_option(tmp_path, capsys):
    from transfer.column import Circle, Column
    from transfer.hand import Hand
    from transfer.liftmap import lift_map

    args = ["spcm-map", "--grid", "6", "--k-theta-range", "0.5", "10"]
    assert main([*args, "--out", str(tmp_path / "default.png")]) == 0
    assert main([*args, "--hand", "thesis", "--out", str(tmp_path / "thesis.png")]) == 0
    assert main([*args, "--hand", "thesis-ch2", "--out", str(tmp_path / "ch2.png")]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert [" hand thesis;" in lines[0], " hand thesis;" in lines[1],
            " hand thesis-ch2;" in lines[2]] == [True, True, True]
    assert_records_installed_versions(sidecar(tmp_path / "ch2.csv"), "scalegrasp spcm-map")
    default = (tmp_path / "default.csv").read_text()
    assert (tmp_path / "thesis.csv").read_text() == default
    # the map of the named hand, as the library computes it for that hand
    import numpy as np

    ch2 = pd.read_csv(tmp_path / "ch2.csv")
    lm = lift_map(Hand.preset("thesis-ch2"), Column(Circle(20.0), alpha_deg=5.0, mass_kg=0.04),
                  np.geomspace(0.5, 10.0, 6), np.linspace(0.0, 60.0, 6), kp_N_per_mm=100.0)
    want = lm.to_frame()
    assert ch2[["sufficient", "csm"]].to_numpy().tolist() == \
        want[["sufficient", "csm"]].to_numpy().astype(int).tolist()
    assert main([*args, "--hand", "thumb", "--out", str(tmp_path / "x.png")]) == 2
    assert "unknown hand 'thumb'" in capsys.readouterr().err
