"""Solid boundaries: repulsive walls (Monaghan & Kos 1999 in the form of Rogers & Dalrymple 2008,
SPHysics' choice in the paper) and dynamic boundary particles (Dalrymple & Knio 2001, Crespo 2007)."""
from __future__ import annotations

import math
from typing import Literal

import numpy as np
from numba import njit
from pydantic import Field

from sphframe.interfaces import Boundary, PluginConfig
from sphframe.registry import hookimpl


def _segments(points: np.ndarray, closed: bool):
    pts = np.asarray(points, dtype=float)
    if closed:
        pts = np.vstack([pts, pts[:1]])
    return pts[:-1], pts[1:]


def _left_normal(t):
    """Unit normal on the left of the 2D direction t (the fluid side)."""
    return np.array([-t[1], t[0]])


def polyline_layer(points, spacing, offset=0.0, closed=False):
    """Particles every ``spacing`` along a 2D polyline, shifted ``offset`` behind it (against the
    normal).  Vertices are shared by adjacent segments; there the normal is the mean of the two.

    Returns (positions, normals, convex) where ``convex`` marks the particles at convex corners (the
    wall turns away from the fluid): there the mean normal's tangent line cuts into the fluid, so
    those particles must not be used to detect wall crossings."""
    a_pts, b_pts = _segments(points, closed)
    pos, nor, cvx = [], [], []
    n_seg = len(a_pts)
    seg_normals = []
    for a, b in zip(a_pts, b_pts):
        t = b - a
        length = float(np.hypot(*t))
        if length <= 0.0:
            raise ValueError("polyline has two equal consecutive points")
        seg_normals.append(_left_normal(t / length))
    for k, (a, b) in enumerate(zip(a_pts, b_pts)):
        t = b - a
        length = float(np.hypot(*t))
        n = seg_normals[k]
        m = max(1, int(round(length / spacing)))
        s = np.arange(m + 1) / m  # includes both ends
        if k > 0 or closed:
            s = s[1:]  # the start vertex was placed with the previous segment
        p = a[None, :] + s[:, None] * t[None, :]
        nn = np.repeat(n[None, :], len(s), axis=0)
        convex = np.zeros(len(s), bool)
        # mean normals at shared vertices
        if len(s) and s[-1] == 1.0 and (k < n_seg - 1 or closed):
            n_next = seg_normals[(k + 1) % n_seg]
            v = n + n_next
            nv = np.hypot(*v)
            nn[-1] = v / nv if nv > 1e-12 else n
            t_next = b_pts[(k + 1) % n_seg] - a_pts[(k + 1) % n_seg]
            convex[-1] = t[0] * t_next[1] - t[1] * t_next[0] < 0.0  # a right turn: away from the fluid
        pos.append(p - offset * nn)
        nor.append(nn)
        cvx.append(convex)
    return np.vstack(pos), np.vstack(nor), np.concatenate(cvx)


class RepulsiveConfig(PluginConfig):
    type: Literal["repulsive"] = "repulsive"
    form: Literal["hydrostatic", "sphysics"] = Field(
        "hydrostatic", description="f = n (1-q)/sqrt(q) P(xi) [...] (Rogers & Dalrymple 2008).  "
        "'hydrostatic': A_z eps(z) + A_u eps(u_perp) with A_z = coefficient g depth / h, which balances "
        "the still-water pressure at the initial dx/2 gap whatever c0 is, and A_u = 0.01 c0^2/h.  "
        "'sphysics': SPHysics 2D v2.2's monaghanBC: A (eps_z + eps_u) with A = coefficient (c_a/beta)^2/h "
        "from the fluid particle's own sound speed c_a, beta = c0 / (10 sqrt(g depth)), less c_a u_n/(beta h) "
        "when the particle moves away from the wall; eps_z from the wall particle's height with the "
        "paddle's dynamic head; eps_u = min(40 |u_n| / c0, 1) on approach")
    coefficient: float | None = Field(None, gt=0.0, description="dimensionless coefficient of A: default 0.4 "
                                      "for 'hydrostatic' (A_z = 0.4 g depth / h), 0.01 for 'sphysics'")
    spacing_factor: float = Field(0.5, gt=0.05, le=1.0,
                                  description="wall-particle spacing as a fraction of dx (dimensionless); "
                                  "SPHysics: 1")
    depth_factor: bool = Field(True, description="scale the force with depth below the still-water level "
                               "(Rogers & Dalrymple 2008)")
    velocity_factor: bool = Field(True, description="add the approach-velocity term of Rogers & Dalrymple (2008)")


class Repulsive(Boundary):
    """Repulsive walls: one layer of wall particles exerting f = n R(psi) P(xi) eps(z, u_perp)."""

    type_name = "repulsive"
    Config = RepulsiveConfig
    fluid_like = False

    def discretise(self, points, dx, closed=False):
        spacing = self.config.spacing_factor * dx
        pos, nor, convex = polyline_layer(points, spacing, 0.0, closed)
        # A fluid particle has crossed once it is half a particle spacing behind the wall line: the
        # force acts only in front of the line, so one that far behind is not pushed back.  Closer
        # to the line is a graze (at a crest edge a jet's particle can cut the corner by a few
        # hundredths of dx and come out above the crest); a particle moves < 0.05 dx per step, so
        # one truly going through is still caught within the wall's kernel reach.  (Only up to 1.5 dx
        # behind the line, engine.py's CROSS_BAND: beyond it lies the far side of a thin wall.)
        return pos, nor, np.full(len(pos), spacing), np.where(convex, -np.inf, -0.5 * dx)

    def build(self, ctx):
        return _sphysics_force(self.config, ctx) if self.config.form == "sphysics" else \
            _hydrostatic_force(self.config, ctx)


@njit(inline="always")
def _wall_coordinates(rx, ry, rz, nx, ny, nz):
    """(psi, xi): the fluid particle's distance along the wall normal and across it."""
    psi = rx * nx + ry * ny + rz * nz
    tx = rx - psi * nx
    ty = ry - psi * ny
    tz = rz - psi * nz
    return psi, math.sqrt(tx * tx + ty * ty + tz * tz)


def _hydrostatic_force(c, ctx):
    """f = n (1-q)/sqrt(q) P(xi) [A_z eps(z_a) + A_u min(20 |u_n| / c0, 1)] (u_n < 0: approach)."""
    A_u = 0.01 * ctx.c0**2 / ctx.h
    A_z = (c.coefficient or 0.4) * ctx.g * ctx.depth / ctx.h
    two_h = 2.0 * ctx.h
    swl = ctx.still_water_level
    depth = max(ctx.depth, 1e-12)
    c0 = ctx.c0
    use_depth = c.depth_factor
    use_vel = c.velocity_factor
    pi = math.pi

    @njit(inline="always")
    def wall_force(rx, ry, rz, nx, ny, nz, spacing, vx, vy, vz, z_a, p_over_rho, c_a, uw, vw, ww):
        psi, xi = _wall_coordinates(rx, ry, rz, nx, ny, nz)
        if psi <= 0.0 or psi >= two_h or xi >= spacing:
            return 0.0, 0.0, 0.0
        q = psi / two_h
        P = 0.5 * (1.0 + math.cos(pi * xi / spacing))
        eps_z = 1.0
        if use_depth:
            zr = z_a - swl
            if zr >= 0.0:
                eps_z = 0.02
            elif -zr <= depth:
                eps_z = -zr / depth + 0.02
        f = A_z * eps_z
        if use_vel:
            un = vx * nx + vy * ny + vz * nz  # < 0 when approaching the wall
            if un < 0.0:
                e = abs(20.0 * un) / c0
                f += A_u * (e if e < 1.0 else 1.0)
        f *= (1.0 - q) / math.sqrt(q) * P
        return f * nx, f * ny, f * nz

    return wall_force


def _sphysics_force(c, ctx):
    """SPHysics 2D v2.2's Monaghan wall (its guide's eqs. 2.12-2.18): f = n (1-q)/sqrt(q) P(xi)
    A (eps_z + eps_u).  beta = c0 / (10 sqrt(g depth)) is SPHysics' `coef / 10`, so A does not grow
    with the chosen sound speed; heights are measured from the bed at the reference depth (SPHysics'
    z = 0) and h_SWL is the reference depth."""
    coef = c.coefficient or 0.01
    g, two_h, inv_h = ctx.g, 2.0 * ctx.h, 1.0 / ctx.h
    h_swl = max(ctx.depth, 1e-12)
    bed = ctx.still_water_level - ctx.depth
    beta = ctx.c0 / (10.0 * math.sqrt(g * h_swl))
    inv_beta, inv_beta2 = 1.0 / beta, 1.0 / beta**2
    c0 = ctx.c0
    use_depth = c.depth_factor
    use_vel = c.velocity_factor
    pi = math.pi
    THREE = ctx.dim == 3

    @njit(inline="always")
    def wall_force(rx, ry, rz, nx, ny, nz, spacing, vx, vy, vz, z_a, p_over_rho, c_a, uw, vw, ww):
        psi, xi = _wall_coordinates(rx, ry, rz, nx, ny, nz)
        if psi <= 0.0 or psi >= two_h or xi >= spacing:
            return 0.0, 0.0, 0.0
        un = vx * nx + vy * ny + vz * nz  # < 0 when approaching the wall
        A = coef * c_a * c_a * inv_beta2
        if un > 0.0:
            A -= c_a * un * inv_beta
        A *= inv_h
        eps_z = 1.0
        if use_depth:
            z_wall = z_a - (rz if THREE else ry) - bed  # the wall particle's height above the bed
            e = abs(1.0 - z_wall / h_swl)
            dyn = (uw * uw + vw * vw + ww * ww) / (2.0 * g * h_swl)
            if e > 0.98:
                eps_z = 1.0
            elif z_a - bed > h_swl:
                eps_z = 0.02 + dyn
            else:
                eps_z = 0.02 + e + dyn
        eps_u = 0.0
        if use_vel and un < 0.0:
            eps_u = 40.0 * abs(un) / c0
            if eps_u > 1.0:
                eps_u = 1.0
        q = psi / two_h
        f = A * (eps_z + eps_u) * (1.0 - q) / math.sqrt(q) * 0.5 * (1.0 + math.cos(pi * xi / spacing))
        return f * nx, f * ny, f * nz

    return wall_force


class DynamicConfig(PluginConfig):
    type: Literal["dynamic"] = "dynamic"
    layers: int = Field(3, ge=1, le=8, description="number of wall-particle layers (-)")
    viscosity_factor: float = Field(1.0, ge=0.0, le=1.0, description="factor on the viscous force (laminar, "
                                    "SPS, artificial) of wall particles on fluid (-): 1 as between fluid "
                                    "particles (no-slip-like), 0 free slip (DualSPHysics' ViscoBoundFactor)")


class Dynamic(Boundary):
    """Dynamic boundary particles: wall particles obey continuity and the equation of state but stay
    in place (or follow a wavemaker), repelling fluid through their pressure."""

    type_name = "dynamic"
    Config = DynamicConfig
    fluid_like = True

    def discretise(self, points, dx, closed=False):
        pos, nor, depth = [], [], []
        for k in range(self.config.layers):
            off = (k + 0.5) * dx
            p, n, convex = polyline_layer(points, dx, off, closed)
            pos.append(p)
            nor.append(n)
            depth.append(np.where(convex, -np.inf, off - 0.5 * dx))  # crossed: dx/2 to 1.5 dx behind the line
        pos = np.vstack(pos)
        return pos, np.vstack(nor), np.full(len(pos), dx), np.concatenate(depth)


@hookimpl
def sphframe_register(registry):
    for cls in (Repulsive, Dynamic):
        registry.register(cls)
