"""Saville convergence table: the paper's Table 2 beside sphframe's values per configuration and dx.

    python validation/saville_convergence.py validation/results/saville_convergence \
        validation/results/saville_c4:4 validation/results/saville_c4_50s:4 \
        validation/results/saville_c4_dx0.1:4 [--csv OUT.csv]

Reads the ``results.csv`` of each sweep folder (``sphframe converge validation/saville_convergence.yaml``
or ``sphframe sweep examples/saville_1to3.yaml --grid dx=...``); ``FOLDER:CONFIG`` names the
configuration of a folder whose rows have no ``config`` column; ``FOLDER:CONFIG:LABEL`` also appends
LABEL to the method (``validation/results/saville_c2_pump_in_turn:2:pump_in_turn``).  A later
folder's row replaces an earlier one of the same configuration, method and dx, so the order of the
folders matters and the table is rebuilt whole: a call that names fewer folders than the CSV holds
rows of stops (exit 2) rather than drop them; name them all (the command in docs/records/validation.md, "the
paper's Table 2 side by side") or write elsewhere with ``--csv``.  Writes ``validation/results/saville_convergence.csv``
(columns config, method, dx, particles, mu, sigma, wall_s, threads, then sigma_over_mu, gauge H at
6 m, H at the toe where the sweep had a toe gauge, n_lost, status, folder) and prints markdown tables for docs/records/validation.md: mu x 1e3, sigma x 1e3,
sigma/mu per configuration and dx, with the paper's SPHysics values (Table 2, dx = 0.05 m); then, per
configuration with three levels or more, the GCI of every consecutive triple of levels
(``sphframe.studies.convergence.convergence_table``, the finest first).
"""
from __future__ import annotations

import argparse
import csv
import math
import sys
from pathlib import Path

from sphframe.studies.convergence import convergence_table

ROOT = Path(__file__).resolve().parents[1]
# Didier & Neves (2010), Table 2: SPHysics at dx = 0.05 m; mu and sigma x 1e3, sigma/mu in %
PAPER = {"1": (61.2, 12.3, 20.1), "2": (28.8, 2.8, 9.7), "3": (66.2, 13.2, 19.9), "4": (38.0, 9.4, 24.7)}


def fail(message: str):
    """Bad input: one line naming what to change, exit status 2."""
    print(message, file=sys.stderr)
    sys.exit(2)


def read(path):
    with open(path) as f:
        return list(csv.DictReader(f))


def num(v):
    try:
        return float(v)
    except (TypeError, ValueError):
        return float("nan")


def folder_rows(spec: str) -> list[dict]:
    """The finished rows of one sweep folder, ``FOLDER``, ``FOLDER:CONFIG`` or ``FOLDER:CONFIG:LABEL``,
    in the CSV's columns.  A LABEL is appended to the method (``recommended+pump_in_turn``), so the
    runs of a variant (a pump, a longer flat) stay rows of their own instead of replacing the
    method's rows at the same dx."""
    folder, _, rest = spec.partition(":")
    config, _, label = rest.partition(":")
    out = []
    for r in read(Path(folder) / "results.csv"):
        if r["status"] == "pending":
            continue
        if not (r.get("config") or config):
            fail(f"folders: the rows of {folder} have no config column; name it as {folder}:CONFIG")
        mu, sigma = num(r["mu"]), num(r["sigma"])
        som = r.get("sigma_over_mu") or (sigma / mu if mu else float("nan"))
        method = r.get("method", "") + (f"+{label}" if label else "")
        out.append(dict(config=r.get("config") or config, method=method, dx=r["dx"],
                        particles=r["particles"], mu=r["mu"], sigma=r["sigma"], wall_s=r["wall_s"],
                        threads=r["threads"], sigma_over_mu=som, gauge_H_6m=r["gauge_height"],
                        H_toe=r.get("H_toe", ""),
                        n_lost=r["n_lost"], status=r["status"], folder=Path(folder).name))
    return out


def merged(specs) -> list[dict]:
    """The rows of the folders in ``specs``; a later folder wins on config, method and dx."""
    rows = {}
    for spec in specs:
        for r in folder_rows(spec):
            rows[(r["config"], r["method"], num(r["dx"]))] = r
    return [rows[k] for k in sorted(rows, key=lambda k: (k[0], k[1], -k[2]))]


def print_levels(out):
    print("| config | method | dx (m) | particles | mu x1e3 | sigma x1e3 | sigma/mu | H at 6 m (m) | "
          "H at the toe (m) | mu / paper | wall (s, threads) |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for r in out:
        mu, sig = num(r["mu"]), num(r["sigma"])
        line = (f"| {r['config']} | {r['method']} | {num(r['dx']):g} | {r['particles']} | {1e3 * mu:.1f} | "
                f"{1e3 * sig:.1f} | {num(r['sigma_over_mu']):.2f} | {num(r['gauge_H_6m']):.2f} | "
                f"{num(r['H_toe']):.2f} | {1e3 * mu / PAPER[r['config']][0]:.2f} | ")
        print(line.replace("nan", "–") + f"{num(r['wall_s']):.0f} ({r['threads']}) |")


def print_gci(out):
    print("\n| config | paper mu (x1e3) | levels dx (m) | sequence | p | mu extrapolated x1e3 | "
          "GCI_fine | band x1e3 | extrapolated / paper |")
    print("|---|---|---|---|---|---|---|---|---|")
    for config, method in sorted({(r["config"], r["method"]) for r in out}):
        lv = [(num(r["dx"]), num(r["mu"])) for r in out
              if (r["config"], r["method"]) == (config, method) and math.isfinite(num(r["mu"]))]
        if len(lv) < 3:
            continue
        table = convergence_table([h for h, _ in lv], [m for _, m in lv])
        paper = PAPER[config][0]
        for t in table.triples:
            print(f"| {config} ({method}) | {paper} | {' / '.join(f'{h:g}' for h in t.h)} | {t.kind} | "
                  f"{t.p:.2f} | {1e3 * t.phi_ext:.1f} | {100 * t.gci_fine:.1f} % | {1e3 * t.band:.1f} | "
                  f"{1e3 * t.phi_ext / paper:.2f} |")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("folders", nargs="+", help="sweep folders, FOLDER, FOLDER:CONFIG or FOLDER:CONFIG:LABEL")
    ap.add_argument("--csv", type=Path, default=ROOT / "validation" / "results" / "saville_convergence.csv")
    a = ap.parse_args()
    for spec in a.folders:
        if not (Path(spec.partition(":")[0]) / "results.csv").exists():
            fail(f"folders: {spec} has no results.csv; pass a sweep folder (e.g. validation/results/saville_convergence)")
    named = {Path(spec.partition(":")[0]).name for spec in a.folders}
    left_out = sorted({r.get("folder") or "?" for r in (read(a.csv) if a.csv.exists() else [])} - named)
    if left_out:  # the table is rebuilt whole: a shorter call would drop these folders' rows
        fail(f"folders: {a.csv} holds rows of {len(left_out)} folders not named here ({', '.join(left_out)}); "
             f"name them too (the command in docs/records/validation.md, Table 2 side by side) or write elsewhere with --csv")
    out = merged(a.folders)
    with open(a.csv, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(out[0]))
        w.writeheader()
        w.writerows(out)
    print_levels(out)
    print_gci(out)
    print(f"\nwritten {a.csv}")


if __name__ == "__main__":
    main()
