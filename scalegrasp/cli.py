"""The ``scalegrasp`` command line.

Subcommands live in :mod:`scalegrasp.commands` (one module each, discovered at start-up). A user
error (a ``HumanobsError``, ``TransferError``, ``RobotError`` or ``ScalegraspError``) is printed as
one
``error: ...`` line with exit status 2, never as a traceback.
"""

from __future__ import annotations

import argparse
import importlib
import logging
import pkgutil
import sys
from collections.abc import Sequence

from scalegrasp import __version__, commands


def _user_errors() -> tuple[type[BaseException], ...]:
    from humanobs.exceptions import HumanobsError
    from robot.exceptions import RobotError
    from scalegrasp.errors import ScalegraspError
    from transfer.exceptions import TransferError

    return (HumanobsError, TransferError, RobotError, ScalegraspError)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="scalegrasp",
        description="Human grasp observation -> grasp strategies -> a robot hand executing them.",
    )
    parser.add_argument("--version", action="version", version=f"scalegrasp {__version__}")
    parser.add_argument("-v", "--verbose", action="store_true", help="log progress details")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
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
    parser = build_parser()
    args = parser.parse_args(argv)
    logging.basicConfig(
        level=logging.INFO if args.verbose else logging.WARNING,
        format="%(levelname)s %(name)s: %(message)s",
    )
    try:
        return int(args._run(args) or 0)
    except _user_errors() as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
