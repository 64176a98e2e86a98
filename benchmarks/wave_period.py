"""Wall time of one wave period of the paper's case 3.1 (Saville, dx = 0.05 m, ~20,600 particles).

    python benchmarks/wave_period.py [--threads 2] [--steps 400]

Builds examples/saville_1to3.yaml at the paper's resolution, runs a warm-up, then times ``--steps``
steps from t = 0 (paddle starting its ramp) and projects the wall time of one period T = 4.73 s from
the measured time per step and the mean time step.  The paper: 0.7 h of CPU per period (one 2008
core); the target here: under 5 minutes with 2 threads.
"""
from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--steps", type=int, default=400)
    ap.add_argument("--dx", type=float, default=0.05)
    args = ap.parse_args()
    os.environ["NUMBA_NUM_THREADS"] = str(args.threads)
    from sphframe.config import load_experiment
    from sphframe.simulation import Simulation

    exp = load_experiment(ROOT / "examples" / "saville_1to3.yaml",
                          [f"dx={args.dx}", "output.snapshots=false", "time.end=100",
                           f"time.max_steps={args.steps}"])
    sim = Simulation(exp, output_path=Path("/tmp/wave_period_bench.h5"), overwrite=True)
    sim.sort_memory()
    sim.integrator.step(sim)  # compile / load the loops
    sim.time, sim.step_count = 0.0, 0
    t0 = time.perf_counter()
    result = sim.run()
    wall = time.perf_counter() - t0
    per_step = wall / result.steps
    mean_dt = result.time / result.steps
    period = 4.73
    print(f"dx = {args.dx} m: {sim.state.n} particles ({sim.state.count(0)} fluid), {args.threads} threads")
    print(f"{result.steps} steps in {wall:.1f} s: {1e3 * per_step:.1f} ms/step, mean dt {mean_dt:.3e} s, "
          f"{sim.state.n / per_step / 1e6:.2f} M particle-steps/s (probes and output included)")
    print(f"one wave period (T = {period} s): {period / mean_dt:.0f} steps -> {period / mean_dt * per_step / 60:.1f} min wall")


if __name__ == "__main__":
    sys.exit(main())
