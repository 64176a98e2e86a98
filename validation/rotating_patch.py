"""Stress scene 3: the rotating square patch with and without Monaghan's tensile correction.

    python validation/rotating_patch.py                      # every variant, 3 s each
    python validation/rotating_patch.py --variants cubic cubic_tc --reuse

Runs validation/stability/rotating_patch.yaml once per variant (the overrides below), classifies
each run file with sphframe.analysis.outcomes.classify, writes validation/results/rotating_patch.csv (outcome,
first clump time, min pair distance in dx, density noise, wall time, particles) and
docs/figures/rotating_patch.png (the particles of each variant at a few times, coloured by pressure,
the particles of pairs closer than 0.5 dx in black).  ``--reuse`` classifies the files of an
earlier run instead of running again (wall time and particle count from the JSON file each run
writes beside its run file).
"""
from __future__ import annotations

import argparse
import csv
import json
import os
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
SCENE = ROOT / "validation" / "stability" / "rotating_patch.yaml"
TC = "terms=[{type: tensile_correction}]"
AV = "viscosity={type: artificial, alpha: 0.1}"  # AV; delta = delta-SPH density diffusion 0.1
DD = "density_diffusion=0.1"
TC04 = TC[:-2] + ", eps_neg: 0.4}]"
QUAD = "kernel.type=quadratic"
VARIANTS = {  # name -> (label, overrides); the scene: cubic spline, laminar + SPS viscosity
    "cubic": ("cubic, SPS", []),
    "cubic_tc": ("cubic, SPS + TC", [TC]),
    "quadratic": ("quadratic (paper), SPS", [QUAD]),
    "quadratic_tc": ("quadratic (paper), SPS + TC", [QUAD, TC]),
    "quadratic_dd": ("quadratic (paper), SPS, delta", [QUAD, DD]),
    "quadratic_dd_tc_eps04": ("quadratic (paper), SPS, delta + TC eps_neg 0.4", [QUAD, DD, TC04]),
    "cubic_av": ("cubic, AV", [AV]),
    "cubic_av_tc": ("cubic, AV + TC", [AV, TC]),
    "cubic_av_tc_cfl01": ("cubic, AV + TC, CFL 0.1", [AV, TC, "integrator.cfl=0.1"]),
    "cubic_av_tc_pos0": ("cubic, AV + TC eps_pos 0", [AV, TC[:-2] + ", eps_pos: 0.0}]"]),
    "cubic_av_tc_sphysics": ("cubic, AV + TC, SPHysics' W(h/1.5)", [AV, TC[:-2] + ", reference: 0.8674}]"]),
    "cubic_av_tc_eps04": ("cubic, AV + TC eps_neg 0.4", [AV, TC04]),
    "cubic_av_dd": ("cubic, AV, delta", [AV, DD]),
    "cubic_av_dd_tc": ("cubic, AV, delta + TC", [AV, DD, TC]),
    "cubic_av_dd_tc_eps04": ("cubic, AV, delta + TC eps_neg 0.4", [AV, DD, TC04]),
}
FIELDS = ["variant", "label", "outcome", "first_clump_s", "stopped", "min_pair_dx", "density_noise",
          "paired_at_end", "p_range_at_end_pa", "wall_s", "particles", "threads"]


def run(name, overrides, out_dir, extra):
    from sphframe.experiment.config import load_experiment
    from sphframe.run.simulation import Simulation, SimulationError

    path = out_dir / f"rotating_patch_{name}.h5"
    exp = load_experiment(SCENE, overrides + extra + [f"output.path={path}", "output.overwrite=true"])
    sim = Simulation(exp)
    t0 = time.perf_counter()
    try:
        sim.run()
    except SimulationError as exc:  # a blow-up: the file keeps the output so far and says why
        print(f"{name}: {exc}".splitlines()[0], flush=True)
    wall, n = round(time.perf_counter() - t0, 1), sim.state.count(0)
    path.with_suffix(".json").write_text(json.dumps(dict(wall_s=wall, particles=n, dx=exp.dx,
                                                         overrides=overrides + extra,
                                                         threads=os.environ.get("NUMBA_NUM_THREADS", ""))))
    return path


def close_particles(pos, dx, clump=0.5):
    """Indices of the particles in a pair closer than clump x dx (a k-d tree: scipy, the analysis extra)."""
    from scipy.spatial import cKDTree

    pairs = cKDTree(pos.T).query_pairs(clump * dx, output_type="ndarray")
    return np.unique(pairs.ravel())


def figure(rows, out_dir, png, times, dx):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from sphframe.run.output import read_snapshots

    fig, axes = plt.subplots(len(rows), len(times), figsize=(2.6 * len(times), 2.7 * len(rows)), squeeze=False)
    for r, row in enumerate(rows):
        snaps = list(read_snapshots(out_dir / f"rotating_patch_{row['variant']}.h5"))
        for c, t in enumerate(times):
            ax = axes[r, c]
            k = int(np.argmin([abs(ts - t) for ts, _ in snaps]))
            ts, s = snaps[k]
            fluid = s["kind"] == 0
            pos, p = s["pos"][:, fluid], s["pressure"][fluid]
            ax.scatter(pos[0], pos[1], c=p, s=2.0, cmap="coolwarm", vmin=-300, vmax=300, linewidths=0)
            close = close_particles(pos, dx)
            ax.scatter(pos[0, close], pos[1, close], s=2.5, c="k", linewidths=0)
            ax.set_aspect("equal")
            ax.set_xlim(-1.6, 1.6)
            ax.set_ylim(-1.6, 1.6)
            ax.set_xticks([])
            ax.set_yticks([])
            if r == 0:
                ax.set_title(f"t = {ts:.2f} s")
            if c == 0:
                ax.set_ylabel(row["label"], fontsize=8)
    fig.suptitle(f"rotating square patch, L/dx = {1.0 / dx:g}, omega = 1 rad/s: p from -300 (blue) to 300 Pa (red); "
                 "black: pairs closer than 0.5 dx", fontsize=8)
    fig.tight_layout()
    fig.savefig(png, dpi=130)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--variants", nargs="+", default=list(VARIANTS), choices=list(VARIANTS))
    ap.add_argument("--set", action="append", default=[], help="extra override for every variant")
    ap.add_argument("--reuse", action="store_true", help="classify existing run files, do not run")
    ap.add_argument("--runs", default="/tmp/rotating_patch", help="folder of the run files")
    ap.add_argument("--csv", default=str(ROOT / "validation" / "results" / "rotating_patch.csv"))
    ap.add_argument("--png", default=str(ROOT / "docs" / "figures" / "rotating_patch.png"))
    ap.add_argument("--times", type=float, nargs="+", default=[0.0, 1.0, 2.0, 3.0])
    ap.add_argument("--show", nargs="+", default=["cubic_av", "cubic_av_tc", "cubic_av_dd", "cubic_av_dd_tc", "cubic_av_dd_tc_eps04"],
                    help="the variants in the figure, one row each")
    args = ap.parse_args()
    from sphframe.analysis.outcomes import classify
    from sphframe.run.output import read_snapshots

    out_dir = Path(args.runs)
    out_dir.mkdir(parents=True, exist_ok=True)
    rows = []
    for name in args.variants:
        label, overrides = VARIANTS[name]
        path = out_dir / f"rotating_patch_{name}.h5"
        if not args.reuse:
            run(name, overrides, out_dir, args.set)
        info = json.loads(path.with_suffix(".json").read_text())
        c = classify(path)
        *_, (t_end, last) = read_snapshots(path)
        fluid = last["kind"] == 0
        paired = len(close_particles(last["pos"][:, fluid], info["dx"]))
        p_end = last["pressure"][fluid]
        clump = c.first("clumped")
        rows.append(dict(variant=name, label=label, outcome=c.outcome,
                         first_clump_s="" if clump is None else round(clump, 3),
                         min_pair_dx=round(c.min_pair, 3), density_noise=f"{c.max_noise:.2e}",
                         paired_at_end=paired, p_range_at_end_pa=f"{p_end.min():.0f}..{p_end.max():.0f}",
                         wall_s=info["wall_s"], particles=info["particles"], threads=info["threads"],
                         stopped="" if c.first("blew_up") is None else round(c.first("blew_up"), 3)))
        print(rows[-1], flush=True)
    Path(args.csv).parent.mkdir(parents=True, exist_ok=True)
    with open(args.csv, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=FIELDS)
        w.writeheader()
        w.writerows(rows)
    shown = [row for row in rows if row["variant"] in args.show]
    if shown:
        figure(shown, out_dir, args.png, args.times, info["dx"])
    print(f"wrote {args.csv} and {args.png}")


if __name__ == "__main__":
    main()
