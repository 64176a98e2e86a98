"""Irregular overtopping of the smooth 1:3 dike (examples/dike_1to3_jonswap.yaml) beside EurOtop (2018).

Run the example for longer (>= 100 waves at the toe: 160 s), then analyse its file:

    NUMBA_NUM_THREADS=2 sphframe run examples/dike_1to3_jonswap.yaml --set time.end=160 \\
        --set time.output_interval=20 -o validation/results/dike/dike_160s.h5
    python validation/dike_overtopping.py validation/results/dike/dike_160s.h5

The analysis is ``sphframe analyse`` (``analyse_run``) with the Mansard-Funke triple at 3.4 / 3.72 / 4.2 m:
EurOtop's inputs are the incident Hm0 and Tm-1,0 there (the flat bed runs at 0.5 m depth from the paddle
to the toe at 5 m, so the incident sea at the triple is the one at the toe); the waves are bounded by the
zero down-crossings of the toe gauge (x = 5 m) shifted by the quiet lag.  Writes, beside the run file,
``<stem>_summary.csv`` (one row: the run's q, N_w, N_ow, Pov, Vmax, the sea at the toe and EurOtop's
values), ``<stem>_per_wave.csv`` (t0, t1, V per wave) and ``<stem>_mean_level.csv`` (the flume's mean
level per 10 s at the 1 m gauge: the water overtopped into the reservoir does not come back), and the
figure docs/figures/<stem>.png: the cumulative volume, the exceedance of the per-wave volumes against
EurOtop's Weibull distribution, and the incident / reflected spectra against the target.
"""
import argparse
import csv
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent
FIGURES = ROOT.parent / "docs" / "figures"
TRIPLE = ("eta_x3.4", "eta_x3.72", "eta_x4.2")
TOE = "eta_x5"


def analyse(path):
    from sphframe.analysis.run import analyse_run

    r = analyse_run(path, reflection_gauges=TRIPLE, toe_gauge=TOE)
    (io,) = r.irregular_overtopping
    if io.stats is None or io.eurotop_mean is None:
        raise SystemExit(f"{path}: no irregular overtopping statistics: {'; '.join(io.notes)}")
    return r, io


def summary_row(r, io):
    st, ev, rf = io.stats, io.eurotop_volumes, r.reflection
    toe = next(sp for sp in r.spectra if sp.column == TOE)
    lo, hi = io.eurotop_band
    return {
        "t_end_s": round(r.time, 3), "n_waves": st.n_waves, "n_overtopping": st.n_overtopping,
        "q_m3_s_m": f"{st.q:.5g}", "pov": f"{st.pov:.4f}", "vmax_m3_m": f"{st.vmax:.5g}",
        "mean_volume_m3_m": f"{st.mean_volume:.5g}", "mean_period_s": f"{st.mean_period:.4f}",
        "hm0_toe_total_m": f"{toe.params.hm0:.5f}", "hm0_incident_m": f"{rf.hm0_incident:.5f}",
        "hm0_reflected_m": f"{rf.hm0_reflected:.5f}", "kr": f"{rf.kr:.4f}",
        "tp_incident_s": f"{rf.incident.tp:.4f}", "tm10_incident_s": f"{rf.incident.tm10:.4f}",
        "cot_alpha": io.inputs["cot_alpha"][0], "rc_m": f"{io.inputs['Rc'][0]:.4f}",
        "eurotop_q_mean": f"{io.eurotop_mean:.5g}", "eurotop_q_5pc": f"{lo:.5g}", "eurotop_q_95pc": f"{hi:.5g}",
        "eurotop_q_design": f"{io.eurotop_design:.5g}", "eurotop_pov": f"{ev.pov:.4f}",
        "eurotop_vmax_m3_m": f"{ev.vmax:.5g}", "eurotop_weibull_a": f"{ev.a:.5g}", "eurotop_weibull_b": f"{ev.b:.4f}",
        "q_over_eurotop": f"{st.q / io.eurotop_mean:.4f}", "pov_over_eurotop": f"{st.pov / ev.pov:.4f}",
        "vmax_over_eurotop": f"{st.vmax / ev.vmax:.4f}" if ev.vmax > 0 else "",
    }


def mean_level(path, column="eta_x1", window=10.0):
    from sphframe.analysis.run import read_run

    pr = read_run(path).probes["gauges"]
    t, eta = pr.t, pr.column(column)
    rows = []
    for t0 in np.arange(0.0, t[-1] - window + 1e-9, window):
        sel = (t >= t0) & (t < t0 + window) & np.isfinite(eta)
        rows.append((t0, t0 + window, float(np.mean(eta[sel]))))
    return rows


def write_csv(path, header, rows):
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(header)
        w.writerows(rows)


def figure(path, r, io, out):
    """The cumulative volume against EurOtop's mean q, the per-wave volumes against its Weibull distribution
    and the incident / reflected spectra: the panels of ``sphframe analyse --plot``."""
    from sphframe.analysis import plots
    from sphframe.analysis.run import read_run

    plt = plots.pyplot()
    run = read_run(path)
    ov = run.probes["overtopping"]
    st = io.stats
    fig, ax = plt.subplots(1, 3, figsize=(15, 4.2))
    plots.cumulative_panel(ax[0], ov.t, ov.column("cumulative_volume"), st.wave_times,
                           eurotop=(io.eurotop_mean, io.eurotop_band, st.wave_times[0], st.wave_times[-1]),
                           title=f"q = {st.q * 1e3:.3g} l/s/m over {st.n_waves} waves")
    plots.exceedance_panel(ax[1], io)
    plots.reflection_panel(ax[2], r.reflection, plots.target_of(run.experiment))
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    plt.close(fig)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("run", help="the dike run's HDF5 file")
    args = ap.parse_args()
    path = Path(args.run)
    r, io = analyse(path)
    print(r.report())
    row = summary_row(r, io)
    stem = path.with_suffix("")
    write_csv(f"{stem}_summary.csv", list(row), [list(row.values())])
    st = io.stats
    write_csv(f"{stem}_per_wave.csv", ["wave", "t0_s", "t1_s", "volume_m3_m"],
              [(i + 1, f"{a:.4f}", f"{b:.4f}", f"{v:.6g}") for i, (a, b, v)
               in enumerate(zip(st.wave_times[:-1], st.wave_times[1:], st.volumes))])
    write_csv(f"{stem}_mean_level.csv", ["t0_s", "t1_s", "mean_eta_x1_m"],
              [(f"{a:g}", f"{b:g}", f"{m:.5f}") for a, b, m in mean_level(path)])
    FIGURES.mkdir(parents=True, exist_ok=True)
    out = FIGURES / f"{path.stem}.png"
    figure(path, r, io, out)
    print(f"wrote {stem}_summary.csv, {stem}_per_wave.csv, {stem}_mean_level.csv, {out}")
    for k in ("q_over_eurotop", "pov_over_eurotop", "vmax_over_eurotop"):
        print(f"  {k} = {row[k]}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
