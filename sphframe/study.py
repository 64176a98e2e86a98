"""Accuracy against cost: run one validation scene over resolutions and method choices.

``sphframe study dam_break --resolutions 20 30 40 --method paper --method dbc:boundary.type=dynamic``
writes ``<out>/<scene>_study.csv`` and a Pareto chart ``<out>/<scene>_study.png`` (error against
wall time, the non-dominated configurations joined), so a user sees which configuration buys accuracy
cheapest.  Wall time excludes the one-off compilation of each new loop (the first step), which is
recorded separately.

Scenes (each: an experiment file + an error measure computed from the run):

* ``dam_break`` -- RMS relative error of the surge front against Koshizuka & Oka (1996), 0 < T < 3.1;
  resolution = L/dx (column width over particle spacing).
* ``still_water`` -- L2 relative error of the interior pressure against rho g (H - y) after 2 s;
  resolution = H/dx (water depth over particle spacing).
* ``saville`` -- the paper's case 3.1, configuration 1 (``examples/saville_1to3.yaml``, 45 s):
  relative error of the mean overtopping mu over waves 2-6 against the paper's SPHysics value
  (61.2e-3, which the paper finds within 7 % of Saville's measurement); resolution = H/dx (wave
  height 1 m over particle spacing; the paper's dx = 0.05 m is 20).  Minutes per run.
"""
from __future__ import annotations

import csv
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]


@dataclass
class Method:
    name: str
    overrides: list[str]

    @classmethod
    def parse(cls, text: str) -> "Method":
        """``name`` or ``name:path=value,path=value`` (a preset name alone: see PRESETS)."""
        name, _, rest = text.partition(":")
        if not rest:
            if name not in PRESETS:
                raise ValueError(f"--method {text!r}: unknown preset; give name:path=value,... or one of "
                                 f"{sorted(PRESETS)}")
            return cls(name, list(PRESETS[name]))
        return cls(name, [s.strip() for s in rest.split(",") if s.strip()])


PRESETS = {
    "paper": [],  # quadratic, laminar + SPS, repulsive walls, predictor-corrector
    "dbc": ["boundary.type=dynamic"],
    "dbc_artificial": ["boundary.type=dynamic", "viscosity.type=artificial"],
    "wendland": ["kernel.type=wendland_c2"],
    "symplectic": ["integrator.type=symplectic"],
    "paper_fast": ["fast_math=true"],  # the paper's, pair loop compiled with fast-math
    "dbc_artificial_fast": ["boundary.type=dynamic", "viscosity.type=artificial", "fast_math=true"],
    # the wave-propagation settings of docs/validation.md
    "recommended": ["kernel.type=wendland_c2", "h_factor=1.1", "boundary.type=dynamic", "density_diffusion=0.1"],
}


def reference_data(name):
    """A reference CSV of ``validation/data`` as a dict of columns (comment lines start with #)."""
    lines = [l for l in (ROOT / "validation" / "data" / name).read_text().splitlines()
             if l and not l.startswith("#")]
    head = lines[0].split(",")
    rows = np.array([[float(v) for v in l.split(",")] for l in lines[1:]])
    return {h: rows[:, k] for k, h in enumerate(head)}


def _dam_break(resolution: int, overrides, out: Path):
    from .config import load_experiment

    L = 0.146
    exp = load_experiment(ROOT / "examples" / "dam_break_2d.yaml",
                          [f"dx={L / resolution}", "time.end=0.27", "time.output_interval=0.27",
                           f"output.path={out}", "output.overwrite=true"] + list(overrides))

    def error(sim):
        from .output import read_probe

        _, d = read_probe(out, "front")
        T = d[:, 0] * np.sqrt(2 * 9.81 / L)
        ko = reference_data("koshizuka_oka_1996_front.csv")
        e = np.interp(ko["T"], T, d[:, 1] / L) / ko["Z"] - 1.0
        return float(np.sqrt(np.mean(e**2)))

    return exp, error


def _still_water(resolution: int, overrides, out: Path):
    from .config import apply_override, validate

    depth, width = 0.3, 0.4
    dx = depth / resolution
    data = dict(
        name="still_water", dx=dx, sound_speed_coefficient=10.0, shepard_every=30,
        scene=[{"type": "tank", "lower": [0, 0], "upper": [width, 1.5 * depth]},
               {"type": "fluid_block", "lower": [0, 0], "upper": [width, depth]}],
        time={"end": 2.0, "output_interval": 2.0}, output={"path": str(out), "overwrite": True})
    for o in overrides:
        apply_override(data, o)
    exp = validate(data)

    def error(sim):
        s = sim.state
        f = s.kind == 0
        x, y = s.pos[0, f], s.pos[1, f]
        p = sim.pressure()[f]
        surface = y.max() + 0.5 * dx
        ref = sim.ctx.rho0 * 9.81 * (surface - y)
        k = sim.ctx.support
        inner = (x > k) & (x < width - k) & (y > k) & (y < surface - k)
        return float(np.sqrt(np.mean((p[inner] - ref[inner]) ** 2) / np.mean(ref[inner] ** 2)))

    return exp, error


SAVILLE_MU_SPHYSICS = 61.2e-3  # the paper's Table 2, configuration 1; within 7 % of Saville's data


def _saville(resolution: int, overrides, out: Path):
    from .analysis.run import analyse_run
    from .config import load_experiment

    exp = load_experiment(ROOT / "examples" / "saville_1to3.yaml",
                          [f"dx={1.0 / resolution}", "time.end=45.0", "output.snapshots=false",
                           f"output.path={out}", "output.overwrite=true"] + list(overrides))

    def error(sim):
        ov = analyse_run(out, n1=2, n2=6, period=4.73, height=1.0).overtopping[0]
        if ov.mu is None:
            return float("nan")
        return abs(ov.mu / SAVILLE_MU_SPHYSICS - 1.0)

    return exp, error


SCENES = {"dam_break": (_dam_break, "RMS front error vs Koshizuka & Oka", "L/dx"),
          "still_water": (_still_water, "L2 pressure error after 2 s", "H/dx"),
          "saville": (_saville, "|mu / mu_SPHysics - 1|, Saville configuration 1, waves 2-6", "H/dx")}


def run_study(scene: str, resolutions, methods: list[Method], out_dir: Path, log=print):
    import numba

    from .simulation import Simulation, SimulationError

    if scene not in SCENES:
        raise ValueError(f"unknown study scene {scene!r}; choose from {sorted(SCENES)}")
    build, error_label, res_label = SCENES[scene]
    out_dir.mkdir(parents=True, exist_ok=True)
    rows = []
    for m in methods:
        for res in resolutions:
            exp, error = build(int(res), m.overrides, out_dir / f"{scene}_{m.name}_{res}.h5")
            sim = Simulation(exp)
            first = {}
            t_start = time.perf_counter()
            status = "completed"
            try:
                sim.on_step = (lambda: first.setdefault("t", time.perf_counter()))  # first step ends
                sim.run()
                err = error(sim)
            except SimulationError as exc:
                status, err = f"failed: {exc}", float("nan")
            wall = time.perf_counter() - t_start
            compile_s = first.get("t", t_start) - t_start
            row = dict(scene=scene, method=m.name, overrides=" ".join(m.overrides), resolution=res,
                       particles=sim.state.n, fluid=sim.state.count(0), steps=sim.step_count,
                       threads=numba.get_num_threads(),
                       wall_s=round(wall - compile_s, 2), first_step_s=round(compile_s, 2), error=err,
                       status=status)
            log(f"{m.name:>16} {res_label}={res:<4} particles={row['particles']:<7} steps={row['steps']:<6} "
                f"wall={row['wall_s']:>8.1f} s  error={err:.4f}  {status[:60]}")
            rows.append(row)
    csv_path = out_dir / f"{scene}_study.csv"
    with open(csv_path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    png = out_dir / f"{scene}_study.png"
    pareto_chart(rows, png, f"{scene}: {error_label}", res_label)
    return rows, csv_path, png


def pareto_front(rows):
    """Indices of the rows no other row beats on both wall time and error."""
    ok = [i for i, r in enumerate(rows) if np.isfinite(r["error"])]
    front = []
    for i in ok:
        dominated = any(rows[j]["wall_s"] <= rows[i]["wall_s"] and rows[j]["error"] <= rows[i]["error"]
                        and (rows[j]["wall_s"], rows[j]["error"]) != (rows[i]["wall_s"], rows[i]["error"])
                        for j in ok)
        if not dominated:
            front.append(i)
    return sorted(front, key=lambda i: rows[i]["wall_s"])


def pareto_chart(rows, path: Path, title: str, res_label: str):
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError as exc:  # pragma: no cover
        raise RuntimeError("the Pareto chart needs matplotlib: pip install sphframe[plot]") from exc
    fig, ax = plt.subplots(figsize=(6.5, 4.5))
    methods = sorted({r["method"] for r in rows})
    for m in methods:
        sel = [r for r in rows if r["method"] == m and np.isfinite(r["error"])]
        ax.plot([r["wall_s"] for r in sel], [r["error"] for r in sel], "o-", label=m)
        for r in sel:
            ax.annotate(f"{r['resolution']}", (r["wall_s"], r["error"]), fontsize=7,
                        textcoords="offset points", xytext=(3, 3))
    front = pareto_front(rows)
    ax.plot([rows[i]["wall_s"] for i in front], [rows[i]["error"] for i in front], "k--", lw=1,
            label="Pareto front")
    ax.set_xscale("log")
    ax.set_xlabel("wall time (s, compilation excluded)")
    ax.set_ylabel("error")
    ax.set_title(f"{title}\n(labels: {res_label})", fontsize=9)
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
