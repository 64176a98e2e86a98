"""Composition of the chosen plugins into specialised compiled loops.

``build_physics(kernel, viscosity, boundary, ctx, terms, fast_math)`` returns a :class:`Physics`
bundle whose ``rates`` function is one ``@njit(parallel=True)`` gather loop specialised for that
combination: the kernel's W and grad W, the viscosity's pair term (and, for SPS, its stress from a
velocity-gradient pass), the boundary's wall force and the chosen terms (sphframe.core.terms folds them
into one inlined chain: delta-SPH density diffusion and XSPH are such terms) are inlined, constants
(h, c0, B, rho0, gravity, dimension) are frozen at build time and branches on them vanish at compile
time.  Each thread owns particle i and only writes i's rates (gather, no scatter races); the pairs
come from the Verlet list ``nbr[i, :nnb[i]]`` (neighbours.build_neighbour_list).  Bundles are cached
per combination.

The loop is assembled from small builders, one per pass: ``_particle_factors`` (EoS and per-particle
factors), ``_gradient_stress`` (SPS, current state), ``_term_prepass``, ``_particle_rates`` (the main
gather pass) and ``_lagged_stress`` (SPS, lagged); ``_make_rates`` strings them together.
"""
from __future__ import annotations

import hashlib
import inspect
import math
from dataclasses import dataclass
from typing import Callable

import numpy as np
from numba import njit, prange
from numba.core.caching import FunctionCache

from sphframe.core.context import BuildContext
from sphframe.interfaces import PairArrays
from sphframe.core.particles import FLUID
from sphframe.registry import plugin_code
from sphframe.core.terms import FieldSlot, TermChain, compose_terms


@dataclass(frozen=True)
class Physics:
    rates: Callable  # see _make_rates
    eos: Callable  # (rho, press, csound) in place
    dt_limits: Callable  # (acc, sig, csound, kind) -> (max |a|, min h/(c + sig))
    shepard: Callable  # density filter, in place
    n_stress: int  # stress components per particle (tau / rho^2)
    n_vgrad: int  # velocity-gradient components kept between evaluations (lagged SPS)
    ctx: BuildContext
    position: bool = False  # some term corrects the advection velocity (rates.xsph is written)
    fields: tuple[FieldSlot, ...] = ()  # rows of the term-owned per-particle fields array


def tait(ctx: BuildContext):
    """Compiled Tait equation of state P = B[(rho/rho0)^gamma - 1] and sound speed c(rho)."""
    B = ctx.B
    inv_rho0 = 1.0 / ctx.rho0
    gamma = ctx.gamma
    c0 = ctx.c0
    half_gm1 = 0.5 * (gamma - 1.0)
    seven = gamma == 7.0

    @njit(inline="always")
    def pressure(rho):
        x = rho * inv_rho0
        if seven:
            x2 = x * x
            return B * (x2 * x2 * x2 * x - 1.0)
        return B * (x**gamma - 1.0)

    @njit(inline="always")
    def sound(rho):
        x = rho * inv_rho0
        if seven:
            return c0 * x * x * x
        return c0 * x**half_gm1

    return pressure, sound


def _key(plugin):
    return (type(plugin), plugin.config.model_dump_json())


_CACHE: dict = {}


class _KeyedCache(FunctionCache):
    """numba's on-disk cache with an index key sphframe controls.

    numba keys a closure's cache entry on the pickled closure cells, which hold dispatchers whose
    pickles carry a per-process uuid -- so composed loops never hit the cache.  The key here is the
    plugin classes' source, their configs, the frozen constants and the function's own bytecode:
    everything the compiled code depends on, and stable across processes."""

    def __init__(self, py_func, key: str):
        super().__init__(py_func)
        self._stable_key = key

    def _index_key(self, sig, codegen):
        code = hashlib.sha256(self._py_func.__code__.co_code).hexdigest()
        return (sig, codegen.magic_tuple(), (code, self._stable_key))


def _source_digest(obj) -> str:
    """Hash of the source files defining ``obj``'s class and its bases (plugin or core code changes
    invalidate the cache; numba itself only watches the file of the cached function)."""
    import sys

    digest = hashlib.sha256()
    for klass in type(obj).__mro__:
        mod = sys.modules.get(klass.__module__)
        try:
            path = inspect.getsourcefile(mod) if mod is not None else None
        except TypeError:
            path = None
        if path:
            with open(path, "rb") as f:
                digest.update(f.read())
        else:
            digest.update(repr(klass).encode())
    return digest.hexdigest()


def _core_digest() -> str:
    """Hash of the core sources the compiled loops are made of: this module's own builders (inlined
    into the loops, so a change to them leaves the outer function's bytecode -- numba's only check --
    the same) and the modules they use."""
    import sys

    from sphframe import interfaces
    from sphframe.core import context, neighbours, particles, terms

    digest = hashlib.sha256()
    for mod in (sys.modules[__name__], context, interfaces, neighbours, particles, terms):
        with open(inspect.getsourcefile(mod), "rb") as f:
            digest.update(f.read())
    return digest.hexdigest()


def _cached_njit(key: str, **options):
    """``@njit(**options)`` whose compiled code persists on disk under ``key``."""

    def wrap(py_func):
        disp = njit(**options)(py_func)
        disp._cache = _KeyedCache(py_func, key)
        return disp

    return wrap



def build_physics(kernel, viscosity, boundary, ctx: BuildContext, terms=(), fast_math: bool = False,
                  registry=None, parallel: bool = True) -> Physics:
    """The compiled loops for this plugin combination (``terms``: Term plugins, in order), built once
    per (types, configs, constants).  ``fast_math`` compiles the pair loop with LLVM's fast-math flags
    (FMA contraction, reassociation, no NaN/inf/signed-zero semantics): faster, but not
    bit-identical to the strict default.  ``parallel=False`` compiles the same loops serially (each
    ``prange`` a plain loop): for runs on one thread, where numba's parallel lowering only costs
    compile time (about half of it) and the results are bit-identical (tests/test_threads.py).  An
    exception from plugin code becomes a PluginBuildError naming the plugin (``registry`` says which
    distribution it came from)."""
    terms = tuple(terms)
    key = (_key(kernel), _key(viscosity), _key(boundary), tuple(_key(t) for t in terms), ctx,
           bool(fast_math), bool(parallel))
    physics = _CACHE.get(key)
    if physics is None:
        sources = [_source_digest(p) for p in (kernel, viscosity, boundary, *terms)]
        disk_key = hashlib.sha256(repr((key, sources, _core_digest())).encode()).hexdigest()
        physics = _CACHE[key] = _compose(kernel, viscosity, boundary, terms, ctx, bool(fast_math),
                                          disk_key, registry, bool(parallel))
    return physics


@dataclass(frozen=True)
class _Parts:
    """The compiled pieces of the plugins and the flags the loops branch on (at compile time)."""

    w: Callable
    gradf: Callable
    visc: Callable
    wall_force: Callable
    stress: Callable
    terms: TermChain
    sup2: float  # squared kernel support (m^2)
    fluid_like: bool  # walls obey continuity and pressure like fluid (dynamic boundaries)
    wall_visc: float  # factor on the viscous force of fluid-like walls on fluid (-)
    sps: bool  # the viscosity needs the velocity gradient
    lagged: bool  # ... of the previous evaluation
    n_stress: int


def _build_parts(kernel, viscosity, boundary, terms, ctx, registry) -> _Parts:
    with plugin_code(kernel, "build", registry):
        w, gradf = kernel.build(ctx.dim, ctx.h)
        sup2 = (kernel.support * ctx.h) ** 2
    with plugin_code(viscosity, "build", registry):
        visc = viscosity.build(ctx)
        sps = bool(viscosity.needs_velocity_gradient)
        lagged = sps and bool(getattr(viscosity.config, "lagged_stress", False))
        n_stress = viscosity.n_stress(ctx.dim)
    if sps:
        with plugin_code(viscosity, "build_stress", registry):
            stress = viscosity.build_stress(ctx)
    else:
        stress = _no_stress
    with plugin_code(boundary, "build", registry):
        wall_force = boundary.build(ctx)
        fluid_like = bool(boundary.fluid_like)
        wall_visc = float(boundary.wall_viscosity) if fluid_like else 1.0
    chain = compose_terms(terms, ctx, w, gradf, registry)
    return _Parts(w=w, gradf=gradf, visc=visc, wall_force=wall_force, stress=stress, terms=chain,
                  sup2=sup2, fluid_like=fluid_like, wall_visc=wall_visc, sps=sps, lagged=lagged,
                  n_stress=n_stress)


@njit(inline="always")
def _no_stress(g00, g01, g02, g10, g11, g12, g20, g21, g22, rho):
    return 0.0, 0.0, 0.0, 0.0, 0.0, 0.0


def _compose(kernel, viscosity, boundary, terms, ctx: BuildContext, fast_math: bool, disk_key: str,
             registry, threaded: bool = True) -> Physics:
    parts = _build_parts(kernel, viscosity, boundary, terms, ctx, registry)
    # numpy's error model: a division by zero gives inf or nan (caught by the time-step and blow-up
    # checks) instead of a ZeroDivisionError raised from the loop -- a test and a branch per division
    # gone: 1.11x on the paper's physics at 40k particles, bit-identical (docs/records/performance.md)
    parallel = _cached_njit(disk_key, parallel=threaded, error_model="numpy")
    loops = _cached_njit(disk_key, parallel=threaded, error_model="numpy", fastmath=True) if fast_math else parallel
    return Physics(rates=_make_rates(loops, parts, ctx), eos=_make_eos(parallel, ctx),
                   dt_limits=_make_dt_limits(parallel, ctx), shepard=_make_shepard(parallel, parts, ctx),
                   n_stress=parts.n_stress, n_vgrad=ctx.dim * ctx.dim if parts.lagged else 0, ctx=ctx,
                   position=parts.terms.position, fields=parts.terms.fields)


# ---- the rates: one parallel function, one prange loop per pass -------------------------------------
def _make_rates(loops, parts: _Parts, ctx: BuildContext):
    """``rates(pos, vel, rho, mass, kind, normal, spacing, depth, press, csound, prho2, vol, tau,
    vgrad, nbr, nnb, acc, drho, xsph, sig, flags, fields)``: fills the EoS arrays, then acc (with
    gravity), drho, xsph (when some term has a position part), sig (max h|v.r|/(r^2+eta^2) over
    fluid pairs, for the time step), flags (wall index + 1 of a crossing) and the terms' fields."""
    SPS, LAGGED = parts.sps, parts.lagged
    PREPASS = parts.terms.prepass
    factors = _particle_factors(ctx)
    gradient_stress = _gradient_stress(parts, ctx)
    term_prepass = _term_prepass(parts, ctx)
    particle_rates = _particle_rates(parts, ctx)
    lagged_stress = _lagged_stress(parts, ctx)

    @loops
    def rates(pos, vel, rho, mass, kind, normal, spacing, depth, press, csound, prho2, vol, tau, vgrad,
              nbr, nnb, acc, drho, xsph, sig, flags, fields):
        n = rho.shape[0]
        for i in prange(n):  # per-particle factors, so that pairs need no division for them
            factors(i, rho, mass, press, prho2, vol, csound)
        P = PairArrays(pos, vel, rho, mass, kind, vol, press, csound)  # what the terms may read
        if SPS and not LAGGED:  # velocity gradient -> sub-particle stress of the current state
            for i in prange(n):
                gradient_stress(i, pos, vel, rho, kind, vol, tau, nbr, nnb)
        if PREPASS:  # the terms' pre-pass: per-particle results into their fields
            for i in prange(n):
                term_prepass(i, pos, vel, rho, mass, kind, nbr, nnb, P, fields)
        for i in prange(n):  # main pass: continuity, momentum, terms, time-step data, wall crossings
            particle_rates(i, pos, vel, rho, mass, kind, normal, spacing, depth, press, csound, prho2, vol,
                           tau, vgrad, nbr, nnb, acc, drho, xsph, sig, flags, P, fields)
        if SPS and LAGGED:  # the stress of this state, used by the next evaluation
            for i in prange(n):
                lagged_stress(i, rho, kind, tau, vgrad)

    return rates


def _particle_factors(ctx: BuildContext):
    pressure, sound = tait(ctx)

    @njit(inline="always")
    def factors(i, rho, mass, press, prho2, vol, csound):
        p = pressure(rho[i])
        press[i] = p
        prho2[i] = p / (rho[i] * rho[i])
        vol[i] = mass[i] / rho[i]
        csound[i] = sound(rho[i])

    return factors


def _store_stress(parts: _Parts, ctx: BuildContext):
    """``store(tau, i, g00, ..., g22, rho_i)``: tau[:, i] = (sub-particle stress of i) / rho_i^2,
    the form the pair terms use."""
    THREE = ctx.dim == 3
    stress = parts.stress

    @njit(inline="always")
    def store_stress(tau, i, g00, g01, g02, g10, g11, g12, g20, g21, g22, rho_i):
        t = stress(g00, g01, g02, g10, g11, g12, g20, g21, g22, rho_i)
        inv = 1.0 / (rho_i * rho_i)
        if THREE:
            for c2 in range(6):
                tau[c2, i] = t[c2] * inv
        else:
            tau[0, i] = t[0] * inv
            tau[1, i] = t[1] * inv
            tau[2, i] = t[3] * inv

    return store_stress


def _gradient_stress(parts: _Parts, ctx: BuildContext):
    """Velocity gradient of fluid particle i over the current state, then its SPS stress."""
    THREE = ctx.dim == 3
    SUP2, FLUID_LIKE = parts.sup2, parts.fluid_like
    gradf = parts.gradf
    store_stress = _store_stress(parts, ctx)

    @njit(inline="always")
    def gradient_stress(i, pos, vel, rho, kind, vol, tau, nbr, nnb):
        if kind[i] != FLUID:
            for c in range(tau.shape[0]):
                tau[c, i] = 0.0
            return
        xi = pos[0, i]
        yi = pos[1, i]
        zi = pos[2, i] if THREE else 0.0
        ui = vel[0, i]
        vi = vel[1, i]
        wi = vel[2, i] if THREE else 0.0
        g00 = g01 = g02 = g10 = g11 = g12 = g20 = g21 = g22 = 0.0
        for kk in range(nnb[i]):  # the Verlet list: pairs within support + skin
            j = nbr[i, kk]
            if kind[j] != FLUID and not FLUID_LIKE:
                continue
            rx = xi - pos[0, j]
            ry = yi - pos[1, j]
            rz = (zi - pos[2, j]) if THREE else 0.0
            r2 = rx * rx + ry * ry + rz * rz
            if r2 >= SUP2:
                continue
            F = gradf(math.sqrt(r2)) * vol[j]
            du = vel[0, j] - ui
            dv = vel[1, j] - vi
            g00 += du * F * rx
            g01 += du * F * ry
            g10 += dv * F * rx
            g11 += dv * F * ry
            if THREE:
                dw = vel[2, j] - wi
                g02 += du * F * rz
                g12 += dv * F * rz
                g20 += dw * F * rx
                g21 += dw * F * ry
                g22 += dw * F * rz
        store_stress(tau, i, g00, g01, g02, g10, g11, g12, g20, g21, g22, rho[i])

    return gradient_stress


def _lagged_stress(parts: _Parts, ctx: BuildContext):
    """The SPS stress of fluid particle i from the velocity gradient the main pass kept."""
    THREE = ctx.dim == 3
    store_stress = _store_stress(parts, ctx)

    @njit(inline="always")
    def lagged_stress(i, rho, kind, tau, vgrad):
        if kind[i] != FLUID:
            for c in range(tau.shape[0]):
                tau[c, i] = 0.0
            return
        if THREE:
            store_stress(tau, i, vgrad[0, i], vgrad[1, i], vgrad[4, i], vgrad[2, i], vgrad[3, i],
                         vgrad[5, i], vgrad[6, i], vgrad[7, i], vgrad[8, i], rho[i])
        else:
            store_stress(tau, i, vgrad[0, i], vgrad[1, i], 0.0, vgrad[2, i], vgrad[3, i], 0.0,
                         0.0, 0.0, 0.0, rho[i])

    return lagged_stress


def _term_prepass(parts: _Parts, ctx: BuildContext):
    """The terms' pre-pass over the pairs of fluid particle i (within the support), then their store."""
    THREE = ctx.dim == 3
    SUP2 = parts.sup2
    ON_WALLS = parts.terms.prepass_on_walls
    gradf = parts.gradf
    pre_pair, pre_init, pre_store = parts.terms.pre_pair, parts.terms.pre_init, parts.terms.pre_store

    @njit(inline="always")
    def term_prepass(i, pos, vel, rho, mass, kind, nbr, nnb, P, fields):
        if kind[i] != FLUID:
            return
        xi = pos[0, i]
        yi = pos[1, i]
        zi = pos[2, i] if THREE else 0.0
        ps = pre_init()
        for kk in range(nnb[i]):
            j = nbr[i, kk]
            kj = kind[j]
            if kj != FLUID and not ON_WALLS:
                continue
            rx = xi - pos[0, j]
            ry = yi - pos[1, j]
            rz = (zi - pos[2, j]) if THREE else 0.0
            r2 = rx * rx + ry * ry + rz * rz
            if r2 >= SUP2:
                continue
            r = math.sqrt(r2)
            vx = vel[0, i] - vel[0, j]
            vy = vel[1, i] - vel[1, j]
            vz = (vel[2, i] - vel[2, j]) if THREE else 0.0
            ps = pre_pair(ps, i, j, kj, rx, ry, rz, r2, r, gradf(r), vx, vy, vz, rho[i], rho[j], mass[j], P,
                          fields)
        pre_store(i, ps, P, fields)

    return term_prepass


def _particle_rates(parts: _Parts, ctx: BuildContext):
    """The main gather pass for particle i: continuity, pressure + viscosity + wall force, the
    terms, the time-step datum and the wall-crossing flag."""
    DIM = ctx.dim
    THREE = DIM == 3
    H, ETA2, SUP2 = ctx.h, ctx.eta2, parts.sup2
    GX, GY, GZ = ctx.gravity
    FLUID_LIKE = parts.fluid_like
    WALL_VISC = parts.wall_visc
    SCALE_WALL_VISC = FLUID_LIKE and WALL_VISC != 1.0  # compile-time: 1 leaves the loop as it was
    LAGGED = parts.sps and parts.lagged
    T = parts.terms
    TERMS, TERMS_ON_WALLS, FINISH, POSITION = T.active, T.active and T.on_walls, T.finishing, T.position
    term_pair, term_init, term_finish = T.pair, T.init, T.finish
    gradf, visc, wall_force = parts.gradf, parts.visc, parts.wall_force
    # a fluid particle between depth and depth + dx behind a wall particle has crossed it; further
    # behind is fluid on the far side of a thin wall (a recurve's pocket under its crown), which a
    # particle going through (< 0.1 dx per step) cannot reach without passing the band
    CROSS_BAND = ctx.dx

    @njit(inline="always")
    def particle_rates(i, pos, vel, rho, mass, kind, normal, spacing, depth, press, csound, prho2, vol,
                       tau, vgrad, nbr, nnb, acc, drho, xsph, sig, flags, P, fields):
        is_fluid = kind[i] == FLUID
        ax = ay = az = dr = sx = sy = sz = smax = 0.0
        flag = 0
        g00 = g01 = g02 = g10 = g11 = g12 = g20 = g21 = g22 = 0.0
        ts = term_init()
        if is_fluid or FLUID_LIKE:
            xi = pos[0, i]
            yi = pos[1, i]
            zi = pos[2, i] if THREE else 0.0
            ui = vel[0, i]
            vi = vel[1, i]
            wi = vel[2, i] if THREE else 0.0
            rhoi = rho[i]
            ci = csound[i]
            pa = prho2[i]
            p_rho = press[i] / rhoi
            zvert = pos[DIM - 1, i]
            for kk in range(nnb[i]):  # the Verlet list: pairs within support + skin
                j = nbr[i, kk]
                kj = kind[j]
                if not is_fluid and kj != FLUID:
                    continue  # wall-wall pairs do nothing
                rx = xi - pos[0, j]
                ry = yi - pos[1, j]
                rz = (zi - pos[2, j]) if THREE else 0.0
                r2 = rx * rx + ry * ry + rz * rz
                if r2 >= SUP2:
                    continue
                vx = ui - vel[0, j]
                vy = vi - vel[1, j]
                vz = (wi - vel[2, j]) if THREE else 0.0
                if kj != FLUID:  # fluid i next to a wall particle j: crossing check, then the force
                    nxj = normal[0, j]
                    nyj = normal[1, j]
                    nzj = normal[2, j] if THREE else 0.0
                    psi = rx * nxj + ry * nyj + rz * nzj  # crossed: in the band behind the wall ...
                    if depth[j] - CROSS_BAND < psi < depth[j]:
                        tx = rx - psi * nxj
                        ty = ry - psi * nyj
                        tz = rz - psi * nzj
                        if tx * tx + ty * ty + tz * tz < 0.25 * spacing[j] * spacing[j]:  # ... near its normal
                            flag = j + 1
                    if not FLUID_LIKE:
                        fx, fy, fz = wall_force(rx, ry, rz, nxj, nyj, nzj, spacing[j], vx, vy, vz, zvert,
                                                p_rho, ci, vel[0, j], vel[1, j], vel[2, j] if THREE else 0.0)
                        ax += fx
                        ay += fy
                        az += fz
                        if TERMS_ON_WALLS:
                            r = math.sqrt(r2)
                            st = term_pair((dr, ax, ay, az, sx, sy, sz) + ts, i, j, kj, rx, ry, rz, r2, r,
                                           gradf(r), vx, vy, vz, rhoi, rho[j], mass[j], P, fields)
                            dr, ax, ay, az, sx, sy, sz = st[:7]
                            ts = st[7:]
                        continue
                r = math.sqrt(r2)
                F = gradf(r)
                gx = F * rx
                gy = F * ry
                gz = F * rz if THREE else 0.0  # a literal 0 in 2D, so the z terms fold away
                mb = mass[j]
                dr += mb * (vx * gx + vy * gy + vz * gz)
                if is_fluid:
                    rhoj = rho[j]
                    if TERMS:  # right after the built-in continuity term, as the hard-coded diffusion was
                        st = term_pair((dr, ax, ay, az, sx, sy, sz) + ts, i, j, kj, rx, ry, rz, r2, r, F,
                                       vx, vy, vz, rhoi, rhoj, mb, P, fields)
                        dr, ax, ay, az, sx, sy, sz = st[:7]
                        ts = st[7:]
                    pt = mb * (pa + prho2[j])
                    fx, fy, fz = visc(i, j, rx, ry, rz, vx, vy, vz, r2, rhoi, rhoj,
                                      ci, csound[j], mb, gx, gy, gz, tau)
                    if SCALE_WALL_VISC and kj != FLUID:  # the walls' friction (viscosity_factor)
                        fx *= WALL_VISC
                        fy *= WALL_VISC
                        fz *= WALL_VISC
                    ax += fx - pt * gx
                    ay += fy - pt * gy
                    az += fz - pt * gz
                    vr = vx * rx + vy * ry + vz * rz
                    if vr < 0.0:
                        vr = -vr
                    # smax = max H vr / (r2 + eta2), dividing only for a new maximum
                    if H * vr > smax * (r2 + ETA2):
                        smax = H * vr / (r2 + ETA2)
                    if LAGGED:  # the velocity gradient, for the stress of the next evaluation
                        Vb = vol[j]
                        g00 -= Vb * vx * gx
                        g01 -= Vb * vx * gy
                        g10 -= Vb * vy * gx
                        g11 -= Vb * vy * gy
                        if THREE:
                            g02 -= Vb * vx * gz
                            g12 -= Vb * vy * gz
                            g20 -= Vb * vz * gx
                            g21 -= Vb * vz * gy
                            g22 -= Vb * vz * gz
        if is_fluid:
            fx = ax + GX
            fy = ay + GY
            fz = (az + GZ) if THREE else az
            if FINISH:  # the terms' per-particle finish
                st = term_finish((dr, fx, fy, fz, sx, sy, sz) + ts, i, P, fields)
                dr, fx, fy, fz, sx, sy, sz = st[:7]
            acc[0, i] = fx
            acc[1, i] = fy
            if THREE:
                acc[2, i] = fz
            if POSITION:
                xsph[0, i] = sx
                xsph[1, i] = sy
                if THREE:
                    xsph[2, i] = sz
        else:
            for d in range(DIM):
                acc[d, i] = 0.0
                if POSITION:
                    xsph[d, i] = 0.0
        drho[i] = dr if (is_fluid or FLUID_LIKE) else 0.0
        sig[i] = smax
        flags[i] = flag
        if LAGGED:
            vgrad[0, i] = g00
            vgrad[1, i] = g01
            vgrad[2, i] = g10
            vgrad[3, i] = g11
            if THREE:
                vgrad[4, i] = g02
                vgrad[5, i] = g12
                vgrad[6, i] = g20
                vgrad[7, i] = g21
                vgrad[8, i] = g22

    return particle_rates


# ---- the other loops ----------------------------------------------------------------------------------
def _make_eos(parallel, ctx: BuildContext):
    pressure, sound = tait(ctx)

    @parallel
    def eos(rho, press, csound):
        for i in prange(rho.shape[0]):
            press[i] = pressure(rho[i])
            csound[i] = sound(rho[i])

    return eos


def _make_shepard(parallel, parts: _Parts, ctx: BuildContext):
    THREE = ctx.dim == 3
    SUP2, FLUID_LIKE = parts.sup2, parts.fluid_like
    w = parts.w

    @parallel
    def shepard(pos, rho, mass, kind, nbr, nnb, out):
        """Shepard density filter rho_a = sum m_b W_ab / sum (m_b/rho_b) W_ab (self included) over
        fluid (and, for dynamic boundaries, wall) particles of the Verlet list; fluid particles only
        are updated."""
        n = rho.shape[0]
        w0 = w(0.0)
        for i in prange(n):
            if kind[i] != FLUID:
                out[i] = rho[i]
                continue
            xi = pos[0, i]
            yi = pos[1, i]
            zi = pos[2, i] if THREE else 0.0
            num = mass[i] * w0
            den = mass[i] / rho[i] * w0
            for kk in range(nnb[i]):
                j = nbr[i, kk]
                if kind[j] != FLUID and not FLUID_LIKE:
                    continue
                rx = xi - pos[0, j]
                ry = yi - pos[1, j]
                rz = (zi - pos[2, j]) if THREE else 0.0
                r2 = rx * rx + ry * ry + rz * rz
                if r2 >= SUP2:
                    continue
                wij = mass[j] * w(math.sqrt(r2))
                num += wij
                den += wij / rho[j]
            out[i] = num / den
        for i in prange(n):
            rho[i] = out[i]

    return shepard


def _make_dt_limits(parallel, ctx: BuildContext):
    DIM, H = ctx.dim, ctx.h

    @parallel
    def dt_limits(acc, sig, csound, kind):
        amax = 0.0
        cv = np.inf
        for i in prange(kind.shape[0]):
            if kind[i] == FLUID:
                a2 = 0.0
                for d in range(DIM):
                    a2 += acc[d, i] * acc[d, i]
                amax = max(amax, a2)
                cv = min(cv, H / (csound[i] + sig[i]))
        return math.sqrt(amax), cv

    return dt_limits
