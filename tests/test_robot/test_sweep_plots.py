"""Sweep figures (torque map, SPCM map, objects): the project style, PNG + PDF, nothing clipped.

The frames are made here with the sweeps' columns and known outcomes (no simulation), so the
tests check the drawing: resolution, the vector copy, same bytes for the same frame, markers at the
axis limits drawn whole, and legend entries only for what is drawn.
"""

from __future__ import annotations

import matplotlib.image as mpimg
import numpy as np
import pandas as pd
import pytest
from matplotlib.figure import Figure

from robot.sweeps.objects import plot_objects
from robot.sweeps.spcm import COLUMNS as SPCM_COLUMNS
from robot.sweeps.spcm import plot_spcm_map
from robot.sweeps.torque_map import COLUMNS as TORQUE_COLUMNS
from robot.sweeps.torque_map import plot_torque_map
from scalegrasp_common import figstyle
from scalegrasp_common.io import write_with


@pytest.fixture
def captured(monkeypatch):
    """The figures that save_figure is given (still saved), for inspecting their artists."""
    figures: list[Figure] = []
    real = figstyle.save_figure

    def spy(fig, path, /, **kw):
        figures.append(fig)
        return real(fig, path, **kw)

    monkeypatch.setattr(figstyle, "save_figure", spy)
    return figures


def torque_frame() -> pd.DataFrame:
    axis = [2.0, 4.0, 6.0]
    rows = []
    for t2 in axis:
        for t1 in axis:
            ok = t1 >= 4.0 and t2 <= 4.0
            rows.append({"tau1_norm": t1, "tau2_norm": t2, "success": int(ok),
                         "outcome": "enveloped" if ok else "on_table", "status": "ok",
                         "I_a": 1.2 if ok else 0.0, "I_b": 2.0 if ok else 0.0,
                         "L_gap_mm": 3.0, "held": int(ok), "object_theta_deg": 0.0,
                         "sim_time_s": 10.0, "hand": "thesis-ch2"})
    return pd.DataFrame(rows, columns=list(TORQUE_COLUMNS))


def spcm_frame() -> pd.DataFrame:
    rows = []
    for k in (0.01, 0.1, 1.0, 10.0):
        for d in (5.0, 35.0, 65.0):
            lifted = k >= 1.0
            rows.append({"k_theta_Nm_per_rad": k, "delta_theta_p_deg": d, "lifted": int(lifted),
                         "success": int(lifted and d < 50), "outcome": "enveloped",
                         "status": "ok", "I_a": 1.0, "I_b": 1.0, "L_gap_mm": 1.0, "held": 1,
                         "object_theta_deg": 0.0, "sim_time_s": 5.0})
    return pd.DataFrame(rows, columns=list(SPCM_COLUMNS))


def objects_frame() -> pd.DataFrame:
    rows = []
    for surface in ("paper", "rubber"):
        for shape in ("circle", "triangle"):
            for d_obj in (0.8, 2.4):
                rows.append({"shape": shape, "surface": surface, "d_obj": d_obj,
                             "success": shape == "circle", "strategy": "dam",
                             "lifted_in": ""})
    return pd.DataFrame(rows)


def _draw(kind, path):
    if kind == "torque":
        return plot_torque_map(torque_frame(), path, title="sliding")
    if kind == "spcm":
        return plot_spcm_map(spcm_frame(), path, alpha_deg=5.0, h_object_mm=40.0)
    return plot_objects(objects_frame(), path, title="DAM")


KINDS = ("torque", "spcm", "objects")


@pytest.mark.parametrize("kind", KINDS)
def test_png_at_150_dpi_with_a_pdf_and_same_bytes_twice(tmp_path, kind):
    first = _draw(kind, tmp_path / "a" / "fig.png")
    second = _draw(kind, tmp_path / "b" / "fig.png")
    assert sorted(p.name for p in first.parent.iterdir()) == ["fig.pdf", "fig.png"]
    for name in ("fig.png", "fig.pdf"):
        assert (first.parent / name).read_bytes() == (second.parent / name).read_bytes()
    png = first.read_bytes()
    assert png[:8] == b"\x89PNG\r\n\x1a\n"
    # pHYs chunk: pixels per metre, 150 dpi = 5906 px/m (the sweeps were 80 dpi, 512 x 384 px)
    i = png.index(b"pHYs")
    assert int.from_bytes(png[i + 4:i + 8], "big") == round(150 / 0.0254)
    h, w = mpimg.imread(first).shape[:2]
    assert w >= 900 and h >= 500


@pytest.mark.parametrize("kind", KINDS)
def test_written_through_write_with_the_pdf_gets_the_final_name(tmp_path, kind):
    write_with(tmp_path / "sweep.png", lambda tmp: _draw(kind, tmp))
    assert sorted(p.name for p in tmp_path.iterdir()) == ["sweep.pdf", "sweep.png"]


@pytest.mark.parametrize("kind", KINDS)
def test_markers_are_not_clipped_and_the_legend_is_off_the_axes(tmp_path, kind, captured):
    _draw(kind, tmp_path / "fig.png")
    (fig,) = captured
    markers = [c for ax in fig.axes for c in ax.collections
               if c.get_offsets() is not None and len(c.get_offsets()) and c.get_label()
               and not c.get_label().startswith("_")]
    assert markers and all(not c.get_clip_on() for c in markers)
    fig.canvas.draw()
    legends = [ax.get_legend() for ax in fig.axes if ax.get_legend() is not None] + fig.legends
    assert legends
    panel = fig.axes[0].get_window_extent()
    for legend in legends:
        box = legend.get_window_extent()
        assert not box.overlaps(panel), "the legend covers the data panel"


def test_spcm_axes_leave_half_a_cell_round_the_outermost_cells(tmp_path, captured):
    _draw("spcm", tmp_path / "fig.png")
    ax = captured[0].axes[0]
    x0, x1 = ax.get_xlim()
    y0, y1 = ax.get_ylim()
    assert x0 == pytest.approx(5.0 - 15.0) and x1 == pytest.approx(65.0 + 15.0)
    assert y0 == pytest.approx(0.01 / np.sqrt(10.0)) and y1 == pytest.approx(10.0 * np.sqrt(10.0))


def test_legends_list_only_outcomes_that_occur(tmp_path, captured):
    frame = spcm_frame()
    frame["lifted"] = 0
    frame["success"] = 0  # every cell a failure
    plot_spcm_map(frame, tmp_path / "s.png", alpha_deg=5.0, h_object_mm=40.0)
    texts = [t.get_text() for t in captured[0].axes[0].get_legend().get_texts()]
    assert "failure in DAM" in texts
    assert "success" not in texts and "lifted, no enveloping grasp" not in texts
    plot_objects(objects_frame().assign(success=True), tmp_path / "o.png", thesis=False)
    texts = [t.get_text() for t in captured[1].legends[0].get_texts()]
    assert texts == ["success"]
