"""A linear standing wave in a closed tank: the engine's wave damping without any paddle.

    python validation/standing_wave.py                       # h/10, the paper's physics
    python validation/standing_wave.py --res 20 --set '{"viscosity": {"type": "laminar", "nu": 0.0}}'

Tank one wavelength long (L = 2 pi / k, k h = 1.2, h = 0.4 m, T = 1.27 s), still water at rest with
hydrostatic density, then (optionally after a damped settling phase, ``--settle`` s) the velocity
field of the standing wave eta = a cos(kx) sin(wt) of linear theory is imposed at its phase of
zero elevation.  In an inviscid fluid the wave keeps its amplitude; the gauge at L/2 (an antinode)
gives the amplitude per period, and the energy probe shows where the energy goes (the standing
wave's energy is rho g a^2 L / 4: kinetic at t = 0).  One numba thread.
"""
from __future__ import annotations

import argparse
import json
import math
import tempfile
from pathlib import Path

import numpy as np


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--res", type=int, default=10, help="particles over the depth (h/dx)")
    ap.add_argument("--amplitude", type=float, default=0.02, help="wave amplitude a (m)")
    ap.add_argument("--periods", type=int, default=6)
    ap.add_argument("--settle", type=float, default=0.0, help="damped settling phase before the wave (s)")
    ap.add_argument("--set", default="{}", help="JSON of further experiment fields")
    args = ap.parse_args()

    import numba

    numba.set_num_threads(1)
    from sphframe.config import make_experiment
    from sphframe.output import read_probe
    from sphframe.simulation import Simulation

    h, kh = 0.4, 1.2
    k = kh / h
    length = 2 * math.pi / k
    a = args.amplitude
    om = math.sqrt(9.81 * k * math.tanh(kh))
    T = 2 * math.pi / om
    end = args.periods * T
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "wave.h5"
        exp = make_experiment(
            name="standing_wave", dx=h / args.res,
            scene=[{"type": "tank", "lower": [0, 0], "upper": [length, 2 * h]},
                   {"type": "fluid_block", "lower": [0, 0], "upper": [length, h]}],
            probes=[{"type": "gauge", "name": "g", "x": [length / 2], "interval": T / 40},
                    {"type": "energy", "interval": T / 8}],
            time={"end": end, "output_interval": 1e3}, output={"path": str(out), "snapshots": False},
            **json.loads(args.set))
        sim = Simulation(exp)
        if args.settle > 0:
            sim.exp.time.end = args.settle
            sim.exp.relaxation.duration = args.settle
            sim.run(write=False)
            sim.exp.time.end = args.settle + end
            sim.exp.relaxation.duration = 0.0
        s = sim.state
        f = s.kind == 0
        x, z = s.pos[0, f], s.pos[1, f] - h
        s.vel[0, f] = a * om * np.cosh(k * (z + h)) / np.sinh(kh) * np.sin(k * x)
        s.vel[1, f] = -a * om * np.sinh(k * (z + h)) / np.sinh(kh) * np.cos(k * x)
        sim.run()
        _, g = read_probe(out, "g")
        ecols, e = read_probe(out, "energy")
    t, eta = g[:, 0] - args.settle, g[:, 1]
    amps = [0.5 * np.ptp(eta[(t >= n * T) & (t < (n + 1) * T)]) / a for n in range(args.periods)]
    e_wave = 1000.0 * 9.81 * a * a * length / 4
    print(f"h/dx = {args.res}, a = {a} m, {args.set}: {s.n} particles")
    print("amplitude / a per period: " + " ".join(f"{v:.3f}" for v in amps))
    ke = e[:, ecols.index("kinetic")]
    print(f"kinetic energy (J/m): start {ke[0]:.3g} (wave energy {e_wave:.3g}), last period mean "
          f"{ke[-8:].mean():.3g}; total kinetic + potential changed by {(e[-1, 1] + e[-1, 2]) - (e[0, 1] + e[0, 2]):+.3g}")


if __name__ == "__main__":
    main()
