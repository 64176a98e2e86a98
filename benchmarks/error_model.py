"""numba's two error models for the compiled loops, back to back in one process (no disk cache).

    python benchmarks/error_model.py paper 40000 1      # preset, fluid particles, threads

Builds the dam break twice, its loops compiled with error_model="python" (a division by zero raises)
and "numpy" (it gives inf/nan: the engine's choice), times 5 alternating rounds of steps and prints the
median time per step of each, their ratio and whether the two states are still bit-identical.
"""
import sys, os, time, numpy as np
from pathlib import Path
import numba
from numba import njit
from sphframe.experiment.config import load_experiment
from sphframe.experiment.presets import Method
from sphframe.run.simulation import Simulation
import sphframe.core.engine as eng

method, n_fluid, threads = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
numba.set_num_threads(threads)
dx = 0.146 / np.sqrt(n_fluid / 2.0)
sims = {}
for em in ("python", "numpy"):
    eng._CACHE.clear()
    def cj(key, **options):
        if options.get("parallel") is not None:
            options = dict(options, error_model=em)
        return njit(**options)
    eng._cached_njit = cj
    exp = load_experiment(Path(__file__).resolve().parents[1] / "examples" / "dam_break_2d.yaml", Method.parse(method).overrides + [f"dx={dx}", "output.snapshots=false", "probes=[]", "time.end=10", "time.max_steps=100000000"])
    sim = Simulation(exp); sim.sort_memory()
    t = time.perf_counter(); sim.integrator.step(sim); print(em, "compile", round(time.perf_counter() - t, 1), flush=True)
    sims[em] = sim
times = {k: [] for k in sims}
steps = max(5, int(300_000 / n_fluid))
for rnd in range(5):
    for em, sim in sims.items():
        t = time.perf_counter()
        for _ in range(steps):
            sim.sort_memory_if_due(); sim.time += sim.integrator.step(sim); sim.step_count += 1
        times[em].append((time.perf_counter() - t) / steps)
a, b = np.median(times["python"]), np.median(times["numpy"])
same = all(np.array_equal(getattr(sims["python"].state, k), getattr(sims["numpy"].state, k)) for k in ("pos", "vel", "rho"))
print(f"{method} {n_fluid} fluid {threads} thr: python model {1e3*a:.2f} ms/step, numpy model {1e3*b:.2f}: ratio {a/b:.3f}; rounds {[round(x/y,3) for x,y in zip(times['python'], times['numpy'])]}; identical states: {same}; load {os.getloadavg()[0]:.1f}")
