"""Every option's ``--help`` shows its default; a bad option is reported by its subcommand."""

from __future__ import annotations

import argparse
import re
from collections.abc import Iterator
from pathlib import PurePath

import pytest

from scalegrasp.cli import build_parser, main

# subcommands whose help strings other engineers own (they may still spell a default by hand)
_OTHERS = ("scalegrasp compare", "scalegrasp demo", "scalegrasp replay")


def _parsers(parser: argparse.ArgumentParser) -> Iterator[argparse.ArgumentParser]:
    """``parser`` and every (nested) subcommand parser below it."""
    yield parser
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for sub in dict.fromkeys(action.choices.values()):  # aliases: once
                yield from _parsers(sub)


def _shown(value: object) -> str:
    """How a person writes the default on the command line: 0.04, 20, 5 30, circle."""
    if isinstance(value, float):
        return repr(value).removesuffix(".0") if value == int(value) else repr(value)
    if isinstance(value, (list, tuple)):
        return " ".join(_shown(v) for v in value)
    if isinstance(value, PurePath):
        return str(value)
    return str(value)


def _option_help(parser: argparse.ArgumentParser, action: argparse.Action) -> str:
    """The help text of one option as ``--help`` prints it, on one line."""
    text = parser.format_help()
    flags = ", ".join(action.option_strings)
    # an entry starts at "  --flag ..." and runs to the next entry or the end
    start = text.index(f"  {flags}")
    rest = text[start + 2 + len(flags):]
    nxt = re.search(r"\n  -", rest)
    return " ".join((rest[: nxt.start()] if nxt else rest).split())


def _options_with_defaults() -> list[tuple[str, argparse.ArgumentParser, argparse.Action]]:
    out = []
    for p in _parsers(build_parser()):
        for a in p._actions:
            if (a.option_strings and a.default is not None and a.default is not argparse.SUPPRESS
                    and not isinstance(a.default, bool) and a.help is not argparse.SUPPRESS):
                out.append((f"{p.prog} {a.option_strings[-1]}", p, a))
    return out


OPTIONS = _options_with_defaults()


def test_the_walk_reaches_nested_subcommands():
    names = {name for name, _, _ in OPTIONS}
    assert "scalegrasp sweep torque-map --shape" in names
    assert "scalegrasp model export --timestep-s" in names
    assert len(OPTIONS) > 40


@pytest.mark.parametrize(("name", "parser", "action"), OPTIONS, ids=[n for n, _, _ in OPTIONS])
def test_every_option_with_a_default_shows_it_in_help(name, parser, action):
    text = _option_help(parser, action)
    assert f"(default: {_shown(action.default)})" in text, text
    if not parser.prog.startswith(_OTHERS):
        assert text.count("default") == 1, f"{name}: the default is spelled twice: {text}"


@pytest.mark.parametrize(
    ("argv", "flag", "shown"),
    [
        (["simulate"], "--max-sim-s", "20"),
        (["simulate"], "--timestep-s", "0.001"),
        (["simulate"], "--control-period-s", "0.005"),
        (["spcm-map"], "--mass-kg", "0.04"),
        (["sweep", "torque-map"], "--shape", "circle"),
        (["sweep", "torque-map"], "--strategy", "sliding"),
        (["sweep", "torque-map"], "--hand", "thesis-ch2"),
        (["analyze"], "--workers", "1"),
    ],
)
def test_the_defaults_the_issue_names(capsys, argv, flag, shown):
    assert main([*argv, "--help"]) == 0  # --help returns 0, it does not raise SystemExit
    text = " ".join(capsys.readouterr().out.split())
    entry = text[text.index(f" {flag} "):]
    entry = entry[: entry.find(" --", len(flag) + 2)]
    assert f"(default: {shown})" in entry


def test_a_bad_value_is_reported_by_the_subcommand_with_its_usage(tmp_path, capsys):
    argv = ["sweep", "torque-map", "--grid", "0", "--csv", str(tmp_path / "m.csv"),
            "--out", str(tmp_path / "m.png")]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.startswith("usage: scalegrasp sweep torque-map ")
    assert "scalegrasp sweep torque-map: error: argument --grid: must be an integer >= 1, got 0" \
        in err
    assert not (tmp_path / "m.csv").exists()


@pytest.mark.parametrize("argv", [
    ["plan", "--shape", "circle", "--h-object-mm", "20", "--mu", "0.3", "--out", "p.json"],
    ["model", "export", "--shape", "circle", "--h-object-mm", "20", "--mu", "0.3",
     "--out", "s.xml"],
])
def test_an_unknown_option_is_reported_by_the_subcommand(tmp_path, monkeypatch, capsys, argv):
    monkeypatch.chdir(tmp_path)
    assert main([*argv, "--bogus", "3"]) == 2
    err = capsys.readouterr().err
    prog = "scalegrasp " + " ".join(argv[:2] if argv[0] == "model" else argv[:1])
    assert err.startswith(f"usage: {prog} ")  # not the top-level usage
    assert f"{prog}: error: unrecognized arguments: --bogus 3" in err
    assert list(tmp_path.iterdir()) == []


def test_a_missing_required_option_names_it_with_the_subcommand_usage(capsys):
    assert main(["spcm-map"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("usage: scalegrasp spcm-map ")
    assert "the following arguments are required: --out" in err


def test_version_returns_zero(capsys):
    assert main(["--version"]) == 0
    assert capsys.readouterr().out.startswith("scalegrasp ")
