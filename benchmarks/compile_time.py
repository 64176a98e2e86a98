"""Compile time of the composed loops, serial (a one-thread run) against parallel (two threads).

    python benchmarks/compile_time.py [--repeat 3]

Each measurement is a fresh process with an empty numba cache directory of its own, running the dam
break (the paper's physics, L/dx = 10) for a few steps: its wall time from the Simulation's build to
the end of the run is the compile time of every loop (the generic ones too) plus a negligible run.  A
second process on the same cache (a new scene constant, so the composed loops compile again while the
generic kernels load) isolates the composed loops.  Prints the medians and their ratio.  Time only
while nothing else runs on the machine.
"""
from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
CHILD = """
import sys, time, numba
numba.set_num_threads(int(sys.argv[1]))
from sphframe.experiment.config import load_experiment
from sphframe.run.simulation import Simulation
exp = load_experiment(sys.argv[2], ["dx=" + sys.argv[3], "time.end=0.002", "output.snapshots=false",
                                    "probes=[]", "output.path=" + sys.argv[4]])
t = time.perf_counter()
Simulation(exp).run()
print(time.perf_counter() - t)
"""


def one(threads: int, cache: str, dx: float, out: str) -> float:
    env = {**os.environ, "NUMBA_CACHE_DIR": cache, "NUMBA_NUM_THREADS": "2"}
    res = subprocess.run([sys.executable, "-c", CHILD, str(threads), str(ROOT / "examples" / "dam_break_2d.yaml"),
                          repr(dx), out], env=env, capture_output=True, text=True, check=True)
    return float(res.stdout.strip().splitlines()[-1])


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
    times = {1: ([], []), 2: ([], [])}
    for r in range(args.repeat):
        for threads in (1, 2):
            with tempfile.TemporaryDirectory() as cache:
                cold = one(threads, cache, 0.0146, f"{cache}/a.h5")
                loops = one(threads, cache, 0.0146 * (1 + 1e-9), f"{cache}/b.h5")
            times[threads][0].append(cold)
            times[threads][1].append(loops)
            print(f"repeat {r + 1}: {threads} thread(s): everything {cold:.1f} s, composed loops {loops:.1f} s", flush=True)
    m = {t: (statistics.median(a), statistics.median(b)) for t, (a, b) in times.items()}
    print(f"median, 1 thread (serial loops): everything {m[1][0]:.1f} s, composed loops {m[1][1]:.1f} s")
    print(f"median, 2 threads (parallel loops): everything {m[2][0]:.1f} s, composed loops {m[2][1]:.1f} s")
    print(f"ratio serial / parallel: everything {m[1][0] / m[2][0]:.2f}, composed loops {m[1][1] / m[2][1]:.2f}")


if __name__ == "__main__":
    main()
