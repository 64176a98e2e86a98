"""Wavemakers: piston, flap (hinged at or below the bed) and the paper's flexible paddle.

Every paddle is a vertical face at ``x`` (m) from the bed to ``top`` with the water on its +x side.
Its motion is a regular oscillation of period T, ramped up smoothly over ``ramp_periods`` periods
with the half-cosine r(t) = (1 - cos(pi t / T_r)) / 2 for t < T_r = ramp_periods T (r = 1 after), so
that the paddle starts at rest at its rest position; t counts from ``start_time`` (the paddle rests
before it, e.g. while a relaxation phase settles the water).  The displacement amplitude at the still-water
level, A = S/2 (S the stroke), is either given (``stroke`` or ``amplitude``) or computed from a target
wave ``height`` H by Biesel's linear transfer function of the paddle type (sphframe.analysis.linear):

* ``piston``: every particle moves by X(t) = r(t) [A sin wt + a2 sin 2wt]; a2 = 0, or Madsen's (1971)
  second-order amplitude with ``second_order: true``; H/S = 2 (cosh 2kh - 1)/(sinh 2kh + 2kh).
* ``flap``: the face rotates about a hinge ``hinge_below_bed`` = l (m) below the bed, by the angle
  theta(t) = asin(r(t) A sin wt / (h + l)), so the particle at the still-water level moves horizontally
  by exactly r A sin wt; the normals rotate with the face.  H/S from the piston-flap formula
  (l = 0: the bed-hinged flap).
* ``flexible`` (the paper's paddle, Didier & Neves 2010): each particle moves horizontally with the
  linear-theory orbital-velocity profile, displacement X(z) r(t) sin wt with
  X(z) = A cosh(k z_b) / cosh(kh), z_b the height above the bed (X = A above the still-water level);
  the face bends and its normals follow the local slope.  Biesel's integral over this profile gives
  H/S = tanh kh (no evanescent modes: the paddle imposes the progressive wave's own velocity field).

Velocities are the exact time derivatives of the positions (ramp included), so the paddle's wall
force sees the true paddle velocity.
"""
from __future__ import annotations

import abc
import math
from dataclasses import asdict, dataclass
from typing import Literal

import numpy as np
from numba import njit
from pydantic import Field, model_validator

from sphframe.analysis import linear
from sphframe.config import ExperimentError
from sphframe.interfaces import PluginConfig, Wavemaker
from sphframe.registry import hookimpl


class PaddleConfig(PluginConfig):
    """Base of the paddles' configuration (public: a third-party paddle inherits it with its
    ``type`` field, and its plugin class inherits :class:`Paddle`)."""

    x: float = Field(0.0, description="horizontal position of the paddle face at rest (m); the water is "
                     "on its +x side")
    depth: float | None = Field(None, gt=0.0, description="still-water depth at the paddle (m); the "
                                "paddle's foot is at still_water_level - depth. Default: the experiment's "
                                "reference depth (the deepest water of the scene, i.e. the depth at the "
                                "paddle of a flume)")
    period: float = Field(gt=0.0, description="wave period T (s)")
    height: float | None = Field(None, gt=0.0, description="target wave height H (m), crest to trough; "
                                 "the stroke follows from the linear (Biesel) transfer function. Give "
                                 "exactly one of height, stroke, amplitude")
    stroke: float | None = Field(None, gt=0.0, description="full paddle stroke S at the still-water level "
                                 "(m): the paddle moves between -S/2 and +S/2")
    amplitude: float | None = Field(None, gt=0.0, description="displacement amplitude S/2 at the still-water "
                                    "level (m), e.g. 0.624 m for the paper's case 3.1 piston")
    ramp_periods: float = Field(2.0, ge=0.0, description="the motion ramps up with a half-cosine over this "
                                "many periods (-); 0 = start at full amplitude")
    start_time: float = Field(0.0, ge=0.0, description="the paddle rests until this time, then starts its "
                              "ramp (s); e.g. the end of a relaxation phase, so the water settles first")
    second_order: bool = Field(False, description="add Madsen's (1971) second-order piston motion "
                               "a2 sin 2wt that suppresses the free second harmonic (piston only; valid "
                               "for H L^2/h^3 < 8 pi^2/3)")
    top: float | None = Field(None, description="vertical coordinate of the paddle's top (m); default "
                              "still_water_level + max(depth/2, 1.5 H)")

    @model_validator(mode="after")
    def _one_size(self):
        given = [n for n in ("height", "stroke", "amplitude") if getattr(self, n) is not None]
        if len(given) != 1:
            which = "none" if not given else " and ".join(given)
            raise ValueError(f"give exactly one of height (target wave height, m), stroke (m) or "
                             f"amplitude (m = stroke/2); got {which}")
        if self.second_order and self.type != "piston":
            raise ValueError(f"second_order (Madsen 1971) is implemented for the piston only: remove it "
                             f"or use type: piston (this paddle is {self.type!r})")
        if self.second_order and self.depth is not None:  # else checked when the scene is built
            k = linear.wavenumber(self.period, self.depth)
            H = self.height or (self.stroke or 2.0 * self.amplitude) * linear.piston_transfer(k * self.depth)
            _, valid = linear.madsen_second_order_amplitude(H, self.period, self.depth)
            if not valid:
                ursell = H * (2 * math.pi / k) ** 2 / self.depth**3
                raise ValueError(f"second_order: Madsen's (1971) theory needs H L^2/h^3 < 8 pi^2/3 = 26.3, "
                                 f"here {ursell:.3g}: use second_order: false, a smaller height or a "
                                 f"shorter period")
        return self


@dataclass(frozen=True)
class PaddleDesign:
    """Derived quantities of a paddle in a given scene (SI units)."""

    type: str
    x: float  # paddle face at rest (m)
    bed: float  # vertical coordinate of the paddle's foot (m)
    still_water_level: float  # (m)
    top: float  # (m)
    depth: float  # h (m)
    period: float  # T (s)
    omega: float  # 2 pi / T (rad/s)
    k: float  # wave number (rad/m)
    wavelength: float  # L (m)
    kh: float  # (-)
    transfer: float  # H/S (-)
    stroke: float  # S (m)
    amplitude: float  # S/2 (m)
    height: float  # H = S * transfer (m)
    steepness: float  # H/L (-)
    ramp_time: float  # T_r (s)
    start_time: float  # the motion starts then (s)
    hinge_below_bed: float  # l (m); 0 unless a flap
    second_order_amplitude: float  # a2 (m); 0 unless second_order
    ursell: float  # H L^2 / h^3 (-)


class Paddle(Wavemaker):
    """Common design logic of a vertical paddle; subclasses give the transfer function
    ``_transfer(kh, depth)`` and the compiled motion ``build(ctx)`` (public base for third-party
    paddles; ``design(ctx)`` returns the :class:`PaddleDesign`)."""

    @abc.abstractmethod
    def _transfer(self, kh: float, depth: float) -> float:
        """Biesel's far-field height-to-stroke ratio H/S (-) of this paddle at relative depth kh."""

    def _hinge(self) -> float:
        return 0.0

    def design(self, ctx) -> PaddleDesign:
        c = self.config
        label = f"wavemaker {self.type_name} at x = {c.x:g} m"
        depth = c.depth if c.depth is not None else ctx.depth
        if not depth > 0.0:
            raise ExperimentError(f"{label}: the depth at the paddle is {depth} m: set wavemakers.depth (m)")
        g = ctx.g
        k = float(linear.wavenumber(c.period, depth, g))
        kh = k * depth
        ratio = float(self._transfer(kh, depth))
        if c.height is not None:
            if self.type_name == "flexible":
                stroke = c.height / ratio
            else:
                kind = "piston" if self.type_name == "piston" else "piston_flap"
                stroke = float(linear.stroke_for_height(c.height, c.period, depth, kind=kind,
                                                        hinge_below_bed=self._hinge(), g=g))
        elif c.stroke is not None:
            stroke = c.stroke
        else:
            stroke = 2.0 * c.amplitude
        height = stroke * ratio
        L = 2.0 * math.pi / k
        ursell = height * L * L / depth**3
        a2 = 0.0
        if c.second_order:
            a2, valid = linear.madsen_second_order_amplitude(height, c.period, depth, g)
            if not valid:
                raise ExperimentError(
                    f"{label}: second_order: Madsen's (1971) theory needs H L^2/h^3 < 8 pi^2/3 = "
                    f"{8 * math.pi**2 / 3:.3g}, here H = {height:.4g} m, L = {L:.4g} m, h = {depth:.4g} m "
                    f"give {ursell:.3g}: use second_order: false, a smaller height or a shorter period")
        swl = ctx.still_water_level
        top = c.top if c.top is not None else swl + max(0.5 * depth, 1.5 * height)
        if not top > swl:
            raise ExperimentError(f"{label}: top = {top:g} m must lie above the still-water level "
                                  f"{swl:g} m: raise wavemakers.top")
        return PaddleDesign(
            type=self.type_name, x=c.x, bed=swl - depth, still_water_level=swl, top=top, depth=depth,
            period=c.period, omega=2.0 * math.pi / c.period, k=k, wavelength=L, kh=kh, transfer=ratio,
            stroke=stroke, amplitude=0.5 * stroke, height=height, steepness=height / L,
            ramp_time=c.ramp_periods * c.period, start_time=c.start_time, hinge_below_bed=self._hinge(),
            second_order_amplitude=float(a2), ursell=ursell)

    def rest_polyline(self, ctx):
        if ctx.dim != 2:
            raise ExperimentError("wavemakers are 2D (scenes are 2D): use dim: 2")
        d = self.design(ctx)
        # walking down the face from its top to the bed keeps the water (+x side) on the left
        return np.array([[d.x, d.top], [d.x, d.bed]], float)

    def summary(self, ctx):
        out = asdict(self.design(ctx))
        out["wavemaker"] = out.pop("type")
        return out


_PaddleConfig = PaddleConfig  # old private names, kept
_Paddle = Paddle


def _ramp(t_ramp: float):
    """Compiled half-cosine ramp r(t) and its derivative (t from the start of the motion)."""
    if t_ramp <= 0.0:
        @njit(inline="always")
        def ramp(t):
            if t <= 0.0:
                return 0.0, 0.0
            return 1.0, 0.0

        return ramp
    a = math.pi / t_ramp

    @njit(inline="always")
    def ramp(t):
        if t <= 0.0:
            return 0.0, 0.0
        if t >= t_ramp:
            return 1.0, 0.0
        return 0.5 * (1.0 - math.cos(a * t)), 0.5 * a * math.sin(a * t)

    return ramp


# --------------------------------------------------------------------------------------------------
class PistonConfig(PaddleConfig):
    type: Literal["piston"] = "piston"


class Piston(Paddle):
    """Piston wavemaker: the whole face translates, X(t) = r(t)[A sin wt + a2 sin 2wt] (Madsen a2 optional)."""

    type_name = "piston"
    Config = PistonConfig

    def _transfer(self, kh, depth):
        return linear.piston_transfer(kh)

    def build(self, ctx):
        d = self.design(ctx)
        A, a2, om = d.amplitude, d.second_order_amplitude, d.omega
        ramp = _ramp(d.ramp_time)
        t0 = d.start_time

        @njit
        def kinematics(t_abs, x0, y0, z0):
            t = t_abs - t0
            r, dr = ramp(t)
            X = A * math.sin(om * t) + a2 * math.sin(2.0 * om * t)
            U = A * om * math.cos(om * t) + 2.0 * om * a2 * math.cos(2.0 * om * t)
            return x0 + r * X, y0, z0, dr * X + r * U, 0.0, 0.0, 1.0, 0.0, 0.0

        return kinematics


# --------------------------------------------------------------------------------------------------
class FlapConfig(PaddleConfig):
    type: Literal["flap"] = "flap"
    hinge_below_bed: float = Field(0.0, ge=0.0, description="depth of the hinge below the bed (m): 0 = "
                                   "hinged at the bed; large = nearly a piston (the SPHysics piston-flap)")


class Flap(Paddle):
    """Flap wavemaker rotating about a hinge at or below the bed; the normals rotate with the face."""

    type_name = "flap"
    Config = FlapConfig

    def _hinge(self):
        return self.config.hinge_below_bed

    def _transfer(self, kh, depth):
        return linear.piston_flap_transfer(kh, depth, self.config.hinge_below_bed)

    def design(self, ctx):
        d = super().design(ctx)
        arm = d.depth + d.hinge_below_bed
        if d.amplitude > 0.5 * arm:
            raise ExperimentError(
                f"wavemaker flap at x = {d.x:g} m: amplitude {d.amplitude:.4g} m at the still-water level "
                f"turns the flap by more than 30 degrees about its hinge {arm:.4g} m below (linear theory "
                f"assumes small rotations): lower the height/stroke, or hinge it deeper (hinge_below_bed)")
        return d

    def build(self, ctx):
        d = self.design(ctx)
        A, om = d.amplitude, d.omega
        arm = d.depth + d.hinge_below_bed
        y_hinge = d.bed - d.hinge_below_bed
        ramp = _ramp(d.ramp_time)
        t0 = d.start_time

        @njit
        def kinematics(t_abs, x0, y0, z0):
            t = t_abs - t0
            r, dr = ramp(t)
            xs = r * A * math.sin(om * t)  # displacement of the still-water-level point (m)
            us = dr * A * math.sin(om * t) + r * A * om * math.cos(om * t)
            sin_th = xs / arm
            cos_th = math.sqrt(1.0 - sin_th * sin_th)
            dth = us / (arm * cos_th)
            rad = y0 - y_hinge
            return (x0 + rad * sin_th, y_hinge + rad * cos_th, z0,
                    rad * cos_th * dth, -rad * sin_th * dth, 0.0, cos_th, -sin_th, 0.0)

        return kinematics


# --------------------------------------------------------------------------------------------------
class FlexibleConfig(PaddleConfig):
    type: Literal["flexible"] = "flexible"


class Flexible(Paddle):
    """The paper's flexible paddle: each particle follows the linear orbital-velocity profile cosh k(z+h)."""

    type_name = "flexible"
    Config = FlexibleConfig

    def _transfer(self, kh, depth):
        return linear.biesel_transfer(kh, lambda s: _cosh_profile(kh, s))

    def build(self, ctx):
        d = self.design(ctx)
        A, om, k = d.amplitude, d.omega, d.k
        bed, swl = d.bed, d.still_water_level
        inv_cosh = 1.0 / math.cosh(d.kh)
        ramp = _ramp(d.ramp_time)
        t0 = d.start_time

        @njit
        def kinematics(t_abs, x0, y0, z0):
            t = t_abs - t0
            r, dr = ramp(t)
            if y0 < swl:
                zb = y0 - bed if y0 > bed else 0.0
                f = math.cosh(k * zb) * inv_cosh
                df = k * math.sinh(k * zb) * inv_cosh
            else:
                f = 1.0
                df = 0.0
            s = math.sin(om * t)
            X = A * f * (r * s)  # horizontal displacement of this particle (m)
            U = A * f * (dr * s + r * om * math.cos(om * t))
            slope = A * df * (r * s)  # d x / d y along the bent face
            inv = 1.0 / math.sqrt(1.0 + slope * slope)
            return x0 + X, y0, z0, U, 0.0, 0.0, inv, -slope * inv, 0.0

        return kinematics


def _cosh_profile(kh, s):
    """Displacement relative to the still-water level, s = z_b / h: cosh(kh s) / cosh(kh)."""
    return np.cosh(kh * np.asarray(s)) / math.cosh(kh)


@hookimpl
def sphframe_register(registry):
    for cls in (Piston, Flap, Flexible):
        registry.register(cls)
