"""Shared by the validation scripts whose runs outlast a session: run a Simulation to its end, resuming
from its checkpoint when one is there, then keep only a CSV record of its probes."""
import csv

import numpy as np


def run_resumable(sim, h5, label=""):
    """Run ``sim`` (whose output is ``h5`` and whose experiment has a ``checkpoint:`` section) to its end;
    a run cut short before (a session's end, a signal) continues from its checkpoint.  Progress every 2 min."""
    from sphframe.run.checkpoint import checkpoint_path

    resume = checkpoint_path(h5).exists()
    if resume:
        print(f"{label}resuming {h5} from its checkpoint")
    sim.run(resume=resume, progress=lambda i: print(
        f"  t = {i['time']:.2f} / {i['end']:.2f} s, {i['steps']} steps, eta {i['eta'] / 60:.0f} min", flush=True),
        progress_every=120.0)


def keep_record(h5, path, header, rows):
    """Write ``rows`` (an array, one row per sample) under ``header`` to the CSV ``path`` (7 significant
    digits), then remove the run's HDF5 output, its XDMF and its checkpoint."""
    from sphframe.run.checkpoint import checkpoint_path

    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(header)
        for row in np.asarray(rows):
            w.writerow([f"{v:.7g}" for v in row])
    h5.unlink(missing_ok=True)
    h5.with_suffix(".xdmf").unlink(missing_ok=True)
    checkpoint_path(h5).unlink(missing_ok=True)
