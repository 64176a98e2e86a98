"""Sweep engine against a serial loop: the same runs, back to back, on one machine.

    python benchmarks/sweep_overhead.py [--points 4] [--workers 2] [--repeat 2] [--dx 0.00365] [--end 0.27]

A sweep of ``points`` dam-break runs (L/dx = 40 by default; the points differ in the CFL number by
1e-3 each, so every point is a run of its own and all share one compiled loop) on a LocalCluster of
``workers`` processes x 1 numba thread, against the same runs one after another in this process with
1 thread.  Both load the compiled loop from the disk cache (a warm-up run fills it first).  Prints,
per repetition and as medians:

* serial: total wall time and the sum of the runs' own wall times (``Simulation.run``);
* sweep: total wall time (cluster start, worker start-up, every run, metrics, the results table);
* ratio = sweep / serial (target <= 0.6 on 2 workers);
* overhead per run = (workers x sweep total - sum of the sweep's run times) / points - (serial total
  - sum of the serial run times) / points: the worker-seconds the sweep machinery adds per run
  beyond what a serial loop also spends outside ``Simulation.run`` (target < 2 s).
"""
from __future__ import annotations

import argparse
import os
import statistics
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
DAM = str(ROOT / "examples" / "dam_break_2d.yaml")


def overrides(dx, end):
    return [f"dx={dx}", f"time.end={end}", f"time.output_interval={end}"]


def serial(cfls, dx, end, folder):
    import numba

    from sphframe.experiment.config import load_experiment
    from sphframe.run.simulation import Simulation

    numba.set_num_threads(1)
    t0, inside = time.perf_counter(), 0.0
    for k, cfl in enumerate(cfls):
        exp = load_experiment(DAM, overrides(dx, end) + [f"integrator.cfl={cfl}"])
        sim = Simulation(exp, output_path=folder / f"serial_{k}.h5", overwrite=True)
        inside += sim.run().wall_time
    return time.perf_counter() - t0, inside


def sweep(cfls, dx, end, workers, folder):
    from sphframe.studies.sweep import SweepSpec, run_sweep

    spec = SweepSpec(experiment=DAM, set=overrides(dx, end), grid={"integrator.cfl": list(cfls)},
                     metrics=["front_rms"], workers=workers, threads_per_worker=1)
    t0 = time.perf_counter()
    result = run_sweep(spec, folder, log=lambda *a: None)
    total = time.perf_counter() - t0
    assert all(r["status"] == "completed" for r in result.rows), result.rows
    return total, sum(float(r["wall_s"]) for r in result.rows)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--points", type=int, default=4)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--repeat", type=int, default=2)
    ap.add_argument("--dx", type=float, default=0.00365, help="particle spacing (m); 0.00365 is L/dx = 40")
    ap.add_argument("--end", type=float, default=0.27, help="simulated time of each run (s)")
    a = ap.parse_args()
    cfls = [round(0.2 + 1e-3 * k, 6) for k in range(a.points)]
    print(f"{a.points} dam-break runs (dx = {a.dx} m, {a.end} s each): sweep on {a.workers} workers x 1 thread "
          f"against one process x 1 thread; {os.cpu_count()} cores, load {os.getloadavg()[0]:.2f}")
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        serial([0.2], a.dx, 0.002, tmp)  # warm-up: the compiled loop is in the disk cache from here on
        rows = []
        for rep in range(a.repeat):
            s_total, s_in = serial(cfls, a.dx, a.end, tmp)
            w_total, w_in = sweep(cfls, a.dx, a.end, a.workers, tmp / f"sweep{rep}")
            over = (a.workers * w_total - w_in) / a.points - (s_total - s_in) / a.points
            rows.append((s_total, s_in, w_total, w_in, w_total / s_total, over))
            print(f"repeat {rep + 1}: serial {s_total:.1f} s (runs {s_in:.1f} s) | sweep {w_total:.1f} s "
                  f"(runs {w_in:.1f} s) | ratio {w_total / s_total:.3f} | overhead {over:.2f} s per run")
    med = [statistics.median(c) for c in zip(*rows)]
    print(f"median: serial {med[0]:.1f} s, sweep {med[2]:.1f} s, ratio {med[4]:.3f} (target <= 0.6), "
          f"overhead {med[5]:.2f} s per run (target < 2 s); load after {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
