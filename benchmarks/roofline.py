"""Roofline of the composed pair loop: operations and bytes per listed pair, the rate achieved, and the
fraction of this machine's peak.

    python benchmarks/roofline.py                        # the paper's physics, 100k fluid particles, 2 threads
    python benchmarks/roofline.py --method recommended_h15 --size 20000 --threads 1

Three measurements, each with its method:

* **Operations and bytes per listed pair, counted.**  A child process runs the main pair pass
  (``core.engine._particle_rates``, the plugins' pieces inlined as in the compiled loop) as plain
  Python with ``NUMBA_DISABLE_JIT=1`` on a small dam break (about 600 fluid particles, the same physics),
  its arrays wrapped so that every element read or written is counted with its size, and every value
  read a float that counts the arithmetic done with it (+, -, *, / and sqrt count one operation each;
  comparisons, negation and abs none).  Divided by the pairs of the Verlet list, that is what the
  compiled loop executes per listed pair (strict float64 fuses nothing).
* **Rate achieved.**  The compiled rates (every pass of an evaluation, the list fresh) timed on the
  dam break at ``--size`` fluid particles: operations per pair x listed pairs / time per evaluation.
* **Peak.**  cores x clock x SIMD lanes x 2 (fused multiply-add) x 2 (FMA units per core, the x86 cores
  of the last decade), lanes from the CPU flags (avx512f: 8 float64, avx/avx2: 4, else 2; float32
  twice that), the clock the largest "cpu MHz" of /proc/cpuinfo (a VM reports its nominal clock).
  Whether the pair loop is vectorised is read from numba's assembly of the compiled rates: its square
  root (the only one in the rates) packed (``sqrtpd``) or scalar (``sqrtsd``); the packed and scalar
  arithmetic instructions of all the passes are counted beside it.

Time only while nothing else runs on the machine.
"""
from __future__ import annotations

import argparse
import json
import math
import os
import re
import subprocess
import sys
import tempfile
import time
import types
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
L = 0.146  # the dam break's water column width (m)
COUNT_FLUID = 600  # fluid particles of the counted run


# ---- the count (child process, NUMBA_DISABLE_JIT=1) --------------------------------------------------
class Tally:
    flops = 0
    loaded = 0  # bytes of array elements read
    stored = 0  # ... written


class CountedFloat(float):
    """A float that counts the arithmetic done with it."""


def _op(fn):
    def method(self, other):
        Tally.flops += 1
        return CountedFloat(fn(float(self), float(other)))

    return method


for _name, _fn in [("add", lambda a, b: a + b), ("sub", lambda a, b: a - b), ("mul", lambda a, b: a * b),
                   ("truediv", lambda a, b: a / b), ("radd", lambda a, b: b + a), ("rsub", lambda a, b: b - a),
                   ("rmul", lambda a, b: b * a), ("rtruediv", lambda a, b: b / a)]:
    setattr(CountedFloat, f"__{_name}__", _op(_fn))
CountedFloat.__neg__ = lambda self: CountedFloat(-float(self))
CountedFloat.__abs__ = lambda self: CountedFloat(abs(float(self)))


def _counted_pow(self, other):
    Tally.flops += 1
    return CountedFloat(float(self) ** float(other))


CountedFloat.__pow__ = _counted_pow


class CountedArray(np.ndarray):
    """An array whose element reads and writes are tallied (floats come out as CountedFloat)."""

    def __getitem__(self, key):
        value = np.ndarray.__getitem__(self, key)
        if isinstance(value, np.ndarray):
            return value
        Tally.loaded += self.itemsize
        return CountedFloat(value) if self.dtype.kind == "f" else int(value)

    def __setitem__(self, key, value):
        Tally.stored += self.itemsize
        np.ndarray.__setitem__(self, key, float(value) if isinstance(value, float) else value)


def _counting_math():
    def sqrt(x):
        Tally.flops += 1
        return CountedFloat(math.sqrt(float(x)))

    names = {k: getattr(math, k) for k in dir(math) if not k.startswith("_")}
    return types.SimpleNamespace(**{**names, "sqrt": sqrt})


def count(overrides: list[str]) -> dict:
    """Operations and bytes per listed pair of the main pass (see the module docstring)."""
    from sphframe.core import engine
    from sphframe.experiment.config import load_experiment
    from sphframe.interfaces import PairArrays
    from sphframe.run.simulation import Simulation

    dx = L / math.sqrt(COUNT_FLUID / 2.0)
    exp = load_experiment(ROOT / "examples" / "dam_break_2d.yaml",
                          [*overrides, f"dx={dx}", "probes=[]", "output.snapshots=false"])
    sim = Simulation(exp)
    m = sim.model
    m.compute_rates()  # the list, the EoS arrays and the lagged stress of a real evaluation
    parts = engine._build_parts(m.kernel, m.viscosity, m.boundary, m.terms, m.ctx, None)
    counting = _counting_math()
    from sphframe import interfaces
    for mod in {sys.modules[type(p).__module__] for p in (m.kernel, m.viscosity, m.boundary, *m.terms)} | {engine, interfaces}:
        if hasattr(mod, "math"):
            mod.math = counting
    pass_i = engine._particle_rates(parts, m.ctx)
    s, r = m.state, m.rates
    arrays = [s.pos, s.vel, s.rho, s.mass, s.kind, s.normal, s.spacing, s.depth, r.press, r.csound, r.prho2,
              r.vol, r.tau, r.vgrad, m._nbr, m._nnb, r.acc, r.drho, r.xsph, r.sig, r.flags]
    wrapped = [np.array(a).view(CountedArray) for a in arrays]
    P = PairArrays(*(wrapped[k] for k in (0, 1, 2, 3, 4, 11, 8, 9)))
    fields = np.array(s.extra).view(CountedArray)
    rows = np.flatnonzero((s.kind == 0) | bool(m.boundary.fluid_like))
    Tally.flops = Tally.loaded = Tally.stored = 0
    for i in rows:
        pass_i(int(i), *wrapped, P, fields)
    pairs = int(m._nnb[rows].sum())
    return dict(pairs=pairs, particles=len(rows), flops=Tally.flops / pairs, loaded=Tally.loaded / pairs,
                stored=Tally.stored / pairs)


# ---- the rate (child process, compiled) ---------------------------------------------------------------
def rate(overrides: list[str], n_fluid: int, threads: int, repeats: int) -> dict:
    import numba

    from sphframe.experiment.config import load_experiment
    from sphframe.run.simulation import Simulation

    numba.set_num_threads(threads)
    dx = L / math.sqrt(n_fluid / 2.0)
    exp = load_experiment(ROOT / "examples" / "dam_break_2d.yaml",
                          [*overrides, f"dx={dx}", "probes=[]", "output.snapshots=false", "time.end=10"])
    sim = Simulation(exp)
    sim.sort_memory()
    for _ in range(3):  # compile, then settle a few steps
        sim.time += sim.integrator.step(sim)
    m = sim.model
    m.update_neighbours()
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        m.compute_rates()
        times.append(time.perf_counter() - t0)
    rows = (m.state.kind == 0) | bool(m.boundary.fluid_like)
    asm = "\n".join(m.physics.rates.inspect_asm().values())
    arith = r"v?(?:add|sub|mul|div|sqrt|fmadd\w*|fmsub\w*|fnmadd\w*|fnmsub\w*)"
    return dict(seconds=float(np.median(times)), pairs=int(m._nnb[rows].sum()), n=m.state.n,
                packed=len(re.findall(arith + r"p[ds]\s", asm)), scalar=len(re.findall(arith + r"s[ds]\s", asm)),
                sqrt_packed=len(re.findall(r"sqrtp[ds]\s", asm)), sqrt_scalar=len(re.findall(r"sqrts[ds]\s", asm)))


# ---- the peak -----------------------------------------------------------------------------------------
def peak() -> dict:
    flags, mhz = set(), 0.0
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("flags") and not flags:
                    flags = set(line.split(":", 1)[1].split())
                elif line.startswith("cpu MHz"):
                    mhz = max(mhz, float(line.split(":", 1)[1]))
    except OSError:
        pass
    lanes = 8 if "avx512f" in flags else 4 if ("avx2" in flags or "avx" in flags) else 2
    fma = 2 if "fma" in flags else 1
    cores = os.cpu_count() or 1
    ghz = mhz / 1e3
    f64 = cores * ghz * lanes * fma * 2
    return dict(cores=cores, ghz=ghz, lanes64=lanes, fma=fma == 2, peak64=f64, peak32=2 * f64,
                simd="avx512f" if lanes == 8 else "avx2" if "avx2" in flags else "avx" if lanes == 4 else "sse2")


def _child(what: str, args) -> dict:
    env = dict(os.environ, NUMBA_NUM_THREADS=str(args.threads))
    if what == "count":
        env["NUMBA_DISABLE_JIT"] = "1"
    else:  # compiled afresh, so that numba has the assembly to read (a loop loaded from the cache has none)
        env["NUMBA_CACHE_DIR"] = tempfile.mkdtemp(prefix="sphframe-roofline-")
    cmd = [sys.executable, __file__, "--child", what, "--size", str(args.size), "--threads", str(args.threads),
           "--repeats", str(args.repeats), "--method", args.method]
    for s in args.set:
        cmd += ["--set", s]
    res = subprocess.run(cmd, capture_output=True, text=True, env=env)
    if res.returncode != 0:
        sys.exit(res.stderr[-3000:])
    return json.loads(res.stdout.strip().splitlines()[-1])


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--method", default="paper", help="a preset (default: the paper's physics)")
    ap.add_argument("--set", action="append", default=[], help="experiment override on top of the preset")
    ap.add_argument("--size", type=int, default=100_000, help="fluid particles of the timed run")
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--repeats", type=int, default=20, help="evaluations timed (the median is kept)")
    ap.add_argument("--child", choices=["count", "rate"], help=argparse.SUPPRESS)
    args = ap.parse_args()
    from sphframe.experiment.presets import Method

    overrides = [*Method.parse(args.method).overrides, *args.set]
    if args.child == "count":
        print(json.dumps(count(overrides)))
        return
    if args.child == "rate":
        print(json.dumps(rate(overrides, args.size, args.threads, args.repeats)))
        return
    c = _child("count", args)
    t = _child("rate", args)
    p = peak()
    bytes_pp = c["loaded"] + c["stored"]
    achieved = c["flops"] * t["pairs"] / t["seconds"] / 1e9
    print(f"physics: --method {args.method} {' '.join(args.set)}; load average {os.getloadavg()[0]:.2f}")
    print(f"per listed pair (counted on {c['particles']} particles, {c['pairs']} pairs): {c['flops']:.1f} "
          f"floating-point operations, {c['loaded']:.0f} bytes read and {c['stored']:.1f} written "
          f"(intensity {c['flops'] / bytes_pp:.2f} flop/byte)")
    print(f"rates at {t['n']} particles, {args.threads} threads: {1e3 * t['seconds']:.2f} ms per evaluation, "
          f"{t['pairs'] / 1e6:.2f} M listed pairs: {t['pairs'] / t['seconds'] / 1e6:.0f} M pairs/s, "
          f"{achieved:.2f} GFLOP/s")
    print(f"peak: {p['cores']} cores x {p['ghz']:.2f} GHz x {p['lanes64']} float64 lanes ({p['simd']}) x "
          f"{2 if p['fma'] else 1} (FMA) x 2 units = {p['peak64']:.0f} GFLOP/s float64, {p['peak32']:.0f} float32")
    share = min(args.threads, p["cores"]) / p["cores"]  # of the peak, the cores the threads can use
    print(f"roofline: the pair loop at {100 * achieved / p['peak64']:.1f} % of the float64 peak "
          f"({100 * achieved / (p['peak64'] * share):.1f} % of the {args.threads} threads' share), "
          f"{100 * achieved / p['peak32']:.1f} % of the float32 peak")
    print(f"pair loop vectorised: {'yes' if t['sqrt_packed'] else 'no'} (its square root, the only one in the "
          f"rates, is {t['sqrt_packed']} packed / {t['sqrt_scalar']} scalar instructions; all passes: "
          f"{t['packed']} packed and {t['scalar']} scalar floating-point arithmetic instructions)")


if __name__ == "__main__":
    main()
