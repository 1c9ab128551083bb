"""The ``scalegrasp`` command line.

Subcommands live in :mod:`scalegrasp.commands` (one module each, discovered at start-up).

Exit status: 0 on success; 2 for a usage error (a bad option value is reported by the subcommand
that owns the option, with that subcommand's usage) and for a user error (a ``HumanobsError``,
``TransferError``, ``RobotError`` or ``ScalegraspError``, printed as one ``error: ...`` line, never
as a traceback); a batch command returns 1 when the batch ran but some of its items failed
(``analyze``: one or more trials ended in error). Every option's help shows its default
(:class:`HelpFormatter`).

The argument helpers here (:func:`shape_name`, :func:`int_at_least`, :func:`add_shape_argument`)
turn a bad value into a usage error of the owning subcommand.
"""

from __future__ import annotations

import argparse
import importlib
import logging
import pkgutil
import sys
from collections.abc import Callable, Sequence
from pathlib import PurePath
from typing import Any

from scalegrasp import __version__, commands

USAGE_ERROR = 2
"""Exit status of a usage or user error."""


def _user_errors() -> tuple[type[BaseException], ...]:
    from humanobs.exceptions import HumanobsError
    from robot.exceptions import RobotError
    from scalegrasp.errors import ScalegraspError
    from transfer.exceptions import TransferError

    return (HumanobsError, TransferError, RobotError, ScalegraspError)


def format_default(value: Any, /) -> str:
    """An option's default as ``--help`` shows it: ``0.04``, ``20``, ``5 30``, ``thesis``."""
    if isinstance(value, float):
        return f"{value:g}"
    if isinstance(value, (list, tuple)):
        return " ".join(format_default(v) for v in value)
    if isinstance(value, PurePath):
        return str(value)
    return str(value)


def shows_default(action: argparse.Action, /) -> bool:
    """Whether ``--help`` appends ``(default: ...)`` to this action's help.

    Options (not positionals) with a default other than None, a flag's False/True, or SUPPRESS.
    """
    return (bool(action.option_strings) and action.help is not argparse.SUPPRESS
            and action.default is not None and action.default is not argparse.SUPPRESS
            and not isinstance(action.default, bool))


class HelpFormatter(argparse.HelpFormatter):
    """Appends ``(default: X)`` to the help of every option that has a non-None default."""

    def _get_help_string(self, action: argparse.Action) -> str:
        text = action.help or ""
        if shows_default(action):
            shown = format_default(action.default).replace("%", "%%")
            text = f"{text} (default: {shown})" if text else f"(default: {shown})"
        return text


class Parser(argparse.ArgumentParser):
    """The parser of ``scalegrasp`` and of every (nested) subcommand.

    Uses :class:`HelpFormatter`, and a subcommand reports unrecognised arguments itself, with its
    own usage, instead of leaving them to the top-level parser (whose usage does not help).
    """

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        kwargs.setdefault("formatter_class", HelpFormatter)
        super().__init__(*args, **kwargs)

    def parse_known_args(self, args: Sequence[str] | None = None,  # type: ignore[override]
                         namespace: argparse.Namespace | None = None
                         ) -> tuple[argparse.Namespace, list[str]]:
        ns, extras = super().parse_known_args(args, namespace)
        if extras and self.prog != _PROG:
            self.error(f"unrecognized arguments: {' '.join(extras)}")
        return ns, extras


_PROG = "scalegrasp"


def int_at_least(low: int, /) -> Callable[[str], int]:
    """An argparse ``type``: an integer >= ``low`` (a bad value is a usage error)."""

    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(
                f"expected an integer >= {low}, got {text!r}") from None
        if value < low:
            raise argparse.ArgumentTypeError(f"must be an integer >= {low}, got {value}")
        return value

    parse.__name__ = f"integer >= {low}"
    return parse


def shape_names_text() -> str:
    """``circle | hexagon | rectangle | triangle (square = rectangle)``, from the one vocabulary
    :data:`transfer.column.SHAPES` / :data:`transfer.column.SHAPE_ALIASES`."""
    from transfer.column import SHAPE_ALIASES, SHAPES

    aliases = ", ".join(f"{a} = {s}" for a, s in SHAPE_ALIASES.items())
    return " | ".join(SHAPES) + (f" ({aliases})" if aliases else "")


def shape_name(text: str, /) -> str:
    """An argparse ``type``: a cross-section name, returned canonical (``square`` ->
    ``rectangle``); an unknown name is a usage error listing the valid ones."""
    from transfer.column import canonical_shape
    from transfer.exceptions import TransferError

    try:
        return canonical_shape(text.strip().lower())
    except TransferError:
        raise argparse.ArgumentTypeError(
            f"unknown shape {text!r}; valid: {shape_names_text()}") from None


def add_shape_argument(parser: argparse.ArgumentParser, /, *, flag: str = "--shape",
                       required: bool = False, default: str | None = None,
                       nargs: str | None = None, what: str = "cross-section",
                       note: str = "") -> None:
    """``--shape`` (or ``flag``) taking the names of :data:`transfer.column.SHAPES`, one
    vocabulary for every command (and the manifest's ``object_shape``)."""
    kw: dict[str, Any] = {"nargs": nargs} if nargs else {}
    parser.add_argument(flag, type=shape_name, required=required, default=default,
                        metavar="SHAPE", help=f"{what}: {shape_names_text()}"
                        + (f"; {note}" if note else ""), **kw)


def build_parser() -> argparse.ArgumentParser:
    parser = Parser(
        prog=_PROG,
        description="Human grasp observation -> grasp strategies -> a robot hand executing them.",
    )
    parser.add_argument("--version", action="version", version=f"scalegrasp {__version__}")
    parser.add_argument("-v", "--verbose", action="store_true", help="log progress details")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=Parser)
    sub.required = True
    for info in sorted(pkgutil.iter_modules(commands.__path__), key=lambda m: m.name):
        if info.name.startswith("_"):
            continue
        module = importlib.import_module(f"{commands.__name__}.{info.name}")
        p = sub.add_parser(module.NAME, help=module.HELP, description=module.HELP)
        module.add_arguments(p)
        p.set_defaults(_run=module.run)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run ``scalegrasp`` with ``argv`` (default: ``sys.argv[1:]``) and return the exit status.

    ``--help``, ``--version`` and usage errors return their status (0 or 2) instead of raising
    ``SystemExit``.
    """
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:
        if exc.code is None:
            return 0
        return exc.code if isinstance(exc.code, int) else USAGE_ERROR
    logging.basicConfig(
        level=logging.INFO if args.verbose else logging.WARNING,
        format="%(levelname)s %(name)s: %(message)s",
    )
    try:
        return int(args._run(args) or 0)
    except _user_errors() as exc:
        print(f"error: {exc}", file=sys.stderr)
        return USAGE_ERROR
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
