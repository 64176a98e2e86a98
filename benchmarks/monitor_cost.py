"""Cost of the early-warning monitor (sphframe.run.monitor) against the time step it watches.

    python benchmarks/monitor_cost.py [--dx 0.00365] [--steps 200] [--every 10]

Builds the dam break of examples/dam_break_2d.yaml (default L/dx = 40, 3200 fluid particles, CFL
0.2), runs it for 20 steps (compilation), then times --steps steps with the monitor off and --steps
monitor readings (the compiled pass and its reduction) on the same state, each the best of 3 repeats,
and prints both per call and the share of step time that one reading every --every steps adds.
"""
from __future__ import annotations

import argparse
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def best_of(fn, n, repeats=3):
    best = float("inf")
    for _ in range(repeats):
        t0 = time.perf_counter()
        for _ in range(n):
            fn()
        best = min(best, (time.perf_counter() - t0) / n)
    return best


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--dx", type=float, default=0.00365)
    ap.add_argument("--steps", type=int, default=200)
    ap.add_argument("--every", type=int, default=10)
    args = ap.parse_args()

    import numba

    from sphframe.experiment.config import load_experiment
    from sphframe.run.simulation import Simulation

    exp = load_experiment(ROOT / "examples" / "dam_break_2d.yaml",
                          [f"dx={args.dx}", "stability.monitor_every=0", "integrator.cfl=0.2", "probes=[]"])
    sim = Simulation(exp)
    sim._open(write=False, resume=False)
    for _ in range(20):
        sim._step()
    sim.read_monitor()  # compiled once
    step = best_of(sim._step, args.steps // 3 or 1)
    read = best_of(sim.read_monitor, args.steps)
    print(f"{sim.state.n} particles ({sim.state.count(0)} fluid), {numba.get_num_threads()} numba threads")
    print(f"step {step * 1e3:.3f} ms, monitor reading {read * 1e3:.3f} ms; one reading every {args.every} "
          f"steps adds {read / args.every / step:.2%} to the step time")


if __name__ == "__main__":
    main()
