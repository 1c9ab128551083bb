"""Exceptions of the robot package."""


class RobotError(RuntimeError):
    """Root of all robot errors."""


class InvalidCommand(RobotError, ValueError):
    """A driver command or simulation parameter is out of range."""


class RenderError(RobotError):
    """Headless rendering is not available (no EGL/OSMesa)."""
