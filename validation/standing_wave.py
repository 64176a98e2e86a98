"""A linear standing wave in a closed tank: the engine's wave damping without any paddle.

    python validation/standing_wave.py                       # h/10, the paper's physics
    python validation/standing_wave.py --recommended         # the wave-propagation settings
    python validation/standing_wave.py --res 20 --set '{"viscosity": {"type": "laminar", "nu": 0.0}}'

Tank one wavelength long (L = 2 pi / k, k h = 1.2, h = 0.4 m, T = 1.27 s), still water settled at
rest (a damped phase of ``--settle`` s), then the velocity field of the standing wave
eta = a cos(kx) sin(wt) of linear theory is imposed at its phase of zero elevation.  In an inviscid
fluid the wave keeps its amplitude.  Printed per period: the largest projection of the velocity
field on the wave's mode (1 = the imposed wave; independent of how a gauge reads a surface only a
fraction of dx high), the mean kinetic energy and the part of it in the mode, and the mean half
period against linear theory.  One numba thread.  `tests/test_standing_wave.py` checks the
recommended settings at h/10 over two periods.
"""
from __future__ import annotations

import argparse
import json
import math

import numpy as np

RECOMMENDED = {"kernel": {"type": "wendland_c2"}, "h_factor": 1.1, "boundary": {"type": "dynamic"},
               "density_diffusion": 0.1}


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--res", type=int, default=10, help="particles over the depth (h/dx)")
    ap.add_argument("--amplitude", type=float, default=0.02, help="wave amplitude a (m)")
    ap.add_argument("--periods", type=int, default=3)
    ap.add_argument("--settle", type=float, default=3.0, help="damped settling phase before the wave (s)")
    ap.add_argument("--recommended", action="store_true", help="Wendland C2, h = 1.1 sqrt(2) dx, "
                    "dynamic walls, delta-SPH 0.1 (applied before --set)")
    ap.add_argument("--set", default="{}", help="JSON of further experiment fields")
    args = ap.parse_args()

    import numba

    numba.set_num_threads(1)
    from sphframe.experiment.config import make_experiment
    from sphframe.run.simulation import Simulation

    h, kh = 0.4, 1.2
    k = kh / h
    length = 2 * math.pi / k
    a = args.amplitude
    om = math.sqrt(9.81 * k * math.tanh(kh))
    T = 2 * math.pi / om
    fields = dict(RECOMMENDED) if args.recommended else {}
    fields.update(json.loads(args.set))
    exp = make_experiment(
        name="standing_wave", dx=h / args.res,
        scene=[{"type": "tank", "lower": [0, 0], "upper": [length, 2 * h]},
               {"type": "fluid_block", "lower": [0, 0], "upper": [length, h]}],
        time={"end": max(args.settle, 1e-9)}, relaxation={"duration": args.settle},
        output={"snapshots": False}, **fields)
    sim = Simulation(exp)
    if args.settle > 0:
        sim.run(write=False)
    sim.exp.relaxation.duration = 0.0

    def mode(s):
        f = s.kind == 0
        x, z = s.pos[0, f], s.pos[1, f] - h
        return f, (np.cosh(k * (z + h)) / np.sinh(kh) * np.sin(k * x),
                   -np.sinh(k * (z + h)) / np.sinh(kh) * np.cos(k * x))

    f, (mx, mz) = mode(sim.state)
    sim.state.vel[0, f] = a * om * mx
    sim.state.vel[1, f] = a * om * mz
    t0, rows, per = sim.time, [], 40
    for n in range(1, args.periods * per + 1):
        sim.exp.time.end = t0 + n * T / per
        sim.run(write=False)
        s = sim.state
        f, (mx, mz) = mode(s)
        m = s.mass[f]
        norm = np.sum(m * (mx * mx + mz * mz))
        A = np.sum(m * (s.vel[0, f] * mx + s.vel[1, f] * mz)) / norm
        ke = 0.5 * np.sum(m * (s.vel[0, f] ** 2 + s.vel[1, f] ** 2))
        rows.append((sim.time - t0, A / (a * om), ke, 0.5 * norm * A * A))
    rows = np.array(rows)
    t, A = rows[:, 0], rows[:, 1]
    print(f"h/dx = {args.res}, a = {a} m, settle {args.settle} s, {json.dumps(fields)}: {sim.state.n} particles")
    print(f"wave energy rho g a^2 L / 4 = {1000 * 9.81 * a * a * length / 4:.3g} J/m")
    for p in range(args.periods):
        sel = (t > p * T + 1e-9) & (t <= (p + 1) * T + 1e-9)
        print(f"period {p + 1}: modal amplitude {np.abs(A[sel]).max():.3f}   kinetic energy "
              f"{rows[sel, 2].mean():.3f} J/m, in the mode {rows[sel, 3].mean():.3f} J/m")
    zc = [t[i] - A[i] * (t[i + 1] - t[i]) / (A[i + 1] - A[i]) for i in range(len(A) - 1) if A[i] * A[i + 1] < 0]
    if len(zc) > 1:
        print(f"mean half period / (T/2) = {np.mean(np.diff(zc)) / (T / 2):.3f}")


if __name__ == "__main__":
    main()
