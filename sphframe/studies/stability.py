"""Stability maps: where each method fails.  A sweep of a stress scene over two (or more) axes and
methods, each run classified by :mod:`sphframe.analysis.outcomes`, a map chart per method and the stable
envelope: for each method and each value of the other axes, the largest value of the first axis
whose run is acceptable (``stable`` by default; ``--accept stable,noisy`` to tolerate noise).

``sphframe stability EXP --axis integrator.cfl=0.1,0.2,0.4,0.8 --axis sound_speed_coefficient=5,10,20
--method paper --method recommended --out DIR`` writes, in ``DIR``:

* the sweep (``runs/``, ``results.csv``: cached and resumable like every sweep);
* ``stability.csv``: one row per run: method, the axis values, the outcome, the first time of each
  event (s), the smallest pair distance (dx), the density noise (rho0), the early warnings
  (quantity@time s), wall time, particles;
* ``envelope.csv``: per method and value of the other axes, the largest acceptable value of the
  first axis (empty when none is);
* ``stability_<method>.png``: the first axis against the second, colour = outcome, marker area =
  wall time.
"""
from __future__ import annotations

import csv
import math
from pathlib import Path

from sphframe.experiment.config import ExperimentError
from sphframe.studies.sweep import is_finite_number
from sphframe.analysis.outcomes import SEVERITY, Thresholds, classify

COLOURS = {"stable": "#2ca02c", "noisy": "#bcbd22", "clumped": "#ff7f0e", "lost": "#9467bd",
           "penetrated": "#8c564b", "blew_up": "#d62728", "invalid": "#7f7f7f", "error": "#000000"}
_METRICS = ["outcome", "min_pair_distance", "density_noise", "n_lost", "wall_time"]


def stability_rows(result, axes: list[str], thresholds: Thresholds) -> list[dict]:
    """One row per point: the axis values and what happened (from the run files)."""
    rows = []
    for r in result.rows:
        row = {"method": r.get("method", ""), **{a: r[a] for a in axes}, "key": r["key"]}
        path = result.csv.parent / "runs" / f"{r['key']}.h5"
        if r["status"] in ("invalid", "error", "pending") or not path.exists():
            row.update(outcome=r["status"], detail=(str(r.get("message", "")).splitlines() or [""])[-1])
        else:
            c = classify(path, thresholds)
            row.update(outcome=c.outcome, min_pair_dx=c.min_pair, paired_fraction=c.max_paired,
                       density_noise=c.max_noise,
                       **{f"t_{name}": c.first(name) for name in SEVERITY[1:]},
                       detail="; ".join(f"{k}: {v[1]}" for k, v in c.events.items()),
                       warnings=" ".join(f"{q}@{t:.4g}" for q, t, _ in c.warnings))
        row.update(wall_s=r.get("wall_s"), particles=r.get("particles"))
        rows.append(row)
    return rows


def envelope(rows, axes: list[str], accept: set[str]) -> list[dict]:
    """Per method and value of the other axes: the largest value of ``axes[0]`` whose outcome is
    in ``accept`` (None when no run is)."""
    first, others = axes[0], axes[1:]
    groups: dict = {}
    for r in rows:
        groups.setdefault((r["method"], *(r[a] for a in others)), []).append(r)
    out = []
    for key, sel in groups.items():
        ok = [r[first] for r in sel if r["outcome"] in accept]
        fails = sorted({r["outcome"] for r in sel if r["outcome"] not in accept})
        out.append({"method": key[0], **dict(zip(others, key[1:])),
                    f"largest_acceptable_{first}": max(ok) if ok else None,
                    "tried": " ".join(str(r[first]) for r in sel), "failures": " ".join(fails)})
    return out


def _panels(rows, axes: list[str]) -> list[tuple[str, list]]:
    """The rows grouped by the values of the axes beyond the second (one map panel each)."""
    groups: dict = {}
    for r in rows:
        groups.setdefault(tuple(r[a] for a in axes[2:]), []).append(r)
    return [(", ".join(f"{a}={v}" for a, v in zip(axes[2:], key)), sel) for key, sel in groups.items()]


def map_chart(path: Path, rows, axes: list[str], method: str):
    """The first axis against the second (or against nothing), colour = outcome, area = wall time;
    one panel per value of the further axes."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    sel = [r for r in rows if r["method"] == method]
    panels = _panels(sel, axes)
    fig, axs = plt.subplots(1, len(panels), figsize=(4.2 * len(panels) + 1.8, 4.2), squeeze=False)
    walls = [float(r["wall_s"]) for r in sel if is_finite_number(r.get("wall_s"))] or [1.0]
    for ax, (title, pts_all) in zip(axs[0], panels):
        for outcome in list(SEVERITY) + ["invalid", "error"]:
            pts = [r for r in pts_all if r["outcome"] == outcome]
            if not pts:
                continue
            xs = [float(r[axes[0]]) for r in pts]
            ys = [float(r[axes[1]]) if len(axes) > 1 else 0.0 for r in pts]
            area = [30 + 300 * (float(r["wall_s"]) / max(walls) if is_finite_number(r.get("wall_s")) else 0.1)
                    for r in pts]
            ax.scatter(xs, ys, s=area, c=COLOURS[outcome], label=outcome, edgecolors="k", linewidths=0.5)
        ax.set_xlabel(axes[0])
        ax.set_ylabel(axes[1] if len(axes) > 1 else "")
        ax.set_title(title, fontsize=9)
        ax.grid(alpha=0.3)
    handles = {h.get_label(): h for ax in axs[0] for h in ax.collections}
    fig.legend(list(handles.values()), list(handles), fontsize=7, loc="center right")
    fig.suptitle(f"{method or 'base'}: outcome (colour), wall time (area, largest {max(walls):.0f} s)", fontsize=9)
    fig.tight_layout(rect=(0, 0, 1 - 1.6 / fig.get_figwidth(), 1))
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def _write(path: Path, rows: list[dict]):
    """As sweep tables are: aside, then renamed into place; an OutputError naming it if it cannot be."""
    from sphframe.studies.sweep import write_table

    write_table(path, rows, list(dict.fromkeys(k for r in rows for k in r)))


def _write_all(out: Path, rows, axes, accept):
    _write(out / "stability.csv", rows)
    env = envelope(rows, axes, set(accept))
    _write(out / "envelope.csv", env)
    charts = [map_chart(out / f"stability_{m or 'base'}.png", rows, axes, m)
              for m in dict.fromkeys(r["method"] for r in rows)]
    return env, charts


def restate(out, accept=("stable",), thresholds: Thresholds | None = None):
    """Classify the runs of an existing map folder again (other thresholds, a newer classifier)
    and rewrite ``stability.csv``, ``envelope.csv`` and the charts; nothing is run.  The axes and
    points come from the folder's ``sweep.json`` and ``results.csv``."""
    import json
    from types import SimpleNamespace

    out = Path(out)
    try:
        axes = list(json.loads((out / "sweep.json").read_text())["grid"])
        with open(out / "results.csv", newline="") as f:
            table = [r for r in csv.DictReader(f) if r.get("source") != "earlier sweep"]  # the map's points only
    except (OSError, ValueError, KeyError) as exc:
        raise ExperimentError(f"--restate: {out} is not a finished map folder ({exc})") from None
    for r in table:  # the CSV's text back to numbers where the axis is numeric
        for a in axes:
            try:
                r[a] = float(r[a])
            except ValueError:
                pass
    rows = stability_rows(SimpleNamespace(rows=table, csv=out / "results.csv"), axes, thresholds or Thresholds())
    env, charts = _write_all(out, rows, axes, accept)
    return rows, env, charts


def run_stability(spec, out, accept=("stable",), thresholds: Thresholds | None = None, base_dir=".",
                  log=print, quiet=False):
    """Run the sweep ``spec`` (its grid: the map's axes, the first one enveloped) with the
    stability metrics, classify every run, write the files of the module docstring."""
    from sphframe.studies.sweep import run_sweep

    axes = list(spec.grid)
    if not axes:
        raise ExperimentError("stability: give at least one --axis PATH=V1,V2,...")
    unknown = set(accept) - set(SEVERITY)
    if unknown:
        raise ExperimentError(f"--accept: unknown outcome(s) {sorted(unknown)}; choose from {list(SEVERITY)}")
    th = thresholds or Thresholds()
    names = {m if isinstance(m, str) else m.get("type") for m in spec.metrics}
    spec.metrics = list(spec.metrics) + [{"type": m, "clump": th.clump, "noise": th.noise, "paired": th.paired}
                                         if m in ("outcome", "min_pair_distance", "density_noise") else m
                                         for m in _METRICS if m not in names]
    out = Path(out)
    result = run_sweep(spec, out, base_dir=base_dir, log=log, quiet=quiet)
    rows = stability_rows(result, axes, th)
    env, charts = _write_all(out, rows, axes, accept)
    return rows, env, charts
