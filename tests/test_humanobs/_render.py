"""A tiny test renderer: anti-aliased dots with known sub-pixel centres on textured backgrounds.

Independent of :mod:`humanobs.synth` on purpose: the tracker's tests must not depend on the code
that produces the demo data. Dots are drawn with exact-ish area coverage (8x8 supersampling), so
the true centroid of each dot is its given centre.
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import cv2
import numpy as np

SKIN = (140.0, 165.0, 205.0)
RUBBER = (45.0, 40.0, 38.0)
PAPER = (205.0, 212.0, 218.0)
BACKDROP = (95.0, 120.0, 90.0)
WHITE = (245.0, 245.0, 245.0)
GREEN = (60.0, 200.0, 70.0)
MAGENTA = (200.0, 40.0, 210.0)


@dataclass
class Scene:
    """A video scene.

    Attributes:
        background: ``(H, W, 3)`` float32 static background (BGR, 0-255).
        centres: ``(T, M, 2)`` true dot centres [px].
        radii: ``(M,)`` dot radii [px].
        colours: ``(M, 3)`` dot colours (BGR).
        hidden: ``(T, M)`` bool, True where an occluder covers the dot.
        occluder_colour: Colour of the occluding patch drawn over hidden dots.
    """

    background: np.ndarray
    centres: np.ndarray
    radii: np.ndarray
    colours: np.ndarray
    hidden: np.ndarray = field(default=None)  # type: ignore[assignment]
    occluder_colour: tuple[float, float, float] = SKIN

    def __post_init__(self) -> None:
        if self.hidden is None:
            self.hidden = np.zeros(self.centres.shape[:2], bool)

    @property
    def size(self) -> tuple[int, int]:
        """(width, height) [px]."""
        return self.background.shape[1], self.background.shape[0]


def textured_background(width: int, height: int, *, seed: int) -> np.ndarray:
    """Backdrop with low-frequency texture, a skin region, a dark rubber disk, a light paper block.

    Layout (fractions of the size): skin ellipse on the upper left, rubber disk lower middle,
    paper rectangle on the right, a table band at the bottom.
    """
    rng = np.random.default_rng(seed)
    img = np.empty((height, width, 3), np.float32)
    img[:] = BACKDROP
    cv2.ellipse(img, (int(0.32 * width), int(0.35 * height)),
                (int(0.28 * width), int(0.22 * height)), 15, 0, 360, SKIN, -1, cv2.LINE_AA)
    cv2.circle(img, (int(0.5 * width), int(0.72 * height)), int(0.17 * height), RUBBER, -1,
               cv2.LINE_AA)
    cv2.rectangle(img, (int(0.72 * width), int(0.2 * height)), (int(0.95 * width),
                  int(0.6 * height)), PAPER, -1, cv2.LINE_AA)
    cv2.rectangle(img, (0, int(0.9 * height)), (width, height), (150, 150, 150), -1)
    small = rng.normal(0.0, 1.0, (height // 8 + 2, width // 8 + 2, 3)).astype(np.float32)
    texture = cv2.resize(small, (width, height), interpolation=cv2.INTER_CUBIC)
    img += 8.0 * texture
    return img


def _draw_dot(img: np.ndarray, cx: float, cy: float, r: float, colour: np.ndarray) -> None:
    ss = 8
    x0, x1 = int(np.floor(cx - r - 1)), int(np.ceil(cx + r + 1)) + 1
    y0, y1 = int(np.floor(cy - r - 1)), int(np.ceil(cy + r + 1)) + 1
    h, w = img.shape[:2]
    x0c, x1c, y0c, y1c = max(0, x0), min(w, x1), max(0, y0), min(h, y1)
    if x0c >= x1c or y0c >= y1c:
        return
    offs = (np.arange(ss) + 0.5) / ss - 0.5
    xs = (np.arange(x0c, x1c)[:, None] + offs[None, :]).ravel()
    ys = (np.arange(y0c, y1c)[:, None] + offs[None, :]).ravel()
    inside = ((xs[None, :] - cx) ** 2 + (ys[:, None] - cy) ** 2) <= r * r
    cov = inside.reshape(y1c - y0c, ss, x1c - x0c, ss).mean(axis=(1, 3)).astype(np.float32)
    patch = img[y0c:y1c, x0c:x1c]
    patch += cov[:, :, None] * (colour.astype(np.float32) - patch)


def render(
    scene: Scene,
    *,
    noise_sigma: float = 0.0,
    blur_sigma: float = 0.0,
    flicker: float = 0.0,
    seed: int = 0,
) -> Iterator[np.ndarray]:
    """Yield the scene's frames as uint8 BGR: dots, occluders, blur, flicker, Gaussian noise."""
    rng = np.random.default_rng(seed)
    t_total = scene.centres.shape[0]
    for t in range(t_total):
        img = scene.background.copy()
        for m in range(scene.centres.shape[1]):
            cx, cy = scene.centres[t, m]
            _draw_dot(img, float(cx), float(cy), float(scene.radii[m]), scene.colours[m])
            if scene.hidden[t, m]:
                r = int(np.ceil(scene.radii[m])) + 5
                cv2.ellipse(img, (int(round(cx)), int(round(cy))), (r + 3, r), 30, 0, 360,
                            scene.occluder_colour, -1, cv2.LINE_AA)
        if blur_sigma > 0:
            img = cv2.GaussianBlur(img, (0, 0), blur_sigma)
        if flicker > 0:
            img *= 1.0 + flicker * np.sin(2.3 * t)
        if noise_sigma > 0:
            img += rng.normal(0.0, noise_sigma, img.shape).astype(np.float32)
        yield np.clip(np.rint(img), 0, 255).astype(np.uint8)


def write_video(path: Path, frames: Iterator[np.ndarray], size: tuple[int, int], *,
                fps: float = 30.0) -> Path:
    """Encode frames: ``.avi`` -> MJPG, ``.mp4`` -> mp4v."""
    fourcc = {".avi": "MJPG", ".mp4": "mp4v"}[path.suffix]
    writer = cv2.VideoWriter(str(path), cv2.VideoWriter_fourcc(*fourcc), fps, size)
    assert writer.isOpened()
    for f in frames:
        writer.write(f)
    writer.release()
    return path


def smooth_paths(
    n_frames: int, starts: Sequence[tuple[float, float]], *, seed: int, amplitude_px: float = 25.0
) -> np.ndarray:
    """Smooth sub-pixel paths ``(T, M, 2)``: sums of slow sinusoids around each start."""
    rng = np.random.default_rng(seed)
    t = np.arange(n_frames)[:, None]
    out = np.empty((n_frames, len(starts), 2))
    for m, (x, y) in enumerate(starts):
        for d, c in enumerate((x, y)):
            f1, f2 = rng.uniform(0.01, 0.04, 2)
            p1, p2 = rng.uniform(0, 2 * np.pi, 2)
            a1, a2 = rng.uniform(0.3, 1.0, 2) * amplitude_px / 2
            out[:, m, d] = (c + a1 * (np.sin(2 * np.pi * f1 * t + p1) - np.sin(p1))
                            + a2 * (np.sin(2 * np.pi * f2 * t + p2) - np.sin(p2)))[:, 0]
    return out
