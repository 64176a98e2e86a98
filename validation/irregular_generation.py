"""Irregular waves in the flume: does a gauge 1-2 wavelengths from the irregular piston measure the target Hm0?

    NUMBA_NUM_THREADS=1 python validation/irregular_generation.py --run    # about 25,000 particles, 14 Tp
    python validation/irregular_generation.py --analyse                    # table, CSVs, figure
    python validation/irregular_generation.py --run --analyse --resolution 5   # Hm0/dx = 5 (dx = 0.01 m)
    python validation/irregular_generation.py --run --analyse --resolution 5 --flume 3.6   # gauges to 2.5 Lp
    python validation/irregular_generation.py --run --analyse --kernel-correction   # + the term kernel_correction

Flat flume h = 0.2 m; JONSWAP (gamma 3.3) Hm0 = 0.05 m, Tp = 0.897 s (kp h = 1.2: Lp = 1.047 m,
Hm0/Lp = 0.048), seed 1, **dx = 0.005 m: Hm0/dx = 10**, h/dx = 40; the recommended physics (Wendland C2,
h = 1.1 sqrt 2 dx, dynamic walls, delta-SPH 0.1, laminar + SPS, predictor-corrector CFL 0.3).  The sea has
25 components over 0.5-3 fp, so it repeats after 1/df = 10 Tp: over any window of exactly 10 Tp the
linear sea's variance is exactly its target's, m0 = Hm0^2/16, whatever the phases, and the measured Hm0
over such a window is compared with the target itself, not with a sample of it.  The flume is 2.6 Lp
long (--flume); a sponge (the last 0.9 Lp: from 1.7 Lp to the end wall, k_max 10 1/s, quadratic) takes the
waves out.  Gauges every 0.5 Lp from 0.5 Lp to 0.2 Lp short of the sponge (0.5, 1.0 and 1.5 Lp in the
2.6 Lp flume); 14 Tp simulated, longer if the last gauge's window needs it (ramp over 1 Tp).  At each
gauge the window is 10 Tp long and starts 1.5 Tp + x / cg(fp) after the paddle's start (the ramp, the peak's travel time and a margin); the
measured Hm0 = 4 std(eta) over it (the variance, as Parseval's m0), with the linear-theory elevation of
the same components at the gauge over the same window beside it (the same record without the SPH),
the same with the paddle's ramp (what a perfect linear flume would measure over the window: the slow
high-frequency fronts arrive late),
and the measured over the target amplitude of the components in three bands of f/fp (BANDS: the peak,
the shoulder, the tail), fitted at the components' own frequencies.
Writes validation/results/irregular_generation/{record.csv, summary.csv} and
docs/figures/irregular_generation.png.  The run checkpoints every 300 s of wall time and resumes from its
checkpoint when started again.
"""
import argparse
import csv
import math
import time
from pathlib import Path

import numpy as np

DEPTH, HM0, KH_PEAK, GAMMA, SEED, N_COMP = 0.2, 0.05, 1.2, 3.3, 1, 25
RESOLUTION = 10.0  # Hm0/dx; --resolution: another value writes to results/irregular_generation_r<value>/
DX = HM0 / RESOLUTION
G = 9.81
OMEGA_P = math.sqrt(G * KH_PEAK / DEPTH * math.tanh(KH_PEAK))
TP = 2 * math.pi / OMEGA_P
LP = 2 * math.pi * DEPTH / KH_PEAK
GAUGE_CHOICES = (0.5, 1.0, 1.5, 2.0, 2.5)  # peak wavelengths from the paddle; gauges() keeps those in the flat
FLAT, SPONGE_LENGTH = 2.6, 0.9  # peak wavelengths: the flat (--flume) and the sponge at its end
SPONGE_CLEARANCE = 0.2  # peak wavelengths: no gauge nearer the sponge's start
END_TP, RAMP_TP, WINDOW_TP = 14.0, 1.0, 10.0  # END_TP: at least; longer when a far gauge's window needs it
ROOT = Path(__file__).resolve().parent
RESULTS = ROOT / "results" / "irregular_generation"
FIGURE = ROOT.parent / "docs" / "figures" / "irregular_generation.png"
DENSITY_DIFFUSION = 0.1  # --density-diffusion: another value writes to results/irregular_generation_dd<value>/
KERNEL_CORRECTION = False  # --kernel-correction: the pressure force's gradient corrected; writes to ..._kgc/


def _suffix():
    return ((f"_r{RESOLUTION:g}" if RESOLUTION != 10.0 else "")
            + (f"_dd{DENSITY_DIFFUSION:g}" if DENSITY_DIFFUSION != 0.1 else "")
            + (f"_L{FLAT:g}" if FLAT != 2.6 else "")
            + ("_kgc" if KERNEL_CORRECTION else ""))


def sponge_start():
    """Where the sponge starts (peak wavelengths from the paddle)."""
    return FLAT - SPONGE_LENGTH


def gauges():
    """The gauges' positions (peak wavelengths from the paddle): GAUGE_CHOICES short of the sponge."""
    return tuple(g for g in GAUGE_CHOICES if g <= sponge_start() - SPONGE_CLEARANCE + 1e-9)


def end_time():
    """The simulated time (s): END_TP periods, or the last gauge's window and a quarter period if later."""
    return max(END_TP * TP, window(gauges()[-1] * LP)[1] + 0.25 * TP)


def results_dir():
    return RESULTS.with_name(RESULTS.name + _suffix())


def figure_path():
    return FIGURE.with_name(f"{FIGURE.stem}{_suffix()}.png")


def wavemaker():
    return {"type": "irregular_piston", "x": 0.0, "spectrum": "jonswap", "hm0": HM0, "tp": TP, "gamma": GAMMA,
            "seed": SEED, "n_components": N_COMP, "ramp_periods": RAMP_TP}


def experiment(out):
    from sphframe.experiment.config import make_experiment

    end = end_time()
    return make_experiment(
        name="irregular_generation", dx=DX,
        scene=[{"type": "flume", "still_water_level": DEPTH, "behind_paddle": 0.1,
                "segments": [{"type": "flat", "length": FLAT * LP}]}],
        wavemakers=[wavemaker()],
        terms=[{"type": "sponge", "x_start": sponge_start() * LP, "length": SPONGE_LENGTH * LP,
                "strength": 10.0, "power": 2.0}] + ([{"type": "kernel_correction"}] if KERNEL_CORRECTION else []),
        kernel={"type": "wendland_c2"}, h_factor=1.1, boundary={"type": "dynamic"},
        density_diffusion=DENSITY_DIFFUSION,
        integrator={"type": "predictor_corrector", "cfl": 0.3},
        probes=[{"type": "gauge", "name": "g", "x": [f * LP for f in gauges()], "interval": TP / 40}],
        time={"end": end, "output_interval": end}, output={"path": str(out), "snapshots": False, "overwrite": True},
        checkpoint={"wall_interval": 300.0})


def run(out=None):
    """Run the flume into ``out`` (default results_dir()), leaving out/record.csv."""
    import numba

    from sphframe.run.output import read_probe
    from sphframe.run.simulation import Simulation

    from resumable import keep_record, run_resumable

    out = Path(out) if out is not None else results_dir()
    out.mkdir(parents=True, exist_ok=True)
    h5 = out / "run.h5"
    sim = Simulation(experiment(h5))
    run_resumable(sim, h5)
    g = read_probe(h5, "g")[1]
    keep_record(h5, out / "record.csv", ["t"] + [f"eta_{f:g}Lp" for f in gauges()], g)
    print(f"Hm0/dx = {HM0 / DX:.0f}, {sim.state.n} particles, {sim.step_count} steps, {sim.wall_time:.0f} s wall "
          f"({numba.get_num_threads()} thread(s))")


def linear_elevation(t, x):
    """The linear elevation (m) of the paddle's components at x (m), t (s) from the start (no ramp)."""
    from sphframe.analysis import linear
    from sphframe.analysis.spectra import random_phase_components

    c = random_phase_components("jonswap", HM0, TP, GAMMA, n_components=N_COMP, seed=SEED)
    k = np.asarray(linear.wavenumber(1.0 / c.frequencies, DEPTH))
    return np.cos(np.outer(t, 2 * np.pi * c.frequencies) - k * x + c.phases) @ c.amplitudes, c


def linear_ramped_elevation(t, x):
    """The linear elevation (m) at x (m), t (s) of the paddle's own motion, its ramp included: the ramped
    displacement's Fourier transform times the piston's transfer function and exp(-i k x) at every
    frequency, so a front that has not yet arrived is missing here as it is in the flume."""
    from sphframe.analysis import linear
    from sphframe.analysis.spectra import random_phase_components

    c = random_phase_components("jonswap", HM0, TP, GAMMA, n_components=N_COMP, seed=SEED)
    amp = c.amplitudes / np.asarray(linear.piston_transfer(np.asarray(linear.wavenumber(1.0 / c.frequencies, DEPTH)) * DEPTH))
    dt = TP / 200
    tt = np.arange(0.0, 40 * end_time(), dt)  # zero-padded: the motion stops at the record's end
    tr = RAMP_TP * TP
    ramp = np.where(tt < tr, 0.5 * (1 - np.cos(np.pi * tt / max(tr, 1e-12))), 1.0) * (tt <= end_time())
    X = ramp * (np.sin(np.outer(tt, 2 * np.pi * c.frequencies) + c.phases) @ amp)
    w = 2 * np.pi * np.fft.rfftfreq(len(tt), dt)
    k = np.r_[0.0, np.asarray(linear.wavenumber(2 * np.pi / w[1:], DEPTH))]
    transfer = np.r_[0.0, np.asarray(linear.piston_transfer(k[1:] * DEPTH))]
    # X = A sin(wt) gives eta = (H/S) A cos(wt - kx): eta_hat = i (H/S) X_hat exp(-ikx)
    eta = np.fft.irfft(1j * transfer * np.fft.rfft(X) * np.exp(-1j * k * x), n=len(tt))
    return np.interp(t, tt, eta)


def window(x):
    from sphframe.analysis import linear

    k = float(linear.wavenumber(TP, DEPTH))
    cg = 0.5 * (OMEGA_P / k) * (1 + 2 * KH_PEAK / math.sinh(2 * KH_PEAK))
    t0 = (RAMP_TP + 0.5) * TP + x / cg
    return t0, t0 + WINDOW_TP * TP


BANDS = ((0.5, 1.3), (1.3, 1.8), (1.8, 3.0))  # f/fp: the peak, the shoulder, the tail


def band_ratios(t, eta, c, t0):
    """sqrt(measured energy / target energy) of the components in each band of BANDS (-): eta's amplitudes
    at the sea's own frequencies, the harmonics of its repeat period 1/df over the window from t0 (s)."""
    from sphframe.analysis.waves import harmonic_amplitudes

    amp = harmonic_amplitudes(t, eta, 1.0 / c.df, int(c.harmonics.max()), t_start=t0, n_periods=1).amplitudes
    amp = amp[c.harmonics - 1]
    f = c.frequencies * TP
    out = {}
    for lo, hi in BANDS:
        m = (f >= lo) & (f < hi)
        out[f"band_{lo:g}_{hi:g}fp"] = round(float(np.sqrt(np.sum(amp[m] ** 2) / np.sum(c.amplitudes[m] ** 2))), 4)
    return out


def analyse(folder=None, with_figure=True):
    """summary.csv (and the figure) from folder/record.csv (default results_dir())."""
    folder = Path(folder) if folder is not None else results_dir()
    data = np.loadtxt(folder / "record.csv", delimiter=",", skiprows=1)
    t = data[:, 0]
    rows = summarise(t, data)
    for r in rows:
        print(r)
    with open(folder / "summary.csv", "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    if with_figure:
        figure(t, data)


def write_experiment(path):
    """This flume as an experiment file (YAML), for `sphframe sweep` (methods, dx) and `sphframe run`."""
    import yaml

    exp = experiment("irregular_generation.h5").model_dump(mode="json", exclude_unset=True)
    exp["output"] = {"snapshots": False}
    head = (f"# validation/irregular_generation.py's flume at Hm0/dx = {RESOLUTION:g}, flat {FLAT:g} Lp, written by\n"
            f"#   python validation/irregular_generation.py --resolution {RESOLUTION:g} --flume {FLAT:g} "
            f"--write-experiment {path}\n"
            "# Sweep it (e.g. --method recommended --method laminar:viscosity.type=laminar --out DIR), then\n"
            "#   python validation/irregular_generation.py --resolution N --flume L --analyse-run DIR/runs/KEY.h5\n")
    Path(path).write_text(head + yaml.safe_dump(exp, sort_keys=False))
    print(f"wrote {path}")


def analyse_run(h5):
    """record.csv and summary.csv of a finished run file of this flume, in a folder named after it: a
    sweep's OUT/runs/KEY.h5 gives OUT/KEY/ (runs/ itself is not kept in git), another file F.h5 gives F/."""
    from sphframe.run.output import read_probe

    h5 = Path(h5)
    cols, g = read_probe(h5, "g")
    want = [f"eta_x{f * LP:.4g}" for f in gauges()]
    if len(cols) != len(gauges()) + 1:
        raise SystemExit(f"{h5}: its gauge has {len(cols) - 1} columns, this flume {len(gauges())} "
                         f"({', '.join(want)}): give the --resolution and --flume it was written with")
    folder = h5.parent.parent / h5.stem if h5.parent.name == "runs" else h5.with_suffix("")
    folder.mkdir(exist_ok=True)
    with open(folder / "record.csv", "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["t"] + [f"eta_{f:g}Lp" for f in gauges()])
        for row in np.asarray(g):
            w.writerow([f"{v:.7g}" for v in row])
    analyse(folder, with_figure=False)


def summarise(t, data):
    """One row per gauge whose window the record covers: the measured Hm0 against the target, its
    linear references, Tp, Tm-1,0 and the band ratios (record columns: t, then one per gauge)."""
    from sphframe.analysis.spectra import spectral_parameters, wave_spectrum

    rows = []
    for j, f in enumerate(gauges()):
        x = f * LP
        t0, t1 = window(x)
        sel = (t >= t0) & (t < t1)
        if t1 > t[-1] + 1e-9:
            print(f"gauge {f} Lp: the record ends at {t[-1]:.3f} s, before the window's end {t1:.3f} s")
            continue
        eta = data[sel, 1 + j]
        lin, c = linear_elevation(t[sel], x)
        hm0 = 4 * float(np.std(eta))
        hm0_lin = 4 * float(np.std(lin))
        hm0_ramped = 4 * float(np.std(linear_ramped_elevation(t[sel], x)))
        spec = spectral_parameters(wave_spectrum(t[sel], eta, segment_duration=0.999 * (t[sel][-1] - t[sel][0])))
        rows.append(dict(x_over_Lp=f, x_m=round(x, 4), window_s=f"{t0:.3f}-{t1:.3f}", Hm0_measured=round(hm0, 5),
                         Hm0_linear_same_window=round(hm0_lin, 5),
                         Hm0_linear_ramped=round(hm0_ramped, 5), Hm0_target=HM0,
                         measured_over_target=round(hm0 / HM0, 4), measured_over_linear=round(hm0 / hm0_lin, 4),
                         Hm0_dx=round(hm0 / DX, 2), Tp_measured=round(spec.tp, 4), Tp_target=round(TP, 4),
                         Tm10_measured=round(spec.tm10, 4), mean_eta_m=round(float(np.mean(eta)), 5),
                         **band_ratios(t, data[:, 1 + j], c, t0)))
    return rows


def figure(t, data):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(len(gauges()), 1, figsize=(11, 7), sharex=True)
    for j, (ax, f) in enumerate(zip(axes, gauges())):
        x = f * LP
        lin, _ = linear_elevation(t, x)
        t0, t1 = window(x)
        ax.plot(t, data[:, 1 + j] * 1e3, "k-", lw=1, label="sphframe")
        ax.plot(t, lin * 1e3, "r--", lw=0.8, label="linear theory (no ramp)")
        ax.axvspan(t0, t1, color="0.9")
        ax.set_ylabel(f"eta at {f:g} Lp (mm)")
    axes[0].legend(loc="upper left", fontsize=8)
    axes[-1].set_xlabel("t (s)")
    fig.suptitle(f"JONSWAP Hm0 = {HM0} m, Tp = {TP:.3f} s, h = {DEPTH} m, dx = {DX} m (Hm0/dx = {HM0 / DX:.0f}), "
                 f"delta-SPH {DENSITY_DIFFUSION:g}{', kernel correction' if KERNEL_CORRECTION else ''}; "
                 f"grey: the {WINDOW_TP:g} Tp windows")
    fig.tight_layout()
    FIGURE.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(figure_path(), dpi=110)
    print(f"wrote {figure_path()}")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--run", action="store_true", help="run the flume (resumes from a checkpoint)")
    ap.add_argument("--analyse", action="store_true", help="table and figure from the record")
    ap.add_argument("--density-diffusion", type=float, default=0.1,
                    help="delta-SPH coefficient (-); another value than 0.1 writes to irregular_generation_dd<value>/")
    ap.add_argument("--resolution", type=float, default=10.0,
                    help="Hm0/dx (-), so dx = 0.05 m / resolution; another value than 10 writes to "
                         "irregular_generation_r<value>/")
    ap.add_argument("--flume", type=float, default=2.6,
                    help="length of the flat (peak wavelengths), the last 0.9 of it the sponge; gauges every 0.5 Lp "
                         "up to 0.2 Lp before the sponge; another value than 2.6 writes to irregular_generation_L<value>/")
    ap.add_argument("--kernel-correction", action="store_true", help="add the term kernel_correction (the "
                    "pressure force's kernel gradient corrected, docs/plugins.md); writes to irregular_generation..._kgc/")
    ap.add_argument("--write-experiment", metavar="PATH", help="write this flume as an experiment file (YAML) for "
                    "`sphframe sweep`, and stop")
    ap.add_argument("--analyse-run", metavar="H5", help="record.csv and summary.csv of a finished run file of this "
                    "flume (a sweep's OUT/runs/KEY.h5), in OUT/KEY/")
    args = ap.parse_args()
    if not args.resolution > 0:
        ap.error(f"--resolution must be positive (Hm0/dx), got {args.resolution:g}")
    if not args.flume >= 1.6:
        ap.error(f"--flume must be at least 1.6 peak wavelengths (a gauge at 0.5 Lp and the sponge), got {args.flume:g}")
    global DENSITY_DIFFUSION, RESOLUTION, DX, FLAT, KERNEL_CORRECTION
    DENSITY_DIFFUSION, FLAT, KERNEL_CORRECTION = args.density_diffusion, args.flume, args.kernel_correction
    RESOLUTION, DX = args.resolution, HM0 / args.resolution
    if args.write_experiment:
        write_experiment(args.write_experiment)
    if args.analyse_run:
        analyse_run(args.analyse_run)
    if args.write_experiment or args.analyse_run:
        return
    if not (args.run or args.analyse):
        ap.error("give --run and/or --analyse")
    if args.run:
        start = time.perf_counter()
        run()
        print(f"{time.perf_counter() - start:.0f} s")
    if args.analyse:
        analyse()


if __name__ == "__main__":
    main()
