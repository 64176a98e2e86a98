"""Wave absorption in a flat flume: a reflecting end wall, AWAS at the piston, a damping zone (sponge).

    python validation/absorption.py --case wall        # (a) end wall, no absorption
    python validation/absorption.py --case awas        # (b) AWAS at the piston + end wall
    python validation/absorption.py --case sponge      # (c) sponge in front of the end wall
    python validation/absorption.py --case awas_design # (b2) as (b) with the AWAS gain omega / m1 (gain: design)
    python validation/absorption.py --analyse          # tables, CSVs and the figure from the records

Flume: depth h = 0.4 m, kh = 1.2 (T = 1.27 s, L = 2.09 m), regular piston waves of target H = 0.08 m
(ramp over one period), a flat bed ``--length`` wavelengths long (default 3.5) ending in a vertical wall;
the recommended physics for propagation (Wendland C2, h = 1.1 sqrt 2 dx, dynamic walls, delta-SPH 0.1,
laminar + SPS, predictor-corrector CFL 0.3), dx = h / ``--res`` (default 8: H/dx = 1.6), ``--periods``
(default 21) periods.  The sponge runs from 2 L to the wall
(1.5 L long, k_max = 10 1/s, quadratic).  Gauges: 0.2 L (the height near the paddle) and the
Mansard-Funke triple 0.3 / 0.4 / 0.55 L (x12 = L/10, x13 = L/4).  A user probe records the piston's
displacement and its AWAS state.

Analysis (``--analyse``): per period n (windows [n T, (n + 1) T)), the wave height at 0.2 L (max - min)
and the incident / reflected heights from a least-squares fit of the first harmonic at the three gauges
(Mansard & Funke at the wave frequency); over the steady window from 10 T to the end,
``spectra.reflection_mansard_funke``.  Writes validation/results/absorption/{<case>_record.csv,
per_period.csv, summary.csv}, one folder per resolution (h8: dx = h/8), and docs/figures/absorption_h<res>.png.
"""
from __future__ import annotations

import argparse
import csv
import math
from pathlib import Path

import numpy as np

DEPTH, KH, HEIGHT = 0.4, 1.2, 0.08
K = KH / DEPTH
PERIOD = 2 * math.pi / math.sqrt(9.81 * K * math.tanh(KH))
WAVELENGTH = 2 * math.pi / K
GAUGES = (0.2, 0.3, 0.4, 0.55)  # wavelengths from the paddle; the last three are the Mansard-Funke triple
ROOT = Path(__file__).resolve().parent
RESULTS = ROOT / "results" / "absorption"  # one folder per resolution: h<res>/
FIGURES = ROOT.parent / "docs" / "figures"  # absorption_h<res>.png
CASES = ("wall", "awas", "awas_design", "sponge")  # awas_design: AWAS with gain: design (omega / m1)


def experiment(case, res, length, periods, out, density_diffusion=0.1):
    from sphframe.experiment.config import make_experiment

    wm = {"type": "piston", "x": 0.0, "period": PERIOD, "height": HEIGHT, "ramp_periods": 1}
    terms = []
    if case == "awas":
        wm["awas"] = {"enabled": True}
    elif case == "awas_design":
        wm["awas"] = {"enabled": True, "gain": "design"}
    elif case == "sponge":
        terms = [{"type": "sponge", "x_start": 2.0 * WAVELENGTH, "length": (length - 2.0) * WAVELENGTH,
                  "strength": 10.0, "power": 2.0}]
    end = periods * PERIOD
    return make_experiment(
        name=f"absorption_{case}", dx=DEPTH / res,
        scene=[{"type": "flume", "still_water_level": DEPTH, "behind_paddle": 0.2,
                "segments": [{"type": "flat", "length": length * WAVELENGTH}]}],
        wavemakers=[wm], terms=terms, kernel={"type": "wendland_c2"}, h_factor=1.1,
        boundary={"type": "dynamic"}, density_diffusion=density_diffusion,
        integrator={"type": "predictor_corrector", "cfl": 0.3},
        probes=[{"type": "gauge", "name": "g", "x": [f * WAVELENGTH for f in GAUGES], "interval": PERIOD / 40}],
        time={"end": end, "output_interval": end}, output={"path": str(out), "snapshots": False, "overwrite": True},
        checkpoint={"wall_interval": 300.0})


def paddle_probe(interval):
    from sphframe.interfaces import Probe, ProbeConfig

    class PaddleRecord(Probe):
        """The piston's displacement (m) and its AWAS state (m/s, m), for the record."""

        type_name = "paddle_record"
        Config = ProbeConfig

        def columns(self):
            return ["X", "x_correction", "u_correction", "eta_measured", "eta_target"]

        def units(self):
            return ["m", "m", "m/s", "m", "m"]

        def setup(self, sim):
            pass

        def sample(self, sim):
            s = sim.state
            i = int(np.argmax(s.group == 1))
            st = sim._paddle_state[0] if sim._paddle_state.shape[1] else np.zeros(5)
            return (float(s.pos[0, i] - s.pos0[0, i]), *map(float, st[1:5]))

    return PaddleRecord(ProbeConfig(name="paddle", interval=interval))


def out_dir(res, density_diffusion=0.1):
    """h<res>/, or h<res>_dd<value>/ for another density diffusion than the recommended 0.1."""
    return RESULTS / (f"h{res}" if density_diffusion == 0.1 else f"h{res}_dd{density_diffusion:g}")


def run(case, res, length, periods, density_diffusion=0.1):
    import numba

    from sphframe.run.output import read_probe
    from sphframe.run.simulation import Simulation

    from resumable import keep_record, run_resumable

    out = out_dir(res, density_diffusion)
    out.mkdir(parents=True, exist_ok=True)
    h5 = out / f"{case}.h5"
    sim = Simulation(experiment(case, res, length, periods, h5, density_diffusion),
                     probes=[paddle_probe(PERIOD / 40)])
    run_resumable(sim, h5, f"{case}: ")
    g = read_probe(h5, "g")[1]
    p = read_probe(h5, "paddle")[1]
    n = min(len(g), len(p))
    header = ["t"] + [f"eta_{f:g}L" for f in GAUGES] + ["X", "x_correction", "u_correction", "eta_measured",
                                                         "eta_target"]
    keep_record(h5, out / f"{case}_record.csv", header, np.column_stack([g[:n], p[:n, 1:]]))
    print(f"{case}: h/dx = {res}, H/dx = {HEIGHT / (DEPTH / res):.2f}, {sim.state.n} particles, "
          f"{sim.step_count} steps, {sim.wall_time:.0f} s wall ({numba.get_num_threads()} thread(s))")


def harmonic_fit(t, eta, t0, t1):
    """Complex first-harmonic amplitude B (m) of eta over [t0, t1): eta ~ Re(B e^{-i w t}) + c."""
    keep = (t >= t0) & (t < t1)
    w = 2 * math.pi / PERIOD
    A = np.column_stack([np.cos(w * t[keep]), np.sin(w * t[keep]), np.ones(keep.sum())])
    (a, b, _), *_ = np.linalg.lstsq(A, eta[keep], rcond=None)
    return a + 1j * b  # Re((a + ib) e^{-iwt}) = a cos wt + b sin wt


def incident_reflected(t, etas, x, t0, t1):
    """(H_I, H_R) (m) from the first harmonic at three gauges: B_p = Z_I e^{ikx_p} + Z_R e^{-ikx_p}."""
    B = np.array([harmonic_fit(t, e, t0, t1) for e in etas])
    A = np.column_stack([np.exp(1j * K * x), np.exp(-1j * K * x)])
    (zi, zr), *_ = np.linalg.lstsq(A, B, rcond=None)
    return 2 * abs(zi), 2 * abs(zr)


def analyse(cases, res, density_diffusion=0.1):
    from sphframe.analysis.spectra import reflection_mansard_funke

    rows, summary = [], []
    records = {}
    for case in cases:
        path = out_dir(res, density_diffusion) / f"{case}_record.csv"
        if not path.exists():
            print(f"{case}: no record ({path}); run --case {case} --res {res} first")
            continue
        data = np.loadtxt(path, delimiter=",", skiprows=1)
        t = data[:, 0]
        eta = data[:, 1:1 + len(GAUGES)]
        x = np.array(GAUGES[1:]) * WAVELENGTH
        n_periods = int(t[-1] / PERIOD + 1e-9)
        per = []
        for n in range(1, n_periods):
            t0, t1 = n * PERIOD, (n + 1) * PERIOD
            keep = (t >= t0) & (t < t1)
            h_paddle = float(eta[keep, 0].max() - eta[keep, 0].min())
            hi, hr = incident_reflected(t, eta[:, 1:].T, x, t0, t1)
            per.append((n, h_paddle, hi, hr))
            rows.append(dict(case=case, period=n, t_start=round(t0, 4), H_paddle_gauge=round(h_paddle, 5),
                             H_incident=round(hi, 5), H_reflected=round(hr, 5), Kr=round(hr / hi, 4)))
        records[case] = np.array(per)
        steady = t >= 10 * PERIOD
        mf = reflection_mansard_funke(t[steady], *eta[steady, 1:].T, positions=x, depth=DEPTH)
        p = np.array(per)
        late = p[p[:, 0] >= 10]
        after_ramp = p[p[:, 0] >= 2]
        dev = np.abs(after_ramp[:, 2] / HEIGHT - 1).max()
        summary.append(dict(case=case, Kr_mansard_funke=round(float(mf.kr), 4),
                            Hm0_incident_mansard_funke=round(float(mf.incident.hm0), 5),
                            H_incident_periods_2_4=round(float(p[(p[:, 0] >= 2) & (p[:, 0] < 5), 2].mean()), 5),
                            H_incident_last5=round(float(p[-5:, 2].mean()), 5),
                            H_paddle_gauge_last5=round(float(p[-5:, 1].mean()), 5),
                            Kr_harmonic_from_10T=round(float(late[:, 3].mean() / late[:, 2].mean()), 4),
                            max_dev_incident_from_period_2=round(float(dev), 4)))
    if not summary:
        return
    if "sponge" in records:  # against the same paddle without a reflected wave
        ref = records["sponge"]
        for row in summary:
            p = records[row["case"]]
            n = min(len(p), len(ref))
            ratio = p[1:n, 2] / ref[1:n, 2]
            row["max_dev_incident_vs_sponge_from_period_2"] = round(float(np.abs(ratio - 1).max()), 4)
    for row in summary:
        print(row)
    for name, table in (("per_period.csv", rows), ("summary.csv", summary)):
        with open(out_dir(res, density_diffusion) / name, "w", newline="") as fh:
            w = csv.DictWriter(fh, fieldnames=list(table[0]))
            w.writeheader()
            w.writerows(table)
    figure(records, res, density_diffusion)


def figure(records, res, density_diffusion=0.1):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(11, 4), sharex=True)
    for case, p in records.items():
        axes[0].plot(p[:, 0], p[:, 2] / HEIGHT, "o-", ms=3, label=case)
        axes[1].plot(p[:, 0], p[:, 3] / p[:, 2], "o-", ms=3, label=case)
    for ax in axes:
        ax.set_xlabel("period n (window [nT, (n+1)T))")
        ax.grid(alpha=0.3)
    axes[0].axhspan(0.9, 1.1, color="0.85", label="target +-10 %")
    axes[0].set_ylabel("incident H / target H (first harmonic, 0.3-0.55 L)")
    axes[1].set_ylabel("Kr = H_R / H_I")
    axes[0].legend()
    fig.suptitle(f"flat flume h = {DEPTH} m, kh = {KH}, H = {HEIGHT} m, dx = h/{res}: wall / AWAS + wall / sponge "
                 f"(awas_design: AWAS gain omega/m1)")
    fig.tight_layout()
    path = FIGURES / f"absorption_{out_dir(res, density_diffusion).name}.png"
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    print(f"wrote {path}")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--case", choices=CASES, action="append", help="run this case (repeatable)")
    ap.add_argument("--res", type=int, default=8, help="particles over the depth (h/dx)")
    ap.add_argument("--length", type=float, default=3.5, help="flat length (wavelengths)")
    ap.add_argument("--periods", type=float, default=21.0, help="simulated time (periods)")
    ap.add_argument("--density-diffusion", type=float, default=0.1,
                    help="delta-SPH coefficient (-); another value than 0.1 writes to h<res>_dd<value>/")
    ap.add_argument("--analyse", action="store_true", help="tables and figure from the records")
    args = ap.parse_args()
    for case in args.case or ():
        run(case, args.res, args.length, args.periods, args.density_diffusion)
    if args.analyse:
        analyse(CASES, args.res, args.density_diffusion)


if __name__ == "__main__":
    main()
