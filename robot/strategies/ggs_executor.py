"""Executor of the Generalized Grasp Strategy (Sec. 5.2, Fig. 5.2, Fig. 5.3) and the strategy kit
that turns a strategy name (GGS or flow diagram) plus parameters into a runnable strategy.

GGS, as :func:`transfer.ggs.ggs_plan` decides it: ``direct`` when ``d_robot > 1``; otherwise DAM by
SPCM (``dam``), preceded by the initial adjustment motion for beta-group-(c) sections
(``dam_rotating``: triangles, rectangles); the SPCM ramp recovers from jams with the plan's dither
signal; constant torque completes the envelope.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from robot.driver import HandDriver
from robot.exceptions import InvalidCommand
from robot.strategies.approach import ApproachParams
from robot.strategies.base import Strategy, check_positive, normalised_torques_Nm
from robot.strategies.direct import DirectGrasp
from robot.strategies.dither import DitheredDam, SpcmRamp
from robot.strategies.finish import ReleaseCheck, check_tau_norm
from robot.strategies.flow_executor import ExecutionResult, ExecutorOptions, Judge, run_attempt
from robot.strategies.initial_adjustment import AdjustmentMotion, InitialAdjustmentGrasp
from robot.strategies.palm_carry import PalmCarry
from robot.strategies.regrasping import RegraspingGrasp, RegraspParams
from robot.strategies.sliding import SlidingGrasp
from transfer.ggs import DitherParams, GGSPlan

KIT_STRATEGIES: tuple[str, ...] = (
    "direct", "direct_rotating", "sliding", "sliding_rotating", "rolling", "regrasping",
    "regrasping_rolling", "regrasping_rotating", "dam", "dam_rotating",
)


@dataclass(frozen=True)
class StrategyKit:
    """Parameters shared by every strategy of one plan; :meth:`make` builds a strategy by name.

    Attributes:
        mass_kg: Object mass for the torque normalisation [kg].
        tau_norm: Normalised torques of the constant-torque phases (default: the plan's,
            :func:`transfer.plan.make_plan` ``torque_norm`` = (20, 10, 10)).
        approach: Approach template (``h_object_mm`` is replaced by the estimate at run time).
        ramp: SPCM parameters (DAM).
        dither: Jam recovery of the DAM (``None``: none).
        carry: The DAM's palm-to-object motion after the lift (``None``: none; the object must
            then slide up the links to the palm, which friction blocks for rubber). The objects
            sweep (:func:`robot.sweeps.objects.cell_strategy`) turns it on.
        motion: Initial adjustment parameters.
        regrasp: Regrasping parameters.
        release: The table-lowering check.
        grasp_max_s: Longest time given to a torque phase to settle [s].
    """

    mass_kg: float = 0.04
    tau_norm: tuple[float, ...] = (20.0, 10.0, 10.0)
    approach: ApproachParams = ApproachParams(h_object_mm=30.0)
    ramp: SpcmRamp = SpcmRamp()
    dither: DitherParams | None = DitherParams()
    carry: PalmCarry | None = None
    motion: AdjustmentMotion = AdjustmentMotion()
    regrasp: RegraspParams = RegraspParams()
    release: ReleaseCheck = ReleaseCheck()
    grasp_max_s: float = 3.0

    def __post_init__(self) -> None:
        check_positive("mass_kg", self.mass_kg)
        check_positive("grasp_max_s", self.grasp_max_s)
        check_tau_norm(self.tau_norm)

    def torques_Nm(self, driver: HandDriver, /) -> np.ndarray:
        """(n_fingers, n_joints) grasp torques [N m] on ``driver``'s hand."""
        return normalised_torques_Nm(driver, self.tau_norm, self.mass_kg)

    def make(self, name: str, h_object_mm: float, /) -> Strategy:
        """The strategy called ``name`` (:data:`KIT_STRATEGIES`) for an object of height
        ``h_object_mm`` [mm] (the robot's estimate).

        Raises:
            InvalidCommand: unknown name, or ``rolling`` when no rolling strategy is registered.
        """
        ap = replace(self.approach, h_object_mm=float(h_object_mm))
        common = dict(tau_norm=self.tau_norm, mass_kg=self.mass_kg, grasp_max_s=self.grasp_max_s,
                      release=self.release)
        if name == "direct":
            return DirectGrasp(**common)  # type: ignore[arg-type]
        if name == "sliding":
            return SlidingGrasp(ap, **common)  # type: ignore[arg-type]
        if name == "dam":
            return DitheredDam(ap, ramp=self.ramp, dither=self.dither, carry=self.carry,
                               **common)  # type: ignore[arg-type]
        if name in ("regrasping", "regrasping_rolling"):
            return RegraspingGrasp(ap, motion=self.regrasp, rolling=name.endswith("rolling"),
                                   **common)  # type: ignore[arg-type]
        if name.endswith("_rotating") and name in KIT_STRATEGIES:
            return InitialAdjustmentGrasp(ap, then=name.removesuffix("_rotating"),
                                          motion=self.motion, ramp=self.ramp, dither=self.dither,
                                          carry=self.carry, **common)  # type: ignore[arg-type]
        if name == "rolling":
            from robot.strategies import registry

            if "rolling" not in registry.STRATEGY_NAMES:
                raise InvalidCommand("no rolling-based grasp is registered in robot.strategies")
            from transfer.column import Circle, Column

            col = Column.from_mu(Circle(float(h_object_mm)), 1.0, mass_kg=self.mass_kg)
            return registry.make_strategy("rolling", col, tau_norm=self.tau_norm,
                                          mass_kg=self.mass_kg)
        raise InvalidCommand(f"unknown strategy {name!r}; valid: {', '.join(KIT_STRATEGIES)}")


def run_ggs(
    driver: HandDriver,
    plan: GGSPlan,
    kit: StrategyKit,
    judge: Judge,
    /,
    *,
    h_object_mm: float,
    options: ExecutorOptions | None = None,
) -> ExecutionResult:
    """Execute the GGS branch chosen in ``plan`` once and judge it.

    Args:
        driver: The hand (object on the table below it).
        plan: :func:`transfer.ggs.ggs_plan` output (its ``dither`` replaces ``kit.dither``).
        kit: Strategy parameters.
        judge: Success judgement.
        h_object_mm: Object height known from vision [mm].
        options: ``tau_grasp_Nm`` / ``in_hand_tol_deg`` for classifying a failure.
    """
    opt = options or ExecutorOptions()
    kit = replace(kit, dither=plan.dither)
    strategy = kit.make(plan.strategy, h_object_mm)
    q_empty = None
    if opt.tau_grasp_Nm is not None:
        from robot.strategies.base import PhaseLog
        from robot.strategies.flow_executor import calibrate_empty

        q_empty = calibrate_empty(driver, np.asarray(opt.tau_grasp_Nm, dtype=float), PhaseLog())
    attempt = run_attempt(driver, strategy, plan.strategy, judge, q_empty, opt.in_hand_tol_deg,
                          plan.reason)
    trace = ({"strategy": plan.strategy, "block": None, "reason": plan.reason,
              "phases": list(plan.phases), "d_robot": plan.d_robot,
              "needs_initial_adjustment": plan.needs_initial_adjustment},)
    return ExecutionResult(attempt.success, (attempt,), trace,
                           {"h_object_mm": h_object_mm, "w_f_mm": None, "w_t_mm": None})
