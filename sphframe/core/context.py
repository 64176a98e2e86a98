"""Constants every plugin may freeze into its compiled code."""
from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass(frozen=True)
class BuildContext:
    dim: int
    dx: float  # initial particle spacing (m)
    h: float  # smoothing length (m)
    rho0: float  # reference density (kg/m^3)
    c0: float  # artificial speed of sound at rho0 (m/s)
    gamma: float  # Tait exponent
    gravity: tuple[float, float, float]  # (m/s^2), z component 0 in 2D
    still_water_level: float  # vertical coordinate of the still-water surface (m)
    depth: float  # reference water depth h_SWL (m)
    support: float  # kernel support radius (m)

    @property
    def B(self) -> float:
        """Tait stiffness B = c0^2 rho0 / gamma (Pa)."""
        return self.c0**2 * self.rho0 / self.gamma

    @property
    def g(self) -> float:
        return math.sqrt(sum(c * c for c in self.gravity))

    @property
    def eta2(self) -> float:
        """Regularisation 0.01 h^2 of the 1/r^2 terms (m^2)."""
        return 0.01 * self.h * self.h
