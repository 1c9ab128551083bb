"""read_markers dispatch, the ImportedMarkers container and the optional-library message."""

from __future__ import annotations

import sys
import numpy as np
import pytest

import humanobs.formats as formats
from humanobs.exceptions import HumanobsError
from humanobs.formats import ImportedMarkers, read_markers
from humanobs.formats._core import require

from _formats_data import REAL


def test_exported_names_resolve() -> None:
    for name in formats.__all__:
        assert hasattr(formats, name), name


def test_unknown_extension_and_missing_file() -> None:
    with pytest.raises(HumanobsError, match=r"trial.mat: unknown marker file extension '.mat'; "
                                            r"valid: .csv, .h5, .slp, .c3d, .trc, .tsv"):
        read_markers("trial.mat")
    with pytest.raises(HumanobsError, match=r"nothere.c3d: no such marker file"):
        read_markers("nothere.c3d")
    with pytest.raises(HumanobsError, match=r"min_likelihood must be in \[0, 1\], got 1.5"):
        read_markers(REAL / "sleap/dlc_testdata.csv", fps=1.0, min_likelihood=1.5)


def test_missing_optional_library_says_how_to_install(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setitem(sys.modules, "ezc3d", None)  # makes `import ezc3d` fail
    with pytest.raises(HumanobsError, match=r"walk.c3d: .*'ezc3d'.*'scalegrasp\[formats\]'"):
        require("ezc3d", "walk.c3d")
    with pytest.raises(HumanobsError, match=r"pip install 'scalegrasp\[formats\]'"):
        read_markers(REAL / "kineticstoolkit/sample_static.c3d")


def _markers(**kw: object) -> ImportedMarkers:
    xy = np.array([[[1.0, 2.0], [np.nan, np.nan]]])
    args = dict(names=("a", "b"), frame=[0], time_s=[0.0], xy=xy, likelihood=[[0.9, 0.0]],
                visible=[[True, False]], units="px", fps=30.0, source="dlc_csv")
    args.update(kw)
    return ImportedMarkers(**args)  # type: ignore[arg-type]


def test_container_is_validated_and_frozen() -> None:
    m = _markers()
    with pytest.raises(AttributeError):
        m.fps = 1.0  # type: ignore[misc]
    with pytest.raises(ValueError):
        m.xy[0, 0, 0] = 5.0
    with pytest.raises(HumanobsError, match="visible must be False exactly where xy is NaN"):
        _markers(visible=[[True, True]])
    with pytest.raises(HumanobsError, match=r"likelihood must be in \[0, 1\]"):
        _markers(likelihood=[[1.5, 0.0]])
    with pytest.raises(HumanobsError, match="duplicate marker names"):
        _markers(names=("a", "a"))
    with pytest.raises(HumanobsError, match="units must be 'px' or 'mm'"):
        _markers(units="cm")


def test_to_frame_layout_for_2d_and_3d() -> None:
    f2 = _markers().to_frame()
    assert list(f2.columns) == ["frame", "time_s", "marker", "x_px", "y_px", "visible",
                                "likelihood"]
    assert f2["marker"].tolist() == ["a", "b"] and f2["visible"].tolist() == [1, 0]
    f3 = _markers(units="mm", source="c3d").to_frame()
    assert list(f3.columns)[-2:] == ["x_mm", "y_mm"]
    assert f3["x_px"].isna().all() and f3["x_mm"].iloc[0] == 1.0 and np.isnan(f3["y_mm"].iloc[1])
