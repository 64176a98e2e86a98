"""The default dam break (examples/dam_break_2d.yaml) in two numbers: the surge front's RMS error
against Koshizuka & Oka (1996) (metric `front_rms`, over the record) and the fluid pressure range in
the last snapshot (t = 0.4 s; the column's initial hydrostatic pressure at the bed is
rho0 g 2L = 2.86 kPa).

    sphframe run examples/dam_break_2d.yaml -o /tmp/db.h5 --set ...    # the physics to check
    python validation/dam_break_check.py /tmp/db.h5
"""
from __future__ import annotations

import sys

import h5py
import numpy as np

from sphframe.analysis.run import read_run
from sphframe.studies.sweep import build_metrics


def check(path):
    run = read_run(path)
    (metric,) = build_metrics([{"type": "front_rms"}])
    rms = metric.compute(run)
    with h5py.File(path, "r") as f:
        snaps = sorted(f["snapshots"])
        last = f["snapshots"][snaps[-1]]
        t = float(last.attrs.get("time", np.nan))
        kind = f["particles/kind"][()]
        p = last["pressure"][()][kind == 0]
    return dict(front_rms=rms, t=t, p_min=float(p.min()), p_max=float(p.max()),
                p_p01=float(np.percentile(p, 1)), p_p99=float(np.percentile(p, 99)))


if __name__ == "__main__":
    for p in sys.argv[1:]:
        r = check(p)
        print(f"{p}: front RMS vs Koshizuka & Oka {100 * r['front_rms']:.1f} %; pressure at t = {r['t']:.3f} s "
              f"{r['p_min'] / 1e3:.1f} to {r['p_max'] / 1e3:.1f} kPa (1st-99th percentile "
              f"{r['p_p01'] / 1e3:.1f} to {r['p_p99'] / 1e3:.1f} kPa)")
