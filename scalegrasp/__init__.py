"""scalegrasp: the wiring layer (CLI, batch executor, reports, demo) over humanobs, transfer, robot."""

__version__ = "0.1.0"
