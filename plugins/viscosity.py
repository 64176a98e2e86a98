"""Viscosity models: artificial (Monaghan 1992), laminar (Morris et al. 1997), laminar + SPS
(Gotoh et al. 2001; Dalrymple & Rogers 2006) -- the last is the paper's choice."""
from __future__ import annotations

import math
from typing import Literal

from numba import njit
from pydantic import Field

from sphframe.interfaces import PluginConfig, Viscosity
from sphframe.registry import hookimpl


class ArtificialConfig(PluginConfig):
    type: Literal["artificial"] = "artificial"
    alpha: float = Field(0.1, ge=0.0, le=2.0, description="Monaghan's alpha (dimensionless); 0.08-0.3 in SPHysics")


class Artificial(Viscosity):
    """Artificial viscosity of Monaghan (1992): Pi_ab = -alpha c_ab mu_ab / rho_ab for approaching pairs."""

    type_name = "artificial"
    Config = ArtificialConfig

    def build(self, ctx):
        alpha = self.config.alpha
        h = ctx.h
        eta2 = ctx.eta2

        @njit(inline="always")
        def pair(a, b, rx, ry, rz, vx, vy, vz, r2, rho_a, rho_b, c_a, c_b, m_b, gx, gy, gz, tau):
            vr = vx * rx + vy * ry + vz * rz
            if vr >= 0.0:
                return 0.0, 0.0, 0.0
            mu = h * vr / (r2 + eta2)
            pi_ab = -alpha * 0.5 * (c_a + c_b) * mu / (0.5 * (rho_a + rho_b))
            s = -m_b * pi_ab
            return s * gx, s * gy, s * gz

        return pair


class LaminarConfig(PluginConfig):
    type: Literal["laminar"] = "laminar"
    nu: float = Field(1.0e-6, ge=0.0, description="kinematic viscosity (m^2/s); water 1e-6")


def _laminar_pair(nu, eta2):
    four_nu = 4.0 * nu

    @njit(inline="always")
    def lam(rx, ry, rz, vx, vy, vz, r2, rho_a, rho_b, m_b, gx, gy, gz):
        rg = rx * gx + ry * gy + rz * gz
        s = m_b * four_nu * rg / ((rho_a + rho_b) * (r2 + eta2))
        return s * vx, s * vy, s * vz

    return lam


class Laminar(Viscosity):
    """Laminar viscosity in the form of Morris et al. (1997)."""

    type_name = "laminar"
    Config = LaminarConfig

    def build(self, ctx):
        lam = _laminar_pair(self.config.nu, ctx.eta2)

        @njit(inline="always")
        def pair(a, b, rx, ry, rz, vx, vy, vz, r2, rho_a, rho_b, c_a, c_b, m_b, gx, gy, gz, tau):
            return lam(rx, ry, rz, vx, vy, vz, r2, rho_a, rho_b, m_b, gx, gy, gz)

        return pair

    def viscous_dt(self, ctx):
        return 0.125 * ctx.h**2 / self.config.nu if self.config.nu > 0 else math.inf


class SPSConfig(PluginConfig):
    type: Literal["sps"] = "sps"
    nu: float = Field(1.0e-6, ge=0.0, description="laminar kinematic viscosity (m^2/s)")
    cs: float = Field(0.12, gt=0.0, lt=1.0, description="Smagorinsky constant Cs (dimensionless)")
    ci: float = Field(0.0066, ge=0.0, lt=1.0, description="isotropic (Yoshizawa) constant CI (dimensionless)")
    filter_length: float | None = Field(
        None, gt=0.0, description="filter width Delta (m); default sqrt(dim)*dx/2 as in SPHysics")
    lagged_stress: bool = Field(
        True, description="compute the velocity gradient in the force pass and use the stress of the "
        "previous force evaluation (one neighbour pass, as DualSPHysics does); false: an extra pass "
        "so the stress belongs to the current state (about 1.8x the cost)")


class SPS(Viscosity):
    """Laminar viscosity plus the Sub-Particle-Scale (Smagorinsky) turbulence stress of
    Gotoh et al. (2001) / Dalrymple & Rogers (2006)."""

    type_name = "sps"
    Config = SPSConfig
    needs_velocity_gradient = True

    def _delta(self, ctx):
        return self.config.filter_length or math.sqrt(ctx.dim) * ctx.dx / 2.0

    def build(self, ctx):
        lam = _laminar_pair(self.config.nu, ctx.eta2)
        dim3 = ctx.dim == 3

        @njit(inline="always")
        def pair(a, b, rx, ry, rz, vx, vy, vz, r2, rho_a, rho_b, c_a, c_b, m_b, gx, gy, gz, tau):
            lx, ly, lz = lam(rx, ry, rz, vx, vy, vz, r2, rho_a, rho_b, m_b, gx, gy, gz)
            # tau holds stress / rho^2 (the engine divides once per particle)
            if dim3:
                sxx = tau[0, a] + tau[0, b]
                sxy = tau[1, a] + tau[1, b]
                sxz = tau[2, a] + tau[2, b]
                syy = tau[3, a] + tau[3, b]
                syz = tau[4, a] + tau[4, b]
                szz = tau[5, a] + tau[5, b]
                return (lx + m_b * (sxx * gx + sxy * gy + sxz * gz),
                        ly + m_b * (sxy * gx + syy * gy + syz * gz),
                        lz + m_b * (sxz * gx + syz * gy + szz * gz))
            sxx = tau[0, a] + tau[0, b]
            sxy = tau[1, a] + tau[1, b]
            syy = tau[2, a] + tau[2, b]
            return lx + m_b * (sxx * gx + sxy * gy), ly + m_b * (sxy * gx + syy * gy), lz

        return pair

    def build_stress(self, ctx):
        delta = self._delta(ctx)
        cs2d2 = (self.config.cs * delta) ** 2
        ci23d2 = 2.0 / 3.0 * self.config.ci * delta * delta

        @njit(inline="always")
        def stress(g00, g01, g02, g10, g11, g12, g20, g21, g22, rho):
            # strain rate S_ij = (dv_i/dx_j + dv_j/dx_i)/2
            sxx = g00
            syy = g11
            szz = g22
            sxy = 0.5 * (g01 + g10)
            sxz = 0.5 * (g02 + g20)
            syz = 0.5 * (g12 + g21)
            s2 = 2.0 * (sxx * sxx + syy * syy + szz * szz) + 4.0 * (sxy * sxy + sxz * sxz + syz * syz)
            smag = math.sqrt(s2)  # |S| = sqrt(2 S_ij S_ij)
            nut = cs2d2 * smag
            div3 = (sxx + syy + szz) / 3.0
            iso = ci23d2 * s2
            txx = rho * (2.0 * nut * (sxx - div3) - iso)
            tyy = rho * (2.0 * nut * (syy - div3) - iso)
            tzz = rho * (2.0 * nut * (szz - div3) - iso)
            return txx, rho * 2.0 * nut * sxy, rho * 2.0 * nut * sxz, tyy, rho * 2.0 * nut * syz, tzz

        return stress

    def viscous_dt(self, ctx):
        return 0.125 * ctx.h**2 / self.config.nu if self.config.nu > 0 else math.inf


@hookimpl
def sphframe_register(registry):
    for cls in (Artificial, Laminar, SPS):
        registry.register(cls)
