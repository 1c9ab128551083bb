"""Speed of the k_theta x delta_theta_p lift map (both conditions), batched vs a naive per-cell
loop.

Usage: ``python bench/spcm_speed.py [--grid 100] [--naive-cells 200] [--alpha-deg 5]``

The batched path (:func:`transfer.liftmap.lift_map`) evaluates the full grid; the naive path
(:func:`transfer.liftmap.lift_cell`: one cell from scratch with the literal full-matrix equations,
sharing only the start posture) is timed on ``--naive-cells`` random cells of the same grid and
extrapolated to the whole grid. Both
run in the same process, one core, and their answers are compared on the sampled cells.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from transfer import Circle, Column, Hand
from transfer.liftmap import lift_cell, lift_map
from transfer.spcm import start_posture


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--grid", type=int, default=100)
    parser.add_argument("--naive-cells", type=int, default=200)
    parser.add_argument("--alpha-deg", type=float, default=5.0)
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    hand = Hand.thesis()
    column = Column(Circle(20.0), alpha_deg=args.alpha_deg)
    k = np.geomspace(0.2, 20.0, args.grid)
    d = np.linspace(0.0, 60.0, args.grid)
    lift_map(hand, column, k[:4], d[:4])  # warm-up (imports, caches)
    times, cpu = [], []
    for _ in range(args.repeat):
        t0, c0 = time.perf_counter(), time.process_time()
        lm = lift_map(hand, column, k, d)
        times.append(time.perf_counter() - t0)
        cpu.append(time.process_time() - c0)
    batched = min(times)
    posture = start_posture(hand, column)  # shared: the naive loop times the per-cell work only
    rng = np.random.default_rng(0)
    cells = rng.integers(0, args.grid, size=(args.naive_cells, 2))
    t0, c0 = time.perf_counter(), time.process_time()
    mismatch = 0
    for i, j in cells:
        s, c = lift_cell(hand, column, float(k[i]), float(d[j]), posture=posture)
        mismatch += int(s != lm.sufficient[i, j]) + int(c != lm.csm[i, j])
    per_cell = (time.perf_counter() - t0) / len(cells)
    per_cell_cpu = (time.process_time() - c0) / len(cells)
    naive = per_cell * args.grid**2
    grid = f"{args.grid}x{args.grid}"
    print(f"lift map {grid} (sufficient + CSM), alpha = {args.alpha_deg} deg, H = 20 mm")
    best = f"best of {args.repeat}; CPU {min(cpu):.3f} s"
    print(f"  batched lift_map      : {batched:8.3f} s   ({best})")
    print(
        f"  naive per-cell loop   : {naive:8.1f} s   ({per_cell * 1e3:.2f} ms/cell, "
        f"extrapolated from {len(cells)} cells)"
    )
    print(
        f"  ratio naive / batched : {naive / batched:8.0f} x   "
        f"(CPU time: {per_cell_cpu * args.grid**2 / min(cpu):.0f} x)"
    )
    print(f"  disagreements on the sampled cells: {mismatch}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
