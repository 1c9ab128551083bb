"""scalegrasp: the wiring layer (CLI, batch executor, reports, demo) over the three packages."""

__version__ = "0.1.0"
