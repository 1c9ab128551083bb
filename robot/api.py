"""Package-level entry points of ``robot``: run a plan, or one strategy, on the simulated hand.

* :func:`run_plan` - a :class:`transfer.plan.Plan` through the GGS / flow-diagram executors
  (:func:`robot.replay.replay`, ``scalegrasp replay``);
* :func:`simulate_strategy` - one named strategy (:func:`robot.simulate.simulate`,
  ``scalegrasp simulate``).

Both take the command line's options as keywords with the same defaults. MuJoCo is imported on
the first call, not with this module: when a ``video_path`` is given, the headless OpenGL backend
(``MUJOCO_GL``, default ``egl``) must be chosen before MuJoCo is imported.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import replace
from pathlib import Path
from typing import TYPE_CHECKING, Any

from robot.exceptions import InvalidCommand
from robot.strategies.base import Strategy
from transfer.column import Column
from transfer.hand import Hand
from transfer.plan import Plan

if TYPE_CHECKING:
    from robot.simulate import SimulationResult


def _prepare(video_path: str | Path | None) -> None:
    if video_path is not None:
        from robot.render import prepare_gl

        prepare_gl()  # before mujoco is imported (no effect once it is)


def _model(timestep_s: float | None) -> Any:
    from robot.model import ModelOptions

    return ModelOptions() if timestep_s is None else replace(ModelOptions(),
                                                             timestep_s=timestep_s)


def run_plan(
    plan: Plan | str | Path,
    /,
    *,
    max_sim_s: float = 60.0,
    mode: str = "auto",
    tau_norm: Sequence[float] | None = None,
    timestep_s: float | None = None,
    control_period_s: float = 0.005,
    video_path: str | Path | None = None,
) -> dict[str, Any]:
    """Execute a grasp plan on the simulated hand and judge the grasp.

    Args:
        plan: A plan (:func:`transfer.make_plan`) or the path of a plan JSON
            (``scalegrasp plan ... --out plan.json``); its hand and object make the scene.
        max_sim_s: Simulated-time limit [s] (status ``timeout`` when reached).
        mode: ``auto`` (the GGS choice, then the strategy flow diagram on the sensors if it
            fails), ``ggs`` (the GGS choice only) or ``flow`` (the flow diagram only).
        tau_norm: Override the plan's normalised torques tau_j / (m_B g l_j); None: the plan's.
        timestep_s: Integration step [s]; None: :class:`robot.model.ModelOptions`' (0.001).
        control_period_s: Controller period [s] (a multiple of the timestep).
        video_path: Also render a headless video of the run there (``.mp4``).

    Returns:
        The JSON-ready result of ``scalegrasp replay``: ``success`` (an enveloping grasp held
        after the table was lowered), ``status`` (``ok`` | ``timeout`` | ``unstable``),
        ``outcome`` (``enveloped`` | ``fingertip`` | ``dropped`` | ``on_table`` | ``unknown``),
        ``strategy`` (the last one tried), ``I_a``, ``I_b``, ``L_gap_mm``, ``lifted``, ``held``,
        ``phases``, ``attempts``, ``trace`` (the strategy decisions with their reasons),
        ``sim_time_s``, ``wall_s``, ...

    Raises:
        InvalidCommand: Not a plan, an unreadable plan file, a bad option (the message says
            which and what is valid).
        RenderError: ``video_path`` given and no headless OpenGL backend works.

    Examples:
        >>> import robot, transfer
        >>> plan = transfer.make_plan(transfer.make_column("circle", h_object_mm=20.0, mu=0.3),
        ...                           transfer.Hand.preset("thesis"))
        >>> result = robot.run_plan(plan, max_sim_s=40.0)
        >>> result["status"], result["strategy"], result["success"], result["outcome"]
        ('ok', 'dam', True, 'enveloped')
    """
    _prepare(video_path)
    from robot.replay import ReplayOptions, load_plan, replay

    if isinstance(plan, (str, Path)):
        plan = load_plan(plan)
    elif not isinstance(plan, Plan):
        raise InvalidCommand(
            f"run_plan: `plan` must be a transfer.Plan (transfer.make_plan) or the path of a plan "
            f"JSON, got {type(plan).__name__}"
        )
    options = ReplayOptions(
        max_sim_s=max_sim_s,
        mode=mode,
        tau_norm=None if tau_norm is None else tuple(float(t) for t in tau_norm),
        control_period_s=control_period_s,
        model=_model(timestep_s),
    )
    return replay(plan, options=options, video_path=video_path)


def simulate_strategy(
    column: Column,
    strategy: str | Strategy,
    /,
    *,
    hand: Hand | None = None,
    tau_norm: Sequence[float] | None = None,
    k_theta_Nm_per_rad: float | None = None,
    delta_theta_p_deg: float | None = None,
    max_sim_s: float = 20.0,
    timestep_s: float | None = None,
    control_period_s: float = 0.005,
    video_path: str | Path | None = None,
) -> SimulationResult:
    """Run one grasp strategy on the simulated hand and judge the grasp.

    Args:
        column: The object (:func:`transfer.make_column`).
        strategy: A name of :data:`robot.STRATEGY_NAMES` (``direct``, ``sliding``, ``dam``,
            ``rolling``, ``regrasping``, ``regrasping_rolling``), built for ``column`` by
            :func:`robot.make_strategy`, or a strategy object.
        hand: The hand; None: the dissertation's (``transfer.Hand.preset("thesis")``).
        tau_norm: Normalised torques tau_j / (m_B g l_j) (named strategies only; default (2, 1.5),
            for the regrasping grasps (20, 10, 10)).
        k_theta_Nm_per_rad: ``dam`` only: compliant-joint stiffness k_theta [N m/rad] (0.1).
        delta_theta_p_deg: ``dam`` only: position-joint displacement delta_theta_p [deg] (65).
        max_sim_s: Simulated-time limit [s] (status ``timeout`` when reached).
        timestep_s: Integration step [s]; None: :class:`robot.model.ModelOptions`' (0.001).
        control_period_s: Controller period [s] (a multiple of the timestep).
        video_path: Also render a headless video of the run there (``.mp4``).

    Returns:
        The :class:`robot.simulate.SimulationResult` (``success``, ``status``, ``outcome``,
        ``I_a``, ``I_b``, ``L_gap_mm``, ``phases``, ...; ``to_dict()`` for JSON). A failed grasp
        is a result, not an error: ``outcome`` says how it ended (e.g. ``fingertip``: the object
        stayed on the fingertips).

    Raises:
        InvalidCommand: Unknown strategy name, a parameter the strategy does not take, options
            given with a strategy object, or a bad option.
        RenderError: ``video_path`` given and no headless OpenGL backend works.

    Examples:
        >>> import robot, transfer
        >>> column = transfer.make_column("circle", h_object_mm=32.0, mu=0.7)
        >>> result = robot.simulate_strategy(column, "rolling", max_sim_s=20.0)
        >>> result.status, result.success, result.outcome
        ('ok', True, 'enveloped')
    """
    _prepare(video_path)
    from robot.simulate import SimOptions, simulate
    from robot.strategies.registry import STRATEGY_NAMES, make_strategy

    if not isinstance(column, Column):
        raise InvalidCommand(f"simulate_strategy: `column` must be a transfer.Column "
                             f"(transfer.make_column), got {type(column).__name__}")
    if isinstance(strategy, str):
        strategy = make_strategy(strategy, column, tau_norm=tau_norm,
                                 k_theta_Nm_per_rad=k_theta_Nm_per_rad,
                                 delta_theta_p_deg=delta_theta_p_deg)
    elif not isinstance(strategy, Strategy):
        raise InvalidCommand(f"simulate_strategy: `strategy` must be a name "
                             f"({', '.join(STRATEGY_NAMES)}) or a robot strategy object, got "
                             f"{type(strategy).__name__}")
    elif not (tau_norm is None and k_theta_Nm_per_rad is None and delta_theta_p_deg is None):
        raise InvalidCommand("simulate_strategy: tau_norm / k_theta_Nm_per_rad / "
                             "delta_theta_p_deg apply to a strategy given by name; a strategy "
                             "object carries its own parameters")
    options = SimOptions(max_sim_s=max_sim_s, control_period_s=control_period_s,
                         model=_model(timestep_s))
    return simulate(Hand.preset("thesis") if hand is None else hand, column, strategy,
                    options=options, video_path=video_path)
