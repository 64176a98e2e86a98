"""The early-warning monitor's quantities over a run, to choose its levels (docs/stability.md).

    python validation/early_warnings.py                      # the dam break of the first map
    python validation/early_warnings.py --cfl 0.2 --set boundary.type=dynamic ...
    python validation/early_warnings.py --experiment still_water --cfl 0.2 --set time.end=2.0

Runs an experiment (default examples/dam_break_2d.yaml at L/dx = 10, c0 = 20 sqrt(gH), to 0.1 s;
``still_water``: the tank of ``sphframe study still_water`` at H/dx = 10, where dx=0.0146 is replaced by dx=0.03)
once per CFL of --cfl, reading the monitor after every step (the monitor only reads: the run is the
one without it), and prints per run how it ended and, per quantity, its extreme over the run, the
time of that extreme and the first time it crossed each level of --levels-*.
"""
from __future__ import annotations

import argparse
import math
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
DEFAULTS = ["dx=0.0146", "time.end=0.1", "time.output_interval=0.05", "stability.monitor_every=1"]


def record(exp_path, overrides, out):
    """(status, message, rows) of one run; rows: (t, density, pair dx, n near wall, closest wall dx,
    energy growth) after every step."""
    from sphframe.experiment.config import load_experiment
    from sphframe.run.callbacks import Callback
    from sphframe.run.simulation import Simulation, SimulationError

    rows = []

    class Recorder(Callback):  # after the early-warning monitor (monitor_every=1): its energy reference is set
        def after_step(self, sim):
            r = sim.read_monitor()
            rows.append((sim.time, r.density, r.pair, r.wall, r.wall_min, sim.energy_growth(r)))

    defaults = DEFAULTS
    if exp_path == "still_water":
        import yaml

        from sphframe.studies.study import STILL_WATER

        exp_path = Path(out).with_suffix(".yaml")
        exp_path.write_text(yaml.safe_dump(STILL_WATER))
        defaults = ["dx=0.03"] + DEFAULTS[1:]
    exp = load_experiment(exp_path, defaults + list(overrides) + [f"output.path={out}", "output.overwrite=true"])
    sim = Simulation(exp, callbacks=[Recorder()])
    try:
        result = sim.run(warn=None)
        return result.status, result.message, rows
    except SimulationError as exc:
        return "failed", str(exc), rows


def first_crossing(rows, col, level, above):
    for row in rows:
        v = row[col]
        if (v > level) if above else (v < level):
            return row[0]
    return None


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--experiment", default=str(ROOT / "examples" / "dam_break_2d.yaml"))
    ap.add_argument("--cfl", default="1.0,0.2", help="comma-separated CFL numbers, one run each")
    ap.add_argument("--set", action="append", default=[], help="further overrides path=value")
    ap.add_argument("--levels-density", default="0.02,0.03,0.05,0.1")
    ap.add_argument("--levels-pair", default="0.5,0.3")
    ap.add_argument("--levels-wall", default="0.5,0.25,0.1")
    ap.add_argument("--levels-energy", default="0.01,0.05,0.1")
    args = ap.parse_args()
    fmt = lambda t: "-" if t is None else f"{t:.4f}"  # noqa: E731
    with tempfile.TemporaryDirectory() as tmp:
        for cfl in args.cfl.split(","):
            status, message, rows = record(args.experiment, [f"integrator.cfl={cfl}"] + args.set,
                                           Path(tmp) / f"run_{cfl}.h5")
            print(f"== CFL {cfl} {' '.join(args.set)}: {status} {message[:110]}")
            if not rows:
                continue
            t_end = rows[-1][0]
            print(f"   {len(rows)} steps to t = {t_end:.4f} s")
            for name, col, levels, above in (("max|rho/rho0-1|", 1, args.levels_density, True),
                                             ("min pair (dx)", 2, args.levels_pair, False),
                                             ("closest to wall (dx)", 4, args.levels_wall, False),
                                             ("energy growth", 5, args.levels_energy, True)):
                vals = [r[col] for r in rows if not math.isnan(r[col])]
                if not vals:
                    print(f"   {name:22s} not checked")
                    continue
                ext = max(vals) if above else min(vals)
                t_ext = next(r[0] for r in rows if r[col] == ext)
                firsts = ", ".join(f"{'>' if above else '<'} {lv}: {fmt(first_crossing(rows, col, float(lv), above))}"
                                   for lv in levels.split(","))
                print(f"   {name:22s} extreme {ext:.4g} at t = {t_ext:.4f}; first {firsts}")
            # the last steps before the end, for a blow-up
            for r in rows[-3:]:
                print(f"   t = {r[0]:.5f}: density {r[1]:.4g}, pair {r[2]:.3g} dx, near wall {r[3]}, "
                      f"closest {r[4]:.3g} dx, energy growth {r[5]:.4g}")


if __name__ == "__main__":
    main()
