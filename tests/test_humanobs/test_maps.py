"""Pattern counts per object and the classification map figure (Fig. 2.3)."""

import numpy as np
import pandas as pd
import pytest

from humanobs.exceptions import HumanobsError
from humanobs.maps import COUNT_COLUMNS, PATTERN_ORDER, pattern_counts, plot_classification_map


def make_trials(seed: int = 0) -> pd.DataFrame:
    rng = np.random.default_rng(seed)
    rows = []
    for shape in ("triangle", "circle"):
        for surface in ("rubber", "paper"):
            for circ in (150.0, 40.0, 90.0):
                for s in range(5):
                    span = 160.0 + 10.0 * s
                    for rep in range(2):
                        rows.append({
                            "trial_id": f"{shape}-{surface}-{circ:g}-{s}-{rep}",
                            "status": "ok" if rng.random() > 0.15 else "error",
                            "pattern": str(rng.choice(["direct", "rolling", "dam"])),
                            "d_h": circ / span,
                            "object_shape": shape,
                            "surface": surface,
                            "object_circumference_mm": circ,
                            "subject": f"S{s}",
                        })
    return pd.DataFrame(rows)


def test_counts_match_an_independent_count():
    trials = make_trials()
    counts = pattern_counts(trials)
    assert list(counts.columns) == list(COUNT_COLUMNS)
    ok = trials[trials.status == "ok"]
    objects = {(r.object_shape, r.surface, r.object_circumference_mm) for r in ok.itertuples()}
    assert len(counts) == len(objects) * len(PATTERN_ORDER)  # zero counts included
    for row in counts.itertuples():
        sel = ok[(ok.object_shape == row.object_shape) & (ok.surface == row.surface)
                 & (ok.object_circumference_mm == row.object_circumference_mm)]
        subjects = {r.subject for r in sel.itertuples() if r.pattern == row.pattern}
        assert row.n_subjects == len(subjects)
        per_subject = [np.mean([r.d_h for r in sel.itertuples() if r.subject == s])
                       for s in sorted(set(sel.subject))]
        assert row.d_h_mean == pytest.approx(np.mean(per_subject))


def test_objects_ordered_by_shape_surface_then_d_h():
    counts = pattern_counts(make_trials())
    objs = counts.drop_duplicates(["object_shape", "surface", "object_circumference_mm"])
    assert list(dict.fromkeys(objs.object_shape)) == ["circle", "triangle"]
    for (_, _), grp in objs.groupby(["object_shape", "surface"], sort=False):
        assert list(grp.d_h_mean) == sorted(grp.d_h_mean)
        assert list(grp.object_circumference_mm) == [40.0, 90.0, 150.0]
    assert list(dict.fromkeys(objs[objs.object_shape == "circle"].surface)) == ["paper", "rubber"]


def test_error_rows_ignored_and_no_subject_column_counts_trials():
    trials = make_trials().drop(columns="subject")
    trials.loc[trials.index[:3], "pattern"] = ""  # error rows may have no pattern ...
    trials.loc[trials.index[:3], "status"] = "error"
    counts = pattern_counts(trials)
    assert counts.n_subjects.sum() == (trials.status == "ok").sum()


def test_unknown_patterns_are_kept_after_the_known_ones():
    trials = make_trials()
    trials.loc[0, ["status", "pattern"]] = ["ok", "weird"]
    counts = pattern_counts(trials)
    assert list(dict.fromkeys(counts.pattern)) == [*PATTERN_ORDER, "weird"]


def test_missing_columns_and_bad_values_are_clear_errors():
    trials = make_trials()
    with pytest.raises(HumanobsError, match="missing column.*d_h"):
        pattern_counts(trials.drop(columns="d_h"))
    bad = trials.copy()
    bad["d_h"] = bad["d_h"].astype(object)
    bad.loc[bad.status == "ok", "d_h"] = "x"
    with pytest.raises(HumanobsError, match="non-numeric 'd_h'"):
        pattern_counts(bad)
    bad = trials.copy()
    bad.loc[bad.status == "ok", "pattern"] = np.nan
    with pytest.raises(HumanobsError, match="without a pattern"):
        pattern_counts(bad)


def test_plot_writes_a_nontrivial_png_atomically(tmp_path):
    counts = pattern_counts(make_trials())
    out = tmp_path / "map.png"
    assert plot_classification_map(counts, out) == [out, tmp_path / "map.pdf"]
    data = out.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 20_000
    assert sorted(p.name for p in tmp_path.iterdir()) == ["map.pdf", "map.png"]
    assert (tmp_path / "map.pdf").read_bytes().startswith(b"%PDF")
    # 150 dpi (pHYs: pixels per metre), as every figure of the project
    assert int.from_bytes(data[data.index(b"pHYs") + 4:][:4], "big") == round(150 / 0.0254)
    again = tmp_path / "again" / "map.png"
    plot_classification_map(counts, again)
    assert again.read_bytes() == data, "same counts, same bytes"
    with pytest.raises(HumanobsError, match="no counts"):
        plot_classification_map(counts.iloc[:0], tmp_path / "empty.png")
