"""Coastal probes: overtopping volume through a crest section, pressure force on a wall, run health.

* ``overtopping``: water volume per unit width that crosses a vertical section x = x_c (above an
  optional level) in the landward direction, cumulative, counted per particle by permanent id.
* ``wall_force``: pressure force per unit width (and its moment and centre of pressure) on a wall
  segment, from the fluid pressure interpolated along the segment.
* ``monitor``: particle counts per kind, fluid mass, maximum speed, density range.

All per-particle work is one compiled pass over the particle arrays per sample; the probes keep
their per-particle state in arrays indexed by the permanent particle id ``pid`` (particles are
re-sorted in memory every few steps, so the array index of a particle changes, its pid does not).
"""
from __future__ import annotations

import math
from typing import Literal

import numpy as np
from numba import njit
from pydantic import Field, model_validator

from sphframe.experiment.geometry import SceneGeometry
from sphframe.experiment.reference import OvertoppingReference
from sphframe.interfaces import Probe, ProbeConfig
from sphframe.registry import hookimpl

FLUID = 0
WALL = 1
PADDLE = 2


_ProbeConfig = ProbeConfig  # the public base (name, interval): sphframe.interfaces.ProbeConfig


# ==================================================================================================
# overtopping
# ==================================================================================================
@njit(cache=True)
def _init_sides(pos, kind, pid, side, prev_x, prev_z, xc, direction):
    vert = pos.shape[0] - 1
    for i in range(kind.shape[0]):
        j = pid[i]
        prev_x[j] = pos[0, i]
        prev_z[j] = pos[vert, i]
        side[j] = 1 if direction * (pos[0, i] - xc) > 0.0 else -1


@njit(cache=True)
def _count_crossings(pos, mass, kind, pid, side, prev_x, prev_z, counted, xc, z_min, direction,
                     first_only, inv_rho0):
    """One pass over the particles: detect side changes since the previous sample.

    A fluid particle is on the landward side when direction * (x - xc) > 0 (a particle exactly on
    the section counts as seaward).  When its side changed, the height at which its path crossed
    the section is interpolated linearly between its previous and current positions; the crossing
    counts only when that height is >= z_min.  Net mode (first_only False): a landward crossing
    adds the particle's volume, a seaward crossing subtracts it.  First mode: a landward crossing
    adds the volume only the first time that particle crosses; seaward crossings are not counted.
    Returns (volume change, particle-count change, number of seaward crossings counted).
    """
    vert = pos.shape[0] - 1
    dvol = 0.0
    dn = 0
    back = 0
    for i in range(kind.shape[0]):
        if kind[i] != FLUID:
            continue
        j = pid[i]
        x = pos[0, i]
        z = pos[vert, i]
        s = 1 if direction * (x - xc) > 0.0 else -1
        if s != side[j]:
            x0 = prev_x[j]
            z0 = prev_z[j]
            if x != x0:
                zc = z0 + (z - z0) * (xc - x0) / (x - x0)
            else:
                zc = z
            if zc >= z_min:
                v = mass[i] * inv_rho0
                if s < 0:
                    back += 1
                if first_only:
                    if s > 0 and counted[j] == 0:
                        counted[j] = 1
                        dvol += v
                        dn += 1
                else:
                    dvol += s * v
                    dn += s
            side[j] = s
        prev_x[j] = x
        prev_z[j] = z
    return dvol, dn, back


class OvertoppingConfig(_ProbeConfig):
    type: Literal["overtopping"] = "overtopping"
    x: float | None = Field(None, description="horizontal position of the counting section, e.g. the "
                            "seaward edge of the crest (m); default, with `at`, that segment's seaward edge")
    at: str | None = Field(None, description="the label of the flume segment the section crosses, e.g. "
                           "crest: x must lie on that segment (default x: its seaward edge), so the "
                           "section follows the crest when the bed changes")
    y_min: float | None = Field(None, description="only crossings at or above this level count (m), "
                                "e.g. the crest level; default: the whole section")
    direction: Literal[1, -1] = Field(1, description="landward direction along x (-): +1 if the "
                                      "structure's lee side is at larger x, -1 otherwise")
    count: Literal["net", "first"] = Field(
        "net", description="'net': landward crossings add, seaward crossings subtract the particle "
        "volume (net flux through the section); 'first': each particle adds its volume the first time "
        "it crosses landward and never again (-)")
    reference: OvertoppingReference | None = Field(
        None, description="the published overtopping of this configuration, e.g. {mu: 61.2e-3, sigma: 12.3e-3, "
        "waves: [2, 6], source: 'Didier & Neves (2010) Table 2, configuration 1'}: `sphframe analyse` prints it "
        "beside the run's mu")

    @model_validator(mode="after")
    def _where(self):
        if self.x is None and self.at is None:
            raise ValueError("give x (m), the section's position, or at: the label of the flume segment "
                             "it crosses (e.g. at: crest)")
        return self

    def check_placement(self, scene):
        """With ``at``, the section lies on that flume segment (x defaults to its seaward edge);
        without it, a section over a flume's dry hollow below the still-water level (the reservoir
        behind a crest, where no wave crosses it) is refused."""
        tol = 0.5 * scene.dx
        if self.at is not None:
            span = scene.segment(self.at)
            if span is None:
                labels = ", ".join(scene.segment_labels()) or "none"
                raise ValueError(f"at: {self.at!r} names no flume segment (labels: {labels}): give the "
                                 f"label of the crest's segment, or x (m) without at")
            edge = span.x_from if self.direction > 0 else span.x_to
            if self.x is None:
                return self.model_copy(update={"x": edge})
            if not span.x_from - tol <= self.x <= span.x_to + tol:
                raise ValueError(f"x = {self.x:g} m is not on segment {self.at!r} of scene.{span.scene} "
                                 f"(x = {span.x_from:g} to {span.x_to:g} m): remove x (the section then "
                                 f"stands at its seaward edge, x = {edge:g} m) or give an x on it")
            return None
        found = scene.flume_at(self.x)
        if found is None:
            return None
        k, _ = found
        top = scene.solid_top(self.x)
        swl = scene.still_water_level
        if top is not None and top < swl - tol and scene.depth_at(self.x) < scene.dx:
            hint = scene.crest_hint()
            fix = f"put it on the crest with {hint}" if hint else "move x to the crest's seaward edge"
            raise ValueError(f"x = {self.x:g} m stands over a dry hollow of scene.{k} (flume) whose bed, at "
                             f"y = {top:g} m, is below the still-water level {swl:g} m: the reservoir "
                             f"behind the crest, which no wave crosses: {fix}")
        return None


class Overtopping(Probe):
    """Water volume per unit width (m^3/m in 2D) overtopping a section x = const, counted by particle.

    Each sample compares every fluid particle's side of the section with the side it was on at the
    previous sample (per-particle state indexed by permanent id).  In the default 'net' mode a
    landward crossing adds the particle's volume m/rho0 and a seaward crossing subtracts it, so a
    particle that hovers at the section (landward, back, landward again) contributes its volume once,
    whatever the sampling: the cumulative volume is the net flux through the section, the physical
    definition of the overtopped volume.  In the paper's setups, water that passes the crest falls
    behind it and never returns, so the two modes agree; 'first' (count a particle only on its first
    landward crossing) is offered for set-ups where water can splash back over the section and the
    gross first arrival is wanted.  Crossings below ``y_min`` (the path's crossing height is
    interpolated between samples) are not counted: choose ``y_min`` at or below the crest so that only
    water passing over the structure counts.  ``interval`` should be short enough that a particle
    rarely moves more than a few dx per interval (e.g. 0.01 s); net counting is exact for any
    interval, the crossing height is then only less precise.

    Columns: cumulative_volume (m^3/m in 2D; m^3 in 3D), particles_crossed (net count, or distinct
    particles in 'first' mode), rate (mean discharge since the previous sample, m^3/s per m) and
    seaward_crossings (cumulative number of seaward crossings above y_min: a diagnostic of water
    coming back over the section).
    """

    type_name = "overtopping"
    Config = OvertoppingConfig

    def columns(self):
        return ["cumulative_volume", "particles_crossed", "rate", "seaward_crossings"]

    def units(self):
        if getattr(self, "_dim", 2) == 3:
            return ["m^3", "-", "m^3/s", "-"]
        return ["m^3/m", "-", "m^3/s/m", "-"]

    def setup(self, sim):
        self._dim = int(sim.ctx.dim)
        s = sim.state
        n_ids = int(s.pid.max()) + 1 if s.pid.size else 0
        self._side = np.zeros(n_ids, np.int8)
        self._prev_x = np.zeros(n_ids)
        self._prev_z = np.zeros(n_ids)
        self._counted = np.zeros(n_ids, np.int8)
        c = self.config
        if c.x is None:  # a config made in Python, not through an experiment: place it now
            self.config = c = c.check_placement(SceneGeometry(sim.exp)) or c
        self._zmin = -np.inf if c.y_min is None else float(c.y_min)
        self._inv_rho0 = 1.0 / float(sim.ctx.rho0)
        _init_sides(s.pos, s.kind, s.pid, self._side, self._prev_x, self._prev_z, float(c.x),
                    float(c.direction))
        self.volume = 0.0
        self.crossed = 0
        self.seaward = 0
        self._last_t = None
        self._last_v = 0.0

    def relocated(self, sim, index):
        """A particle a pump moved has not crossed the section: its side is where it now is, and in
        'first' mode it counts again when it next crosses (it is returned water)."""
        s = sim.state
        idx = np.asarray(index, np.int64)
        _init_sides(s.pos[:, idx], s.kind[idx], s.pid[idx], self._side, self._prev_x, self._prev_z,
                    float(self.config.x), float(self.config.direction))
        self._counted[s.pid[idx]] = 0

    def sample(self, sim):
        s = sim.state
        c = self.config
        dv, dn, back = _count_crossings(s.pos, s.mass, s.kind, s.pid, self._side, self._prev_x,
                                        self._prev_z, self._counted, float(c.x), self._zmin,
                                        float(c.direction), c.count == "first", self._inv_rho0)
        self.volume += dv
        self.crossed += int(dn)
        self.seaward += int(back)
        t = float(sim.time)
        if self._last_t is None or t <= self._last_t:
            rate = 0.0
        else:
            rate = (self.volume - self._last_v) / (t - self._last_t)
        self._last_t, self._last_v = t, self.volume
        return (self.volume, float(self.crossed), rate, float(self.seaward))


# ==================================================================================================
# wall force
# ==================================================================================================
@njit(cache=True)
def _wall_moments(pos, rho, mass, kind, press, p0x, p0y, tx, ty, nx, ny, length, n_pts, offset, h,
                  sums):
    """Accumulate, for each sample point k at (s_k, offset) in the wall's frame (s along the
    segment from p0, d along the normal into the fluid, s_k = (k + 1/2) length / n_pts), the
    kernel-weighted moments of the fluid particles within 2h:

        sums[k] = [sum w, sum w a, sum w b, sum w a a, sum w a b, sum w b b, sum w p, sum w p a,
                   sum w p b],   w = V_j W(r_jk), V_j = m_j / rho_j, a = (s_j - s_k)/h,
                   b = (d_j - offset)/h,

    with the quadratic kernel W (2D normalisation 3/(2 pi h^2)).
    """
    sums[:, :] = 0.0
    two_h = 2.0 * h
    inv_h = 1.0 / h
    norm = 3.0 / (2.0 * math.pi * h * h)
    ds = length / n_pts
    for i in range(kind.shape[0]):
        if kind[i] != FLUID:
            continue
        rx = pos[0, i] - p0x
        ry = pos[1, i] - p0y
        d = rx * nx + ry * ny
        b = d - offset
        if b >= two_h or b <= -two_h:
            continue
        s = rx * tx + ry * ty
        if s <= -two_h or s >= length + two_h:
            continue
        k0 = int(math.floor((s - two_h) / ds - 0.5)) + 1
        k1 = int(math.floor((s + two_h) / ds - 0.5))
        if k0 < 0:
            k0 = 0
        if k1 > n_pts - 1:
            k1 = n_pts - 1
        vol = mass[i] / rho[i]
        p = press[i]
        bb = b * inv_h
        for k in range(k0, k1 + 1):
            a = s - (k + 0.5) * ds
            q = math.sqrt(a * a + b * b) * inv_h
            if q >= 2.0:
                continue
            w = vol * norm * (0.25 * q * q - q + 1.0)
            aa = a * inv_h
            sums[k, 0] += w
            sums[k, 1] += w * aa
            sums[k, 2] += w * bb
            sums[k, 3] += w * aa * aa
            sums[k, 4] += w * aa * bb
            sums[k, 5] += w * bb * bb
            sums[k, 6] += w * p
            sums[k, 7] += w * p * aa
            sums[k, 8] += w * p * bb


@njit(cache=True)
def _wall_pressures(sums, min_coverage, offset_over_h, extrapolate, clip, out):
    """Pressure on the wall face at each sample point from the moments (see _wall_moments).

    Where the coverage sum w >= min_coverage a linear field p = c0 + ca a + cb b is fitted by
    weighted least squares (moving least squares of order one: exact for any linear pressure field,
    also next to the wall, the free surface or a corner, where the kernel is truncated); the wall
    value is c0 - offset/h cb (the fit evaluated on the face, d = 0) when ``extrapolate``, else c0.
    A near-singular fit falls back to the Shepard mean sum w p / sum w.  Points with less coverage
    are dry (0).  Negative values are set to 0 when ``clip``.  Returns the number of wet points.
    """
    n = sums.shape[0]
    wet = 0
    for k in range(n):
        m0 = sums[k, 0]
        if m0 < min_coverage:
            out[k] = 0.0
            continue
        wet += 1
        a11 = m0
        a12 = sums[k, 1]
        a13 = sums[k, 2]
        a22 = sums[k, 3]
        a23 = sums[k, 4]
        a33 = sums[k, 5]
        r1 = sums[k, 6]
        r2 = sums[k, 7]
        r3 = sums[k, 8]
        # symmetric 3x3 solve by cofactors
        c11 = a22 * a33 - a23 * a23
        c12 = a13 * a23 - a12 * a33
        c13 = a12 * a23 - a13 * a22
        det = a11 * c11 + a12 * c12 + a13 * c13
        if det <= 1e-6 * m0 * m0 * m0:
            val = r1 / m0
        else:
            c22 = a11 * a33 - a13 * a13
            c23 = a12 * a13 - a11 * a23
            c33 = a11 * a22 - a12 * a12
            inv = 1.0 / det
            p0 = (c11 * r1 + c12 * r2 + c13 * r3) * inv
            gb = (c13 * r1 + c23 * r2 + c33 * r3) * inv
            val = p0 - offset_over_h * gb if extrapolate else p0
        if clip and val < 0.0:
            val = 0.0
        out[k] = val
    return wet


def half_space_coverage(dx: float, h: float, offset: float) -> float:
    """Coverage sum_j V_j W of a regular fluid lattice (spacing dx, first row dx/2 from a plane wall
    face, particles of volume dx^2) at a point ``offset`` from the face, averaged over the point's
    position along the wall (quadratic kernel, 2D)."""
    rows = (np.arange(int(np.ceil((offset + 2 * h) / dx)) + 2) + 0.5) * dx
    m = int(np.ceil(2 * h / dx)) + 2
    total = 0.0
    shifts = np.linspace(0.0, dx, 8, endpoint=False)
    for sh in shifts:
        cols = (np.arange(-m, m + 1)) * dx + sh
        a, b = np.meshgrid(cols, rows - offset)
        q = np.hypot(a, b) / h
        w = np.where(q < 2.0, 0.25 * q * q - q + 1.0, 0.0) * 3.0 / (2.0 * np.pi * h * h)
        total += float(w.sum()) * dx * dx
    return total / len(shifts)


class WallForceConfig(_ProbeConfig):
    type: Literal["wall_force"] = "wall_force"
    p0: list[float] = Field(min_length=2, max_length=2, description="first end of the wall segment (m)")
    p1: list[float] = Field(min_length=2, max_length=2, description="second end of the wall segment "
                            "(m); the fluid is on the LEFT walking from p0 to p1, as for scene walls")
    offset: float | None = Field(None, gt=0.0, description="distance from the wall face, into the "
                                 "fluid, of the sampling line (m); default h")
    spacing: float | None = Field(None, gt=0.0, description="distance between sampling points along "
                                  "the segment (m); default dx/2")
    extrapolate: bool = Field(True, description="evaluate the fitted linear pressure field on the wall "
                              "face (True) or take its value on the sampling line (False)")
    clip_negative: bool = Field(True, description="count negative (tensile) pressures as 0 (-)")
    min_coverage: float = Field(0.2, gt=0.0, lt=1.0, description="a sampling point is wet when its "
                                "kernel coverage sum V_j W is at least this fraction of that of a "
                                "half-space of fluid at the same offset (-)")
    moment_about: list[float] | None = Field(None, min_length=2, max_length=2,
                                             description="point about which the moment is taken (m); "
                                             "default p0")

    @model_validator(mode="after")
    def _segment(self):
        if self.p0 == self.p1:
            raise ValueError("p0 and p1 are the same point: give the two ends of the wall segment (m)")
        return self

    def check_placement(self, scene):
        """The segment lies on a wall of the scene (every point along it within dx/2 of a wall
        polyline: walls, tanks, a flume's bed and end walls), walked the wall's way (water on the
        left): elsewhere the probe integrates the pressure of open water, or of none."""
        tol = 0.5 * scene.dx
        p0, p1 = np.asarray(self.p0, float), np.asarray(self.p1, float)
        ends = f"[{p0[0]:g}, {p0[1]:g}]-[{p1[0]:g}, {p1[1]:g}] m"
        if not scene.walls:
            raise ValueError(f"the segment {ends} is not on a wall: the scene has none; remove the probe")
        length = float(np.hypot(*(p1 - p0)))
        n = max(2, int(math.ceil(length / tol)) + 1)
        points = p0 + np.linspace(0.0, 1.0, n)[:, None] * (p1 - p0)
        far = np.flatnonzero(scene.wall_distance(points) > tol)
        if far.size:
            point = points[far[0]]
            near = scene.nearest_wall(point)
            where = ("below the bed" if scene.below_bed(point) else "behind the wall" if near.side < 0
                     else "in the open water")
            a, b = scene.nearest_wall(p0), scene.nearest_wall(p1)
            raise ValueError(
                f"the segment {ends} is not on a wall: its point [{point[0]:.4g}, {point[1]:.4g}] m is "
                f"{where}, {near.distance:.3g} m from {near.wall.label}, more than dx/2 = {tol:g} m: "
                f"put p0 and p1 on a wall, e.g. p0: [{a.foot[0]:.4g}, {a.foot[1]:.4g}], p1: "
                f"[{b.foot[0]:.4g}, {b.foot[1]:.4g}] (the nearest wall points)")
        mid = scene.nearest_wall(0.5 * (p0 + p1))
        if float(mid.tangent @ (p1 - p0)) < 0.0:
            raise ValueError(f"the segment {ends} runs against {mid.wall.label}: the water would be on its "
                             f"right, where the wall is: swap p0 and p1 (the water is on the left walking "
                             f"from p0 to p1)")
        return None


class WallForce(Probe):
    """Pressure force per unit width (N/m) on a wall segment, its moment and centre of pressure.

    Method: sampling points are placed every ``spacing`` along the segment [p0, p1], on a line
    ``offset`` (default h) from the wall face into the fluid (the fluid lies on the left of p0 -> p1,
    the unit normal n points into it).  At each point the fluid pressure is fitted by a linear
    moving-least-squares interpolation of the fluid particles within 2h (quadratic kernel weights
    V_j W), which reproduces a linear pressure field exactly although the kernel is cut by the wall,
    the free surface and corners; the fit is evaluated on the wall face (a first-order extrapolation
    over ``offset``, which matters on sloping faces where the hydrostatic gradient has a normal
    component).  Points with too little fluid (coverage below ``min_coverage`` of a half-space) are
    dry; negative pressures count as zero unless ``clip_negative`` is off.  With p_k at the points:

        F = -n sum_k p_k ds   (force of the fluid on the wall, N/m, pointing into the wall),
        M = sum_k (r_k - c) x (-n p_k ds)   (moment about ``moment_about`` c, N m/m, counter-clockwise
            positive), centre of pressure r_cp = p0 + t sum_k p_k s_k / sum_k p_k.

    Only pressure is integrated (no viscous shear).  On a still-water tank wall this gives
    rho g H^2 / 2 with the centre of pressure H/3 above the bed.  2D only.

    Columns: force_x, force_y (N/m), normal_force (N/m, > 0 pushing on the wall), moment (N m/m),
    centre_x, centre_y (m, NaN without load), max_pressure (Pa), wetted_length (m).
    """

    type_name = "wall_force"
    Config = WallForceConfig

    def columns(self):
        return ["force_x", "force_y", "normal_force", "moment", "centre_x", "centre_y", "max_pressure",
                "wetted_length"]

    def units(self):
        return ["N/m", "N/m", "N/m", "N m/m", "m", "m", "Pa", "m"]

    def setup(self, sim):
        c = self.config
        ctx = sim.ctx
        if ctx.dim != 2:
            raise ValueError(f"probe {self.name} (wall_force): only 2D runs are supported (dim is "
                             f"{ctx.dim}); remove the probe or run in 2D")
        p0 = np.asarray(c.p0, float)
        p1 = np.asarray(c.p1, float)
        t = p1 - p0
        self._length = float(np.hypot(*t))
        self._t = t / self._length
        self._n = np.array([-self._t[1], self._t[0]])  # left normal: into the fluid
        self._p0 = p0
        h = float(ctx.h)
        self._h = h
        self._offset = float(c.offset) if c.offset is not None else h
        spacing = float(c.spacing) if c.spacing is not None else 0.5 * float(ctx.dx)
        self._npts = max(1, int(math.ceil(self._length / spacing - 1e-9)))
        self._ds = self._length / self._npts
        self._s = (np.arange(self._npts) + 0.5) * self._ds
        self._sums = np.zeros((self._npts, 9))
        self._p = np.zeros(self._npts)
        self._coverage_ref = half_space_coverage(float(ctx.dx), h, self._offset)
        self._c = np.asarray(c.moment_about, float) if c.moment_about is not None else p0

    def wall_pressure(self, sim):
        """(s, p): positions along the segment (m from p0) and pressure on the wall face (Pa)."""
        s = sim.state
        press = sim.pressure()
        _wall_moments(s.pos, s.rho, s.mass, s.kind, press, self._p0[0], self._p0[1], self._t[0],
                      self._t[1], self._n[0], self._n[1], self._length, self._npts, self._offset,
                      self._h, self._sums)
        c = self.config
        wet = _wall_pressures(self._sums, c.min_coverage * self._coverage_ref, self._offset / self._h,
                              c.extrapolate, c.clip_negative, self._p)
        self._wet = int(wet)
        return self._s, self._p

    def sample(self, sim):
        s, p = self.wall_pressure(sim)
        ds = self._ds
        fn = float(p.sum() * ds)
        fx, fy = -self._n * fn
        # moment of -n p ds applied at r_k = p0 + s_k t, about c
        rx = self._p0[0] + s * self._t[0] - self._c[0]
        ry = self._p0[1] + s * self._t[1] - self._c[1]
        fkx, fky = -self._n[0] * p * ds, -self._n[1] * p * ds
        moment = float(np.sum(rx * fky - ry * fkx))
        if fn != 0.0:
            scp = float(np.sum(p * s) * ds / fn)
            cx, cy = self._p0 + scp * self._t
        else:
            cx = cy = float("nan")
        return (float(fx), float(fy), fn, moment, float(cx), float(cy), float(p.max(initial=0.0)),
                self._wet * ds)


# ==================================================================================================
# monitor
# ==================================================================================================
@njit(cache=True)
def _monitor(vel, rho, mass, kind):
    n_f = 0
    n_w = 0
    n_p = 0
    m = 0.0
    v2max = 0.0
    rmin = np.inf
    rmax = -np.inf
    dim = vel.shape[0]
    for i in range(kind.shape[0]):
        k = kind[i]
        if k == FLUID:
            n_f += 1
            m += mass[i]
            v2 = 0.0
            for d in range(dim):
                v2 += vel[d, i] * vel[d, i]
            if v2 > v2max:
                v2max = v2
            r = rho[i]
            if r < rmin:
                rmin = r
            if r > rmax:
                rmax = r
        elif k == WALL:
            n_w += 1
        elif k == PADDLE:
            n_p += 1
    if n_f == 0:
        rmin = np.nan
        rmax = np.nan
    return n_f, n_w, n_p, m, math.sqrt(v2max), rmin, rmax


class MonitorConfig(_ProbeConfig):
    type: Literal["monitor"] = "monitor"
    interval: float = Field(0.05, gt=0.0, description="sampling interval (s); at least 1e-6 s "
                            "and at most 1e7 samples over time.end")


class Monitor(Probe):
    """Run health: particle counts per kind, fluid mass, maximum fluid speed, fluid density range.

    Columns: n_fluid, n_wall, n_paddle (-), fluid_mass (kg, kg/m in 2D), max_speed (m/s),
    max_speed_over_c0 (-, should stay well below 0.1 for weak compressibility), rho_min, rho_max
    (kg/m^3, fluid only).
    """

    type_name = "monitor"
    Config = MonitorConfig

    def columns(self):
        return ["n_fluid", "n_wall", "n_paddle", "fluid_mass", "max_speed", "max_speed_over_c0",
                "rho_min", "rho_max"]

    def units(self):
        mass = "kg" if getattr(self, "_dim", 2) == 3 else "kg/m"
        return ["-", "-", "-", mass, "m/s", "-", "kg/m^3", "kg/m^3"]

    def setup(self, sim):
        self._dim = int(sim.ctx.dim)
        self._c0 = float(sim.ctx.c0)

    def sample(self, sim):
        s = sim.state
        nf, nw, npad, m, vmax, rmin, rmax = _monitor(s.vel, s.rho, s.mass, s.kind)
        return (float(nf), float(nw), float(npad), float(m), float(vmax), float(vmax) / self._c0,
                float(rmin), float(rmax))


@hookimpl
def sphframe_register(registry):
    for cls in (Overtopping, WallForce, Monitor):
        registry.register(cls)
