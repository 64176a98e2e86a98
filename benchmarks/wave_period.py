"""Wall time of one wave period of the paper's case 3.1 (Saville, dx = 0.05 m, ~20,600 particles).

    python benchmarks/wave_period.py [--threads 2] [--steps 400] [--method paper] [--set fast_math=true]
    python benchmarks/wave_period.py --period 2      # times the whole second period (~10 min)
    python benchmarks/wave_period.py --baseline aa990d6 --method paper --method recommended

Builds examples/saville_1to3.yaml at the paper's resolution and compiles the loops.  By default it
times ``--steps`` steps from t = 0 (paddle starting its ramp) and projects the wall time of one
period T = 4.73 s from the measured time per step and the mean time step.  With ``--period K`` it
runs to (K - 1) T and times period K itself, start to end (waves in the flume, the neighbour list
rebuilt as often as the flow needs).  Probes, checks and the HDF5 output of the example are
included, snapshots are not.  The paper: 0.7 h of CPU per period (one 2008 core).

``--baseline REV`` compares with another commit of the project, back to back: the commit is exported
(``git archive``) into a temporary folder and installed there in a virtual environment of its own
(system packages visible; pip fetches only the build backend); then the codes are run alternately, ``--rounds`` times each
(default 3), each run in a fresh process, and the best of each is printed with their ratio.  The
baseline runs its own example file as it was (at aa990d6 that is the paper's physics); ``--method``
(a preset of today's code, repeatable; default ``paper``) chooses the physics of the current code.
Time only while nothing else runs on the machine.
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PERIOD = 4.73  # s, the wave period of case 3.1


def child(args, overrides: list[str]) -> dict:
    """One timed run in this process (the code on sys.path: today's or the baseline's)."""
    os.environ["NUMBA_NUM_THREADS"] = str(args.threads)
    try:
        from sphframe.experiment.config import load_experiment
        from sphframe.run.simulation import Simulation
    except ImportError:  # a commit before the layered package
        from sphframe.config import load_experiment
        from sphframe.simulation import Simulation
    import sphframe

    if args.period:
        run_to = [f"time.end={args.period * PERIOD}"]
    else:
        run_to = ["time.end=100", f"time.max_steps={args.steps}"]
    root = Path(sphframe.__file__).resolve().parents[1]
    exp = load_experiment(root / "examples" / "saville_1to3.yaml",
                          [f"dx={args.dx}", "output.snapshots=false", *run_to, *overrides])
    t_start = (args.period - 1) * PERIOD if args.period else 0.0

    class Timed(Simulation):
        mark = None

        def on_step(self):
            if self.mark is None and self.time >= t_start:
                self.mark = (time.perf_counter(), self.step_count, self.time, self.list_builds)

    out = Path(tempfile.mkdtemp()) / "wave_period_bench.h5"
    sim = Timed(exp, output_path=out, overwrite=True)
    sim.sort_memory()
    sim.integrator.step(sim)  # compile / load the loops
    sim.time, sim.step_count = 0.0, 0
    if t_start == 0.0:
        sim.mark = (time.perf_counter(), 0, 0.0, sim.list_builds)
    result = sim.run()
    t1 = time.perf_counter()
    t0, step0, time0, builds0 = sim.mark
    wall, steps, simulated = t1 - t0, result.steps - step0, result.time - time0
    per_step = wall / steps
    mean_dt = simulated / steps
    return dict(code=str(root), particles=int(sim.state.n), fluid=int(sim.state.count(0)), t0=time0,
                t1=result.time, steps=steps, wall=wall, per_step=per_step, mean_dt=mean_dt,
                builds_per_step=(sim.list_builds - builds0) / steps, status=result.status,
                period_min=(wall if args.period else PERIOD / mean_dt * per_step) / 60.0)


def report(label: str, r: dict, args):
    print(f"{label}: {r['particles']} particles ({r['fluid']} fluid), {args.threads} threads; t = {r['t0']:.3f} "
          f"to {r['t1']:.3f} s: {r['steps']} steps in {r['wall']:.1f} s, {1e3 * r['per_step']:.2f} ms/step, mean dt "
          f"{r['mean_dt']:.3e} s, {r['builds_per_step']:.3f} list builds per step; one period: "
          f"{r['period_min']:.2f} min{'' if args.period else ' (projected)'}", flush=True)


def _baseline_env(rev: str, where: Path) -> Path:
    """The commit ``rev`` exported into ``where`` and installed in a venv there; returns its python."""
    src = where / "src"
    src.mkdir(parents=True)
    archive = subprocess.run(["git", "-C", str(ROOT), "archive", rev], capture_output=True, check=True).stdout
    subprocess.run(["tar", "-x", "-C", str(src)], input=archive, check=True)
    subprocess.run([sys.executable, "-m", "venv", "--system-site-packages", str(where / "venv")], check=True)
    py = where / "venv" / "bin" / "python"
    subprocess.run([str(py), "-m", "pip", "install", "-q", "--no-deps", "-e", str(src)],
                   check=True, stdout=subprocess.DEVNULL)
    found = subprocess.run([str(py), "-c", "import sphframe; print(sphframe.__file__)"], capture_output=True,
                           text=True, cwd=where, check=True).stdout.strip()
    if not found.startswith(str(src)):
        sys.exit(f"error: the baseline environment imports sphframe from {found}, not {src}")
    return py


def _run(py, args, method: str | None) -> dict:
    cmd = [str(py), str(Path(__file__).resolve()), "--child", "--threads", str(args.threads), "--steps",
           str(args.steps), "--dx", str(args.dx)]
    if args.period:
        cmd += ["--period", str(args.period)]
    if method:
        cmd += ["--method", method]
    for s in args.set:
        cmd += ["--set", s]
    res = subprocess.run(cmd, capture_output=True, text=True, cwd=tempfile.gettempdir())
    if res.returncode != 0:
        sys.exit(res.stderr[-3000:])
    return json.loads(res.stdout.strip().splitlines()[-1])


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--steps", type=int, default=400)
    ap.add_argument("--dx", type=float, default=0.05)
    ap.add_argument("--period", type=int, default=None, help="time this whole wave period (1, 2, ...)")
    ap.add_argument("--method", action="append", default=None, help="preset of today's code (repeatable)")
    ap.add_argument("--set", action="append", default=[], help="experiment override, e.g. fast_math=true")
    ap.add_argument("--baseline", help="a commit to compare with, back to back (e.g. aa990d6)")
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--child", action="store_true", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.child:
        overrides = []
        if args.method:  # today's code: the preset's physics
            from sphframe.experiment.presets import Method

            overrides = Method.parse(args.method[0]).overrides
        print(json.dumps(child(args, overrides + args.set)))
        return
    methods = args.method or ["paper"]
    print(f"load average {os.getloadavg()[0]:.2f}; {os.cpu_count()} cores; {args.threads} threads; "
          f"overrides {args.set or 'none'}", flush=True)
    if not args.baseline:
        for m in methods:
            report(f"--method {m}", _run(sys.executable, args, m), args)
        return
    with tempfile.TemporaryDirectory(prefix="sphframe-baseline-") as tmp:
        py = _baseline_env(args.baseline, Path(tmp))
        best: dict = {}
        for k in range(args.rounds):
            for label, exe, m in [(f"baseline {args.baseline}", py, None)] + [(f"--method {m}", sys.executable, m)
                                                                             for m in methods]:
                r = _run(exe, args, m)
                report(f"round {k + 1}, {label}", r, args)
                if label not in best or r["period_min"] < best[label]["period_min"]:
                    best[label] = r
        base = best[f"baseline {args.baseline}"]["period_min"]
        print(f"best of {args.rounds} (load average now {os.getloadavg()[0]:.2f}):")
        for label, r in best.items():
            print(f"  {label}: {r['period_min']:.2f} min per period, {r['period_min'] / base:.3f} x the baseline")


if __name__ == "__main__":
    sys.exit(main())
