"""Simulation speed: raw ``mj_step`` vs steps inside ``robot.simulate`` (and a small sweep).

Prints steps/s for
  * raw: ``mj_step(model, data, nstep=N)`` on the exported scene (object at rest on the table);
  * raw, same load: the time spent inside ``mj_step`` during a real ``simulate`` run (same
    contacts as the run, so it is the fair reference);
  * simulate: sim steps / wall time of the whole run (Python controllers, sensors, judgement);
  * sweep: a few ``simulate`` runs back to back (scene building included);
and the ratios (target >= 0.5) and the realtime factor.

Usage: python bench/sim_speed.py [--shape circle --h-object-mm 32 --mu 0.7 --strategy sliding]
"""

from __future__ import annotations

import argparse
import time

import mujoco

from robot.model import build_mjcf
from robot.mujoco_hand import MujocoHand
from robot.simulate import run_strategy, simulate
from robot.strategies.registry import make_strategy
from transfer import Column, Hand, section_from_height


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--shape", default="circle")
    ap.add_argument("--h-object-mm", type=float, default=32.0)
    ap.add_argument("--mu", type=float, default=0.7)
    ap.add_argument("--strategy", default="sliding")
    ap.add_argument("--raw-steps", type=int, default=20000)
    args = ap.parse_args()
    hand = Hand.thesis()
    col = Column.from_mu(section_from_height(args.shape, args.h_object_mm), args.mu)

    model = mujoco.MjModel.from_xml_string(build_mjcf(hand, col))
    data = mujoco.MjData(model)
    mujoco.mj_step(model, data, nstep=200)
    t0 = time.perf_counter()
    mujoco.mj_step(model, data, nstep=args.raw_steps)
    raw = args.raw_steps / (time.perf_counter() - t0)

    driver = MujocoHand(hand, col, time_limit_s=20.0)
    res = run_strategy(driver, make_strategy(args.strategy, col))
    sim = res.sim_steps / res.wall_s
    raw_load = res.sim_steps / driver.step_wall_s

    tau = [(1.0, 3.0), (2.0, 4.0), (3.0, 3.0)] if args.strategy != "dam" else [None] * 3
    t0 = time.perf_counter()
    steps = sim_time = 0.0
    for tn in tau:
        r = simulate(hand, col, make_strategy(args.strategy, col, tau_norm=tn))
        steps += r.sim_steps
        sim_time += r.sim_time_s
    sweep_wall = time.perf_counter() - t0
    sweep = steps / sweep_wall

    print(
        f"scene: {args.shape} H={args.h_object_mm} mm mu={args.mu}, strategy {args.strategy}, "
        f"dt={model.opt.timestep * 1e3:g} ms, control period {driver.control_period_s * 1e3:g} ms"
    )
    print(f"{'':28s}{'steps/s':>10s}{'ratio':>8s}")
    print(f"{'raw mj_step (at rest)':28s}{raw:10.0f}{1.0:8.2f}")
    print(f"{'raw mj_step (same load)':28s}{raw_load:10.0f}{raw_load / raw:8.2f}")
    print(
        f"{'simulate':28s}{sim:10.0f}{sim / raw_load:8.2f}   (vs same-load raw; "
        f"{sim / raw:.2f} vs at-rest raw)"
    )
    print(f"{'sweep of 3 (sequential)':28s}{sweep:10.0f}{sweep / raw_load:8.2f}")
    print(
        f"realtime factor: simulate {res.sim_time_s / res.wall_s:.1f}x, "
        f"sweep {sim_time / sweep_wall:.1f}x  (outcome {res.outcome}, {res.sim_steps} steps)"
    )


if __name__ == "__main__":
    main()
