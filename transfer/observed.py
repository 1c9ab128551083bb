"""A robot strategy derived from human observation (dissertation Sec. 2.2-2.3, ch. 3, Sec. 4.3).

:class:`ObservedStrategy` holds what the human study says about the robot's strategy choice, in a
hand-agnostic form, and replaces the thesis defaults in :func:`transfer.guideline.guideline_group`,
:func:`transfer.ggs.ggs_plan` and :func:`transfer.plan.make_plan` (``observed=...``):

* guide-line-map boundaries in normalised size ``d`` (read as d_h for humans and d_robot for the
  robot, as Sec. 2.3 carries Fig. 2.3's ``d_h = 1.0`` over to Fig. 2.11's ``d_robot = 1.0``):
  ``direct_min_d`` (group A at and above it; thesis 1.0) and ``regrasp_max_d`` (regrasping dominant
  below it; thesis 0.5). The robot's group-C boundary is by default the robot-specific
  ``pi D_tip / L_r`` (the fingertip cannot get under a smaller object, Sec. 2.3.3/2.4), which
  humans do not show; ``regrasp_boundary = "observed"`` uses ``regrasp_max_d`` instead;
* ``friction_split``: whether group B/C split by friction (B1/B2, C1/C2); the split itself stays the
  physical ``alpha < theta_btm`` test, the observation only confirms that friction decides it;
* the SPCM ``delta_theta_p`` ramp (Sec. 4.3: 15 -> 80 deg): start ``theta_p_start_deg``, amplitude
  ``delta_theta_p_deg`` (None: chosen from the lift map, the default) and ``ramp_duration_s``
  (None: the planner's rate). ``k_theta`` is not observable in humans: the planner chooses it from
  the lift map of the target object at the observed ``delta_theta_p``;
* ``adjustment_shapes``: shapes for which the initial adjustment motion was observed (Sec. 2.2.3).
  They are added to the shapes whose section needs it (beta group (c), Sec. 2.3.5); an observation
  never removes a geometrically necessary adjustment (a push cannot lift such a section).

``sources`` says for each field whether it was "observed" or kept at the "default"; ``evidence``
holds the counts and statistics behind it (JSON-ready), ``notes`` the human-readable reasons.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field, fields
from typing import Any

from transfer.column import SHAPE_ALIASES, SHAPE_NAMES, SHAPES
from transfer.exceptions import InvalidParameter
from transfer.hand import Hand

OBSERVED_VERSION = 1
SOURCES: tuple[str, ...] = ("observed", "default")
REGRASP_BOUNDARIES: tuple[str, ...] = ("robot_tip", "observed")
STRATEGY_FIELDS: tuple[str, ...] = (
    "direct_min_d",
    "regrasp_max_d",
    "regrasp_boundary",
    "friction_split",
    "theta_p_start_deg",
    "delta_theta_p_deg",
    "ramp_duration_s",
    "adjustment_shapes",
)
"""The fields that change a plan (``sources`` has one entry for each)."""

DEFAULT_DIRECT_MIN_D = 1.0
DEFAULT_REGRASP_MAX_D = 0.5
DEFAULT_THETA_P_START_DEG = 15.0

def canonical_shape(shape: str, /) -> str:
    """Shape name used for comparisons (``transfer.column.SHAPE_ALIASES``: "square" and
    "rectangle" are one, a square section); a name outside the vocabulary (a section's
    ``polygon5``) is returned unchanged."""
    return SHAPE_ALIASES.get(shape, shape)


def _finite(name: str, v: Any, lo: float, hi: float, *, lo_open: bool = True) -> None:
    ok = isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)
    ok = ok and (v > lo if lo_open else v >= lo) and v <= hi
    if not ok:
        br = "(" if lo_open else "["
        raise InvalidParameter(f"observed strategy `{name}` must be in {br}{lo}, {hi}], got {v!r}")


@dataclass(frozen=True)
class ObservedStrategy:
    """Robot strategy parameters read from human observation (see the module docstring).

    Attributes:
        direct_min_d: Normalised size at and above which the direct grasp is used (group A) [-].
        regrasp_max_d: Normalised size below which humans mostly regrasp [-].
        regrasp_boundary: Group-C boundary of the robot: "robot_tip" (pi D_tip / L_r, default)
            or "observed" (``regrasp_max_d``).
        friction_split: Split groups B and C by friction (B1/B2, C1/C2); False: always B1/C1.
        theta_p_start_deg: Position-controlled joint angle where the SPCM ramp starts [deg].
        delta_theta_p_deg: SPCM ramp amplitude [deg]; None: chosen from the lift map.
        ramp_duration_s: Duration of the ramp [s]; None: the planner's ramp rate.
        adjustment_shapes: Shapes that get the initial adjustment motion in addition to the
            beta-group-(c) ones (sorted, canonical names).
        sources: Field name -> "observed" or "default", for every name in STRATEGY_FIELDS.
        evidence: JSON-ready counts and statistics per topic.
        notes: Human-readable reasons (what was observed, what was kept and why).
        version: Schema version (OBSERVED_VERSION).
    """

    direct_min_d: float = DEFAULT_DIRECT_MIN_D
    regrasp_max_d: float = DEFAULT_REGRASP_MAX_D
    regrasp_boundary: str = "robot_tip"
    friction_split: bool = True
    theta_p_start_deg: float = DEFAULT_THETA_P_START_DEG
    delta_theta_p_deg: float | None = None
    ramp_duration_s: float | None = None
    adjustment_shapes: tuple[str, ...] = ()
    sources: dict[str, str] = field(default_factory=dict)
    evidence: dict[str, Any] = field(default_factory=dict)
    notes: tuple[str, ...] = ()
    version: int = OBSERVED_VERSION

    def __post_init__(self) -> None:
        if self.version != OBSERVED_VERSION:
            raise InvalidParameter(
                f"observed strategy version {self.version!r} is not supported "
                f"(expected {OBSERVED_VERSION})"
            )
        _finite("direct_min_d", self.direct_min_d, 0.0, 10.0)
        _finite("regrasp_max_d", self.regrasp_max_d, 0.0, 10.0)
        if self.regrasp_max_d >= self.direct_min_d:
            raise InvalidParameter(
                f"observed strategy `regrasp_max_d` ({self.regrasp_max_d!r}) must be below "
                f"`direct_min_d` ({self.direct_min_d!r})"
            )
        if self.regrasp_boundary not in REGRASP_BOUNDARIES:
            raise InvalidParameter(f"observed strategy `regrasp_boundary` must be one of "
                                   f"{REGRASP_BOUNDARIES}, got {self.regrasp_boundary!r}")
        if not isinstance(self.friction_split, bool):
            raise InvalidParameter(f"observed strategy `friction_split` must be true or false, "
                                   f"got {self.friction_split!r}")
        _finite("theta_p_start_deg", self.theta_p_start_deg, 0.0, 90.0, lo_open=False)
        if self.delta_theta_p_deg is not None:
            _finite("delta_theta_p_deg", self.delta_theta_p_deg, 0.0, 90.0)
        if self.ramp_duration_s is not None:
            _finite("ramp_duration_s", self.ramp_duration_s, 0.0, 600.0)
        shapes = self.adjustment_shapes
        if not isinstance(shapes, tuple) or any(s not in SHAPE_NAMES for s in shapes):
            raise InvalidParameter(f"observed strategy `adjustment_shapes` must be shapes among "
                                   f"{SHAPES} (or an alias: {dict(SHAPE_ALIASES)}), "
                                   f"got {shapes!r}")
        object.__setattr__(self, "adjustment_shapes",
                           tuple(sorted({canonical_shape(s) for s in shapes})))
        src = {k: "default" for k in STRATEGY_FIELDS} | dict(self.sources)
        bad = {k: v for k, v in src.items() if k not in STRATEGY_FIELDS or v not in SOURCES}
        if bad:
            raise InvalidParameter(f"observed strategy `sources` must map fields of "
                                   f"{STRATEGY_FIELDS} to one of {SOURCES}, got {bad}")
        object.__setattr__(self, "sources", src)
        if not isinstance(self.evidence, dict):
            raise InvalidParameter("observed strategy `evidence` must be a mapping")
        object.__setattr__(self, "notes", tuple(str(n) for n in self.notes))

    # ------------------------------------------------------------------ derived values
    @classmethod
    def defaults(cls) -> ObservedStrategy:
        """The thesis defaults (planning with it equals planning without ``observed``)."""
        return cls()

    def c_boundary_d(self, hand: Hand, /) -> float:
        """Group-C boundary of ``hand`` [-]: pi D_tip / L_r or ``regrasp_max_d``."""
        if self.regrasp_boundary == "observed":
            return float(self.regrasp_max_d)
        return float(math.pi * hand.d_tip_mm / hand.l_r_mm)

    def ramp_rate_deg_per_s(self, default_deg_per_s: float, /) -> float:
        """Ramp speed [deg/s]: amplitude / duration when both are set, else the default."""
        if self.delta_theta_p_deg is not None and self.ramp_duration_s is not None:
            return float(self.delta_theta_p_deg / self.ramp_duration_s)
        return float(default_deg_per_s)

    @property
    def theta_p_end_deg(self) -> float | None:
        """Where the ramp ends [deg] (None when the amplitude comes from the lift map)."""
        if self.delta_theta_p_deg is None:
            return None
        return float(self.theta_p_start_deg + self.delta_theta_p_deg)

    def uses_adjustment(self, shape: str, /) -> bool:
        """True when the initial adjustment was observed (and adopted) for ``shape``."""
        return canonical_shape(shape) in self.adjustment_shapes

    def changed(self) -> dict[str, tuple[Any, Any]]:
        """Fields whose value differs from the thesis default: name -> (default, value)."""
        d = ObservedStrategy()
        return {k: (getattr(d, k), getattr(self, k)) for k in STRATEGY_FIELDS
                if getattr(d, k) != getattr(self, k)}

    # ------------------------------------------------------------------ JSON
    def to_dict(self) -> dict[str, Any]:
        out: dict[str, Any] = {"version": self.version}
        for f in fields(self):
            if f.name == "version":
                continue
            v = getattr(self, f.name)
            out[f.name] = list(v) if isinstance(v, tuple) else v
        return out

    def to_json(self) -> str:
        return json.dumps(self.to_dict(), indent=2, allow_nan=False)

    @classmethod
    def from_dict(cls, d: dict[str, Any], /) -> ObservedStrategy:
        """Build from :meth:`to_dict` output.

        Raises:
            InvalidParameter: not a mapping, unknown keys, a missing version or bad values.
        """
        if not isinstance(d, dict):
            raise InvalidParameter(f"observed strategy must be a JSON object, got "
                                   f"{type(d).__name__}")
        names = {f.name for f in fields(cls)}
        unknown = sorted(set(d) - names)
        if unknown:
            raise InvalidParameter(f"observed strategy has unknown keys {unknown}; valid keys: "
                                   f"{sorted(names)}")
        if "version" not in d:
            raise InvalidParameter("observed strategy has no `version`")
        kw = dict(d)
        for k in ("adjustment_shapes", "notes"):
            if k in kw:
                if not isinstance(kw[k], list):
                    raise InvalidParameter(f"observed strategy `{k}` must be a list, "
                                           f"got {kw[k]!r}")
                kw[k] = tuple(kw[k])
        for k in ("sources", "evidence"):
            if k in kw and not isinstance(kw[k], dict):
                raise InvalidParameter(f"observed strategy `{k}` must be an object, "
                                       f"got {kw[k]!r}")
        return cls(**kw)

    @classmethod
    def from_json(cls, text: str, /) -> ObservedStrategy:
        try:
            data = json.loads(text)
        except json.JSONDecodeError as exc:
            raise InvalidParameter(f"observed strategy JSON is invalid: {exc}") from None
        return cls.from_dict(data)
