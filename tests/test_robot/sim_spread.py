"""Test-side helper: run one objects-sweep cell under small perturbations of the scene.

Contact-rich grasps are chaotic: a MuJoCo release (4.1.0 -> 4.2.0 moved several runs), a 0.5 mm
shift of the object or a 2 % change of its mass can send one run down another branch (a stall
on one fingertip, a lift during the wrong phase). A test that asserts one exact trajectory
then fails on a release nobody chose. Tests that protect a *behaviour* of
a strategy therefore run the same cell a few times, perturbed by less than anything the
thesis' experiments could control, and assert on the distribution (e.g. "at least 4 of 5").

The perturbation is applied on the test side only: the object's free joint is shifted in x
before the first step (strategies never read the object's pose) and the mass is scaled in the
:class:`~transfer.Column`.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import mujoco

from robot.mujoco_hand import MujocoHand
from robot.simulate import SimOptions, SimulationResult, run_strategy
from robot.strategies.base import Strategy
from robot.sweeps.objects import SURFACE_MU, cell_strategy
from transfer import Column, Hand, section_from_height

HAND = Hand.thesis()


@dataclass(frozen=True)
class Perturbation:
    """A small change of the scene.

    Attributes:
        dx_mm: Shift of the object's start position along x (across the fingers) [mm].
        mass_scale: Factor on the object's mass [-].
    """

    dx_mm: float = 0.0
    mass_scale: float = 1.0


NOMINAL = Perturbation()
# The nominal scene, the object 0.5 mm to either side, and its mass +-2 %.
FIVE: tuple[Perturbation, ...] = (
    NOMINAL,
    Perturbation(dx_mm=0.5),
    Perturbation(dx_mm=-0.5),
    Perturbation(mass_scale=1.02),
    Perturbation(mass_scale=0.98),
)


def column(shape: str, h_mm: float, surface: str, *, mass_kg: float = 0.04) -> Column:
    """The objects sweep's column (mu of the surface, 40 g by default)."""
    return Column.from_mu(section_from_height(shape, h_mm), SURFACE_MU[surface], mass_kg=mass_kg,
                          surface=surface)


def driver(col: Column, p: Perturbation = NOMINAL, *, max_sim_s: float = 40.0) -> MujocoHand:
    """A :class:`MujocoHand` as the objects sweep builds it, with the object shifted by p.dx_mm.

    Only the position is changed (``p.mass_scale`` must already be in ``col``).
    """
    opt = SimOptions(max_sim_s=max_sim_s)
    d = MujocoHand(HAND, col, options=opt.model, control_period_s=opt.control_period_s,
                   position_kp_Nm_per_rad=opt.position_kp_Nm_per_rad,
                   time_limit_s=opt.max_sim_s)
    if p.dx_mm:
        jid = mujoco.mj_name2id(d.model, mujoco.mjtObj.mjOBJ_JOINT, "object")
        d.data.qpos[d.model.jnt_qposadr[jid]] += p.dx_mm * 1e-3
        mujoco.mj_forward(d.model, d.data)
    return d


def run_cell(
    shape: str,
    h_mm: float,
    surface: str,
    strategy: str,
    p: Perturbation = NOMINAL,
    *,
    modify: Callable[[Strategy], Strategy] | None = None,
    mass_kg: float = 0.04,
) -> SimulationResult:
    """Run the objects sweep's cell (plan parameters) for ``strategy`` (``dam`` | ``ggs``).

    Args:
        shape, h_mm, surface: The object (``surface``: ``paper`` | ``rubber``).
        strategy: ``dam`` | ``ggs``.
        p: The perturbation.
        modify: Applied to the cell's strategy before the run (e.g. switch a feature off).
        mass_kg: Nominal mass [kg] (scaled by ``p.mass_scale``).
    """
    col = column(shape, h_mm, surface, mass_kg=mass_kg * p.mass_scale)
    _, strat, _ = cell_strategy(col, HAND, strategy)
    if modify is not None:
        strat = modify(strat)
    return run_strategy(driver(col, p), strat)


def run_spread(
    shape: str,
    h_mm: float,
    surface: str,
    strategy: str,
    perturbations: Sequence[Perturbation] = FIVE,
    **kwargs: object,
) -> list[SimulationResult]:
    """:func:`run_cell` once per perturbation (in order)."""
    return [run_cell(shape, h_mm, surface, strategy, p, **kwargs)  # type: ignore[arg-type]
            for p in perturbations]


def describe(results: Sequence[SimulationResult]) -> str:
    """One line per run for assertion messages: success, outcome, I_a, I_b, lifted_in."""
    return "; ".join(
        f"{r.success}/{r.outcome} I_a={r.I_a:.3f} I_b={r.I_b:.3f} lifted_in={'+'.join(r.lifted_in)}"
        for r in results
    )
