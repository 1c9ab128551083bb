"""The walkthrough notebooks in notebooks/ run top to bottom (nbclient, kernel ``python3``).

The kernel is the ``python3`` spec that ipykernel provides in the running environment (no
``ipykernel install`` needed); each notebook makes its own data in a temporary folder, which the
kernel creates under this test's ``tmp_path`` (``TMPDIR``) and the notebook's last cell removes.
Every image a notebook shows must have content: a blank (uniform) picture fails the test, as
notebook 3's scene did when it was rendered before ``mj_forward``.
"""

from __future__ import annotations

import base64
import io
import os
import shutil
from pathlib import Path

import numpy as np
import pytest

NOTEBOOKS = sorted((Path(__file__).resolve().parent.parent / "notebooks").glob("*.ipynb"))

nbformat = pytest.importorskip("nbformat")
nbclient = pytest.importorskip("nbclient")
pytest.importorskip("ipykernel")

MIN_STD = 2.0
"""A picture whose pixel values [0, 255] vary less than this (standard deviation) is blank."""

MAX_ONE_COLOUR = 0.99
"""A picture with more than this fraction of its pixels in one colour is blank."""


def _pixels(png: bytes) -> np.ndarray:
    """(H, W, C) uint8 pixels of a PNG, C = 3 (alpha dropped, composited over white)."""
    import matplotlib.image as mpimg

    img = mpimg.imread(io.BytesIO(png), format="png")
    if img.dtype != np.uint8:
        img = np.round(np.clip(img, 0.0, 1.0) * 255.0).astype(np.uint8)
    if img.ndim == 2:
        img = np.repeat(img[:, :, None], 3, axis=2)
    if img.shape[2] == 4:
        alpha = img[:, :, 3:4].astype(float) / 255.0
        img = np.round(img[:, :, :3] * alpha + 255.0 * (1.0 - alpha)).astype(np.uint8)
    return img[:, :, :3]


def _uniform(img: np.ndarray) -> str | None:
    flat = img.reshape(-1, img.shape[-1])
    if flat.size == 0:
        return "no pixels"
    if float(flat.std()) < MIN_STD:
        return f"pixel values vary by std {flat.std():.2f} < {MIN_STD}"
    _, counts = np.unique(flat, axis=0, return_counts=True)
    share = counts.max() / len(flat)
    if share > MAX_ONE_COLOUR:
        return f"{100 * share:.1f} % of the pixels are one colour"
    return None


def blank_reason(png: bytes, /) -> str | None:
    """Why a PNG is blank, or ``None`` when it shows something.

    Blank: nearly uniform (std of the pixel values < :data:`MIN_STD`, or more than
    :data:`MAX_ONE_COLOUR` of the pixels one colour), either as a whole or inside its margin
    (the box round every pixel that differs from the corner colour: a black picture in a white
    figure frame is blank too).
    """
    img = _pixels(png)
    reason = _uniform(img)
    if reason is not None:
        return reason
    differs = np.any(img != img[0, 0], axis=-1)
    rows, cols = np.flatnonzero(differs.any(axis=1)), np.flatnonzero(differs.any(axis=0))
    inner = img[rows[0]:rows[-1] + 1, cols[0]:cols[-1] + 1]
    reason = _uniform(inner)
    return None if reason is None else f"inside its margin, {reason}"


def _png(img: np.ndarray) -> bytes:
    import matplotlib.image as mpimg

    buf = io.BytesIO()
    mpimg.imsave(buf, img, format="png")
    return buf.getvalue()


def test_blank_detection_fails_a_black_picture_and_passes_a_scene():
    black = np.zeros((360, 480, 3), dtype=np.uint8)
    assert "std" in blank_reason(_png(black))
    noisy = black + np.random.default_rng(0).integers(0, 3, black.shape, dtype=np.uint8)
    assert blank_reason(_png(noisy)) is not None  # sensor noise is no content either
    framed = np.full((450, 600, 3), 255, dtype=np.uint8)
    framed[45:405, 60:540] = 0  # the old notebook 3 figure: a black render in a white frame
    assert blank_reason(_png(framed)).startswith("inside its margin")
    scene = black.copy()
    scene[200:230, 60:420] = 180  # a table
    scene[170:200, 225:255] = (240, 160, 90)  # an object
    assert blank_reason(_png(scene)) is None


def test_there_are_three_notebooks_without_outputs():
    assert [p.name for p in NOTEBOOKS] == ["01_human_analysis.ipynb",
                                           "02_transfer_and_spcm.ipynb",
                                           "03_simulation_and_replay.ipynb"]
    for path in NOTEBOOKS:
        book = nbformat.read(path, as_version=4)
        nbformat.validate(book)
        code = [c for c in book.cells if c.cell_type == "code"]
        assert code and all(not c.get("outputs") and c.get("execution_count") is None
                            for c in code), f"{path.name} has committed outputs"
        assert book.cells[0].cell_type == "markdown"
        assert "rmtree(work" in code[-1].source, f"{path.name} does not remove its folder"


@pytest.mark.parametrize("path", NOTEBOOKS, ids=[p.stem for p in NOTEBOOKS])
def test_notebook_runs_top_to_bottom(path, tmp_path, monkeypatch):
    book = nbformat.read(path, as_version=4)
    scratch = tmp_path / "tmp"
    scratch.mkdir()
    # inherited by the kernel process: its temporary folders go under tmp_path
    monkeypatch.setenv("TMPDIR", str(scratch))
    monkeypatch.setenv("MUJOCO_GL", os.environ.get("MUJOCO_GL", "egl"))
    client = nbclient.NotebookClient(book, timeout=600, kernel_name="python3",
                                     resources={"metadata": {"path": str(tmp_path)}})
    try:
        client.execute()
        left = sorted(p.name for p in scratch.glob("scalegrasp-nb-*"))
    finally:
        for folder in scratch.glob("scalegrasp-nb-*"):
            shutil.rmtree(folder, ignore_errors=True)
    errors = [o for c in book.cells if c.cell_type == "code" for o in c.get("outputs", [])
              if o.get("output_type") == "error"]
    assert not errors
    assert not left, f"{path.name} left {left} behind"
    # every code cell ran and the figures were shown, each with content
    code = [c for c in book.cells if c.cell_type == "code"]
    assert all(c.get("execution_count") for c in code)
    images = [(i, o["data"]["image/png"]) for i, c in enumerate(book.cells)
              if c.cell_type == "code" for o in c.get("outputs", [])
              if "image/png" in o.get("data", {})]
    assert images, f"{path.name} displayed no figure"
    blank = {i: blank_reason(base64.b64decode(data)) for i, data in images}
    assert not {i: r for i, r in blank.items() if r}, f"{path.name}: blank figure(s) {blank}"
    warned = [o.get("text", "") for c in code for o in c.get("outputs", [])
              if o.get("name") == "stderr" and "blank" in o.get("text", "")]
    assert not warned, warned
