"""scalegrasp: the wiring layer (CLI, batch executor, reports, demo) over the three packages.

``humanobs`` (videos -> grasp patterns), ``transfer`` (observations and objects -> robot plans)
and ``robot`` (plans -> grasps on the simulated hand) are used on their own; ``scalegrasp`` joins
them where a step needs more than one of them.

Main entry points:

* :func:`analyze_manifest` - every trial of a manifest -> ``DIR/trials.csv`` and per-trial files
  (``scalegrasp analyze``); one video alone: :func:`humanobs.analyze_video`.
* :func:`derive_strategy` - an analysis folder -> a :class:`transfer.ObservedStrategy`: the
  scale-dependent boundaries, the DAM ramp and the shapes that need the initial adjustment, with
  evidence (``scalegrasp transfer``); :func:`read_strategy` reads its JSON. The strategy goes to
  ``transfer.make_plan(..., observed=strategy)``.
* :func:`scalegrasp.cli.main` - the command line (``scalegrasp COMMAND ...``) as a function.

Examples:
    Analyse a small synthetic study and derive the robot strategy from it:

    >>> import tempfile
    >>> from pathlib import Path
    >>> import scalegrasp, transfer
    >>> from humanobs.synth import synthesize
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     manifest = synthesize(Path(tmp) / "recordings", n_trials=4, width_px=320,
    ...                           height_px=240, codecs=("MJPG",))
    ...     summary = scalegrasp.analyze_manifest(manifest, Path(tmp) / "results")
    ...     strategy = scalegrasp.derive_strategy(Path(tmp) / "results")
    >>> summary.n_ok, summary.n_error
    (4, 0)
    >>> [row["pattern"] for row in summary.rows]
    ['direct', 'sliding', 'rolling', 'regrasping']
    >>> strategy.sources["direct_min_d"]     # 4 trials are too few to move a boundary
    'default'
    >>> column = transfer.make_column("circle", h_object_mm=20.0, mu=0.3)
    >>> plan = transfer.make_plan(column, transfer.Hand.preset("thesis"), observed=strategy)
    >>> plan.strategy_names
    ('dam', 'sliding')
"""

from __future__ import annotations

import importlib
from typing import Any

from scalegrasp.errors import ScalegraspError

__version__ = "0.1.0"

_LAZY = {
    "analyze_manifest": "scalegrasp.api",
    "AnalyzeSummary": "scalegrasp.commands.analyze",
    "derive_strategy": "scalegrasp.derive",
    "read_strategy": "scalegrasp.derive",
    "DeriveOptions": "scalegrasp.derive",
}


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        value = getattr(importlib.import_module(_LAZY[name]), name)
        globals()[name] = value  # resolve once
        return value
    raise AttributeError(f"module 'scalegrasp' has no attribute {name!r}")


__all__ = ["ScalegraspError", "__version__", *_LAZY]
