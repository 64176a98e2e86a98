"""Built-in equation terms: delta-SPH density diffusion, XSPH, Monaghan's (2000) tensile correction,
a damping zone (sponge), particle shifting and the kernel gradient correction.

All are ordinary ``term`` plugins (sphframe.interfaces.Term), composed into the pair loop by the
engine exactly as a third-party term would be.  The experiment fields ``density_diffusion: delta``
and ``xsph_epsilon: e`` are shorthands for ``terms: [{type: density_diffusion, delta: ...}]`` and
``terms: [{type: xsph, epsilon: ...}]``; the tensile correction (``{type: tensile_correction}``) and the
sponge (``{type: sponge, x_start, length, strength}``) are only listed under ``terms:``.
"""
from __future__ import annotations

import math
from typing import Literal

import numpy as np
from numba import njit
from pydantic import Field, model_validator

from sphframe.interfaces import FieldSpec, PluginConfig, PrePass, Term, TermFunctions
from sphframe.registry import hookimpl


class DensityDiffusionConfig(PluginConfig):
    type: Literal["density_diffusion"] = "density_diffusion"
    delta: float = Field(0.1, gt=0.0, le=1.0, description="diffusion coefficient delta (-); 0.1 usual")


class DensityDiffusion(Term):
    """delta-SPH density diffusion (Molteni & Colagrossi 2009) with the hydrostatic part removed
    (Fourtakas et al. 2019): drho_a/dt += 2 delta h c0 sum_b V_b (rho_a - rho_b + rho0 g z_ab / c0^2)
    F_ab r_ab^2 / (r_ab^2 + eta^2), over fluid pairs."""

    type_name = "density_diffusion"
    Config = DensityDiffusionConfig
    rates = ("continuity",)
    pairs = "fluid"

    def build(self, ctx, env):
        THREE = ctx.dim == 3
        C = 2.0 * self.config.delta * ctx.h * ctx.c0  # 2 delta h c0 of the Brookshaw Laplacian
        HYD = ctx.rho0 * ctx.g / ctx.c0**2  # hydrostatic density gradient rho0 g / c0^2 (kg/m^4)
        ETA2 = ctx.eta2

        @njit(inline="always")
        def continuity(i, j, rx, ry, rz, r2, r, F, vx, vy, vz, rho_i, rho_j, m_j, P, fields):
            rv = rz if THREE else ry  # the vertical offset
            return C * P.vol[j] * (rho_i - rho_j + HYD * rv) * F * r2 / (r2 + ETA2)

        return TermFunctions(continuity=continuity)


class XSPHConfig(PluginConfig):
    type: Literal["xsph"] = "xsph"
    epsilon: float = Field(0.5, gt=0.0, le=1.0, description="XSPH coefficient epsilon (-)")


class XSPH(Term):
    """XSPH velocity correction (Monaghan 1989): particles move with v_a + epsilon sum_b
    m_b / rho_ab (v_b - v_a) W_ab, rho_ab = (rho_a + rho_b)/2, over fluid pairs."""

    type_name = "xsph"
    Config = XSPHConfig
    rates = ("position",)
    pairs = "fluid"

    def build(self, ctx, env):
        EPS = self.config.epsilon
        w = env.w

        @njit(inline="always")
        def position(i, j, rx, ry, rz, r2, r, F, vx, vy, vz, rho_i, rho_j, m_j, P, fields):
            fw = m_j * w(r) / (0.5 * (rho_i + rho_j))
            return -(fw * vx), -(fw * vy), -(fw * vz)

        @njit(inline="always")
        def finish(i, drho, ax, ay, az, ux, uy, uz, P, fields):
            return 0.0, 0.0, 0.0, 0.0, EPS * ux, EPS * uy, EPS * uz

        return TermFunctions(position=position, finish=finish)


class SpongeConfig(PluginConfig):
    type: Literal["sponge"] = "sponge"
    x_start: float = Field(description="where the damping zone begins (m): no damping for x below it")
    length: float = Field(gt=0.0, description="length L of the ramp of the damping coefficient (m), "
                          "from x_start in the damping direction; beyond it the coefficient stays at "
                          "strength (so the fluid at the end wall is damped fully); about 1-2 wavelengths")
    strength: float = Field(10.0, gt=0.0, description="largest damping coefficient k_max (1/s): "
                            "dv/dt += -k(x) v; DualSPHysics' damping zone uses 10 1/s")
    power: float = Field(2.0, ge=1.0, le=8.0, description="profile exponent p (-): k(x) = k_max s^p, "
                         "s = (x - x_start)/L clipped to [0, 1]; 2 = quadratic (DualSPHysics'), 3 = cubic")
    direction: Literal[1, -1] = Field(1, description="+1: the zone lies at x >= x_start (the far end of a "
                                      "flume whose paddle is at its left); -1: at x <= x_start")
    vertical: bool = Field(True, description="damp the vertical velocity as well as the horizontal one")

    @model_validator(mode="after")
    def _stable(self):
        if self.strength > 1e4:
            raise ValueError(f"strength = {self.strength:g} 1/s: above 1e4 1/s the explicit rate "
                             f"-k v needs dt < 2/k; use at most 1e4 (DualSPHysics' default is 10)")
        return self


def sponge_coefficient(x, x_start, length, strength, power=2.0, direction=1):
    """The sponge's damping coefficient k(x) (1/s) for positions x (m), as the compiled term computes it
    (numpy; for tests and plots)."""
    s = np.clip((np.asarray(x, float) - x_start) * direction / length, 0.0, 1.0)
    return strength * s**power


class Sponge(Term):
    """A passive damping zone (sponge layer): the momentum rate of a fluid particle gains -k(x) v,
    with k(x) = k_max s^p, s = (x - x_start)/L clipped to [0, 1] (s = (x_start - x)/L for direction
    -1), so waves entering the zone lose their energy before they reach the end wall and come back.
    Over one step this is v <- v (1 - dt k(x)) to first order (DualSPHysics' damping zone
    multiplies the velocity by that factor after each step; here it is a rate of the integrator)."""

    type_name = "sponge"
    Config = SpongeConfig
    rates = ("momentum",)  # through finish alone: no pair function

    def build(self, ctx, env):
        c = self.config
        X0, INV_L, K, P_EXP, SIGN = float(c.x_start), 1.0 / c.length, float(c.strength), float(c.power), \
            float(c.direction)
        SQUARE = P_EXP == 2.0
        VERT = bool(c.vertical)
        THREE = ctx.dim == 3
        VROW = 2 if THREE else 1  # the vertical component's row

        @njit(inline="always")
        def finish(i, drho, ax, ay, az, ux, uy, uz, P, fields):
            s = (P.pos[0, i] - X0) * SIGN * INV_L
            if s <= 0.0:
                return 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
            if s > 1.0:
                s = 1.0
            k = K * s * s if SQUARE else K * s**P_EXP
            fx = -k * P.vel[0, i]
            fy = 0.0
            fz = 0.0
            if THREE:
                fy = -k * P.vel[1, i]
                if VERT:
                    fz = -k * P.vel[VROW, i]
            elif VERT:
                fy = -k * P.vel[VROW, i]
            return 0.0, fx, fy, fz, 0.0, 0.0, 0.0

        return TermFunctions(finish=finish)


class TensileCorrectionConfig(PluginConfig):
    type: Literal["tensile_correction"] = "tensile_correction"
    eps_neg: float = Field(0.2, ge=0.0, le=10.0, description="coefficient epsilon of the artificial stress "
                           "R_a = epsilon |p_a| / rho_a^2 where p_a < 0 (-); Monaghan (2000) and SPHysics 0.2")
    eps_pos: float = Field(0.01, ge=0.0, le=10.0, description="coefficient epsilon of R_a = epsilon p_a / "
                           "rho_a^2 where p_a > 0 (-); SPHysics 0.01 (Monaghan 2000: 0 for gases)")
    exponent: int = Field(4, ge=1, le=8, description="n of f_ab^n, f_ab = W(r_ab) / W(reference) (-); "
                          "Monaghan (2000) and SPHysics 4")
    reference: float = Field(1.0, gt=0.0, le=2.0, description="distance at which f_ab = 1, in initial "
                             "particle spacings dx (-); 1 = Monaghan's (2000) initial spacing; SPHysics' "
                             "cubic spline uses q = 1/1.5, i.e. h/(1.5 dx) = 0.867 at h = 1.30 dx")


class TensileCorrection(Term):
    """Monaghan's (2000, JCP 159, 290-311) artificial stress against the tensile instability:
    dv_a/dt += -sum_b m_b (R_a + R_b) f_ab^n grad_a W_ab, f_ab = W(r_ab) / W(reference dx),
    R_a = eps_neg |p_a| / rho_a^2 if p_a < 0, else eps_pos p_a / rho_a^2 (p_a = 0 gives 0).

    What is matched in SPHysics 2D v2.2 (celij_BC_*_2D.f, getdata_2D.f): the same R (0.01 p/rho^2
    for p > 0, 0.2 |p|/rho^2 otherwise) added to the pressure term p_a/rho_a^2 + p_b/rho_b^2 with
    f_ab = (W_ab / W(Delta p))^4, the power taken as (f^2)^2 (here by squaring, so n = 4 is that
    product).  Two differences: SPHysics adds R f^n inside the pressure term's sum, this term adds
    its own pair contribution to the running sums (equal up to rounding); and SPHysics fixes
    Delta p per kernel as q = r/h (cubic spline q = 1/1.5, Wendland 0.5, Gaussian sqrt(0.5)) and
    switches the correction on only with the cubic spline and Gaussian kernels, while here
    Delta p = ``reference`` x dx (1 by default, Monaghan's choice of the initial spacing) and any
    kernel may be used.  W(reference dx) is computed once at build (a frozen constant).

    Pairs: fluid-fluid only.  With repulsive walls (the paper's) wall particles have no pressure of
    their own and act through the wall force, and SPHysics' Monaghan-wall loops leave them out too.
    With dynamic walls SPHysics (Dalrymple walls) also applies it to fluid-wall pairs; here it does
    not: the correction is against fluid particles pairing, and the walls' pressure already repels
    fluid, so no fluid-wall pair is corrected whatever the boundary (a fluid particle next to a wall
    is still corrected by its fluid neighbours)."""

    type_name = "tensile_correction"
    Config = TensileCorrectionConfig
    rates = ("momentum",)
    pairs = "fluid"

    def build(self, ctx, env):
        THREE = ctx.dim == 3
        w = env.w
        w_ref = float(w(self.config.reference * ctx.dx))
        if not w_ref > 0.0:
            raise ValueError(f"reference = {self.config.reference} dx lies outside the kernel support "
                             f"({ctx.support / ctx.dx:.3g} dx): W there is 0; use a smaller reference")
        INV_WREF = 1.0 / w_ref
        EPS_NEG, EPS_POS, N = float(self.config.eps_neg), float(self.config.eps_pos), int(self.config.exponent)

        @njit(inline="always")
        def stress(p, rho):  # R = eps p / rho^2, eps by the sign of p
            if p > 0.0:
                return EPS_POS * (p / (rho * rho))
            return EPS_NEG * (-p / (rho * rho))

        @njit(inline="always")
        def power(f):  # f^N by squaring: N = 4 is (f^2)^2, as SPHysics
            out = 1.0
            base = f
            k = N
            while k > 0:
                if k & 1:
                    out *= base
                base *= base
                k >>= 1
            return out

        @njit(inline="always")
        def momentum(i, j, rx, ry, rz, r2, r, F, vx, vy, vz, rho_i, rho_j, m_j, P, fields):
            c = m_j * (stress(P.press[i], rho_i) + stress(P.press[j], rho_j)) * power(w(r) * INV_WREF) * F
            if THREE:
                return -(c * rx), -(c * ry), -(c * rz)
            return -(c * rx), -(c * ry), 0.0

        return TermFunctions(momentum=momentum)


class ShiftingConfig(PluginConfig):
    type: Literal["shifting"] = "shifting"
    coefficient: float = Field(2.0, gt=0.0, le=10.0, description="A of the shifting velocity -A h |v_a| "
                               "grad C_a (-); DualSPHysics' ShiftCoef is -2 (its sign convention)")
    surface_divergence: float | None = Field(
        None, ge=0.0, le=3.0, description="a particle whose position divergence div r_a is below this "
        "value is at the free surface and is not shifted (-); default 1.9 in 2D (the top two layers: "
        "DualSPHysics' 1.5 lets the second push into the first, docs/irregular.md), 2.75 in 3D "
        "(DualSPHysics' ShiftTFS); a full kernel gives 2 and 3; 0 shifts every particle")


class Shifting(Term):
    """Particle shifting (Lind et al. 2012, J. Comput. Phys. 231, 1499; in the velocity-scaled form of
    Skillen et al. 2013 that DualSPHysics uses): the advection velocity of a fluid particle gains
    -A h |v_a| grad C_a, with C_a = sum_b V_b W_ab over fluid and wall neighbours, so particles drift
    from crowded to sparse places and the particle distribution stays regular instead of following
    the flow's strain into lines and clumps.  Only positions move (no correction of the fields).  A
    particle at the free surface, where the kernel is truncated and grad C points into the fluid, is
    not shifted: there div r_a = -sum_b V_b r_ab . grad_a W_ab is below ``surface_divergence``.

    The term's continuity slot carries div r_a through the pair loop and its finish returns 0 for it:
    it adds nothing to the density rate."""

    type_name = "shifting"
    Config = ShiftingConfig
    rates = ("continuity", "position")  # continuity: the slot that carries div r (adds 0)
    pairs = "all"

    def build(self, ctx, env):
        THREE = ctx.dim == 3
        K = -float(self.config.coefficient) * ctx.h
        TFS = self.config.surface_divergence
        TFS = float(TFS if TFS is not None else (2.75 if THREE else 1.9))

        @njit(inline="always")
        def continuity(i, j, rx, ry, rz, r2, r, F, vx, vy, vz, rho_i, rho_j, m_j, P, fields):
            return -P.vol[j] * F * r2  # div r

        @njit(inline="always")
        def position(i, j, rx, ry, rz, r2, r, F, vx, vy, vz, rho_i, rho_j, m_j, P, fields):
            c = P.vol[j] * F  # grad C
            return c * rx, c * ry, c * rz

        @njit(inline="always")
        def finish(i, div_r, ax, ay, az, gx, gy, gz, P, fields):
            if div_r < TFS:
                return 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
            if THREE:
                speed = math.sqrt(P.vel[0, i] ** 2 + P.vel[1, i] ** 2 + P.vel[2, i] ** 2)
                return 0.0, 0.0, 0.0, 0.0, K * speed * gx, K * speed * gy, K * speed * gz
            speed = math.sqrt(P.vel[0, i] ** 2 + P.vel[1, i] ** 2)
            return 0.0, 0.0, 0.0, 0.0, K * speed * gx, K * speed * gy, 0.0

        return TermFunctions(continuity=continuity, position=position, finish=finish)


@njit(inline="always")
def sym2_inverse(m00, m01, m11):
    """(det, L00, L01, L11) of the symmetric 2x2 matrix [[m00, m01], [m01, m11]]; L = its inverse."""
    det = m00 * m11 - m01 * m01
    if det == 0.0:
        return det, 0.0, 0.0, 0.0
    return det, m11 / det, -m01 / det, m00 / det  # divisions: the irregular-flume runs' exact arithmetic


@njit(inline="always")
def sym3_inverse(m00, m01, m11, m02, m12, m22):
    """(det, L00, L01, L11, L02, L12, L22) of the symmetric 3x3 matrix with those entries (cofactors)."""
    c00, c01, c02 = m11 * m22 - m12 * m12, m02 * m12 - m01 * m22, m01 * m12 - m02 * m11
    det = m00 * c00 + m01 * c01 + m02 * c02
    inv = 1.0 / det if det != 0.0 else 0.0
    return (det, c00 * inv, c01 * inv, (m00 * m22 - m02 * m02) * inv, c02 * inv,
            (m01 * m02 - m00 * m12) * inv, (m00 * m11 - m01 * m01) * inv)


class KernelCorrectionConfig(PluginConfig):
    type: Literal["kernel_correction"] = "kernel_correction"
    surface_divergence: float | None = Field(
        None, ge=0.0, le=3.0, description="a fluid particle whose position divergence div r_a = trace "
        "M_a is below this value is at the free surface and keeps the uncorrected gradient (-); default "
        "1.5 in 2D, 2.25 in 3D (a full kernel gives 2 and 3)")
    walls: bool = Field(True, description="count wall and paddle particles in M_a and correct the "
                        "fluid-wall pressure pairs: true with dynamic boundaries (their particles carry "
                        "pressure), false with repulsive walls (their force is not a kernel gradient)")


class KernelCorrection(Term):
    """Kernel gradient correction of the pressure force (Bonet & Lok 1999, Comput. Methods Appl.
    Mech. Eng. 180, 97; the renormalisation SPHysics offers as its kernel correction): the gradient
    grad_a W_ab in the pressure term becomes L_ab grad_a W_ab, L_ab = (L_a + L_b)/2, L_a = M_a^-1 with
    M_a = sum_b V_b (r_b - r_a) (x) grad_a W_ab, so that the corrected gradient of a linear field is
    exact on a disordered (or sheared) particle set; the symmetric L_ab keeps the force antisymmetric,
    so momentum is conserved.  A pre-pass stores L_a - I (symmetric: 3 components in 2D, 6 in 3D; 0
    for walls and for particles at the free surface, where M_a is truncated); the pair function adds
    -m_b (p_a/rho_a^2 + p_b/rho_b^2) (L_ab - I) grad_a W_ab to the engine's uncorrected pressure term."""

    type_name = "kernel_correction"
    Config = KernelCorrectionConfig
    rates = ("momentum",)

    @property
    def pairs(self):
        return "all" if self.config.walls else "fluid"

    def fields(self, dim):
        return (FieldSpec("kernel_correction", 6 if dim == 3 else 3, save=False),)

    def build(self, ctx, env):
        THREE = ctx.dim == 3
        TFS = self.config.surface_divergence
        TFS = float(TFS if TFS is not None else (2.25 if THREE else 1.5))
        R = env.rows["kernel_correction"]

        @njit(inline="always")
        def pre_pair(acc, i, j, rx, ry, rz, r2, r, F, vx, vy, vz, rho_i, rho_j, m_j, P, fields):
            c = -P.vol[j] * F  # M = -sum V F r (x) r
            return (acc[0] + c * rx * rx, acc[1] + c * rx * ry, acc[2] + c * ry * ry,
                    acc[3] + c * rx * rz, acc[4] + c * ry * rz, acc[5] + c * rz * rz)

        @njit(inline="always")
        def pre_store(i, acc, P, fields):  # L - I in rows (00, 01, 11[, 02, 12, 22]); 0 = not corrected
            m00, m01, m11, m02, m12, m22 = acc
            if THREE:
                det, l00, l01, l11, l02, l12, l22 = sym3_inverse(m00, m01, m11, m02, m12, m22)
                keep = m00 + m11 + m22 >= TFS and det > 1e-3
                fields[R + 3, i] = l02 if keep else 0.0
                fields[R + 4, i] = l12 if keep else 0.0
                fields[R + 5, i] = l22 - 1.0 if keep else 0.0
            else:
                det, l00, l01, l11 = sym2_inverse(m00, m01, m11)
                keep = m00 + m11 >= TFS and det > 1e-3
            fields[R, i] = l00 - 1.0 if keep else 0.0
            fields[R + 1, i] = l01 if keep else 0.0
            fields[R + 2, i] = l11 - 1.0 if keep else 0.0

        @njit(inline="always")
        def momentum(i, j, rx, ry, rz, r2, r, F, vx, vy, vz, rho_i, rho_j, m_j, P, fields):
            c = -0.5 * m_j * (P.press[i] / (rho_i * rho_i) + P.press[j] / (rho_j * rho_j)) * F
            a00 = fields[R, i] + fields[R, j]
            a01 = fields[R + 1, i] + fields[R + 1, j]
            a11 = fields[R + 2, i] + fields[R + 2, j]
            if THREE:
                a02 = fields[R + 3, i] + fields[R + 3, j]
                a12 = fields[R + 4, i] + fields[R + 4, j]
                a22 = fields[R + 5, i] + fields[R + 5, j]
                return (c * (a00 * rx + a01 * ry + a02 * rz), c * (a01 * rx + a11 * ry + a12 * rz),
                        c * (a02 * rx + a12 * ry + a22 * rz))
            return c * (a00 * rx + a01 * ry), c * (a01 * rx + a11 * ry), 0.0

        return TermFunctions(momentum=momentum, prepass=PrePass(init=(0.0,) * 6, pair=pre_pair, store=pre_store))


@hookimpl
def sphframe_register(registry):
    for cls in (DensityDiffusion, XSPH, TensileCorrection, Sponge, Shifting, KernelCorrection):
        registry.register(cls)
