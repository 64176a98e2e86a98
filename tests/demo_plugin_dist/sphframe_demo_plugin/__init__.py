"""A third-party plugin package: it adds Lucy's (1977) quartic kernel and a uniform body force term
to sphframe.

Installed with ``pip install -e tests/demo_plugin_dist``; sphframe finds it through the ``sphframe``
entry-point group (its pyproject.toml: ``[project.entry-points.sphframe] lucy =
"sphframe_demo_plugin"``, the value is this module), exactly like its own built-in plugins.  The
module's ``sphframe_register`` hook registers both classes; docs/plugins.md walks through it.
"""
import math
from typing import Literal

from numba import njit
from pydantic import Field

from sphframe import Kernel, PluginConfig, Term, TermFunctions, hookimpl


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


class BodyForceConfig(PluginConfig):
    type: Literal["body_force"] = "body_force"
    acceleration: list[float] = Field(min_length=2, max_length=3, description="uniform acceleration "
                                      "of the fluid (m/s^2), one component per dimension; added to "
                                      "gravity's")


class BodyForce(Term):
    """A uniform body force on the fluid (a pressure gradient driving a channel flow, a tank's
    acceleration): dv/dt += a for every fluid particle."""

    type_name = "body_force"
    Config = BodyForceConfig
    rates = ("momentum",)  # contributed through finish alone: no pair function

    def build(self, ctx, env):
        a = self.config.acceleration
        if len(a) != ctx.dim:
            raise ValueError(f"acceleration has {len(a)} components; the run is {ctx.dim}D")
        BX, BY = float(a[0]), float(a[1])
        BZ = float(a[2]) if ctx.dim == 3 else 0.0

        @njit(inline="always")
        def finish(i, drho, ax, ay, az, ux, uy, uz, P, fields):
            return 0.0, BX, BY, BZ, 0.0, 0.0, 0.0

        return TermFunctions(finish=finish)


@hookimpl
def sphframe_register(registry):
    registry.register(Lucy)
    registry.register(BodyForce)
