"""The still tank (validation/still_tank.yaml) in numbers: the interior pressure's L2 error against
rho0 g (H - y) in the last snapshot (interior: one kernel support 2h from the walls and the free
surface, as tests/test_still_water.py), the largest and the rms fluid speed then, the kinetic energy
late in the run, and the force evaluations per simulated second.

    python validation/still_tank_check.py tank.h5 [more.h5 ...]
"""
from __future__ import annotations

import json
import sys

import h5py
import numpy as np

from sphframe.run.output import read_probe


def check(path):
    with h5py.File(path, "r") as f:
        exp = json.loads(f.attrs["experiment"])
        kind = f["particles/kind"][()]
        last = f["snapshots"][sorted(f["snapshots"])[-1]]
        t = float(last.attrs["time"])
        pos, vel, p = last["pos"][()], last["vel"][()], last["pressure"][()]
        steps, evals, end = int(f.attrs["steps"]), int(f.attrs["evaluations"]), float(f.attrs["time"])
    dx, width = exp["dx"], exp["scene"][0]["upper"][0]
    support = 2.0 * exp["h_factor"] * np.sqrt(2.0) * dx
    fl = kind == 0
    x, y, p = pos[0, fl], pos[1, fl], p[fl]
    surface = y.max() + 0.5 * dx
    ref = exp["rho0"] * 9.81 * (surface - y)
    inner = (x > support) & (x < width - support) & (y > support) & (y < surface - support)
    l2 = float(np.sqrt(np.mean((p[inner] - ref[inner]) ** 2) / np.mean(ref[inner] ** 2)))
    speed = np.sqrt((vel[:, fl] ** 2).sum(axis=0))
    _, ke = read_probe(path, "energy")
    late = float(ke[ke[:, 0] >= 2.5, 1].mean())
    return dict(t=t, l2=l2, v_max=float(speed.max()), v_rms=float(np.sqrt(np.mean(speed ** 2))),
                ke_peak=float(ke[:, 1].max()), ke_late=late, surface=float(surface), steps=steps,
                evaluations=evals, per_s=evals / end)


def main():
    for path in sys.argv[1:]:
        c = check(path)
        print(f"{path}: t = {c['t']:.3f} s: pressure L2 {100 * c['l2']:.2f} %, max |v| {c['v_max'] * 1000:.2f} mm/s, "
              f"rms |v| {c['v_rms'] * 1000:.2f} mm/s, KE peak {c['ke_peak']:.4f} J/m, late (t >= 2.5 s) "
              f"{c['ke_late']:.5f} J/m, surface {c['surface']:.4f} m; {c['steps']} steps, {c['evaluations']} "
              f"evaluations ({c['per_s']:.0f} per simulated s)")


if __name__ == "__main__":
    main()
