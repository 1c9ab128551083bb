"""One video in, its analysis out: the package-level entry point :func:`analyze_video`.

A thin layer over :func:`humanobs.pipeline.analyze_trial` (the unit of work of
``scalegrasp analyze``): the keyword arguments are the manifest columns of one row, the work and
the output files are exactly those of one ``analyze`` trial, and the result is returned in memory
as a :class:`TrialResult`. For a whole manifest use :func:`scalegrasp.analyze_manifest`.
"""

from __future__ import annotations

import json
import re
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pandas as pd

from humanobs.exceptions import HumanobsError, TrialSpecError
from humanobs.manifest import TrialSpec
from humanobs.pipeline import AnalyzeOptions, analyze_trial

_UNSAFE_ID_CHARS = re.compile(r"[^A-Za-z0-9._-]+")


@dataclass(frozen=True, eq=False)
class TrialResult:
    """The analysis of one video (what ``scalegrasp analyze`` writes for one trial).

    Attributes:
        trial_id: The trial's name (the output folder's name).
        pattern: Grasp pattern, one of :data:`humanobs.patterns.PATTERNS`.
        T_a_s: DAM onset T_a [s] for ``dam`` trials, else None.
        initial_adjustment: The object was rotated about a bottom edge before lift-off.
        d_h: Normalised object size d_h = L_o / L_h (dimensionless).
        markers: ``markers.csv``: one row per (frame, marker), columns ``frame, time_s, marker,
            x_px, y_px, visible`` (image pixels, x right, y down; NaN where not visible).
        kinematics: ``kinematics.csv``: one row per frame (axis 0 is time), joint angles [deg],
            object pose ``pB_x_mm, pB_y_mm, theta_B_deg`` and marker positions [mm].
        events: ``events.json``: ``pattern``, ``T_a_s``, ``initial_adjustment`` and the
            ``features`` behind them (units in the names).
        row: The trial's ``trials.csv`` row (result columns, then the manifest columns).
        trial_dir: The folder the files were written to, or None when ``out`` was not given.
    """

    trial_id: str
    pattern: str
    T_a_s: float | None
    initial_adjustment: bool
    d_h: float
    markers: pd.DataFrame
    kinematics: pd.DataFrame
    events: dict[str, Any]
    row: dict[str, Any]
    trial_dir: Path | None = None

    def __post_init__(self) -> None:
        for name in ("markers", "kinematics"):
            if not isinstance(getattr(self, name), pd.DataFrame):
                raise HumanobsError(f"TrialResult: `{name}` must be a DataFrame, got "
                                    f"{type(getattr(self, name)).__name__}")


def _path(value: str | Path | None) -> Path | None:
    return None if value is None else Path(value).expanduser().absolute()


def _default_trial_id(video: Path) -> str:
    """The video's stem, made safe as a folder name (``"trial"`` if nothing is left)."""
    stem = _UNSAFE_ID_CHARS.sub("_", video.stem).lstrip("._-")
    return stem[:128] or "trial"


def _spec(who: str, trial_id: str, **values: Any) -> TrialSpec:
    try:
        return TrialSpec(trial_id=trial_id, **values)
    except TrialSpecError as exc:
        # TrialSpec speaks of manifest columns; here they are the keyword arguments
        why = str(exc).replace("column ", "argument ", 1)
        raise TrialSpecError(f"{who}: {why}") from None


def _read_outputs(trial_dir: Path) -> tuple[pd.DataFrame, pd.DataFrame, dict[str, Any]]:
    markers = pd.read_csv(trial_dir / "markers.csv")
    kinematics = pd.read_csv(trial_dir / "kinematics.csv")
    events = json.loads((trial_dir / "events.json").read_text(encoding="utf-8"))
    return markers, kinematics, events


def analyze_video(
    video: str | Path,
    /,
    *,
    mm_per_px: float,
    hand_span_mm: float,
    object_shape: str,
    object_circumference_mm: float,
    surface: str,
    markers_init: str | Path | None = None,
    marker_set: str | Path | None = None,
    out: str | Path | None = None,
    trial_id: str | None = None,
    options: AnalyzeOptions | None = None,
) -> TrialResult:
    """Track the markers of one side-view video and find its events and grasp pattern.

    The keyword arguments are the columns of one manifest row (README, "Record and describe").

    Args:
        video: The video file (side view along the object's axis, table at the bottom).
        mm_per_px: Image scale [mm/px], > 0.
        hand_span_mm: Hand span L_h of the subject, thumb tip to index tip [mm], > 0.
        object_shape: ``circle``, ``hexagon``, ``rectangle`` (``square``) or ``triangle``.
        object_circumference_mm: Circumference L_o of the object's cross-section [mm], > 0.
        surface: ``paper`` or ``rubber``.
        markers_init: CSV ``marker,x_px,y_px`` with the markers' positions in frame 0; None:
            identify them from the chain layout (fails when that is ambiguous).
        marker_set: A marker-set TOML file; None: the built-in set
            (:data:`humanobs.DEFAULT_MARKER_SET`).
        out: Write ``out/<trial_id>/markers.csv``, ``kinematics.csv``, ``events.json`` and
            ``inputs.json`` there, as ``scalegrasp analyze --out out`` does (no ``trials.csv``);
            None: keep nothing on disk.
        trial_id: Name of the trial and of its output folder; default: the video's file stem
            (characters other than letters, digits, ``.``, ``_``, ``-`` replaced by ``_``).
        options: Tracking and kinematics options (default :class:`AnalyzeOptions`).

    Returns:
        The trial's pattern, T_a, initial adjustment, marker and kinematics tables and events.

    Raises:
        TrialSpecError: A bad argument (the message names it, the value and what is valid).
        HumanobsError: The analysis failed: video missing or unreadable, markers not identified,
            tracking lost (the message names the file and the problem).

    Examples:
        >>> import tempfile
        >>> from pathlib import Path
        >>> from humanobs import analyze_video
        >>> from humanobs.synth import TrialParams, write_trial
        >>> with tempfile.TemporaryDirectory() as tmp:
        ...     row = write_trial(TrialParams(pattern="direct", shape="circle", surface="paper",
        ...                                   circumference_mm=200.0, hand_span_mm=180.0,
        ...                                   duration_s=3.0, width_px=320, height_px=240),
        ...                       tmp, "big_cylinder")
        ...     trial = analyze_video(Path(tmp) / row["video"], mm_per_px=row["mm_per_px"],
        ...                           hand_span_mm=180.0, object_shape="circle",
        ...                           object_circumference_mm=200.0, surface="paper",
        ...                           markers_init=Path(tmp) / row["markers_init"])
        >>> trial.trial_id, trial.pattern, round(trial.d_h, 2)
        ('big_cylinder', 'direct', 1.11)
        >>> len(trial.kinematics) == trial.row["n_frames"] == 90
        True
    """
    video_path = _path(video)
    assert video_path is not None
    spec = _spec(
        f"analyze_video({str(video_path)!r})",
        _default_trial_id(video_path) if trial_id is None else trial_id,
        video=video_path,
        mm_per_px=mm_per_px,
        hand_span_mm=hand_span_mm,
        object_shape=object_shape,
        object_circumference_mm=object_circumference_mm,
        surface=surface,
        markers_init=_path(markers_init),
        marker_set=_path(marker_set),
    )
    return _analyze(spec, out, options, "analyze_video")


def analyze_markers(
    markers: str | Path,
    /,
    *,
    hand_span_mm: float,
    object_shape: str,
    object_circumference_mm: float,
    surface: str,
    mm_per_px: float | None = None,
    fps: float | None = None,
    individual: str = "",
    marker_set: str | Path | None = None,
    out: str | Path | None = None,
    trial_id: str | None = None,
    options: AnalyzeOptions | None = None,
) -> TrialResult:
    """Analyse the marker file of another tool (a manifest row with ``markers``) like a video.

    The format follows the extension (:func:`humanobs.formats.read_markers`): DeepLabCut
    ``.csv``/``.h5``, SLEAP ``.slp``, ``.c3d``, ``.trc``, Qualisys ``.tsv``. The marker set's
    ``[aliases]`` map its names to the file's, ``[projection]`` sets the grasp plane of 3-D files
    and ``[import] min_likelihood`` the confidence below which a sample is not visible.

    Args:
        markers: The marker file.
        hand_span_mm, object_shape, object_circumference_mm, surface: As for
            :func:`analyze_video`.
        mm_per_px: Scale of a 2-D (pixel) file [mm/px]; None for 3-D files, already in mm.
        fps: Frame rate [Hz] of files that store none (DeepLabCut); None: from the file.
        individual: Multi-animal DeepLabCut individual or SLEAP track ("" = the first).
        marker_set, out, trial_id, options: As for :func:`analyze_video` (the default trial id
            is the marker file's stem).

    Returns:
        As :func:`analyze_video`; ``markers`` has a ``likelihood`` column, and for 3-D files
        ``x_mm``/``y_mm`` in the table frame instead of pixels.

    Raises:
        TrialSpecError: A bad argument (e.g. a DeepLabCut file without ``fps``, a 2-D file
            without ``mm_per_px``).
        HumanobsError: The file cannot be read, a marker is not in it, or the analysis failed.
    """
    path = _path(markers)
    assert path is not None
    spec = _spec(
        f"analyze_markers({str(path)!r})",
        _default_trial_id(path) if trial_id is None else trial_id,
        video=None,
        markers=path,
        fps=fps,
        individual=individual,
        mm_per_px=mm_per_px,
        hand_span_mm=hand_span_mm,
        object_shape=object_shape,
        object_circumference_mm=object_circumference_mm,
        surface=surface,
        marker_set=_path(marker_set),
    )
    return _analyze(spec, out, options, "analyze_markers")


def _analyze(spec: TrialSpec, out: str | Path | None, options: AnalyzeOptions | None,
             who: str) -> TrialResult:
    """Run one trial through :func:`analyze_trial` and read its outputs back."""
    if options is None:
        options = AnalyzeOptions()
    elif not isinstance(options, AnalyzeOptions):
        raise HumanobsError(f"{who}: `options` must be AnalyzeOptions, got {options!r}")
    if out is None:
        with tempfile.TemporaryDirectory(prefix="humanobs-") as tmp:
            row = analyze_trial(spec, tmp, options)
            tables = _read_outputs(Path(tmp) / spec.trial_id) if row["status"] == "ok" else None
        trial_dir = None
    else:
        out_dir = Path(out).expanduser()
        if out_dir.exists() and not out_dir.is_dir():
            raise HumanobsError(f"{who}: out {str(out_dir)!r} exists and is not a folder")
        row = analyze_trial(spec, out_dir, options)
        trial_dir = out_dir / spec.trial_id
        tables = _read_outputs(trial_dir) if row["status"] == "ok" else None
    if tables is None:
        raise HumanobsError(row["error"])
    markers, kinematics, events = tables
    return TrialResult(
        trial_id=spec.trial_id,
        pattern=str(row["pattern"]),
        T_a_s=row["T_a_s"],
        initial_adjustment=bool(row["initial_adjustment"]),
        d_h=float(spec.d_h),
        markers=markers,
        kinematics=kinematics,
        events=events,
        row=row,
        trial_dir=trial_dir,
    )
