"""Opt-in benchmark: PySPH's ``dam_break_2d`` example next to sphframe's dam break, in one run.

    python benchmarks/pysph_compare.py --install                 # once: venv + PySPH build (~4-5 min)
    python benchmarks/pysph_compare.py --threads 1 --fluid-particles 3200 --end 0.1

Never run by the test suite.  What it does:

* ``--install`` makes a separate virtual environment (default ``~/.cache/sphframe-bench/pysph-venv``,
  outside the repository) and pip-installs ``pysph`` there with what it needs but does not declare
  (``h5py``, ``matplotlib``, and the build tools ``cython``/``mako``); PySPH is built from source
  (Cython), which takes several minutes on a 2-core machine.
* PySPH runs in that venv as a subprocess (``HOME`` pointed at ``~/.cache/sphframe-bench/home`` so
  that its generated/compiled code, normally under ``~/.pysph`` / ``~/.compyle``, stays there).  The
  example class ``DamBreak2D`` is imported and subclassed only to make ``--dx`` consistent: the
  example's ``create_particles`` sets every particle's ``h`` and ``m`` from the *module* defaults
  (dx = 0.03: h = 0.039, m = 0.9) whatever ``--dx`` says, so we reset ``h = hdx*dx`` and
  ``m = rho0*dx**2`` on both arrays (the scheme's ``h0``, used for the time step, already follows
  ``--dx``).  Everything else (WCSPH scheme, Wendland quintic kernel, PEC integrator, adaptive time
  step with CFL 0.3 and 50 damped steps, 4 wall layers) is the example's.  Output is disabled.
  Timing: only ``solver.solve()`` is timed; set-up and the generation/compilation of the Cython
  code happen before it, in ``app.setup()``, and are reported separately.
* sphframe runs in this interpreter with ``NUMBA_NUM_THREADS`` pinned.  A short warm-up run with the
  same constants compiles the numba loops first (they are cached in-process), then a fresh
  ``Simulation`` is timed (``RunResult.wall_time``: the step loop only).  Probes are removed and
  nothing is written, to match PySPH's disabled output.
* Threads: with 1 thread PySPH runs its serial build (OpenMP off, its default); with more it gets
  ``--openmp`` (generated code compiled with -fopenmp) and ``OMP_NUM_THREADS``.  The driver reports
  what compyle actually used.
* Resolution: both columns are L x 2L (sphframe L = 0.146 m, PySPH L = 1 m).  sphframe's fluid count
  is exactly (L/dx) x (2L/dx); PySPH's block includes both ends, (L/dx + 1) x (2L/dx + 1).  The
  script takes the integer L/dx for sphframe closest to ``--fluid-particles``, then the integer L/dx
  for PySPH whose fluid count is closest to sphframe's.  Walls are each code's own (sphframe: its
  tank 4L x 3L; PySPH: 4 layers round a 4L x 4L tank), so total counts differ; both are printed and
  throughputs are given on both bases.
* End time: ``--end`` is sphframe's (physical, s).  By default PySPH runs to the same dimensionless
  time T = t sqrt(2g/L), i.e. the same stage of the collapse in its 1 m geometry
  (``--time-match physical`` uses the same seconds instead).

* Load: the load average is printed before and after.  ``--repeat N`` times each code N times
  (alternating) and keeps the fastest.  The process CPU time of the timed part is reported too, with
  ratios on that basis: with 1 thread it is much less sensitive than wall time to other work on a
  shared machine (with more threads it sums the threads, so use the wall-time figures).

Each run appends one row (both codes + ratios) to ``benchmarks/results/pysph_compare.csv``.
"""
from __future__ import annotations

import argparse
import csv
import datetime as _dt
import json
import math
import os
import platform
import subprocess
import sys
import tempfile
import time
import warnings
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
BENCH_HOME = Path.home() / ".cache" / "sphframe-bench"
DEFAULT_VENV = BENCH_HOME / "pysph-venv"
DEFAULT_CSV = REPO / "benchmarks" / "results" / "pysph_compare.csv"
EXAMPLE = REPO / "examples" / "dam_break_2d.yaml"

SF_L = 0.146  # sphframe column width (m); column 2L high
PY_L = 1.0    # PySPH dam_break_2d column width (m); column 2L high
G = 9.81

# Runs inside the PySPH venv.  argv: json config.  Prints one line "PYSPH_RESULT {json}".
PYSPH_DRIVER = r'''
import json, os, sys, time
cfg = json.loads(sys.argv[1])
import numpy as np
from compyle.config import get_config
import pysph
from pysph.examples import dam_break_2d as db

class ConsistentDamBreak2D(db.DamBreak2D):
    """The example, with h and m following --dx/--hdx (the example uses module-level h, m)."""
    def create_particles(self):
        arrays = super().create_particles()
        for pa in arrays:
            pa.h[:] = self.hdx * self.dx
            pa.m[:] = db.ro * self.dx ** 2
        return arrays

t0 = time.perf_counter()
app = ConsistentDamBreak2D(fname="dam_break_2d")
app.setup(cfg["argv"])
setup = time.perf_counter() - t0
solver = app.solver
evals = [0]
for ae in solver.integrator.acceleration_evals:
    orig = ae.compute
    def counted(t, dt, _orig=orig):
        evals[0] += 1
        return _orig(t, dt)
    ae.compute = counted
arrays = {pa.name: pa for pa in app.particles}
fluid, wall = arrays["fluid"], arrays["boundary"]
h0, m0 = float(fluid.h[0]), float(fluid.m[0])
t0, c0 = time.perf_counter(), time.process_time()
solver.solve(False)
wall_time, cpu_time = time.perf_counter() - t0, time.process_time() - c0
x = fluid.get("x")
print("PYSPH_RESULT " + json.dumps(dict(
    version=pysph.__version__, n_fluid=int(fluid.get_number_of_particles()),
    n_total=int(fluid.get_number_of_particles() + wall.get_number_of_particles()),
    steps=int(solver.count), evaluations=int(evals[0]), wall_time=wall_time, cpu_time=cpu_time,
    setup_time=setup,
    t=float(solver.t), dt_last=float(solver.dt), h=h0, m=m0,
    openmp=bool(get_config().use_openmp), front=float(x.max()),
    finite=bool(np.all(np.isfinite(x))))), flush=True)
'''


# ---- resolution matching -------------------------------------------------------------------------
def sf_fluid(n):   # sphframe: n = L/dx columns, 2n rows
    return n * 2 * n


def py_fluid(n):   # PySPH get_2d_block includes both ends
    return (n + 1) * (2 * n + 1)


def closest(count, target):
    n = max(2, round(math.sqrt(target / 2.0)))
    return min(range(max(2, n - 4), n + 5), key=lambda k: (abs(count(k) - target), k))


# ---- install --------------------------------------------------------------------------------------
def venv_python(venv: Path) -> Path:
    return venv / "bin" / "python"


def install(venv: Path):
    t0 = time.perf_counter()
    steps = [
        [sys.executable, "-m", "venv", str(venv)],
        [str(venv_python(venv)), "-m", "pip", "install", "-U", "pip", "setuptools", "wheel"],
        # not declared by pysph but needed to build it / to run its examples
        [str(venv_python(venv)), "-m", "pip", "install", "numpy", "cython", "mako", "h5py", "matplotlib"],
        [str(venv_python(venv)), "-m", "pip", "install", "pysph"],
    ]
    for cmd in steps:
        print("+", " ".join(cmd), flush=True)
        subprocess.run(cmd, check=True)
    print(f"PySPH venv ready in {time.perf_counter() - t0:.0f} s: {venv}", flush=True)


# ---- the two runs ---------------------------------------------------------------------------------
def run_pysph(venv: Path, n_side: int, t_end: float, threads: int, timeout: float):
    py = venv_python(venv)
    if not py.exists():
        sys.exit(f"no PySPH venv at {venv}: run with --install first")
    dx = PY_L / n_side
    home = BENCH_HOME / "home"
    home.mkdir(parents=True, exist_ok=True)
    env = dict(os.environ, HOME=str(home), OMP_NUM_THREADS=str(threads), MPLBACKEND="Agg")
    with tempfile.TemporaryDirectory(prefix="pysph-bench-") as out:
        argv = ["--dx", repr(dx), "--tf", repr(t_end), "--disable-output", "-q", "-d", out]
        if threads > 1:
            argv.append("--openmp")
        cfg = dict(argv=argv)
        driver = Path(out) / "driver.py"
        driver.write_text(PYSPH_DRIVER)
        proc = subprocess.run([str(py), str(driver), json.dumps(cfg)], env=env, cwd=out,
                              capture_output=True, text=True, timeout=timeout)
    for line in proc.stdout.splitlines():
        if line.startswith("PYSPH_RESULT "):
            res = json.loads(line[len("PYSPH_RESULT "):])
            res["dx"], res["n_side"], res["t_end"], res["threads"] = dx, n_side, t_end, threads
            if not res["finite"]:
                sys.exit("PySPH run blew up (non-finite fluid positions)")
            return res
    sys.exit(f"PySPH run failed (rc {proc.returncode}):\n{proc.stdout[-3000:]}\n{proc.stderr[-3000:]}")


REVISION = "?"


def run_sphframe(n_side: int, t_end: float, threads: int, overrides=()):
    global REVISION
    if REVISION == "?":
        REVISION = sphframe_revision()  # taken when sphframe is first imported
    from sphframe.experiment.config import load_experiment
    from sphframe.run.simulation import Simulation
    import numba

    dx = SF_L / n_side
    base = [f"dx={dx!r}", "probes=[]", "output.path=/tmp/sphframe-bench.h5", "output.snapshots=false",
            *overrides]
    t0 = time.perf_counter()
    warm = Simulation(load_experiment(EXAMPLE, base + [f"time.end={t_end!r}", "time.max_steps=3"]))
    warm.run(write=False)
    warmup = time.perf_counter() - t0
    sim = Simulation(load_experiment(EXAMPLE, base + [f"time.end={t_end!r}"]))
    c0 = time.process_time()
    res = sim.run(write=False)
    cpu = time.process_time() - c0
    if res.status != "completed":
        sys.exit(f"sphframe run {res.status}: {res.message}")
    import sphframe
    fluid = sim.state.kind == 0
    return dict(version=getattr(sphframe, "__version__", "?"), revision=REVISION,
                n_fluid=int(sim.state.count(0)), n_total=int(sim.state.n), steps=int(res.steps),
                evaluations=int(sim.evaluations), wall_time=float(res.wall_time), cpu_time=cpu,
                setup_time=warmup, t=float(sim.time), front=float(sim.state.pos[0][fluid].max()),
                h=float(sim.ctx.h), m=float(sim.state.mass[fluid][0]), dx=dx, n_side=n_side, t_end=t_end,
                threads=numba.get_num_threads(),
                threading_layer=_threading_layer())


def _threading_layer():
    try:
        import numba
        return numba.threading_layer()
    except Exception:  # noqa: BLE001 - only reported
        return "?"


def rates(r, clock="wall_time"):
    w = r[clock]
    return dict(particle_steps=r["n_total"] * r["steps"] / w, fluid_steps=r["n_fluid"] * r["steps"] / w,
                particle_evals=r["n_total"] * r["evaluations"] / w,
                fluid_evals=r["n_fluid"] * r["evaluations"] / w)


def sphframe_revision():
    """Short commit of the checkout, '+dirty' when sphframe/ or plugins/ have uncommitted changes."""
    try:
        rev = subprocess.run(["git", "-C", str(REPO), "rev-parse", "--short", "HEAD"], capture_output=True,
                             text=True, check=True).stdout.strip()
        dirty = subprocess.run(["git", "-C", str(REPO), "status", "--porcelain", "--", "sphframe", "plugins"],
                               capture_output=True, text=True, check=True).stdout.strip()
        return rev + ("+dirty" if dirty else "")
    except (OSError, subprocess.CalledProcessError):
        return "?"


def load_avg():
    try:
        return os.getloadavg()
    except OSError:
        return (float("nan"),) * 3


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--install", action="store_true", help="create the PySPH venv and install PySPH")
    ap.add_argument("--venv", type=Path, default=DEFAULT_VENV, help=f"PySPH venv (default {DEFAULT_VENV})")
    ap.add_argument("--threads", type=int, default=1, choices=(1, 2), help="threads for both codes")
    ap.add_argument("--end", type=float, default=0.1, help="sphframe end time in s (default 0.1)")
    ap.add_argument("--time-match", choices=("scaled", "physical"), default="scaled",
                    help="PySPH end time: same T = t sqrt(2g/L) (default) or the same seconds")
    ap.add_argument("--fluid-particles", type=int, default=3200, help="target fluid count (default 3200)")
    ap.add_argument("--repeat", type=int, default=1, help="time each code this often; keep the fastest")
    ap.add_argument("--csv", type=Path, default=DEFAULT_CSV, help="CSV to append to")
    ap.add_argument("--set", action="append", default=[],
                    help="sphframe experiment override, e.g. fast_math=true (default: the example as it is)")
    ap.add_argument("--timeout", type=float, default=3600.0, help="PySPH subprocess timeout (s)")
    args = ap.parse_args(argv)

    if args.install:
        install(args.venv)
    # pin threads before numba is imported (sphframe imports it)
    for var in ("NUMBA_NUM_THREADS", "OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ[var] = str(args.threads)
    warnings.filterwarnings("ignore", category=RuntimeWarning, module="sphframe.registry")

    n_sf = closest(sf_fluid, args.fluid_particles)
    n_py = closest(py_fluid, sf_fluid(n_sf))  # match sphframe's actual count
    t_sf = args.end
    T = t_sf * math.sqrt(2 * G / SF_L)
    t_py = t_sf if args.time_match == "physical" else T / math.sqrt(2 * G / PY_L)
    load0 = load_avg()
    print(f"load average before: {load0[0]:.2f} {load0[1]:.2f} {load0[2]:.2f}  ({os.cpu_count()} CPUs)")
    print(f"sphframe: L/dx = {n_sf}, dx = {SF_L / n_sf:.6g} m, end {t_sf:g} s (T = {T:.3f})")
    print(f"PySPH:    L/dx = {n_py}, dx = {PY_L / n_py:.6g} m, end {t_py:g} s "
          f"(T = {t_py * math.sqrt(2 * G / PY_L):.3f})", flush=True)

    best = {}
    for k in range(args.repeat):
        py = run_pysph(args.venv, n_py, t_py, args.threads, args.timeout)
        print(f"  [{k + 1}] PySPH    {py['steps']} steps in {py['wall_time']:.2f} s "
              f"(set-up incl. code generation {py['setup_time']:.1f} s)", flush=True)
        sf = run_sphframe(n_sf, t_sf, args.threads, args.set)
        print(f"  [{k + 1}] sphframe {sf['steps']} steps in {sf['wall_time']:.2f} s "
              f"(warm-up incl. numba compilation {sf['setup_time']:.1f} s)", flush=True)
        for name, r in (("PySPH", py), ("sphframe", sf)):
            if name not in best or r["wall_time"] < best[name]["wall_time"]:
                best[name] = r
    load1 = load_avg()
    py, sf = best["PySPH"], best["sphframe"]
    rp, rs = rates(py), rates(sf)
    cp, cs = rates(py, "cpu_time"), rates(sf, "cpu_time")

    print()
    print(f"PySPH {py['version']} ({'OpenMP' if py['openmp'] else 'serial'}, OMP_NUM_THREADS="
          f"{py['threads']}); sphframe {sf['version']} at {sf['revision']} (numba threads {sf['threads']}, "
          f"layer {sf['threading_layer']}, overrides {args.set or 'none'})")
    for name, r in (("PySPH", py), ("sphframe", sf)):  # initial h (PySPH's update_h evolves it)
        print(f"{name:9} dx = {r['dx']:.5g} m, h = {r['h']:.5g} m (h/dx = {r['h'] / r['dx']:.3f}), "
              f"fluid particle mass = {r['m']:.5g} kg/m, simulated to t = {r['t']:.5g} s, "
              f"surge front x/L = {r['front'] / (PY_L if name == 'PySPH' else SF_L):.3f}")
    hdr = (f"{'code':9} {'fluid':>6} {'total':>6} {'steps':>6} {'evals':>6} {'wall s':>8} "
           f"{'part-steps/s':>13} {'part-evals/s':>13} {'fluid-steps/s':>14} {'fluid-evals/s':>14}")
    print(hdr)
    print("-" * len(hdr))
    for name, r, q in (("PySPH", py, rp), ("sphframe", sf, rs)):
        print(f"{name:9} {r['n_fluid']:6d} {r['n_total']:6d} {r['steps']:6d} {r['evaluations']:6d} "
              f"{r['wall_time']:8.2f} {q['particle_steps']:13.4g} {q['particle_evals']:13.4g} "
              f"{q['fluid_steps']:14.4g} {q['fluid_evals']:14.4g}")
    ratio = {k: rs[k] / rp[k] for k in rs}
    print(f"sphframe/PySPH, per step:            {ratio['particle_steps']:.3f} (all particles)  "
          f"{ratio['fluid_steps']:.3f} (fluid)")
    print(f"sphframe/PySPH, per force evaluation: {ratio['particle_evals']:.3f} (all particles)  "
          f"{ratio['fluid_evals']:.3f} (fluid)")
    cratio = {k: cs[k] / cp[k] for k in cs}
    print(f"CPU time (process): PySPH {py['cpu_time']:.2f} s, sphframe {sf['cpu_time']:.2f} s; ratios on "
          f"CPU time: per step {cratio['particle_steps']:.3f} / {cratio['fluid_steps']:.3f}, per "
          f"evaluation {cratio['particle_evals']:.3f} / {cratio['fluid_evals']:.3f} (all / fluid)")
    print(f"load average after: {load1[0]:.2f} {load1[1]:.2f} {load1[2]:.2f}")

    row = dict(date=_dt.datetime.now().isoformat(timespec="seconds"), host=platform.node(),
               cpus=os.cpu_count(), load_before=round(load0[0], 2), load_after=round(load1[0], 2),
               threads=args.threads, repeat=args.repeat, time_match=args.time_match,
               target_fluid=args.fluid_particles, T_end=round(T, 4))
    for prefix, r, q in (("pysph", py, rp), ("sf", sf, rs)):
        row.update({f"{prefix}_version": r["version"], f"{prefix}_L_over_dx": r["n_side"],
                    f"{prefix}_dx": r["dx"], f"{prefix}_t_end": r["t_end"],
                    f"{prefix}_fluid": r["n_fluid"], f"{prefix}_total": r["n_total"],
                    f"{prefix}_steps": r["steps"], f"{prefix}_evals": r["evaluations"],
                    f"{prefix}_wall_s": round(r["wall_time"], 4),
                    f"{prefix}_cpu_s": round(r["cpu_time"], 4),
                    f"{prefix}_particle_steps_per_s": round(q["particle_steps"]),
                    f"{prefix}_particle_evals_per_s": round(q["particle_evals"]),
                    f"{prefix}_fluid_steps_per_s": round(q["fluid_steps"]),
                    f"{prefix}_fluid_evals_per_s": round(q["fluid_evals"])})
    row["pysph_openmp"] = py["openmp"]
    row["sf_revision"] = sf["revision"]
    row["sf_overrides"] = " ".join(args.set)
    row.update({f"ratio_{k}": round(v, 4) for k, v in ratio.items()})
    row.update({f"cpu_ratio_{k}": round(v, 4) for k, v in cratio.items()})
    append_row(args.csv, row)
    print(f"appended to {args.csv}")


def append_row(path: Path, row: dict):
    """Append; if the file's columns differ (older version of this script), rewrite it with the union."""
    path.parent.mkdir(parents=True, exist_ok=True)
    rows, fields = [], list(row)
    if path.exists() and path.stat().st_size:
        with open(path, newline="") as f:
            reader = csv.DictReader(f)
            old = list(reader.fieldnames or [])
            if old != fields:
                rows = list(reader)
                fields = old + [k for k in fields if k not in old]
    if rows or not path.exists() or not path.stat().st_size:
        with open(path, "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=fields, restval="")
            w.writeheader()
            w.writerows(rows)
            w.writerow(row)
    else:
        with open(path, "a", newline="") as f:
            csv.DictWriter(f, fieldnames=fields, restval="").writerow(row)


if __name__ == "__main__":
    main()
