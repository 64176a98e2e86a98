"""Throughput of a physics preset (default ``--method paper``: quadratic, laminar + SPS, repulsive walls,
predictor-corrector, 2D) on the Koshizuka & Oka dam break, at several sizes and thread counts.

    python benchmarks/throughput.py                       # 20k, 80k, 320k fluid particles; 1 and 2 threads
    python benchmarks/throughput.py --sizes 20000 --threads 2 --steps 100

Each size runs in a fresh process (the compiled loop is specialised per scene constants, so the
first run's compile time is measured there); inside it, steady-state time per step is the median
over blocks of steps after a warm-up.  Prints one line per (size, threads) and appends to
benchmarks/results/throughput.csv.  Time only while nothing else runs on the machine.
"""
from __future__ import annotations

import argparse
import csv
import json
import os
import platform
import subprocess
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
L = 0.146


def child(n_fluid: int, threads: list[int], steps: int, blocks: int, extra: list[str], method: str):
    t_import = time.perf_counter()
    import numba
    import numpy as np

    from sphframe.experiment.config import load_experiment
    from sphframe.experiment.presets import Method
    from sphframe.run.simulation import Simulation

    dx = L / np.sqrt(n_fluid / 2.0)
    exp = load_experiment(ROOT / "examples" / "dam_break_2d.yaml",
                          Method.parse(method).overrides + [f"dx={dx}", "time.end=10", "output.snapshots=false",
                                                            "probes=[]", "time.max_steps=100000000"] + extra)
    t0 = time.perf_counter()
    sim = Simulation(exp)
    t_build = time.perf_counter() - t0
    t0 = time.perf_counter()
    sim.sort_memory()
    sim.integrator.step(sim)  # first step: compiles the composed loops
    t_compile = time.perf_counter() - t0
    rows = []
    for nt in threads:
        numba.set_num_threads(nt)
        for _ in range(3):  # warm-up at this thread count
            sim.integrator.step(sim)
        per_step = []
        builds0, evals0 = sim.list_builds, sim.evaluations
        for b in range(blocks):
            t0 = time.perf_counter()
            for k in range(steps):
                sim.sort_memory_if_due()
                sim.time += sim.integrator.step(sim)
                sim.step_count += 1
            per_step.append((time.perf_counter() - t0) / steps)
        builds_per_step = (sim.list_builds - builds0) / (steps * blocks)
        evals_per_step = (sim.evaluations - evals0) / (steps * blocks)
        med = float(np.median(per_step))
        t_build, t_rates = [], []
        for _ in range(max(3, blocks)):
            sim.invalidate_neighbours()
            t0 = time.perf_counter()
            sim.update_neighbours()  # binning + Verlet list
            t_build.append(time.perf_counter() - t0)
            t0 = time.perf_counter()
            sim.compute_rates()  # the list is fresh: displacement check + the composed loop
            t_rates.append(time.perf_counter() - t0)
        t_build, t_rates = float(np.median(t_build)), float(np.median(t_rates))
        split = dict(neighbour_ms=1e3 * builds_per_step * t_build, rates_ms=1e3 * evals_per_step * t_rates,
                     integration_ms=1e3 * max(med - builds_per_step * t_build - evals_per_step * t_rates, 0.0),
                     list_builds_per_step=builds_per_step, list_build_ms=1e3 * t_build)
        rows.append(dict(n_fluid=sim.state.count(0), n_total=sim.state.n, dx=dx, threads=nt,
                         seconds_per_step=med, particle_steps_per_s=sim.state.n / med,
                         fluid_particle_steps_per_s=sim.state.count(0) / med,
                         build_s=t_build, first_step_s=t_compile,
                         spread=float((max(per_step) - min(per_step)) / med), **split))
    print(json.dumps(rows))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--sizes", type=int, nargs="+", default=[20_000, 80_000, 320_000],
                    help="fluid particle counts")
    ap.add_argument("--threads", type=int, nargs="+", default=[1, 2])
    ap.add_argument("--steps", type=int, default=None, help="steps per timing block (default by size)")
    ap.add_argument("--blocks", type=int, default=5)
    ap.add_argument("--method", default="paper", help="the physics preset (default: the paper's)")
    ap.add_argument("--set", action="append", default=[], help="experiment override, e.g. boundary.type=dynamic")
    ap.add_argument("--child", action="store_true", help=argparse.SUPPRESS)
    ap.add_argument("--csv", default=str(HERE / "results" / "throughput.csv"))
    args = ap.parse_args()
    if args.child:
        child(args.sizes[0], args.threads, args.steps, args.blocks, args.set, args.method)
        return
    env = dict(os.environ, NUMBA_NUM_THREADS=str(max(args.threads)))
    print(f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores; "
          f"python {platform.python_version()}; --method {args.method}; overrides {args.set or 'none'}")
    print(f"{'fluid':>9} {'total':>9} {'thr':>3} {'ms/step':>9} {'Mpart-steps/s':>14} {'first step s':>12} "
          f"{'spread':>7}  per step: neighbour lists / rates / integration (ms)")
    out_rows = []
    for n in args.sizes:
        steps = args.steps or max(5, int(4_000_000 / n))
        cmd = [sys.executable, __file__, "--child", "--sizes", str(n), "--steps", str(steps),
               "--blocks", str(args.blocks), "--method", args.method, "--threads", *map(str, args.threads)]
        for s in args.set:
            cmd += ["--set", s]
        res = subprocess.run(cmd, capture_output=True, text=True, env=env)
        if res.returncode != 0:
            print(res.stderr[-3000:])
            raise SystemExit(res.returncode)
        rows = json.loads(res.stdout.strip().splitlines()[-1])
        for r in rows:
            print(f"{r['n_fluid']:>9} {r['n_total']:>9} {r['threads']:>3} {1e3 * r['seconds_per_step']:>9.2f} "
                  f"{r['particle_steps_per_s'] / 1e6:>14.3f} {r['first_step_s']:>12.1f} {r['spread']:>7.2f}  "
                  f"{r['neighbour_ms']:.2f} / {r['rates_ms']:.2f} / {r['integration_ms']:.2f}")
            r["overrides"] = " ".join(args.set)
            out_rows.append(r)
    Path(args.csv).parent.mkdir(parents=True, exist_ok=True)
    new = not Path(args.csv).exists()
    with open(args.csv, "a", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(out_rows[0]) + ["date"])
        if new:
            w.writeheader()
        for r in out_rows:
            w.writerow({**r, "date": time.strftime("%Y-%m-%d %H:%M")})


if __name__ == "__main__":
    main()
