"""The simulation: builds particles and compiled physics from an experiment and runs it.

One time step, as orchestrated by the integrator (Python calls a handful of compiled functions):

    [resort_every steps after the last sort, when the neighbour list is due anyway] bin particles
        by cell, permute all particle arrays into cell order
    compute_rates():  [once a particle has moved half the skin] bin_particles (counting sort) and
        build_neighbour_list (the Verlet list: pairs within support + skin)  ->  physics.rates
        (EoS, [SPS stress], the pair loop over the list)
    integrator: dt from the rates; half step; move paddles; compute_rates(); full step; move paddles
    [every check_every steps] check_state: NaN, density band, domain, wall crossings
    [every monitor_every steps] the early-warning monitor (sphframe.monitor): read only
    probes whose sampling time has come; snapshot when its time has come
"""
from __future__ import annotations

import contextlib
import json
import math
import signal
import sys
import threading
import time as _time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import numba
from numba import njit, prange

from sphframe.experiment import scene as _scene
from sphframe.experiment.config import ExperimentError, expand_scene, term_configs
from sphframe.core.context import BuildContext
from sphframe.core.engine import build_physics
from sphframe.interfaces import Probe
from sphframe.limits import MAX_CELLS, check_sampling
from sphframe.run.monitor import Monitor, advice, crossed_levels
from sphframe.core.neighbours import REACH, CellGrid, Permuter, bin_particles, build_neighbour_list, max_displacement2
from sphframe.run.checkpoint import check_resume, checkpoint_path, load as load_checkpoint, save as save_checkpoint
from sphframe.run.output import DiskFull, OutputError, OutputWriter, shown_path, versions
from sphframe.core.particles import FLUID, KIND_NAMES, LOST
from sphframe.run.pump import PumpRecord, ReturnPump
from sphframe.registry import PluginError, get_registry, plugin_code


class SimulationError(RuntimeError):
    """The run became unphysical; the message says what failed, where and when."""


class RunInterrupted(KeyboardInterrupt):
    """The run stopped at a step boundary on SIGTERM or SIGINT; its file is marked ``interrupted``.
    ``signum``: the signal; ``checkpoint``: the checkpoint to resume from (None without a
    ``checkpoint:`` section)."""

    def __init__(self, message: str, signum: int, checkpoint: Path | None = None):
        super().__init__(message)
        self.signum = signum
        self.checkpoint = checkpoint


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


@dataclass
class RunResult:
    status: str
    steps: int
    time: float
    wall_time: float
    output: Path | None
    particles: int = 0
    message: str = ""
    lost: int = 0  # fluid particles removed (stability.lost_particles: remove)
    warnings: tuple = ()  # the early-warning lines the run printed (stability.monitor_every)

    @property
    def particle_steps_per_second(self) -> float:
        return self.particles * self.steps / self.wall_time if self.wall_time > 0 else float("nan")


def print_warning(line: str):
    """The default warning stream of :meth:`Simulation.run`: one line on stderr."""
    print(line, file=sys.stderr, flush=True)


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


def output_path_of(exp, output_path=None) -> Path:
    """The run file of ``exp``: ``output_path``, else ``output.path``, else ``<name>.h5``.  A relative
    path given on the command line (``output_path``, ``-o``, ``--set output.path=``) is taken from the
    working directory, one written in the experiment file (and the default) from that file's folder;
    returned as a user can paste it (:func:`sphframe.run.output.shown_path`)."""
    if output_path is not None:
        return shown_path(output_path)
    p = Path(exp.output.path) if exp.output.path else Path(f"{exp.name}.h5")
    src = getattr(exp, "_source_path", None)
    if not p.is_absolute() and src is not None and not getattr(exp, "_output_from_command_line", False):
        p = Path(src).parent / p
    return shown_path(p)


def _instantiate(registry, family, config):
    cls = registry.get(family, config.type)
    with plugin_code(cls, "__init__", registry):
        return cls(config)


def _scene_levels(exp):
    """(still-water level, deepest water depth) from the fluid primitives (m)."""
    tops, bottoms = [], []
    for _, item in expand_scene(exp.scene):
        if item.type == "fluid_block":
            tops.append(item.surface if item.surface is not None else item.upper[-1])
            bottoms.append(item.lower[-1])
        elif item.type == "fluid_polygon":
            ys = [p[-1] for p in item.points]
            tops.append(item.surface if item.surface is not None else max(ys))
            bottoms.append(min(ys))
    swl = exp.still_water_level if exp.still_water_level is not None else max(tops)
    depth = exp.depth if exp.depth is not None else max(t - b for t, b in zip(tops, bottoms))
    return swl, depth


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


class Simulation:
    """A configured, ready-to-run SPH model.

    ``Simulation(experiment, probes=[MyProbe(...)])`` builds everything; ``run()`` integrates to
    ``experiment.time.end`` writing the HDF5 output.  Subclasses may override :meth:`extra_probes`
    or :meth:`on_step` (called every step with the simulation; keep it cheap).
    """

    def __init__(self, experiment, probes: list[Probe] | tuple = (), registry=None,
                 output_path: str | Path | None = None, overwrite: bool | None = None):
        self.exp = exp = experiment
        self.registry = registry or get_registry()
        try:
            self.kernel = _instantiate(self.registry, "kernel", exp.kernel)
            self.viscosity = _instantiate(self.registry, "viscosity", exp.viscosity)
            self.boundary = _instantiate(self.registry, "boundary", exp.boundary)
            self.integrator = _instantiate(self.registry, "integrator", exp.integrator)
            self.wavemakers = [_instantiate(self.registry, "wavemaker", c) for c in exp.wavemakers]
            self.probes = [_instantiate(self.registry, "probe", c) for c in exp.probes]
            self.terms = [_instantiate(self.registry, "term", c) for c in term_configs(exp, self.registry)]
        except PluginError as exc:
            raise ExperimentError(str(exc)) from None
        self.probes += list(probes) + list(self.extra_probes())
        src = getattr(exp, "_source_path", None)
        for wm in self.wavemakers:  # files named by a wavemaker (signal_file) are relative to the experiment's
            if src is not None and hasattr(wm, "base_dir"):
                wm.base_dir = Path(src).parent

        dim = exp.dim
        swl, depth = _scene_levels(exp)
        g = math.sqrt(sum(c * c for c in exp.gravity))
        grav = tuple(exp.gravity) + (0.0,) * (3 - dim)
        h = exp.h_factor * math.sqrt(dim) * exp.dx
        c0 = exp.sound_speed or exp.sound_speed_coefficient * math.sqrt(g * depth)
        self.ctx = BuildContext(dim=dim, dx=exp.dx, h=h, rho0=exp.rho0, c0=c0, gamma=exp.gamma,
                                gravity=grav, still_water_level=swl, depth=depth,
                                support=self.kernel.support * h)
        _check_constants(self.ctx)
        # cells as large as the Verlet list's radius, so that the 3x3 stencil holds every listed pair
        self._list_radius = self.ctx.support * (1.0 + exp.neighbour_skin)
        # size guards from the geometry alone, before anything large is allocated
        paddle_lines = []
        for wm in self.wavemakers:
            with plugin_code(wm, "rest_polyline", self.registry):
                paddle_lines.append(np.asarray(wm.rest_polyline(self.ctx), float))
        _scene.check_size(exp, self.boundary, paddle_lines)
        if exp.domain is None:
            self._check_cells(*_scene.scene_box(exp, paddle_lines, self.ctx.support))
        else:
            self._check_cells(np.asarray(exp.domain.lower, float), np.asarray(exp.domain.upper, float))
        self.state = _scene.build_particles(exp, self.boundary, self.wavemakers, self.ctx)
        n = self.state.n
        self.pumps = self._build_pumps()
        self._check_probes()
        if exp.domain is not None:
            lo, hi = np.asarray(exp.domain.lower, float), np.asarray(exp.domain.upper, float)
            inside = np.all((self.state.pos >= lo[:, None]) & (self.state.pos <= hi[:, None]), axis=0)
            if not inside.all():
                i = int(np.argmin(inside))
                raise ExperimentError(f"domain: the particle at {self.state.pos[:, i].round(4).tolist()} m "
                                      f"({KIND_NAMES[int(self.state.kind[i])]}) lies outside the domain "
                                      f"{lo.tolist()}..{hi.tolist()}: enlarge domain or drop it")
        else:
            lo, hi = _scene.default_domain(exp, self.state, self.ctx.support)
        self.lower, self.upper = lo, hi
        self._check_cells(lo, hi)
        self.grid = CellGrid.cover(lo, hi, self._list_radius / REACH)
        self._check_cells(lo, hi, self.grid.n_cells)

        # on one thread the loops are compiled serially: bit-identical, half the compile time
        self.physics = build_physics(self.kernel, self.viscosity, self.boundary, self.ctx, self.terms,
                                     exp.fast_math, registry=self.registry,
                                     parallel=numba.get_num_threads() > 1)
        self.use_xsph = self.physics.position  # rates.xsph holds the sum of the terms' position parts
        self._allocate_fields()
        with plugin_code(self.viscosity, "viscous_dt", self.registry):
            self.viscous_dt = self.viscosity.viscous_dt(self.ctx)
        self.rates = Rates(acc=np.zeros((dim, n)), drho=np.zeros(n), xsph=np.zeros((dim, n)),
                           sig=np.zeros(n), flags=np.zeros(n, np.int64), press=np.zeros(n),
                           csound=np.zeros(n), tau=np.zeros((self.physics.n_stress, n)),
                           prho2=np.zeros(n), vol=np.zeros(n), vgrad=np.zeros((self.physics.n_vgrad, n)))
        self._cell_of = np.zeros(n, np.int64)
        self._cell_start = np.zeros(self.grid.n_cells + 1, np.int64)
        self._fill = np.zeros(self.grid.n_cells, np.int64)
        self._order = np.zeros(n, np.int64)
        self._outside = np.zeros(n, np.int8)
        self._permuter = Permuter(n)
        self._rho_tmp = np.zeros(n)
        # Verlet list: pairs within support (1 + skin), kept until a particle may have come from
        # beyond it (moved half the skin); rows start wide enough for a particle packed at dx
        skin = exp.neighbour_skin
        self._list_slack2 = (0.5 * skin * self.ctx.support) ** 2
        ball = (math.pi * (self._list_radius / exp.dx) ** 2 if dim == 2
                else 4.0 / 3.0 * math.pi * (self._list_radius / exp.dx) ** 3)
        self._nbr = np.zeros((n, int(1.3 * ball) + 8), np.uint32)
        self._nnb = np.zeros(n, np.int32)
        self._pos_ref = np.zeros_like(self.state.pos)
        self._list_valid = False
        self.list_builds = 0
        self._sorted_at = -(10**9)
        self._lower3 = self.grid.lower
        self._inv_cell = 1.0 / self.grid.cell
        self._movers = []
        sizes = []
        for wm in self.wavemakers:
            with plugin_code(wm, "feedback_size", self.registry):
                sizes.append(int(wm.feedback_size(self.ctx)))
        # run-time state of paddles with feedback (active absorption): row k for wavemaker k
        self._paddle_state = np.zeros((len(sizes), max(sizes, default=0)))
        for k, wm in enumerate(self.wavemakers):
            with plugin_code(wm, "build", self.registry):
                self._movers.append(_make_mover(wm.build(self.ctx), k + 1, dim, sizes[k] > 0))
        self._feedback = [k for k, n in enumerate(sizes) if n > 0]
        self.time = 0.0
        self.step_count = 0
        self.dt = 0.0
        self.evaluations = 0
        self.lost: list[tuple] = []  # (time s, step, pid, x, y, z m, reason) of each removed particle
        self._park = self.lower - 10.0 * self.ctx.support  # where removed particles are kept
        self._max_lost = int(exp.stability.max_lost_fraction * self.state.count(FLUID))
        self.monitor = Monitor(n, dim, grav, self.ctx.rho0, self.ctx.B, self.ctx.gamma, exp.dx,
                               line_walls=not self.boundary.fluid_like)
        # (time s, step, quantity, value, x, y, z m, line) of each early warning
        self.warnings: list[tuple] = []
        self._energy0 = self._energy_budget = math.nan  # J (J/m in 2D), set when a new run opens
        self._warn = None
        self._output_path = output_path
        self._overwrite = overwrite
        with plugin_code(self.integrator, "setup", self.registry):
            self.integrator.setup(self)
        for k in self._feedback:
            with plugin_code(self.wavemakers[k], "feedback_setup", self.registry):
                self.wavemakers[k].feedback_setup(self, self._paddle_state[k])
        self.move_paddles(0.0)
        for probe in self.probes:
            with plugin_code(probe, "setup", self.registry):
                probe.setup(self)

    def _build_pumps(self) -> list[ReturnPump]:
        """The scene's return pumps (a flume's ``pump:``), each recorded as a time series."""
        pumps = []
        for k, item in enumerate(self.exp.scene):
            if getattr(item, "pump", None) is not None:
                try:
                    pumps.append(ReturnPump(item, k, self.ctx, self.state.n))
                except ValueError as exc:
                    raise ExperimentError(str(exc)) from None
        self.probes += [PumpRecord(p, self.exp.time.output_interval / 10.0) for p in pumps]
        return pumps

    def relocated(self, index):
        """Particles ``index`` (memory indices) were moved by the scene (a pump): rebuild the Verlet
        list, clear their lagged stress, flags and term fields, tell the probes."""
        self._list_valid = False
        self.rates.flags[index] = 0
        if self.rates.tau.shape[0]:
            self.rates.tau[:, index] = 0.0
        for f in self.physics.fields:
            self.state.extra[f.row:f.row + f.components, index] = f.initial
        for probe in self.probes:
            with plugin_code(probe, "relocated", self.registry):
                probe.relocated(self, index)

    def _allocate_fields(self):
        """The terms' per-particle fields: rows of ``state.extra``, set to their initial values."""
        s = self.state
        s.extra = np.zeros((sum(f.components for f in self.physics.fields), s.n))
        for f in self.physics.fields:
            s.extra[f.row:f.row + f.components] = f.initial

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

    def _check_probes(self):
        names = [p.name for p in self.probes]
        dup = {n for n in names if names.count(n) > 1}
        if dup:
            raise ExperimentError(f"probes: names must be unique; repeated: {sorted(dup)} "
                                  f"(give each a `name:`)")
        for p in self.probes:
            try:
                check_sampling(f"probe {p.name}: interval", p.interval, self.exp.time.end)
            except ValueError as exc:
                raise ExperimentError(str(exc)) from None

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

    # ---- hooks for subclasses ----------------------------------------------------------------------
    def extra_probes(self):
        """Probes a subclass adds programmatically."""
        return []

    def on_step(self):
        """Called after every step (override in a subclass; keep it cheap)."""

    # ---- compiled building blocks the integrator orchestrates ---------------------------------------
    def bin(self):
        s = self.state
        return bin_particles(s.pos, self._lower3, self._inv_cell, self.grid.shape, self._cell_of,
                             self._cell_start, self._fill, self._order, self._outside)

    def sort_memory(self):
        """Permute every per-particle array into cell order (improves locality of the pair loop),
        with the rates that carry over to the next evaluation (the lagged sub-particle stress)."""
        self.bin()
        s = self.state
        carried = [self.rates.tau] if self.rates.tau.shape[0] else []
        self._permuter.apply([getattr(s, name) for name in s.PER_PARTICLE] + carried, self._order)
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

    # ---- early warnings (sphframe.monitor) ------------------------------------------------------------
    def read_monitor(self):
        """The monitor's quantities now (a :class:`sphframe.monitor.Reading`), from the Verlet list of
        the last evaluation."""
        return self.monitor.read(self.state, self._nbr, self._nnb, self.exp.stability.warn_wall_distance)

    def _start_monitor(self):
        """The energy reference of a new run: its energy now and its budget (sphframe.monitor)."""
        self._energy0 = self.read_monitor().energy
        self._energy_budget = self.monitor.budget(self.state)

    def energy_growth(self, reading) -> float:
        """(energy now - at the start) / budget (-); NaN where it is not checked: with wavemakers
        or pumps (their work is not known) or without a budget."""
        if self.wavemakers or self.pumps or not self._energy_budget > 0.0:
            return math.nan
        return (reading.energy - self._energy0) / self._energy_budget

    def watch(self):
        """Evaluate the monitor; each quantity past its level (``stability.warn_*``) is reported once:
        one line to the run's warning stream, a row of the output's ``warnings`` table and, with
        ``stability.warnings_as_errors``, the end of the run as a failure."""
        reading = self.read_monitor()
        wall_kind = "line" if self.monitor.line_walls else "particle"
        warned = {w[2] for w in self.warnings}
        st, s = self.exp.stability, self.state
        for quantity, value, i, what in crossed_levels(reading, st, self.energy_growth(reading), wall_kind):
            if quantity in warned:
                continue
            xyz = [float(v) for v in s.pos[:, i]] + [0.0] * (3 - s.dim) if i >= 0 else [math.nan] * 3
            where = " ".join(f"{c}={v:.4g}" for c, v in zip("xyz", xyz[:s.dim]))
            line = (f"warning: {what} at {where} m, t={self.time:.4g} s (step {self.step_count}): "
                    f"{advice(quantity, wall_kind)}")
            self.warnings.append((self.time, self.step_count, quantity, float(value), *xyz, line))
            if st.warnings_as_errors:
                self.fail(f"early warning (stability.warnings_as_errors): {line}")
            if self._warn is not None:
                self._warn(line)

    # ---- output ------------------------------------------------------------------------------------
    def output_path(self) -> Path:
        return output_path_of(self.exp, self._output_path)

    def snapshot_fields(self):
        s = self.state
        inv = np.argsort(s.pid, kind="stable")
        pos = s.pos[:, inv]
        if self.lost:
            pos[:, s.kind[inv] == LOST] = np.nan  # removed particles (see the `lost` table)
        out = {"pos": pos, "vel": s.vel[:, inv], "rho": s.rho[inv], "pressure": self.pressure()[inv]}
        for f in self.physics.fields:  # the terms' own fields
            if f.save:
                rows = s.extra[f.row:f.row + f.components, inv]
                out[f.name] = rows[0] if f.components == 1 else rows
        return out

    def _header(self, writer):
        s = self.state
        inv = np.argsort(s.pid, kind="stable")
        c = self.ctx
        attrs = dict(dim=c.dim, dx=c.dx, h=c.h, c0=c.c0, rho0=c.rho0, still_water_level=c.still_water_level,
                     depth=c.depth, support=c.support, n_fluid=s.count(FLUID), n_particles=s.n,
                     threads=numba.get_num_threads(),
                     domain_lower=self.lower, domain_upper=self.upper, name=self.exp.name)
        writer.write_header(self.exp.model_dump_json(), versions(self.registry), attrs,
                            {"pid": s.pid[inv], "kind": s.kind[inv], "mass": s.mass[inv]})
        for k, wm in enumerate(self.wavemakers):
            with plugin_code(wm, "summary", self.registry):
                summary = wm.summary(self.ctx)
            writer.write_meta(f"wavemaker_{k}", summary)

    # ---- the run loop ------------------------------------------------------------------------------
    def run(self, progress=None, progress_every: float = 2.0, write: bool = True,
            resume: bool = False, warn=print_warning) -> RunResult:
        """Integrate to ``time.end``, writing the output file (none with ``write=False``).

        ``resume=True`` continues the run of the existing output file from its checkpoint, bit for
        bit, appending to that file; the experiment must be the one the file was run with
        (:func:`sphframe.checkpoint.check_resume`).  While run() runs in the main thread, SIGTERM
        and SIGINT stop it at the next step boundary: the file is flushed, a checkpoint written
        (with a ``checkpoint:`` section), the file marked ``interrupted`` and
        :class:`RunInterrupted` raised; a second signal stops at once.  ``warn(line)`` receives each
        early warning (default: printed to stderr; None: kept in the file and the result only)."""
        status, message = "failed", "the run stopped without an error message"
        self._warn = warn
        try:
            self._open(write, resume)
            with self._signals_caught():
                self._loop(progress, progress_every)
            status, message = "completed", ""
        except SimulationError as exc:
            status, message = "failed", str(exc)
            raise
        except KeyboardInterrupt as exc:  # RunInterrupted, or a second signal
            status, message = "interrupted", str(exc) or f"interrupted at t = {self.time:.6g} s"
            raise
        except OutputError as exc:  # a full disk
            status, message = "failed", f"t = {self.time:.6g} s: {exc}"
            raise
        except Exception as exc:  # anything else (a plugin's bug, memory, disk) is not a completed run
            status, message = "failed", f"t = {self.time:.6g} s: {type(exc).__name__}: {exc}"
            raise
        finally:
            self._close(status, message)
        writer = self.writer
        result = RunResult(status, self.step_count, self.time, self.wall_time, writer.path if writer else None,
                           particles=self.state.n, message=message, lost=len(self.lost),
                           warnings=tuple(w[-1] for w in self.warnings))
        if progress is not None:
            progress(self._progress_info())
        return result

    def _open(self, write: bool, resume: bool):
        """Open (or reopen) the output and set the probe, snapshot and checkpoint schedules."""
        exp = self.exp
        self.writer = None
        self._t0 = self._checkpoint_wall = _time.perf_counter()
        self._checkpoint_step = -1
        self._wall_before = 0.0  # wall time of the sessions before this one (a resumed run)
        self._first_step_wall = math.nan  # the first step's wall time (holds a new loop's compilation)
        if resume:
            if not write:
                raise ValueError("resume=True continues an output file: it needs write=True")
            path = self.output_path()
            ckpt = check_resume(exp, path)
            saved = load_checkpoint(self, ckpt)
            self.writer = OutputWriter(path, resume=True)
            self.writer.resume_at(saved["n_snapshots"], saved["probe_rows"], numba.get_num_threads())
        else:
            if write:
                overwrite = exp.output.overwrite if self._overwrite is None else self._overwrite
                self.writer = OutputWriter(self.output_path(), overwrite=overwrite)
                self._header(self.writer)
                for p in self.probes:
                    self.writer.add_probe(p)
            self.next_probe = [self.time for _ in self.probes]
            self.next_snap = self.time
            self.last_snap = -math.inf
            c = exp.checkpoint
            self.next_checkpoint = self.time + (c.interval if c is not None and c.interval else 0.0)
            if exp.stability.monitor_every:
                self._start_monitor()
        self._relax_tau = exp.relaxation.time_scale or max(exp.relaxation.duration, 1e-30) / 10.0

    def _loop(self, progress, progress_every):
        last_report = self._t0
        while True:
            self._sample_probes()
            self._snapshot(due=True)
            if self._finished():
                break
            self._step()
            self._checkpoint_if_due()
            if self._stop_signal is not None:
                self._stop_by_signal()
            if progress is not None:
                now = _time.perf_counter()
                if now - last_report >= progress_every:
                    last_report = now
                    progress(self._progress_info())
        if self.time > self.last_snap:
            self._snapshot(due=False)

    def _sample_probes(self):
        for k, p in enumerate(self.probes):
            if self.time >= self.next_probe[k] - 1e-12:
                row = p.sample(self)
                if self.writer is not None:
                    self.writer.probe_row(p.name, self.time, row)
                while self.next_probe[k] <= self.time + 1e-12:
                    self.next_probe[k] += p.interval

    def _snapshot(self, due: bool):
        """A snapshot when its time has come (``due``), or now."""
        if self.writer is None or not self.exp.output.snapshots:
            return
        if due and self.time < self.next_snap - 1e-12:
            return
        self.writer.snapshot(self.step_count, self.time, self.snapshot_fields())
        self.last_snap = self.time
        while self.next_snap <= self.time + 1e-12:
            self.next_snap += self.exp.time.output_interval

    def _finished(self) -> bool:
        max_steps = self.exp.time.max_steps
        return self.time >= self.exp.time.end - 1e-12 or (max_steps is not None and self.step_count >= max_steps)

    def _step(self):
        """One time step and what follows it: damping, Shepard filter, checks, ``on_step``."""
        exp = self.exp
        self.sort_memory_if_due()
        self.paddle_feedback()
        self.dt = self.integrator.step(self)
        self.time += self.dt
        self.step_count += 1
        if self._first_step_wall != self._first_step_wall:
            self._first_step_wall = _time.perf_counter() - self._t0
            self._first_step_mark = (self.time, self.step_count)
        if self.time < exp.relaxation.duration:
            damp_velocities(self.state.vel, self.state.kind, math.exp(-self.dt / self._relax_tau))
        if exp.shepard_every and self.step_count % exp.shepard_every == 0:
            self.filter_density()
        if self.step_count % exp.stability.check_every == 0:
            self.check()
        for pump in self.pumps:
            pump.step(self)
        if exp.stability.monitor_every and self.step_count % exp.stability.monitor_every == 0:
            self.watch()
        self.on_step()

    # ---- checkpoints and signals --------------------------------------------------------------------
    def write_checkpoint(self) -> Path:
        """Write the checkpoint now (at a step boundary, with the output open): ``<stem>.ckpt.h5``."""
        wall_so_far = self._wall_before + (_time.perf_counter() - self._t0)
        keep, self._wall_before = self._wall_before, wall_so_far  # saved: the wall time up to here
        try:
            path = save_checkpoint(self, checkpoint_path(self.writer.path), self.writer)
        finally:
            self._wall_before = keep
        self._checkpoint_step = self.step_count
        self._checkpoint_wall = _time.perf_counter()
        return path

    def _checkpoint_if_due(self):
        c = self.exp.checkpoint
        if c is None or self.writer is None:
            return
        due = c.wall_interval is not None and _time.perf_counter() - self._checkpoint_wall >= c.wall_interval
        if c.interval is not None and self.time >= self.next_checkpoint - 1e-12:
            while self.next_checkpoint <= self.time + 1e-12:
                self.next_checkpoint += c.interval
            due = True
        if due:
            self.write_checkpoint()

    def _stop_by_signal(self):
        name = signal.Signals(self._stop_signal).name
        ckpt = None
        if self.writer is not None and self.exp.checkpoint is not None:
            ckpt = checkpoint_path(self.writer.path)
            if self._checkpoint_step != self.step_count:
                self.write_checkpoint()
        raise RunInterrupted(f"interrupted by {name} at t = {self.time:.6g} s, step {self.step_count}",
                             signum=self._stop_signal, checkpoint=ckpt)

    @contextlib.contextmanager
    def _signals_caught(self):
        """SIGTERM and SIGINT set ``_stop_signal`` (the loop stops at the next step boundary); a second
        one raises RunInterrupted at once.  Only in the main thread; the previous handlers return."""
        self._stop_signal = None
        if threading.current_thread() is not threading.main_thread():
            yield
            return

        def handler(signum, frame):
            if self._stop_signal is not None:
                raise RunInterrupted(f"stopped at once by a second {signal.Signals(signum).name} at t = "
                                     f"{self.time:.6g} s", signum=signum)
            self._stop_signal = signum

        previous = {sig: signal.getsignal(sig) for sig in (signal.SIGTERM, signal.SIGINT)}
        for sig in previous:
            signal.signal(sig, handler)
        try:
            yield
        finally:
            for sig, old in previous.items():
                signal.signal(sig, old if old is not None else signal.SIG_DFL)

    def _close(self, status: str, message: str):
        self.wall_time = self._wall_before + (_time.perf_counter() - self._t0)
        w = self.writer
        if w is None:
            return
        try:
            w.write_lost(self.lost)
        except DiskFull as exc:
            message += f" (lost table not written: {exc})"
        try:
            w.write_warnings(self.warnings)
        except DiskFull as exc:
            message += f" (warnings table not written: {exc})"
        first = self._first_step_wall
        w.close(status, message, steps=self.step_count, time=self.time, wall_time=self.wall_time,
                evaluations=self.evaluations, n_lost=len(self.lost), first_step_wall=first if first == first else 0.0)
        if status == "completed":
            checkpoint_path(w.path).unlink(missing_ok=True)  # nothing is left to resume

    def _progress_info(self):
        """What the progress display shows.  The first step of a run (of a resumed one too) holds the
        compilation of its loop, so the rate and the ETA count from the end of that step, once
        ``ETA_AFTER`` steps and 1 s of wall time have passed since (NaN before; 0 at the end).  ``compiling``
        is True until the first step is done, ``compile_wall`` is its wall time (s)."""
        wall = _time.perf_counter() - self._t0  # of this session (a resumed run starts a new one)
        first = self._first_step_wall
        eta = rate = math.nan
        if first == first:
            t_mark, steps_mark = self._first_step_mark
            since, steps = wall - first, self.step_count - steps_mark
            if steps >= self.ETA_AFTER and since >= 1.0 and self.time > t_mark:
                eta = since / (self.time - t_mark) * max(self.exp.time.end - self.time, 0.0)
                rate = self.state.n * steps / since
        if self.time >= self.exp.time.end - 1e-12:
            eta = 0.0  # the end: nothing left, however short the run
        return dict(time=self.time, end=self.exp.time.end, dt=self.dt, steps=self.step_count,
                    particle_steps_per_s=rate, eta=eta, wall=wall, lost=len(self.lost),
                    compiling=first != first, compile_wall=first)

    ETA_AFTER = 2  # steps after the first one before the progress display gives a rate and an ETA
