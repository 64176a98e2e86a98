"""Free-surface gauges: elevation eta (m) above the still-water level at fixed x positions.

Method: a numerical *resistance gauge*.  At a gauge x_g the water-column thickness is the kernel-
weighted water area per unit length,

    d(x_g) = sum_p (m_p / rho_p) W1(x_p - x_g),

over the fluid particles of the column *connected to the bed*: the particles within |x_p - x_g| < R
are binned in height (bins of dx/2) from the lowest one upward, and everything above the first empty
stretch of at least ``max_gap`` (default 2 dx) is spray or a detached jet and is left out, as a wire
gauge only measures the water continuous from the bed.  W1 is the cubic B-spline with knot spacing
s = R/2 (support +-R, R = ``window``, default 4 dx), which integrates to 1 and -- because s is a
whole number of particle spacings -- sums to exactly 1 over any lattice column arrangement of
spacing dx, wherever the lattice sits under the window.  So a column of n particles of area dx^2
gives d = n dx exactly, and a smoothly varying column gives its height smoothed with variance
s^2/3 (attenuation 1 - (k s)^2 / 6: 1 % for a wavelength of 50 dx).  The elevation is
eta = d(t) - d(0): the water is at rest at the still-water level at t = 0 (a flume's initial state),
which calibrates away the bed level, sloping or not, and the lattice's dx/2 offset from the bed.

Why not the highest particle in the window (top + dx/2)?  That estimate jumps by the height of any
droplet above the gauge, is biased upward by (surface slope) x (window) and by the disorder of the
surface layer, moves in steps as particles enter and leave the window, and also moves with the
distance the bed's repulsive wall keeps the first layer at.  The thickness is a sum over the whole
column: a particle crossing the window edge changes it smoothly (W1 is C2), a droplet still counted
changes it by at most its own volume, and it is exact for the lattice and for any column whose
particles carry their volume m/rho -- which is what the weakly-compressible continuity equation
keeps.  Its limits: entrained air under a breaker makes it read low (a wire gauge does the same),
and gauges should stay at least R from walls and the paddle, where the window is cut.

All per-particle work is one compiled function (two passes over the particles for all gauges);
Python only calls it.  Columns are named ``eta_x<x>`` (e.g. ``eta_x9.5``).
"""
from __future__ import annotations

import math
from typing import Literal

import numpy as np
from numba import njit
from pydantic import Field, field_validator

from sphframe.errors import ExperimentError
from sphframe.interfaces import PluginConfig, Probe
from sphframe.registry import hookimpl

FLUID = 0


@njit(cache=True)
def column_thickness(pos, mass, rho, kind, xg, radius, y0, bin_h, max_gap_bins, occupied, out):
    """Water-column thickness d (m) at each gauge x ``xg`` (see the module docstring).

    ``occupied`` is a (n_gauges, n_bins) scratch array of bins of height ``bin_h`` from ``y0``;
    ``out`` receives d (0 where no water is within ``radius``)."""
    ng = xg.shape[0]
    nb = occupied.shape[1]
    vert = pos.shape[0] - 1
    occupied[:, :] = 0
    # pass 1: which height bins hold water near each gauge
    for i in range(kind.shape[0]):
        if kind[i] != FLUID:
            continue
        x = pos[0, i]
        for g in range(ng):
            if abs(x - xg[g]) < radius:
                b = int((pos[vert, i] - y0) / bin_h)
                if b < 0:
                    b = 0
                elif b >= nb:
                    b = nb - 1
                occupied[g, b] = 1
    # the top of the connected column: the first empty stretch of max_gap_bins bins above the lowest
    cut = np.empty(ng)
    for g in range(ng):
        cut[g] = -np.inf
        b = 0
        while b < nb and occupied[g, b] == 0:
            b += 1
        if b == nb:
            continue
        run = 0
        last = b
        while b < nb:
            if occupied[g, b]:
                run = 0
                last = b
            else:
                run += 1
                if run >= max_gap_bins:
                    break
            b += 1
        cut[g] = y0 + (last + 1) * bin_h
    # pass 2: kernel-weighted water area per unit length (cubic B-spline, knots radius/2 apart)
    knot = 0.5 * radius
    inv = 1.0 / knot
    for g in range(ng):
        out[g] = 0.0
    for i in range(kind.shape[0]):
        if kind[i] != FLUID:
            continue
        x = pos[0, i]
        y = pos[vert, i]
        for g in range(ng):
            q = abs(x - xg[g]) * inv
            if q < 2.0 and y < cut[g]:
                if q < 1.0:
                    w = 2.0 / 3.0 - q * q + 0.5 * q * q * q
                else:
                    a = 2.0 - q
                    w = a * a * a / 6.0
                out[g] += mass[i] / rho[i] * inv * w


class GaugeConfig(PluginConfig):
    type: Literal["gauge"] = "gauge"
    name: str | None = Field(None, description="name of the time series in the output (default: gauge)")
    interval: float = Field(0.02, gt=0.0, description="sampling interval (s); at least 1e-6 s "
                            "and at most 1e7 samples over time.end")
    x: list[float] = Field(min_length=1, description="horizontal positions of the gauges (m), in the "
                           "water at rest and at least `window` from walls and the paddle; at most "
                           "10,000 positions")
    window: float | None = Field(None, gt=0.0, description="half-width R of the horizontal weighting "
                                 "kernel (m); default 4 dx. A multiple of 2 dx keeps the reading exact "
                                 "on a lattice; larger smooths more (attenuation (k R)^2 / 24)")
    max_gap: float | None = Field(None, gt=0.0, description="a vertical gap at least this high separates "
                                  "spray or a detached jet from the water column (m); default 2 dx")

    @field_validator("x")
    @classmethod
    def _distinct(cls, v):
        if len(set(v)) != len(v):
            raise ValueError(f"gauge positions must be distinct; got {v}")
        return v

    def check_placement(self, scene):
        """Each gauge stands in the water at rest (at least dx deep) and keeps its window R from
        the paddles and from walls that bound the water (a tank's or flume's end wall, a vertical
        seawall): the window is cut there."""
        dx = scene.dx
        R = self.window if self.window is not None else 4.0 * dx
        r_text = f"{R:g} m" + ("" if self.window is not None else " (4 dx)")
        spans = scene.water_spans()
        for x in self.x:
            for label, xp in scene.paddles:
                if abs(x - xp) < R:
                    to = f">= {xp + R:g}" if x >= xp else f"<= {xp - R:g}"
                    raise ValueError(f"the gauge at x = {x:g} m is {abs(x - xp):.3g} m from the paddle "
                                     f"{label} at x = {xp:g} m, inside its window R = {r_text}, which the "
                                     f"paddle cuts: move it to x {to} m")
            depth = scene.depth_at(x)
            if depth < dx:
                where = ", ".join(f"{a:g} to {b:g} m" for a, b in spans) or "none"
                top = scene.solid_top(x)
                bed = "" if top is None else f", the bed there at y = {top:g} m against the still-water level {scene.still_water_level:g} m"
                raise ValueError(f"the gauge at x = {x:g} m is not in the water at rest ({depth:.3g} m deep"
                                 f"{bed}): move it into the still water (x = {where}), at least dx = {dx:g} m "
                                 f"deep")
            for a, b in spans:
                if not a <= x <= b:
                    continue
                for end, inward, sign in ((a, 1.0, ">="), (b, -1.0, "<=")):
                    kind = scene.span_end(end, inward)
                    if kind is not None and kind[0] == "wall" and abs(x - end) < R:
                        raise ValueError(f"the gauge at x = {x:g} m is {abs(x - end):.3g} m from the wall of "
                                         f"{kind[1]} at x = {end:g} m, inside its window R = {r_text}, which "
                                         f"the wall cuts: move it to x {sign} {end + inward * R:g} m")
        return None


class Gauge(Probe):
    """Free-surface elevation above the still-water level (m) at one or several x positions."""

    type_name = "gauge"
    Config = GaugeConfig

    def columns(self):
        return [f"eta_x{x:g}" for x in self.config.x]

    def units(self):
        return ["m"] * len(self.config.x)

    def setup(self, sim):
        c = self.config
        ctx = sim.ctx
        if ctx.dim != 2:
            raise ExperimentError(f"probe {self.name}: gauges measure 2D flumes: use dim: 2")
        self._xg = np.asarray(c.x, float)
        self._radius = c.window if c.window is not None else 4.0 * ctx.dx
        self._bin = 0.5 * ctx.dx
        gap = c.max_gap if c.max_gap is not None else 2.0 * ctx.dx
        self._gap_bins = max(1, int(math.ceil(gap / self._bin - 1e-9)))
        self._y0 = float(sim.lower[-1])
        nb = int(math.ceil((sim.upper[-1] - sim.lower[-1]) / self._bin)) + 1
        self._occupied = np.zeros((len(self._xg), nb), np.int8)
        self._d = np.zeros(len(self._xg))
        self._d0 = self.thickness(sim).copy()
        dry = self._d0 < ctx.dx
        if dry.any():
            x = self._xg[np.argmax(dry)]
            raise ExperimentError(f"probe {self.name}: the gauge at x = {x:g} m has no water at rest "
                                  f"(dry bed or outside the flume): place gauges in the still water, "
                                  f"seaward of the shoreline (use an overtopping probe on the crest)")
        self._row = np.zeros(len(self._xg))

    def thickness(self, sim):
        """Water-column thickness d (m) at each gauge now."""
        s = sim.state
        column_thickness(s.pos, s.mass, s.rho, s.kind, self._xg, self._radius, self._y0, self._bin,
                         self._gap_bins, self._occupied, self._d)
        return self._d

    def sample(self, sim):
        d = self.thickness(sim)
        np.subtract(d, self._d0, out=self._row)
        return tuple(self._row)


@hookimpl
def sphframe_register(registry):
    registry.register(Gauge)
