"""Smoothing kernels: quadratic (Johnson et al. 1996, the paper's), cubic spline, Wendland C2."""
from __future__ import annotations

import math
from typing import Literal

from numba import njit

from sphframe.interfaces import Kernel, PluginConfig
from sphframe.registry import hookimpl


class QuadraticConfig(PluginConfig):
    type: Literal["quadratic"] = "quadratic"


class Quadratic(Kernel):
    """Quadratic kernel of Johnson et al. (1996): f(q) = q^2/4 - q + 1 on [0, 2]; no inflection point."""

    type_name = "quadratic"
    Config = QuadraticConfig

    def sigma(self, dim):
        return {1: 0.5, 2: 3.0 / (2.0 * math.pi), 3: 15.0 / (16.0 * math.pi)}[dim]

    def shape_functions(self):
        @njit(inline="always")
        def f(q):
            return 0.25 * q * q - q + 1.0

        @njit(inline="always")
        def df(q):
            return 0.5 * q - 1.0

        return f, df


class CubicSplineConfig(PluginConfig):
    type: Literal["cubic_spline"] = "cubic_spline"


class CubicSpline(Kernel):
    """Cubic B-spline of Monaghan & Lattanzio (1985), support 2h."""

    type_name = "cubic_spline"
    Config = CubicSplineConfig

    def sigma(self, dim):
        return {1: 2.0 / 3.0, 2: 10.0 / (7.0 * math.pi), 3: 1.0 / math.pi}[dim]

    def shape_functions(self):
        @njit(inline="always")
        def f(q):
            if q < 1.0:
                return 1.0 - 1.5 * q * q + 0.75 * q * q * q
            t = 2.0 - q
            return 0.25 * t * t * t

        @njit(inline="always")
        def df(q):
            if q < 1.0:
                return -3.0 * q + 2.25 * q * q
            t = 2.0 - q
            return -0.75 * t * t

        return f, df


class WendlandC2Config(PluginConfig):
    type: Literal["wendland_c2"] = "wendland_c2"


class WendlandC2(Kernel):
    """Wendland C2 kernel (Wendland 1995), support 2h: f(q) = (1 - q/2)^4 (2q + 1)."""

    type_name = "wendland_c2"
    Config = WendlandC2Config

    def sigma(self, dim):
        if dim == 1:
            raise ValueError("Wendland C2 is defined here for 2D and 3D only")
        return {2: 7.0 / (4.0 * math.pi), 3: 21.0 / (16.0 * math.pi)}[dim]

    def shape_functions(self):
        @njit(inline="always")
        def f(q):
            t = 1.0 - 0.5 * q
            t2 = t * t
            return t2 * t2 * (2.0 * q + 1.0)

        @njit(inline="always")
        def df(q):
            t = 1.0 - 0.5 * q
            return -5.0 * q * t * t * t

        return f, df


@hookimpl
def sphframe_register(registry):
    for cls in (Quadratic, CubicSpline, WendlandC2):
        registry.register(cls)
