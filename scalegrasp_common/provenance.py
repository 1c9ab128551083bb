"""What produced a result: the versions of scalegrasp and of the libraries that change results.

A simulated grasp is bit-exact only for the same MuJoCo version on the same architecture, and a
tracked marker can move with the OpenCV and numpy releases; so every result file records them.

* :func:`versions` -- ``{"scalegrasp": ..., "mujoco": ..., "numpy": ..., "opencv": ..., ...}``;
* :func:`provenance` -- the block written into result JSON files (``"provenance": {...}``);
* :func:`sidecar_path` / :func:`write_sidecar` -- ``<file>.provenance.json`` beside a CSV, whose
  columns are a contract and cannot take a header comment.

The values contain no time stamps or host names, so two runs with the same inputs and versions still
write identical files.
"""

from __future__ import annotations

import platform
from importlib import metadata
from pathlib import Path
from typing import Any

#: (key in the record, distributions that provide it, tried in order).
RECORDED: tuple[tuple[str, tuple[str, ...]], ...] = (
    ("scalegrasp", ("scalegrasp",)),
    ("mujoco", ("mujoco",)),
    ("numpy", ("numpy",)),
    ("opencv", ("opencv-python-headless", "opencv-python", "opencv-contrib-python-headless",
                "opencv-contrib-python")),
    ("scipy", ("scipy",)),
    ("pandas", ("pandas",)),
)

SIDECAR_SUFFIX = ".provenance.json"


def _version_of(distributions: tuple[str, ...]) -> str | None:
    for name in distributions:
        try:
            return metadata.version(name)
        except metadata.PackageNotFoundError:
            continue
    return None


def versions() -> dict[str, str | None]:
    """Versions of scalegrasp, its result-changing libraries, Python and the machine architecture.

    Returns:
        ``{"scalegrasp": "0.1.0", "mujoco": "4.2.0", "numpy": ..., "opencv": ..., "scipy": ...,
        "pandas": ..., "python": "3.11.7", "machine": "x86_64"}``; a library that is not installed
        is ``None``.

    Examples:
        >>> v = versions()
        >>> sorted(k for k in ("mujoco", "numpy", "python") if k in v)
        ['mujoco', 'numpy', 'python']
    """
    out: dict[str, str | None] = {key: _version_of(dists) for key, dists in RECORDED}
    out["python"] = platform.python_version()
    out["machine"] = platform.machine()
    return out


def provenance(*, command: str | None = None) -> dict[str, Any]:
    """The ``"provenance"`` block of a result file: ``{"versions": ..., "command": ...}``.

    Args:
        command: the command that produced the file (e.g. ``"scalegrasp simulate"``); omitted when
            None. Pass the subcommand, not the full argument list, so paths do not enter results.
    """
    block: dict[str, Any] = {"versions": versions()}
    if command is not None:
        block["command"] = command
    return block


def sidecar_path(path: str | Path, /) -> Path:
    """``results/sweep.csv`` -> ``results/sweep.csv.provenance.json``."""
    path = Path(path)
    return path.with_name(path.name + SIDECAR_SUFFIX)


def write_sidecar(path: str | Path, /, *, command: str | None = None,
                  **extra: Any) -> Path:
    """Write :func:`provenance` (plus ``extra`` keys) beside ``path``; returns the sidecar's path.

    Written atomically, so a reader never sees half a file.
    """
    from scalegrasp_common.io import write_json

    out = sidecar_path(path)
    write_json(out, {**provenance(command=command), **extra})
    return out

