"""One figure style for every plot the project writes, and one way to save them.

Every figure function in ``humanobs``, ``transfer``, ``robot`` and ``scalegrasp`` draws inside
:func:`styled` (or creates its figure with :func:`new_figure`) and saves with :func:`save_figure`,
so that all figures share size, fonts and resolution, and each PNG gets a vector copy for papers.

* Sizes are in inches at :data:`DPI` (150 dots per inch): :data:`SINGLE_WIDTH_IN` for one panel,
  :data:`DOUBLE_WIDTH_IN` for a row of panels.
* :func:`save_figure` writes the file named (format from its suffix) atomically and, for a
  ``.png``, a ``.pdf`` beside it (``vector=False`` to skip); PDF and SVG carry no creation date,
  so the same inputs give the same bytes.
* The figures are made with matplotlib's object API (``matplotlib.figure.Figure``), never through
  pyplot's global figure manager, so they work in worker processes and need no display.

Examples:
    >>> import tempfile, pathlib
    >>> fig, ax = new_figure()
    >>> _ = ax.plot([0, 1], [0, 1], label="y = x")
    >>> out = pathlib.Path(tempfile.mkdtemp()) / "line.png"
    >>> [p.suffix for p in save_figure(fig, out)]
    ['.png', '.pdf']
"""

from __future__ import annotations

import contextlib
from collections.abc import Iterator
from pathlib import Path
from typing import Any

DPI = 150
SINGLE_WIDTH_IN = 5.0
DOUBLE_WIDTH_IN = 9.0
DEFAULT_ASPECT = 0.72

#: matplotlib rcParams of the project style (applied inside :func:`styled` only).
RC: dict[str, Any] = {
    "figure.dpi": DPI,
    "savefig.dpi": DPI,
    "savefig.bbox": "tight",
    "savefig.pad_inches": 0.05,
    "font.size": 9.0,
    "axes.titlesize": 9.5,
    "axes.labelsize": 9.0,
    "xtick.labelsize": 8.0,
    "ytick.labelsize": 8.0,
    "legend.fontsize": 8.0,
    "legend.framealpha": 0.85,
    "axes.grid": False,
    "axes.spines.top": False,
    "axes.spines.right": False,
    "lines.linewidth": 1.3,
    "lines.markersize": 5.0,
    "image.cmap": "viridis",
    "pdf.fonttype": 42,   # TrueType in PDFs: editable text, accepted by journals
    "svg.fonttype": "none",
    "svg.hashsalt": "scalegrasp",
}

_NO_DATE = {".pdf": {"CreationDate": None, "ModDate": None}, ".svg": {"Date": None}}


@contextlib.contextmanager
def styled() -> Iterator[None]:
    """Context in which figures are created and drawn with the project style."""
    import matplotlib as mpl

    with mpl.rc_context(RC):
        yield


def new_figure(nrows: int = 1, ncols: int = 1, /, *, width_in: float | None = None,
               height_in: float | None = None, **subplots_kw: Any) -> tuple[Any, Any]:
    """A ``(Figure, axes)`` pair in the project style (not registered with pyplot).

    Args:
        nrows, ncols: the grid of axes (as ``Figure.subplots``).
        width_in: figure width [in]; default :data:`SINGLE_WIDTH_IN` for one column of panels,
            :data:`DOUBLE_WIDTH_IN` otherwise.
        height_in: figure height [in]; default ``width_in * DEFAULT_ASPECT * nrows / ncols``
            (at least 2.6 in per row).
        **subplots_kw: passed to ``Figure.subplots`` (``sharex``, ``squeeze``, ...).

    Returns:
        The figure and what ``Figure.subplots`` returns (one Axes, or an array of them).
    """
    from matplotlib.figure import Figure

    if nrows < 1 or ncols < 1:
        raise ValueError(f"nrows and ncols must be >= 1, got {nrows} x {ncols}")
    width = width_in if width_in is not None else (SINGLE_WIDTH_IN if ncols == 1
                                                   else DOUBLE_WIDTH_IN)
    height = height_in if height_in is not None else max(
        2.6 * nrows, width * DEFAULT_ASPECT * nrows / ncols)
    with styled():
        fig = Figure(figsize=(width, height), layout="constrained")
        axes = fig.subplots(nrows, ncols, **subplots_kw)
    return fig, axes


def save_figure(fig: Any, path: str | Path, /, *, vector: bool = True) -> list[Path]:
    """Save ``fig`` atomically in the project style; for a PNG also a PDF beside it.

    Args:
        fig: a matplotlib ``Figure``.
        path: the output file; its suffix chooses the format (``.png`` if it has none).
        vector: with a ``.png`` path, also write ``<path>.pdf`` (same stem) for papers.

    Returns:
        The paths written, the named one first.
    """
    from scalegrasp_common.io import write_with

    path = Path(path)
    fmt = path.suffix.lstrip(".").lower() or "png"
    targets = [path]
    if vector and fmt == "png":
        targets.append(path.with_suffix(".pdf"))
    with styled():
        for target in targets:
            suffix = target.suffix.lower() if target.suffix else ".png"
            kind = suffix.lstrip(".")
            meta = _NO_DATE.get(suffix)
            write_with(target, lambda tmp, kind=kind, meta=meta: fig.savefig(
                tmp, format=kind, metadata=meta))
    return targets
