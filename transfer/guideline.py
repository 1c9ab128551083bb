"""The guide-line map for choosing a strategy (dissertation Sec. 2.3.3-2.3.5, Fig. 2.11, Table 2.1).

Size groups (with ``b = pi * D_tip / L_r``, the size below which a fingertip cannot get under the
object):

=====  ==========================================  ============================================
group  condition                                   strategy (Table 2.1)
=====  ==========================================  ============================================
A      ``1.0 <= d_robot``                          direct grasp
B1     ``b <= d_robot < 1.0``, ``alpha < theta``   sliding based grasp
B2     ``b <= d_robot < 1.0``, ``theta <= alpha``  rolling based grasp
C1     ``d_robot < b``, ``alpha < theta``          regrasping based grasp
C2     ``d_robot < b``, ``theta <= alpha``         regrasping based grasp with rolling motion
D1     beta group (a) or (b) (circle, hexagon)     without rotating motion
D2     beta group (c) (triangle, rectangle)        with rotating motion (initial adjustment)
=====  ==========================================  ============================================

``theta`` is theta_btm (Fig. 2.12) for D1 objects. A D2 object has ``theta_btm <= 0`` in its resting
pose, so a push never slides it up before the initial adjustment motion; after it (Sec. 2.3.5: "we
apply the same grasping mode as those taken for cylindrical objects") the fingertip pushes the
tilted resting face, and ``theta`` is that face's normal angle
(:func:`transfer.geometry.theta_btm_after_adjustment_deg`). In group C (an object smaller than the
fingertip) a fingertip resting on the table touches the object above its centre, so theta_btm < 0
for every size; the regrasping-based grasps insert the fingertips under the lifted object (Fig.
2.18(e)), and ``theta`` is the angle seen by a fingertip whose centre is level with the object's
bottom (:func:`transfer.geometry.theta_btm_inserted_deg`). These choices are ours: the dissertation
draws every shape in both panels of Fig. 2.11 without saying which angle decides the panel.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

from transfer import geometry as geo
from transfer.column import Column
from transfer.exceptions import InvalidParameter
from transfer.hand import Hand

if TYPE_CHECKING:
    from transfer.observed import ObservedStrategy

SIZE_GROUPS: tuple[str, ...] = ("A", "B1", "B2", "C1", "C2")
SHAPE_GROUPS: tuple[str, ...] = ("D1", "D2")

GROUP_STRATEGIES: dict[str, str] = {
    "A": "Direct grasp",
    "B1": "Sliding based grasp",
    "B2": "Rolling based grasp",
    "C1": "Regrasping based grasp",
    "C2": "Regrasping based grasp with Rolling motion",
    "D1": "Without Rotating motion",
    "D2": "With Rotating motion",
}
"""Table 2.1."""

_BASE_STRATEGY = {
    "A": "direct",
    "B1": "sliding",
    "B2": "rolling",
    "C1": "regrasping",
    "C2": "regrasping_rolling",
}
_WITH_ROTATION = {
    "direct": "direct_rotating",
    "sliding": "sliding_rotating",
    "regrasping": "regrasping_rotating",
}


def size_group(
    d_robot: float, d_tip_boundary: float, friction_small: bool, /, *, direct_min_d: float = 1.0
) -> str:
    """A, B1, B2, C1 or C2 from the normalised size and the friction class (Fig. 2.11).

    ``direct_min_d`` is the group-A boundary (1.0 in the thesis; an observed one replaces it).
    """
    if d_robot >= direct_min_d:
        return "A"
    if d_robot >= d_tip_boundary:
        return "B1" if friction_small else "B2"
    return "C1" if friction_small else "C2"


def group_strategy(size: str, shape: str, /) -> str:
    """Strategy id of the flow diagram (:data:`transfer.flow.STRATEGIES`) for a map group.

    D2 adds the rotating motion where Fig. 2.21 has that variant (direct, sliding, regrasping);
    rolling-based strategies have none in Fig. 2.21 and keep their name.
    """
    base = _BASE_STRATEGY[size]
    return _WITH_ROTATION.get(base, base) if shape == "D2" else base


@dataclass(frozen=True)
class GuidelineGroup:
    """Where an object falls on the guide-line map, with the numbers that put it there.

    Attributes:
        size_group: "A", "B1", "B2", "C1" or "C2".
        shape_group: "D1" or "D2".
        d_robot: L_o / L_r.
        d_tip_boundary: pi * D_tip / L_r.
        alpha_deg: Friction angle [deg].
        theta_btm_deg: theta_btm in the resting pose [deg] (Fig. 2.12).
        theta_decisive_deg: The angle compared with alpha [deg] (theta_btm for D1, after the
            initial adjustment for D2); ``None`` when no fingertip gap can be made.
        friction_small: ``alpha < theta_decisive``.
        beta_deg: (beta_1, beta_2) [deg] (Fig. 2.22).
        beta_group: "a", "b" or "c".
        strategy: Flow-diagram strategy id (e.g. "sliding_rotating").
        reason: Human-readable explanation with the numbers.
    """

    size_group: str
    shape_group: str
    d_robot: float
    d_tip_boundary: float
    alpha_deg: float
    theta_btm_deg: float
    theta_decisive_deg: float | None
    friction_small: bool
    beta_deg: tuple[float, float]
    beta_group: str
    strategy: str
    reason: str

    def __post_init__(self) -> None:
        if self.size_group not in SIZE_GROUPS:
            raise ValueError(f"size_group must be one of {SIZE_GROUPS}, got {self.size_group!r}")
        if self.shape_group not in SHAPE_GROUPS:
            raise ValueError(f"shape_group must be one of {SHAPE_GROUPS}, got {self.shape_group!r}")

    @property
    def label(self) -> str:
        """E.g. ``"B1/D2"``."""
        return f"{self.size_group}/{self.shape_group}"

    @property
    def description(self) -> str:
        """Table 2.1 names, e.g. ``"Sliding based grasp, With Rotating motion"``."""
        return f"{GROUP_STRATEGIES[self.size_group]}, {GROUP_STRATEGIES[self.shape_group]}"

    def to_dict(self) -> dict[str, object]:
        return {
            "size_group": self.size_group,
            "shape_group": self.shape_group,
            "d_robot": self.d_robot,
            "d_tip_boundary": self.d_tip_boundary,
            "alpha_deg": self.alpha_deg,
            "theta_btm_deg": self.theta_btm_deg,
            "theta_decisive_deg": self.theta_decisive_deg,
            "friction_small": self.friction_small,
            "beta_deg": list(self.beta_deg),
            "beta_group": self.beta_group,
            "strategy": self.strategy,
            "reason": self.reason,
        }

    @classmethod
    def from_dict(cls, d: dict[str, object]) -> GuidelineGroup:
        kw = dict(d)
        kw["beta_deg"] = tuple(kw["beta_deg"])  # type: ignore[arg-type]
        return cls(**kw)  # type: ignore[arg-type]


def _boundaries(hand: Hand, observed: ObservedStrategy | None) -> tuple[float, float]:
    """(group-C boundary, group-A boundary) [-]: the thesis ones, or the observed strategy's."""
    if observed is None:
        return geo.d_tip_boundary(hand), 1.0
    b, a = observed.c_boundary_d(hand), float(observed.direct_min_d)
    if not b < a:
        raise InvalidParameter(
            f"observed strategy: the group-C boundary {b:.3f} ({observed.regrasp_boundary}) is not "
            f"below the direct-grasp boundary direct_min_d = {a:.3f} for hand {hand.name!r}"
        )
    return b, a


def _fmt_a(a: float) -> str:
    return "1.0" if a == 1.0 else f"{a:.3f}"


def guideline_group(
    column: Column, hand: Hand, /, *, observed: ObservedStrategy | None = None
) -> GuidelineGroup:
    """The guide-line-map group of ``column`` for ``hand`` (Fig. 2.11, Table 2.1).

    Args:
        column: The object.
        hand: The hand.
        observed: A strategy derived from human observation
            (:class:`transfer.observed.ObservedStrategy`): its group-A boundary, group-C boundary,
            friction split and initial-adjustment shapes replace the thesis ones. None: the thesis
            map. ``d_tip_boundary`` of the result is the group-C boundary actually used.

    Raises:
        InvalidParameter: the observed group-C boundary is not below its group-A boundary.
    """
    sec = column.section
    d = geo.d_robot(column.circumference_mm, hand.l_r_mm)
    b, a_bound = _boundaries(hand, observed)
    theta = geo.theta_btm_deg(sec, hand.d_tip_mm)
    beta = geo.section_beta_angles_deg(sec)
    bgroup = geo.beta_group(beta)
    shape = "D2" if bgroup == "c" else "D1"
    observed_adjust = (
        observed is not None and shape == "D1" and observed.uses_adjustment(column.shape)
        and geo.theta_btm_after_adjustment_deg(sec, hand.d_tip_mm) is not None
    )
    if observed_adjust:
        shape = "D2"
    small_size = geo.d_robot(column.circumference_mm, hand.l_r_mm) < b
    if shape == "D1" and small_size:
        decisive: float | None = geo.theta_btm_inserted_deg(sec, hand.d_tip_mm)
        why_theta = f"theta_btm = {theta:.1f} deg at rest, {decisive:.1f} deg for an inserted tip"
    elif shape == "D1":
        decisive = theta
        why_theta = f"theta_btm = {theta:.1f} deg"
    else:
        decisive = geo.theta_btm_after_adjustment_deg(sec, hand.d_tip_mm)
        why_theta = (
            f"theta_btm = {theta:.1f} deg at rest; "
            + (
                f"{decisive:.1f} deg after the initial adjustment"
                if decisive is not None
                else "no fingertip gap can be made (resting face <= D_tip)"
            )
        )
    small = decisive is not None and column.alpha_deg < decisive
    split = observed is None or observed.friction_split
    size = size_group(d, b, small if split else True, direct_min_d=a_bound)
    strategy = group_strategy(size, shape)
    b_name = ("pi D_tip / L_r" if observed is None or observed.regrasp_boundary == "robot_tip"
              else "observed regrasp_max_d")
    a_txt = _fmt_a(a_bound)
    if size == "A":
        why_size = f"d_robot = {d:.3f} >= {a_txt}"
    elif size.startswith("B"):
        why_size = f"{b_name} = {b:.3f} <= d_robot = {d:.3f} < {a_txt}"
    else:
        why_size = f"d_robot = {d:.3f} < {b_name} = {b:.3f}"
    why_fric = (
        f"alpha = {column.alpha_deg:.1f} deg {'<' if small else '>='} theta ({why_theta}): "
        f"{'small' if small else 'large'} friction"
    )
    if not split:
        why_fric += " (observed strategy: no friction split, easier strategy first)"
    why_shape = (
        f"beta = ({beta[0]:.0f}, {beta[1]:.0f}) deg, group ({bgroup}): "
        f"{'initial adjustment (rotating) motion needed' if shape == 'D2' else 'no rotation'}"
    )
    if observed_adjust:
        why_shape += f" (initial adjustment observed in humans for {column.shape})"
    reason = f"{size}/{shape}: {why_size}; {why_fric}; {why_shape} -> {strategy}"
    return GuidelineGroup(
        size_group=size,
        shape_group=shape,
        d_robot=d,
        d_tip_boundary=b,
        alpha_deg=column.alpha_deg,
        theta_btm_deg=theta,
        theta_decisive_deg=decisive,
        friction_small=small,
        beta_deg=beta,
        beta_group=bgroup,
        strategy=strategy,
        reason=reason,
    )


MAP_SHAPES: tuple[str, ...] = ("triangle", "rectangle", "hexagon", "circle")
"""Rows of Fig. 2.11 (bottom to top)."""


def map_regions(
    hand: Hand, /, *, d_max: float = 3.0, observed: ObservedStrategy | None = None
) -> list[dict[str, object]]:
    """The regions of both panels of Fig. 2.11 as table rows.

    Each row: panel ("small friction" / "large friction"), shape, shape_group, size_group, label,
    strategy, d_robot_min, d_robot_max. The shape group comes from the shape's beta group (it does
    not depend on the size); the size boundaries are ``pi D_tip / L_r`` and 1.0, or those of
    ``observed`` (its shapes with an observed initial adjustment are D2, its friction split).
    """
    from transfer.column import section_from_height

    b, a_bound = _boundaries(hand, observed)
    split = observed is None or observed.friction_split
    rows: list[dict[str, object]] = []
    for small, panel in ((True, "small friction (alpha < theta_btm)"),
                         (False, "large friction (theta_btm <= alpha)")):
        for shape in MAP_SHAPES:
            sec = section_from_height(shape, 20.0)
            sgroup = "D2" if geo.beta_group(geo.section_beta_angles_deg(sec)) == "c" else "D1"
            if (observed is not None and observed.uses_adjustment(shape)
                    and geo.theta_btm_after_adjustment_deg(sec, hand.d_tip_mm) is not None):
                sgroup = "D2"
            for lo, hi, d_probe in ((0.0, b, b / 2), (b, a_bound, (b + a_bound) / 2),
                                    (a_bound, d_max, a_bound + 0.5)):
                size = size_group(d_probe, b, small or not split, direct_min_d=a_bound)
                rows.append(
                    {
                        "panel": panel,
                        "friction_small": small,
                        "shape": shape,
                        "shape_group": sgroup,
                        "size_group": size,
                        "label": f"{size}/{sgroup}",
                        "strategy": group_strategy(size, sgroup),
                        "d_robot_min": lo,
                        "d_robot_max": hi,
                    }
                )
    return rows
