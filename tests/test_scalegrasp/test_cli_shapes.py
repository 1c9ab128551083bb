"""One vocabulary of shape names: every ``--shape`` option, the planner and the manifest."""

from __future__ import annotations

import argparse
import json

import pytest

from humanobs import objects as human_objects
from humanobs.manifest import SHAPE_ALIASES as MANIFEST_ALIASES
from humanobs.manifest import TrialRowError, TrialSpec, read_manifest
from scalegrasp.cli import build_parser, main, shape_name
from transfer.column import SHAPE_ALIASES, SHAPE_NAMES, SHAPES

HEADER = "trial_id,video,mm_per_px,hand_span_mm,object_shape,object_circumference_mm,surface"
SECTION_NAMES = ("circle", "hexagon", "rectangle", "triangle")  # dissertation Fig. 2.1


def _shape_options() -> list[tuple[str, argparse.Action]]:
    out, todo = [], [build_parser()]
    while todo:
        p = todo.pop()
        for a in p._actions:
            if isinstance(a, argparse._SubParsersAction):
                todo.extend(dict.fromkeys(a.choices.values()))
            elif a.dest in ("shape", "shapes"):
                out.append((f"{p.prog} {a.option_strings[0]}", a))
    return out


def test_the_vocabulary_is_the_sections_and_one_documented_alias():
    assert SHAPES == SECTION_NAMES
    assert dict(SHAPE_ALIASES) == {"square": "rectangle"}
    assert SHAPE_NAMES == (*SECTION_NAMES, "square")
    # humanobs does not import transfer: its copy must agree
    assert human_objects.SHAPES == SHAPES and dict(MANIFEST_ALIASES) == dict(SHAPE_ALIASES)


def test_every_shape_option_takes_the_vocabulary():
    options = _shape_options()
    names = {n for n, _ in options}
    assert {"scalegrasp plan --shape", "scalegrasp simulate --shape",
            "scalegrasp model export --shape", "scalegrasp sweep torque-map --shape",
            "scalegrasp sweep objects --shapes"} <= names
    for name, action in options:
        assert action.type is shape_name, name
        for shape in SHAPE_NAMES:
            assert shape in action.help, (name, shape)


@pytest.mark.parametrize("name", SHAPE_NAMES)
def test_plan_and_manifest_accept_the_same_names(tmp_path, name):
    canonical = SHAPE_ALIASES.get(name, name)
    out = tmp_path / "plan.json"
    assert main(["plan", "--shape", name, "--h-object-mm", "40", "--mu", "0.5",
                 "--out", str(out)]) == 0
    section = json.loads(out.read_text())["column"]["section"]
    n_sides = {"circle": None, "hexagon": 6, "triangle": 3, "rectangle": None}[canonical]
    if canonical == "rectangle":  # the dissertation's rectangular objects: a square section
        assert section == {"type": "rectangle", "width_mm": 40.0, "height_mm": 40.0}
    elif canonical == "circle":
        assert section == {"type": "circle", "diameter_mm": 40.0}
    else:
        assert section["type"] == "regular_polygon" and section["n_sides"] == n_sides
    manifest = tmp_path / "m.csv"
    manifest.write_text(f"{HEADER}\nt1,v.avi,0.5,180,{name.upper()},60,paper\n")
    (spec,) = read_manifest(manifest)
    assert isinstance(spec, TrialSpec) and spec.object_shape == canonical


def test_square_plans_exactly_as_rectangle(tmp_path):
    plans = {}
    for name in ("square", "rectangle"):
        out = tmp_path / f"{name}.json"
        assert main(["plan", "--shape", name, "--h-object-mm", "24", "--mu", "0.4",
                     "--out", str(out)]) == 0
        d = json.loads(out.read_text())
        d.pop("provenance")
        plans[name] = d
    assert plans["square"] == plans["rectangle"]


def test_an_unknown_shape_is_rejected_alike_with_the_same_list(tmp_path, capsys):
    assert main(["plan", "--shape", "oval", "--h-object-mm", "20", "--mu", "0.3",
                 "--out", str(tmp_path / "p.json")]) == 2
    cli_err = capsys.readouterr().err
    assert "scalegrasp plan: error: argument --shape: unknown shape 'oval'" in cli_err
    manifest = tmp_path / "m.csv"
    manifest.write_text(f"{HEADER}\nt1,v.avi,0.5,180,oval,60,paper\n")
    (row,) = read_manifest(manifest)
    assert isinstance(row, TrialRowError) and "unknown shape 'oval'" in row.message
    for text in (cli_err, row.message):
        for shape in SHAPE_NAMES:
            assert shape in text, (shape, text)
    assert not (tmp_path / "p.json").exists()


def test_sweep_objects_takes_the_alias(tmp_path):
    args = build_parser().parse_args(["sweep", "objects", "--strategy", "dam", "--shapes",
                                      "square", "circle", "--csv", "a.csv", "--out", "a.png"])
    assert args.shapes == ["rectangle", "circle"]
