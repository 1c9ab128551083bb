"""The synthetic human study (dissertation Sec. 2.2, Fig. 2.3) and :func:`synthesize`.

Six object sizes with nominal d_h = 0.3, 0.4, 0.6, 0.8, 1.3, 2.2 relative to a 175 mm reference
hand (circumference = d_h x 175 mm), four cross-sections, two surfaces, five subjects with hand
spans 150-199 mm (so each subject's d_h differs slightly from the nominal one). Pattern choice
follows the dissertation:

* d_h >= 1.0: direct;
* 0.5 <= d_h < 1.0: paper mostly sliding (some rolling / regrasping); rubber rolling or regrasping,
  never sliding; rolling only for round sections (circles, hexagons);
* d_h < 0.5: regrasping dominant; DAM on small cylinders (circles);
* the initial adjustment motion on ~70 % of triangle trials, never on other shapes (Sec. 2.2.3).

The first ten trials are a fixed allocation covering every pattern, shape and surface (so any set
of >= 10 trials has every pattern; 5 trials have one of each); later trials are drawn from the
seed. Noise levels cycle over trials so that every level appears with every codec.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from pathlib import Path

import numpy as np
import pandas as pd

from humanobs.exceptions import HumanobsError
from scalegrasp_common.io import write_csv
from humanobs.synth.params import CODECS, SHAPES, SURFACES, TrialParams
from humanobs.synth.writer import MANIFEST_COLUMNS, write_trial

NOMINAL_DH: tuple[float, ...] = (0.3, 0.4, 0.6, 0.8, 1.3, 2.2)
REFERENCE_SPAN_MM = 175.0
_SUBJECT_SPANS_MM = (154.0, 164.0, 175.0, 185.0, 195.0)
_CORE: tuple[tuple[str, float, str, str, bool], ...] = (
    ("direct", 1.3, "circle", "paper", False),
    ("sliding", 0.6, "hexagon", "paper", False),
    ("rolling", 0.8, "circle", "rubber", False),
    ("regrasping", 0.4, "rectangle", "rubber", False),
    ("dam", 0.3, "circle", "paper", False),
    ("direct", 2.2, "triangle", "rubber", True),
    ("regrasping", 0.6, "triangle", "paper", True),
    ("sliding", 0.8, "rectangle", "paper", False),
    ("dam", 0.4, "circle", "rubber", False),
    ("rolling", 0.6, "hexagon", "rubber", False),
)


def choose_pattern(d_h: float, shape: str, surface: str, rng: np.random.Generator) -> str:
    """A grasp pattern for an object of normalised size ``d_h`` following Fig. 2.3 / Ch. 3."""
    if d_h >= 1.0:
        return "direct"
    u = float(rng.uniform())
    rolls = shape in ("circle", "hexagon")  # squares and triangles do not roll
    if d_h >= 0.5:
        if surface == "paper":
            if u < 0.6:
                return "sliding"
            return "rolling" if rolls and u < 0.8 else "regrasping"
        return "rolling" if rolls and u < 0.5 else "regrasping"
    if shape == "circle":
        return "dam" if u < 0.4 else "regrasping"
    return "rolling" if rolls and u < 0.15 else "regrasping"


def plan_study(n_trials: int = 40, *, seed: int = 0,
               noise_levels: Sequence[float] = (0.0, 2.0, 4.0, 6.0),
               codecs: Sequence[str] = ("MJPG", "mp4v"), width_px: int = 640,
               height_px: int = 480, fps: float = 30.0) -> list[tuple[str, TrialParams]]:
    """The trials of a synthetic study, deterministic for ``seed``.

    Args:
        n_trials: Number of trials (>= 1).
        seed: Seed of the study.
        noise_levels: Noise sigmas to cycle through [grey levels].
        codecs: FourCCs to alternate (keys of :data:`~humanobs.synth.params.CODECS`).
        width_px: Frame width [px].
        height_px: Frame height [px].
        fps: Frame rate [1/s].

    Returns:
        (trial_id, params) pairs in trial order.

    Raises:
        HumanobsError: An argument is out of range.
    """
    if not isinstance(n_trials, int) or n_trials < 1:
        raise HumanobsError(f"synthesize: `n_trials` must be an int >= 1, got {n_trials!r}")
    if not isinstance(seed, int) or seed < 0:
        raise HumanobsError(f"synthesize: `seed` must be a non-negative int, got {seed!r}")
    levels = [float(v) for v in noise_levels]
    if not levels or any(not 0.0 <= v <= 50.0 for v in levels):
        raise HumanobsError(f"synthesize: `noise_levels` must be 1+ values in [0, 50], "
                            f"got {list(noise_levels)}")
    codecs = list(codecs)
    if not codecs or any(c not in CODECS for c in codecs):
        raise HumanobsError(f"synthesize: `codecs` must be 1+ of {list(CODECS)}, got {codecs}")
    rng = np.random.default_rng([seed, 1000])
    spans = np.clip(np.round(np.array(_SUBJECT_SPANS_MM) + rng.uniform(-3, 3, 5), 1), 150, 199)
    out = []
    for k in range(n_trials):
        if k < len(_CORE):
            pattern, dh, shape, surface, ia = _CORE[k]
            subj = k % len(spans)
        else:
            dh = float(rng.choice(NOMINAL_DH))
            shape = str(rng.choice(SHAPES))
            surface = str(rng.choice(SURFACES))
            subj = int(rng.integers(len(spans)))
            pattern = choose_pattern(dh * REFERENCE_SPAN_MM / spans[subj], shape, surface, rng)
            ia = shape == "triangle" and bool(rng.uniform() < 0.7)
        trial_seed = int(np.random.SeedSequence([seed, k]).generate_state(1)[0])
        params = TrialParams(
            pattern=pattern, shape=shape, surface=surface,
            circumference_mm=round(dh * REFERENCE_SPAN_MM, 1), hand_span_mm=float(spans[subj]),
            subject=f"S{subj + 1}", noise_sigma=levels[k % len(levels)],
            codec=codecs[(k + k // len(levels)) % len(codecs)],
            duration_s=round(float(rng.uniform(3.2, 4.8)), 2), seed=trial_seed,
            initial_adjustment=ia, occlusion=k % 3 == 1, width_px=width_px,
            height_px=height_px, fps=fps)
        out.append((f"trial_{k:03d}", params))
    return out


def synthesize(out_dir: str | Path, *, n_trials: int = 40, seed: int = 0,
               noise_levels: Sequence[float] = (0.0, 2.0, 4.0, 6.0), width_px: int = 640,
               height_px: int = 480, fps: float = 30.0,
               codecs: Sequence[str] = ("MJPG", "mp4v"),
               progress: Callable[[int, int], None] | None = None) -> Path:
    """Render a synthetic study with ground truth into ``out_dir``.

    Layout: ``manifest.csv`` (:data:`~humanobs.synth.writer.MANIFEST_COLUMNS`, paths relative to
    ``out_dir``), ``videos/``, ``init/``, ``truth/<trial_id>/`` (see :func:`write_trial`).

    Args:
        out_dir: Output folder (created).
        n_trials: Number of trials.
        seed: Seed; the same seed gives identical files.
        noise_levels: Noise sigmas cycled over trials [grey levels].
        width_px: Frame width [px].
        height_px: Frame height [px].
        fps: Frame rate [1/s].
        codecs: FourCCs alternated over trials.
        progress: Called as ``progress(done, total)`` after each trial.

    Returns:
        Path of the manifest.
    """
    trials = plan_study(n_trials, seed=seed, noise_levels=noise_levels, codecs=codecs,
                        width_px=width_px, height_px=height_px, fps=fps)
    out = Path(out_dir)
    rows = []
    for k, (trial_id, params) in enumerate(trials):
        rows.append(write_trial(params, out, trial_id))
        if progress is not None:
            progress(k + 1, len(trials))
    manifest = out / "manifest.csv"
    write_csv(manifest, pd.DataFrame(rows, columns=list(MANIFEST_COLUMNS)))
    return manifest
