"""scalegrasp_common.figstyle (one style, PNG + PDF, same bytes twice) and .provenance."""

from __future__ import annotations

import json
from importlib import metadata

import matplotlib.image as mpimg
import pytest

from scalegrasp_common import figstyle, provenance


def _draw(path):
    fig, axes = figstyle.new_figure(1, 2)
    axes[0].plot([0, 1, 2], [0, 1, 4], label="x^2")
    axes[0].legend()
    axes[1].set_title("second")
    return figstyle.save_figure(fig, path)


def test_png_gets_a_pdf_beside_it_and_same_inputs_give_same_bytes(tmp_path):
    written = _draw(tmp_path / "a.png")
    assert [p.name for p in written] == ["a.png", "a.pdf"]
    again = _draw(tmp_path / "b.png")
    for first, second in zip(written, again, strict=True):
        assert first.read_bytes() == second.read_bytes()
    assert (tmp_path / "a.pdf").read_bytes().startswith(b"%PDF")
    assert not list(tmp_path.glob(".*tmp*")), "no temporary file may be left behind"


def test_figures_are_drawn_at_the_project_resolution(tmp_path):
    fig, ax = figstyle.new_figure(width_in=4.0, height_in=3.0)
    ax.plot([0, 1], [0, 1])
    ax.set_xlabel("x [mm]")
    figstyle.save_figure(fig, tmp_path / "f.png", vector=False)
    h, w = mpimg.imread(tmp_path / "f.png").shape[:2]
    # 4 x 3 in at 150 dpi is 600 x 450 px; "tight" trims only the empty margin.
    assert 0.9 * 600 <= w <= 600 + 2 and 0.9 * 450 <= h <= 450 + 2
    assert not (tmp_path / "f.pdf").exists()


def test_svg_is_written_without_a_date(tmp_path):
    fig, ax = figstyle.new_figure()
    ax.plot([0, 1])
    (out,) = figstyle.save_figure(fig, tmp_path / "f.svg")
    assert "<dc:date>" not in out.read_text()


@pytest.mark.parametrize("key, dist", [("numpy", "numpy"), ("mujoco", "mujoco"),
                                       ("scalegrasp", "scalegrasp")])
def test_versions_are_the_installed_distributions(key, dist):
    assert provenance.versions()[key] == metadata.version(dist)


def test_sidecar_records_versions_beside_a_csv(tmp_path):
    csv = tmp_path / "cells.csv"
    csv.write_text("a\n1\n")
    side = provenance.write_sidecar(csv, command="scalegrasp sweep")
    assert side.name == "cells.csv.provenance.json"
    block = json.loads(side.read_text())
    assert block["command"] == "scalegrasp sweep"
    assert block["versions"]["opencv"] is not None
    assert json.loads(side.read_text()) == {**provenance.provenance(command="scalegrasp sweep")}
