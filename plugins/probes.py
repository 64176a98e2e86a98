"""Probes: time series sampled every ``interval`` seconds and written to the run's HDF5 file."""
from __future__ import annotations

from typing import Literal

import numpy as np
from numba import njit, prange
from pydantic import Field

from sphframe.interfaces import ProbeConfig, Probe
from sphframe.registry import hookimpl

FLUID = 0


_ProbeConfig = ProbeConfig  # the public base is sphframe.interfaces.ProbeConfig (old name kept)


@njit(parallel=True, cache=True)
def _energies(pos, vel, mass, kind, gvec):
    ek = 0.0
    ep = 0.0
    dim = pos.shape[0]
    for i in prange(kind.shape[0]):
        if kind[i] == FLUID:
            v2 = 0.0
            gz = 0.0
            for d in range(dim):
                v2 += vel[d, i] * vel[d, i]
                gz -= gvec[d] * pos[d, i]
            ek += 0.5 * mass[i] * v2
            ep += mass[i] * gz
    return ek, ep


class EnergyConfig(_ProbeConfig):
    type: Literal["energy"] = "energy"


class Energy(Probe):
    """Kinetic and potential energy of the fluid (J, or J/m in 2D)."""

    type_name = "energy"
    Config = EnergyConfig

    def columns(self):
        return ["kinetic", "potential"]

    def units(self):
        unit = "J" if getattr(self, "_dim", 2) == 3 else "J/m"  # per unit width in 2D
        return [unit, unit]

    def setup(self, sim):
        self._dim = int(sim.ctx.dim)
        self._g = np.asarray(sim.ctx.gravity[: sim.ctx.dim], float)

    def sample(self, sim):
        s = sim.state
        return _energies(s.pos, s.vel, s.mass, s.kind, self._g)


@njit(cache=True)
def _front(pos, kind, axis, other, lo, hi, origin, gap, occupied):
    """Leading edge of the fluid connected to the bulk: bins of width ``gap`` along ``axis`` are
    marked occupied; walking from the first occupied bin, the front is the largest coordinate of
    the particles before the first empty bin (isolated spray ahead of the front is ignored)."""
    nb = occupied.shape[0]
    occupied[:] = -np.inf
    for i in range(kind.shape[0]):
        if kind[i] == FLUID and lo <= pos[other, i] <= hi:
            b = int((pos[axis, i] - origin) / gap)
            if b < 0:
                b = 0
            elif b >= nb:
                b = nb - 1
            if pos[axis, i] > occupied[b]:
                occupied[b] = pos[axis, i]
    front = -np.inf
    started = False
    for b in range(nb):
        if occupied[b] > -np.inf:
            started = True
            front = occupied[b]
        elif started:
            break
    return front


class FrontConfig(_ProbeConfig):
    type: Literal["front"] = "front"
    axis: int = Field(0, ge=0, le=2, description="coordinate axis along which the front advances (-)")
    band: tuple[float, float] = Field((-1e30, 1e30), description="only particles whose vertical "
                                      "coordinate lies in this band count (m)")
    max_gap: float | None = Field(None, gt=0.0, description="particles further than this ahead of the "
                                  "connected fluid are spray and ignored (m); default 2 dx")


class Front(Probe):
    """Leading-edge position of the fluid along ``axis`` (m), ignoring detached spray."""

    type_name = "front"
    Config = FrontConfig

    def columns(self):
        return ["position"]

    def units(self):
        return ["m"]

    def setup(self, sim):
        c = self.config
        self._gap = c.max_gap or 2.0 * sim.ctx.dx
        self._origin = float(sim.lower[c.axis])
        n = int(np.ceil((sim.upper[c.axis] - sim.lower[c.axis]) / self._gap)) + 1
        self._bins = np.empty(n)
        self._other = sim.ctx.dim - 1 if c.axis != sim.ctx.dim - 1 else 0

    def sample(self, sim):
        c = self.config
        return (_front(sim.state.pos, sim.state.kind, c.axis, self._other, c.band[0], c.band[1],
                       self._origin, self._gap, self._bins),)


@njit(parallel=True, cache=True)
def _count_in_box(pos, kind, lo, hi):
    n = 0
    dim = pos.shape[0]
    for i in prange(kind.shape[0]):
        if kind[i] == FLUID:
            inside = 1
            for d in range(dim):
                if pos[d, i] < lo[d] or pos[d, i] > hi[d]:
                    inside = 0
            n += inside
    return n


class ParticleCountConfig(_ProbeConfig):
    type: Literal["particle_count"] = "particle_count"
    lower: list[float] = Field(description="lower corner of the counting box (m)")
    upper: list[float] = Field(description="upper corner of the counting box (m)")


class ParticleCount(Probe):
    """Number of fluid particles inside a box, and the water volume they carry (m^3, m^2 in 2D)."""

    type_name = "particle_count"
    Config = ParticleCountConfig

    def columns(self):
        return ["count", "volume"]

    def units(self):
        return ["-", "m^dim"]

    def setup(self, sim):
        self._lo = np.asarray(self.config.lower, float)
        self._hi = np.asarray(self.config.upper, float)
        if len(self._lo) != sim.ctx.dim or len(self._hi) != sim.ctx.dim:
            raise ValueError(f"probe {self.name}: lower/upper need {sim.ctx.dim} coordinates")
        self._vol = sim.ctx.dx ** sim.ctx.dim

    def sample(self, sim):
        n = _count_in_box(sim.state.pos, sim.state.kind, self._lo, self._hi)
        return (float(n), n * self._vol)


@njit(cache=True)
def _interpolate_pressure(pos, rho, mass, kind, press, point, h, sigma):
    """Shepard-normalised SPH interpolation of pressure at a point (quadratic kernel weights)."""
    num = 0.0
    den = 0.0
    dim = pos.shape[0]
    for i in range(kind.shape[0]):
        if kind[i] != FLUID:
            continue
        r2 = 0.0
        for d in range(dim):
            r2 += (pos[d, i] - point[d]) ** 2
        q = np.sqrt(r2) / h
        if q < 2.0:
            w = sigma * (0.25 * q * q - q + 1.0) * mass[i] / rho[i]
            num += w * press[i]
            den += w
    if den == 0.0:
        return np.nan
    return num / den


class PressureConfig(_ProbeConfig):
    type: Literal["pressure"] = "pressure"
    point: list[float] = Field(description="sampling point (m)")


class Pressure(Probe):
    """Pressure at a point, SPH-interpolated from the fluid (Pa); NaN when no fluid is within 2h."""

    type_name = "pressure"
    Config = PressureConfig

    def columns(self):
        return ["pressure"]

    def units(self):
        return ["Pa"]

    def setup(self, sim):
        self._pt = np.asarray(self.config.point, float)
        if len(self._pt) != sim.ctx.dim:
            raise ValueError(f"probe {self.name}: point needs {sim.ctx.dim} coordinates")

    def sample(self, sim):
        s = sim.state
        return (_interpolate_pressure(s.pos, s.rho, s.mass, s.kind, sim.pressure(), self._pt,
                                      sim.ctx.h, 1.0),)


@hookimpl
def sphframe_register(registry):
    for cls in (Energy, Front, ParticleCount, Pressure):
        registry.register(cls)
