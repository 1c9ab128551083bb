"""Frame-0 marker positions: read from a ``markers_init`` CSV, or identified automatically.

``markers_init`` is a CSV with columns ``marker, x_px, y_px`` (other columns are ignored), one row
per marker of the marker set, giving the approximate position of each marker in frame 0.

Automatic identification (:func:`auto_init`) only answers when the first frame shows exactly the
expected number of marker-like blobs in the recording layout: two chains hanging from a shared root
(the wrist) on top, the CCW-positive chain (index) on the left, the CW-positive chain (thumb) on the
right, and the two object markers lowest, on the object's end face (the centre one at the face's
centroid). Anything else raises :class:`~humanobs.exceptions.MarkerInitError` saying what failed.
"""

from __future__ import annotations

import csv
import math
from pathlib import Path

import cv2
import numpy as np

from humanobs.blobs import noise_sigma, round_blobs
from humanobs.exceptions import MarkerInitError
from humanobs.markerset import Chain, MarkerSet

__all__ = ["auto_init", "read_markers_init"]

_REQUIRED = ("marker", "x_px", "y_px")


def read_markers_init(path: str | Path, marker_set: MarkerSet, /) -> dict[str, tuple[float, float]]:
    """Read a ``markers_init`` CSV (columns ``marker, x_px, y_px``).

    Args:
        path: The CSV file.
        marker_set: The markers that must be given, each exactly once.

    Returns:
        ``{name: (x_px, y_px)}`` in ``marker_set.names`` order [px].

    Raises:
        MarkerInitError: The file is missing, unreadable or empty; a required column is missing; a
            coordinate is not a finite number (row N, counting data rows from 1); a marker is
            repeated or not in the marker set; markers of the set are missing. The message names
            the file.
    """
    path = Path(path)
    if not path.is_file():
        raise MarkerInitError(f"{path}: markers_init file does not exist")
    try:
        with path.open(newline="", encoding="utf-8-sig") as fh:
            rows = list(csv.reader(fh))
    except (OSError, UnicodeDecodeError, csv.Error) as exc:
        raise MarkerInitError(f"{path}: cannot read markers_init file: {exc}") from None
    rows = [(n, r) for n, r in enumerate(rows, start=1) if any(c.strip() for c in r)]
    if not rows:
        raise MarkerInitError(f"{path}: markers_init file is empty (need columns marker,x_px,y_px)")
    header = [c.strip() for c in rows[0][1]]
    missing_cols = [c for c in _REQUIRED if c not in header]
    if missing_cols:
        raise MarkerInitError(
            f"{path}: markers_init is missing column(s) {missing_cols}; need {list(_REQUIRED)}, "
            f"found {header}"
        )
    col = {c: header.index(c) for c in _REQUIRED}
    valid = marker_set.names
    out: dict[str, tuple[float, float]] = {}
    for row_no, (line_no, row) in enumerate(rows[1:], start=1):
        where = f"{path}: row {row_no} (line {line_no})"
        cells = [c.strip() for c in row]
        if len(cells) < len(header):
            cells += [""] * (len(header) - len(cells))
        name = cells[col["marker"]]
        if name not in valid:
            raise MarkerInitError(
                f"{where}: unknown marker {name!r}; the marker set has {list(valid)}"
            )
        if name in out:
            raise MarkerInitError(f"{where}: marker {name!r} is given more than once")
        xy = []
        for c in ("x_px", "y_px"):
            text = cells[col[c]]
            try:
                value = float(text)
            except ValueError:
                raise MarkerInitError(
                    f"{where}: {c} = {text!r} is not a number (marker {name!r})"
                ) from None
            if not math.isfinite(value):
                raise MarkerInitError(f"{where}: {c} = {text!r} is not finite (marker {name!r})")
            xy.append(value)
        out[name] = (xy[0], xy[1])
    absent = [n for n in valid if n not in out]
    if absent:
        raise MarkerInitError(f"{path}: markers_init lacks marker(s) {absent}")
    return {n: out[n] for n in valid}


# ---------------------------------------------------------------------------- automatic
_R_MIN_PX, _R_MAX_PX = 2.0, 9.0
_SCALES_PX = (3.0, 5.0, 7.0, 9.0)


def _fail(why: str) -> MarkerInitError:
    return MarkerInitError(f"no markers_init given and automatic identification failed: {why}")


def find_marker_blobs(frame: np.ndarray, /) -> np.ndarray:
    """All strong, round, marker-sized blobs in a frame: ``(K, 3)`` rows ``(x_px, y_px, radius)``.

    Colour-agnostic and multi-scale (:func:`humanobs.detect.round_blobs`); blobs weaker than a
    third of the typical strong blob are dropped as texture.
    """
    sigma = max(noise_sigma(frame), 1.0)
    blobs = round_blobs(frame, radii_px=_SCALES_PX, min_contrast=max(8.0 * 1.7 * sigma, 30.0))
    if len(blobs) == 0:
        return np.zeros((0, 3))
    strong = np.sort(blobs.core)[::-1]
    ref = float(np.median(strong[: max(3, min(strong.size, 12))]))
    radius = blobs.radius_px
    keep = (blobs.core >= ref / 3.0) & (radius >= 0.75 * _R_MIN_PX) & (radius <= 1.25 * _R_MAX_PX)
    return np.column_stack([blobs.x_px[keep], blobs.y_px[keep], radius[keep]])


def auto_init(frame: np.ndarray, marker_set: MarkerSet, /) -> dict[str, tuple[float, float]]:
    """Identify the markers in the first frame from the marker set's layout, when unambiguous.

    Args:
        frame: The first frame ``(H, W, 3)`` uint8 BGR.
        marker_set: Two chains sharing their root marker plus the two object markers.

    Returns:
        ``{name: (x_px, y_px)}`` in ``marker_set.names`` order [px].

    Raises:
        MarkerInitError: The blob count differs from the number of markers, or the blobs are not in
            the expected layout (the message says what is wrong).
    """
    if not (isinstance(frame, np.ndarray) and frame.ndim == 3 and frame.shape[2] == 3):
        raise _fail(f"expected an (H, W, 3) BGR frame, got {getattr(frame, 'shape', frame)!r}")
    frame = np.ascontiguousarray(frame, dtype=np.uint8)
    chains = marker_set.chains
    if len(chains) != 2 or chains[0].markers[0] != chains[1].markers[0]:
        raise _fail("it needs a marker set of exactly two chains that share their root marker")
    by_sign = {c.sign: c for c in chains}
    if set(by_sign) != {1, -1}:
        raise _fail("it needs one CCW-positive (left) and one CW-positive (right) chain")
    left, right = by_sign[1], by_sign[-1]
    names = marker_set.names
    blobs = find_marker_blobs(frame)
    if blobs.shape[0] != len(names):
        raise _fail(f"found {blobs.shape[0]} marker-like blobs, expected {len(names)}")
    xy = blobs[:, :2]
    order = np.argsort(xy[:, 1])  # top to bottom
    root = int(order[0])
    if xy[order[1], 1] - xy[root, 1] < 1.0:
        raise _fail("the topmost blob (wrist) is not clearly above the others")
    others = [int(i) for i in order[1:]]
    layouts = []
    reasons: set[str] = set()
    for ia in range(len(others)):
        for ib in range(ia + 1, len(others)):
            pair = (others[ia], others[ib])
            fingers = np.array([i for i in others if i not in pair])
            found = _chains_for(xy, root, pair, fingers, left, right)
            if isinstance(found, str):
                reasons.add(found)
            else:
                layouts.append((pair, found))
    if not layouts:
        raise _fail("no split of the blobs into the two chains and the object fits the layout "
                    f"(wrist on top, index left, thumb right, object between the tips): "
                    f"{'; '.join(sorted(reasons))}")
    if len(layouts) > 1:
        # Several splits fit: keep those whose object pair lies on one end face.
        on_face = []
        for pair, chains_found in layouts:
            try:
                on_face.append((pair, chains_found, _centre_and_rim(frame, xy[pair[0]],
                                                                    xy[pair[1]], blobs[pair, 2])))
            except MarkerInitError:
                continue
        if len(on_face) != 1:
            raise _fail(f"the layout is ambiguous: {len(layouts)} ways to pick the chains and "
                        "the object markers fit")
        pair, seqs, (centre, rim) = on_face[0]
    else:
        pair, seqs = layouts[0]
        centre, rim = _centre_and_rim(frame, xy[pair[0]], xy[pair[1]], blobs[list(pair), 2])
    out: dict[str, tuple[float, float]] = {left.markers[0]: (xy[root, 0], xy[root, 1])}
    for chain, seq in zip((left, right), seqs, strict=True):
        for name, k in zip(chain.markers[1:], seq, strict=True):
            out[name] = (xy[k, 0], xy[k, 1])
    out[marker_set.object_center] = (float(centre[0]), float(centre[1]))
    out[marker_set.object_rim] = (float(rim[0]), float(rim[1]))
    return {n: (float(out[n][0]), float(out[n][1])) for n in names}


def _chains_for(
    xy: np.ndarray, root: int, pair: tuple[int, int], fingers: np.ndarray, left: Chain,
    right: Chain,
) -> tuple[np.ndarray, np.ndarray] | str:
    """The two chains' blob sequences when ``pair`` are the object markers, or why not."""
    mid = xy[list(pair)].mean(axis=0)
    axis = mid - xy[root]
    rel = xy[fingers] - xy[root]
    # Cross product in image coordinates (y down): > 0 means left of the wrist->object line.
    side = axis[0] * rel[:, 1] - axis[1] * rel[:, 0]
    seqs = []
    for members, chain in ((fingers[side > 0], left), (fingers[side < 0], right)):
        if members.size != len(chain.markers) - 1:
            return "blob counts left/right of the wrist-object line do not match the chains"
        seq = members[np.argsort(np.hypot(*(xy[members] - xy[root]).T))]
        why = _check_chain(xy, root, seq, chain.name)
        if why:
            return why
        seqs.append(seq)
    tip_l, tip_r = xy[seqs[0][-1]], xy[seqs[1][-1]]
    if not tip_l[0] < mid[0] < tip_r[0]:
        return "the object markers are not between the two fingertips"
    if mid[1] <= max(xy[seqs[0][0], 1], xy[seqs[1][0], 1]):
        return "the object markers are not below the knuckles"
    span = float(np.hypot(*(tip_r - tip_l)))
    if float(np.hypot(*(xy[pair[0]] - xy[pair[1]]))) > max(span, 1.0):
        return "the object markers are farther apart than the fingertips"
    return seqs[0], seqs[1]


def _check_chain(xy: np.ndarray, root: int, seq: np.ndarray, name: str) -> str:
    """Why root -> seq is not a chain ('' if it is): each marker must be the nearest remaining
    one to the previous, with segment lengths within a factor 6 of each other."""
    prev = root
    remaining = list(seq)
    for b in seq:
        d = [float(np.hypot(*(xy[c] - xy[prev]))) for c in remaining]
        if remaining[int(np.argmin(d))] != b:
            return f"the blobs of chain {name!r} do not form a path from the wrist outwards"
        remaining.remove(b)
        prev = b
    steps = np.hypot(*np.diff(xy[np.concatenate([[root], seq])], axis=0).T)
    if steps.min() < steps.max() / 6.0:
        return f"implausible segment lengths along chain {name!r}"
    return ""


def _centre_and_rim(
    frame: np.ndarray, a: np.ndarray, b: np.ndarray, radii: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Tell the object's centre marker from its rim marker by the end face's centroid."""
    h, w = frame.shape[:2]
    smooth = cv2.GaussianBlur(frame, (0, 0), 1.5)
    direction = (b - a) / max(float(np.hypot(*(b - a))), 1e-9)
    seed = (a + b) / 2.0
    for frac in (0.0, 0.25, -0.25):  # stay off the markers themselves
        p = seed + frac * np.hypot(*(b - a)) * direction
        if min(np.hypot(*(p - a)), np.hypot(*(p - b))) > radii.max() + 2.0:
            seed = p
            break
    sx, sy = int(round(seed[0])), int(round(seed[1]))
    mask = np.zeros((h + 2, w + 2), np.uint8)
    flags = 8 | cv2.FLOODFILL_FIXED_RANGE | cv2.FLOODFILL_MASK_ONLY | (255 << 8)
    cv2.floodFill(smooth, mask, (sx, sy), (0, 0, 0), (24, 24, 24), (24, 24, 24), flags)
    face = mask[1:-1, 1:-1]
    contours, _ = cv2.findContours(face, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_SIMPLE)
    if not contours:
        raise _fail("cannot find the object's end face around the two lowest blobs")
    contour = max(contours, key=cv2.contourArea)
    area = cv2.contourArea(contour)
    if not (math.pi * (2.0 * radii.max()) ** 2 <= area <= 0.25 * h * w):
        raise _fail(f"the object's end face has an implausible area ({area:.0f} px^2)")
    for p in (a, b):
        if cv2.pointPolygonTest(contour, (float(p[0]), float(p[1])), True) < -2.0:
            raise _fail("the two lowest blobs are not both on one object face")
    mom = cv2.moments(contour)
    centroid = np.array([mom["m10"] / mom["m00"], mom["m01"] / mom["m00"]])
    da, db = np.hypot(*(a - centroid)), np.hypot(*(b - centroid))
    if min(da, db) > 0.5 * max(da, db):
        raise _fail("cannot tell object_center from object_rim (neither is clearly at the centre)")
    return (a, b) if da < db else (b, a)
