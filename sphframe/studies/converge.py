"""The convergence advisor: run an experiment at several particle spacings (a sweep over ``dx``),
then give each metric's apparent order, Richardson extrapolation and Grid Convergence Index
(:mod:`sphframe.studies.convergence`, Celik et al. 2008) and the coarsest spacing whose value lies within a
tolerance of the extrapolated one, with what it saves in wall time against the finest.

``sphframe converge EXP --metric mu --dx 0.2 0.14 0.1 0.07`` (or ``--start 0.2 --ratio 1.41
--levels 4``: dx = start / ratio^k) writes, in ``--out``:

* ``runs/``, ``results.csv`` -- the sweep (cached: levels that already ran are reused, so adding a
  finer level runs only that one);
* ``convergence.csv`` -- one row per metric, combination of the other axes (method, variants) and
  level: dx, value, wall time;
* ``convergence_summary.csv`` -- one row per metric and combination: the kind of sequence, p, the
  extrapolated value, the GCI (relative) and band (absolute), the recommended dx, its deviation and
  wall-time saving, and a note;
* ``convergence_<metric>[_<axis values>].png`` -- the metric against dx with the extrapolated value and
  the band, and the wall time per level.

Wall times leave out each run's first step (the one-off compilation of a new loop).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

from sphframe.experiment.config import ExperimentError
from sphframe.studies.sweep import is_finite_number
from sphframe.studies.convergence import convergence_chart, convergence_table, recommend_level


def ladder(dx=None, start=None, ratio=None, levels=None) -> list[float]:
    """The particle spacings (m): the list given, or start / ratio^k for k < levels."""
    if dx:
        values = [float(v) for v in dx]
    elif start is not None and ratio is not None and levels is not None:
        if not (ratio > 1.0 and levels >= 3 and start > 0.0):
            raise ExperimentError("--start/--ratio/--levels: need start > 0 m, ratio > 1, levels >= 3")
        values = [start / ratio**k for k in range(int(levels))]
    else:
        raise ExperimentError("converge: give --dx D1 D2 D3 ... or --start D --ratio R --levels N")
    if len(set(values)) < 3 or min(values) <= 0.0:
        raise ExperimentError(f"converge: need at least 3 different positive spacings dx (m), got {values}")
    return sorted(set(values), reverse=True)


@dataclass
class Series:
    metric: str
    unit: str
    group: dict  # the other axes' values (method, variants, grid axes other than dx)
    dx: list
    values: list
    walls: list
    rows: list  # the sweep rows behind it

    def tag(self) -> str:
        return "_".join([self.metric, *(str(v) for v in self.group.values())])


def series_of(rows, metrics, axes) -> list[Series]:
    """Per metric and combination of the other axes, the levels whose run completed with a finite
    value, coarse to fine."""
    groups = list(dict.fromkeys(tuple(r.get(a) for a in axes) for r in rows))
    out = []
    for m in metrics:
        for g in groups:
            sel = [r for r in rows if tuple(r.get(a) for a in axes) == g and r["status"] == "completed"
                   and is_finite_number(r.get(m.name))]
            sel.sort(key=lambda r: -float(r["dx"]))
            walls = [max(float(r["wall_s"]) - float(r.get("first_step_s") or 0.0), 1e-3) for r in sel]
            out.append(Series(m.name, m.unit, dict(zip(axes, g)), [float(r["dx"]) for r in sel],
                              [float(r[m.name]) for r in sel], walls, sel))
    return out


def assess(series: Series, tolerance: float, out: Path) -> dict:
    """GCI, advice and chart of one series; a summary row (with the reason when it has < 3 levels)."""
    row = {"metric": series.metric, **series.group, "levels": len(series.dx)}
    if len(series.dx) < 3:
        row["note"] = (f"only {len(series.dx)} level(s) completed with a finite value: need 3 "
                       "(see results.csv for why the others are missing)")
        return row
    table = convergence_table(series.dx, series.values)
    g = table.finest
    advice = recommend_level(series.dx, series.values, series.walls, table, tolerance)
    chart = out / f"convergence_{series.tag()}.png"
    convergence_chart(chart, series.dx, series.values, series.walls, table, series.metric,
                      "" if series.unit == "-" else series.unit)
    row.update(kind=g.kind, p=g.p, phi_fine=g.phi[0], phi_ext=g.phi_ext, gci_fine=g.gci_fine, band=g.band,
               p_triples=" ".join(f"{t.p:.3g}" for t in table.triples), recommended_dx=advice.h,
               recommended_value=advice.value, deviation=advice.deviation, wall_recommended_s=advice.wall,
               wall_finest_s=advice.finest_wall, saving=advice.saving_fraction,
               note=f"{g.note}; advice: {advice.note}", chart=chart.name)
    return row


def write_csv(path: Path, rows: list[dict]) -> None:
    """A table written aside and renamed into place; one that cannot be written (a folder in its
    place, a full disk) is an OutputError naming it."""
    from sphframe.studies.sweep import write_table

    write_table(path, rows, list(dict.fromkeys(k for r in rows for k in r)))


def run_convergence(spec, out: Path, tolerance: float = 0.05, base_dir=".", log=print, quiet=False):
    """Run the sweep ``spec`` (its grid holds ``dx``), then assess every metric; returns the
    summary rows and writes the files of the module docstring."""
    from sphframe.studies.sweep import build_metrics, run_sweep

    if not (math.isfinite(tolerance) and 0.0 < tolerance < 1.0):
        raise ExperimentError(f"--tolerance {tolerance}: give a fraction in (0, 1), e.g. 0.05 for 5 %")
    if not spec.metrics:
        raise ExperimentError("converge: give at least one --metric (see `sphframe plugins`, family metric)")
    out = Path(out)
    result = run_sweep(spec, out, base_dir=base_dir, log=log, quiet=quiet)
    metrics = build_metrics(spec.metrics)
    axes = [a for a in result.rows[0] if a not in ("point", "dx") and a in _axis_labels(spec)]
    all_series = series_of(result.rows, metrics, axes)
    levels = [dict(metric=s.metric, **s.group, dx=dx, particles=r.get("particles"), value=v, wall_s=w,
                   threads=r.get("threads"), key=r["key"])
              for s in all_series for dx, v, w, r in zip(s.dx, s.values, s.walls, s.rows)]
    summary = [assess(s, tolerance, out) for s in all_series]
    if levels:
        write_csv(out / "convergence.csv", levels)
    write_csv(out / "convergence_summary.csv", summary)
    return summary


def _axis_labels(spec) -> set:
    return ({"method"} if spec.methods else set()) | set(spec.variants) | set(spec.grid)


_SUMMARY = {"metric", "levels", "kind", "p", "phi_fine", "phi_ext", "gci_fine", "band", "p_triples",
            "recommended_dx", "recommended_value", "deviation", "wall_recommended_s", "wall_finest_s", "saving",
            "note", "chart"}


def report(summary: list[dict], tolerance: float) -> str:
    lines = []
    for r in summary:
        group = ", ".join(f"{k}={v}" for k, v in r.items() if k not in _SUMMARY)
        head = r["metric"] + (f" ({group})" if group else "")
        if "kind" not in r:
            lines.append(f"{head}: {r['note']}")
            continue
        ext = f"{r['phi_ext']:.5g}" if is_finite_number(r["phi_ext"]) else "none (not monotone)"
        gci = f"GCI {100 * r['gci_fine']:.2g} %" if is_finite_number(r["gci_fine"]) else "GCI n/a"
        lines.append(f"{head}: {r['kind']}, p = {r['p']:.3g} (triples: {r['p_triples']}); finest "
                     f"{r['phi_fine']:.5g} +- {r['band']:.2g} ({gci}); extrapolated {ext}")
        lines.append(f"  recommended dx (tolerance {100 * tolerance:g} %): {r['recommended_dx']:g} m "
                     f"(value {r['recommended_value']:.5g}, {100 * r['deviation']:.2g} % off), "
                     f"{r['wall_recommended_s']:.1f} s against {r['wall_finest_s']:.1f} s at the finest "
                     f"({100 * r['saving']:.0f} % saved); chart {r['chart']}")
        lines.append(f"  {r['note']}")
    return "\n".join(lines)
