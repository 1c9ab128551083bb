"""The analysis manifest: one CSV row per recorded trial (DESIGN.md, ``scalegrasp analyze``).

Required columns: ``trial_id, mm_per_px, hand_span_mm, object_shape, object_circumference_mm,
surface`` and ``video`` or ``markers`` (or both); optional: ``fps, individual, markers_init,
marker_set, subject, label``; any other column is kept verbatim (``TrialSpec.extra``) and copied to
``trials.csv``. Paths are relative to the manifest's folder.

A row analyses either a video (``video``) or a marker file of another tool (``markers``: the format
follows the extension, see :func:`humanobs.formats.read_markers`; ``video`` is then optional and
only used for ``--labeled-video``). DeepLabCut files (``.csv``, ``.h5``) store no frame rate: such a
row needs ``fps`` [Hz]. ``individual`` picks the multi-animal DeepLabCut individual or the SLEAP
track (default: the first). ``mm_per_px`` may be empty for 3-D marker files (``.c3d``, ``.trc``,
``.tsv``: already in mm); it is required for videos and 2-D marker files.

Two kinds of problems are told apart:

* the manifest as a whole is unusable (file missing or unreadable, a required column missing):
  :func:`read_manifest` raises :class:`~humanobs.exceptions.ManifestError`;
* one row is invalid (a bad number, an unknown shape, an empty, duplicated or unsafe ``trial_id``):
  that row becomes a :class:`TrialRowError` whose message names the manifest file, the row and the
  column, and the other rows are read as usual.

Row numbers count data rows from 1 (the header line is not counted), so row ``n`` is line
``n + 1`` of a CSV without embedded line breaks.
"""

from __future__ import annotations

import csv
import math
import re
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path

from humanobs.exceptions import ManifestError, TrialSpecError
from humanobs.objects import _ALIASES as SHAPE_ALIASES
from humanobs.objects import SHAPES

REQUIRED_COLUMNS: tuple[str, ...] = (
    "trial_id",
    "mm_per_px",
    "hand_span_mm",
    "object_shape",
    "object_circumference_mm",
    "surface",
)
"""Columns every manifest must have (plus at least one of :data:`SOURCE_COLUMNS`)."""

SOURCE_COLUMNS: tuple[str, ...] = ("video", "markers")
"""A manifest needs at least one of these columns; a row needs a value in at least one."""

OPTIONAL_COLUMNS: tuple[str, ...] = (
    "video", "markers", "fps", "individual", "markers_init", "marker_set", "subject", "label",
)
"""Columns with a meaning that a manifest may leave out (or leave empty in a row)."""

SURFACES: tuple[str, ...] = ("paper", "rubber")
"""Valid ``surface`` values (drawing paper: low friction; rubber: high friction)."""

MARKER_EXTENSIONS: tuple[str, ...] = (".csv", ".h5", ".slp", ".c3d", ".trc", ".tsv")
"""Extensions of ``markers`` files (:data:`humanobs.formats.EXTENSIONS`)."""

MARKER_EXTENSIONS_3D: tuple[str, ...] = (".c3d", ".trc", ".tsv")
"""3-D (mm) marker files: ``mm_per_px`` is not needed."""

MARKER_EXTENSIONS_NO_FPS: tuple[str, ...] = (".csv", ".h5")
"""DeepLabCut files, which store no frame rate: the row needs ``fps``."""

_SAFE_ID = re.compile(r"[A-Za-z0-9][A-Za-z0-9._-]*")
_MAX_ID_LEN = 128
_RESERVED_IDS = {"trials.csv", "con", "prn", "aux", "nul"} | {
    f"{d}{i}" for d in ("com", "lpt") for i in range(1, 10)
}


def _check_trial_id(trial_id: str) -> None:
    if not trial_id:
        raise TrialSpecError("column 'trial_id': empty trial_id")
    if (
        len(trial_id) > _MAX_ID_LEN
        or not _SAFE_ID.fullmatch(trial_id)
        or trial_id.lower() in _RESERVED_IDS
    ):
        raise TrialSpecError(
            f"column 'trial_id': {trial_id!r} cannot be used as a folder name; use at most "
            f"{_MAX_ID_LEN} letters, digits, '.', '_' or '-', starting with a letter or digit "
            "(not 'trials.csv' or a reserved device name)"
        )


def _check_positive(name: str, value: float) -> None:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise TrialSpecError(f"column {name!r}: expected a number, got {value!r}")
    if not math.isfinite(value) or value <= 0:
        raise TrialSpecError(f"column {name!r}: must be a finite number > 0, got {value!r}")


@dataclass(frozen=True)
class TrialSpec:
    """One valid manifest row.

    Attributes:
        trial_id: Identifier, safe as a folder name (outputs go to ``DIR/<trial_id>/``).
        video: Absolute path of the video (existence is checked by the pipeline, not here), or
            None for a ``markers`` row without a video.
        mm_per_px: Image scale [mm/px], > 0; None only for a 3-D ``markers`` file.
        hand_span_mm: Thumb tip to index tip length L_h of the subject [mm], > 0.
        object_shape: One of ``circle, hexagon, rectangle, triangle``
            (:data:`humanobs.objects.SHAPES`, the names ``transfer.column.SHAPES`` and every
            ``--shape`` option use); ``square`` is accepted as ``rectangle`` (the dissertation's
            rectangular objects have a square section) and stored as ``rectangle``.
        object_circumference_mm: Circumference L_o of the object's cross-section [mm], > 0.
        surface: ``paper`` or ``rubber``.
        markers_init: Absolute path of the frame-0 marker positions CSV, or None (automatic).
        marker_set: Absolute path of a marker-set TOML file, or None (the built-in set).
        subject: Subject identifier ("" when not given).
        label: Free label ("" when not given).
        extra: Unknown manifest columns, name -> raw string, in manifest order (a private copy;
            a plain dict so that specs pickle to worker processes).
        row_number: Data row number in the manifest (1 = first row after the header); 0 if unknown.
        manifest: The manifest file this row came from, or None.
        markers: Absolute path of a marker file of another tool (analysed instead of the video),
            or None.
        fps: Frame rate [Hz] for marker files that store none (DeepLabCut), or None.
        individual: Multi-animal DeepLabCut individual / SLEAP track ("" = the first).
    """

    trial_id: str
    video: Path | None
    mm_per_px: float | None
    hand_span_mm: float
    object_shape: str
    object_circumference_mm: float
    surface: str
    markers_init: Path | None = None
    marker_set: Path | None = None
    subject: str = ""
    label: str = ""
    extra: Mapping[str, str] = field(default_factory=dict)
    row_number: int = 0
    manifest: Path | None = None
    markers: Path | None = None
    fps: float | None = None
    individual: str = ""

    def __post_init__(self) -> None:
        if not isinstance(self.trial_id, str):
            raise TrialSpecError(f"column 'trial_id': expected a string, got {self.trial_id!r}")
        _check_trial_id(self.trial_id)
        for name in ("video", "markers", "markers_init", "marker_set"):
            value = getattr(self, name)
            if value is None:
                continue
            if not isinstance(value, Path) or not value.is_absolute():
                raise TrialSpecError(f"column {name!r}: expected an absolute Path, got {value!r}")
        if self.video is None and self.markers is None:
            raise TrialSpecError(
                "columns 'video'/'markers': the row gives neither; give a video file or a marker "
                "file of another tool"
            )
        ext = "" if self.markers is None else self.markers.suffix.lower()
        if self.markers is not None and ext not in MARKER_EXTENSIONS:
            raise TrialSpecError(
                f"column 'markers': {self.markers}: unknown marker file extension {ext!r}; valid: "
                f"{', '.join(MARKER_EXTENSIONS)}"
            )
        needs_scale = self.markers is None or ext not in MARKER_EXTENSIONS_3D
        if self.mm_per_px is None and needs_scale:
            what = "a video" if self.markers is None else f"the 2-D marker file {self.markers}"
            raise TrialSpecError(
                f"column 'mm_per_px': empty value, expected a number > 0 (required for {what}; "
                "only 3-D marker files .c3d/.trc/.tsv are already in mm)"
            )
        for name in ("mm_per_px", "hand_span_mm", "object_circumference_mm", "fps"):
            value = getattr(self, name)
            if value is None and name in ("mm_per_px", "fps"):
                continue
            _check_positive(name, value)
            object.__setattr__(self, name, float(value))
        if self.fps is None and ext in MARKER_EXTENSIONS_NO_FPS:
            raise TrialSpecError(
                f"column 'fps': empty or missing, but the DeepLabCut file {self.markers} stores no "
                "frame rate; give the recording's frame rate [Hz] in an 'fps' column"
            )
        if not isinstance(self.individual, str):
            raise TrialSpecError("column 'individual': expected a string")
        shape = SHAPE_ALIASES.get(self.object_shape, self.object_shape)
        if shape not in SHAPES:
            aliases = ", ".join(f"{a} = {s}" for a, s in SHAPE_ALIASES.items())
            raise TrialSpecError(
                f"column 'object_shape': unknown shape {self.object_shape!r}; "
                f"valid: {', '.join(SHAPES)} (also {aliases})"
            )
        object.__setattr__(self, "object_shape", shape)
        if self.surface not in SURFACES:
            raise TrialSpecError(
                f"column 'surface': unknown surface {self.surface!r}; valid: {', '.join(SURFACES)}"
            )
        for name in ("subject", "label"):
            if not isinstance(getattr(self, name), str):
                raise TrialSpecError(f"column {name!r}: expected a string")
        object.__setattr__(self, "extra", {str(k): str(v) for k, v in self.extra.items()})

    @property
    def d_h(self) -> float:
        """Normalised object size d_h = L_o / L_h (dimensionless)."""
        return self.object_circumference_mm / self.hand_span_mm

    @property
    def where(self) -> str:
        """``"<manifest>, row <n>"`` for messages (or ``"trial <id>"`` without a manifest)."""
        if self.manifest is None:
            return f"trial {self.trial_id!r}"
        return f"{self.manifest}, row {self.row_number} (trial {self.trial_id!r})"

    def manifest_values(self) -> dict[str, object]:
        """Every manifest column of this row (paths as absolute strings, "" when absent).

        ``fps`` is not among them: the ``trials.csv`` column ``fps`` is the rate analysed (for a
        DeepLabCut file, this manifest value).

        Returns:
            Column -> value, the required and optional columns first, then :attr:`extra`.
        """
        return {
            "trial_id": self.trial_id,
            "video": "" if self.video is None else str(self.video),
            "markers": "" if self.markers is None else str(self.markers),
            "mm_per_px": "" if self.mm_per_px is None else self.mm_per_px,
            "hand_span_mm": self.hand_span_mm,
            "object_shape": self.object_shape,
            "object_circumference_mm": self.object_circumference_mm,
            "surface": self.surface,
            "markers_init": "" if self.markers_init is None else str(self.markers_init),
            "marker_set": "" if self.marker_set is None else str(self.marker_set),
            "subject": self.subject,
            "label": self.label,
            "individual": self.individual,
            **self.extra,
        }


@dataclass(frozen=True)
class TrialRowError:
    """A manifest row that could not be turned into a :class:`TrialSpec`.

    Attributes:
        trial_id: The row's trial_id as written (may be empty).
        row_number: Data row number (1 = first row after the header).
        message: What is wrong, naming the manifest file, the row and the column.
        values: The row's raw values, column -> string, in manifest order.
    """

    trial_id: str
    row_number: int
    message: str
    values: Mapping[str, str] = field(default_factory=dict)

    def __post_init__(self) -> None:
        object.__setattr__(self, "values", dict(self.values))


def _parse_number(raw: str, column: str) -> float:
    try:
        value = float(raw)
    except ValueError:
        raise TrialSpecError(
            f"column {column!r}: expected a number > 0, got {raw!r}" if raw else
            f"column {column!r}: empty value, expected a number > 0"
        ) from None
    if not math.isfinite(value) or value <= 0:
        raise TrialSpecError(f"column {column!r}: must be a finite number > 0, got {raw!r}")
    return value


def _parse_path(raw: str, base: Path) -> Path | None:
    if not raw:
        return None
    p = Path(raw).expanduser()
    return p if p.is_absolute() else (base / p).absolute()


def _spec_from_row(row: Mapping[str, str], *, base: Path, manifest: Path, row_number: int,
                   extra_columns: list[str]) -> TrialSpec:
    video = row.get("video", "")
    markers = row.get("markers", "")
    if not video and not markers:
        if "markers" not in row:
            raise TrialSpecError("column 'video': empty value, expected a video file path")
        raise TrialSpecError(
            "columns 'video'/'markers': both empty (the row gives neither), expected a video "
            "file or a marker file path"
        )
    scale = row["mm_per_px"]
    fps = row.get("fps", "")
    return TrialSpec(
        trial_id=row["trial_id"],
        video=_parse_path(video, base),
        markers=_parse_path(markers, base),
        fps=_parse_number(fps, "fps") if fps else None,
        individual=row.get("individual", ""),
        mm_per_px=(_parse_number(scale, "mm_per_px") if scale or not markers else None),
        hand_span_mm=_parse_number(row["hand_span_mm"], "hand_span_mm"),
        object_shape=row["object_shape"].lower(),
        object_circumference_mm=_parse_number(
            row["object_circumference_mm"], "object_circumference_mm"
        ),
        surface=row["surface"].lower(),
        markers_init=_parse_path(row.get("markers_init", ""), base),
        marker_set=_parse_path(row.get("marker_set", ""), base),
        subject=row.get("subject", ""),
        label=row.get("label", ""),
        extra={c: row.get(c, "") for c in extra_columns},
        row_number=row_number,
        manifest=manifest,
    )


def read_manifest(path: str | Path, /) -> list[TrialSpec | TrialRowError]:
    """Read and validate a manifest CSV.

    Args:
        path: The manifest file (UTF-8, a header line, one row per trial).

    Returns:
        One entry per data row, in file order: a :class:`TrialSpec` or a :class:`TrialRowError`. A
        ``trial_id`` already used by an earlier row makes the later row an error.

    Raises:
        ManifestError: The file is missing or unreadable, has no header, repeats a column name or
            lacks required columns (the message names the file and the missing columns).
    """
    path = Path(path).expanduser().absolute()
    try:
        with path.open(newline="", encoding="utf-8-sig") as fh:
            reader = csv.reader(fh)
            lines = list(reader)
    except FileNotFoundError:
        raise ManifestError(f"{path}: manifest file does not exist") from None
    except (OSError, UnicodeDecodeError, csv.Error) as exc:
        raise ManifestError(f"{path}: cannot read manifest: {exc}") from None
    if not lines or not any(cell.strip() for cell in lines[0]):
        raise ManifestError(
            f"{path}: empty manifest; expected a header with columns {', '.join(REQUIRED_COLUMNS)}"
        )
    header = [c.strip() for c in lines[0]]
    dupes = sorted({c for c in header if header.count(c) > 1 and c})
    if dupes:
        raise ManifestError(f"{path}: repeated column name(s) in the header: {', '.join(dupes)}")
    missing = [c for c in REQUIRED_COLUMNS if c not in header]
    if not any(c in header for c in SOURCE_COLUMNS):
        missing.insert(1, "video (or markers)")
    if missing:
        raise ManifestError(
            f"{path}: missing required column(s): {', '.join(missing)} "
            f"(required: {', '.join(REQUIRED_COLUMNS)} and video or markers; found: "
            f"{', '.join(header)})"
        )
    known = set(REQUIRED_COLUMNS) | set(OPTIONAL_COLUMNS)
    extra_columns = [c for c in header if c and c not in known]
    base = path.parent
    out: list[TrialSpec | TrialRowError] = []
    seen: dict[str, int] = {}
    row_number = 0
    for cells in lines[1:]:
        if not any(cell.strip() for cell in cells):
            continue  # blank line
        row_number += 1
        values = {
            c: (cells[i].strip() if i < len(cells) else "") for i, c in enumerate(header) if c
        }
        trial_id = values["trial_id"]
        where = f"{path}, row {row_number}" + (f" (trial {trial_id!r})" if trial_id else "")
        try:
            if len(cells) > len(header) and any(c.strip() for c in cells[len(header):]):
                raise TrialSpecError(
                    f"{len(cells)} fields but the header has {len(header)} columns"
                )
            if trial_id in seen:
                raise TrialSpecError(
                    f"column 'trial_id': duplicated trial_id {trial_id!r} (first used in row "
                    f"{seen[trial_id]})"
                )
            spec = _spec_from_row(
                values, base=base, manifest=path, row_number=row_number,
                extra_columns=extra_columns,
            )
        except TrialSpecError as exc:
            out.append(TrialRowError(trial_id, row_number, f"{where}: {exc}", values))
        else:
            out.append(spec)
        if trial_id and trial_id not in seen:
            seen[trial_id] = row_number
    return out
