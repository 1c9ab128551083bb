"""One trial from video to grasp pattern: the unit of work of ``scalegrasp analyze``.

:func:`analyze_trial` runs video probing, marker identification (``markers_init`` or automatic),
tracking, kinematics and event analysis for one :class:`~humanobs.manifest.TrialSpec`, or, for a
row with ``markers`` (a marker file of another tool), reads the markers with
:func:`humanobs.formats.read_markers` (the marker set's aliases, projection and min_likelihood) and
runs the same kinematics and event analysis on them; it writes

* ``DIR/<trial_id>/markers.csv``, ``kinematics.csv``, ``events.json`` (DESIGN.md layouts),
* ``DIR/<trial_id>/labeled.avi`` when asked for,
* ``DIR/<trial_id>/inputs.json`` last: hashes of the input files, the analysis-relevant manifest
  values, the options, the versions of scalegrasp and of the libraries the analysis runs on
  (:data:`ANALYSIS_VERSION_KEYS`), the result row and hashes of the outputs (what
  :func:`resume_row` checks: a trial analysed with other versions is analysed again),

all atomically, and returns the trial's ``trials.csv`` row. A user error (any
:class:`~humanobs.exceptions.HumanobsError`, or an unwritable output) never raises: the row gets
``status = "error"`` and a message naming the manifest row, the file and the problem.

Outputs survive failure: once the markers are tracked (or read), ``markers.csv`` is written at
once, then kinematics (``kinematics.csv``), the labeled video and the events (``events.json``)
follow. When one of these later stages fails with a user error, the outputs written so far are
kept and the row gets ``status = "partial"`` with ``error`` naming the stage (``kinematics``,
``labeled video`` or ``events``); no ``inputs.json`` is written, so ``--resume`` analyses a
partial trial again.
"""

from __future__ import annotations

import dataclasses
import functools
import hashlib
import itertools
import json
import logging
import math
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from humanobs.exceptions import HumanobsError, MarkerInitError, VideoError
from scalegrasp_common.io import write_csv, write_json, write_text, write_with
from scalegrasp_common.provenance import versions
from humanobs.kinematics import KinematicsOptions, TableTrack, compute_kinematics
from humanobs.manifest import TrialRowError, TrialSpec
from humanobs.markers import TrackerOptions, auto_init, read_markers_init, track_markers
from humanobs.markerset import DEFAULT_MARKER_SET, MarkerSet, load_marker_set

_log = logging.getLogger(__name__)

PIPELINE_VERSION = 1
"""Bumped when the analysis changes in a way that invalidates stored results (``--resume``)."""

ANALYSIS_VERSION_KEYS: tuple[str, ...] = (
    "scalegrasp", "numpy", "opencv", "scipy", "pandas", "python", "machine",
)
"""Keys of :func:`scalegrasp_common.provenance.versions` recorded in ``inputs.json`` and compared
by ``--resume``: everything that can change a tracked marker or a filtered angle (MuJoCo does
not: the human analysis never simulates)."""

RESULT_COLUMNS: tuple[str, ...] = (
    "trial_id", "status", "error", "pattern", "d_h", "T_a_s", "initial_adjustment", "n_frames",
    "fps", "visible_fraction",
)
"""Leading columns of every ``trials.csv`` row; the manifest columns follow."""

MANIFEST_OUTPUT_COLUMNS: tuple[str, ...] = (
    "video", "markers", "mm_per_px", "hand_span_mm", "object_shape", "object_circumference_mm",
    "surface", "markers_init", "marker_set", "subject", "label", "individual",
)
"""Manifest columns always present in ``trials.csv`` (after :data:`RESULT_COLUMNS`), then extras."""

_OUTPUTS = ("markers.csv", "kinematics.csv", "events.json")
_STAGES = ("kinematics", "labeled video", "events")
"""The stages after tracking whose failure leaves a ``partial`` trial, in the order they run."""
_LABELED = "labeled.avi"
_INPUTS = "inputs.json"


@dataclass(frozen=True)
class AnalyzeOptions:
    """Options of :func:`analyze_trial`.

    Attributes:
        kinematics: Gap filling and low-pass filtering.
        tracker: Marker detection and tracking options.
        labeled_video: Also write ``labeled.avi`` (the video with marker labels drawn on).
    """

    kinematics: KinematicsOptions = field(default_factory=KinematicsOptions)
    tracker: TrackerOptions = field(default_factory=TrackerOptions)
    labeled_video: bool = False

    def __post_init__(self) -> None:
        if not isinstance(self.kinematics, KinematicsOptions):
            raise HumanobsError(f"`kinematics` must be KinematicsOptions, got {self.kinematics!r}")
        if not isinstance(self.tracker, TrackerOptions):
            raise HumanobsError(f"`tracker` must be TrackerOptions, got {self.tracker!r}")
        if not isinstance(self.labeled_video, bool):
            raise HumanobsError(f"`labeled_video` must be a bool, got {self.labeled_video!r}")

    def analysis_dict(self) -> dict[str, Any]:
        """The options that change the analysis results, JSON-normalised (not ``labeled_video``)."""
        return _json_normal({
            "kinematics": dataclasses.asdict(self.kinematics),
            "tracker": dataclasses.asdict(self.tracker),
        })


def _json_normal(obj: Any) -> Any:
    """``obj`` as it reads back from JSON (tuples -> lists, paths -> str), for comparisons."""
    return json.loads(json.dumps(obj, default=str))


def sha256_file(path: Path, /) -> str:
    """Hex SHA-256 of a file's contents (read in 1 MiB chunks)."""
    h = hashlib.sha256()
    with path.open("rb") as fh:
        for chunk in iter(lambda: fh.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


def _row(values: dict[str, Any], **result: Any) -> dict[str, Any]:
    row: dict[str, Any] = dict.fromkeys(RESULT_COLUMNS, None)
    row["error"] = ""
    row["pattern"] = ""
    row.update(result)
    for k, v in values.items():
        if k != "trial_id":
            row[k] = v
    for k in MANIFEST_OUTPUT_COLUMNS:
        row.setdefault(k, "")
    return row


def error_row(err: TrialRowError, /) -> dict[str, Any]:
    """The ``trials.csv`` row of a manifest row that failed validation (raw values kept)."""
    return _row(dict(err.values), trial_id=err.trial_id, status="error", error=err.message)


def failed_row(spec: TrialSpec, message: str, /) -> dict[str, Any]:
    """The ``trials.csv`` row of a valid manifest row whose analysis failed with ``message``."""
    return _row(spec.manifest_values(), trial_id=spec.trial_id, status="error", error=message,
                d_h=spec.d_h)


def partial_row(spec: TrialSpec, message: str, result: dict[str, Any], /) -> dict[str, Any]:
    """The ``trials.csv`` row of a trial that failed after tracking (outputs kept): ``status``
    ``"partial"``, ``error`` = ``message`` (it names the stage), the tracking results of
    ``result`` (n_frames, fps, visible_fraction) and no pattern."""
    return _row(spec.manifest_values(), trial_id=spec.trial_id, status="partial", error=message,
                d_h=spec.d_h, **result)


class _StageFailed(Exception):
    """A stage after tracking failed: the outputs written so far are kept (``partial``).

    Attributes:
        stage: One of :data:`_STAGES`.
        cause: The user error that stopped it.
        result: ``n_frames``, ``fps`` and ``visible_fraction`` of the tracked markers.
    """

    def __init__(self, stage: str, cause: Exception, result: dict[str, Any]) -> None:
        super().__init__(f"{stage}: {cause}")
        self.stage = stage
        self.cause = cause
        self.result = result


def _tracked(*, n_frames: int, fps: float, visible: Any) -> dict[str, Any]:
    """The tracking columns of a ``trials.csv`` row."""
    return {
        "n_frames": int(n_frames),
        "fps": float(fps),
        "visible_fraction": float(visible.mean()) if visible.size else 0.0,
    }


def _after_tracking(trial_dir: Path, tracked: dict[str, Any], *, kinematics: Callable[[], Any],
                    labeled: Callable[[], Any] | None, events: Callable[[Any], Any],
                    where: str = "") -> tuple[Any, Any]:
    """Run the stages after tracking (markers.csv already written), writing each output as soon
    as it exists; a user error in a stage raises :class:`_StageFailed` (outputs kept).

    Args:
        trial_dir: The trial folder.
        tracked: :func:`_tracked` of the markers (for the partial row).
        kinematics: ``() -> DataFrame``.
        labeled: ``() -> None`` writing the labeled video, or None (not asked for).
        events: ``(kin) -> EventsResult``.
        where: Prefix of the stage's error message (e.g. the marker file).

    Returns:
        (kinematics table, events result).
    """
    stage = "kinematics"
    try:
        kin = kinematics()
        write_csv(trial_dir / "kinematics.csv", kin)
        if labeled is not None:
            stage = "labeled video"
            labeled()
        stage = "events"
        ev = events(kin)
    except HumanobsError as exc:
        cause = type(exc)(_prefix(Path(where), str(exc)) if where else str(exc))
        raise _StageFailed(stage, cause, tracked) from None
    return kin, ev


def _prefix(path: Path | None, message: str) -> str:
    """``message`` with ``path`` in front unless the message already names it."""
    if path is None or str(path) in message:
        return message
    return f"{path}: {message}"


def _maybe_sha(path: Path | None) -> str | None:
    return None if path is None else sha256_file(path)


def analysis_versions() -> dict[str, str | None]:
    """The :data:`ANALYSIS_VERSION_KEYS` entries of the installed versions."""
    installed = versions()
    return {k: installed.get(k) for k in ANALYSIS_VERSION_KEYS}


def _input_record(spec: TrialSpec, options: AnalyzeOptions) -> dict[str, Any]:
    """What determines the analysis results of ``spec`` (for ``--resume``).

    A ``markers`` row also records the marker file's hash, ``fps`` and ``individual`` (its
    ``video``, if any, is hashed too: it is drawn on by ``--labeled-video``)."""
    record: dict[str, Any] = {
        "pipeline_version": PIPELINE_VERSION,
        "versions": analysis_versions(),
        "video_sha256": _maybe_sha(spec.video),
        "markers_init_sha256": _maybe_sha(spec.markers_init),
        "marker_set_sha256": _maybe_sha(spec.marker_set),
        "values": {
            "mm_per_px": spec.mm_per_px,
            "object_shape": spec.object_shape,
            "object_circumference_mm": spec.object_circumference_mm,
        },
        "options": options.analysis_dict(),
    }
    if spec.markers is not None:
        record["markers_sha256"] = sha256_file(spec.markers)
        record["values"]["fps"] = spec.fps
        record["values"]["individual"] = spec.individual
    return _json_normal(record)


def _clear_outputs(trial_dir: Path) -> None:
    for name in (_INPUTS, *_OUTPUTS, _LABELED):  # inputs.json first: never a stale "done" mark
        (trial_dir / name).unlink(missing_ok=True)


def _frames_with_first(video: Path, info: Any) -> tuple[Iterator[Any], Any, Any]:
    """Frames of ``video`` as one decode pass (already probed: ``info``), plus frame 0.

    Fetching frame 0 starts the decode thread, which then decodes ahead while the caller reads the
    markers_init file and sets up the tracker. Returns (frames, frame 0, the closable stream).
    """
    from humanobs.video import iter_frames

    stream = iter_frames(video, info=info)
    try:
        first = next(stream)
    except StopIteration:
        stream.close()
        raise VideoError(f"{video}: the video has no frames") from None
    return itertools.chain([first], stream), first, stream


def _run(spec: TrialSpec, trial_dir: Path, options: AnalyzeOptions) -> dict[str, Any]:
    from humanobs.events import analyze_events
    from humanobs.video import probe_video

    marker_set: MarkerSet = (
        DEFAULT_MARKER_SET if spec.marker_set is None else load_marker_set(spec.marker_set)
    )
    if spec.markers is not None:
        return _run_imported(spec, trial_dir, options, marker_set)
    assert spec.video is not None and spec.mm_per_px is not None  # TrialSpec guarantees it
    if spec.markers_init is not None and not spec.markers_init.is_file():
        raise MarkerInitError(f"{spec.markers_init}: markers_init file does not exist")
    if not spec.video.is_file():
        raise VideoError(f"{spec.video}: video file does not exist")
    if spec.video.stat().st_size == 0:
        raise VideoError(f"{spec.video}: video file is empty (0 bytes)")
    try:
        info = probe_video(spec.video, verify_last=False)  # the stream checks the count
    except VideoError as exc:
        raise VideoError(_prefix(spec.video, str(exc))) from None
    try:
        frames, first, stream = _frames_with_first(spec.video, info)
    except VideoError as exc:
        raise VideoError(_prefix(spec.video, str(exc))) from None
    try:
        init = None
        if spec.markers_init is not None:
            try:
                init = read_markers_init(spec.markers_init, marker_set)
            except HumanobsError as exc:
                raise MarkerInitError(_prefix(spec.markers_init, str(exc))) from None
        if init is None and not marker_set.has_object:
            raise MarkerInitError(
                f"{spec.video}: frame 0: automatic identification needs the object markers and "
                f"the marker set {spec.marker_set} is hand-only (no [object] table); add a "
                "markers_init CSV (marker,x_px,y_px) to the manifest row"
            )
        if init is None:
            try:
                init = auto_init(first, marker_set)
            except HumanobsError as exc:
                why = str(exc)
                if "automatic" not in why:
                    why = f"no markers_init given and automatic identification failed: {why}"
                raise MarkerInitError(
                    f"{spec.video}: frame 0: {why}; add a markers_init CSV (marker,x_px,y_px) "
                    "to the manifest row"
                ) from None
        track = track_markers(frames, init, fps=info.fps, width_px=info.width_px,
                              height_px=info.height_px, options=options.tracker)
    except MarkerInitError as exc:
        if spec.markers_init is not None and str(spec.markers_init) in str(exc):
            raise
        raise type(exc)(_prefix(spec.video, str(exc))) from None
    except HumanobsError as exc:
        raise type(exc)(_prefix(spec.video, str(exc))) from None
    finally:
        stream.close()
    write_csv(trial_dir / "markers.csv", track.to_frame())
    labeled: Callable[[], Any] | None = None
    if options.labeled_video:
        from humanobs.overlay import write_labeled_video

        labeled = functools.partial(write_with, trial_dir / _LABELED,
                                    lambda tmp: write_labeled_video(spec.video, track, tmp))
    tracked = _tracked(n_frames=int(track.xy_px.shape[0]), fps=float(info.fps),
                       visible=track.visible)
    kin, events = _after_tracking(
        trial_dir, tracked,
        kinematics=lambda: compute_kinematics(track, marker_set, mm_per_px=spec.mm_per_px,
                                              options=options.kinematics),
        labeled=labeled,
        events=lambda k: analyze_events(k, object_shape=spec.object_shape,
                                        object_circumference_mm=spec.object_circumference_mm,
                                        marker_set=marker_set),
    )
    _write_events(trial_dir, events)
    return {**_result(events), **tracked}


def _write_events(trial_dir: Path, events: Any) -> None:
    """Write ``events.json``."""
    ev = events.to_json()
    if isinstance(ev, str):
        write_text(trial_dir / "events.json", ev if ev.endswith("\n") else ev + "\n")
    else:
        write_json(trial_dir / "events.json", ev)


def _result(events: Any) -> dict[str, Any]:
    """The event columns of a ``trials.csv`` row (pattern, T_a_s, initial_adjustment)."""
    t_a = events.T_a_s
    ia = events.initial_adjustment
    return {
        "pattern": "" if events.pattern is None else str(events.pattern),
        "T_a_s": None if t_a is None or not math.isfinite(float(t_a)) else float(t_a),
        "initial_adjustment": None if ia is None else bool(ia),
    }


def _run_imported(spec: TrialSpec, trial_dir: Path, options: AnalyzeOptions,
                  marker_set: MarkerSet) -> dict[str, Any]:
    """Analyse a ``markers`` row: read the file, then kinematics and events as for a video.

    2-D files (pixels) are scaled with ``mm_per_px``; image y is flipped about the video's
    bottom row when the row has a ``video``, else about row 0 (``y_mm = -y_px * mm_per_px``: only
    the origin differs, never an angle). 3-D files are already table-frame mm.
    """
    from humanobs.events import analyze_events
    from humanobs.formats import MarkerFileError, read_markers
    from humanobs.markers import MarkerTrack
    from humanobs.video import probe_video

    assert spec.markers is not None
    ext = spec.markers.suffix.lower()
    is_3d = ext in (".c3d", ".trc", ".tsv")
    try:
        imported = read_markers(
            spec.markers,
            individual=spec.individual or None,
            min_likelihood=marker_set.min_likelihood,
            aliases=marker_set.file_names,
            fps=None if is_3d else spec.fps,
            projection=marker_set.projection() if is_3d else None,
        )
    except MarkerFileError as exc:
        why = _prefix(spec.markers, str(exc))
        if "not in the file" in why:
            where = "built-in marker set" if spec.marker_set is None else str(spec.marker_set)
            why += f" (map the marker-set names to the file's names in [aliases] of the {where})"
        raise MarkerFileError(f"reading markers: {why}") from None
    if imported.xy.shape[0] == 0:
        raise MarkerFileError(f"{spec.markers}: the marker file has no samples")
    info = None
    if spec.video is not None:
        if not spec.video.is_file():
            raise VideoError(f"{spec.video}: video file does not exist")
        try:
            info = probe_video(spec.video, verify_last=False)
        except VideoError as exc:
            raise VideoError(_prefix(spec.video, str(exc))) from None
    track: Any
    if imported.units == "mm":
        track = TableTrack(names=imported.names, xy_mm=imported.xy, visible=imported.visible,
                           fps=imported.fps)
        scale = None
    else:
        track = MarkerTrack(
            names=imported.names, xy_px=imported.xy, visible=imported.visible,
            fps=imported.fps,
            width_px=1 if info is None else info.width_px,
            height_px=1 if info is None else info.height_px,
        )
        scale = spec.mm_per_px
    write_csv(trial_dir / "markers.csv", imported.to_frame())
    labeled: Callable[[], Any] | None = None
    if options.labeled_video:
        if info is None or imported.units == "mm":
            _log.warning("%s: no labeled video: it needs a 'video' and a 2-D (pixel) marker "
                         "file", spec.where)
        else:
            from humanobs.overlay import write_labeled_video

            labeled = functools.partial(write_with, trial_dir / _LABELED,
                                        lambda tmp: write_labeled_video(spec.video, track, tmp))
    tracked = _tracked(n_frames=imported.xy.shape[0], fps=imported.fps,
                       visible=imported.visible)
    kin, events = _after_tracking(
        trial_dir, tracked,
        kinematics=lambda: compute_kinematics(track, marker_set, mm_per_px=scale,
                                              options=options.kinematics),
        labeled=labeled,
        events=lambda k: analyze_events(k, object_shape=spec.object_shape,
                                        object_circumference_mm=spec.object_circumference_mm,
                                        marker_set=marker_set),
        where=str(spec.markers),
    )
    _write_events(trial_dir, events)
    return {**_result(events), **tracked}


def _labeled_possible(spec: TrialSpec) -> bool:
    """Whether ``--labeled-video`` can draw this trial (a video, and pixel markers)."""
    if spec.markers is None:
        return True
    return spec.video is not None and spec.markers.suffix.lower() not in (".c3d", ".trc", ".tsv")


def _output_hashes(trial_dir: Path, labeled: bool) -> dict[str, str]:
    names = (*_OUTPUTS, _LABELED) if labeled and (trial_dir / _LABELED).is_file() else _OUTPUTS
    return {n: sha256_file(trial_dir / n) for n in names}


def analyze_trial(
    spec: TrialSpec, out_dir: str | Path, options: AnalyzeOptions, /
) -> dict[str, Any]:
    """Analyse one trial and write its outputs under ``out_dir/<trial_id>/``.

    Args:
        spec: The validated manifest row.
        out_dir: The analysis output folder (``DIR``).
        options: Tracking, kinematics and output options.

    Returns:
        The ``trials.csv`` row: :data:`RESULT_COLUMNS` then every manifest column. On a user error
        before or during tracking ``status`` is ``"error"``, ``error`` says what is wrong and
        where, no outputs are left in the trial folder (stale outputs of an earlier run are
        removed first). On a user error in a later stage (kinematics, labeled video, events)
        ``status`` is ``"partial"``: the outputs written so far stay, ``error`` names the stage,
        and no ``inputs.json`` is written (the trial is not done for ``--resume``).
    """
    trial_dir = Path(out_dir) / spec.trial_id
    try:
        if trial_dir.exists():
            _clear_outputs(trial_dir)
        record = _input_record_safe(spec, options)
        result = _run(spec, trial_dir, options)
        write_json(trial_dir / _INPUTS, {
            "inputs": record,
            "manifest_row": spec.manifest_values(),
            "result": result,
            "outputs": _output_hashes(trial_dir, options.labeled_video),
        })
    except _StageFailed as exc:
        _log.warning("%s: %s failed; outputs so far kept in %s", spec.where, exc.stage, trial_dir)
        return partial_row(spec, f"{spec.where}: {exc.stage} failed: {exc.cause}", exc.result)
    except (HumanobsError, OSError) as exc:
        if trial_dir.is_dir():
            _clear_outputs(trial_dir)
            try:
                trial_dir.rmdir()  # only if empty
            except OSError:
                pass
        return failed_row(spec, f"{spec.where}: {exc}")
    return _row(spec.manifest_values(), trial_id=spec.trial_id, status="ok", d_h=spec.d_h,
                **result)


def _input_record_safe(spec: TrialSpec, options: AnalyzeOptions) -> dict[str, Any] | None:
    """:func:`_input_record`, or None when an input file is missing (the analysis then reports
    the missing file with a proper message)."""
    try:
        return _input_record(spec, options)
    except OSError:
        return None


def resume_row(spec: TrialSpec, out_dir: str | Path, options: AnalyzeOptions, /
               ) -> dict[str, Any] | None:
    """The stored ``trials.csv`` row of an earlier successful run, if it is still valid.

    Valid means: ``inputs.json`` exists and records the same input file contents (video,
    markers_init, marker_set), analysis-relevant manifest values (mm_per_px, object_shape,
    object_circumference_mm), analysis options, pipeline version and library versions
    (:data:`ANALYSIS_VERSION_KEYS`), and every output is present
    with the recorded hash (``labeled.avi`` too when ``options.labeled_video``). Manifest values
    that do not change the analysis (hand_span_mm, surface, subject, label, extra columns) are taken
    from ``spec``, so editing them needs no re-analysis.

    Args:
        spec: The manifest row.
        out_dir: The analysis output folder.
        options: The options of this run.

    Returns:
        The row (as :func:`analyze_trial` would return it), or None when the trial must be analysed.
    """
    trial_dir = Path(out_dir) / spec.trial_id
    try:
        stored = json.loads((trial_dir / _INPUTS).read_text(encoding="utf-8"))
        if stored["inputs"] != _input_record(spec, options):
            return None
        outputs = stored["outputs"]
        if options.labeled_video and _LABELED not in outputs and _labeled_possible(spec):
            return None
        if any(sha256_file(trial_dir / n) != h for n, h in outputs.items()):
            return None
        result = stored["result"]
        fields = ("pattern", "T_a_s", "initial_adjustment", "n_frames", "fps", "visible_fraction")
        result = {k: result[k] for k in fields}
    except (OSError, ValueError, KeyError, TypeError, AttributeError):
        return None
    return _row(spec.manifest_values(), trial_id=spec.trial_id, status="ok", d_h=spec.d_h,
                **result)
