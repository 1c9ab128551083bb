"""Parameters of one synthetic trial (:class:`TrialParams`) and the vocabulary they use."""

from __future__ import annotations

import math
from dataclasses import dataclass

from humanobs.exceptions import HumanobsError

PATTERNS: tuple[str, ...] = ("direct", "sliding", "rolling", "regrasping", "dam")
SHAPES: tuple[str, ...] = ("circle", "hexagon", "rectangle", "triangle")
SURFACES: tuple[str, ...] = ("paper", "rubber")
CODECS: dict[str, str] = {"MJPG": ".avi", "mp4v": ".mp4"}
"""Supported FourCC codes and the container suffix each is written to."""


def _check_choice(name: str, value: object, valid: tuple[str, ...]) -> None:
    if value not in valid:
        raise HumanobsError(f"TrialParams: `{name}` must be one of {list(valid)}, got {value!r}")


def _check_range(name: str, value: float, lo: float, hi: float) -> None:
    if not isinstance(value, (int, float)) or not math.isfinite(value) or not lo <= value <= hi:
        raise HumanobsError(f"TrialParams: `{name}` must be in [{lo}, {hi}], got {value!r}")


@dataclass(frozen=True)
class TrialParams:
    """Everything that determines one synthetic recording (together with the trial id nothing else).

    Appearance details that are not listed (background texture, colours, blur, flicker, the exact
    motion timing and amplitudes within each pattern's ranges) are drawn from ``seed``.

    Attributes:
        pattern: Grasp pattern to perform, one of :data:`PATTERNS`.
        shape: Cross-section of the column, one of :data:`SHAPES` (``rectangle`` is a square).
        surface: ``paper`` (light, low friction) or ``rubber`` (dark, high friction).
        circumference_mm: Circumference of the cross-section L_o [mm].
        hand_span_mm: Hand span L_h of the subject, thumb tip to index tip when spread [mm].
        subject: Subject label written to the manifest.
        noise_sigma: Standard deviation of the additive Gaussian pixel noise [grey levels].
        codec: FourCC of the video, a key of :data:`CODECS`.
        duration_s: Length of the grasp motion (before ``time_scale``) [s].
        seed: Seed for every random choice of this trial.
        initial_adjustment: Rotate the object about a bottom edge before the main pattern
            (dissertation Sec. 2.2.3; meant for triangles, allowed for every polygon).
        occlusion: Hide one marker behind a skin-coloured blob for 3-8 frames.
        width_px: Frame width [px].
        height_px: Frame height [px].
        fps: Frame rate [1/s].
        time_scale: Every phase of the motion lasts ``time_scale`` times longer (same content,
            slower; the benchmark's long videos).
        hold_s: Extra still time appended after the motion (the first frames are unchanged) [s].
        mm_per_px: Image scale [mm/px]; ``None`` chooses it so that hand and object fit the frame.
        marker_radius_px: Marker radius [px]; ``None`` draws it in [3, 7] (reduced when markers
            would come too close).
        blur_sigma_px: Gaussian blur of the optics [px]; ``None`` draws it in [0, 1].
        flicker: Relative standard deviation of the per-frame brightness; ``None`` draws it.
    """

    pattern: str
    shape: str
    surface: str
    circumference_mm: float
    hand_span_mm: float
    subject: str = "S1"
    noise_sigma: float = 0.0
    codec: str = "MJPG"
    duration_s: float = 4.0
    seed: int = 0
    initial_adjustment: bool = False
    occlusion: bool = False
    width_px: int = 640
    height_px: int = 480
    fps: float = 30.0
    time_scale: float = 1.0
    hold_s: float = 0.0
    mm_per_px: float | None = None
    marker_radius_px: float | None = None
    blur_sigma_px: float | None = None
    flicker: float | None = None

    def __post_init__(self) -> None:
        _check_choice("pattern", self.pattern, PATTERNS)
        _check_choice("shape", self.shape, SHAPES)
        _check_choice("surface", self.surface, SURFACES)
        _check_choice("codec", self.codec, tuple(CODECS))
        _check_range("circumference_mm", self.circumference_mm, 20.0, 600.0)
        _check_range("hand_span_mm", self.hand_span_mm, 120.0, 240.0)
        _check_range("noise_sigma", self.noise_sigma, 0.0, 50.0)
        _check_range("duration_s", self.duration_s, 1.5, 60.0)
        _check_range("fps", self.fps, 5.0, 240.0)
        _check_range("time_scale", self.time_scale, 0.25, 100.0)
        _check_range("hold_s", self.hold_s, 0.0, 3600.0)
        if not isinstance(self.width_px, int) or not 160 <= self.width_px <= 4096:
            raise HumanobsError(f"TrialParams: `width_px` must be an int in [160, 4096], "
                                f"got {self.width_px!r}")
        if not isinstance(self.height_px, int) or not 120 <= self.height_px <= 4096:
            raise HumanobsError(f"TrialParams: `height_px` must be an int in [120, 4096], "
                                f"got {self.height_px!r}")
        if not isinstance(self.seed, int) or self.seed < 0:
            raise HumanobsError(f"TrialParams: `seed` must be an int >= 0, got {self.seed!r}")
        if self.pattern == "dam" and self.shape != "circle":
            raise HumanobsError(
                f"TrialParams: pattern 'dam' needs shape 'circle' (a cylinder), got {self.shape!r}"
            )
        if self.initial_adjustment and self.shape == "circle":
            raise HumanobsError(
                "TrialParams: `initial_adjustment` needs a polygon with a bottom edge, got 'circle'"
            )
        if self.mm_per_px is not None:
            _check_range("mm_per_px", self.mm_per_px, 0.05, 5.0)
        if self.marker_radius_px is not None:
            _check_range("marker_radius_px", self.marker_radius_px, 1.5, 15.0)
        if self.blur_sigma_px is not None:
            _check_range("blur_sigma_px", self.blur_sigma_px, 0.0, 5.0)
        if self.flicker is not None:
            _check_range("flicker", self.flicker, 0.0, 0.2)

    @property
    def d_h(self) -> float:
        """Normalised object size d_h = L_o / L_h (dissertation Sec. 2.2.1)."""
        return self.circumference_mm / self.hand_span_mm

    @property
    def n_frames(self) -> int:
        """Number of frames of the video."""
        return max(2, round((self.duration_s * self.time_scale + self.hold_s) * self.fps))

    @property
    def video_suffix(self) -> str:
        """File suffix of the video container for :attr:`codec`."""
        return CODECS[self.codec]
