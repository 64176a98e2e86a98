"""Wave height along a flat flume against linear theory (generation and propagation loss).

    python validation/flat_flume.py                              # h/10, the paper's physics, piston
    python validation/flat_flume.py --res 20
    python validation/flat_flume.py --set '{"viscosity": {"type": "laminar", "nu": 0.0},
                                            "boundary": {"type": "dynamic"}}'

Flume: depth h = 0.4 m, kh = 1.2 (T = 1.27 s, L = 2.09 m), target H = hfac * h; half-cosine ramp
over one period; the flat is ``--length`` wavelengths long and the run ``--end`` periods.  At each
gauge (positions in wavelengths from the paddle) H is the mean zero up- and down-crossing height
of the waves after the ramp's full-height waves have arrived (at the group velocity) and before the
end wall's reflection can (2 x length - x, at the group velocity).  Prints H / H_linear per gauge,
the particle count and the wall time (one numba thread unless NUMBA_NUM_THREADS says otherwise).
"""
from __future__ import annotations

import argparse
import json
import math
import tempfile
import time
from pathlib import Path

import numpy as np


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--res", type=int, default=10, help="particles over the depth (h/dx)")
    ap.add_argument("--paddle", default="piston", help="wavemaker type")
    ap.add_argument("--length", type=float, default=3.5, help="flat length (wavelengths)")
    ap.add_argument("--end", type=float, default=6.0, help="simulated time (periods)")
    ap.add_argument("--hfac", type=float, default=0.2, help="target H / h")
    ap.add_argument("--gauges", type=float, nargs="+", default=[0.2, 0.3, 0.6, 1.0, 1.3],
                    help="gauge positions (wavelengths from the paddle)")
    ap.add_argument("--cfl", type=float, default=0.3)
    ap.add_argument("--settle", type=float, default=0.0,
                    help="settling phase (s): kinetic damping (relaxation) with the paddle at rest, "
                         "the paddle starting at its end; gauge windows shift by it")
    ap.add_argument("--set", default="{}", help="JSON of further experiment fields")
    args = ap.parse_args()

    import numba

    from sphframe.analysis.waves import zero_crossing
    from sphframe.experiment.config import make_experiment
    from sphframe.run.output import read_probe
    from sphframe.run.simulation import Simulation

    depth, kh = 0.4, 1.2
    k = kh / depth
    period = 2 * math.pi / math.sqrt(9.81 * k * math.tanh(kh))
    wavelength = 2 * math.pi / k
    height = args.hfac * depth
    cg = 0.5 * (1 + 2 * kh / math.sinh(2 * kh)) * wavelength / period
    extra = json.loads(args.set)
    integrator = extra.pop("integrator", {"type": "predictor_corrector", "cfl": args.cfl})
    end = args.end * period + args.settle
    if args.settle > 0:
        extra.setdefault("relaxation", {"duration": args.settle})
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "flume.h5"
        exp = make_experiment(
            name="flat_flume", dx=depth / args.res,
            scene=[{"type": "flume", "still_water_level": depth, "behind_paddle": 0.2,
                    "segments": [{"type": "flat", "length": args.length * wavelength}]}],
            wavemakers=[{"type": args.paddle, "x": 0.0, "period": period, "height": height, "ramp_periods": 1,
                         "start_time": args.settle}],
            probes=[{"type": "gauge", "name": "g", "x": [f * wavelength for f in args.gauges],
                     "interval": period / 40}],
            integrator=integrator, time={"end": end, "output_interval": end},
            output={"path": str(out), "snapshots": False}, **extra)
        t0 = time.perf_counter()
        sim = Simulation(exp)
        sim.run()
        wall = time.perf_counter() - t0
        data = read_probe(out, "g")[1]
    t = data[:, 0] - args.settle
    ratios = []
    for j, f in enumerate(args.gauges):
        keep = (t > period + f * wavelength / cg + 0.3 * period) & (t < (2 * args.length - f) * wavelength / cg)
        hs = [zero_crossing(t[keep], data[keep, j + 1], kind=kind).heights for kind in ("up", "down")] \
            if keep.sum() > 10 else []
        hs = np.concatenate(hs) if hs else np.array([])
        ratios.append(float(hs.mean() / height) if hs.size else float("nan"))
    print(f"h/dx = {args.res}, {args.paddle}, {args.set}: {sim.state.n} particles, {wall:.0f} s wall "
          f"({numba.get_num_threads()} thread(s)); {sim.step_count} steps, {sim.evaluations} force evaluations "
          f"({sim.evaluations / sim.time:.0f} per simulated s)")
    print("x / L     " + "  ".join(f"{f:6.2f}" for f in args.gauges))
    print("H / H_lin " + "  ".join(f"{r:6.3f}" for r in ratios))


if __name__ == "__main__":
    main()
