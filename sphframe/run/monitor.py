"""Early warnings during a run (docs/stability.md, "Early warnings").

Every ``stability.monitor_every`` steps one compiled pass over the particle arrays and the Verlet
list of the last evaluation (``monitor_pass``: each thread owns particle i and writes only i's
entries) and a serial reduction (``reduce_monitor``) give four quantities of the fluid:

* ``density``: max |rho/rho0 - 1| (-);
* ``pair``: the smallest fluid-fluid pair distance / dx (-);
* ``wall``: how many fluid particles are closer than ``stability.warn_wall_distance`` dx to a wall:
  to the wall line for walls that are not fluid-like (repulsive: |psi|, the distance along a wall
  particle's normal, for a fluid particle in front of that wall particle's segment), to the nearest
  wall or paddle particle for fluid-like (dynamic) walls;
* ``energy``: the growth of the fluid's energy, kinetic + potential + elastic (the Tait fluid's
  internal energy), since the run started, over the budget: the initial potential energy above the
  lowest fluid particle plus the initial kinetic energy (-).  Without paddles, whose work the engine
  does not compute, a run can only lose energy to viscosity; scenes with wavemakers skip this check.

The pass only reads the state, so a run that issues no warning is bit-identical to a run without
the monitor.  The Verlet list was fresh at the last evaluation: a pair missing from it was more
than support (1 + skin) apart when it was built and is still more than support - |v| dt apart,
far beyond the levels.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit, prange

from sphframe.core.particles import FLUID

QUANTITIES = ("density", "pair", "wall", "energy")


@njit(inline="always")
def _elastic(x, b_over_rho0, gamma):
    """Internal energy per unit mass of a Tait fluid compressed from rho0 to x rho0 (J/kg):
    integral of p / rho^2 d rho with p = B (x^gamma - 1)."""
    if gamma == 1.0:
        return b_over_rho0 * (math.log(x) + 1.0 / x - 1.0)
    return b_over_rho0 * ((x ** (gamma - 1.0) - 1.0) / (gamma - 1.0) + 1.0 / x - 1.0)


@njit(parallel=True, cache=True)
def monitor_pass(pos, vel, rho, mass, kind, normal, spacing, nbr, nnb, line_walls, gvec, rho0, b_tait,
                 gamma, dev, pair, wall, energy):
    """Per fluid particle i: dev = |rho/rho0 - 1|, pair = distance to the nearest fluid neighbour (m),
    wall = distance to the nearest wall line (``line_walls``) or wall/paddle particle (m), energy =
    kinetic + potential (from ``gvec``) + elastic energy (J, or J/m in 2D).  Other particles: 0, inf,
    inf, 0."""
    dim = pos.shape[0]
    inv_rho0 = 1.0 / rho0
    b_over_rho0 = b_tait * inv_rho0
    for i in prange(rho.shape[0]):
        if kind[i] != FLUID:
            dev[i] = 0.0
            pair[i] = np.inf
            wall[i] = np.inf
            energy[i] = 0.0
            continue
        x = rho[i] * inv_rho0
        dev[i] = abs(x - 1.0)
        v2 = 0.0
        pe = 0.0
        for d in range(dim):
            v2 += vel[d, i] * vel[d, i]
            pe -= gvec[d] * pos[d, i]
        energy[i] = mass[i] * (0.5 * v2 + pe + _elastic(x, b_over_rho0, gamma))
        best2 = np.inf
        near = np.inf
        for kk in range(nnb[i]):
            j = nbr[i, kk]
            r2 = 0.0
            psi = 0.0
            for d in range(dim):
                r = pos[d, i] - pos[d, j]
                r2 += r * r
                psi += r * normal[d, j]
            if kind[j] == FLUID:
                best2 = min(best2, r2)
            elif line_walls:
                half = 0.5 * spacing[j]
                if r2 - psi * psi < half * half:  # in front of (or behind) this wall particle's segment
                    near = min(near, abs(psi))
            elif kind[j] <= 2:  # a wall or paddle particle of a fluid-like wall (not a removed one)
                near = min(near, math.sqrt(r2))
        pair[i] = math.sqrt(best2)
        wall[i] = near


@njit(cache=True)
def reduce_monitor(dev, pair, wall, energy, vel, kind, wall_cut):
    """(i of max dev, i of min pair, count of wall < wall_cut, i of min wall, sum of energy, i of the
    fastest fluid particle); -1 where no fluid particle has the datum."""
    i_dev = i_pair = i_wall = i_fast = -1
    n_wall = 0
    e_sum = 0.0
    best_dev = -1.0
    best_pair = np.inf
    best_wall = np.inf
    best_v2 = -1.0
    dim = vel.shape[0]
    for i in range(kind.shape[0]):
        if kind[i] != FLUID:
            continue
        e_sum += energy[i]
        if dev[i] > best_dev:
            best_dev, i_dev = dev[i], i
        if pair[i] < best_pair:
            best_pair, i_pair = pair[i], i
        if wall[i] < wall_cut:
            n_wall += 1
        if wall[i] < best_wall:
            best_wall, i_wall = wall[i], i
        v2 = 0.0
        for d in range(dim):
            v2 += vel[d, i] * vel[d, i]
        if v2 > best_v2:
            best_v2, i_fast = v2, i
    return i_dev, i_pair, n_wall, i_wall, e_sum, i_fast


@dataclass
class Reading:
    """One evaluation of the monitor: each quantity's value and the particle index it is at
    (memory order; -1 when there is none)."""

    density: float  # max |rho/rho0 - 1| over the fluid (-)
    density_at: int
    pair: float  # smallest fluid pair distance / dx (-); inf without a fluid pair in reach
    pair_at: int
    wall: int  # fluid particles within warn_wall_distance dx of a wall (-)
    wall_at: int  # the fluid particle closest to a wall
    wall_min: float  # its distance / dx (-)
    energy: float  # total fluid energy (J, or J/m in 2D)
    energy_at: int  # the fastest fluid particle


class Monitor:
    """The scratch arrays (allocated once) and the compiled calls of the early-warning monitor."""

    def __init__(self, n: int, dim: int, gravity, rho0: float, b_tait: float, gamma: float, dx: float,
                 line_walls: bool):
        self.dev, self.pair, self.wall, self.energy = (np.zeros(n) for _ in range(4))
        self.gvec = np.asarray(gravity[:dim], float)
        self.rho0, self.b_tait, self.gamma, self.dx = float(rho0), float(b_tait), float(gamma), float(dx)
        self.line_walls = bool(line_walls)

    def read(self, state, nbr, nnb, wall_distance: float) -> Reading:
        s = state
        monitor_pass(s.pos, s.vel, s.rho, s.mass, s.kind, s.normal, s.spacing, nbr, nnb, self.line_walls,
                     self.gvec, self.rho0, self.b_tait, self.gamma, self.dev, self.pair, self.wall, self.energy)
        i_dev, i_pair, n_wall, i_wall, e_sum, i_fast = reduce_monitor(
            self.dev, self.pair, self.wall, self.energy, s.vel, s.kind, wall_distance * self.dx)
        dx = self.dx
        return Reading(density=float(self.dev[i_dev]) if i_dev >= 0 else 0.0, density_at=int(i_dev),
                       pair=float(self.pair[i_pair]) / dx if i_pair >= 0 else math.inf, pair_at=int(i_pair),
                       wall=int(n_wall), wall_at=int(i_wall),
                       wall_min=float(self.wall[i_wall]) / dx if i_wall >= 0 else math.inf,
                       energy=float(e_sum), energy_at=int(i_fast))

    def budget(self, state) -> float:
        """The energy the fluid has to spend at the start: its potential energy above its lowest
        particle plus its kinetic energy (J, or J/m in 2D)."""
        f = state.kind == FLUID
        g = float(np.linalg.norm(self.gvec))
        height = -(self.gvec @ state.pos[:, f]) / g if g > 0 else np.zeros(int(f.sum()))
        m = state.mass[f]
        if not m.size:
            return 0.0
        return float(np.sum(m * g * (height - height.min())) + 0.5 * np.sum(m * np.sum(state.vel[:, f] ** 2, axis=0)))


@dataclass(frozen=True)
class Settings:
    """The few settings of a run that the advice depends on (:meth:`of` an experiment)."""

    cfl: float | None = None  # integrator.cfl, where the integrator has one
    fluid_like: bool = False  # walls that behave as fluid (dynamic)
    boundary: str = ""  # boundary.type
    coefficient: float | None = None  # boundary.coefficient in effect (repulsive walls)
    viscosity: str = ""  # viscosity.type
    density_diffusion: float = 0.0  # delta of the density-diffusion term (0: none)
    tensile_eps_neg: float | None = None  # eps_neg of the tensile_correction term (None: none)

    @classmethod
    def of(cls, exp, fluid_like: bool | None = None) -> "Settings":
        b = exp.boundary
        coefficient = getattr(b, "coefficient", None)
        if coefficient is None and getattr(b, "form", None) is not None:  # the repulsive plugin's defaults
            coefficient = 0.01 if b.form == "sphysics" else 0.4
        delta, eps = float(exp.density_diffusion or 0.0), None
        for term in exp.terms:
            kind = term.get("type") if isinstance(term, dict) else getattr(term, "type", None)
            get = term.get if isinstance(term, dict) else (lambda k, d=None, t=term: getattr(t, k, d))
            if kind == "density_diffusion":
                delta = float(get("delta", 0.1) or 0.0)
            elif kind == "tensile_correction":
                eps = float(get("eps_neg", 0.2))
        cfl = getattr(exp.integrator, "cfl", None)
        return cls(cfl=float(cfl) if isinstance(cfl, (int, float)) else None,
                   fluid_like=bool(fluid_like if fluid_like is not None else b.type == "dynamic"),
                   boundary=b.type, coefficient=coefficient, viscosity=exp.viscosity.type,
                   density_diffusion=delta, tensile_eps_neg=eps)


#: the CFL at and below which the dam break's density and energy stayed below their levels
#: (docs/stability.md, "How the levels were chosen")
MEASURED_CFL = 0.2


def _lower_cfl(s: Settings, measured: str) -> str:
    if s.cfl is None:
        return "halve the integrator's time step"
    if s.cfl > MEASURED_CFL:
        return f"set integrator.cfl: {MEASURED_CFL:g} (today {s.cfl:g}" + (f"; {measured})" if measured else ")")
    return f"set integrator.cfl: {s.cfl / 2:g} (half today's {s.cfl:g})"


def _density(s: Settings) -> str:
    if s.cfl is not None and s.cfl > MEASURED_CFL:
        return _lower_cfl(s, "the dam break at CFL 1.0 left the density band, at CFL 0.2 it stayed below "
                             "0.033 over 0.4 s")
    if not s.density_diffusion:
        return ("set density_diffusion: 0.1 (delta-SPH: in the rotating patch with artificial viscosity and "
                "the tensile correction it cut the density noise from 7.1e-3 to 3.8e-4)")
    return _lower_cfl(s, "")


def _energy(s: Settings) -> str:
    if s.cfl is not None and s.cfl > MEASURED_CFL:
        return _lower_cfl(s, "the dam break at CFL 1.0 gained 20 % of its budget 0.018 s before it blew up, "
                             "at CFL 0.2 at most 8 %")
    if not s.fluid_like:
        return ("set boundary.type: dynamic (the dam break at CFL 0.2-0.5 gained at most 0.6 % of its budget "
                "with dynamic walls, 8 % with repulsive ones: their force does work on the fluid)")
    return _lower_cfl(s, "")


def _pair(s: Settings) -> str:
    if s.viscosity != "artificial":
        change = "set viscosity.type: artificial" if s.fluid_like else \
            "set boundary.type: dynamic and viscosity.type: artificial"
        return (f"{change} (dynamic walls with artificial viscosity kept the dam break's closest pairs at "
                f"0.30-0.38 dx, the paper's physics at 0.11-0.23 dx)")
    if not s.density_diffusion:
        return "set density_diffusion: 0.1 (the tensile correction needs delta-SPH with artificial viscosity)"
    if s.tensile_eps_neg is None:
        return ("add the term tensile_correction with eps_neg: 0.4, e.g. --set 'terms+=[{type: "
                "tensile_correction, eps_neg: 0.4}]' (with artificial viscosity and delta-SPH it took the "
                "rotating patch from clumped to stable, closest pair 0.515 dx)")
    return (f"set the tensile_correction term's eps_neg: {min(2.0 * s.tensile_eps_neg, 1.0):g} (twice "
            f"today's {s.tensile_eps_neg:g}; 0.4 took the rotating patch from clumped to stable)")


def _wall_line(s: Settings) -> str:
    if s.coefficient is not None:
        return (f"set boundary.coefficient: {2.0 * s.coefficient:g} (2x today's {s.coefficient:g}; doubling the "
                f"default 0.4 kept the example dam break's fluid 0.1 dx or more off its walls over 0.4 s, its "
                f"front 4 % ahead at 0.2 s)")
    return ("set boundary.type: dynamic (dynamic walls kept the dam break's fluid 0.88 dx or more from "
            "their particles)")


def _wall_particle(s: Settings) -> str:
    return _lower_cfl(s, "") + " (no remedy has been measured for fluid-like walls yet: docs/stability.md)"


_ADVICE = {"density": _density, "energy": _energy, "pair": _pair, "wall line": _wall_line,
           "wall particle": _wall_particle}


def advice(quantity: str, wall_kind: str, settings: Settings | None = None) -> str:
    """One action to take for ``quantity`` (``wall_kind``: 'line' or 'particle'), with the value to
    try, chosen from what docs/stability.md measured and what the run (``settings``, a
    :class:`Settings`; an experiment is read with :meth:`Settings.of`) does not already do."""
    if settings is None:
        settings = Settings(fluid_like=wall_kind == "particle")
    elif not isinstance(settings, Settings):
        settings = Settings.of(settings, fluid_like=wall_kind == "particle")
    return _ADVICE[f"wall {wall_kind}" if quantity == "wall" else quantity](settings)


def crossed_levels(reading: Reading, st, growth: float, wall_kind: str) -> list[tuple]:
    """(quantity, value, particle index, what) for each quantity past its level in ``st`` (the
    experiment's ``stability`` section); ``growth``: the energy growth over the budget (NaN when it
    is not checked); ``wall_kind``: 'line' or 'particle'."""
    out = []
    if reading.density > st.warn_density:
        out.append(("density", reading.density, reading.density_at,
                    f"max |rho/rho0 - 1| = {reading.density:.3g} (level {st.warn_density:g}; the run stops "
                    f"outside [{st.density_min:g}, {st.density_max:g}] rho0)"))
    if reading.pair < st.warn_pair_distance:
        out.append(("pair", reading.pair, reading.pair_at,
                    f"min fluid pair distance {reading.pair:.3g} dx (level {st.warn_pair_distance:g} dx: "
                    f"tensile clumping)"))
    if reading.wall >= st.warn_wall_count:
        out.append(("wall", float(reading.wall), reading.wall_at,
                    f"{reading.wall} fluid particle(s) within {st.warn_wall_distance:g} dx of a wall {wall_kind}, "
                    f"the closest {reading.wall_min:.3g} dx (level {st.warn_wall_count})"))
    if growth > st.warn_energy_growth:
        out.append(("energy", growth, reading.energy_at,
                    f"fluid energy grew by {growth:.3g} of its initial budget (level {st.warn_energy_growth:g}), "
                    f"fastest particle"))
    return out
