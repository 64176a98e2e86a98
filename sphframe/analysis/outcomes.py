"""What happened to a run: the outcome classifier of stability maps (docs/stability.md).

``classify(path)`` reads a finished run file and returns every event it finds, with the first time
each happened, and the run's outcome, the most severe event:

=============  =========================================================================================
``blew_up``    the run stopped: NaN/inf, a density outside the band, a particle out of the domain, or
               any other failure (time from the run's diagnostic)
``penetrated`` a fluid particle went through a wall: the run stopped on a wall crossing, or a particle
               was removed for one (``stability.lost_particles: remove``)
``lost``       fluid particles were removed (left the domain) and the run went on
``clumped``    tensile instability: two fluid particles closer than ``clump`` x dx (default 0.5) in a
               snapshot -- or, with ``paired`` > 0, more than that fraction of the fluid particles
               with a neighbour that close (a few surface or corner pairs are not the bulk pairing of
               the tensile instability: ``paired_fraction`` reports the largest fraction seen)
``noisy``      the density field is rough: in a snapshot, the RMS over the fluid particles inside the water
               (at least 5 neighbours within 2.1 dx, their centroid within dx/10) of (rho_i - mean of rho
               over them and i) / rho0 exceeds ``noise`` (a linear field such as the hydrostatic one
               gives 0)
               (default 1e-3; the still-water study tank settled for 2 s gives 1.3e-4 - 4.3e-4 at H/dx = 8 and 10)
``stable``     none of the above
=============  =========================================================================================

The run's early warnings (``stability.monitor_every``, sphframe.run.monitor) come with the events as
``warnings``; they do not change the outcome (a run stopped by ``warnings_as_errors`` failed, so it
is ``blew_up``).

Snapshot measures need particle snapshots (``output.snapshots: true``); their interval sets how
early a clump or noise is seen.  The neighbour search reuses the engine's cell list.
"""
from __future__ import annotations

import math
import re
from dataclasses import dataclass, field

import numpy as np
from numba import njit, prange

from sphframe.core.neighbours import REACH, CellGrid, bin_particles, build_neighbour_list

SEVERITY = ("stable", "noisy", "clumped", "lost", "penetrated", "blew_up")


@dataclass
class Thresholds:
    clump: float = 0.5  # a pair closer than this many dx is a clump (-)
    noise: float = 1.0e-3  # RMS local density scatter over rho0 above which a field is noisy (-)
    paired: float = 0.0  # clumped only when more than this fraction of the fluid is paired (-)


@dataclass
class Classification:
    outcome: str
    events: dict = field(default_factory=dict)  # name -> (first time s or None, detail)
    min_pair: float = math.nan  # smallest fluid pair distance over the snapshots / dx (-)
    max_noise: float = math.nan  # largest density scatter over the snapshots / rho0 (-)
    warnings: list = field(default_factory=list)  # (quantity, time s, line) of the run's early warnings
    max_paired: float = math.nan  # largest fraction of fluid particles closer than clump dx to another (-)

    def first(self, name):
        return self.events.get(name, (None, ""))[0]


def _time_of(message: str):
    m = re.search(r"t = ([-+0-9.eE]+) s", message or "")
    return float(m.group(1)) if m else None


@njit(parallel=True, cache=True)
def _pair_measures(pos, rho, nbr, nnb, dx, out_min, out_dev):
    """Per particle: the nearest neighbour's distance, and rho_i minus the mean of rho over its
    neighbours and itself -- NaN unless the particle is inside the water (at least 5 neighbours,
    whose centroid lies within dx/10 of it: then a linear field, e.g. hydrostatic, gives 0)."""
    dim = pos.shape[0]
    for i in prange(pos.shape[1]):
        best = np.inf
        s = rho[i]
        cx = 0.0
        cy = 0.0
        cz = 0.0
        for kk in range(nnb[i]):
            j = nbr[i, kk]
            r2 = 0.0
            for d in range(dim):
                r2 += (pos[d, i] - pos[d, j]) ** 2
            best = min(best, r2)
            s += rho[j]
            cx += pos[0, j] - pos[0, i]
            cy += pos[1, j] - pos[1, i]
            if dim == 3:
                cz += pos[2, j] - pos[2, i]
        out_min[i] = math.sqrt(best)
        m = max(nnb[i], 1)
        inside = nnb[i] >= 5 and (cx * cx + cy * cy + cz * cz) / (m * m) < (0.1 * dx) ** 2
        out_dev[i] = rho[i] - s / (nnb[i] + 1) if inside else np.nan


def snapshot_measures(pos, rho, dx, rho0, clump: float = 0.5):
    """(smallest pair distance / dx, RMS density scatter / rho0, fraction of the particles whose
    nearest neighbour is closer than ``clump`` dx) of the fluid particles given."""
    ok = np.all(np.isfinite(pos), axis=0) & np.isfinite(rho)
    pos, rho = np.ascontiguousarray(pos[:, ok]), np.ascontiguousarray(rho[ok])
    n = pos.shape[1]
    if n < 2:
        return math.nan, math.nan, math.nan
    radius = 2.1 * dx  # not 2 dx: no lattice distance lies on the radius
    grid = CellGrid.cover(pos.min(axis=1) - radius, pos.max(axis=1) + radius, radius / REACH)
    cell_of, order, outside = np.zeros(n, np.int64), np.zeros(n, np.int64), np.zeros(n, np.int8)
    cell_start, fill = np.zeros(grid.n_cells + 1, np.int64), np.zeros(grid.n_cells, np.int64)
    bin_particles(pos, grid.lower, 1.0 / grid.cell, grid.shape, cell_of, cell_start, fill, order, outside)
    kind = np.zeros(n, np.int8)
    width = int(1.5 * math.pi * 4 * (radius / dx) ** (pos.shape[0] - 1)) + 16
    while True:
        nbr, nnb = np.zeros((n, width), np.uint32), np.zeros(n, np.int32)
        longest = build_neighbour_list(pos, kind, order, cell_of, cell_start, grid.shape, radius, True,
                                       nbr, nnb)
        if longest <= width:
            break
        width = longest + 4
    dmin, dev = np.empty(n), np.empty(n)
    _pair_measures(pos, rho, nbr, nnb, dx, dmin, dev)
    dev = dev[np.isfinite(dev)]
    noise = float(np.sqrt(np.mean(dev**2)) / rho0) if dev.size else math.nan
    return float(np.min(dmin) / dx), noise, float(np.mean(dmin < clump * dx))


def _run_events(f, attrs) -> dict:
    """Events read from the run's status, message and lost table."""
    events = {}
    status, message = str(attrs.get("status", "")), str(attrs.get("message", ""))
    if status == "failed":
        name = "penetrated" if "crossed the wall" in message else "blew_up"
        events[name] = (_time_of(message), message.splitlines()[0][:200] if message else "failed")
    if "lost" in f and f["lost"].shape[0]:
        lost = f["lost"][...]
        reasons = [r.decode() if isinstance(r, bytes) else str(r) for r in f["lost_reason"][...]]
        crossed = [k for k, r in enumerate(reasons) if "crossed the wall" in r]
        if crossed:
            events.setdefault("penetrated", (float(lost[crossed[0], 0]), f"{len(crossed)} particles removed "
                                             f"after crossing a wall"))
        if len(crossed) < len(reasons):
            k = next(k for k in range(len(reasons)) if k not in crossed)
            events["lost"] = (float(lost[k, 0]), f"{len(reasons) - len(crossed)} particles removed "
                              f"(left the domain)")
    return events


def read_warnings(f) -> list[tuple]:
    """(quantity, time s, line) of each early warning in an open run file (sphframe.run.monitor); a run
    of an older sphframe, or one still running, has none."""
    if "warnings" not in f:
        return []
    text = lambda v: v.decode() if isinstance(v, bytes) else str(v)  # noqa: E731
    return [(text(q), float(row[0]), text(line)) for row, q, line in
            zip(f["warnings"][...], f["warning_quantity"][...], f["warning_text"][...])]


def classify(path, thresholds: Thresholds | None = None) -> Classification:
    """The events and the outcome of the run file at ``path`` (see the module docstring)."""
    from sphframe.run.output import open_run

    th = thresholds or Thresholds()
    with open_run(path) as f:
        attrs = dict(f.attrs)
        events = _run_events(f, attrs)
        warnings = read_warnings(f)
        dx, rho0 = float(attrs["dx"]), float(attrs["rho0"])
        fluid = f["particles/kind"][...] == 0
        min_pair, max_noise, max_paired = math.inf, 0.0, 0.0
        for key in sorted(f["snapshots"]) if "snapshots" in f else []:
            g = f["snapshots"][key]
            t = float(g.attrs["time"])
            d, noise, paired = snapshot_measures(g["pos"][...][:, fluid], g["rho"][...][fluid], dx, rho0,
                                                 th.clump)
            min_pair, max_noise = min(min_pair, d), max(max_noise, noise if noise == noise else 0.0)
            max_paired = max(max_paired, paired if paired == paired else 0.0)
            if d < th.clump and paired > th.paired and "clumped" not in events:
                events["clumped"] = (t, f"two fluid particles {d:.3g} dx apart, {100 * paired:.2g} % of the "
                                        f"fluid paired closer than {th.clump:g} dx")
            if noise > th.noise and "noisy" not in events:
                events["noisy"] = (t, f"density scatter {noise:.2e} rho0")
    outcome = max(events, key=SEVERITY.index) if events else "stable"
    finite = math.isfinite(min_pair)
    return Classification(outcome, events, min_pair if finite else math.nan, max_noise if finite else math.nan,
                          warnings, max_paired if finite else math.nan)
