"""Fig. 3.2-style trial panels."""

import json

import numpy as np
import pandas as pd
import pytest

import humanobs.plots as plots
from humanobs.exceptions import HumanobsError
from humanobs.plots import (
    KINEMATICS_COLUMNS,
    MIN_ANGLE_SPAN_DEG,
    MIN_HEIGHT_SPAN_MM,
    _delta,
    gap_spans,
    plot_trial,
)


def write_trial(trial_dir, *, t_a_s=1.5, with_markers=True):
    trial_dir.mkdir(parents=True)
    t = np.arange(90) / 30.0
    ramp = np.clip(t / 2.0, 0.0, 1.0)
    kin = {"frame": np.arange(90), "time_s": t}
    for i, c in enumerate(KINEMATICS_COLUMNS[2:9]):
        kin[c] = 10.0 * i + 20.0 * ramp
    rise = np.where(t > 1.5, t - 1.5, 0.0)
    kin.update(pB_x_mm=100.0 - 5.0 * rise, pB_y_mm=4.0 + 30.0 * rise, theta_B_deg=60.0 * rise)
    frame = pd.DataFrame(kin)
    frame.loc[10:12, "theta_i1"] = np.nan  # gaps must not break the plot
    if with_markers:
        for k, m in enumerate(["wrist", "index_mcp", "index_pip", "index_dip", "index_tip",
                               "thumb_mp", "thumb_ip", "thumb_tip", "object_center", "object_rim"]):
            frame[f"{m}_x_mm"] = 40.0 + 8.0 * k + ramp
            frame[f"{m}_y_mm"] = 90.0 - 8.0 * k + rise
    frame.to_csv(trial_dir / "kinematics.csv", index=False)
    (trial_dir / "events.json").write_text(json.dumps(
        {"pattern": "dam", "T_a_s": t_a_s, "initial_adjustment": False, "features": {}}))
    return trial_dir


def test_delta_is_change_from_first_finite_sample():
    assert np.allclose(_delta(np.array([np.nan, 2.0, 5.0])), [np.nan, 0.0, 3.0], equal_nan=True)
    assert np.isnan(_delta(np.array([np.nan, np.nan]))).all()


@pytest.mark.parametrize(("t_a_s", "with_markers"), [(1.5, True), (None, False)])
def test_plot_trial_writes_png(tmp_path, t_a_s, with_markers):
    trial = write_trial(tmp_path / "T01", t_a_s=t_a_s, with_markers=with_markers)
    out = tmp_path / "figs" / "trial.png"
    assert plot_trial(trial, out) == [out, out.with_suffix(".pdf")]
    data = out.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 20_000
    assert sorted(p.name for p in out.parent.iterdir()) == ["trial.pdf", "trial.png"]
    assert out.with_suffix(".pdf").read_bytes().startswith(b"%PDF")
    again = tmp_path / "again.png"
    plot_trial(trial, again)
    assert again.read_bytes() == data, "same inputs, same bytes"


@pytest.fixture
def drawn(monkeypatch):
    """The figures plot_trial saves (still saved), to look at their axes."""
    figures = []
    real = plots.save_figure

    def spy(fig, path, /, **kw):
        figures.append(fig)
        return real(fig, path, **kw)

    monkeypatch.setattr(plots, "save_figure", spy)
    return figures


def _panel(fig, title_start):
    return next(ax for ax in fig.axes if ax.get_title().startswith(title_start))


def test_a_constant_theta_b_keeps_the_minimum_span_centred_on_it(tmp_path, drawn):
    trial = write_trial(tmp_path / "T01")
    kin = pd.read_csv(trial / "kinematics.csv")
    noise = 0.01 * np.random.default_rng(0).standard_normal(len(kin))
    kin["theta_B_deg"] = 37.0 + noise  # the object does not turn: only tracking noise
    kin["pB_y_mm"] = 4.0 + noise
    kin.to_csv(trial / "kinematics.csv", index=False)
    plot_trial(trial, tmp_path / "t.png")
    (fig,) = drawn
    ax_f = _panel(fig, "(f)")
    twin = next(ax for ax in fig.axes if ax is not ax_f and ax.bbox.bounds == ax_f.bbox.bounds)
    lo, hi = twin.get_ylim()
    assert hi - lo >= MIN_ANGLE_SPAN_DEG
    centre = np.mean([noise.min() - noise[0], noise.max() - noise[0]])
    assert (lo + hi) / 2 == pytest.approx(centre, abs=1e-9)
    lo, hi = ax_f.get_ylim()
    assert hi - lo >= MIN_HEIGHT_SPAN_MM
    # a signal wider than the minimum is autoscaled as before (the rising p_By of write_trial)
    for ax in (_panel(fig, "(b)"), _panel(fig, "(c)"), _panel(fig, "(d)")):
        lo, hi = ax.get_ylim()
        assert hi - lo >= MIN_ANGLE_SPAN_DEG and hi - lo < 30.0


def test_markers_and_occlusion_gaps_have_legend_entries(tmp_path, drawn):
    trial = write_trial(tmp_path / "T01")
    kin = pd.read_csv(trial / "kinematics.csv")
    kin.loc[60:69, ["pB_x_mm", "pB_y_mm", "theta_B_deg"]] = np.nan  # object marker hidden
    kin.to_csv(trial / "kinematics.csv", index=False)
    plot_trial(trial, tmp_path / "t.png")
    (fig,) = drawn

    def entries(ax):
        return [t.get_text() for t in ax.get_legend().get_texts()]

    assert "object centre - rim" in entries(_panel(fig, "(a)"))
    assert {"start", "end", "T_a"} <= set(entries(_panel(fig, "(e)")))
    f_legend = [t.get_text() for ax in fig.axes if ax.get_legend() is not None
                and "not visible" in entries(ax) for t in ax.get_legend().get_texts()]
    assert "not visible" in f_legend and "$T_a$" in f_legend
    # panel (c) has the hidden theta_i1 frames 10..12 of write_trial, shaded as one band
    ax_c = _panel(fig, "(c)")
    assert "not visible" in entries(ax_c)
    assert "not visible" not in entries(_panel(fig, "(b)"))


def test_gap_spans_cover_each_hidden_run_and_half_a_frame_round_it():
    t = np.arange(10) / 10.0
    defined = np.ones(10, bool)
    assert gap_spans(t, defined) == []
    defined[[0, 4, 5, 9]] = False
    spans = gap_spans(t, defined)
    assert np.array(spans) == pytest.approx(np.array([(0.0, 0.05), (0.35, 0.55), (0.85, 0.9)]))


def test_missing_folder_or_files_are_clear_errors(tmp_path):
    with pytest.raises(HumanobsError, match="not a trial folder"):
        plot_trial(tmp_path / "nope", tmp_path / "x.png")
    trial = write_trial(tmp_path / "T01")
    (trial / "events.json").unlink()
    with pytest.raises(HumanobsError, match="events.json: file does not exist"):
        plot_trial(trial, tmp_path / "x.png")
    trial = write_trial(tmp_path / "T02")
    pd.read_csv(trial / "kinematics.csv").drop(columns="theta_B_deg").to_csv(
        trial / "kinematics.csv", index=False)
    with pytest.raises(HumanobsError, match="missing column.*theta_B_deg"):
        plot_trial(trial, tmp_path / "x.png")
    trial = write_trial(tmp_path / "T03")
    (trial / "events.json").write_text("{not json")
    with pytest.raises(HumanobsError, match="cannot read events"):
        plot_trial(trial, tmp_path / "x.png")
    assert not (tmp_path / "x.png").exists()
