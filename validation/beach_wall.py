"""The 1:20 beach with a vertical wall (examples/beach_wall.yaml): wave height at the gauges against
linear shoaling, over windows that hold only incident waves.

    python validation/beach_wall.py RUN.h5 [RUN.h5 ...]      # a table: H per gauge, and H / linear

Linear shoaling: Ks(x) = sqrt(cg(h0) / cg(h(x))) (energy flux conserved, linear dispersion), so the
reference height at a gauge is H_ref(x) = H(x_first) Ks(x) / Ks(x_first), from the height measured
at the first gauge (the paddle's target is printed beside it).  The window of a gauge at x starts
when the ramped wave front, travelling at the linear group velocity, has passed it plus half a
period, tau(x) + (ramp_periods + 0.5) T, and ends when the front reflected by the wall comes back,
2 tau(x_wall) - tau(x), or at the end of the record; H is the mean zero up-crossing height of the
whole waves inside it.  tests/test_beach_wall.py uses the same functions.
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

from sphframe.analysis import linear
from sphframe.analysis.run import read_run
from sphframe.analysis.waves import zero_crossing
from sphframe.experiment.flume import Flume


def group_velocity(period, depth, g=linear.G):
    """Linear group velocity cg (m/s) at depth h (m)."""
    k = linear.wavenumber(period, depth, g)
    kh = k * depth
    return 0.5 * (1.0 + 2.0 * kh / np.sinh(2.0 * kh)) * (2.0 * np.pi / period) / k


def _depth_profile(flume: Flume):
    """x (m) and still-water depth (m) along the wet bed, from the paddle to the wall."""
    prof = np.asarray(flume.profile, float)
    swl = flume.still_water_level
    keep = prof[:, 0] >= flume.x0 - 1e-12
    x, y = prof[keep, 0], prof[keep, 1]
    # a vertical end wall has two points at the same x: keep the bed (lowest) one
    xs, ys = [], []
    for xi, yi in zip(x, y):
        if xs and abs(xi - xs[-1]) < 1e-12:
            ys[-1] = min(ys[-1], yi)
        else:
            xs.append(xi)
            ys.append(yi)
    return np.asarray(xs), swl - np.asarray(ys)


def linear_reference(experiment: dict, gauges, n=4000):
    """Linear theory along the flume: per gauge (depth h, kh, Ks, travel time tau of the front) and
    tau at the wall (the landward end of the wet bed)."""
    flume = Flume(**next(s for s in experiment["scene"] if s.get("type") == "flume"))
    wm = experiment["wavemakers"][0]
    T = float(wm["period"])
    xb, hb = _depth_profile(flume)
    wet = hb > 0
    x_wall = float(xb[wet][-1])
    xs = np.linspace(flume.x0, x_wall, n)
    h = np.interp(xs, xb, hb)
    cg = group_velocity(T, h)
    tau = np.concatenate([[0.0], np.cumsum(0.5 * (1 / cg[1:] + 1 / cg[:-1]) * np.diff(xs))])
    cg0 = cg[0]
    rows = []
    for xg in gauges:
        hg = float(np.interp(xg, xb, hb))
        k = linear.wavenumber(T, hg)
        rows.append(dict(x=float(xg), depth=hg, kh=k * hg, Ks=float(np.sqrt(cg0 / group_velocity(T, hg))),
                         tau=float(np.interp(xg, xs, tau))))
    return dict(period=T, ramp_periods=float(wm.get("ramp_periods", 2.0)), target=wm.get("height"),
                x_wall=x_wall, tau_wall=float(tau[-1]), gauges=rows)


def window(ref, g, t_end):
    """(t0, t1) of incident waves only at gauge row g of linear_reference (s)."""
    T = ref["period"]
    t0 = g["tau"] + (ref["ramp_periods"] + 0.5) * T
    t1 = min(2.0 * ref["tau_wall"] - g["tau"], t_end)
    return t0, t1


def gauge_heights(path):
    """Measured H (mean zero up-crossing height of the whole waves in each gauge's window, m), the
    number of waves, and the linear reference, for a run of examples/beach_wall.yaml."""
    run = read_run(path)
    probe = next(p for p in run.probes.values() if p.type == "gauge")
    cols = [c for c in probe.columns if c.startswith("eta_x")]
    xg = [float(c[len("eta_x"):]) for c in cols]
    ref = linear_reference(run.experiment, xg)
    t = probe.t
    out = []
    for col, g in zip(cols, ref["gauges"]):
        eta = probe.column(col)
        t0, t1 = window(ref, g, float(t[-1]))
        zc = zero_crossing(t, eta, kind="up")
        start = zc.crossing_times[:-1]
        end = zc.crossing_times[1:]
        inside = (start >= t0) & (end <= t1)
        H = zc.heights[inside]
        out.append(dict(g, t0=t0, t1=t1, n_waves=int(inside.sum()),
                        H=float(H.mean()) if H.size else float("nan")))
    H1, Ks1 = out[0]["H"], out[0]["Ks"]
    for r in out:
        r["H_linear"] = H1 * r["Ks"] / Ks1
        r["ratio"] = r["H"] / r["H_linear"]
        r["H_target"] = None if ref["target"] is None else float(ref["target"]) * r["Ks"]
    return run, ref, out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("runs", nargs="+", help="run files (HDF5) of examples/beach_wall.yaml")
    ap.add_argument("--markdown", action="store_true", help="one table row per run: H (m) and H / linear")
    args = ap.parse_args(argv)
    for p in args.runs:
        run, ref, rows = gauge_heights(p)
        if args.markdown:
            cells = " | ".join(f"{r['H']:.3f} ({r['ratio']:.2f})" for r in rows)
            print(f"| {Path(p).stem} | {run.experiment.get('dx')} | {run.attrs.get('n_particles')} | {cells} |")
            continue
        print(f"{p}: dx = {run.experiment.get('dx')} m; wall reached by the front at {ref['tau_wall']:.2f} s")
        print("   x (m)  h (m)   kh    Ks   window (s)     waves  H (m)   H_lin (m)  H/H_lin  H_target*Ks (m)")
        for r in rows:
            tgt = "" if r["H_target"] is None else f"{r['H_target']:.4f}"
            print(f"  {r['x']:5.2f}  {r['depth']:.3f}  {r['kh']:.2f}  {r['Ks']:.3f}  {r['t0']:5.2f}-{r['t1']:5.2f}"
                  f"  {r['n_waves']:5d}  {r['H']:.4f}  {r['H_linear']:.4f}    {r['ratio']:.3f}    {tgt}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
