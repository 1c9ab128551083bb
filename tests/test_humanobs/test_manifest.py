"""Manifest reading and row validation (DESIGN.md `scalegrasp analyze` contract)."""

import pickle
from pathlib import Path

import pytest

from humanobs.exceptions import ManifestError, TrialSpecError
from humanobs.manifest import REQUIRED_COLUMNS, TrialRowError, TrialSpec, read_manifest

HEADER = "trial_id,video,mm_per_px,hand_span_mm,object_shape,object_circumference_mm,surface"
GOOD = "t1,videos/t1.avi,0.5,180,circle,60,paper"


def write(tmp_path: Path, text: str, name: str = "manifest.csv") -> Path:
    p = tmp_path / name
    p.write_text(text, encoding="utf-8")
    return p


def test_valid_row_resolves_paths_and_keeps_extra_columns(tmp_path):
    p = write(tmp_path, HEADER + ",markers_init,subject,true_pattern,notes\n"
              + GOOD + ",init/t1.csv,S01,dam,hello\n"
              + "t2,/abs/v.avi,0.25,200,Triangle,90,RUBBER,,S02,direct,\n")
    specs = read_manifest(p)
    assert all(isinstance(s, TrialSpec) for s in specs)
    s1, s2 = specs
    assert s1.video == tmp_path / "videos" / "t1.avi"
    assert s1.markers_init == tmp_path / "init" / "t1.csv"
    assert s1.marker_set is None and s1.subject == "S01" and s1.label == ""
    assert dict(s1.extra) == {"true_pattern": "dam", "notes": "hello"}
    assert s1.row_number == 1 and s2.row_number == 2
    assert s1.d_h == pytest.approx(60 / 180)
    assert s2.video == Path("/abs/v.avi") and s2.markers_init is None
    assert s2.object_shape == "triangle" and s2.surface == "rubber"
    values = s1.manifest_values()
    assert values["true_pattern"] == "dam" and values["video"] == str(s1.video)


def test_missing_file_is_manifest_error(tmp_path):
    with pytest.raises(ManifestError, match="does not exist"):
        read_manifest(tmp_path / "nope.csv")


@pytest.mark.parametrize("drop", ["video", "surface", "mm_per_px"])
def test_missing_required_column_names_file_and_column(tmp_path, drop):
    cols = [c for c in REQUIRED_COLUMNS if c != drop]
    p = write(tmp_path, ",".join(cols) + "\n")
    with pytest.raises(ManifestError) as info:
        read_manifest(p)
    assert str(p) in str(info.value) and drop in str(info.value)
    assert "missing required column" in str(info.value)


def test_empty_manifest_and_repeated_column(tmp_path):
    with pytest.raises(ManifestError, match="empty manifest"):
        read_manifest(write(tmp_path, ""))
    with pytest.raises(ManifestError, match="repeated column"):
        read_manifest(write(tmp_path, HEADER + ",surface\n"))


@pytest.mark.parametrize(
    ("row", "column", "fragment"),
    [
        ("t1,v.avi,abc,180,circle,60,paper", "mm_per_px", "expected a number"),
        ("t1,v.avi,0.5,nan,circle,60,paper", "hand_span_mm", "finite number > 0"),
        ("t1,v.avi,0.5,180,circle,-3,paper", "object_circumference_mm", "> 0"),
        ("t1,v.avi,0,180,circle,60,paper", "mm_per_px", "> 0"),
        ("t1,v.avi,0.5,180,circle,inf,paper", "object_circumference_mm", "finite"),
        ("t1,v.avi,,180,circle,60,paper", "mm_per_px", "empty value"),
        ("t1,v.avi,0.5,180,oval,60,paper", "object_shape",
         "valid: circle, hexagon, rectangle, triangle"),
        ("t1,v.avi,0.5,180,circle,60,glass", "surface", "valid: paper, rubber"),
        (",v.avi,0.5,180,circle,60,paper", "trial_id", "empty trial_id"),
        ("../evil,v.avi,0.5,180,circle,60,paper", "trial_id", "folder name"),
        ("a b,v.avi,0.5,180,circle,60,paper", "trial_id", "folder name"),
        ("trials.csv,v.avi,0.5,180,circle,60,paper", "trial_id", "folder name"),
        ("t1,,0.5,180,circle,60,paper", "video", "empty value"),
    ],
)
def test_bad_row_is_an_error_naming_file_row_and_column(tmp_path, row, column, fragment):
    p = write(tmp_path, HEADER + "\n" + "ok1,v.avi,0.5,180,circle,60,paper\n" + row + "\n"
              + "ok2,v.avi,0.5,180,circle,60,paper\n")
    entries = read_manifest(p)
    assert len(entries) == 3
    assert isinstance(entries[0], TrialSpec) and isinstance(entries[2], TrialSpec)
    err = entries[1]
    assert isinstance(err, TrialRowError)
    assert err.row_number == 2
    assert str(p) in err.message and "row 2" in err.message
    assert f"'{column}'" in err.message and fragment in err.message
    assert err.values["surface"] == row.split(",")[6]


def test_duplicated_trial_id_marks_later_rows(tmp_path):
    p = write(tmp_path, HEADER + "\n" + GOOD + "\n" + "t2,v.avi,0.5,180,circle,60,paper\n" + GOOD
              + "\n")
    a, b, c = read_manifest(p)
    assert isinstance(a, TrialSpec) and isinstance(b, TrialSpec)
    assert isinstance(c, TrialRowError)
    assert "duplicated trial_id 't1'" in c.message and "row 1" in c.message
    assert "row 3" in c.message


def test_blank_lines_skipped_and_too_many_fields(tmp_path):
    p = write(tmp_path, HEADER + "\n\n" + GOOD + "\n,,,,,,\n"
              + "t2,v.avi,0.5,180,circle,60,paper,x\n")
    a, b = read_manifest(p)
    assert isinstance(a, TrialSpec)
    assert isinstance(b, TrialRowError) and "8 fields" in b.message and "row 2" in b.message


def test_bom_and_whitespace_tolerated(tmp_path):
    p = tmp_path / "m.csv"
    p.write_text("\ufeff" + HEADER.replace(",", " , ") + "\n t1 , v.avi , 0.5 , 180 , circle , 60 ,"
                 " paper \n", encoding="utf-8")
    (s,) = read_manifest(p)
    assert isinstance(s, TrialSpec) and s.trial_id == "t1" and s.mm_per_px == 0.5


def test_trialspec_validates_directly():
    kw = dict(trial_id="t", video=Path("/v.avi"), mm_per_px=0.5, hand_span_mm=180.0,
              object_shape="circle", object_circumference_mm=60.0, surface="paper")
    assert TrialSpec(**kw).d_h == pytest.approx(1 / 3)
    with pytest.raises(TrialSpecError, match="absolute"):
        TrialSpec(**{**kw, "video": Path("rel.avi")})
    with pytest.raises(TrialSpecError, match="mm_per_px"):
        TrialSpec(**{**kw, "mm_per_px": float("nan")})
    with pytest.raises(TrialSpecError, match=r"object_shape.*also square = rectangle"):
        TrialSpec(**{**kw, "object_shape": "star"})
    assert TrialSpec(**{**kw, "object_shape": "square"}).object_shape == "rectangle"
    with pytest.raises(TrialSpecError, match="trial_id"):
        TrialSpec(**{**kw, "trial_id": "a/b"})
    with pytest.raises(TrialSpecError, match="mm_per_px"):
        TrialSpec(**{**kw, "mm_per_px": True})
    extra = {"a": "1"}
    spec = TrialSpec(**kw, extra=extra)
    extra["b"] = "2"
    assert dict(spec.extra) == {"a": "1"}  # a private copy
    assert pickle.loads(pickle.dumps(spec)) == spec  # specs go to worker processes


MARKERS_HEADER = ("trial_id,video,markers,fps,individual,mm_per_px,hand_span_mm,object_shape,"
                  "object_circumference_mm,surface")


def test_markers_rows_resolve_paths_fps_and_individual(tmp_path):
    p = write(tmp_path, MARKERS_HEADER + "\n"
              + "d,,dlc/t.csv,30,mouse2,0.5,180,circle,60,paper\n"
              + "m,v.avi,mocap/t.c3d,,,,180,circle,60,paper\n"
              + "s,,t.SLP,,,0.25,180,circle,60,paper\n")
    d, m, s = read_manifest(p)
    assert d.markers == tmp_path / "dlc" / "t.csv" and d.video is None
    assert d.fps == 30.0 and d.individual == "mouse2" and d.mm_per_px == 0.5
    assert m.markers == tmp_path / "mocap" / "t.c3d" and m.video == tmp_path / "v.avi"
    assert m.mm_per_px is None and m.fps is None  # 3-D files are mm and store their rate
    assert s.fps is None and s.individual == ""
    values = d.manifest_values()
    assert values["markers"] == str(d.markers) and values["video"] == ""
    assert values["individual"] == "mouse2" and "fps" not in values
    assert m.manifest_values()["mm_per_px"] == ""


def test_manifest_with_markers_column_only(tmp_path):
    header = MARKERS_HEADER.replace("video,", "")
    (spec,) = read_manifest(write(tmp_path, header + "\nd,t.h5,25,,0.5,180,circle,60,paper\n"))
    assert isinstance(spec, TrialSpec) and spec.video is None and spec.fps == 25.0


@pytest.mark.parametrize(
    ("row", "column", "fragments"),
    [
        ("x,,,,,0.5,180,circle,60,paper", "video", ["neither"]),
        ("x,,t.json,,,0.5,180,circle,60,paper", "markers", ["t.json", "unknown", ".trc"]),
        ("x,,t.csv,,,0.5,180,circle,60,paper", "fps", ["t.csv", "stores no frame rate"]),
        ("x,,t.h5,,,0.5,180,circle,60,paper", "fps", ["t.h5"]),
        ("x,,t.csv,0,,0.5,180,circle,60,paper", "fps", ["> 0"]),
        ("x,,t.slp,,,,180,circle,60,paper", "mm_per_px", ["2-D marker file", "t.slp"]),
        ("x,v.avi,,,,,180,circle,60,paper", "mm_per_px", ["empty value"]),
    ],
)
def test_bad_markers_row_names_file_row_and_column(tmp_path, row, column, fragments):
    p = write(tmp_path, MARKERS_HEADER + "\n" + row + "\n")
    (err,) = read_manifest(p)
    assert isinstance(err, TrialRowError), err
    assert str(p) in err.message and "row 1" in err.message and f"'{column}'" in err.message
    for fragment in fragments:
        assert fragment in err.message


def test_header_needs_video_or_markers(tmp_path):
    header = MARKERS_HEADER.replace("video,markers,", "")
    with pytest.raises(ManifestError, match=r"missing required column.*video \(or markers\)"):
        read_manifest(write(tmp_path, header + "\n"))
