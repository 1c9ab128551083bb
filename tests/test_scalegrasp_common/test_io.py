"""scalegrasp_common.io: atomic writers; the fast CSV path writes exactly what pandas writes."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from scalegrasp_common.io import write_csv, write_json

_floats = st.floats(allow_nan=True, allow_infinity=True, width=64)


@settings(max_examples=60, deadline=None)
@given(
    xs=st.lists(_floats, min_size=0, max_size=20),
    names=st.lists(st.sampled_from(["wrist", "index_tip", "a b", None]), min_size=20,
                   max_size=20),
)
def test_fast_csv_matches_pandas(tmp_path_factory, xs, names):
    n = len(xs)
    frame = pd.DataFrame({
        "frame": np.arange(n),
        "x_px": np.asarray(xs, np.float64),
        "marker": pd.array(names[:n], dtype="string") if n else pd.array([], dtype="string"),
        "visible": np.arange(n) % 2 == 0,
        "n": np.arange(n, dtype=np.int32),
    })
    path = tmp_path_factory.mktemp("csv") / "t.csv"
    write_csv(path, frame)
    assert path.read_text(encoding="utf-8") == frame.to_csv(index=False)


@pytest.mark.parametrize("frame", [
    pd.DataFrame({"a": [1.0, 2.0], "b": ["x,y", "z"]}),            # needs quoting
    pd.DataFrame({"a": [1.0, 2.0], "b": ['say "hi"', ""]}),         # quotes, empty string
    pd.DataFrame({"a": np.array([0.1, 0.2], np.float32), "b": [1, 2]}),  # float32 repr
    pd.DataFrame({"a": pd.array([1, None], dtype="Int64"), "b": [1, 2]}),
    pd.DataFrame({"only": [1.5, np.nan]}),
])
def test_other_frames_are_written_by_pandas(tmp_path, frame):
    write_csv(tmp_path / "t.csv", frame)
    assert (tmp_path / "t.csv").read_text(encoding="utf-8") == frame.to_csv(index=False)
    back = pd.read_csv(tmp_path / "t.csv", keep_default_na=False, na_values=[""])
    assert list(back.columns) == list(frame.columns)


def test_options_go_to_pandas_and_no_temporary_file_is_left(tmp_path):
    frame = pd.DataFrame({"a": [1.23456, 2.0], "b": [3, 4]})
    write_csv(tmp_path / "t.csv", frame, float_format="%.2f")
    assert (tmp_path / "t.csv").read_text() == "a,b\n1.23,3\n2.00,4\n"
    write_json(tmp_path / "t.json", {"x": float("nan")})
    assert (tmp_path / "t.json").read_text() == '{\n  "x": null\n}\n'
    assert sorted(p.name for p in tmp_path.iterdir()) == ["t.csv", "t.json"]
