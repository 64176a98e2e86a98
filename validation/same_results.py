"""Final state of two short flume runs (a piston, an irregular JONSWAP piston; no AWAS, no sponge), to check
that two code versions give the same numbers bit for bit.

    python validation/same_results.py save OUT.npz           # with one version on PYTHONPATH
    python validation/same_results.py compare A.npz B.npz    # True per array when bitwise equal

h = 0.2 m, dx = 0.025 m, a 3 m flat flume, 0.15 s (342 steps), one numba thread.
"""
from __future__ import annotations

import sys

import numpy as np


def save(path):
    import numba

    import sphframe
    from sphframe.experiment.config import make_experiment
    from sphframe.run.simulation import Simulation

    numba.set_num_threads(1)
    paddles = {"piston": {"type": "piston", "x": 0.0, "period": 1.0, "height": 0.02, "ramp_periods": 1},
               "irregular": {"type": "irregular_piston", "x": 0.0, "spectrum": "jonswap", "hm0": 0.02, "tp": 1.0,
                             "seed": 1}}
    out = {}
    for name, wm in paddles.items():
        exp = make_experiment(name="same", dx=0.025, scene=[{"type": "flume", "still_water_level": 0.2,
                              "behind_paddle": 0.1, "segments": [{"type": "flat", "length": 3.0}]}],
                              wavemakers=[wm], time={"end": 0.15, "output_interval": 1.0}, output={"snapshots": False})
        sim = Simulation(exp)
        sim.run(write=False)
        s = sim.state
        inv = np.argsort(s.pid)
        out.update({f"{name}_pos": s.pos[:, inv], f"{name}_vel": s.vel[:, inv], f"{name}_rho": s.rho[inv]})
        print(f"{name}: {sim.step_count} steps, sphframe from {sphframe.__file__}")
    np.savez(path, **out)


def compare(a, b):
    a, b = np.load(a), np.load(b)
    for key in a:
        print(key, np.array_equal(a[key], b[key]))


if __name__ == "__main__":
    if len(sys.argv) == 3 and sys.argv[1] == "save":
        save(sys.argv[2])
    elif len(sys.argv) == 4 and sys.argv[1] == "compare":
        compare(sys.argv[2], sys.argv[3])
    else:
        sys.exit(__doc__)
