"""Peak memory per particle, first-run compile time and cached start-up of a preset (default the paper's).

    python benchmarks/memory_startup.py                 # 1M-particle dam break memory; start-up twice
    python benchmarks/memory_startup.py --sizes 100000 1000000 --method fast

Start-up is measured in fresh processes with an empty numba cache directory (first run: every loop
compiled) and again with that directory filled (repeat run: the composed loops load from disk).
Memory is the process's peak resident set after building the scene and taking 3 steps, with the
resident set of an identical process at a tiny size subtracted (Python, numba, LLVM).
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
L = 0.146


def child(n_fluid: int, method: str = "paper"):
    t0 = time.perf_counter()
    import resource

    import numpy as np

    from sphframe.experiment.config import load_experiment
    from sphframe.experiment.presets import Method
    from sphframe.run.simulation import Simulation

    dx = L / np.sqrt(n_fluid / 2.0)
    exp = load_experiment(ROOT / "examples" / "dam_break_2d.yaml",
                          Method.parse(method).overrides + [f"dx={dx}", "time.end=10", "output.snapshots=false",
                                                            "probes=[]"])
    sim = Simulation(exp)
    t_build = time.perf_counter() - t0
    t1 = time.perf_counter()
    sim.sort_memory()
    sim.integrator.step(sim)
    t_first = time.perf_counter() - t1
    for _ in range(2):
        sim.integrator.step(sim)
    rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024
    print(json.dumps(dict(n=sim.state.n, n_fluid=sim.state.count(0), rss=rss, import_build_s=t_build,
                          first_step_s=t_first)))


def run_child(n, env, method):
    r = subprocess.run([sys.executable, __file__, "--child", str(n), "--method", method], capture_output=True,
                       text=True, env=env)
    if r.returncode:
        raise SystemExit(r.stderr[-2000:])
    return json.loads(r.stdout.strip().splitlines()[-1])


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--sizes", type=int, nargs="+", default=[1_000_000])
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--method", default="paper", help="the physics preset (default: the paper's)")
    ap.add_argument("--child", type=int, default=None, help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.child is not None:
        child(args.child, args.method)
        return
    print(f"--method {args.method}, {args.threads} threads")
    with tempfile.TemporaryDirectory() as cache:
        env = dict(os.environ, NUMBA_CACHE_DIR=cache, NUMBA_NUM_THREADS=str(args.threads))
        for label in ("first run (empty cache)", "repeat run (cache filled)"):
            t0 = time.perf_counter()
            r = run_child(20_000, env, args.method)
            wall = time.perf_counter() - t0
            print(f"{label:>26}: process {wall:6.2f} s = import+build {r['import_build_s']:.2f} s + "
                  f"first step {r['first_step_s']:.2f} s + interpreter start/exit")
        base = run_child(200, env, args.method)
        for n in args.sizes:
            r = run_child(n, env, args.method)
            per = (r["rss"] - base["rss"]) / r["n"]
            print(f"{r['n']:>9} particles: peak RSS {r['rss'] / 2**20:8.1f} MiB, baseline "
                  f"{base['rss'] / 2**20:.1f} MiB -> {per:7.1f} bytes/particle")


if __name__ == "__main__":
    main()
