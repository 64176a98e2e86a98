"""Saville convergence table: the paper's Table 2 beside sphframe's values per configuration and dx.

    python validation/saville_convergence.py validation/results/saville_convergence [--csv OUT.csv]

Reads the sweep folder of ``sphframe converge validation/saville_convergence.yaml ...``
(``results.csv``, ``convergence_summary.csv``), writes ``validation/results/saville_convergence.csv``
(columns config, method, dx, particles, mu, sigma, wall_s, threads, then sigma_over_mu, gauge H at
6 m, n_lost, status) and prints a markdown table for docs/validation.md: mu x 1e3, sigma x 1e3,
sigma/mu per configuration and dx, with the paper's SPHysics values (Table 2, dx = 0.05 m) and the
extrapolated mu with its GCI band where three levels have completed.
"""
from __future__ import annotations

import argparse
import csv
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
# Didier & Neves (2010), Table 2: SPHysics at dx = 0.05 m; mu and sigma x 1e3, sigma/mu in %
PAPER = {"1": (61.2, 12.3, 20.1), "2": (28.8, 2.8, 9.7), "3": (66.2, 13.2, 19.9), "4": (38.0, 9.4, 24.7)}


def read(path):
    with open(path) as f:
        return list(csv.DictReader(f))


def num(v):
    try:
        return float(v)
    except (TypeError, ValueError):
        return float("nan")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("folder", type=Path)
    ap.add_argument("--csv", type=Path, default=ROOT / "validation" / "results" / "saville_convergence.csv")
    a = ap.parse_args()
    rows = [r for r in read(a.folder / "results.csv") if r["status"] != "pending"]
    out = [dict(config=r["config"], method=r.get("method", ""), dx=r["dx"], particles=r["particles"],
                mu=r["mu"], sigma=r["sigma"], wall_s=r["wall_s"], threads=r["threads"],
                sigma_over_mu=r["sigma_over_mu"], gauge_H_6m=r["gauge_height"], n_lost=r["n_lost"],
                status=r["status"]) for r in rows]
    with open(a.csv, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(out[0]))
        w.writeheader()
        w.writerows(out)
    summary = {(s["config"], s.get("method", "")): s for s in read(a.folder / "convergence_summary.csv")
               if s["metric"] == "mu"}
    print("| config | method | dx (m) | particles | mu x1e3 | sigma x1e3 | sigma/mu | H at 6 m (m) | "
          "mu / paper | wall (s, threads) |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for r in out:
        mu, sig = num(r["mu"]), num(r["sigma"])
        p_mu = PAPER[r["config"]][0]
        print(f"| {r['config']} | {r['method']} | {num(r['dx']):g} | {r['particles']} | {1e3 * mu:.1f} | "
              f"{1e3 * sig:.1f} | {num(r['sigma_over_mu']):.2f} | {num(r['gauge_H_6m']):.2f} | "
              f"{1e3 * mu / p_mu:.2f} | {num(r['wall_s']):.0f} ({r['threads']}) |")
    print("\n| config | paper mu / sigma / sigma/mu (x1e3, x1e3, %) | sequence | p | mu extrapolated x1e3 | "
          "GCI band x1e3 | extrapolated / paper |")
    print("|---|---|---|---|---|---|---|")
    for (config, method), s in sorted(summary.items()):
        p = PAPER[config]
        ext = num(s.get("phi_ext"))
        print(f"| {config} ({method}) | {p[0]} / {p[1]} / {p[2]} | {s.get('kind', s.get('note', ''))} | "
              f"{num(s.get('p')):.2f} | {1e3 * ext:.1f} | {1e3 * num(s.get('band')):.1f} | "
              f"{1e3 * ext / p[0]:.2f} |")
    print(f"\nwritten {a.csv}")


if __name__ == "__main__":
    main()
