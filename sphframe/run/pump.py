"""The flume's return pump at run time: overtopped water back onto the flume's free surface.

A flume's ``pump:`` (``sphframe.experiment.flume.Pump``) becomes one :class:`ReturnPump` per run.  After each
step it finds the fluid waiting in the intake (one compiled pass); while there is pump capacity
(``rate`` x dt of volume, carried over between steps) the lowest waiting particles are moved onto the
outlet's free surface (one compiled pass that finds the top particle of every column of width dx
over the outlet, then places the particles one by one, one dx above a column's top, with the top
particle's velocity and the reference density: on the lowest column, or with ``placement: in_turn``
on the columns in turn, which does not favour the troughs of passing waves).  A moved particle keeps its id and
mass; the simulation is told (``Simulation.relocated``) so that the Verlet list is rebuilt and
probes that follow particles (the overtopping section) do not count the jump as a crossing.

The pump's running totals (``returned_volume``, ``waiting_volume``, m^3/m in 2D) are recorded as the
``pump`` time series of the output (:class:`PumpRecord`) and saved in checkpoints.
"""
from __future__ import annotations

import math
from typing import Literal

import numpy as np
from numba import njit

from sphframe.interfaces import Probe, ProbeConfig
from sphframe.core.particles import FLUID


@njit(cache=True)
def waiting_particles(pos, kind, x0, x1, below, out):
    """Indices of the fluid particles with x0 <= x < x1 and y < below, into ``out``; their count."""
    vert = pos.shape[0] - 1
    n = 0
    for i in range(kind.shape[0]):
        if kind[i] == FLUID and x0 <= pos[0, i] < x1 and pos[vert, i] < below:
            out[n] = i
            n += 1
    return n


@njit(cache=True)
def place_on_surface(pos, vel, rho, kind, movers, x0, dx, n_cols, rho0, in_turn, start):
    """Move the particles ``movers`` onto the free surface of the columns x0 + (k + 1/2) dx,
    k < n_cols, one dx above the highest fluid particle within dx of the column's centre line, with
    that particle's velocity: each onto the column whose top is lowest, or (``in_turn``) onto the
    columns in turn from ``start``.  Returns (False, start) at a dry column (no water under the
    outlet there), else (True, the column after the last one used)."""
    vert = pos.shape[0] - 1
    dim = pos.shape[0]
    top = np.full(n_cols, -np.inf)
    src = np.full(n_cols, -1)
    moving = np.zeros(kind.shape[0], np.bool_)
    for m in range(movers.shape[0]):
        moving[movers[m]] = True
    for i in range(kind.shape[0]):
        if kind[i] != FLUID or moving[i]:
            continue
        k_lo = int(math.floor((pos[0, i] - x0) / dx - 1.5))
        for k in range(max(k_lo, 0), min(k_lo + 4, n_cols)):
            if abs(pos[0, i] - (x0 + (k + 0.5) * dx)) <= dx and pos[vert, i] > top[k]:
                top[k] = pos[vert, i]
                src[k] = i
    k = start
    for m in range(movers.shape[0]):
        k = (start + m) % n_cols if in_turn else int(np.argmin(top))
        if src[k] < 0:  # a dry column (no water under the outlet there): nothing to stand on
            return False, start
        i = movers[m]
        y = top[k] + dx
        pos[0, i] = x0 + (k + 0.5) * dx
        for d in range(1, dim - 1):
            pos[d, i] = pos[d, src[k]]
        pos[vert, i] = y
        for d in range(dim):
            vel[d, i] = vel[d, src[k]]
        rho[i] = rho0
        for j in range(max(k - 1, 0), min(k + 2, n_cols)):  # the columns whose reach holds it
            if y > top[j]:
                top[j] = y
                src[j] = i
    return True, (k + 1) % n_cols


class ReturnPump:
    """The run-time pump of one flume (see the module docstring)."""

    def __init__(self, flume, index: int, ctx, n_particles: int):
        (self._i0, self._i1), (o0, o1) = flume.pump_ranges()
        cfg = flume.pump
        self.name = "pump" if index == 0 else f"pump_{index}"
        self._below = float(flume.still_water_level if cfg.intake_below is None else cfg.intake_below)
        self._rate = float(cfg.rate)
        self._dx = float(ctx.dx)
        self._n_cols = int(math.floor((o1 - o0) / ctx.dx + 1e-9))
        if self._n_cols < 1:
            raise ValueError(f"scene.{index}.pump.outlet [{o0:g}, {o1:g}] m is shorter than dx = "
                             f"{ctx.dx:g} m: lengthen it")
        self._o0 = float(o0 + 0.5 * ((o1 - o0) - self._n_cols * ctx.dx))  # the columns centred on it
        self._rho0 = float(ctx.rho0)
        self._in_turn = cfg.placement == "in_turn"
        self.next_column = 0  # in_turn: the outlet column the next particle goes to
        self._idx = np.zeros(n_particles, np.int64)
        self.credit = 0.0  # pump volume not yet used (m^3/m in 2D)
        self.returned_volume = 0.0  # m^3/m in 2D, since the start
        self.returned = 0  # particles moved
        self.waiting_volume = 0.0  # in the intake after the last step

    def step(self, sim) -> None:
        """After a step of ``sim.dt``: move what the capacity allows; tell ``sim`` what moved."""
        s = sim.state
        n = waiting_particles(s.pos, s.kind, self._i0, self._i1, self._below, self._idx)
        if n == 0:
            self.credit = 0.0  # an idle pump saves no capacity for later
            self.waiting_volume = 0.0
            return
        waiting = self._idx[:n]
        vol = s.mass[waiting] / self._rho0
        self.credit += self._rate * sim.dt
        order = np.argsort(s.pos[-1, waiting], kind="stable")  # the lowest (settled) water first
        take = int(np.searchsorted(np.cumsum(vol[order]), self.credit, side="right"))
        self.waiting_volume = float(vol.sum())
        if take == 0:
            return
        movers = waiting[order[:take]].copy()
        moved = float(vol[order[:take]].sum())
        placed, self.next_column = place_on_surface(s.pos, s.vel, s.rho, s.kind, movers, self._o0,
                                                       self._dx, self._n_cols, self._rho0, self._in_turn,
                                                       int(self.next_column))
        if not placed:
            sim.fail(f"{self.name}: the outlet [{self._o0:g}, {self._o0 + self._n_cols * self._dx:g}] m "
                     f"has a column with no water under it: lay the outlet over the flume's water")
        self.credit -= moved
        self.returned_volume += moved
        self.returned += take
        self.waiting_volume -= moved
        sim.relocated(movers)


class PumpRecordConfig(ProbeConfig):
    type: Literal["pump"] = "pump"


class PumpRecord(Probe):
    """The ``pump`` time series: returned_volume and waiting_volume (m^3/m in 2D) of one pump."""

    type_name = "pump"
    Config = PumpRecordConfig

    def __init__(self, pump: ReturnPump, interval: float):
        super().__init__(PumpRecordConfig(name=pump.name, interval=interval))
        self.pump = pump

    def columns(self):
        return ["returned_volume", "waiting_volume", "returned_particles"]

    def units(self):
        return ["m^3/m", "m^3/m", "-"]

    def sample(self, sim):
        p = self.pump
        return (p.returned_volume, p.waiting_volume, float(p.returned))
