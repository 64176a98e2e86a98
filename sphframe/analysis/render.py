"""Pictures of a run: particle snapshots coloured by speed or pressure, and probe time series.

``render_run(path, out_dir)`` writes one PNG per snapshot (every ``every``-th): fluid particles
coloured by |v| (m/s) or p (Pa) on a colour scale common to all frames, fixed walls in grey,
paddles dark grey; markers are sized to the particle spacing.  ``plot_probes(path, out_png)`` draws
the probe time series, one panel per probe (gauge elevations, overtopping cumulative volume, ...).

matplotlib (the ``plot`` extra: ``pip install sphframe[plot]``) is imported only here, with the
non-interactive Agg backend.
"""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np

FIELDS = {"velocity": ("|v| (m/s)", "viridis"), "pressure": ("p (Pa)", "coolwarm")}


class RenderError(ValueError):
    """The run file or the rendering options are unusable; the message says why."""


def _pyplot():
    """matplotlib.pyplot on the Agg backend (sphframe.analysis.plots.pyplot); a missing matplotlib is a
    RenderError naming the fix."""
    from sphframe.analysis.plots import PlotError, pyplot

    try:
        return pyplot()
    except PlotError:
        raise RenderError("rendering needs matplotlib: pip install sphframe[plot]") from None


def _open(path):
    """The run file as a context manager; a missing, non-HDF5 or damaged file raises RenderError."""
    from sphframe.run.output import reading

    return reading(path, RenderError)


def _make_dir(folder: Path) -> None:
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise RenderError(f"cannot create the output folder {folder}: {exc.strerror or exc}") from None


def _save(fig, out: Path) -> None:
    try:
        fig.savefig(out)
    except OSError as exc:
        raise RenderError(f"cannot write {out}: {exc.strerror or exc}") from None


def _values(g, field):
    if field == "velocity":
        vel = g["vel"][...]
        return np.sqrt((vel * vel).sum(axis=0))
    return g["pressure"][...]


def render_run(path, out_dir, field: str = "velocity", every: int = 1, xlim=None, ylim=None,
               vmin: float | None = None, vmax: float | None = None, dpi: int = 120,
               width: float = 10.0, prefix: str | None = None) -> list[Path]:
    """Write PNG snapshots of the run in ``out_dir``; returns the written paths.

    field : 'velocity' (colour by |v|, m/s) or 'pressure' (colour by p, Pa) of the fluid particles.
    every : render every N-th snapshot (-).
    xlim, ylim : (min, max) of the view (m); default the particles' extent.
    vmin, vmax : colour range (m/s or Pa); default 0 and the 99.5th percentile of the fluid values
        over the rendered frames (pressure: the 0.5th..99.5th percentiles), common to all frames.
    dpi, width : resolution (dots per inch) and figure width (inches).
    prefix : file-name prefix, default the run file's stem; files are <prefix>_<field>_<NNNNNN>.png.
    """
    if field not in FIELDS:
        raise RenderError(f"field must be one of {', '.join(FIELDS)}, got {field!r}")
    if int(every) < 1:
        raise RenderError(f"every must be >= 1, got {every}")
    every = int(every)
    for name, lim in (("xlim", xlim), ("ylim", ylim)):
        if lim is not None and (len(lim) != 2 or not lim[1] > lim[0]):
            raise RenderError(f"{name} must be two increasing values (m), got {lim}")
    plt = _pyplot()
    out_dir = Path(out_dir)
    label, cmap = FIELDS[field]
    written = []
    with _open(path) as f:
        if "snapshots" not in f or len(f["snapshots"]) == 0:
            raise RenderError(f"{path} holds no particle snapshot (was output.snapshots false?)")
        kind = f["particles/kind"][...]
        fluid = kind == 0
        keys = sorted(f["snapshots"])[::every]
        dx = float(f.attrs.get("dx", 0.0))
        if vmin is None or vmax is None:
            vals = np.concatenate([_values(f["snapshots"][k], field)[fluid] for k in keys])
            vals = vals[np.isfinite(vals)]
            if vals.size == 0:
                vals = np.zeros(1)
            if field == "velocity":
                lo, hi = 0.0, float(np.percentile(vals, 99.5))
            else:
                lo, hi = (float(v) for v in np.percentile(vals, [0.5, 99.5]))
            vmin = lo if vmin is None else vmin
            vmax = hi if vmax is None else vmax
            if not vmax > vmin:
                vmax = vmin + (1e-3 if field == "velocity" else 1.0)
        pos_all = [f["snapshots"][k]["pos"] for k in keys]
        if xlim is None or ylim is None:
            lo = np.min([p[...].min(axis=1) for p in pos_all], axis=0)
            hi = np.max([p[...].max(axis=1) for p in pos_all], axis=0)
            pad = 2.0 * dx
            xlim = xlim or (float(lo[0] - pad), float(hi[0] + pad))
            ylim = ylim or (float(lo[-1] - pad), float(hi[-1] + pad))
        _make_dir(out_dir)
        stem = prefix or Path(path).stem
        aspect = (ylim[1] - ylim[0]) / (xlim[1] - xlim[0])
        height = min(max((width - 1.8) * aspect + 1.0, 2.0), 3.0 * width)
        from matplotlib.cm import ScalarMappable
        from matplotlib.colors import Normalize

        norm = Normalize(vmin=vmin, vmax=vmax)
        for key in keys:
            g = f["snapshots"][key]
            pos = g["pos"][...]
            vals = _values(g, field)
            fig = plt.figure(figsize=(width, height), dpi=dpi, layout="constrained")
            ax = fig.add_subplot()
            ax.set_xlim(*xlim)
            ax.set_ylim(*ylim)
            ax.set_aspect("equal")
            fig.colorbar(ScalarMappable(norm=norm, cmap=cmap), ax=ax, label=label, shrink=0.8)
            ax.set_xlabel("x (m)")
            ax.set_ylabel("z (m)" if pos.shape[0] == 3 else "y (m)")
            ax.set_title(f"t = {float(g.attrs['time']):.3f} s")
            fig.canvas.draw()  # fixes the layout, so the axes' scale is known
            # marker area (points^2) of a disc one particle spacing across
            pts_per_m = ax.get_window_extent().width / fig.dpi * 72.0 / (xlim[1] - xlim[0])
            size = max((dx * pts_per_m) ** 2, 0.5) if dx > 0 else 4.0
            for k, color in ((1, "0.6"), (2, "0.2")):
                sel = kind == k
                if sel.any():
                    ax.scatter(pos[0, sel], pos[-1, sel], s=size, c=color, marker="s", linewidths=0)
            ax.scatter(pos[0, fluid], pos[-1, fluid], s=size, c=vals[fluid], cmap=cmap, norm=norm,
                       linewidths=0)
            out = out_dir / f"{stem}_{field}_{key}.png"
            _save(fig, out)
            plt.close(fig)
            written.append(out)
    return written


def _panel_columns(columns, units, ptype):
    cols = columns[1:]
    idx = [i + 1 for i, c in enumerate(cols) if c.startswith("eta")]
    if idx:
        return idx
    if ptype == "overtopping" or "cumulative_volume" in cols:
        return [columns.index("cumulative_volume")]
    if ptype == "wall_force":
        return [columns.index(c) for c in ("force_x", "force_y") if c in columns]
    if ptype == "monitor":
        return [columns.index("max_speed")] if "max_speed" in columns else [1]
    # all the columns that share the first column's unit
    if units and len(units) == len(columns):
        u = units[1]
        return [i for i in range(1, len(columns)) if units[i] == u]
    return list(range(1, len(columns)))


def plot_probes(path, out_png, probes=None, dpi: int = 120) -> Path:
    """Plot the probe time series of a run into one PNG, one panel per probe.

    Gauges: every eta* column; overtopping: cumulative volume; wall_force: force_x and force_y;
    monitor: max_speed; energy (last, a lower panel): the kinetic energy and the changes of the
    potential and total energy from the start (J/m in 2D); any other probe: its columns that share the
    first column's unit.
    ``probes`` selects probes by name (default all).  Returns the PNG path.
    """
    plt = _pyplot()
    with _open(path) as f:
        if "probes" not in f or len(f["probes"]) == 0:
            raise RenderError(f"{path} holds no probe time series")
        names = sorted(f["probes"])
        if probes:
            unknown = [p for p in probes if p not in names]
            if unknown:
                raise RenderError(f"no probe named {', '.join(unknown)} in {path}; it has: {', '.join(names)}")
            names = list(probes)
        dim = int(f.attrs.get("dim", 2))
        panels = []
        for name in names:
            ds = f["probes"][name]
            cols = json.loads(ds.attrs["columns"])
            units = json.loads(ds.attrs["units"]) if "units" in ds.attrs else []
            ptype = ds.attrs.get("type", "")
            if isinstance(ptype, bytes):
                ptype = ptype.decode()
            panels.append((name, cols, units, ptype, ds[...]))
    # energy last and lower than the others: a summary of the whole fluid, not a measurement at a place
    panels.sort(key=lambda p: p[3] == "energy")
    heights = [0.6 if p[3] == "energy" else 1.0 for p in panels]
    fig, axes = plt.subplots(len(panels), 1, figsize=(10, 2.6 * sum(heights)), dpi=dpi, sharex=True,
                             squeeze=False, gridspec_kw={"height_ratios": heights})
    for ax, (name, cols, units, ptype, data) in zip(axes[:, 0], panels):
        if ptype == "energy" and {"kinetic", "potential"} <= set(cols):
            from sphframe.analysis.front import energy_summary
            from sphframe.analysis.plots import energy_panel

            e = energy_summary(name, data[:, 0], data[:, cols.index("kinetic")], data[:, cols.index("potential")],
                               dim)
            if e is not None:
                energy_panel(ax, e)  # kinetic, and the potential and total as changes from the start
                ax.set_xlabel("")
                ax.set_title(f"{name} ({ptype}, {e.unit})", fontsize=9)
                continue
        idx = _panel_columns(cols, units, ptype)
        for i in idx:
            ax.plot(data[:, 0], data[:, i], lw=1.0, label=cols[i])
        unit = units[idx[0]] if units and len(units) > idx[0] else ""
        ax.set_ylabel(f"{cols[idx[0]] if len(idx) == 1 else name} ({unit})" if unit else name)
        ax.set_title(f"{name} ({ptype})" if ptype else name, fontsize=9)
        if len(idx) > 1:
            ax.legend(fontsize=8, loc="best")
        ax.grid(alpha=0.3)
    axes[-1, 0].set_xlabel("t (s)")
    fig.tight_layout()
    out = Path(out_png)
    _make_dir(out.parent)
    _save(fig, out)
    plt.close(fig)
    return out
