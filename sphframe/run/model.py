"""The model: what a simulation *is* (particles, compiled physics, the time step).

:class:`Model` is built from a validated experiment: the plugin instances, the
:class:`~sphframe.core.context.BuildContext`, the particles (``state``), the compiled physics and
its ``rates``, the Verlet neighbour list and the memory sort, the paddles and their feedback, the
return pumps, the clock (``time``, ``step_count``, ``dt``, ``evaluations``), the removed particles
(``lost``) and the physical checks.  :meth:`Model.step` advances it by one time step:

    [resort_every steps after the last sort, when the neighbour list is due anyway] bin particles
        by cell, permute all particle arrays into cell order
    paddle_feedback(): paddles with run-time state (AWAS) measure the run
    integrator.step(model): compute_rates(); dt from the rates; half step; move paddles;
        compute_rates(); full step; move paddles (``verlet``: one compute_rates(), dt from it, one
        update, move paddles; its v^{n-1}, rho^{n-1} are in ``carried``).  compute_rates(): [once a particle has moved half the skin] bin_particles and
        build_neighbour_list (pairs within support + skin) -> physics.rates (EoS, [SPS], pair loop)
    time += dt; [settling phase] kinetic damping; [every shepard_every steps] Shepard filter
    [every check_every steps] check(): NaN, density band, domain, wall crossings
    the return pumps move what their capacity allows (relocated(): fresh list, listeners told)

Everything a checkpoint saves belongs to the model (``saved`` and the arrays of
``sphframe.run.checkpoint.MODEL_ARRAYS``), except the schedules of what happens around the loop,
which the callbacks of :class:`sphframe.run.simulation.Simulation` own.

The plugins that act inside the time step receive the model: ``integrator.setup(model)`` and
``step(model)``, ``wavemaker.feedback_setup(model, state)`` and ``feedback(model, state)``, the pumps'
``step(model)``.  They change the particles, so they get the object that owns them, and a model
stepped without any simulation around it (a test, a benchmark) works the same.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import numpy as np
import numba
from numba import njit, prange

from sphframe.experiment import scene as _scene
from sphframe.experiment.config import ExperimentError, term_configs
from sphframe.experiment.geometry import scene_levels
from sphframe.core.context import BuildContext
from sphframe.core.engine import build_physics
from sphframe.limits import MAX_CELLS
from sphframe.run.monitor import Monitor
from sphframe.core.neighbours import REACH, CellGrid, Permuter, bin_particles, build_neighbour_list, max_displacement2
from sphframe.core.particles import FLUID, KIND_NAMES, LOST
from sphframe.run.pump import ReturnPump
from sphframe.registry import PluginError, get_registry, plugin_code


class SimulationError(RuntimeError):
    """The run became unphysical; the message says what failed, where and when."""


@dataclass
class Rates:
    acc: np.ndarray
    drho: np.ndarray
    xsph: np.ndarray
    sig: np.ndarray
    flags: np.ndarray
    press: np.ndarray
    csound: np.ndarray
    tau: np.ndarray  # sub-particle stress / rho^2 (SPS only)
    prho2: np.ndarray  # p / rho^2
    vol: np.ndarray  # m / rho, the particle's volume (m^3, or m^2 in 2D)
    vgrad: np.ndarray  # velocity gradient kept for the lagged SPS stress


@njit(cache=True)
def check_state(pos, vel, rho, kind, flags, lower, upper, rho_lo, rho_hi):
    """0 if all is well, else (code, particle): 1 NaN/inf, 2 outside the domain, 3 density outside
    the band, 4 crossed a wall (flags holds wall index + 1)."""
    dim = pos.shape[0]
    for i in range(rho.shape[0]):
        if kind[i] != FLUID:
            continue
        bad = not math.isfinite(rho[i])
        for d in range(dim):
            if not (math.isfinite(pos[d, i]) and math.isfinite(vel[d, i])):
                bad = True
        if bad:
            return 1, i
        for d in range(dim):
            if pos[d, i] < lower[d] or pos[d, i] > upper[d]:
                return 2, i
        if rho[i] < rho_lo or rho[i] > rho_hi:
            return 3, i
        if flags[i] != 0:
            return 4, i
    return 0, -1


@njit(parallel=True, cache=True)
def damp_velocities(vel, kind, factor):
    for i in prange(kind.shape[0]):
        if kind[i] == FLUID:
            for d in range(vel.shape[0]):
                vel[d, i] *= factor


def _make_mover(kinematics, group_id: int, dim: int, with_state: bool = False):
    """The compiled mover of one paddle; ``with_state``: its kinematics take the run-time state array
    as a fifth argument (Wavemaker.feedback_size), else the state passed is not used."""
    THREE = dim == 3
    if with_state:
        @njit(inline="always")
        def kin(t, x0, y0, z0, state):
            return kinematics(t, x0, y0, z0, state)
    else:
        @njit(inline="always")
        def kin(t, x0, y0, z0, state):
            return kinematics(t, x0, y0, z0)

    @njit(parallel=True)
    def move(t, pos, vel, pos0, normal, group, state):
        for i in prange(group.shape[0]):
            if group[i] == group_id:
                x, y, z, u, v, w, nx, ny, nz = kin(t, pos0[0, i], pos0[1, i], pos0[2, i] if THREE else 0.0,
                                                   state)
                pos[0, i] = x
                pos[1, i] = y
                vel[0, i] = u
                vel[1, i] = v
                normal[0, i] = nx
                normal[1, i] = ny
                if THREE:
                    pos[2, i] = z
                    vel[2, i] = w
                    normal[2, i] = nz

    return move


def instantiate(registry, family, config):
    cls = registry.get(family, config.type)
    with plugin_code(cls, "__init__", registry):
        return cls(config)


def build_context(exp, kernel) -> BuildContext:
    """The constants every compiled loop closes over, from the experiment and the kernel's support."""
    dim = exp.dim
    swl, depth = scene_levels(exp)
    g = math.sqrt(sum(c * c for c in exp.gravity))
    grav = tuple(exp.gravity) + (0.0,) * (3 - dim)
    h = exp.h_factor * math.sqrt(dim) * exp.dx
    c0 = exp.sound_speed or exp.sound_speed_coefficient * math.sqrt(g * depth)
    ctx = BuildContext(dim=dim, dx=exp.dx, h=h, rho0=exp.rho0, c0=c0, gamma=exp.gamma, gravity=grav,
                       still_water_level=swl, depth=depth, support=kernel.support * h)
    _check_constants(ctx)
    return ctx


def _check_constants(ctx):
    """The derived physical constants must be finite (huge rho0, gravity, sound_speed or depth
    overflow them)."""
    c0 = ctx.c0
    derived = (("speed of sound c0 (m/s)", c0), ("smoothing length h (m)", ctx.h),
               ("Tait stiffness B = rho0 c0^2 / gamma (Pa)", c0 * c0 * ctx.rho0 / ctx.gamma),
               ("hydrostatic pressure rho0 g depth (Pa)", ctx.rho0 * ctx.g * ctx.depth))
    for label, value in derived:
        if not math.isfinite(value):
            raise ExperimentError(f"the {label} derived from rho0, gravity, sound_speed, "
                                  f"sound_speed_coefficient, depth and dx is {value}: use physical values")


class Model:
    """The particles of an experiment, their compiled physics and its time step (module docstring).

    ``Model(experiment)`` builds everything (the particles at rest, the paddles at t = 0); each
    :meth:`step` advances one time step.  :class:`sphframe.Simulation` runs a model to the end with
    its probes, output and checkpoints; ``Simulation(model)`` takes one built here (a subclass that
    overrides :meth:`compute_rates`, say)."""

    #: scalar attributes a checkpoint saves and restores (JSON)
    saved = ("time", "step_count", "dt", "evaluations", "lost", "list_builds", "_list_valid", "_sorted_at")

    def __init__(self, experiment, registry=None):
        self.exp = exp = experiment
        self.registry = registry or get_registry()
        self._instantiate_plugins()
        self.ctx = build_context(exp, self.kernel)
        # cells as large as the Verlet list's radius, so that the 3x3 stencil holds every listed pair
        self._list_radius = self.ctx.support * (1.0 + exp.neighbour_skin)
        self._check_scene_size()
        self.state = _scene.build_particles(exp, self.boundary, self.wavemakers, self.ctx)
        self.pumps = self._build_pumps()
        self.lower, self.upper = self._domain()
        self._check_cells(self.lower, self.upper)
        self.grid = CellGrid.cover(self.lower, self.upper, self._list_radius / REACH)
        self._check_cells(self.lower, self.upper, self.grid.n_cells)
        self._compile()
        self._allocate_neighbour_search()
        self._build_paddles()
        self._start_clock()
        #: called with the memory indices of particles the scene moved (a pump): the probes' relocated
        self.on_relocated: list[Callable] = []
        #: per-particle arrays a plugin keeps from step to step (the Verlet integrator's v^{n-1}, rho^{n-1}):
        #: the memory sort permutes them with the state
        self.carried: list[np.ndarray] = []
        with plugin_code(self.integrator, "setup", self.registry):
            self.integrator.setup(self)
        for k in self._feedback:
            with plugin_code(self.wavemakers[k], "feedback_setup", self.registry):
                self.wavemakers[k].feedback_setup(self, self._paddle_state[k])
        self.move_paddles(0.0)

    # ---- construction ------------------------------------------------------------------------------
    def _instantiate_plugins(self):
        exp, reg = self.exp, self.registry
        try:
            self.kernel = instantiate(reg, "kernel", exp.kernel)
            self.viscosity = instantiate(reg, "viscosity", exp.viscosity)
            self.boundary = instantiate(reg, "boundary", exp.boundary)
            self.integrator = instantiate(reg, "integrator", exp.integrator)
            self.wavemakers = [instantiate(reg, "wavemaker", c) for c in exp.wavemakers]
            self.terms = [instantiate(reg, "term", c) for c in term_configs(exp, reg)]
        except PluginError as exc:
            raise ExperimentError(str(exc)) from None
        src = getattr(exp, "_source_path", None)
        for wm in self.wavemakers:  # files named by a wavemaker (signal_file) are relative to the experiment's
            if src is not None and hasattr(wm, "base_dir"):
                wm.base_dir = Path(src).parent

    def _check_scene_size(self):
        """Size guards from the geometry alone, before anything large is allocated."""
        exp = self.exp
        paddle_lines = []
        for wm in self.wavemakers:
            with plugin_code(wm, "rest_polyline", self.registry):
                paddle_lines.append(np.asarray(wm.rest_polyline(self.ctx), float))
        _scene.check_size(exp, self.boundary, paddle_lines)
        if exp.domain is None:
            self._check_cells(*_scene.scene_box(exp, paddle_lines, self.ctx.support))
        else:
            self._check_cells(np.asarray(exp.domain.lower, float), np.asarray(exp.domain.upper, float))

    def _domain(self):
        """(lower, upper) of the domain: the experiment's (every particle inside it), else around the scene."""
        exp = self.exp
        if exp.domain is None:
            return _scene.default_domain(exp, self.state, self.ctx.support)
        lo, hi = np.asarray(exp.domain.lower, float), np.asarray(exp.domain.upper, float)
        inside = np.all((self.state.pos >= lo[:, None]) & (self.state.pos <= hi[:, None]), axis=0)
        if not inside.all():
            i = int(np.argmin(inside))
            raise ExperimentError(f"domain: the particle at {self.state.pos[:, i].round(4).tolist()} m "
                                  f"({KIND_NAMES[int(self.state.kind[i])]}) lies outside the domain "
                                  f"{lo.tolist()}..{hi.tolist()}: enlarge domain or drop it")
        return lo, hi

    def _compile(self):
        """The composed physics, the terms' fields, the rates arrays and the viscous time step limit."""
        n, dim = self.state.n, self.exp.dim
        # on one thread the loops are compiled serially: bit-identical, half the compile time
        self.physics = build_physics(self.kernel, self.viscosity, self.boundary, self.ctx, self.terms,
                                     self.exp.fast_math, registry=self.registry,
                                     parallel=numba.get_num_threads() > 1)
        self.use_xsph = self.physics.position  # rates.xsph holds the sum of the terms' position parts
        self._allocate_fields()
        with plugin_code(self.viscosity, "viscous_dt", self.registry):
            self.viscous_dt = self.viscosity.viscous_dt(self.ctx)
        self.rates = Rates(acc=np.zeros((dim, n)), drho=np.zeros(n), xsph=np.zeros((dim, n)),
                           sig=np.zeros(n), flags=np.zeros(n, np.int64), press=np.zeros(n),
                           csound=np.zeros(n), tau=np.zeros((self.physics.n_stress, n)),
                           prho2=np.zeros(n), vol=np.zeros(n), vgrad=np.zeros((self.physics.n_vgrad, n)))

    def _allocate_neighbour_search(self):
        """The cell arrays, the memory permuter and the Verlet list: pairs within support (1 + skin),
        kept until a particle may have come from beyond it (moved half the skin); rows start wide
        enough for a particle packed at dx."""
        n, exp = self.state.n, self.exp
        self._cell_of = np.zeros(n, np.int64)
        self._cell_start = np.zeros(self.grid.n_cells + 1, np.int64)
        self._fill = np.zeros(self.grid.n_cells, np.int64)
        self._order = np.zeros(n, np.int64)
        self._outside = np.zeros(n, np.int8)
        self._permuter = Permuter(n)
        self._rho_tmp = np.zeros(n)
        self._list_slack2 = (0.5 * exp.neighbour_skin * self.ctx.support) ** 2
        ball = (math.pi * (self._list_radius / exp.dx) ** 2 if exp.dim == 2
                else 4.0 / 3.0 * math.pi * (self._list_radius / exp.dx) ** 3)
        self._nbr = np.zeros((n, int(1.3 * ball) + 8), np.uint32)
        self._nnb = np.zeros(n, np.int32)
        self._pos_ref = np.zeros_like(self.state.pos)
        self._list_valid = False
        self.list_builds = 0
        self._sorted_at = -(10**9)
        self._lower3 = self.grid.lower
        self._inv_cell = 1.0 / self.grid.cell

    def _build_paddles(self):
        """One compiled mover per wavemaker, and the run-time state of paddles with feedback (active
        absorption): row k for wavemaker k."""
        self._movers = []
        sizes = []
        for wm in self.wavemakers:
            with plugin_code(wm, "feedback_size", self.registry):
                sizes.append(int(wm.feedback_size(self.ctx)))
        self._paddle_state = np.zeros((len(sizes), max(sizes, default=0)))
        for k, wm in enumerate(self.wavemakers):
            with plugin_code(wm, "build", self.registry):
                self._movers.append(_make_mover(wm.build(self.ctx), k + 1, self.exp.dim, sizes[k] > 0))
        self._feedback = [k for k, n in enumerate(sizes) if n > 0]

    def _start_clock(self):
        """t = 0, no step, no particle lost; the settling phase's damping time and the monitor."""
        exp, n = self.exp, self.state.n
        self.time = 0.0
        self.step_count = 0
        self.dt = 0.0
        self.evaluations = 0
        self.lost: list[tuple] = []  # (time s, step, pid, x, y, z m, reason) of each removed particle
        self._park = self.lower - 10.0 * self.ctx.support  # where removed particles are kept
        self._max_lost = int(exp.stability.max_lost_fraction * self.state.count(FLUID))
        self._relax_tau = exp.relaxation.time_scale or max(exp.relaxation.duration, 1e-30) / 10.0
        self.monitor = Monitor(n, exp.dim, self.ctx.gravity, self.ctx.rho0, self.ctx.B, self.ctx.gamma, exp.dx,
                               line_walls=not self.boundary.fluid_like)

    def _build_pumps(self) -> list[ReturnPump]:
        """The scene's return pumps (a flume's ``pump:``)."""
        pumps = []
        for k, item in enumerate(self.exp.scene):
            if getattr(item, "pump", None) is not None:
                try:
                    pumps.append(ReturnPump(item, k, self.ctx, self.state.n))
                except ValueError as exc:
                    raise ExperimentError(str(exc)) from None
        return pumps

    def _allocate_fields(self):
        """The terms' per-particle fields: rows of ``state.extra``, set to their initial values."""
        s = self.state
        s.extra = np.zeros((sum(f.components for f in self.physics.fields), s.n))
        for f in self.physics.fields:
            s.extra[f.row:f.row + f.components] = f.initial

    def _check_cells(self, lo, hi, n_cells=None):
        """Refuse a neighbour-search grid of more than MAX_CELLS cells (counted in floating point
        from the box when ``n_cells`` is not given, so an absurd box cannot overflow)."""
        if n_cells is None:
            with np.errstate(over="ignore", invalid="ignore"):
                extent = np.asarray(hi, float) - np.asarray(lo, float)
                n_cells = float(np.prod(np.maximum(1.0, np.ceil(extent * (REACH / self._list_radius)))))
        if not n_cells <= MAX_CELLS:
            raise ExperimentError(f"domain {np.asarray(lo).tolist()}..{np.asarray(hi).tolist()} m needs "
                                  f"{n_cells:.3g} neighbour-search cells at dx = {self.exp.dx:g} m, more than "
                                  f"{MAX_CELLS:,}: shrink the domain or the scene, or use a larger dx")

    # ---- the time step -----------------------------------------------------------------------------
    def step(self):
        """One time step and what follows it: damping, Shepard filter, checks, pumps."""
        exp = self.exp
        self.sort_memory_if_due()
        self.paddle_feedback()
        self.dt = self.integrator.step(self)
        self.time += self.dt
        self.step_count += 1
        if self.time < exp.relaxation.duration:
            damp_velocities(self.state.vel, self.state.kind, math.exp(-self.dt / self._relax_tau))
        if exp.shepard_every and self.step_count % exp.shepard_every == 0:
            self.filter_density()
        if self.step_count % exp.stability.check_every == 0:
            self.check()
        for pump in self.pumps:
            pump.step(self)

    def relocated(self, index):
        """Particles ``index`` (memory indices) were moved by the scene (a pump): rebuild the Verlet
        list, clear their lagged stress, flags and term fields, tell ``on_relocated`` (the probes)."""
        self._list_valid = False
        self.rates.flags[index] = 0
        if self.rates.tau.shape[0]:
            self.rates.tau[:, index] = 0.0
        for f in self.physics.fields:
            self.state.extra[f.row:f.row + f.components, index] = f.initial
        for listener in self.on_relocated:
            listener(index)

    def field(self, name: str) -> np.ndarray:
        """A term-owned per-particle field (a view into ``state.extra``): (N,) for one component,
        (components, N) otherwise, in the current memory order (index by ``state.pid`` to follow a
        particle)."""
        for f in self.physics.fields:
            if f.name == name:
                rows = self.state.extra[f.row:f.row + f.components]
                return rows[0] if f.components == 1 else rows
        known = ", ".join(f.name for f in self.physics.fields) or "none"
        raise KeyError(f"no term owns a field {name!r}; fields: {known}")

    # ---- compiled building blocks the integrator orchestrates ---------------------------------------
    def bin(self):
        s = self.state
        return bin_particles(s.pos, self._lower3, self._inv_cell, self.grid.shape, self._cell_of,
                             self._cell_start, self._fill, self._order, self._outside)

    def sort_memory(self):
        """Permute every per-particle array into cell order (improves locality of the pair loop),
        with the rates that carry over to the next evaluation (the lagged sub-particle stress) and the
        arrays plugins keep between steps (``carried``)."""
        self.bin()
        s = self.state
        carried = [self.rates.tau] if self.rates.tau.shape[0] else []
        self._permuter.apply([getattr(s, name) for name in s.PER_PARTICLE] + carried + self.carried, self._order)
        self._list_valid = False
        self._sorted_at = self.step_count

    def sort_memory_if_due(self):
        """At a step boundary: re-sort memory once ``resort_every`` steps have passed and the
        neighbour list has to be rebuilt anyway (a sort invalidates it), or at the latest after
        4 x ``resort_every`` steps."""
        since = self.step_count - self._sorted_at
        every = self.exp.resort_every
        if since >= every and (since >= 4 * every or not self._list_fresh()):
            self.sort_memory()

    def _list_fresh(self) -> bool:
        return self._list_valid and max_displacement2(self.state.pos, self._pos_ref) < self._list_slack2

    def invalidate_neighbours(self):
        """Force a fresh neighbour list at the next evaluation (call after editing particle kinds
        or reordering particle arrays by hand; moving particles is detected on its own)."""
        self._list_valid = False

    def update_neighbours(self):
        """Rebuild the Verlet list once any particle has moved half the skin since it was built (two
        particles closing in could then be inside the support without being on each other's list)."""
        if self._list_fresh():
            return
        s = self.state
        self.bin()
        longest = build_neighbour_list(s.pos, s.kind, self._order, self._cell_of, self._cell_start,
                                       self.grid.shape, self._list_radius, self.boundary.fluid_like,
                                       self._nbr, self._nnb)
        if longest > self._nbr.shape[1]:  # rows were cut: widen (rare; allocates once)
            self._nbr = np.zeros((s.n, int(1.25 * longest) + 4), np.uint32)
            build_neighbour_list(s.pos, s.kind, self._order, self._cell_of, self._cell_start,
                                 self.grid.shape, self._list_radius, self.boundary.fluid_like,
                                 self._nbr, self._nnb)
        self._pos_ref[...] = s.pos
        self._list_valid = True
        self.list_builds += 1

    def compute_rates(self):
        self.update_neighbours()
        s, r = self.state, self.rates
        self.physics.rates(s.pos, s.vel, s.rho, s.mass, s.kind, s.normal, s.spacing, s.depth, r.press,
                           r.csound, r.prho2, r.vol, r.tau, r.vgrad, self._nbr, self._nnb, r.acc, r.drho, r.xsph,
                           r.sig, r.flags, s.extra)
        self.evaluations += 1

    def filter_density(self):
        """Shepard filter of the fluid density (one compiled call over the Verlet list)."""
        self.update_neighbours()
        s = self.state
        self.physics.shepard(s.pos, s.rho, s.mass, s.kind, self._nbr, self._nnb, self._rho_tmp)

    def dt_limits(self):
        r = self.rates
        return self.physics.dt_limits(r.acc, r.sig, r.csound, self.state.kind)

    def move_paddles(self, t):
        s = self.state
        for k, move in enumerate(self._movers):
            move(t, s.pos, s.vel, s.pos0, s.normal, s.group, self._paddle_state[k])

    def paddle_feedback(self):
        """At a step boundary: the paddles with run-time state update it from the run (active
        absorption measures the elevation in front of the face)."""
        for k in self._feedback:
            self.wavemakers[k].feedback(self, self._paddle_state[k])

    def pressure(self):
        """Pressure (Pa) of every particle at the current density."""
        r = self.rates
        self.physics.eos(self.state.rho, r.press, r.csound)
        return r.press

    # ---- checks ------------------------------------------------------------------------------------
    def fail(self, message):
        raise SimulationError(f"t = {self.time:.6g} s, step {self.step_count}: {message}")

    def check(self):
        """Stop on NaN, a density out of band, a particle leaving the domain or crossing a wall; with
        ``stability.lost_particles: remove`` the last two take the particle out instead."""
        s, st = self.state, self.exp.stability
        rho0 = self.ctx.rho0
        while True:
            code, i = check_state(s.pos, s.vel, s.rho, s.kind, self.rates.flags, self.lower, self.upper,
                                  st.density_min * rho0, st.density_max * rho0)
            if code == 0:
                return
            what = self._diagnose(code, i)
            if code in (2, 4) and st.lost_particles == "remove":
                self.remove_particle(i, what)
                continue
            self.fail(f"fluid particle {int(s.pid[i])} at {np.round(s.pos[:, i], 5).tolist()} m: {what}")

    def _diagnose(self, code, i):
        s, st = self.state, self.exp.stability
        if code == 1:
            return "non-finite position, velocity or density (NaN/inf)"
        if code == 2:
            return f"left the domain {self.lower.round(4).tolist()}..{self.upper.round(4).tolist()} m"
        if code == 3:
            return (f"density {s.rho[i]:.2f} kg/m^3 outside the band [{st.density_min}, "
                    f"{st.density_max}] x rho0 (try a smaller dx, a higher sound_speed_coefficient or "
                    f"a lower CFL)")
        j = int(self.rates.flags[i]) - 1
        return (f"crossed the wall at wall particle {int(s.pid[j])} "
                f"({np.round(s.pos[:, j], 5).tolist()} m, {KIND_NAMES[int(s.kind[j])]})")

    def remove_particle(self, i, reason: str):
        """Take fluid particle ``i`` out of the run: it becomes kind ``lost``, parked outside the domain
        (beyond every neighbour's reach), at rest and without wall data; its removal is logged."""
        s = self.state
        xyz = [float(v) for v in s.pos[:, i]] + [0.0] * (3 - s.pos.shape[0])
        self.lost.append((self.time, self.step_count, int(s.pid[i]), *xyz, reason))
        s.kind[i] = LOST
        s.pos[:, i] = self._park
        s.vel[:, i] = 0.0
        s.normal[:, i] = 0.0
        s.spacing[i] = 0.0
        s.depth[i] = -np.inf
        self.rates.flags[i] = 0
        self._list_valid = False
        if len(self.lost) > self._max_lost:
            self.fail(f"{len(self.lost)} fluid particles removed, more than stability.max_lost_fraction = "
                      f"{self.exp.stability.max_lost_fraction} of the fluid; the last: pid {int(s.pid[i])} at "
                      f"{np.round(xyz[:s.pos.shape[0]], 5).tolist()} m, {reason} (a smaller dx, dynamic walls "
                      f"or a lower CFL keep particles in; raise max_lost_fraction to accept more loss)")

    def read_monitor(self):
        """The monitor's quantities now (a :class:`sphframe.run.monitor.Reading`), from the Verlet list of
        the last evaluation."""
        return self.monitor.read(self.state, self._nbr, self._nnb, self.exp.stability.warn_wall_distance)
