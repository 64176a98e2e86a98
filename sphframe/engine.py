"""Composition of the chosen plugins into specialised compiled loops.

``build_physics(kernel, viscosity, boundary, ctx, xsph_eps, delta, fast_math)`` returns a :class:`Physics` bundle whose
``rates`` function is one ``@njit(parallel=True)`` gather loop specialised for that combination: the
kernel's W and grad W, the viscosity's pair term (and, for SPS, its stress from a first velocity-
gradient pass), the boundary's wall force, XSPH and delta-SPH density diffusion are inlined, constants (h, c0, B, rho0, gravity,
dimension) are frozen at build time and branches on them vanish at compile time.  Each thread owns
particle i and only writes i's rates (gather, no scatter races); the pairs come from the Verlet list
``nbr[i, :nnb[i]]`` (neighbours.build_neighbour_list).  Bundles are cached per combination.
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

from .context import BuildContext
from .particles import FLUID
from .registry import plugin_code


@dataclass(frozen=True)
class Physics:
    rates: Callable  # see _make_rates
    eos: Callable  # (rho, press, csound) in place
    dt_limits: Callable  # (acc, sig, csound, kind) -> (max |a|, min h/(c + sig))
    shepard: Callable  # density filter, in place
    n_stress: int  # stress components per particle (tau / rho^2)
    n_vgrad: int  # velocity-gradient components kept between evaluations (lagged SPS)
    ctx: BuildContext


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
    return (type(plugin), plugin.config)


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
    from . import context, neighbours

    digest = hashlib.sha256()
    for mod in (context, neighbours):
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


def build_physics(kernel, viscosity, boundary, ctx: BuildContext, xsph_eps: float = 0.0,
                  delta: float = 0.0, fast_math: bool = False, registry=None) -> Physics:
    """The compiled loops for this plugin combination, built once per (types, configs, constants).
    ``fast_math`` compiles the pair loop with LLVM's fast-math flags (FMA contraction, reassociation,
    no NaN/inf/signed-zero semantics): faster, but not bit-identical to the strict default."""
    key = (_key(kernel), _key(viscosity), _key(boundary), ctx, float(xsph_eps), float(delta),
           bool(fast_math))
    physics = _CACHE.get(key)
    if physics is None:
        disk_key = repr((key, [_source_digest(p) for p in (kernel, viscosity, boundary)], _core_digest()))
        disk_key = hashlib.sha256(disk_key.encode()).hexdigest()
        physics = _CACHE[key] = _compose(kernel, viscosity, boundary, ctx, float(xsph_eps), float(delta),
                                          bool(fast_math), disk_key, registry)
    return physics


def _compose(kernel, viscosity, boundary, ctx: BuildContext, eps: float, delta: float, fast_math: bool,
             disk_key: str, registry=None) -> Physics:
    DIM = ctx.dim
    THREE = DIM == 3
    H = ctx.h
    SUP2 = (kernel.support * ctx.h) ** 2
    ETA2 = ctx.eta2
    GX, GY, GZ = ctx.gravity
    RHO0 = ctx.rho0
    XSPH = eps > 0.0
    EPS = eps
    DDT = delta > 0.0
    # a fluid particle between depth and depth + dx behind a wall particle has crossed it; further
    # behind is fluid on the far side of a thin wall (a recurve's pocket under its crown), which a
    # particle going through (< 0.1 dx per step) cannot reach without passing the band
    CROSS_BAND = ctx.dx
    DDT_C = 2.0 * delta * ctx.h * ctx.c0  # 2 delta h c0 of the Brookshaw Laplacian
    HYD = ctx.rho0 * ctx.g / ctx.c0**2  # hydrostatic density gradient rho0 g / c0^2 (kg/m^4)
    FLUID_LIKE = boundary.fluid_like
    SPS = viscosity.needs_velocity_gradient
    LAGGED = SPS and bool(getattr(viscosity.config, "lagged_stress", False))
    n_stress = viscosity.n_stress(DIM)

    with plugin_code(kernel, "build", registry):
        w, gradf = kernel.build(DIM, ctx.h)
    with plugin_code(viscosity, "build", registry):
        visc = viscosity.build(ctx)
    with plugin_code(boundary, "build", registry):
        wall_force = boundary.build(ctx)
    pressure, sound = tait(ctx)
    if SPS:
        with plugin_code(viscosity, "build_stress", registry):
            stress = viscosity.build_stress(ctx)
    else:
        @njit(inline="always")
        def stress(g00, g01, g02, g10, g11, g12, g20, g21, g22, rho):
            return 0.0, 0.0, 0.0, 0.0, 0.0, 0.0

    parallel = _cached_njit(disk_key, parallel=True)

    @parallel
    def eos(rho, press, csound):
        for i in prange(rho.shape[0]):
            press[i] = pressure(rho[i])
            csound[i] = sound(rho[i])

    @njit(inline="always")
    def store_stress(tau, i, g00, g01, g02, g10, g11, g12, g20, g21, g22, rho_i):
        """tau[:, i] = (sub-particle stress of i) / rho_i^2, the form the pair terms use."""
        t = stress(g00, g01, g02, g10, g11, g12, g20, g21, g22, rho_i)
        inv = 1.0 / (rho_i * rho_i)
        if THREE:
            for c2 in range(6):
                tau[c2, i] = t[c2] * inv
        else:
            tau[0, i] = t[0] * inv
            tau[1, i] = t[1] * inv
            tau[2, i] = t[3] * inv

    @(_cached_njit(disk_key, parallel=True, fastmath=True) if fast_math else parallel)
    def rates(pos, vel, rho, mass, kind, normal, spacing, depth, press, csound, prho2, vol, tau, vgrad,
              nbr, nnb, acc, drho, xsph, sig, flags):
        n = rho.shape[0]
        for i in prange(n):  # per-particle factors, so that pairs need no division for them
            p = pressure(rho[i])
            press[i] = p
            prho2[i] = p / (rho[i] * rho[i])
            vol[i] = mass[i] / rho[i]
            csound[i] = sound(rho[i])
        # ---- (SPS, not lagged) velocity gradient -> sub-particle stress of the current state ------
        if SPS and not LAGGED:
            for i in prange(n):
                if kind[i] != FLUID:
                    for c in range(tau.shape[0]):
                        tau[c, i] = 0.0
                    continue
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
        # ---- main pass: continuity, momentum, XSPH, time-step data, wall crossings ---------------
        for i in prange(n):
            ki = kind[i]
            is_fluid = ki == FLUID
            ax = 0.0
            ay = 0.0
            az = 0.0
            dr = 0.0
            sx = 0.0
            sy = 0.0
            sz = 0.0
            smax = 0.0
            flag = 0
            g00 = g01 = g02 = g10 = g11 = g12 = g20 = g21 = g22 = 0.0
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
                    if kj != FLUID:
                        # fluid i next to a wall particle j: crossing check, then the force
                        nxj = normal[0, j]
                        nyj = normal[1, j]
                        nzj = normal[2, j] if THREE else 0.0
                        psi = rx * nxj + ry * nyj + rz * nzj
                        if depth[j] - CROSS_BAND < psi < depth[j]:
                            tx = rx - psi * nxj
                            ty = ry - psi * nyj
                            tz = rz - psi * nzj
                            if tx * tx + ty * ty + tz * tz < 0.25 * spacing[j] * spacing[j]:
                                flag = j + 1
                        if not FLUID_LIKE:
                            fx, fy, fz = wall_force(rx, ry, rz, nxj, nyj, nzj, spacing[j],
                                                    vx, vy, vz, zvert, p_rho, ci, vel[0, j], vel[1, j],
                                                    vel[2, j] if THREE else 0.0)
                            ax += fx
                            ay += fy
                            az += fz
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
                        if DDT and kj == FLUID:
                            # delta-SPH density diffusion, hydrostatic part removed (Fourtakas 2019)
                            rv = rz if THREE else ry
                            dr += DDT_C * vol[j] * (rhoi - rhoj + HYD * rv) * F * r2 / (r2 + ETA2)
                        pt = mb * (pa + prho2[j])
                        fx, fy, fz = visc(i, j, rx, ry, rz, vx, vy, vz, r2, rhoi, rhoj,
                                          ci, csound[j], mb, gx, gy, gz, tau)
                        ax += fx - pt * gx
                        ay += fy - pt * gy
                        az += fz - pt * gz
                        vr = vx * rx + vy * ry + vz * rz
                        if vr < 0.0:
                            vr = -vr
                        # smax = max H vr / (r2 + eta2), dividing only for a new maximum
                        if H * vr > smax * (r2 + ETA2):
                            smax = H * vr / (r2 + ETA2)
                        if XSPH and kj == FLUID:
                            fw = mb * w(r) / (0.5 * (rhoi + rhoj))
                            sx -= fw * vx
                            sy -= fw * vy
                            sz -= fw * vz
                        if SPS and LAGGED:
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
                acc[0, i] = ax + GX
                acc[1, i] = ay + GY
                if THREE:
                    acc[2, i] = az + GZ
                if XSPH:
                    xsph[0, i] = EPS * sx
                    xsph[1, i] = EPS * sy
                    if THREE:
                        xsph[2, i] = EPS * sz
            else:
                for d in range(DIM):
                    acc[d, i] = 0.0
                    if XSPH:
                        xsph[d, i] = 0.0
            drho[i] = dr if (is_fluid or FLUID_LIKE) else 0.0
            sig[i] = smax
            flags[i] = flag
            if SPS and LAGGED:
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
        # ---- (SPS, lagged) the stress of this state, used by the next evaluation ------------------
        if SPS and LAGGED:
            for i in prange(n):
                if kind[i] != FLUID:
                    for c in range(tau.shape[0]):
                        tau[c, i] = 0.0
                    continue
                if THREE:
                    store_stress(tau, i, vgrad[0, i], vgrad[1, i], vgrad[4, i], vgrad[2, i], vgrad[3, i],
                                 vgrad[5, i], vgrad[6, i], vgrad[7, i], vgrad[8, i], rho[i])
                else:
                    store_stress(tau, i, vgrad[0, i], vgrad[1, i], 0.0, vgrad[2, i], vgrad[3, i], 0.0,
                                 0.0, 0.0, 0.0, rho[i])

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

    return Physics(rates=rates, eos=eos, dt_limits=dt_limits, shepard=shepard, n_stress=n_stress,
                   n_vgrad=DIM * DIM if LAGGED else 0, ctx=ctx)
