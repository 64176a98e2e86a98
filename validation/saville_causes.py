"""What separates the Saville runs from the paper: the averaging window and the draining flume.

    python validation/saville_causes.py validation/results/saville_convergence [--csv OUT.csv]

For every completed run of the sweep folder: mu over waves 2-4, 2-6 and 3-6 (the paper's window is
2-6), the per-wave overtopped volumes of waves 2-6 (m^3/m), and the mean water level at the 6 m
gauge over each of those waves (m, from the still-water level; the flume drains into the reservoir
behind the crest, so the level falls as the run goes on).  Writes the table as CSV
(default validation/results/saville_causes.csv) and prints it.
"""
from __future__ import annotations

import argparse
import csv
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
WINDOWS = ((2, 4), (2, 6), (3, 6))


def causes(path):
    from sphframe.analysis.run import analyse_run, read_run

    mus = {}
    for n1, n2 in WINDOWS:
        ov = analyse_run(path, n1=n1, n2=n2, period=4.73, height=1.0).overtopping[0]
        mus[f"mu_{n1}_{n2}"] = ov.mu
    ov = analyse_run(path, n1=2, n2=6, period=4.73, height=1.0).overtopping[0]
    wt = ov.wave_times
    g = read_run(path).probes["gauges"]
    t, eta = g.t, g.column("eta_x6")
    levels = [float(np.nanmean(eta[(t >= a) & (t < b)])) for a, b in zip(wt[1:6], wt[2:7])]
    return mus, list(ov.stats.volumes), levels


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("folder", type=Path)
    ap.add_argument("--csv", type=Path, default=ROOT / "validation" / "results" / "saville_causes.csv")
    a = ap.parse_args()
    with open(a.folder / "results.csv") as f:
        rows = [r for r in csv.DictReader(f) if r["status"] == "completed"]
    out = []
    for r in rows:
        mus, volumes, levels = causes(a.folder / "runs" / f"{r['key']}.h5")
        out.append(dict(config=r["config"], method=r.get("method", ""), dx=r["dx"],
                        **{k: round(1e3 * v, 2) for k, v in mus.items()},
                        volumes_2_6=" ".join(f"{v:.2f}" for v in volumes),
                        level_6m_2_6=" ".join(f"{v:+.3f}" for v in levels)))
    with open(a.csv, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(out[0]))
        w.writeheader()
        w.writerows(out)
    print("| config | dx (m) | mu x1e3 waves 2-4 / 2-6 / 3-6 | volumes waves 2-6 (m3/m) | mean level at 6 m, waves 2-6 (m) |")
    print("|---|---|---|---|---|")
    for o in out:
        print(f"| {o['config']} | {o['dx']} | {o['mu_2_4']} / {o['mu_2_6']} / {o['mu_3_6']} | {o['volumes_2_6']} | "
              f"{o['level_6m_2_6']} |")
    print(f"\nwritten {a.csv}")


if __name__ == "__main__":
    main()
