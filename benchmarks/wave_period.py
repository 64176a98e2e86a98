"""Wall time of one wave period of the paper's case 3.1 (Saville, dx = 0.05 m, ~20,600 particles).

    python benchmarks/wave_period.py [--threads 2] [--steps 400] [--set fast_math=true]
    python benchmarks/wave_period.py --period 2      # times the whole second period (~10 min)

Builds examples/saville_1to3.yaml at the paper's resolution and compiles the loops.  By default it
times ``--steps`` steps from t = 0 (paddle starting its ramp) and projects the wall time of one
period T = 4.73 s from the measured time per step and the mean time step.  With ``--period K`` it
runs to (K - 1) T and times period K itself, start to end (waves in the flume, the neighbour list
rebuilt as often as the flow needs).  Probes, checks and the HDF5 output of the example are
included, snapshots are not.  The paper: 0.7 h of CPU per period (one 2008 core); the target here:
under 5 minutes with 2 threads.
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
    ap.add_argument("--period", type=int, default=None, help="time this whole wave period (1, 2, ...)")
    ap.add_argument("--set", action="append", default=[], help="experiment override, e.g. fast_math=true")
    args = ap.parse_args()
    os.environ["NUMBA_NUM_THREADS"] = str(args.threads)
    from sphframe.experiment.config import load_experiment
    from sphframe.run.simulation import Simulation

    period = 4.73
    if args.period:
        run_to = [f"time.end={args.period * period}"]
    else:
        run_to = ["time.end=100", f"time.max_steps={args.steps}"]
    exp = load_experiment(ROOT / "examples" / "saville_1to3.yaml",
                          [f"dx={args.dx}", "output.snapshots=false", *run_to, *args.set])
    t_start = (args.period - 1) * period if args.period else 0.0

    class Timed(Simulation):
        mark = None

        def on_step(self):
            if self.mark is None and self.time >= t_start:
                self.mark = (time.perf_counter(), self.step_count, self.time, self.list_builds)

    sim = Timed(exp, output_path=Path("/tmp/wave_period_bench.h5"), overwrite=True)
    sim.sort_memory()
    sim.integrator.step(sim.model)  # compile / load the loops
    sim.time, sim.step_count = 0.0, 0
    if t_start == 0.0:
        sim.mark = (time.perf_counter(), 0, 0.0, sim.list_builds)
    result = sim.run()
    t1 = time.perf_counter()
    t0, step0, time0, builds0 = sim.mark
    wall, steps, simulated = t1 - t0, result.steps - step0, result.time - time0
    per_step = wall / steps
    mean_dt = simulated / steps
    print(f"dx = {args.dx} m: {sim.state.n} particles ({sim.state.count(0)} fluid), {args.threads} threads, "
          f"overrides {args.set or 'none'}")
    print(f"t = {time0:.3f} to {result.time:.3f} s: {steps} steps in {wall:.1f} s: {1e3 * per_step:.2f} ms/step, "
          f"mean dt {mean_dt:.3e} s, {sim.state.n / per_step / 1e6:.2f} M particle-steps/s, "
          f"{(sim.list_builds - builds0) / steps:.3f} neighbour-list builds per step (probes and output included)")
    if args.period:
        print(f"wave period {args.period} (T = {period} s): {wall / 60:.2f} min wall ({result.status})")
    else:
        print(f"one wave period (T = {period} s): {period / mean_dt:.0f} steps -> "
              f"{period / mean_dt * per_step / 60:.1f} min wall (projected)")


if __name__ == "__main__":
    sys.exit(main())
