"""robot: a hand that executes grasp strategies (dissertation chapters 2, 4, 5).

``HandDriver`` is the interface every strategy talks to; ``MujocoHand`` implements it on a MuJoCo
scene generated from ``transfer``'s ``Hand`` and ``Column``. ``robot`` imports ``transfer``'s
types only.

Main entry points:

* :func:`run_plan` - execute a ``transfer.Plan`` (GGS choice, then the strategy flow diagram) and
  judge the grasp (``scalegrasp replay``); :func:`load_plan` reads a plan JSON.
* :func:`simulate_strategy` - one named strategy (:data:`STRATEGY_NAMES`) on an object
  (``scalegrasp simulate``); :func:`make_strategy` builds one, :class:`SimulationResult` is what
  comes back.
* :class:`MujocoHand`, :func:`build_mjcf` - the simulated hand and its scene; :func:`judge` - the
  success judgement; :func:`torque_map`, :func:`spcm_map`, :func:`objects_sweep` - the sweeps.

The modules :mod:`robot.simulate` and :mod:`robot.replay` keep their names (``import
robot.simulate``, ``from robot.replay import replay``); ``robot.simulate`` and ``robot.replay``
are always those modules, the package-level functions are :func:`simulate_strategy` and
:func:`run_plan`.

Names that need MuJoCo are imported lazily (module ``__getattr__``), so ``import robot`` does not
load MuJoCo: the headless-rendering path must be able to set ``MUJOCO_GL`` before MuJoCo is
imported.

Examples:
    Plan the grasp of a 20 mm cylinder and run the plan on the simulated hand:

    >>> import robot, transfer
    >>> column = transfer.make_column("circle", h_object_mm=20.0, mu=0.3)
    >>> plan = transfer.make_plan(column, transfer.Hand.preset("thesis"))
    >>> result = robot.run_plan(plan, max_sim_s=40.0)
    >>> result["strategy"], result["success"], result["outcome"]
    ('dam', True, 'enveloped')

    One strategy on its own: sliding the fingertips under a 32 mm cylinder with mu = 0.7 leaves it
    on the fingertips (the guide-line map sends this object to rolling, which envelops it):

    >>> big = transfer.make_column("circle", h_object_mm=32.0, mu=0.7)
    >>> transfer.guideline_group(big, transfer.Hand.preset("thesis")).strategy
    'rolling'
    >>> for name in ("sliding", "rolling"):
    ...     r = robot.simulate_strategy(big, name, max_sim_s=20.0)
    ...     print(name, r.status, r.success, r.outcome)
    sliding ok False fingertip
    rolling ok True enveloped
"""

from __future__ import annotations

import importlib
from typing import Any

from robot.driver import (
    CompliantCommand,
    HandDriver,
    JointMode,
    LockCommand,
    PositionCommand,
    SensorReading,
    SimulationDiverged,
    TimeLimitReached,
    TorqueCommand,
)
from robot.exceptions import InvalidCommand, RenderError, RobotError

_LAZY = {
    "MujocoHand": "robot.mujoco_hand",
    "ModelOptions": "robot.model",
    "build_mjcf": "robot.model",
    "build_model": "robot.model",
    "SimOptions": "robot.simulate",
    "SimulationResult": "robot.simulate",
    "run_strategy": "robot.simulate",
    "make_strategy": "robot.strategies.registry",
    "STRATEGY_NAMES": "robot.strategies.registry",
    "judge": "robot.success",
    "RollingGrasp": "robot.strategies.rolling",
    "MasterSlave": "robot.strategies.master_slave",
    "JointTrajectory": "robot.strategies.master_slave",
    "torque_map": "robot.sweeps.torque_map",
    "spcm_map": "robot.sweeps.spcm",
    "objects_sweep": "robot.sweeps.objects",
    "plot_objects": "robot.sweeps.objects",
    "ReplayOptions": "robot.replay",
    "load_plan": "robot.replay",
    "run_flow": "robot.strategies.flow_executor",
    "ExecutorOptions": "robot.strategies.flow_executor",
    "run_ggs": "robot.strategies.ggs_executor",
    "StrategyKit": "robot.strategies.ggs_executor",
    "Judgement": "robot.success",
    "run_plan": "robot.api",
    "simulate_strategy": "robot.api",
}

_SUBMODULES = ("simulate", "replay")
"""Submodules whose names a package-level function must not take (it would be the function
before the submodule is first imported and the module after)."""


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        return getattr(importlib.import_module(_LAZY[name]), name)
    if name in _SUBMODULES:
        return importlib.import_module(f"robot.{name}")
    raise AttributeError(f"module 'robot' has no attribute {name!r}")


__all__ = [
    "CompliantCommand",
    "HandDriver",
    "InvalidCommand",
    "JointMode",
    "LockCommand",
    "PositionCommand",
    "RenderError",
    "RobotError",
    "SensorReading",
    "SimulationDiverged",
    "TimeLimitReached",
    "TorqueCommand",
    *_LAZY,
]
