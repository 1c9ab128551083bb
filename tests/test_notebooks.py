"""The walkthrough notebooks in notebooks/ run top to bottom (nbclient, kernel ``python3``).

The kernel is the ``python3`` spec that ipykernel provides in the running environment (no
``ipykernel install`` needed); each notebook makes its own data in a temporary folder.
"""

from __future__ import annotations

import os
from pathlib import Path

import pytest

NOTEBOOKS = sorted((Path(__file__).resolve().parent.parent / "notebooks").glob("*.ipynb"))

nbformat = pytest.importorskip("nbformat")
nbclient = pytest.importorskip("nbclient")
pytest.importorskip("ipykernel")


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


@pytest.mark.parametrize("path", NOTEBOOKS, ids=[p.stem for p in NOTEBOOKS])
def test_notebook_runs_top_to_bottom(path, tmp_path):
    book = nbformat.read(path, as_version=4)
    env_gl = os.environ.get("MUJOCO_GL")
    client = nbclient.NotebookClient(book, timeout=600, kernel_name="python3",
                                     resources={"metadata": {"path": str(tmp_path)}})
    try:
        os.environ.setdefault("MUJOCO_GL", "egl")  # inherited by the kernel process
        client.execute()
    finally:
        if env_gl is None:
            os.environ.pop("MUJOCO_GL", None)
    errors = [o for c in book.cells if c.cell_type == "code" for o in c.get("outputs", [])
              if o.get("output_type") == "error"]
    assert not errors
    # every code cell ran and the figures were shown
    code = [c for c in book.cells if c.cell_type == "code"]
    assert all(c.get("execution_count") for c in code)
    images = [o for c in code for o in c.get("outputs", []) if "image/png" in o.get("data", {})]
    assert images, f"{path.name} displayed no figure"
