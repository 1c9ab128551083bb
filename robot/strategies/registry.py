"""Build a strategy by name from the few parameters the CLI and sweeps vary."""

from __future__ import annotations

from collections.abc import Sequence

from robot.exceptions import InvalidCommand
from robot.strategies.approach import ApproachParams
from robot.strategies.base import Strategy
from robot.strategies.dam import DamGrasp
from robot.strategies.direct import DirectGrasp
from robot.strategies.regrasping import RegraspingGrasp
from robot.strategies.rolling import RollingGrasp
from robot.strategies.sliding import SlidingGrasp
from transfer.column import Column

STRATEGY_NAMES: tuple[str, ...] = (
    "direct", "sliding", "dam", "rolling", "regrasping", "regrasping_rolling",
)


def make_strategy(
    name: str,
    column: Column,
    /,
    *,
    tau_norm: Sequence[float] | None = None,
    k_theta_Nm_per_rad: float | None = None,
    delta_theta_p_deg: float | None = None,
    mass_kg: float | None = None,
) -> Strategy:
    """A strategy for ``column`` (the planner knows H_object and the mass, as the thesis' robot
    does).

    Args:
        name: One of :data:`STRATEGY_NAMES`.
        column: The object (its height sets the approach; its mass the torque normalisation unless
            ``mass_kg`` is given).
        tau_norm: Normalised torques (tau_1/(m_B g l_1), tau_2/(m_B g l_2)[, ...]); default (2,
            1.5), for the regrasping grasps the plan's (20, 10, 10) (the object hangs from the
            hooking fingers and must be drawn up to the palm).
        k_theta_Nm_per_rad: DAM only: k_theta [N m/rad] (default 0.1).
        delta_theta_p_deg: DAM only: delta_theta_p [deg] (default 65: 15 -> 80 deg).
        mass_kg: Mass used for the normalisation [kg]; default ``column.mass_kg``.

    Raises:
        InvalidCommand: unknown name, or a parameter that the strategy does not take / is invalid.
    """
    if name not in STRATEGY_NAMES:
        raise InvalidCommand(f"unknown strategy {name!r}; valid: {', '.join(STRATEGY_NAMES)}")
    if name != "dam" and (k_theta_Nm_per_rad is not None or delta_theta_p_deg is not None):
        raise InvalidCommand(
            f"k_theta / delta_theta_p apply to the 'dam' strategy only, not {name!r}"
        )
    m = column.mass_kg if mass_kg is None else mass_kg
    if tau_norm is not None:
        tn = tuple(float(t) for t in tau_norm)
    else:
        tn = (20.0, 10.0, 10.0) if name.startswith("regrasping") else (2.0, 1.5)
    if name == "direct":
        return DirectGrasp(tau_norm=tn, mass_kg=m)
    ap = ApproachParams(h_object_mm=column.h_object_mm)
    if name == "sliding":
        return SlidingGrasp(ap, tau_norm=tn, mass_kg=m)
    if name == "rolling":
        return RollingGrasp(ap, tau_norm=tn, mass_kg=m)
    if name.startswith("regrasping"):
        return RegraspingGrasp(ap, rolling=name == "regrasping_rolling", tau_norm=tn, mass_kg=m)
    kw: dict[str, float] = {}
    if k_theta_Nm_per_rad is not None:
        kw["k_theta_Nm_per_rad"] = k_theta_Nm_per_rad
    if delta_theta_p_deg is not None:
        kw["delta_theta_p_deg"] = delta_theta_p_deg
    return DamGrasp(ap, tau_norm=tn, mass_kg=m, **kw)
