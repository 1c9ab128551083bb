"""Atomic file output: nothing half-written is ever left under its final name.

Every writer writes to a temporary file in the destination folder and ``os.replace``-s it into
place, so a crash leaves either the old file or the new one.
"""

from __future__ import annotations

import json
import os
import tempfile
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd


@contextmanager
def atomic_path(path: str | Path, /) -> Iterator[Path]:
    """Yield a temporary path beside ``path``; on success it replaces ``path`` atomically.

    The temporary name keeps the suffix of ``path`` so that writers choosing a format by extension
    (matplotlib, OpenCV) behave as for the final name.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(
        prefix=f".{path.stem}.", suffix=f".tmp{path.suffix}", dir=path.parent
    )
    os.close(fd)
    tmp_path = Path(tmp)
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(tmp_path, 0o666 & ~umask)  # mkstemp creates 0600; give the file ordinary permissions
    try:
        yield tmp_path
        os.replace(tmp_path, path)
    finally:
        if tmp_path.exists():
            tmp_path.unlink()


def write_text(path: str | Path, text: str, /) -> None:
    """Write ``text`` (UTF-8) to ``path`` atomically."""
    with atomic_path(path) as tmp:
        tmp.write_text(text, encoding="utf-8")


def write_json(path: str | Path, obj: Any, /) -> None:
    """Write ``obj`` as indented JSON atomically (NaN is written as null)."""
    write_text(path, json.dumps(_nan_to_none(obj), indent=2, sort_keys=False) + "\n")


def write_csv(path: str | Path, frame: pd.DataFrame, /, **kwargs: Any) -> None:
    """Write a DataFrame as CSV atomically (``index=False`` unless given).

    Without other options, frames of plain numeric, boolean and string columns are written by a
    fast path that gives exactly the bytes of ``frame.to_csv(index=False)`` in about half the
    time (per-trial outputs of ``analyze`` are written for every trial); anything else goes to
    pandas.
    """
    kwargs.setdefault("index", False)
    text = _plain_csv(frame) if kwargs == {"index": False} else None
    with atomic_path(path) as tmp:
        if text is not None:
            tmp.write_text(text, encoding="utf-8")
        else:
            frame.to_csv(tmp, **kwargs)


_NEEDS_QUOTES = frozenset(',"\r\n')


def _plain_field(value: object) -> bool:
    return isinstance(value, str) and value != "" and not (_NEEDS_QUOTES & set(value))


def _plain_csv(frame: pd.DataFrame) -> str | None:
    """``frame.to_csv(index=False)`` for float64/integer/bool/string columns, else None.

    Floats are written as ``repr`` (NaN as an empty field), as pandas does; strings that would
    need quoting, empty strings and other objects fall back to pandas.
    """
    names = [str(c) for c in frame.columns]
    if frame.shape[1] < 2 or not all(_plain_field(n) for n in names):
        return None
    columns: list[list[str]] = []
    for _, series in frame.items():
        kind = series.dtype.kind if isinstance(series.dtype, np.dtype) else None
        if kind == "f" and series.dtype == np.float64:
            columns.append(["" if x != x else repr(x) for x in series.to_numpy().tolist()])
        elif kind in ("i", "u", "b"):
            columns.append(list(map(str, series.to_numpy().tolist())))
        elif kind == "O" or isinstance(series.dtype, pd.StringDtype):
            values = series.to_numpy(dtype=object, na_value=None).tolist()
            if not all(v is None or _plain_field(v) for v in values):
                return None
            columns.append(["" if v is None else v for v in values])
        else:
            return None
    rows = map(",".join, zip(*columns, strict=True))
    return ",".join(names) + "\n" + "".join(r + "\n" for r in rows)


def write_with(path: str | Path, writer: Callable[[Path], None], /) -> None:
    """Call ``writer(tmp_path)`` and move the result to ``path`` atomically (figures, videos)."""
    with atomic_path(path) as tmp:
        writer(tmp)


def _nan_to_none(obj: Any) -> Any:
    if isinstance(obj, float) and obj != obj:  # NaN
        return None
    if isinstance(obj, dict):
        return {k: _nan_to_none(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_nan_to_none(v) for v in obj]
    if hasattr(obj, "item") and callable(obj.item) and getattr(obj, "ndim", 1) == 0:
        return _nan_to_none(obj.item())  # numpy scalar
    return obj
