"""LNEC 2:3 seawall (the paper's case 3.2): gauge statistics against the paper's Tables 3-5.

    sphframe run examples/lnec_2to3.yaml --set dx=0.04 --set time.end=31 -o validation/results/lnec_dx0.04.h5
    python validation/lnec.py validation/results/lnec_dx0.04.h5

For the gauges 9.5, 10.0, 10.5 and 11.0 m from the ramp start: zero up-crossing H and T of waves
``--first``..``--waves`` (default 1-6, Table 3 style; a gauge with fewer waves uses all it has), their means, and the amplitudes of the main frequency and the next three
harmonics over those whole periods (Table 5) beside the LNEC measurements and the paper's SPHysics
values (validation/data/lnec_2to3_harmonics.csv).  Writes validation/results/lnec_harmonics.csv.
"""
from __future__ import annotations

import argparse
import csv
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
RAMP_START = 10.0  # m: x of the ramp start in examples/lnec_2to3.yaml


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("run", help="run file (HDF5)")
    ap.add_argument("--first", type=int, default=1, help="first wave analysed (1-based; default 1)")
    ap.add_argument("--waves", type=int, default=6, help="last wave analysed (default 6)")
    ap.add_argument("--out", default=str(ROOT / "validation" / "results" / "lnec_harmonics.csv"))
    args = ap.parse_args()

    from sphframe.analysis.run import analyse_run
    from sphframe.studies.study import reference_data

    ref = reference_data("lnec_2to3_harmonics.csv")
    r = analyse_run(args.run, n1=args.first, n2=args.waves, verbose=False)
    gauges = {round(g.x - RAMP_START, 3): g for g in r.gauges if g.probe == "gauges"}
    rows = []
    print(f"{args.run}: t = {r.time:.4g} s, status {r.status}")
    print("gauge  waves  H_i (m)                                   T_i (s)")
    for x in ref["x"]:
        g = gauges.get(round(float(x), 3))
        if g is None:
            print(f"{x:5.1f}  no gauge in the run")
            continue
        a, b = g.used
        print(f"{x:5.1f}  {a}..{b}   " + " ".join(f"{h:.3f}" for h in g.waves.heights[a - 1:b]).ljust(42)
              + " ".join(f"{p:.2f}" for p in g.waves.periods[a - 1:b]))
    print("\nTable 5: amplitudes (m) of f, 2f, 3f, 4f; error of this run against the measurements")
    print("gauge  this run                      LNEC                          paper's SPHysics              error (this run)")
    for k, x in enumerate(ref["x"]):
        g = gauges.get(round(float(x), 3))
        if g is None or g.harmonics is None:
            continue
        amp = np.asarray(g.harmonics.amplitudes[:4])
        exp = np.array([ref[f"exp_a{j}"][k] for j in range(4)])
        sph = np.array([ref[f"sph_a{j}"][k] for j in range(4)])
        err = np.abs(amp / exp - 1.0)
        print(f"{x:5.1f}  " + " ".join(f"{v:.3f}" for v in amp).ljust(30) + " ".join(f"{v:.3f}" for v in exp).ljust(30)
              + " ".join(f"{v:.3f}" for v in sph).ljust(30) + " ".join(f"{100 * e:4.0f}%" for e in err))
        rows.append(dict(x=float(x), H_mean=g.mean_height, T_mean=g.mean_period, n_periods=g.harmonics.n_periods,
                         **{f"a{j}": float(amp[j]) for j in range(4)},
                         **{f"err_a{j}": float(err[j]) for j in range(4)}))
    if rows:
        with open(args.out, "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=list(rows[0]))
            w.writeheader()
            w.writerows(rows)
        print(f"\nwritten {args.out}")


if __name__ == "__main__":
    main()
