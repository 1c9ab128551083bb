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


def _with(tmp_path: Path, extra: str) -> Path:
    text = (Path(__file__).parents[2] / "data" / "marker_sets" / "default.toml").read_text(
        encoding="utf-8")
    p = tmp_path / "set.toml"
    p.write_text(text + "\n" + extra, encoding="utf-8")
    return p


def test_import_defaults_keep_the_builtin_set():
    ms = DEFAULT_MARKER_SET
    assert ms.aliases == () and ms.x_axis is None and ms.y_axis is None
    assert ms.up_axis == "z" and ms.min_likelihood == 0.6
    assert ms.file_names == {n: n for n in ms.names}
    proj = ms.projection()
    assert proj.fit and proj.up_axis == "z"
    assert set(proj.fit_markers) == {m for c in ms.chains for m in c.markers}


def test_aliases_projection_and_min_likelihood_are_read(tmp_path):
    ms = load_marker_set(_with(tmp_path, '[aliases]\nindex_tip = "Finger1"\nwrist = "Hand"\n\n'
                                          '[import]\nmin_likelihood = 0.9\n\n'
                                          '[projection]\nx_axis = [1, 0, 0]\ny_axis = [0, 0, 2]\n'))
    assert dict(ms.aliases) == {"index_tip": "Finger1", "wrist": "Hand"}
    assert ms.file_names["index_tip"] == "Finger1" and ms.file_names["thumb_tip"] == "thumb_tip"
    assert ms.min_likelihood == 0.9
    proj = ms.projection()
    assert not proj.fit and proj.x_axis == (1.0, 0.0, 0.0) and proj.y_axis == (0.0, 0.0, 2.0)
    fit = load_marker_set(_with(tmp_path, '[projection]\nplane = "fit"\nup_axis = "y"\n'))
    assert fit.projection().fit and fit.up_axis == "y"


@pytest.mark.parametrize(
    ("extra", "fragments"),
    [
        ('[aliases]\npinky = "P"\n', ["aliases", "pinky", "not a marker"]),
        ('[aliases]\nwrist = 3\n', ["aliases", "wrist", "non-empty string"]),
        ('[aliases]\nwrist = "A"\nindex_tip = "A"\n', ["same file name", "A"]),
        ('[import]\nmin_likelihood = 1.5\n', ["min_likelihood", "[0, 1]"]),
        ('[import]\nlikelihood = 0.5\n', ["[import]", "unknown key", "likelihood"]),
        ('[projection]\nplane = "table"\n', ["plane", "fit"]),
        ('[projection]\nup_axis = "w"\n', ["up_axis", "'w'"]),
        ('[projection]\nx_axis = [1, 0, 0]\n', ["both x_axis and y_axis"]),
        ('[projection]\nx_axis = [1, 0]\ny_axis = [0, 0, 1]\n', ["x_axis", "3 numbers"]),
        ('[projection]\nx_axis = [1, 0, 0]\ny_axis = [1, 0, 1]\n', ["perpendicular"]),
        ('[projection]\nplane = "fit"\nx_axis = [1, 0, 0]\ny_axis = [0, 0, 1]\n', ["not both"]),
        ('[projection]\nnormal = [0, 1, 0]\n', ["unknown key", "normal"]),
    ],
)
def test_bad_import_tables_name_the_file_and_key(tmp_path, extra, fragments):
    p = _with(tmp_path, extra)
    with pytest.raises(MarkerSetError) as info:
        load_marker_set(p)
    msg = str(info.value)
    assert str(p) in msg
    for fragment in fragments:
        assert fragment in msg, msg


def _hand_only_toml() -> str:
    """The shipped default marker set file without its [object] table."""
    lines = (DATA / "default.toml").read_text(encoding="utf-8").splitlines()
    out, skip = [], False
    for line in lines:
        if line.startswith("["):
            skip = line.strip() == "[object]"
        if not skip:
            out.append(line)
    return "\n".join(out) + "\n"


def test_a_file_without_an_object_table_is_a_hand_only_set(tmp_path):
    path = tmp_path / "hand.toml"
    path.write_text(_hand_only_toml(), encoding="utf-8")
    ms = load_marker_set(path)
    assert not ms.has_object and ms.object_markers == ()
    assert ms.object_center is None and ms.object_rim is None
    assert ms.chains == DEFAULT_MARKER_SET.chains
    assert ms.angle_columns == DEFAULT_MARKER_SET.angle_columns
    assert ms.names == tuple(n for n in DEFAULT_MARKER_SET.names if not n.startswith("object"))
    assert DEFAULT_MARKER_SET.has_object
    assert DEFAULT_MARKER_SET.object_markers == ("object_center", "object_rim")


def test_object_needs_both_markers_or_neither():
    chains = DEFAULT_MARKER_SET.chains
    with pytest.raises(MarkerSetError, match="both center and rim"):
        MarkerSet(chains=chains, object_center="c", object_rim=None)
    with pytest.raises(MarkerSetError, match="non-empty"):
        MarkerSet(chains=chains, object_center="", object_rim="r")
    assert MarkerSet(chains=chains, object_center=None, object_rim=None).names == (
        "wrist", "index_mcp", "index_pip", "index_dip", "index_tip", "thumb_mp", "thumb_ip",
        "thumb_tip")


def test_object_table_must_be_a_table(tmp_path):
    path = tmp_path / "bad.toml"
    path.write_text('object = "cube"\n' + _hand_only_toml(), encoding="utf-8")
    with pytest.raises(MarkerSetError, match=r"\[object\] must be a table") as exc:
        load_marker_set(path)
    assert str(path) in str(exc.value)
