"""Accuracy against cost: run one validation scene over resolutions and method choices.

A study is a preset of the sweep engine (:mod:`sphframe.studies.sweep`): the scene's experiment, a ``method``
axis (presets or overrides) and a ``dx`` axis, and the scene's error as the metric; its runs are
cached in ``<out>/<scene>/runs`` like any sweep's, so a study run again runs only what is missing.

``sphframe study dam_break --resolutions 20 30 40 --method paper --method dbc:boundary.type=dynamic``
writes ``<out>/<scene>_study.csv`` and a Pareto chart ``<out>/<scene>_study.png`` (error against
wall time, the non-dominated configurations joined), so a user sees which configuration buys accuracy
cheapest.  Wall time excludes the one-off compilation of each new loop (the first step), which is
recorded separately; runs go one at a time unless ``workers`` > 1 (side-by-side runs share the cores
and the memory bandwidth, so their wall times are not those of a quiet machine).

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
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from sphframe.analysis.reference import reference_data  # noqa: F401  (re-exported: validation scripts read it here)
from sphframe.experiment.presets import PRESETS, Method  # noqa: F401  (re-exported: the study's methods)

ROOT = Path(__file__).resolve().parents[2]


@dataclass
class Scene:
    """A study scene: a base experiment (a file of the project or a mapping), overrides for every
    run, the length that turns a resolution into dx (dx = scale / resolution) and the error metric."""

    experiment: str | dict
    overrides: list[str]
    scale: float
    metric: dict
    error_label: str
    res_label: str

    def base(self):
        return str(ROOT / self.experiment) if isinstance(self.experiment, str) else self.experiment


STILL_WATER = dict(
    name="still_water", dx=0.3 / 10, sound_speed_coefficient=10.0, shepard_every=30,
    scene=[{"type": "tank", "lower": [0, 0], "upper": [0.4, 0.45]},
           {"type": "fluid_block", "lower": [0, 0], "upper": [0.4, 0.3]}],
    time={"end": 2.0, "output_interval": 2.0})

SAVILLE_MU_SPHYSICS = 61.2e-3  # the paper's Table 2, configuration 1; within 7 % of Saville's data

SCENES = {
    "dam_break": Scene("examples/dam_break_2d.yaml", ["time.end=0.27", "time.output_interval=0.27"], 0.146,
                       {"type": "front_rms", "name": "error", "length": 0.146},
                       "RMS front error vs Koshizuka & Oka", "L/dx"),
    "still_water": Scene(STILL_WATER, [], 0.3, {"type": "hydrostatic_error", "name": "error"},
                         "L2 pressure error after 2 s", "H/dx"),
    "saville": Scene("examples/saville_1to3.yaml", ["time.end=45.0", "output.snapshots=false"], 1.0,
                     {"type": "mu", "name": "error", "n1": 2, "n2": 6, "period": 4.73, "height": 1.0,
                      "relative_to": SAVILLE_MU_SPHYSICS},
                     "|mu / mu_SPHysics - 1|, Saville configuration 1, waves 2-6", "H/dx"),
}


def study_sweep(scene: str, resolutions, methods: list[Method], workers: int = 1, threads: int = 1):
    """The sweep a study runs: methods x dx = scale / resolution, the scene's error metric."""
    from sphframe.studies.sweep import SweepSpec

    if scene not in SCENES:
        raise ValueError(f"unknown study scene {scene!r}; choose from {sorted(SCENES)}")
    sc = SCENES[scene]
    return SweepSpec(experiment=sc.base(), set=sc.overrides,
                     grid={"dx": [sc.scale / float(r) for r in resolutions]},
                     methods={m.name: m.overrides for m in methods}, metrics=[sc.metric],
                     workers=workers, threads_per_worker=threads)


def run_study(scene: str, resolutions, methods: list[Method], out_dir: Path, log=print, workers: int = 1,
              threads: int = 1):
    """Run the study as a sweep in ``out_dir/<scene>`` (cached, resumable), then write
    ``<scene>_study.csv`` and the Pareto chart ``<scene>_study.png`` in ``out_dir``."""
    from sphframe.studies.sweep import run_sweep

    spec = study_sweep(scene, resolutions, methods, workers, threads)
    sc = SCENES[scene]
    result = run_sweep(spec, Path(out_dir) / scene, log=log)
    overrides = {m.name: " ".join(m.overrides) for m in methods}
    rows = []
    for r in result.rows:
        wall, first = _num(r.get("wall_s")), _num(r.get("first_step_s"))
        rows.append(dict(scene=scene, method=r["method"], overrides=overrides[r["method"]],
                         resolution=round(sc.scale / float(r["dx"]), 6), particles=r.get("particles"),
                         fluid=r.get("fluid"), steps=r.get("steps"), threads=r.get("threads"),
                         wall_s=round(wall - first, 2), first_step_s=round(first, 2),
                         error=_num(r.get("error")), status=_status(r)))
    csv_path = Path(out_dir) / f"{scene}_study.csv"
    with open(csv_path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    png = Path(out_dir) / f"{scene}_study.png"
    pareto_chart(rows, png, f"{scene}: {sc.error_label}", sc.res_label)
    return rows, csv_path, png


def _num(v) -> float:
    try:
        return float(v)
    except (TypeError, ValueError):
        return float("nan")


def _status(row) -> str:
    return "completed" if row["status"] == "completed" else f"{row['status']}: {row.get('message', '')}"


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
