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
"""

from __future__ import annotations

import tomllib
from dataclasses import dataclass
from pathlib import Path

from humanobs.exceptions import MarkerSetError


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
        object_center: Name of the marker at the centre of the object's end face.
        object_rim: Name of the marker near the edge of the end face (gives theta_B).
    """

    chains: tuple[Chain, ...]
    object_center: str = "object_center"
    object_rim: str = "object_rim"

    def __post_init__(self) -> None:
        if not self.chains:
            raise MarkerSetError("a marker set needs at least one chain")
        names = [c.name for c in self.chains]
        if len(set(names)) != len(names):
            raise MarkerSetError(f"repeated chain name in {names}")
        if self.object_center == self.object_rim:
            raise MarkerSetError("object center and rim markers must differ")
        chain_markers = {m for c in self.chains for m in c.markers}
        for m in (self.object_center, self.object_rim):
            if m in chain_markers:
                raise MarkerSetError(f"object marker {m!r} is also a chain marker")
        columns = [a for c in self.chains for a in (*c.joint_angles, c.tip_angle)]
        if len(set(columns)) != len(columns):
            raise MarkerSetError(f"repeated angle column name in {columns}")

    @property
    def names(self) -> tuple[str, ...]:
        """All marker names in a fixed order: chain markers (first occurrence) then object
        markers."""
        out: list[str] = []
        for c in self.chains:
            out.extend(m for m in c.markers if m not in out)
        out.extend([self.object_center, self.object_rim])
        return tuple(out)

    @property
    def angle_columns(self) -> tuple[str, ...]:
        """Angle column names in output order: joint angles of each chain, then tip angles."""
        joints = [a for c in self.chains for a in c.joint_angles]
        tips = [c.tip_angle for c in self.chains]
        return tuple(joints + tips)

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
        obj = raw.get("object", {})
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
            object_center=str(obj.get("center", "object_center")),
            object_rim=str(obj.get("rim", "object_rim")),
        )
    except MarkerSetError as exc:
        raise MarkerSetError(f"{path}: {exc}") from None
    except (KeyError, TypeError, ValueError, AttributeError) as exc:
        raise MarkerSetError(
            f"{path}: malformed marker set ({type(exc).__name__}: {exc}); expected [chains.<name>] "
            "tables with sign, markers, joint_angles, tip_angle and an optional [object] table"
        ) from None
