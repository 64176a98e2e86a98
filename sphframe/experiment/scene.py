"""Scene building: geometry primitives -> particles (fluid lattice, wall and paddle particles).

Fluid is placed on a regular lattice of spacing dx, at rest (or with the primitive's ``velocity``:
a rigid rotation or a uniform velocity), with the hydrostatic density that matches the Tait
equation.  Walls are polylines discretised by the chosen boundary plugin (one layer for
repulsive walls, several for dynamic boundaries).  Fluid particles must stay at least ~dx/2 clear of
every wall and on its wet side: a fluid block that crosses a wall is an error; a fluid polygon is
clipped to the wet side automatically (that is how flumes with sloping beds are filled).
"""
from __future__ import annotations

import math

import numpy as np

from sphframe.errors import ExperimentError
from sphframe.experiment.primitives import expand_scene
from sphframe.limits import BYTES_PER_PARTICLE, MAX_PARTICLES
from sphframe.core.particles import FLUID, PADDLE, WALL, ParticleArrays
from sphframe.registry import plugin_code

CLEARANCE = 0.45  # fluid particles must be at least CLEARANCE*dx from a wall face
#: fluid_layout -> (lattice offset from the lower corner, in dx; clearance from walls, in dx):
#: 'centred' puts particles at cell centres, dx/2 from the walls and dx/2 below the surface;
#: 'sphysics' (SPHysics' lattice) dx from every wall with the top layer on the surface
LAYOUTS = {"centred": (0.5, CLEARANCE), "sphysics": (1.0, 0.95)}


def lattice_block(lower, upper, dx, offset=0.5):
    """Lattice nodes lower + (k + offset) dx, k = 0, 1, ..., inside [lower, upper] on every axis."""
    axes = []
    for a, b in zip(lower, upper):
        n = int(math.floor((b - a) / dx + 1e-9))
        if offset > 0.5 and a + (n + offset - 1.0) * dx > b + 1e-9 * dx:
            n -= 1
        axes.append(a + (np.arange(n) + offset) * dx)
    grids = np.meshgrid(*axes, indexing="ij")
    return np.vstack([g.ravel() for g in grids])


def points_in_polygon(px, py, poly):
    """Even-odd rule, vectorised over points."""
    poly = np.asarray(poly, float)
    inside = np.zeros(px.shape, bool)
    xj, yj = poly[-1]
    for xi, yi in poly:
        cond = (yi > py) != (yj > py)
        with np.errstate(divide="ignore", invalid="ignore"):
            xint = (xj - xi) * (py - yi) / (yj - yi) + xi
        inside ^= cond & (px < xint)
        xj, yj = xi, yi
    return inside


def segment_distance(px, py, a, b):
    """Distance of points to the segment ab and the signed side (+ left / wet side)."""
    t = np.asarray(b, float) - np.asarray(a, float)
    L2 = float(t @ t)
    s = np.clip(((px - a[0]) * t[0] + (py - a[1]) * t[1]) / L2, 0.0, 1.0)
    cx = a[0] + s * t[0] - px
    cy = a[1] + s * t[1] - py
    dist = np.hypot(cx, cy)
    side = t[0] * (py - a[1]) - t[1] * (px - a[0])  # cross product > 0: left of the segment
    return dist, side


def wall_polylines(exp):
    """(scene index, points (n, 2), closed) for every wall-like primitive."""
    out = []
    for k, item in expand_scene(exp.scene):
        if item.type == "wall":
            out.append((k, np.asarray(item.points, float), item.closed))
        elif item.type == "tank":
            out.append((k, np.asarray(item.polyline(), float), False))
    return out


def _closest_wall(px, py, polylines):
    """Per point: distance to the nearest wall segment, the side of that segment, its scene index."""
    best = np.full(px.shape, np.inf)
    side = np.ones(px.shape)
    owner = np.full(px.shape, -1)
    for k, pts, closed in polylines:
        segs = list(zip(pts[:-1], pts[1:])) + ([(pts[-1], pts[0])] if closed else [])
        for a, b in segs:
            d, s = segment_distance(px, py, a, b)
            better = d < best - 1e-12
            # at a shared vertex both segments are equally close: keep the one whose side is clearer
            tie = np.abs(d - best) <= 1e-12
            best = np.where(better, d, best)
            side = np.where(better, s, np.where(tie, np.maximum(side, s), side))
            owner = np.where(better, k, owner)
    return best, side, owner


def initial_velocity(spec, pos):
    """The (dim, n) initial velocity of a fluid primitive's particles at ``pos`` (m/s); zeros when
    ``spec`` (a config.RigidRotation / UniformVelocity) is None."""
    vel = np.zeros_like(pos)
    if spec is None:
        return vel
    if spec.type == "rigid_rotation":
        xc, zc = spec.centre
        vel[0] = -spec.omega * (pos[-1] - zc)
        vel[-1] = spec.omega * (pos[0] - xc)
    else:
        vel[:] = np.asarray(spec.value, float)[:, None]
    return vel


def fluid_particles(exp, polylines, dx):
    """(positions (dim, n), free-surface level of each particle (n,)) of the scene's fluid."""
    pos, surf, _ = fluid_lattice(exp, polylines, dx)
    return pos, surf


def fluid_lattice(exp, polylines, dx):
    """(positions, surface levels, initial velocities (dim, n)) of the scene's fluid primitives."""
    blocks = []
    surfaces = []
    velocities = []
    offset, clearance = LAYOUTS[exp.fluid_layout]
    for k, item in expand_scene(exp.scene):
        if item.type == "fluid_block":
            p = lattice_block(item.lower, item.upper, dx, offset)
            surf = item.surface if item.surface is not None else item.upper[-1]
            clip = False
        elif item.type == "fluid_polygon":
            poly = np.asarray(item.points, float)
            lo, hi = poly.min(axis=0), poly.max(axis=0)
            # fill from the polygon's top down: its top (a flume's still-water level) is the water's
            # surface for any dx
            lo[-1] = hi[-1] - math.ceil((hi[-1] - lo[-1]) / dx - 1e-9) * dx
            p = lattice_block(lo, hi, dx, offset)
            p = p[:, points_in_polygon(p[0], p[1] - 1e-6 * dx, poly)]  # a top layer on the surface is in
            surf = item.surface if item.surface is not None else float(poly[:, 1].max())
            clip = True
        else:
            continue
        if p.shape[1] == 0:
            raise ExperimentError(f"scene.{k} ({exp.scene[k].type}) holds no particle at dx = {dx} m: "
                                  f"enlarge it or use a smaller dx")
        if polylines:
            dist, side, owner = _closest_wall(p[0], p[1], polylines)
            bad = (dist < CLEARANCE * dx) | (side < 0)
            if not clip and bad.any():
                i = int(np.argmax(bad))
                w = int(owner[i])
                where = "on the dry side of" if side[i] < 0 else f"{dist[i]:.3g} m (< {CLEARANCE} dx) from"
                raise ExperimentError(
                    f"scene.{k} (fluid_block) overlaps scene.{w} ({exp.scene[w].type}): the particle at "
                    f"({p[0, i]:.4g}, {p[1, i]:.4g}) m is {where} the wall. Keep fluid blocks inside the "
                    f"walls (the block edge may coincide with the wall: particles sit dx/2 inside)")
            p = p[:, ~bad & (dist >= clearance * dx)]  # clipped; the 'sphysics' layout keeps dx from walls
            if p.shape[1] == 0:
                raise ExperimentError(
                    f"scene.{k} ({exp.scene[k].type}) holds no fluid particle on the wet side of the "
                    f"walls at dx = {dx} m: it lies outside them (or within {clearance:g} dx of them); "
                    f"move it inside the tank or flume")
        blocks.append(p)
        surfaces.append(np.full(p.shape[1], surf))
        velocities.append(initial_velocity(getattr(item, "velocity", None), p))
    return np.hstack(blocks), np.concatenate(surfaces), np.hstack(velocities)


def hydrostatic_density(rho0, B, gamma, g, head):
    """rho from P = rho0 g head through the inverse Tait equation (head >= 0, m)."""
    p = rho0 * g * np.maximum(head, 0.0)
    return rho0 * (1.0 + p / B) ** (1.0 / gamma)


def build_particles(exp, boundary, wavemakers, ctx):
    """All particles of the scene, fluid first, then walls, then paddles."""
    dim, dx = exp.dim, exp.dx
    polylines = wall_polylines(exp)
    paddle_lines = []
    for wm in wavemakers:
        with plugin_code(wm, "rest_polyline"):
            paddle_lines.append((wm, np.asarray(wm.rest_polyline(ctx), float)))
    fluid_pos, surf, fluid_vel = fluid_lattice(exp, polylines + [(-1, pl, False) for _, pl in paddle_lines], dx)
    nf = fluid_pos.shape[1]
    if exp.perturbation.seed:  # an ensemble member: the lattice displaced (seed 0: untouched, bit for bit)
        shake = exp.perturbation.fraction * dx
        fluid_pos = fluid_pos + np.random.default_rng(exp.perturbation.seed).uniform(-shake, shake, fluid_pos.shape)
    parts = []
    fl = ParticleArrays.empty(dim, nf)
    fl.pos[:] = fluid_pos
    fl.vel[:] = fluid_vel
    fl.pos0[:] = fluid_pos
    fl.rho[:] = hydrostatic_density(ctx.rho0, ctx.B, ctx.gamma, ctx.g, surf - fluid_pos[-1])
    fl.mass[:] = fl.rho * dx**dim
    fl.kind[:] = FLUID
    parts.append(fl)

    def walls(points, closed, kind, group):
        with plugin_code(boundary, "discretise"):
            pos, nor, spacing, depth = boundary.discretise(points, dx, closed)
        w = ParticleArrays.empty(dim, len(pos))
        w.pos[:] = pos.T
        w.pos0[:] = pos.T
        w.normal[:] = nor.T
        w.spacing[:] = spacing
        w.depth[:] = depth
        w.kind[:] = kind
        w.group[:] = group
        w.rho[:] = ctx.rho0
        w.mass[:] = ctx.rho0 * dx**dim
        return w

    for _, pts, closed in polylines:
        parts.append(walls(pts, closed, WALL, 0))
    for g, (_, pts) in enumerate(paddle_lines):
        parts.append(walls(pts, False, PADDLE, g + 1))
    particles = ParticleArrays.concatenate(parts)
    if boundary.fluid_like:
        _wall_densities(particles, ctx, surf)
    return particles


def _wall_densities(p, ctx, surf):
    """Dynamic boundaries start with the hydrostatic density of the water next to them."""
    fluid = p.kind == FLUID
    fz = p.pos[-1, fluid]
    walls = np.flatnonzero(~fluid)
    reach = ctx.support
    level = surf  # free-surface level of each fluid particle
    fx = p.pos[0, fluid]
    order = np.argsort(fx)
    fx_sorted = fx[order]
    for w in walls:
        x, z = p.pos[0, w], p.pos[-1, w]
        lo, hi = np.searchsorted(fx_sorted, [x - reach, x + reach])
        idx = order[lo:hi]
        if idx.size == 0:
            continue
        near = np.hypot(fx[idx] - x, fz[idx] - z) < reach
        if near.any():
            head = float(np.max(level[idx][near])) - z
            p.rho[w] = hydrostatic_density(ctx.rho0, ctx.B, ctx.gamma, ctx.g, np.array([head]))[0]


def _polygon_area(points) -> float:
    x, y = (np.asarray(points, float)[:, k] for k in (0, 1))
    with np.errstate(over="ignore", invalid="ignore"):
        return 0.5 * abs(float(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1))))


def _length(points, closed) -> float:
    pts = np.asarray(points, float)
    if closed:
        pts = np.vstack([pts, pts[:1]])
    with np.errstate(over="ignore", invalid="ignore"):
        return float(np.hypot(*np.diff(pts, axis=0).T).sum())


def estimate_particles(exp, boundary, paddle_lines) -> tuple[float, float]:
    """(fluid, wall) particle counts that the scene will need, from its geometry alone (nothing is
    allocated): fluid area (volume) / dx^dim, wall and paddle length times the boundary plugin's
    wall particles per metre.  May be inf or nan for absurd geometry."""
    dx, fluid = exp.dx, 0.0
    for _, item in expand_scene(exp.scene):
        if item.type == "fluid_block":
            fluid += math.prod((b - a) / dx for a, b in zip(item.lower, item.upper))
        elif item.type == "fluid_polygon":
            fluid += _polygon_area(item.points) / dx / dx
    lines = [(pts, closed) for _, pts, closed in wall_polylines(exp)] + [(p, False) for p in paddle_lines]
    length = sum(_length(pts, closed) for pts, closed in lines)
    with plugin_code(boundary, "particles_per_length"):
        per_metre = boundary.particles_per_length(dx)
    return fluid, length * per_metre


def check_size(exp, boundary, paddle_lines) -> None:
    """Refuse a scene estimated at more than MAX_PARTICLES particles before building it."""
    fluid, wall = estimate_particles(exp, boundary, paddle_lines)
    n = fluid + wall
    if n <= MAX_PARTICLES:
        return
    gb = n * BYTES_PER_PARTICLE / 1e9
    raise ExperimentError(
        f"dx = {exp.dx:g} m: the scene needs about {n:.3g} particles ({fluid:.3g} fluid, {wall:.3g} wall) "
        f"and about {gb:.3g} GB of memory at ~{BYTES_PER_PARTICLE} bytes each; at most {MAX_PARTICLES:,} "
        f"are allowed: use a larger dx or a smaller scene")


def scene_box(exp, paddle_lines, support):
    """The default computational box from the scene's geometry, before any particle is built: the
    primitives' extent with the margins of :func:`default_domain` (m)."""
    pts = [np.asarray(item.points if hasattr(item, "points") else [item.lower, item.upper], float)
           for _, item in expand_scene(exp.scene)] + [np.asarray(p, float) for p in paddle_lines]
    pts = np.vstack(pts)
    return _with_margins(pts.min(axis=0), pts.max(axis=0), support)


def _with_margins(lo, hi, support):
    with np.errstate(over="ignore", invalid="ignore"):
        lo = lo - 2.0 * support
        hi = hi + 2.0 * support
        hi[-1] += 0.5 * (hi[-1] - lo[-1])  # head room for splashes
    return lo, hi


def default_domain(exp, particles, support):
    return _with_margins(particles.pos.min(axis=1), particles.pos.max(axis=1), support)
