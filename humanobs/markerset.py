"""Marker sets: which markers exist and how they form the finger chains.

A marker set names the markers and groups them into kinematic chains (wrist -> ... -> tip) plus the
two
object markers. The joint angle at an inner marker ``m_j`` of a chain is the signed angle from
segment
``m_{j-1} -> m_j`` to segment ``m_j -> m_{j+1}`` (CCW positive in the table frame) times the
chain's sign;
the chain's tip angle is the angle of its last segment from +x, CCW positive times the sign.

The default (DESIGN.md, binding):

* chain ``index`` (sign +1): wrist -> index_mcp -> index_pip -> index_dip -> index_tip,
  joint angles theta_i1, theta_i2, theta_i3, tip angle theta_ia;
* chain ``thumb`` (sign -1): wrist -> thumb_mp -> thumb_ip -> thumb_tip,
  joint angles theta_t1, theta_t2, tip angle theta_ta;
* object markers object_center (centre of the end face) and object_rim (a point near its edge).

A marker-set file is TOML::

    [object]
    center = "object_center"
    rim = "object_rim"

    [chains.index]
    sign = 1
    markers = ["wrist", "index_mcp", "index_pip", "index_dip", "index_tip"]
    joint_angles = ["theta_i1", "theta_i2", "theta_i3"]
    tip_angle = "theta_ia"

A file without an ``[object]`` table is a *hand-only* set (no object markers): the hand's
kinematics are computed as usual, the object pose columns are empty, and events and pattern are
null with the reason in ``events.json``.

Marker files of other tools (manifest column ``markers``, :func:`humanobs.formats.read_markers`)
use three more optional tables::

    [aliases]               # marker-set name = the name in the file (default: the same name)
    index_tip = "Finger1"

    [import]
    min_likelihood = 0.6    # 2-D sources: samples scored lower are not visible, in [0, 1]

    [projection]            # 3-D sources (.c3d .trc .tsv): the grasp (table) plane
    plane = "fit"           # default: least-squares plane of the chain markers over the trial
    up_axis = "z"           # with plane = "fit": the lab's up axis ("x", "y" or "z")
    # or instead of plane/up_axis, the lab-frame vectors along the table and up:
    # x_axis = [1.0, 0.0, 0.0]
    # y_axis = [0.0, 0.0, 1.0]
"""

from __future__ import annotations

import tomllib
import math
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from humanobs.exceptions import MarkerSetError

if TYPE_CHECKING:
    from humanobs.formats import Projection

UP_AXES: tuple[str, ...] = ("x", "y", "z")
"""Valid ``[projection] up_axis`` values."""


@dataclass(frozen=True)
class Chain:
    """One kinematic chain of markers.

    Attributes:
        name: Chain name, e.g. ``"index"``.
        sign: +1 if CCW rotation is positive for this chain, -1 if CW is positive.
        markers: Marker names from the root (wrist) to the tip, at least 3.
        joint_angles: Output column names for the angles at ``markers[1:-1]`` (len(markers) - 2
        names).
        tip_angle: Output column name for the absolute angle of the last segment.
    """

    name: str
    sign: int
    markers: tuple[str, ...]
    joint_angles: tuple[str, ...]
    tip_angle: str

    def __post_init__(self) -> None:
        if self.sign not in (1, -1):
            raise MarkerSetError(f"chain {self.name!r}: `sign` must be 1 or -1, got {self.sign!r}")
        if len(self.markers) < 3:
            raise MarkerSetError(
                f"chain {self.name!r}: needs at least 3 markers, got {list(self.markers)}"
            )
        if len(set(self.markers)) != len(self.markers):
            raise MarkerSetError(f"chain {self.name!r}: repeated marker in {list(self.markers)}")
        if len(self.joint_angles) != len(self.markers) - 2:
            raise MarkerSetError(
                f"chain {self.name!r}: {len(self.markers)} markers need "
                f"{len(self.markers) - 2} joint angle names, got {list(self.joint_angles)}"
            )


@dataclass(frozen=True)
class MarkerSet:
    """All markers of a recording and their roles.

    Attributes:
        chains: The finger chains (they may share their root marker, e.g. the wrist).
        object_center: Name of the marker at the centre of the object's end face, or None
            (with ``object_rim`` None too) for a hand-only set: hand kinematics only, no object
            pose, events or pattern (a TOML file without an ``[object]`` table).
        object_rim: Name of the marker near the edge of the end face (gives theta_B), or None.
        aliases: ``((marker_set_name, name_in_file), ...)`` for marker files of other tools
            (a mapping is accepted and stored as pairs); markers without an alias are looked up
            under their own name.
        x_axis, y_axis: Lab-frame vectors (along the table, up) of the grasp plane for 3-D marker
            files, or both None: the plane is fitted (``plane = "fit"``).
        up_axis: The lab's up axis for the fitted plane: ``"x"``, ``"y"`` or ``"z"``.
        min_likelihood: 2-D marker files: samples scored below this are not visible, in [0, 1].
    """

    chains: tuple[Chain, ...]
    object_center: str | None = "object_center"
    object_rim: str | None = "object_rim"
    aliases: tuple[tuple[str, str], ...] = ()
    x_axis: tuple[float, float, float] | None = None
    y_axis: tuple[float, float, float] | None = None
    up_axis: str = "z"
    min_likelihood: float = 0.6

    def __post_init__(self) -> None:
        pairs = self.aliases.items() if isinstance(self.aliases, Mapping) else self.aliases
        try:
            pairs = tuple((str(k), v) for k, v in pairs)
        except (TypeError, ValueError):
            raise MarkerSetError(
                f"aliases: expected name = \"name in file\" pairs, got {self.aliases!r}"
            ) from None
        known = set(self.names)
        for k, v in pairs:
            if k not in known:
                raise MarkerSetError(
                    f"aliases: {k!r} is not a marker of this set; markers: {', '.join(self.names)}"
                )
            if not isinstance(v, str) or not v:
                raise MarkerSetError(f"aliases: {k!r} must map to a non-empty string, got {v!r}")
        targets = [v for _, v in pairs]
        dupes = sorted({v for v in targets if targets.count(v) > 1})
        if dupes:
            raise MarkerSetError(f"aliases: several markers map to the same file name {dupes}")
        object.__setattr__(self, "aliases", pairs)
        if (self.x_axis is None) != (self.y_axis is None):
            raise MarkerSetError("projection: give both x_axis and y_axis, or neither")
        for label in ("x_axis", "y_axis"):
            vec = getattr(self, label)
            if vec is None:
                continue
            try:
                vals = tuple(float(v) for v in vec)
            except (TypeError, ValueError):
                vals = ()
            if (len(vals) != 3 or not all(math.isfinite(v) for v in vals)
                    or not any(vals)):
                raise MarkerSetError(
                    f"projection: {label} must be a non-zero vector of 3 numbers, got {vec!r}"
                )
            object.__setattr__(self, label, vals)
        if self.x_axis is not None:
            from humanobs.formats.projection import axes_from_vectors

            try:
                axes_from_vectors(self.x_axis, self.y_axis)  # type: ignore[arg-type]
            except MarkerSetError:
                raise
            except Exception as exc:  # MarkerFileError (a HumanobsError): not perpendicular
                raise MarkerSetError(str(exc)) from None
        if self.up_axis not in UP_AXES:
            raise MarkerSetError(
                f"projection: up_axis must be one of {', '.join(UP_AXES)}, got {self.up_axis!r}"
            )
        ml = self.min_likelihood
        if isinstance(ml, bool) or not isinstance(ml, (int, float)) or not 0.0 <= ml <= 1.0:
            raise MarkerSetError(f"import: min_likelihood must be a number in [0, 1], got {ml!r}")
        object.__setattr__(self, "min_likelihood", float(ml))
        if not self.chains:
            raise MarkerSetError("a marker set needs at least one chain")
        names = [c.name for c in self.chains]
        if len(set(names)) != len(names):
            raise MarkerSetError(f"repeated chain name in {names}")
        if (self.object_center is None) != (self.object_rim is None):
            raise MarkerSetError(
                "object: give both center and rim markers, or neither (a hand-only set); got "
                f"center={self.object_center!r}, rim={self.object_rim!r}"
            )
        for label in ("object_center", "object_rim"):
            m = getattr(self, label)
            if m is not None and (not isinstance(m, str) or not m):
                raise MarkerSetError(f"object: {label} must be a non-empty name, got {m!r}")
        if self.has_object and self.object_center == self.object_rim:
            raise MarkerSetError("object center and rim markers must differ")
        chain_markers = {m for c in self.chains for m in c.markers}
        for m in self.object_markers:
            if m in chain_markers:
                raise MarkerSetError(f"object marker {m!r} is also a chain marker")
        columns = [a for c in self.chains for a in (*c.joint_angles, c.tip_angle)]
        if len(set(columns)) != len(columns):
            raise MarkerSetError(f"repeated angle column name in {columns}")

    @property
    def has_object(self) -> bool:
        """Whether the set has object markers (False: a hand-only set)."""
        return self.object_center is not None

    @property
    def object_markers(self) -> tuple[str, ...]:
        """``(object_center, object_rim)``, or ``()`` for a hand-only set."""
        if self.object_center is None or self.object_rim is None:
            return ()
        return (self.object_center, self.object_rim)

    @property
    def names(self) -> tuple[str, ...]:
        """All marker names in a fixed order: chain markers (first occurrence) then object
        markers (none for a hand-only set)."""
        out: list[str] = []
        for c in self.chains:
            out.extend(m for m in c.markers if m not in out)
        out.extend(self.object_markers)
        return tuple(out)

    @property
    def angle_columns(self) -> tuple[str, ...]:
        """Angle column names in output order: joint angles of each chain, then tip angles."""
        joints = [a for c in self.chains for a in c.joint_angles]
        tips = [c.tip_angle for c in self.chains]
        return tuple(joints + tips)

    @property
    def file_names(self) -> dict[str, str]:
        """``{marker_set_name: name_in_file}`` for every marker of :attr:`names` (aliases applied),
        the ``aliases`` argument of :func:`humanobs.formats.read_markers`."""
        alias = dict(self.aliases)
        return {n: alias.get(n, n) for n in self.names}

    def projection(self) -> Projection:
        """The grasp plane for 3-D marker files: the given axes, or the plane fitted to the chain
        markers with :attr:`up_axis` up."""
        from humanobs.formats import Projection

        if self.x_axis is not None:
            return Projection(x_axis=self.x_axis, y_axis=self.y_axis, up_axis=self.up_axis)
        hand = tuple(dict.fromkeys(m for c in self.chains for m in c.markers))
        return Projection(up_axis=self.up_axis, fit_markers=hand)

    def chain(self, name: str) -> Chain:
        """The chain called ``name``; raises MarkerSetError listing the valid names."""
        for c in self.chains:
            if c.name == name:
                return c
        raise MarkerSetError(f"no chain {name!r}; chains are {[c.name for c in self.chains]}")


DEFAULT_MARKER_SET = MarkerSet(
    chains=(
        Chain(
            name="index",
            sign=1,
            markers=("wrist", "index_mcp", "index_pip", "index_dip", "index_tip"),
            joint_angles=("theta_i1", "theta_i2", "theta_i3"),
            tip_angle="theta_ia",
        ),
        Chain(
            name="thumb",
            sign=-1,
            markers=("wrist", "thumb_mp", "thumb_ip", "thumb_tip"),
            joint_angles=("theta_t1", "theta_t2"),
            tip_angle="theta_ta",
        ),
    ),
)


def load_marker_set(path: str | Path, /) -> MarkerSet:
    """Read a marker-set TOML file (format in the module docstring).

    Args:
        path: The TOML file.

    Returns:
        The validated marker set.

    Raises:
        MarkerSetError: The file is missing, not TOML, or does not describe a valid marker set; the
            message names the file and the problem.
    """
    path = Path(path)
    try:
        raw = tomllib.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise MarkerSetError(f"{path}: marker set file does not exist") from None
    except (OSError, UnicodeDecodeError, tomllib.TOMLDecodeError) as exc:
        raise MarkerSetError(f"{path}: cannot read marker set: {exc}") from None
    try:
        obj = _table(raw, "object") if "object" in raw else None
        chains_raw = raw["chains"]
        chains = tuple(
            Chain(
                name=name,
                sign=int(c["sign"]),
                markers=tuple(str(m) for m in c["markers"]),
                joint_angles=tuple(str(a) for a in c["joint_angles"]),
                tip_angle=str(c["tip_angle"]),
            )
            for name, c in chains_raw.items()
        )
        return MarkerSet(
            chains=chains,
            object_center=None if obj is None else str(obj.get("center", "object_center")),
            object_rim=None if obj is None else str(obj.get("rim", "object_rim")),
            **_import_fields(raw),
        )
    except MarkerSetError as exc:
        raise MarkerSetError(f"{path}: {exc}") from None
    except (KeyError, TypeError, ValueError, AttributeError) as exc:
        raise MarkerSetError(
            f"{path}: malformed marker set ({type(exc).__name__}: {exc}); expected [chains.<name>] "
            "tables with sign, markers, joint_angles, tip_angle and an optional [object] table"
        ) from None


_PROJECTION_KEYS = ("plane", "up_axis", "x_axis", "y_axis")
_IMPORT_KEYS = ("min_likelihood",)


def _table(raw: dict[str, Any], name: str) -> dict[str, Any]:
    value = raw.get(name, {})
    if not isinstance(value, dict):
        raise MarkerSetError(f"[{name}] must be a table, got {value!r}")
    return value


def _import_fields(raw: dict[str, Any]) -> dict[str, Any]:
    """The MarkerSet keyword arguments of the ``[aliases]``, ``[import]``, ``[projection]``
    tables (validated further by :class:`MarkerSet`)."""
    aliases = _table(raw, "aliases")
    imp = _table(raw, "import")
    proj = _table(raw, "projection")
    for name, table, keys in (("import", imp, _IMPORT_KEYS), ("projection", proj,
                                                                _PROJECTION_KEYS)):
        unknown = [k for k in table if k not in keys]
        if unknown:
            raise MarkerSetError(
                f"[{name}]: unknown key(s) {', '.join(unknown)}; valid: {', '.join(keys)}"
            )
    plane = proj.get("plane", "fit" if "x_axis" not in proj else None)
    if plane is not None and plane != "fit":
        raise MarkerSetError(
            f"[projection] plane: must be \"fit\" (or leave it out and give x_axis, y_axis), "
            f"got {plane!r}"
        )
    if plane == "fit" and ("x_axis" in proj or "y_axis" in proj):
        raise MarkerSetError('[projection]: give plane = "fit" or x_axis/y_axis, not both')
    return {
        "aliases": dict(aliases),
        "x_axis": proj.get("x_axis"),
        "y_axis": proj.get("y_axis"),
        "up_axis": proj.get("up_axis", "z"),
        "min_likelihood": imp.get("min_likelihood", 0.6),
    }
