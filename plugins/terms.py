"""Built-in equation terms: delta-SPH density diffusion and XSPH.

Both are ordinary ``term`` plugins (sphframe.interfaces.Term), composed into the pair loop by the
engine exactly as a third-party term would be.  The experiment fields ``density_diffusion: delta``
and ``xsph_epsilon: e`` are shorthands for ``terms: [{type: density_diffusion, delta: ...}]`` and
``terms: [{type: xsph, epsilon: ...}]``.
"""
from __future__ import annotations

from typing import Literal

from numba import njit
from pydantic import Field

from sphframe.interfaces import PluginConfig, Term, TermFunctions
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


@hookimpl
def sphframe_register(registry):
    for cls in (DensityDiffusion, XSPH):
        registry.register(cls)
