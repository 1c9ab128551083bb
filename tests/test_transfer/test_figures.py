"""transfer's figures: the SPCM lift map (legend only for what is drawn, the lifting side stated,
both outlines visible) and the guide-line map, in the project style (PNG + PDF, same bytes).

(Named test_figures.py: a second test_plots.py would clash with tests/test_humanobs/test_plots.py
under pytest's default import mode, the test folders having no __init__.py.)
"""

from __future__ import annotations

import numpy as np
import pytest
from matplotlib.lines import Line2D

from scalegrasp_common.io import write_with
from transfer import Hand
from transfer.column import Circle, Column
from transfer.liftmap import lift_map
from transfer.plots import plot_guideline_map
from transfer.spcm_plots import lift_note, lift_side, plot_lift_maps

K_GRID = np.geomspace(0.01, 10.0, 30)
D_GRID = np.linspace(0.0, 85.0, 30)


def demo_maps():
    """The demo's maps: a 24 mm cylinder of 40 g on paper and rubber (no sufficient region)."""
    hand = Hand.thesis()
    return [lift_map(hand, Column.from_mu(Circle(24.0), mu, mass_kg=0.04), K_GRID, D_GRID)
            for mu in (0.4, 1.2)]


def both_regions_map():
    """alpha = 5 deg, H = 40 mm: both the sufficient and the CSM region are on the grid."""
    return lift_map(Hand.thesis(), Column(Circle(40.0), alpha_deg=5.0, mass_kg=0.04),
                    K_GRID, D_GRID)


def legend_texts(fig):
    legend = fig.axes[0].get_legend()
    return [] if legend is None else [t.get_text() for t in legend.get_texts()]


def panel_texts(fig):
    return "\n".join(t.get_text() for t in fig.axes[0].texts)


def test_no_legend_entry_for_an_empty_region_and_the_panel_says_it_is_empty():
    maps = demo_maps()
    assert not any(m.sufficient.any() for m in maps) and all(m.csm.any() for m in maps)
    fig = plot_lift_maps(maps, labels=["paper", "rubber"])
    texts = legend_texts(fig)
    assert texts == ["paper: CSM lifts (Fig. 4.5)", "rubber: CSM lifts (Fig. 4.5)"]
    assert not any("sufficient" in t for t in texts)
    note = panel_texts(fig)
    assert "paper: no sufficient region at these parameters" in note
    assert "rubber: no sufficient region at these parameters" in note
    # nothing hatched is drawn when no sufficient region exists
    assert not [c for c in fig.axes[0].collections if c.get_hatch()]


def test_the_figure_states_which_side_lifts():
    lm = both_regions_map()
    assert lm.sufficient.any() and lm.csm.any()
    # independent truth: along k_theta the lift condition only switches on (larger k lifts)
    for mask in (lm.sufficient, lm.csm):
        assert (np.diff(mask.astype(int), axis=0) >= 0).all()
    fig = plot_lift_maps([lm], labels=["a5"])
    assert "object lifts above each boundary (larger $k_\\theta$)" in panel_texts(fig)
    assert legend_texts(fig) == ["a5: sufficient (eq. 4.17)", "a5: CSM lifts (Fig. 4.5)"]
    assert "no sufficient" not in panel_texts(fig)


def test_the_two_outlines_do_not_hide_each_other():
    fig = plot_lift_maps([both_regions_map()])
    ax = fig.axes[0]
    (suff_line,) = [ln for ln in ax.lines if isinstance(ln, Line2D)]
    csm = [c for c in ax.collections if c.get_linestyle() and c.get_linestyle()[0][1]]
    assert csm, "the CSM boundary is dashed"
    # the sufficient boundary is a wide solid band under the thinner dashed CSM line
    assert suff_line.get_linestyle() == "-"
    assert all(suff_line.get_linewidth() > max(c.get_linewidth()) for c in csm)
    assert all(c.get_zorder() > suff_line.get_zorder() for c in csm)
    hatched = [c for c in ax.collections if c.get_hatch()]
    assert hatched, "the sufficient region is hatched, the CSM region filled"


def test_coinciding_boundaries_of_several_maps_stay_visible():
    fig = plot_lift_maps(demo_maps())
    dashed = [c for c in fig.axes[0].collections if c.get_linestyle()[0][1]]
    widths = [max(c.get_linewidth()) for c in dashed]
    assert len(widths) == 2 and widths[0] > widths[1]  # the map drawn first is wider, beneath


def test_lift_side_and_note_on_small_masks():
    above = np.array([[0, 0], [0, 1], [1, 1]], bool)  # rows: k_theta increasing
    assert lift_side(above) == "above"
    assert lift_side(above[::-1]) == "below"
    assert lift_side(np.array([[0], [1], [0]], bool)) == "inside"
    assert lift_side(np.zeros((2, 2), bool)) == "empty"
    assert lift_note([], [("x", ("sufficient", "CSM"))]) == (
        "no sufficient region and no CSM lift at these parameters")
    assert "x: no CSM lift at these parameters" in lift_note(["above"], [("x", ("CSM",))])


def test_png_gets_a_pdf_and_the_same_maps_give_the_same_bytes(tmp_path):
    maps = demo_maps()
    plot_lift_maps(maps, tmp_path / "a" / "spcm.png")
    plot_lift_maps(maps, tmp_path / "b" / "spcm.png")
    for name in ("spcm.png", "spcm.pdf"):
        first, second = (tmp_path / d / name for d in "ab")
        assert first.read_bytes() == second.read_bytes()
    assert (tmp_path / "a" / "spcm.pdf").read_bytes().startswith(b"%PDF")
    # as `spcm-map` writes it: through write_with, the PDF gets the final name
    write_with(tmp_path / "c" / "map.png", lambda tmp: plot_lift_maps(maps, tmp))
    assert sorted(p.name for p in (tmp_path / "c").iterdir()) == ["map.pdf", "map.png"]


def test_an_empty_map_list_is_an_error():
    from transfer.exceptions import InvalidParameter

    with pytest.raises(InvalidParameter, match="at least one"):
        plot_lift_maps([])


def test_guideline_map_png_and_pdf(tmp_path):
    import matplotlib.image as mpimg

    written = plot_guideline_map(Hand.thesis(), tmp_path / "g.png")
    assert [p.name for p in written] == ["g.png", "g.pdf"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["g.pdf", "g.png"]
    h, w = mpimg.imread(tmp_path / "g.png").shape[:2]
    assert 1200 <= w <= 9.0 * 150 + 2 and 800 <= h <= 6.6 * 150 + 2  # 9 x 6.6 in at 150 dpi
    again = plot_guideline_map(Hand.thesis(), tmp_path / "h.png")
    assert again[0].read_bytes() == written[0].read_bytes()


def test_marks_are_stars_with_legend_entries_in_their_map_colour():
    fig = plot_lift_maps(demo_maps(), labels=["paper", "rubber"],
                         marks=[(20.0, 1.5, "plan's choice (rubber)", 1)])
    (star,) = [ln for ln in fig.axes[0].lines if ln.get_marker() == "*"]
    assert star.get_xydata().tolist() == [[20.0, 1.5]] and not star.get_clip_on()
    import matplotlib as mpl

    assert star.get_color() == mpl.colormaps["tab10"].colors[1]
    assert legend_texts(fig)[-1] == "plan's choice (rubber)"
    from transfer.exceptions import InvalidParameter

    with pytest.raises(InvalidParameter, match=r"marks\[0\]"):
        plot_lift_maps(demo_maps(), marks=[(1.0, 2.0)])
