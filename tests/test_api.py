"""The package-level Python API as a user would guess it (issue 11, item 6).

* the doctest ``Examples`` of every package docstring and of the API modules run and pass;
* every name in each package's ``__all__`` resolves, to the same object in any import order, and
  none is shadowed by a submodule of the same name;
* ``import humanobs|robot|scalegrasp`` stays light (no OpenCV / MuJoCo / pandas at import);
* the wrappers give what the functions they wrap give (analyze_video vs ``scalegrasp analyze``,
  run_plan vs ``robot.replay.replay``, simulate_strategy vs ``robot.simulate.simulate``), and
  bad arguments raise the package's error naming the argument.
"""

from __future__ import annotations

import doctest
import importlib
import json
import math
import pkgutil
import subprocess
import sys
import types

import pandas as pd
import pytest

PACKAGES = ("humanobs", "transfer", "robot", "scalegrasp")
DOCTEST_MODULES = (*PACKAGES, "humanobs.api", "transfer.api", "robot.api")


def _module(name: str) -> types.ModuleType:
    """``name`` imported, checked to be the project's module and not a namespace package of the
    same name somewhere on ``sys.path`` (the test folders are named ``test_<package>`` so that
    they cannot shadow the packages)."""
    mod = importlib.import_module(name)
    assert getattr(mod, "__file__", None) is not None, (
        f"{name!r} resolved to the namespace package {list(mod.__path__)}: the test folder "
        "shadows the installed package")
    return mod


# --------------------------------------------------------------------------- doctests

@pytest.mark.parametrize("module", DOCTEST_MODULES)
def test_docstring_examples_run(module):
    mod = _module(module)
    result = doctest.testmod(mod, optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE,
                             raise_on_error=False, report=True)
    assert result.attempted >= 3, f"{module} has no doctest examples"
    assert result.failed == 0, f"{module}: {result.failed} of {result.attempted} examples failed"


@pytest.mark.parametrize("package", PACKAGES)
def test_package_docstring_names_its_entry_points_and_has_examples(package):
    doc = _module(package).__doc__
    assert "Main entry points:" in doc and "Examples:" in doc
    # no sentence broken after a word onto a line of its own (the old "and\nobject pose")
    lines = [line.strip() for line in doc.split("Examples:")[0].splitlines()]
    for before, line, after in zip(lines, lines[1:], lines[2:], strict=False):
        assert not (before and after and len(line.split()) == 1), (package, before, line, after)


# --------------------------------------------------------------------------- exports

@pytest.mark.parametrize("package", PACKAGES)
def test_every_exported_name_resolves_and_is_no_submodule(package):
    mod = _module(package)
    submodules = {m.name for m in pkgutil.iter_modules(mod.__path__)}
    for name in mod.__all__:
        value = getattr(mod, name)
        assert not isinstance(value, types.ModuleType), f"{package}.{name} is a module"
        assert name not in submodules, f"{package}.{name} is also the submodule {package}.{name}"
        assert getattr(mod, name) is value


def _run_python(code: str) -> str:
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          check=False, timeout=300)
    assert proc.returncode == 0, proc.stderr
    return proc.stdout


def test_exports_resolve_to_the_same_objects_in_a_fresh_interpreter_whatever_the_order():
    # robot.simulate used to be the function before `robot.simulate` (the module) was imported
    # and the module after; the package-level names must not depend on import history.
    out = _run_python(
        "import sys, robot\n"
        "first = robot.simulate\n"
        "run_plan = robot.run_plan\n"
        "import robot.simulate, robot.replay\n"
        "from robot.replay import replay\n"
        "from robot.simulate import simulate\n"
        "assert first is robot.simulate is sys.modules['robot.simulate']\n"
        "assert robot.replay is sys.modules['robot.replay']\n"
        "assert robot.run_plan is run_plan and callable(robot.simulate_strategy)\n"
        "assert callable(replay) and callable(simulate)\n"
        "import humanobs, scalegrasp\n"
        "from humanobs import analyze_video\n"
        "from scalegrasp import analyze_manifest, derive_strategy\n"
        "import scalegrasp.derive\n"
        "assert derive_strategy is scalegrasp.derive.derive_strategy\n"
        "assert analyze_video is humanobs.analyze_video\n"
        "print('ok')\n"
    )
    assert out.strip() == "ok"


def test_importing_the_packages_is_light():
    out = _run_python(
        "import sys\n"
        "import humanobs, scalegrasp\n"
        "heavy = [m for m in ('cv2', 'pandas', 'mujoco', 'matplotlib') if m in sys.modules]\n"
        "import robot, robot.api\n"
        "heavy += [m for m in ('cv2', 'mujoco', 'matplotlib') if m in sys.modules]\n"
        "print(heavy)\n"
    )
    assert out.strip() == "[]"


# --------------------------------------------------------------------------- humanobs

@pytest.fixture(scope="module")
def dam_video(tmp_path_factory):
    """A small synthetic DAM recording (320 x 240, 3 s) with its manifest row and truth."""
    from humanobs.synth import TrialParams, write_trial

    root = tmp_path_factory.mktemp("api_video")
    params = TrialParams(pattern="dam", shape="circle", surface="paper", circumference_mm=63.0,
                         hand_span_mm=180.0, duration_s=3.0, width_px=320, height_px=240)
    row = write_trial(params, root, "s01_c63")
    truth = json.loads((root / "truth" / "s01_c63" / "events.json").read_text())
    return root, row, params, truth


def _kwargs(root, row):
    return dict(mm_per_px=row["mm_per_px"], hand_span_mm=row["hand_span_mm"],
                object_shape=row["object_shape"],
                object_circumference_mm=row["object_circumference_mm"],
                surface=row["surface"], markers_init=root / row["markers_init"])


def test_analyze_video_finds_the_true_pattern_and_onset(dam_video):
    import humanobs

    root, row, params, truth = dam_video
    trial = humanobs.analyze_video(root / row["video"], **_kwargs(root, row))
    assert isinstance(trial, humanobs.TrialResult)
    assert trial.trial_id == "s01_c63" and trial.trial_dir is None
    assert trial.pattern == truth["pattern"] == "dam"
    assert abs(trial.T_a_s - truth["T_a_s"]) * params.fps < 3.0  # within 3 frames of the truth
    assert trial.d_h == pytest.approx(63.0 / 180.0, rel=1e-12)
    assert len(trial.kinematics) == params.n_frames
    assert trial.kinematics["time_s"].to_numpy() == pytest.approx(
        trial.kinematics["frame"].to_numpy() / params.fps)
    assert len(trial.markers) == params.n_frames * trial.markers["marker"].nunique()
    assert trial.events["pattern"] == "dam" and trial.events["T_a_s"] == trial.T_a_s


def test_analyze_video_writes_what_scalegrasp_analyze_writes(dam_video, tmp_path):
    import humanobs
    import scalegrasp

    root, row, _params, _truth = dam_video
    manifest = root / "manifest.csv"
    pd.DataFrame([row]).to_csv(manifest, index=False)
    summary = scalegrasp.analyze_manifest(str(manifest), str(tmp_path / "batch"))
    assert (summary.n_ok, summary.n_error) == (1, 0)
    trial = humanobs.analyze_video(str(root / row["video"]), out=tmp_path / "one",
                                   **_kwargs(root, row))
    assert trial.trial_dir == tmp_path / "one" / "s01_c63"
    batch_dir = tmp_path / "batch" / "s01_c63"
    for name in ("markers.csv", "kinematics.csv", "events.json"):
        assert (trial.trial_dir / name).read_bytes() == (batch_dir / name).read_bytes(), name
    assert (trial.trial_dir / "inputs.json").is_file()
    assert not (tmp_path / "one" / "trials.csv").exists()
    batch_row = summary.rows[0]
    for key in ("pattern", "T_a_s", "initial_adjustment", "n_frames", "d_h"):
        assert trial.row[key] == batch_row[key], key
    pd.testing.assert_frame_equal(trial.kinematics, pd.read_csv(batch_dir / "kinematics.csv"))


def test_analyze_video_default_trial_id_is_the_safe_video_stem(dam_video, tmp_path):
    import humanobs

    root, row, _params, _truth = dam_video
    video = tmp_path / "my trial (1).avi"
    video.write_bytes((root / row["video"]).read_bytes())
    trial = humanobs.analyze_video(video, out=tmp_path / "out", **_kwargs(root, row))
    assert trial.trial_id == "my_trial_1_"
    assert (tmp_path / "out" / "my_trial_1_" / "events.json").is_file()


@pytest.mark.parametrize(
    ("change", "words"),
    [
        ({"mm_per_px": -1.0}, ("argument 'mm_per_px'", "> 0", "-1")),
        ({"object_shape": "oval"}, ("argument 'object_shape'", "'oval'", "circle, hexagon")),
        ({"surface": "glass"}, ("argument 'surface'", "'glass'", "paper, rubber")),
    ],
)
def test_analyze_video_bad_argument_names_it(dam_video, change, words):
    import humanobs

    root, row, _params, _truth = dam_video
    kwargs = _kwargs(root, row) | change
    with pytest.raises(humanobs.TrialSpecError) as err:
        humanobs.analyze_video(root / row["video"], **kwargs)
    for w in words:
        assert w in str(err.value)


def test_analyze_video_failures_raise_with_the_file_and_the_problem(dam_video, tmp_path):
    import humanobs

    root, row, _params, _truth = dam_video
    missing = tmp_path / "nope.avi"
    with pytest.raises(humanobs.HumanobsError, match="nope.avi: video file does not exist"):
        humanobs.analyze_video(missing, **_kwargs(root, row))
    bad_init = tmp_path / "init.csv"
    bad_init.write_text("marker,x_px,y_px\nnot_a_marker,1,2\n")
    with pytest.raises(humanobs.HumanobsError, match="init.csv"):
        humanobs.analyze_video(root / row["video"], **(_kwargs(root, row)
                                                       | {"markers_init": bad_init}))
    (tmp_path / "file").write_text("")
    with pytest.raises(humanobs.HumanobsError, match="not a folder"):
        humanobs.analyze_video(root / row["video"], out=tmp_path / "file", **_kwargs(root, row))


# --------------------------------------------------------------------------- transfer

@pytest.mark.parametrize(
    ("shape", "circumference"),
    [
        ("circle", lambda h: math.pi * h),
        ("square", lambda h: 4.0 * h),
        ("rectangle", lambda h: 4.0 * h),
        ("hexagon", lambda h: 6.0 * h / math.sqrt(3.0)),          # side = H / sqrt(3)
        ("triangle", lambda h: 3.0 * 2.0 * h / math.sqrt(3.0)),   # side = 2 H / sqrt(3)
    ],
)
def test_make_column_has_the_height_friction_and_circumference_asked_for(shape, circumference):
    import transfer

    col = transfer.make_column(shape, h_object_mm=24.0, mu=0.4, mass_kg=0.05, length_mm=80.0)
    assert col.h_object_mm == pytest.approx(24.0, rel=1e-12)
    assert col.circumference_mm == pytest.approx(circumference(24.0), rel=1e-12)
    assert math.tan(math.radians(col.alpha_deg)) == pytest.approx(0.4, rel=1e-12)
    assert (col.mass_kg, col.length_mm) == (0.05, 80.0)


def test_make_column_rejects_bad_values_naming_them():
    import transfer

    with pytest.raises(transfer.InvalidObject, match="unknown shape 'oval'.*circle"):
        transfer.make_column("oval", h_object_mm=20.0, mu=0.3)
    with pytest.raises(transfer.InvalidObject, match="`mu`"):
        transfer.make_column("circle", h_object_mm=20.0, mu=0.0)
    with pytest.raises(transfer.InvalidObject, match="h_object_mm"):
        transfer.make_column("circle", h_object_mm=-1.0, mu=0.3)


# --------------------------------------------------------------------------- robot

@pytest.fixture(scope="module")
def plan():
    import transfer

    return transfer.make_plan(transfer.make_column("circle", h_object_mm=20.0, mu=0.3),
                              transfer.Hand.preset("thesis"))


def _without_wall(result: dict) -> dict:
    return {k: v for k, v in result.items() if k != "wall_s"}


def test_run_plan_is_replay_with_the_cli_options(plan, tmp_path):
    import robot
    from robot.model import ModelOptions
    from robot.replay import ReplayOptions, replay

    # a short run (it times out): the same steps through the same executors
    got = robot.run_plan(plan, max_sim_s=2.0, mode="ggs", timestep_s=0.0005)
    want = replay(plan, options=ReplayOptions(max_sim_s=2.0, mode="ggs",
                                              model=ModelOptions(timestep_s=0.0005)))
    assert got["status"] == "timeout" and got["mode"] == "ggs"
    assert got["sim_steps"] == round(2.0 / 0.0005)
    assert json.dumps(_without_wall(got), default=str) == json.dumps(_without_wall(want),
                                                                     default=str)
    path = tmp_path / "plan.json"
    path.write_text(plan.to_json())
    from_file = robot.run_plan(str(path), max_sim_s=2.0, mode="ggs", timestep_s=0.0005)
    assert json.dumps(_without_wall(from_file), default=str) == json.dumps(_without_wall(got),
                                                                           default=str)


def test_run_plan_bad_arguments_raise_robot_errors(plan, tmp_path):
    import robot

    with pytest.raises(robot.InvalidCommand, match="`plan` must be a transfer.Plan"):
        robot.run_plan({"column": "circle"})
    with pytest.raises(robot.InvalidCommand, match="missing.json"):
        robot.run_plan(tmp_path / "missing.json")
    with pytest.raises(robot.InvalidCommand, match="auto, ggs, flow"):
        robot.run_plan(plan, mode="fast")


def test_simulate_strategy_is_simulate_with_the_named_strategy():
    import robot
    import transfer
    from robot.model import ModelOptions
    from robot.simulate import SimOptions, simulate
    from robot.strategies.registry import make_strategy

    col = transfer.make_column("circle", h_object_mm=32.0, mu=0.7)
    got = robot.simulate_strategy(col, "sliding", tau_norm=(2.5, 1.5), max_sim_s=1.0,
                                  timestep_s=0.0005)
    want = simulate(transfer.Hand.preset("thesis"), col,
                    make_strategy("sliding", col, tau_norm=(2.5, 1.5)),
                    options=SimOptions(max_sim_s=1.0, model=ModelOptions(timestep_s=0.0005)))
    assert got.status == "timeout" and got.sim_steps == round(1.0 / 0.0005)
    assert json.dumps(_without_wall(got.to_dict()), default=str) == json.dumps(
        _without_wall(want.to_dict()), default=str)
    ch2 = robot.simulate_strategy(col, make_strategy("direct", col), max_sim_s=0.5,
                                  hand=transfer.Hand.preset("thesis-ch2"))
    assert ch2.strategy == "direct" and ch2.sim_time_s == pytest.approx(0.5, abs=0.01)


def test_simulate_strategy_bad_arguments_raise_robot_errors():
    import robot
    import transfer
    from robot.strategies.registry import make_strategy

    col = transfer.make_column("circle", h_object_mm=32.0, mu=0.7)
    with pytest.raises(robot.InvalidCommand, match="unknown strategy 'grab'.*sliding"):
        robot.simulate_strategy(col, "grab")
    with pytest.raises(robot.InvalidCommand, match="dam"):
        robot.simulate_strategy(col, "sliding", k_theta_Nm_per_rad=0.1)
    with pytest.raises(robot.InvalidCommand, match="strategy given by name"):
        robot.simulate_strategy(col, make_strategy("direct", col), tau_norm=(1.0, 1.0))
    with pytest.raises(robot.InvalidCommand, match="`strategy` must be a name"):
        robot.simulate_strategy(col, 3)
    with pytest.raises(robot.InvalidCommand, match="`column` must be a transfer.Column"):
        robot.simulate_strategy("circle", "sliding")
    with pytest.raises(robot.InvalidCommand, match="max_sim_s"):
        robot.simulate_strategy(col, "sliding", max_sim_s=0.0)


# --------------------------------------------------------------------------- scalegrasp

def test_analyze_manifest_reports_bad_inputs_with_the_package_errors(tmp_path):
    import humanobs
    import scalegrasp

    with pytest.raises(humanobs.ManifestError, match="manifest file does not exist"):
        scalegrasp.analyze_manifest(tmp_path / "none.csv", tmp_path / "out")
    (tmp_path / "m.csv").write_text("trial_id,video\n")
    with pytest.raises(humanobs.ManifestError, match="missing required column"):
        scalegrasp.analyze_manifest(tmp_path / "m.csv", tmp_path / "out")
    with pytest.raises(scalegrasp.ScalegraspError, match="results folder"):
        scalegrasp.derive_strategy(tmp_path / "no_results")
