"""Markdown tables of the stability maps for docs/stability.md, from the folders that
validation/stability_maps.sh writes (nothing runs):

    python validation/stability_summary.py [validation/results/stability] [--paired 0.01]

Per scene and method: the outcomes counted, the largest CFL accepted (stable or noisy) for each
(c0, integrator) pair, the smallest pair distance and the largest paired fraction, and the wall
times.  With --paired F the runs are classified again with the paired-fraction rule first
(`sphframe stability --restate --paired F`, which rewrites each folder's stability.csv)."""
from __future__ import annotations

import argparse
import csv
import statistics
from collections import Counter
from pathlib import Path

SCENES = ["still_water_long", "dam_break_wall", "rotating_patch", "saville_coarse", "recurve_coarse"]
ACCEPT = {"stable", "noisy"}


def table(folder: Path) -> str:
    rows = list(csv.DictReader(open(folder / "stability.csv")))
    axes = [k for k in rows[0] if k not in ("method", "key") and k != "outcome"][:3]
    cfl, c0, integ = axes
    lines = [f"| method | outcomes | largest accepted {cfl} per ({c0}, integrator) | min pair (dx) | "
             f"max paired fraction | wall time, median (max) s | runs |", "|---|---|---|---|---|---|---|"]
    for method in dict.fromkeys(r["method"] for r in rows):
        sel = [r for r in rows if r["method"] == method]
        counts = Counter(r["outcome"] for r in sel)
        env = []
        for key in dict.fromkeys((r[c0], r[integ]) for r in sel):
            ok = [float(r[cfl]) for r in sel if (r[c0], r[integ]) == key and r["outcome"] in ACCEPT]
            short = "pc" if key[1].startswith("pred") else "sym" if key[1].startswith("sym") else key[1]
            env.append(f"{float(key[0]):g}/{short}: {max(ok):g}" if ok else f"{float(key[0]):g}/{short}: none")
        pairs = [float(r["min_pair_dx"]) for r in sel if r.get("min_pair_dx") not in ("", None, "nan")]
        paired = [float(r["paired_fraction"]) for r in sel if r.get("paired_fraction") not in ("", None, "nan")]
        walls = [float(r["wall_s"]) for r in sel if r.get("wall_s") not in ("", None, "nan")]
        lines.append(f"| {method} | {', '.join(f'{n} {o}' for o, n in counts.most_common())} | {'; '.join(env)} | "
                     f"{min(pairs):.2g} | {max(paired):.2f} | "
                     f"{statistics.median(walls):.0f} ({max(walls):.0f}) | {len(sel)} |")
    return "\n".join(lines)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("root", nargs="?", default="validation/results/stability")
    ap.add_argument("--paired", type=float, default=None)
    args = ap.parse_args()
    for scene in SCENES:
        folder = Path(args.root) / scene
        if not (folder / "stability.csv").exists():
            print(f"### {scene}: no map yet\n")
            continue
        if args.paired is not None:
            from sphframe.analysis.outcomes import Thresholds
            from sphframe.studies.stability import restate

            restate(folder, accept=tuple(ACCEPT), thresholds=Thresholds(paired=args.paired))
        print(f"### {scene}\n\n{table(folder)}\n")


if __name__ == "__main__":
    main()
