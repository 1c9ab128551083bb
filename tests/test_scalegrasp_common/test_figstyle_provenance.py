"""scalegrasp_common.figstyle (one style, PNG + PDF, same bytes twice) and .provenance."""

from __future__ import annotations

import json
from importlib import metadata

import matplotlib.image as mpimg
import numpy as np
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


def test_through_write_with_the_pdf_goes_beside_the_final_name(tmp_path):
    from scalegrasp_common.io import atomic_path, write_with

    with atomic_path(tmp_path / "my.fig.v2.png") as tmp:
        assert figstyle.final_path(tmp) == tmp_path / "my.fig.v2.png"
    assert figstyle.final_path(tmp_path / "plain.png") == tmp_path / "plain.png"
    write_with(tmp_path / "out" / "map.png", lambda tmp: _draw(tmp))
    assert sorted(p.name for p in (tmp_path / "out").iterdir()) == ["map.pdf", "map.png"]


def test_the_figure_keeps_its_layout_engine_after_saving(tmp_path):
    fig, ax = figstyle.new_figure()
    engine = fig.get_layout_engine()
    figstyle.save_figure(fig, tmp_path / "f.png")
    assert fig.get_layout_engine() is engine


def test_a_constant_signal_gets_the_minimum_span_centred_on_it():
    fig, ax = figstyle.new_figure()
    flat = 37.0 + 0.01 * np.sin(np.arange(50))
    ax.plot(flat)
    assert figstyle.ensure_min_span(ax, flat, 10.0) == pytest.approx(
        (flat.min() + flat.max()) / 2 + np.array([-5.0, 5.0]))
    assert ax.get_ylim() == pytest.approx((flat.min() + flat.max()) / 2 + np.array([-5.0, 5.0]))
    wide = np.array([0.0, 20.0, np.nan])
    fig, ax = figstyle.new_figure()
    ax.plot(wide)
    before = ax.get_ylim()
    assert figstyle.ensure_min_span(ax, [wide, wide[:1]], 10.0) is None
    assert ax.get_ylim() == before
    assert figstyle.ensure_min_span(ax, np.array([np.nan]), 10.0) is None
    with pytest.raises(ValueError, match="min_span"):
        figstyle.ensure_min_span(ax, flat, 0.0)


def test_legend_outside_does_not_overlap_the_axes():
    fig, ax = figstyle.new_figure()
    ax.plot([0, 1], [0, 1], label="a")
    for where in ("right", "below"):
        legend = figstyle.legend_outside(ax, where=where)
        fig.canvas.draw()
        assert not legend.get_window_extent().overlaps(ax.get_window_extent())
    fig, ax = figstyle.new_figure()
    assert figstyle.legend_outside(ax) is None  # nothing to list
