"""Errors raised by the wiring layer itself (bad command-line use, unusable output folders)."""


class ScalegraspError(RuntimeError):
    """A user error detected by the CLI / batch layer; printed as ``error: ...``, exit code 2."""
