"""``scalegrasp analyze`` on marker files of other tools (manifest column ``markers``).

Independent truth: the synthetic trials' exact marker centres (``truth/<id>/markers.csv``) and
exact kinematics (``truth/<id>/kinematics.csv``), written as a DeepLabCut CSV (pixels) and as a
TRC file (mm, embedded in a tilted lab plane), plus a real DeepLabCut label file.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from humanobs.markerset import DEFAULT_MARKER_SET
from humanobs.patterns import PATTERNS
from scalegrasp.cli import main

REAL_DLC = Path(__file__).parents[1] / "data" / "realdata" / "deeplabcut" / (
    "CollectedData_Mackenzie.csv")
DEFAULT_TOML = Path(__file__).parents[2] / "data" / "marker_sets" / "default.toml"
ANGLES = DEFAULT_MARKER_SET.angle_columns
NO_FILTER = ("--cutoff-hz", "0")
BASE_COLUMNS = "trial_id,mm_per_px,hand_span_mm,object_shape,object_circumference_mm,surface"


@pytest.fixture(scope="module")
def trial(tiny_synth: Path) -> dict:
    """The first non-dam synthetic trial: manifest row, truth markers and kinematics."""
    manifest = pd.read_csv(tiny_synth, dtype=str, keep_default_na=False)
    row = manifest[manifest.true_pattern != "dam"].iloc[0]
    truth = tiny_synth.parent / "truth" / row.trial_id
    markers = pd.read_csv(truth / "markers.csv")
    kin = pd.read_csv(truth / "kinematics.csv")
    fps = round(1.0 / float(np.median(np.diff(kin.time_s))), 3)  # time_s has 6 decimals
    return {"row": row, "markers": markers, "kin": kin, "fps": fps}


def _wide(markers: pd.DataFrame, column: str) -> np.ndarray:
    """(T, M) array of one markers.csv column, markers in DEFAULT_MARKER_SET.names order."""
    table = markers.pivot(index="frame", columns="marker", values=column)
    return table[list(DEFAULT_MARKER_SET.names)].to_numpy(dtype=float)


def _manifest(path: Path, columns: str, values: str) -> Path:
    path.write_text(f"{BASE_COLUMNS},{columns}\n{values}\n", encoding="utf-8")
    return path


def _base_values(row: pd.Series, *, scale: bool = True) -> str:
    return ",".join([row.trial_id, row.mm_per_px if scale else "", row.hand_span_mm,
                     row.object_shape, row.object_circumference_mm, row.surface])


def _analyze(manifest: Path, out: Path, *extra: str) -> pd.DataFrame:
    """Run the CLI; the angle tests switch the low-pass filter off (``--cutoff-hz 0``), as the
    truth angles are unfiltered (6 Hz filtering alone moves them by about 1 deg)."""
    assert main(["analyze", str(manifest), "--out", str(out), *extra]) in (0, 1)
    return pd.read_csv(out / "trials.csv", dtype={"trial_id": str})


def _compare_angles(out_dir: Path, truth: pd.DataFrame, visible: np.ndarray) -> float:
    """Largest |angle - truth| [deg] over frames where every marker was given."""
    kin = pd.read_csv(out_dir / "kinematics.csv")
    assert len(kin) == len(truth)
    ok = visible.all(axis=1)
    assert ok.mean() > 0.5
    err = np.abs(kin.loc[ok, list(ANGLES)].to_numpy() - truth.loc[ok, list(ANGLES)].to_numpy())
    assert np.isfinite(err).all()
    return float(err.max())


def write_dlc_csv(path: Path, xy: np.ndarray, likelihood: np.ndarray, names: tuple[str, ...]
                  ) -> None:
    """A single-animal DeepLabCut CSV (scorer/bodyparts/coords header rows)."""
    lines = [
        ",".join(["scorer"] + ["DLC_resnet50_synth"] * (3 * len(names))),
        ",".join(["bodyparts"] + [n for n in names for _ in range(3)]),
        ",".join(["coords"] + ["x", "y", "likelihood"] * len(names)),
    ]
    for t in range(xy.shape[0]):
        cells = [str(t)]
        for m in range(len(names)):
            cells += [repr(float(xy[t, m, 0])), repr(float(xy[t, m, 1])),
                      repr(float(likelihood[t, m]))]
        lines.append(",".join(cells))
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")


def write_madlc_csv(path: Path, xy: np.ndarray, likelihood: np.ndarray, names: tuple[str, ...],
                    individuals: tuple[str, ...]) -> None:
    """A multi-animal DeepLabCut CSV; ``xy`` is (T, I, M, 2), ``likelihood`` (T, I, M)."""
    cols = [(ind, n) for ind in individuals for n in names]
    lines = [
        ",".join(["scorer"] + ["DLC_synth"] * (3 * len(cols))),
        ",".join(["individuals"] + [ind for ind, _ in cols for _ in range(3)]),
        ",".join(["bodyparts"] + [n for _, n in cols for _ in range(3)]),
        ",".join(["coords"] + ["x", "y", "likelihood"] * len(cols)),
    ]
    for t in range(xy.shape[0]):
        cells = [str(t)]
        for i in range(len(individuals)):
            for m in range(len(names)):
                cells += [repr(float(xy[t, i, m, 0])), repr(float(xy[t, i, m, 1])),
                          repr(float(likelihood[t, i, m]))]
        lines.append(",".join(cells))
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")


def write_trc(path: Path, xyz_mm: np.ndarray, present: np.ndarray, names: tuple[str, ...],
              fps: float) -> None:
    """A standard (tab-separated) OpenSim TRC file; absent samples are empty cells."""
    t, m = present.shape
    head = [
        f"PathFileType\t4\t(X/Y/Z)\t{path.name}",
        "DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\tOrigDataStartFrame"
        "\tOrigNumFrames",
        f"{fps:g}\t{fps:g}\t{t}\t{m}\tmm\t{fps:g}\t1\t{t}",
        "\t".join(["Frame#", "Time"] + [c for n in names for c in (n, "", "")]),
        "\t".join(["", ""] + [f"{a}{k + 1}" for k in range(m) for a in "XYZ"]),
        "",
    ]
    rows = []
    for i in range(t):
        cells = [str(i + 1), f"{i / fps:.6f}"]
        for k in range(m):
            cells += ([f"{v:.6f}" for v in xyz_mm[i, k]] if present[i, k] else ["", "", ""])
        rows.append("\t".join(cells))
    path.write_text("\n".join(head + rows) + "\n", encoding="utf-8")


def test_dlc_csv_of_the_truth_gives_the_truth_pattern_and_angles(trial, tmp_path):
    row, truth = trial["row"], trial["markers"]
    names = DEFAULT_MARKER_SET.names
    xy = np.stack([_wide(truth, "x_px"), _wide(truth, "y_px")], axis=-1)
    visible = _wide(truth, "visible") > 0
    rng = np.random.default_rng(3)
    likelihood = np.where(visible, rng.uniform(0.8, 1.0, visible.shape), 0.1)
    # a few visible samples with low confidence: they must come out not visible
    low = visible & (rng.uniform(size=visible.shape) < 0.02)
    likelihood[low] = rng.uniform(0.05, 0.55, int(low.sum()))
    given = visible & ~low
    dlc = tmp_path / "trial_DLC.csv"
    write_dlc_csv(dlc, xy, likelihood, names)
    manifest = _manifest(tmp_path / "manifest.csv", "markers,fps",
                         f"{_base_values(row)},{dlc.name},{trial['fps']!r}")
    trials = _analyze(manifest, tmp_path / "out", *NO_FILTER)
    res = trials.iloc[0]
    assert res.status == "ok", res.error
    assert res.pattern == row.true_pattern and res.pattern in PATTERNS
    assert res.fps == pytest.approx(trial["fps"])
    out = tmp_path / "out" / row.trial_id
    markers = pd.read_csv(out / "markers.csv")
    assert list(markers.columns) == ["frame", "time_s", "marker", "x_px", "y_px", "visible",
                                     "likelihood"]
    np.testing.assert_array_equal(_wide(markers, "visible") > 0, given)
    assert (_wide(markers, "visible")[low] == 0).all() and low.sum() > 0
    np.testing.assert_allclose(_wide(markers, "likelihood"), likelihood, atol=1e-12)
    np.testing.assert_allclose(_wide(markers, "x_px")[given], xy[..., 0][given])
    assert np.isnan(_wide(markers, "x_px")[~given]).all()
    assert _compare_angles(out, trial["kin"], given) < 1e-3  # measured ~2e-6 deg
    inputs = json.loads((out / "inputs.json").read_text())
    assert len(inputs["inputs"]["markers_sha256"]) == 64
    assert inputs["inputs"]["video_sha256"] is None
    # --resume reuses the result; a changed marker file is analysed again
    before = (out / "inputs.json").stat().st_mtime_ns
    _analyze(manifest, tmp_path / "out", "--resume", *NO_FILTER)
    assert (out / "inputs.json").stat().st_mtime_ns == before
    likelihood[0, 0] = 0.0
    write_dlc_csv(dlc, xy, likelihood, names)
    _analyze(manifest, tmp_path / "out", "--resume", *NO_FILTER)
    assert (out / "inputs.json").stat().st_mtime_ns != before
    assert json.loads((out / "inputs.json").read_text())["inputs"]["markers_sha256"] != \
        inputs["inputs"]["markers_sha256"]


def test_multi_animal_dlc_reads_the_individual_of_the_manifest(trial, tmp_path):
    row, truth = trial["row"], trial["markers"]
    names = DEFAULT_MARKER_SET.names
    xy = np.stack([_wide(truth, "x_px"), _wide(truth, "y_px")], axis=-1)
    visible = _wide(truth, "visible") > 0
    decoy = xy[::-1] * 0.5 + 7.0  # another hand, first in the file
    both = np.stack([decoy, xy], axis=1)
    lik = np.stack([np.ones(visible.shape), np.where(visible, 0.9, 0.0)], axis=1)
    dlc = tmp_path / "ma.csv"
    write_madlc_csv(dlc, both, lik, names, ("other", "subject"))
    manifest = _manifest(tmp_path / "manifest.csv", "markers,fps,individual",
                         f"{_base_values(row)},{dlc.name},{trial['fps']!r},subject")
    res = _analyze(manifest, tmp_path / "out", *NO_FILTER).iloc[0]
    assert res.status == "ok", res.error
    assert res.pattern == row.true_pattern and res.individual == "subject"
    assert _compare_angles(tmp_path / "out" / row.trial_id, trial["kin"], visible) < 1e-3
    bad = _manifest(tmp_path / "bad.csv", "markers,fps,individual",
                    f"{_base_values(row)},{dlc.name},30,nobody")
    res = _analyze(bad, tmp_path / "out2").iloc[0]
    assert res.status == "error" and str(dlc) in res.error and "nobody" in res.error


def _tilted_axes() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Table x, table y (up) and an origin in a lab frame with up = +z: the plane is turned
    30 deg about z and leans 20 deg from the vertical."""
    a, b = np.deg2rad(30.0), np.deg2rad(20.0)
    ex = np.array([np.cos(a), np.sin(a), 0.0])
    n0 = np.array([-np.sin(a), np.cos(a), 0.0])
    ey = np.cos(b) * np.array([0.0, 0.0, 1.0]) + np.sin(b) * n0
    return ex, ey, np.array([250.0, -400.0, 730.0])


@pytest.mark.parametrize("plane", ["fit", "axes"])
def test_trc_in_a_tilted_lab_plane_gives_the_truth_angles(trial, tmp_path, plane):
    row, kin = trial["row"], trial["kin"]
    names = DEFAULT_MARKER_SET.names
    xy_mm = np.stack([kin[[f"{n}_x_mm" for n in names]].to_numpy(),
                      kin[[f"{n}_y_mm" for n in names]].to_numpy()], axis=-1)
    present = _wide(trial["markers"], "visible") > 0
    ex, ey, origin = _tilted_axes()
    xyz = origin + xy_mm[..., :1] * ex + xy_mm[..., 1:] * ey
    trc = tmp_path / "trial.trc"
    write_trc(trc, xyz, present, names, trial["fps"])
    ms = tmp_path / "set.toml"
    text = DEFAULT_TOML.read_text(encoding="utf-8")
    if plane == "fit":
        text += '\n[projection]\nplane = "fit"\nup_axis = "z"\n'
    else:
        text += (f"\n[projection]\nx_axis = {list(map(float, ex))}\n"
                 f"y_axis = {list(map(float, ey))}\n")
    ms.write_text(text, encoding="utf-8")
    manifest = _manifest(tmp_path / "manifest.csv", "markers,marker_set",
                         f"{_base_values(row, scale=False)},{trc.name},{ms.name}")
    trials = _analyze(manifest, tmp_path / "out", *NO_FILTER)
    res = trials.iloc[0]
    assert res.status == "ok", res.error
    assert res.pattern == row.true_pattern
    out = tmp_path / "out" / row.trial_id
    markers = pd.read_csv(out / "markers.csv")
    assert {"x_mm", "y_mm", "likelihood"} <= set(markers.columns)
    assert markers.x_px.isna().all() and markers.y_px.isna().all()
    np.testing.assert_array_equal(_wide(markers, "visible") > 0, present)
    # table frame = the truth's up to a shift (projection about the lab origin)
    shift = _wide(markers, "x_mm")[present] - xy_mm[..., 0][present]
    np.testing.assert_allclose(shift, shift[0], atol=1e-4)
    assert _compare_angles(out, kin, present) < 1e-3  # measured ~8e-6 deg
    assert np.isnan(pd.to_numeric(trials.mm_per_px, errors="coerce")).all()


@pytest.mark.parametrize("suffix", [".csv", ".h5"])
def test_real_deeplabcut_labels_run_to_ok_or_a_clear_error(tmp_path, suffix):
    real = REAL_DLC.with_suffix(suffix)
    ms = tmp_path / "mouse.toml"
    ms.write_text(
        '[object]\ncenter = "stick"\nrim = "stick_top"\n\n'
        '[chains.paw]\nsign = 1\nmarkers = ["hand", "finger", "tongue"]\n'
        'joint_angles = ["theta_p1"]\ntip_angle = "theta_pa"\n\n'
        '[aliases]\nhand = "Hand"\nfinger = "Finger1"\ntongue = "Tongue"\n'
        'stick = "Joystick1"\nstick_top = "Joystick2"\n', encoding="utf-8")
    manifest = _manifest(tmp_path / "manifest.csv", "markers,fps,marker_set",
                         f"mouse,0.1,20,circle,30,paper,{real},30,{ms.name}")
    trials = _analyze(manifest, tmp_path / "out")
    res = trials.iloc[0]
    assert res.status in ("ok", "error")
    if res.status == "error":
        assert "internal error" not in res.error and "Traceback" not in res.error
        assert str(real) in res.error
    else:
        markers = pd.read_csv(tmp_path / "out" / "mouse" / "markers.csv")
        assert set(markers.marker) == {"hand", "finger", "tongue", "stick", "stick_top"}
        assert res.n_frames == markers.frame.nunique() and res.fps == 30.0


def test_row_errors_name_the_file(tmp_path, trial):
    row = trial["row"]
    other = tmp_path / "markers.xyz"
    other.write_text("x\n", encoding="utf-8")
    dlc = tmp_path / "t.csv"
    write_dlc_csv(dlc, np.zeros((3, 1, 2)) + 5.0, np.ones((3, 1)), ("wrist",))
    lines = [
        f"{BASE_COLUMNS},video,markers,fps",
        f"none,{_base_values(row).split(',', 1)[1]},,,",
        f"ext,{_base_values(row).split(',', 1)[1]},,{other.name},",
        f"alias,{_base_values(row).split(',', 1)[1]},,{dlc.name},30",
        f"nofps,{_base_values(row).split(',', 1)[1]},,{dlc.name},",
    ]
    manifest = tmp_path / "manifest.csv"
    manifest.write_text("\n".join(lines) + "\n", encoding="utf-8")
    trials = _analyze(manifest, tmp_path / "out").set_index("trial_id")
    assert (trials.status == "error").all()
    assert "neither" in trials.error["none"] or "both empty" in trials.error["none"]
    assert str(other) in trials.error["ext"] and ".xyz" in trials.error["ext"]
    assert str(dlc) in trials.error["alias"] and "index_mcp" in trials.error["alias"]
    assert "[aliases]" in trials.error["alias"]
    assert str(dlc) in trials.error["nofps"] and "fps" in trials.error["nofps"]
    assert str(manifest) in trials.error["none"]



def test_analyze_markers_api_reads_a_dlc_file_like_the_manifest_row(trial, tmp_path):
    """``humanobs.analyze_markers`` (the Python API) gives the same files as ``analyze``."""
    import humanobs

    row, truth = trial["row"], trial["markers"]
    names = DEFAULT_MARKER_SET.names
    xy = np.stack([_wide(truth, "x_px"), _wide(truth, "y_px")], axis=-1)
    visible = _wide(truth, "visible") > 0
    dlc = tmp_path / f"{row.trial_id}.csv"
    write_dlc_csv(dlc, xy, np.where(visible, 0.95, 0.0), names)
    manifest = _manifest(tmp_path / "manifest.csv", "markers,fps",
                         f"{_base_values(row)},{dlc.name},{trial['fps']!r}")
    _analyze(manifest, tmp_path / "cli")
    res = humanobs.analyze_markers(
        dlc, mm_per_px=float(row.mm_per_px), fps=trial["fps"],
        hand_span_mm=float(row.hand_span_mm), object_shape=row.object_shape,
        object_circumference_mm=float(row.object_circumference_mm), surface=row.surface,
        out=tmp_path / "api")
    assert res.trial_id == row.trial_id and res.pattern == row.true_pattern
    for name in ("markers.csv", "kinematics.csv"):
        assert (tmp_path / "api" / row.trial_id / name).read_bytes() == \
            (tmp_path / "cli" / row.trial_id / name).read_bytes()
    with pytest.raises(humanobs.HumanobsError, match="fps"):
        humanobs.analyze_markers(dlc, mm_per_px=1.0, hand_span_mm=180.0, object_shape="circle",
                                 object_circumference_mm=60.0, surface="paper")
