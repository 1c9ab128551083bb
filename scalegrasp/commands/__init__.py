"""CLI subcommands, one module each.

Every module here defines ``NAME`` (the subcommand), ``HELP`` (one line),
``add_arguments(parser)`` and ``run(args) -> int``. :mod:`scalegrasp.cli` discovers them;
heavy imports belong inside ``run`` so that ``scalegrasp --help`` stays fast.
"""
