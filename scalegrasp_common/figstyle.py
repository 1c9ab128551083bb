"""One figure style for every plot the project writes, and one way to save them.

Every figure function in ``humanobs``, ``transfer``, ``robot`` and ``scalegrasp`` draws inside
:func:`styled` (or creates its figure with :func:`new_figure`) and saves with :func:`save_figure`,
so that all figures share size, fonts and resolution, and each PNG gets a vector copy for papers.

* Sizes are in inches at :data:`DPI` (150 dots per inch): :data:`SINGLE_WIDTH_IN` for one panel,
  :data:`DOUBLE_WIDTH_IN` for a row of panels.
* :func:`save_figure` writes the file named (format from its suffix) atomically and, for a
  ``.png``, a ``.pdf`` beside it (``vector=False`` to skip); PDF and SVG carry no creation date,
  so the same inputs give the same bytes. Called with a temporary name of
  :func:`scalegrasp_common.io.atomic_path` (a caller wrapping the plot in ``write_with``), the PDF
  goes beside the final name, not beside the temporary file.
* :func:`ensure_min_span` keeps an axis from magnifying noise (a constant angle autoscaled to
  +-0.05 deg); :func:`legend_outside` puts a legend beside the axes, where it covers no data.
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
import re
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

# The temporary names of scalegrasp_common.io.atomic_path: ".<stem>.<8 random chars>.tmp<suffix>".
_ATOMIC_TMP = re.compile(r"^\.(?P<stem>.+)\.[a-z0-9_]{8}\.tmp(?P<suffix>\.[^.]+)?$")


def final_path(path: str | Path, /) -> Path:
    """The name a temporary path of :func:`~scalegrasp_common.io.atomic_path` will get, else
    ``path`` itself (``dir/.map.k2j4x0qa.tmp.png`` -> ``dir/map.png``)."""
    path = Path(path)
    match = _ATOMIC_TMP.match(path.name)
    if match is None:
        return path
    return path.with_name(match["stem"] + (match["suffix"] or ""))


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


def save_figure(fig: Any, path: str | Path, /, *, vector: bool = True,
                dpi: float | None = None) -> list[Path]:
    """Save ``fig`` atomically in the project style; for a PNG also a PDF beside it.

    The PDF is drawn with the layout computed for the PNG (one layout pass; the two show the
    same picture); ``fig`` keeps its layout engine afterwards.

    Args:
        fig: a matplotlib ``Figure``.
        path: the output file; its suffix chooses the format (``.png`` if it has none).
        vector: with a ``.png`` path, also write ``<path>.pdf`` (same stem) for papers; for a
            temporary name of ``atomic_path`` the PDF gets the final stem (:func:`final_path`).
        dpi: raster resolution [dots per inch]; default :data:`DPI`.

    Returns:
        The paths written, the named one first.
    """
    from scalegrasp_common.io import write_with

    path = Path(path)
    fmt = path.suffix.lstrip(".").lower() or "png"
    targets = [path]
    if vector and fmt == "png":
        targets.append(final_path(path).with_suffix(".pdf"))
    engine = fig.get_layout_engine()
    try:
        with styled():
            for k, target in enumerate(targets):
                if k == 1 and engine is not None:
                    fig.set_layout_engine("none")  # the PDF keeps the PNG's layout (one pass)
                suffix = target.suffix.lower() if target.suffix else ".png"
                kind = suffix.lstrip(".")
                meta = _NO_DATE.get(suffix)
                write_with(target, lambda tmp, kind=kind, meta=meta: fig.savefig(
                    tmp, format=kind, metadata=meta, dpi=DPI if dpi is None else dpi))
    finally:
        if engine is not None and fig.get_layout_engine() is not engine:
            fig.set_layout_engine(engine)
    return targets


def ensure_min_span(ax: Any, values: Any, min_span: float, /, *,
                    axis: str = "y") -> tuple[float, float] | None:
    """Widen ``ax``'s ``axis`` to at least ``min_span`` (data units), centred on ``values``.

    Autoscaling blows a nearly constant signal up to fill the panel (a constant angle becomes
    +-0.05 deg of noise that looks like signal); with a minimum span small changes look small.
    Call it after plotting. A wider data range is left to autoscaling.

    Args:
        ax: a matplotlib ``Axes``.
        values: the plotted values: an array of any shape, or a list of arrays (NaN and inf
            ignored) [data units].
        min_span: the smallest span the axis may show [data units], > 0.
        axis: ``"y"`` or ``"x"``.

    Returns:
        The limits set, or ``None`` when the data already span ``min_span`` or are all NaN.

    Raises:
        ValueError: ``min_span`` is not positive or ``axis`` is not ``"x"``/``"y"``.
    """
    import numpy as np

    if not min_span > 0:
        raise ValueError(f"min_span must be > 0, got {min_span!r}")
    if axis not in ("x", "y"):
        raise ValueError(f"axis must be 'x' or 'y', got {axis!r}")
    if isinstance(values, (list, tuple)):  # several series, possibly of different lengths
        flat = np.concatenate([np.ravel(np.asarray(v, dtype=float)) for v in values] or [[]])
    else:
        flat = np.ravel(np.asarray(values, dtype=float))
    flat = flat[np.isfinite(flat)]
    if flat.size == 0:
        return None
    lo, hi = float(flat.min()), float(flat.max())
    if hi - lo >= min_span:
        return None
    mid = 0.5 * (lo + hi)
    limits = (mid - 0.5 * min_span, mid + 0.5 * min_span)
    (ax.set_ylim if axis == "y" else ax.set_xlim)(*limits)
    return limits


def legend_outside(ax: Any, /, *, handles: Any = None, labels: Any = None,
                   where: str = "right", **kwargs: Any) -> Any:
    """A legend beside ``ax`` (``where="right"``) or under it (``"below"``), never over data.

    With the constrained layout of :func:`new_figure` the figure makes room for it.

    Returns:
        The ``Legend``, or ``None`` when there is nothing to list.
    """
    if handles is None:
        handles, found = ax.get_legend_handles_labels()
        labels = found if labels is None else labels
    elif labels is None:
        labels = [h.get_label() for h in handles]
    if not handles:
        return None
    if where == "right":
        place = {"loc": "upper left", "bbox_to_anchor": (1.02, 1.0), "borderaxespad": 0.0}
    elif where == "below":
        place = {"loc": "upper center", "bbox_to_anchor": (0.5, -0.16), "borderaxespad": 0.0,
                 "ncols": min(len(handles), 3)}
    else:
        raise ValueError(f"where must be 'right' or 'below', got {where!r}")
    with styled():
        return ax.legend(handles, labels, **{**place, **kwargs})
