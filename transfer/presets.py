"""Hand presets: TOML file <-> :class:`transfer.Hand` (only the CLI reads files; library code takes
``Hand`` objects).

File layout (all lengths [mm]; see data/hands/thesis.toml)::

    name = "thesis"
    d_tip_mm = 10.0          # fingertip (and link) diameter D_tip
    l_r_mm = 224.0           # fingertip distance of the open hand L_r (optional: computed)

    [palm]
    width_mm = 44.0
    depth_mm = 60.0

    [[fingers]]              # one table per finger
    link_lengths_mm = [40.0, 25.0, 25.0]
    side = -1                # -1 left of the palm, +1 right
    base_x_mm = -22.0
    base_y_mm = 0.0
    spcm_modes = ["compliant", "locked", "position"]   # SPCM joint roles (Sec. 4.2.4)
    k_theta_scale = 1.0      # k_theta_i = k_theta_scale * k_theta
"""

from __future__ import annotations

import math
import tomllib
from pathlib import Path
from typing import Any

from transfer.exceptions import InvalidHand
from transfer.hand import Finger, Hand

_TOP_KEYS = {"name", "d_tip_mm", "l_r_mm", "palm", "fingers"}
_PALM_KEYS = {"width_mm", "depth_mm"}
_FINGER_KEYS = {"link_lengths_mm", "side", "base_x_mm", "base_y_mm", "spcm_modes", "k_theta_scale"}


def open_tip_distance_mm(fingers: tuple[Finger, ...], /) -> float:
    """L_r of the open hand: largest x distance between a left and a right fingertip [mm]."""
    left = [f.base_x_mm - f.length_mm for f in fingers if f.side < 0]
    right = [f.base_x_mm + f.length_mm for f in fingers if f.side > 0]
    return float(max(right) - min(left))


def _num(where: str, key: str, v: Any) -> float:
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
        raise InvalidHand(f"{where}: `{key}` must be a number, got {v!r}")
    return float(v)


def _check_keys(where: str, table: dict[str, Any], allowed: set[str], required: set[str]) -> None:
    if not isinstance(table, dict):
        raise InvalidHand(f"{where}: expected a table, got {type(table).__name__}")
    unknown = sorted(set(table) - allowed)
    if unknown:
        raise InvalidHand(f"{where}: unknown key(s) {unknown}; valid: {sorted(allowed)}")
    missing = sorted(required - set(table))
    if missing:
        raise InvalidHand(f"{where}: missing key(s) {missing}")


def hand_from_dict(data: dict[str, Any], /, *, source: str = "<dict>") -> Hand:
    """Build a Hand from the preset layout; errors name ``source`` and the key."""
    _check_keys(source, data, _TOP_KEYS, {"d_tip_mm", "palm", "fingers"})
    palm = data["palm"]
    _check_keys(f"{source} [palm]", palm, _PALM_KEYS, {"width_mm"})
    fingers_raw = data["fingers"]
    if not isinstance(fingers_raw, list) or not fingers_raw:
        raise InvalidHand(f"{source}: `fingers` must be a non-empty array of tables")
    fingers = []
    for i, fr in enumerate(fingers_raw):
        where = f"{source} [[fingers]] #{i + 1}"
        _check_keys(where, fr, _FINGER_KEYS, {"link_lengths_mm", "side", "base_x_mm"})
        links = fr["link_lengths_mm"]
        if not isinstance(links, list):
            raise InvalidHand(f"{where}: `link_lengths_mm` must be an array, got {links!r}")
        kw: dict[str, Any] = {
            "link_lengths_mm": tuple(_num(where, "link_lengths_mm", v) for v in links),
            "side": fr["side"],
            "base_x_mm": _num(where, "base_x_mm", fr["base_x_mm"]),
        }
        if "base_y_mm" in fr:
            kw["base_y_mm"] = _num(where, "base_y_mm", fr["base_y_mm"])
        if "spcm_modes" in fr:
            modes = fr["spcm_modes"]
            if not isinstance(modes, list) or not all(isinstance(m, str) for m in modes):
                raise InvalidHand(f"{where}: `spcm_modes` must be an array of strings")
            kw["spcm_modes"] = tuple(modes)
        if "k_theta_scale" in fr:
            kw["k_theta_scale"] = _num(where, "k_theta_scale", fr["k_theta_scale"])
        try:
            fingers.append(Finger(**kw))
        except InvalidHand as exc:
            raise InvalidHand(f"{where}: {exc}") from None
    fingers_t = tuple(fingers)
    kw_hand: dict[str, Any] = {
        "fingers": fingers_t,
        "d_tip_mm": _num(source, "d_tip_mm", data["d_tip_mm"]),
        "palm_width_mm": _num(f"{source} [palm]", "width_mm", palm["width_mm"]),
    }
    kw_hand["l_r_mm"] = (
        _num(source, "l_r_mm", data["l_r_mm"]) if "l_r_mm" in data
        else open_tip_distance_mm(fingers_t)
    )
    if "depth_mm" in palm:
        kw_hand["palm_depth_mm"] = _num(f"{source} [palm]", "depth_mm", palm["depth_mm"])
    if "name" in data:
        if not isinstance(data["name"], str):
            raise InvalidHand(f"{source}: `name` must be a string, got {data['name']!r}")
        kw_hand["name"] = data["name"]
    try:
        return Hand(**kw_hand)
    except InvalidHand as exc:
        raise InvalidHand(f"{source}: {exc}") from None


def hand_to_dict(hand: Hand, /) -> dict[str, Any]:
    """The preset layout of ``hand`` (inverse of :func:`hand_from_dict`)."""
    return {
        "name": hand.name,
        "d_tip_mm": hand.d_tip_mm,
        "l_r_mm": hand.l_r_mm,
        "palm": {"width_mm": hand.palm_width_mm, "depth_mm": hand.palm_depth_mm},
        "fingers": [
            {
                "link_lengths_mm": list(f.link_lengths_mm),
                "side": f.side,
                "base_x_mm": f.base_x_mm,
                "base_y_mm": f.base_y_mm,
                "spcm_modes": list(f.spcm_modes),
                "k_theta_scale": f.k_theta_scale,
            }
            for f in hand.fingers
        ],
    }


def load_hand(path: str | Path, /) -> Hand:
    """Read a hand preset TOML file.

    Raises:
        InvalidHand: unreadable file, TOML syntax error, unknown/missing key or bad value (the
            message names the file and the key).
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise InvalidHand(f"cannot read hand preset {path}: {exc.strerror or exc}") from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise InvalidHand(f"{path}: invalid TOML: {exc}") from None
    return hand_from_dict(data, source=str(path))


def _toml_value(v: Any) -> str:
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, list):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    return repr(float(v)) if isinstance(v, float) else repr(v)


def hand_to_toml(hand: Hand, /) -> str:
    """TOML text of ``hand`` in the preset layout (``load_hand`` reads it back equal)."""
    d = hand_to_dict(hand)
    lines = [f"{k} = {_toml_value(d[k])}" for k in ("name", "d_tip_mm", "l_r_mm")]
    lines += ["", "[palm]"] + [f"{k} = {_toml_value(v)}" for k, v in d["palm"].items()]
    for f in d["fingers"]:
        lines += ["", "[[fingers]]"] + [f"{k} = {_toml_value(v)}" for k, v in f.items()]
    return "\n".join(lines) + "\n"


def hand_from_arg(value: str | Path | None, /, *, default: str = "thesis") -> Hand:
    """The hand a ``--hand`` option names: a preset name (:data:`transfer.hand.HAND_PRESETS`:
    ``thesis``, ``thesis-ch2``) or a preset TOML file; ``None``: the ``default`` preset.

    Raises:
        InvalidHand: neither a preset name nor a readable, valid preset file.
    """
    from transfer.hand import HAND_PRESETS

    if value is None:
        return Hand.preset(default)
    if str(value) in HAND_PRESETS:
        return Hand.preset(str(value))
    path = Path(value)
    if path.suffix or len(path.parts) > 1 or path.exists():
        return load_hand(path)
    raise InvalidHand(
        f"unknown hand {str(value)!r}: neither a preset ({', '.join(HAND_PRESETS)}) nor a "
        "hand preset .toml file"
    )
