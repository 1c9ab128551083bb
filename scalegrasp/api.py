"""Package-level entry points of ``scalegrasp``: a whole study, from manifest to robot strategy.

* :func:`analyze_manifest` - every trial of a manifest (``scalegrasp analyze``), a thin layer over
  :func:`scalegrasp.commands.analyze.analyze_manifest` with the library's defaults (no progress
  bar, the default :class:`humanobs.pipeline.AnalyzeOptions`);
* :func:`scalegrasp.derive.derive_strategy` and :func:`scalegrasp.derive.read_strategy`
  (``scalegrasp transfer``) are exported by the package as they are.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

from humanobs.pipeline import AnalyzeOptions
from scalegrasp.commands import analyze as _analyze

if TYPE_CHECKING:
    from scalegrasp.commands.analyze import AnalyzeSummary


def analyze_manifest(
    manifest: str | Path,
    out_dir: str | Path,
    /,
    *,
    options: AnalyzeOptions | None = None,
    workers: int = 1,
    resume: bool = False,
    scheduler: str | None = None,
    progress: bool = False,
) -> AnalyzeSummary:
    """Analyse every trial of a manifest into ``out_dir``, as ``scalegrasp analyze`` does.

    Writes ``out_dir/trials.csv`` (one row per manifest row, in manifest order, with ``status``
    and ``error``) and ``out_dir/<trial_id>/`` (``markers.csv``, ``kinematics.csv``,
    ``events.json``, ``inputs.json``) for every trial analysed without error. A bad trial is an
    error row, never an exception; the other trials complete.

    Args:
        manifest: The manifest CSV (README, "Record and describe"; paths relative to its folder).
        out_dir: Output folder (created if missing).
        options: Tracking and kinematics options (default :class:`AnalyzeOptions`).
        workers: Local worker processes (>= 1).
        resume: Reuse the results of trials whose inputs and outputs are unchanged.
        scheduler: A Dask scheduler address (``tcp://HOST:PORT``) to run the trials on instead of
            local processes (README, "Running on a cluster").
        progress: Show a progress bar on stderr.

    Returns:
        The summary: ``trials_csv``, ``rows`` (the ``trials.csv`` rows), ``n_ok``, ``n_error``,
        ``n_resumed``; ``line()`` is the one-line account ``scalegrasp analyze`` prints.

    Raises:
        ManifestError: The manifest is missing or lacks required columns.
        ScalegraspError: ``out_dir`` is not a folder, ``workers`` < 1, or the scheduler cannot be
            used.

    Examples:
        See the package docstring of :mod:`scalegrasp` (manifest -> trials -> strategy).
    """
    return _analyze.analyze_manifest(
        Path(manifest).expanduser(), Path(out_dir).expanduser(),
        AnalyzeOptions() if options is None else options,
        workers=workers, resume=resume, progress=progress, scheduler=scheduler,
    )
