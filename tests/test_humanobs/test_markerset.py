from pathlib import Path

import pytest

from humanobs import DEFAULT_MARKER_SET, Chain, MarkerSet, MarkerSetError, load_marker_set

DATA = Path(__file__).resolve().parents[2] / "data" / "marker_sets"


def test_shipped_default_file_equals_builtin():
    assert load_marker_set(DATA / "default.toml") == DEFAULT_MARKER_SET


def test_default_names_and_columns_follow_design_contract():
    assert DEFAULT_MARKER_SET.names == (
        "wrist", "index_mcp", "index_pip", "index_dip", "index_tip",
        "thumb_mp", "thumb_ip", "thumb_tip", "object_center", "object_rim",
    )
    assert DEFAULT_MARKER_SET.chain("index").sign == 1
    assert DEFAULT_MARKER_SET.chain("thumb").sign == -1


def test_missing_file_names_the_file(tmp_path):
    with pytest.raises(MarkerSetError, match="nope.toml"):
        load_marker_set(tmp_path / "nope.toml")


def test_malformed_file_is_a_clear_error(tmp_path):
    p = tmp_path / "bad.toml"
    p.write_text(
        '[chains.index]\nsign = 1\nmarkers = ["a", "b"]\njoint_angles = []\ntip_angle = "t"\n'
    )
    with pytest.raises(MarkerSetError, match="bad.toml.*at least 3 markers"):
        load_marker_set(p)


def test_chain_validation():
    with pytest.raises(MarkerSetError, match="sign"):
        Chain("x", 2, ("a", "b", "c"), ("j",), "t")
    with pytest.raises(MarkerSetError, match="joint angle names"):
        Chain("x", 1, ("a", "b", "c"), (), "t")
    with pytest.raises(MarkerSetError, match="also a chain marker"):
        MarkerSet(chains=(Chain("x", 1, ("a", "b", "c"), ("j",), "t"),), object_center="a")
