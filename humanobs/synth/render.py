"""Drawing one frame of a synthetic recording (BGR uint8, OpenCV conventions).

Draw order: textured background and table (pre-rendered once per trial), the object's end face,
the hand (forearm, palm, thumb, index; skin with a darker outline), the markers, an occluder, then
the camera: blur, brightness flicker, Gaussian noise.

Markers are discs with an erf edge profile (sigma 0.5 px) evaluated analytically at pixel centres,
so an isolated marker's intensity centroid is within a few thousandths of a pixel of its centre.
Everything else uses OpenCV anti-aliased drawing with 4 fractional bits.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np
from scipy.special import erfc

SHIFT = 4
_ONE = 1 << SHIFT


def luminance(bgr: np.ndarray | tuple[float, float, float]) -> float:
    """Luma (BT.601) of a BGR colour [grey levels]."""
    b, g, r = (float(v) for v in bgr)
    return 0.114 * b + 0.587 * g + 0.299 * r


@dataclass(frozen=True)
class Appearance:
    """Colours and camera properties of one trial.

    Attributes:
        background: Pre-rendered background with the table (H, W, 3) uint8.
        skin: Skin colour (BGR).
        skin_edge: Outline colour of the hand (BGR).
        face: Colour of the object's end face (BGR).
        face_edge: Colour of the face's rim line (BGR).
        marker_colors: Colour of each marker (M, 3) (BGR).
        marker_radius_px: Marker radius [px].
        blur_sigma_px: Optical blur [px] (0 = none).
        flicker: Relative standard deviation of the per-frame gain [-].
        noise_sigma: Additive Gaussian noise [grey levels].
    """

    background: np.ndarray
    skin: tuple[int, int, int]
    skin_edge: tuple[int, int, int]
    face: tuple[int, int, int]
    face_edge: tuple[int, int, int]
    marker_colors: np.ndarray
    marker_radius_px: float
    blur_sigma_px: float
    flicker: float
    noise_sigma: float


@dataclass(frozen=True)
class HandPx:
    """Radii of the drawn hand parts [px] (index links, thumb links, palm, forearm)."""

    index: tuple[float, float, float]
    thumb: tuple[float, float]
    palm: float
    forearm: float
    forearm_length: float


def _pt(xy: np.ndarray) -> tuple[int, int]:
    return int(round(float(xy[0]) * _ONE)), int(round(float(xy[1]) * _ONE))


def _thick(img: np.ndarray, a: np.ndarray, b: np.ndarray, radius: float,
           color: tuple[int, int, int]) -> None:
    t = max(1, int(round(2 * radius)))
    cv2.line(img, _pt(a), _pt(b), color, t, cv2.LINE_AA, SHIFT)
    for p in (a, b):
        cv2.circle(img, _pt(p), int(round(radius * _ONE)), color, -1, cv2.LINE_AA, SHIFT)


def draw_object(img: np.ndarray, outline_px: np.ndarray, circle: tuple[np.ndarray, float] | None,
                app: Appearance) -> None:
    """Fill the end face (polygon ``outline_px`` (n, 2), or ``circle`` = (centre, radius))."""
    if circle is not None:
        c, r = circle
        cv2.circle(img, _pt(c), int(round(r * _ONE)), app.face_edge, -1, cv2.LINE_AA, SHIFT)
        cv2.circle(img, _pt(c), int(round((r - 1.5) * _ONE)), app.face, -1, cv2.LINE_AA, SHIFT)
        return
    pts = np.round(outline_px * _ONE).astype(np.int32)
    cv2.fillPoly(img, [pts], app.face, cv2.LINE_AA, SHIFT)
    cv2.polylines(img, [pts], True, app.face_edge, 2, cv2.LINE_AA, SHIFT)


def draw_hand(img: np.ndarray, m: dict[str, np.ndarray], forearm_dir: np.ndarray, hp: HandPx,
              app: Appearance) -> None:
    """Draw the hand from marker positions ``m`` (name -> (2,) px)."""
    w = m["wrist"]
    elbow = w + hp.forearm_length * forearm_dir
    parts = [
        (w, elbow, hp.forearm),
        (w, m["index_mcp"], hp.palm),
        (w, m["thumb_mp"], hp.palm),
        (m["index_mcp"], m["thumb_mp"], hp.palm),
        (m["thumb_mp"], m["thumb_ip"], hp.thumb[0]),
        (m["thumb_ip"], m["thumb_tip"], hp.thumb[1]),
        (m["index_mcp"], m["index_pip"], hp.index[0]),
        (m["index_pip"], m["index_dip"], hp.index[1]),
        (m["index_dip"], m["index_tip"], hp.index[2]),
    ]
    palm = np.round(np.stack([w, m["index_mcp"], m["thumb_mp"]]) * _ONE).astype(np.int32)
    for color, grow in ((app.skin_edge, 1.3), (app.skin, 0.0)):
        cv2.fillConvexPoly(img, palm, color, cv2.LINE_AA, SHIFT)
        for a, b, r in parts:
            _thick(img, a, b, r + grow, color)


def draw_markers(img: np.ndarray, xy_px: np.ndarray, radius_px: float, colors: np.ndarray,
                 *, edge_sigma_px: float = 0.5) -> None:
    """Blend anti-aliased discs into ``img`` in place.

    Args:
        img: Frame (H, W, 3) uint8.
        xy_px: Centres (M, 2) [px] (pixel centres at integer coordinates).
        radius_px: Radius [px].
        colors: Colours (M, 3) (BGR).
        edge_sigma_px: Width of the erf edge [px].
    """
    h, w = img.shape[:2]
    half = int(np.ceil(radius_px + 4 * edge_sigma_px + 1))
    k = 1.0 / (edge_sigma_px * np.sqrt(2.0))
    for (cx, cy), col in zip(xy_px, colors, strict=True):
        x0, x1 = max(int(np.floor(cx)) - half, 0), min(int(np.floor(cx)) + half + 2, w)
        y0, y1 = max(int(np.floor(cy)) - half, 0), min(int(np.floor(cy)) + half + 2, h)
        if x0 >= x1 or y0 >= y1:
            continue
        xs = np.arange(x0, x1) - cx
        ys = np.arange(y0, y1) - cy
        d = np.sqrt(ys[:, None] ** 2 + xs[None, :] ** 2)
        a = (0.5 * erfc((d - radius_px) * k))[..., None]
        patch = img[y0:y1, x0:x1].astype(np.float32)
        img[y0:y1, x0:x1] = np.clip(patch + a * (np.asarray(col, np.float32) - patch) + 0.5,
                                    0, 255).astype(np.uint8)


def draw_occluder(img: np.ndarray, center_px: np.ndarray, axes_px: tuple[float, float],
                  angle_deg: float, app: Appearance) -> None:
    """A skin-coloured blob (an ellipse with a darker rim) in front of everything."""
    ax = (int(round(axes_px[0] * _ONE)), int(round(axes_px[1] * _ONE)))
    cv2.ellipse(img, _pt(center_px), ax, angle_deg, 0, 360, app.skin_edge, -1, cv2.LINE_AA,
                SHIFT)
    inner = (max(ax[0] - _ONE, 1), max(ax[1] - _ONE, 1))
    cv2.ellipse(img, _pt(center_px), inner, angle_deg, 0, 360, app.skin, -1, cv2.LINE_AA, SHIFT)


def camera(img: np.ndarray, app: Appearance, gain: float, noise: np.ndarray | None
           ) -> np.ndarray:
    """Blur, gain and additive noise (int16 (H, W, 3) or None) -> the recorded frame (uint8)."""
    if app.blur_sigma_px >= 0.15:
        img = cv2.GaussianBlur(img, (0, 0), app.blur_sigma_px)
    if abs(gain - 1.0) > 1e-6:
        img = cv2.convertScaleAbs(img, alpha=gain)
    if noise is not None:
        out = img.astype(np.int16)
        out += noise
        np.clip(out, 0, 255, out=out)
        img = out.astype(np.uint8)
    return img


def make_background(rng: np.random.Generator, width_px: int, height_px: int, table_row: int
                    ) -> np.ndarray:
    """A smooth, textured background (gradient + low-frequency blotches) above a table whose top
    edge is at row ``table_row`` (grain texture, highlighted edge)."""
    base = rng.uniform(70, 170, 3)
    tint = rng.uniform(-25, 25, 3)
    yy, xx = np.mgrid[0:height_px, 0:width_px].astype(np.float32)
    gx, gy = rng.uniform(-1, 1, 2)
    grad = (gx * (xx / width_px - 0.5) + gy * (yy / height_px - 0.5))[..., None] * tint
    low = rng.normal(0, 1, (7, 9, 3)).astype(np.float32)
    low = cv2.resize(low, (width_px, height_px), interpolation=cv2.INTER_CUBIC)
    img = base + grad + rng.uniform(6, 14) * low
    # table: grain stretched horizontally
    table_col = rng.choice([np.array([60, 95, 140.0]), np.array([120, 120, 125.0]),
                            np.array([40, 60, 85.0]), np.array([150, 165, 175.0])])
    grain = rng.normal(0, 1, (max(4, (height_px - table_row) // 3), 12)).astype(np.float32)
    grain = cv2.resize(grain, (width_px, height_px - table_row), interpolation=cv2.INTER_CUBIC)
    shade = np.linspace(1.0, 0.85, height_px - table_row, dtype=np.float32)[:, None, None]
    img[table_row:] = table_col * shade + 6.0 * grain[..., None]
    img[table_row:table_row + 2] += 25.0
    return np.clip(img, 0, 255).astype(np.uint8)


_PALETTE: dict[str, tuple[int, int, int]] = {
    "white": (250, 250, 250), "yellow": (40, 225, 250), "red": (40, 40, 215),
    "blue": (190, 70, 20), "green": (60, 190, 50), "black": (25, 25, 25),
    "magenta": (200, 50, 200), "navy": (110, 25, 10), "cyan": (235, 225, 60),
}
_SKINS = ((150, 178, 222), (118, 150, 200), (95, 125, 175), (70, 95, 140))


def _contrasts(color: tuple[int, int, int], under: list[tuple[int, int, int]]) -> bool:
    c = np.asarray(color, float)
    return all(abs(luminance(color) - luminance(u)) >= 75.0
               and float(np.linalg.norm(c - np.asarray(u, float))) >= 110.0 for u in under)


def make_appearance(rng: np.random.Generator, *, surface: str, n_hand: int, n_object: int,
                    background: np.ndarray, marker_radius_px: float, blur_sigma_px: float,
                    flicker: float, noise_sigma: float) -> Appearance:
    """Colours for a trial: skin, end face by surface, markers contrasting with skin and face
    (all one colour, or one colour on the hand and another on the object)."""
    if surface == "paper":
        face = tuple(int(v) for v in rng.uniform(218, 242, 3))
        face_edge = tuple(int(0.8 * v) for v in face)
    else:
        face = tuple(int(v) for v in rng.uniform(32, 58, 3))
        face_edge = tuple(int(min(255, 1.9 * v + 20)) for v in face)
    names = list(_PALETTE)
    # skins for which some marker colour contrasts with both the skin and the face
    skins = [sk for sk in _SKINS if any(_contrasts(_PALETTE[n], [sk, face]) for n in names)]
    skin = skins[int(rng.integers(len(skins)))]
    skin_edge = tuple(int(0.72 * v) for v in skin)
    hand_ok = [n for n in names if _contrasts(_PALETTE[n], [skin])]
    obj_ok = [n for n in names if _contrasts(_PALETTE[n], [skin, face])]
    if rng.uniform() < 0.5:
        hand_c = obj_c = obj_ok[int(rng.integers(len(obj_ok)))]
    else:
        hand_c = hand_ok[int(rng.integers(len(hand_ok)))]
        obj_c = obj_ok[int(rng.integers(len(obj_ok)))]
    colors = np.array([_PALETTE[hand_c]] * n_hand + [_PALETTE[obj_c]] * n_object, dtype=np.uint8)
    return Appearance(background=background, skin=skin, skin_edge=skin_edge, face=face,
                      face_edge=face_edge, marker_colors=colors,
                      marker_radius_px=marker_radius_px, blur_sigma_px=blur_sigma_px,
                      flicker=flicker, noise_sigma=noise_sigma)
