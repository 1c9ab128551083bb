"""robot: a hand that executes grasp strategies (dissertation chapters 2, 4, 5).

``HandDriver`` is the interface every strategy talks to; ``MujocoHand`` implements it on a MuJoCo
scene
generated from ``transfer``'s ``Hand`` and ``Column``. ``robot`` imports ``transfer``'s types only.

Names that need MuJoCo are imported lazily (module ``__getattr__``), so ``import robot`` does not
load
MuJoCo: the headless-rendering path must be able to set ``MUJOCO_GL`` before MuJoCo is imported.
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
    "simulate": "robot.simulate",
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
    "replay": "robot.replay",
    "ReplayOptions": "robot.replay",
    "load_plan": "robot.replay",
    "run_flow": "robot.strategies.flow_executor",
    "ExecutorOptions": "robot.strategies.flow_executor",
    "run_ggs": "robot.strategies.ggs_executor",
    "StrategyKit": "robot.strategies.ggs_executor",
    "Judgement": "robot.success",
}


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        return getattr(importlib.import_module(_LAZY[name]), name)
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
