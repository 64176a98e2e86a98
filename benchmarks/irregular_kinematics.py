"""Cost of one call of an irregular paddle's compiled kinematics: the sum of N components evaluated in
the closure (arrays captured as constants) against the stored signal interpolated by cubic Hermite
splines (what plugins/wavemakers.py does).  Each variant is called from a compiled loop, as the
paddle mover calls it, so that no Python call overhead is measured.

    python benchmarks/irregular_kinematics.py [--components 300] [--calls 200000]

Prints ns per call (the best of 5 repeats) for each variant and their agreement.
"""
from __future__ import annotations

import argparse
import math
import time

import numpy as np
from numba import njit

from sphframe.analysis import linear
from sphframe.analysis.spectra import random_phase_components
from sphframe.core.context import BuildContext
from sphframe_plugins.wavemakers import _ramp, piston_kinematics
from sphframe.registry import get_registry


def direct_sum_kinematics(c, depth, ramp_time):
    """Reference variant: X(t) = sum A_n sin(w_n t + phi_n) summed at every call."""
    k = np.asarray(linear.wavenumber(1.0 / c.frequencies, depth))
    A = c.amplitudes / np.asarray(linear.piston_transfer(k * depth))
    w = 2.0 * np.pi * c.frequencies
    ph = c.phases.copy()
    n = A.size

    @njit(inline="always")
    def signal(t):
        X = 0.0
        U = 0.0
        for j in range(n):
            a = w[j] * t + ph[j]
            X += A[j] * math.sin(a)
            U += A[j] * w[j] * math.cos(a)
        return X, U

    return piston_kinematics(signal, _ramp(ramp_time), 0.0)


def timed_loop(kin):
    @njit
    def loop(ts):
        acc = 0.0
        for i in range(ts.size):
            r = kin(ts[i], 0.0, 0.1, 0.0)
            acc += r[0] + r[3]
        return acc

    return loop


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--components", type=int, default=300)
    ap.add_argument("--calls", type=int, default=200_000)
    args = ap.parse_args(argv)
    depth, tp = 0.5, 1.5
    ctx = BuildContext(dim=2, dx=0.02, h=0.026, rho0=1000.0, c0=20.0, gamma=7.0, gravity=(0.0, -9.81, 0.0),
                       still_water_level=depth, depth=depth, support=0.052)
    cls = get_registry().get("wavemaker", "irregular_piston")
    wm = cls(cls.Config(type="irregular_piston", spectrum="jonswap", hm0=0.05, tp=tp, seed=1,
                        n_components=args.components))
    grid = wm.build(ctx)
    direct = direct_sum_kinematics(random_phase_components("jonswap", 0.05, tp, n_components=args.components,
                                                           seed=1), depth, 2 * tp)
    ts = np.sort(np.random.default_rng(0).uniform(0.0, 400 * tp, args.calls))
    out = {}
    for name, kin in (("direct sum", direct), ("Hermite grid", grid)):
        loop = timed_loop(kin)
        loop(ts[:10])
        best = math.inf
        for _ in range(5):
            t0 = time.perf_counter()
            loop(ts)
            best = min(best, time.perf_counter() - t0)
        out[name] = best / ts.size * 1e9
        print(f"{name:>13}: {out[name]:8.1f} ns per call (N = {args.components}, {ts.size} calls)")
    x_d = np.array([direct(t, 0.0, 0.1, 0.0)[0] for t in ts[:2000]])
    x_g = np.array([grid(t, 0.0, 0.1, 0.0)[0] for t in ts[:2000]])
    print(f"largest difference in X over 2000 calls: {np.max(np.abs(x_d - x_g)):.2e} m "
          f"(max |X| {np.max(np.abs(x_d)):.3g} m); ratio {out['direct sum'] / out['Hermite grid']:.0f}x")


if __name__ == "__main__":
    main()
