"""A third-party plugin package: it adds Lucy's (1977) quartic kernel to sphframe.

Installed with ``pip install ./tests/sphframe_demo_plugin``; sphframe finds it through the
``sphframe`` entry-point group, exactly like its own built-in plugins.
"""
import math
from typing import Literal

from numba import njit

from sphframe import Kernel, PluginConfig, hookimpl


class LucyConfig(PluginConfig):
    type: Literal["lucy"] = "lucy"


class Lucy(Kernel):
    """Lucy's quartic kernel, support 2h: f(q) = (1 + 3q/2)(1 - q/2)^3."""

    type_name = "lucy"
    Config = LucyConfig

    def sigma(self, dim):
        return {2: 5.0 / (4.0 * math.pi), 3: 105.0 / (128.0 * math.pi)}[dim]

    def shape_functions(self):
        @njit(inline="always")
        def f(q):
            t = 1.0 - 0.5 * q
            return (1.0 + 1.5 * q) * t * t * t

        @njit(inline="always")
        def df(q):
            t = 1.0 - 0.5 * q
            return -3.0 * q * t * t

        return f, df


@hookimpl
def sphframe_register(registry):
    registry.register(Lucy)
