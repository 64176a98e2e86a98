"""Dam-break validation: surge front against Koshizuka & Oka (1996) and Martin & Moyce (1952).

    python validation/dam_break.py                         # L/dx = 40 and 80, paper's physics and DBC
    python validation/dam_break.py --resolutions 40 --configs paper

Runs examples/dam_break_2d.yaml at each resolution (L/dx) and physics configuration, writes
docs/figures/dam_break_front.png and validation/results/dam_break_front.csv and prints the errors
(relative, at the data times) with wall time, particle count and threads.
"""
from __future__ import annotations

import argparse
import csv
import os
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
L = 0.146
CONFIGS = {
    "paper": [],  # quadratic, laminar+SPS, repulsive walls, predictor-corrector (the example's defaults)
    "dbc_artificial": ["boundary.type=dynamic", "viscosity.type=artificial"],
    "dbc_sps": ["boundary.type=dynamic"],
}


def errors(T, Z, ref):
    keep = ref["T"] <= T[-1]
    e = np.interp(ref["T"][keep], T, Z) / ref["Z"][keep] - 1.0
    return float(np.sqrt(np.mean(e**2))), float(np.abs(e).max())


def run(res, overrides, out_dir, end):
    from sphframe.experiment.config import load_experiment
    from sphframe.run.output import read_probe
    from sphframe.run.simulation import Simulation

    path = out_dir / f"db_{res}_{abs(hash(tuple(overrides))) % 10**6}.h5"
    exp = load_experiment(ROOT / "examples" / "dam_break_2d.yaml",
                          [f"dx={L / res}", f"time.end={end}", "time.output_interval=0.05",
                           f"output.path={path}", "output.overwrite=true"] + overrides)
    sim = Simulation(exp)
    t0 = time.perf_counter()
    result = sim.run()
    wall = time.perf_counter() - t0
    _, d = read_probe(path, "front")
    return d[:, 0] * np.sqrt(2 * 9.81 / L), d[:, 1] / L, sim.state.count(0), result.steps, wall


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--resolutions", type=int, nargs="+", default=[40, 80], help="L/dx values")
    ap.add_argument("--configs", nargs="+", default=list(CONFIGS), choices=list(CONFIGS))
    ap.add_argument("--end", type=float, default=0.27, help="simulated time (s); T = 3.1 at 0.27 s")
    ap.add_argument("--out", default=str(ROOT / "validation" / "results"))
    args = ap.parse_args()
    out_dir = Path(args.out)
    out_dir.mkdir(parents=True, exist_ok=True)
    from sphframe.studies.study import reference_data

    ko, mm = reference_data("koshizuka_oka_1996_front.csv"), reference_data("martin_moyce_1952_n2_2.csv")
    threads = os.environ.get("NUMBA_NUM_THREADS", str(os.cpu_count()))
    rows, curves = [], []
    for cfg in args.configs:
        for res in args.resolutions:
            T, Z, nf, steps, wall = run(res, CONFIGS[cfg], out_dir, args.end)
            e_ko, e_mm = errors(T, Z, ko), errors(T, Z, mm)
            row = dict(config=cfg, L_over_dx=res, fluid_particles=nf, steps=steps, wall_s=round(wall, 1),
                       threads=threads, ko_rms=round(e_ko[0], 4), ko_max=round(e_ko[1], 4),
                       mm_rms=round(e_mm[0], 4), mm_max=round(e_mm[1], 4))
            print(row, flush=True)
            rows.append(row)
            curves.append((f"{cfg}, L/dx={res}", T, Z))
    with open(out_dir / "dam_break_front.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    from sphframe.analysis.plots import front_panel, pyplot

    plt = pyplot()
    fig, ax = plt.subplots(figsize=(6.5, 4.5))
    front_panel(ax, curves)  # the curves and Koshizuka & Oka's and Martin & Moyce's data, as `sphframe analyse --plot`
    fig.tight_layout()
    fig_path = ROOT / "docs" / "figures" / "dam_break_front.png"
    fig_path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(fig_path, dpi=120)
    print(f"wrote {fig_path}")


if __name__ == "__main__":
    main()
