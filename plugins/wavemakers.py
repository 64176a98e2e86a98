"""Wavemakers: piston, flap (hinged at or below the bed), the paper's flexible paddle, and irregular-wave
pistons and flaps (a spectrum or a signal file).

Every paddle is a vertical face at ``x`` (m) from the bed to ``top`` with the water on its +x side.
A regular paddle's motion is an oscillation of period T, ramped up smoothly over ``ramp_periods`` periods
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

Every paddle is a compiled ``signal(t) -> (X, U)`` (the unramped displacement and velocity of the face's
still-water-level point) inside a face geometry (:func:`piston_kinematics`, :func:`flap_kinematics`);
``piston`` and ``irregular_piston`` (with a spectrum) take ``awas:``, active absorption from the elevation
measured in front of the face (plugins/awas.py): their kinematics then read a run-time state that the
paddle updates once per step (Wavemaker.feedback_size / feedback).

Irregular waves (docs/irregular.md):

* ``irregular_piston`` / ``irregular_flap``: a JONSWAP or Pierson-Moskowitz ``spectrum`` (``hm0``, ``tp``,
  ``gamma``; N = ``n_components`` random-phase components from ``seed``, equally spaced in
  [f_min, f_max), default 300 in 0.5-3 fp), each made by the displacement amplitude
  A_n = a_n / (H/S)(k_n h) of Biesel's transfer function of the paddle (first order), or the
  displacement time series of a CSV ``signal_file`` (t, X); the same half-cosine ramp over
  ``ramp_periods`` peak periods.  The signal is stored once -- over its repeat period 1/df for a
  spectrum (40 samples per period of the highest component, by one inverse FFT), as read for a
  file -- and the compiled kinematics interpolate it by cubic Hermite splines (exact X and U at the
  samples): 43 ns per call against 17 us for summing 300 components at every call
  (benchmarks/irregular_kinematics.py).
"""
from __future__ import annotations

import abc
import math
import warnings
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Literal

import numpy as np
from numba import njit
from pydantic import Field, model_validator

from sphframe.analysis import linear
from sphframe.errors import ExperimentError, SetupWarning
from sphframe.experiment.files import read_regular_text
from sphframe.interfaces import PluginConfig, Wavemaker
from sphframe.limits import MAX_SAMPLES
from sphframe.registry import hookimpl

from .awas import STATE as AWAS_STATE, Absorber, AwasConfig, absorbing_piston_kinematics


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
        warn_breaking(self, d.height, d.period, d.depth, ctx.g, "H")
        # walking down the face from its top to the bed keeps the water (+x side) on the left
        return np.array([[d.x, d.top], [d.x, d.bed]], float)

    def summary(self, ctx):
        out = asdict(self.design(ctx))
        out["wavemaker"] = out.pop("type")
        return out


def warn_breaking(wavemaker, height: float, period: float, depth: float, g: float, symbol: str) -> None:
    """Warn (sphframe.errors.SetupWarning, once per wavemaker) when the wave is higher than Miche's
    (1944) breaking limit at the paddle's depth, H_max = 0.142 L tanh(kh) (sphframe.analysis.linear):
    such a wave breaks at the paddle, before it reaches anything it was meant to test."""
    if getattr(wavemaker, "_breaking_checked", False) or not (height > 0 and period > 0 and depth > 0):
        return
    wavemaker._breaking_checked = True
    limit = float(linear.miche_limit(period, depth, g))
    if height <= limit:
        return
    c = wavemaker.config
    given = next((n for n in ("height", "hm0", "stroke", "amplitude") if getattr(c, n, None) is not None), None)
    scale = 0.9 * limit / height  # 90 % of the limit
    fix = (f"set {given}: {getattr(c, given) * scale:.3g} (90 % of the limit)" if given
           else f"lower the wave to {0.9 * limit:.3g} m (90 % of the limit)")
    L = float(linear.wavelength(period, depth, g))
    warnings.warn(f"wavemaker {wavemaker.type_name} at x = {c.x:g} m: {symbol} = {height:.3g} m is above the "
                  f"breaking limit at the paddle's depth {depth:.3g} m, Miche's H_max = 0.142 L tanh(kh) = "
                  f"{limit:.3g} m (T = {period:.3g} s, L = {L:.3g} m): the wave breaks at the paddle; {fix}",
                  SetupWarning, stacklevel=2)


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


def piston_kinematics(signal, ramp, t0):
    """The compiled kinematics of a piston face driven by ``signal(t) -> (X, U)`` (t from ``t0``):
    every particle moves by r(t) X(t), with velocity dr X + r U, the normal stays +x."""

    @njit
    def kinematics(t_abs, x0, y0, z0):
        t = t_abs - t0
        r, dr = ramp(t)
        X, U = signal(t)
        return x0 + r * X, y0, z0, dr * X + r * U, 0.0, 0.0, 1.0, 0.0, 0.0

    return kinematics


def flap_kinematics(signal, ramp, t0, arm, y_hinge):
    """The compiled kinematics of a flap hinged at ``y_hinge`` (m), ``arm`` (m) below the still-water
    level, driven by ``signal(t) -> (X, U)``: the face rotates by theta = asin(r X / arm), so the
    still-water-level point moves horizontally by exactly r(t) X(t); the normals rotate with it."""

    @njit
    def kinematics(t_abs, x0, y0, z0):
        t = t_abs - t0
        r, dr = ramp(t)
        X, U = signal(t)
        xs = r * X  # displacement of the still-water-level point (m)
        us = dr * X + r * U
        sin_th = xs / arm
        cos_th = math.sqrt(1.0 - sin_th * sin_th)
        dth = us / (arm * cos_th)
        rad = y0 - y_hinge
        return (x0 + rad * sin_th, y_hinge + rad * cos_th, z0,
                rad * cos_th * dth, -rad * sin_th * dth, 0.0, cos_th, -sin_th, 0.0)

    return kinematics


# --------------------------------------------------------------------------------------------------
_AWAS_FIELD = Field(None, description="active wave absorption (AWAS, plugins/awas.py): {enabled, gauge_offset "
                    "(m), window (m), start_time (s), mean_periods (-), drift_periods (-)}; absent or null: none")


class _AbsorbingPiston:
    """Active absorption for the pistons (mixin): with ``awas`` enabled the kinematics read the run-time
    state that :class:`sphframe_plugins.awas.Absorber` updates every step.  Subclasses give
    ``_awas_params(ctx) -> (x, depth, period, t0, ramp_time)`` and ``_awas_target(ctx, offset)``."""

    def _awas_on(self) -> bool:
        return self.config.awas is not None and self.config.awas.enabled

    def feedback_size(self, ctx):
        return len(AWAS_STATE) if self._awas_on() else 0

    def _piston(self, ctx, signal):
        x, depth, period, t0, ramp_time = self._awas_params(ctx)
        if not self._awas_on():
            return piston_kinematics(signal, _ramp(ramp_time), t0)
        self._kinematics = absorbing_piston_kinematics(signal, _ramp(ramp_time), t0)
        return self._kinematics

    def feedback_setup(self, sim, state):
        c = self.config.awas
        x, depth, period, t0, ramp_time = self._awas_params(sim.ctx)
        start = c.start_time if c.start_time is not None else t0 + ramp_time
        self._absorber = Absorber(c, sim, x, depth, period, t0, start,
                                  lambda offset: self._awas_target(sim.ctx, offset), self._kinematics)

    def feedback(self, sim, state):
        self._absorber.update(sim, state)


class PistonConfig(PaddleConfig):
    type: Literal["piston"] = "piston"
    awas: AwasConfig | None = _AWAS_FIELD

    @model_validator(mode="after")
    def _awas_first_order(self):
        if self.awas is not None and self.awas.enabled and self.second_order:
            raise ValueError("awas: the absorption's target elevation is first order: use second_order: false "
                             "with awas")
        return self


class Piston(_AbsorbingPiston, Paddle):
    """Piston wavemaker: the whole face translates, X(t) = r(t)[A sin wt + a2 sin 2wt] (Madsen a2 optional)."""

    type_name = "piston"
    Config = PistonConfig

    def _awas_params(self, ctx):
        d = self.design(ctx)
        return d.x, d.depth, d.period, d.start_time, d.ramp_time

    def _awas_target(self, ctx, offset):
        """eta_t(t) = r(t) A [T cos(k x - wt) + E(x) sin wt] at x = offset (m), t (s) from the start."""
        d = self.design(ctx)
        k, T, E = linear.piston_near_field(d.omega, d.depth, offset, ctx.g)
        A, om, kx = d.amplitude, d.omega, k * offset
        ramp = _ramp(d.ramp_time)

        def target(t):
            return ramp(t)[0] * A * (T * math.cos(kx - om * t) + E * math.sin(om * t))

        return target

    def _transfer(self, kh, depth):
        return linear.piston_transfer(kh)

    def signal(self, ctx):
        """Compiled ``signal(t) -> (X, U)``: the unramped displacement (m) and velocity (m/s) of the face."""
        d = self.design(ctx)
        A, a2, om = d.amplitude, d.second_order_amplitude, d.omega

        @njit(inline="always")
        def signal(t):
            X = A * math.sin(om * t) + a2 * math.sin(2.0 * om * t)
            U = A * om * math.cos(om * t) + 2.0 * om * a2 * math.cos(2.0 * om * t)
            return X, U

        return signal

    def build(self, ctx):
        return self._piston(ctx, self.signal(ctx))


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

    def signal(self, ctx):
        """Compiled ``signal(t) -> (X, U)``: the unramped displacement (m) and velocity (m/s) of the
        face's still-water-level point."""
        d = self.design(ctx)
        A, om = d.amplitude, d.omega

        @njit(inline="always")
        def signal(t):
            return A * math.sin(om * t), A * om * math.cos(om * t)

        return signal

    def build(self, ctx):
        d = self.design(ctx)
        return flap_kinematics(self.signal(ctx), _ramp(d.ramp_time), d.start_time,
                               d.depth + d.hinge_below_bed, d.bed - d.hinge_below_bed)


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


# ==================================================================================================
# irregular waves: a piston or a flap driven by a spectrum or by a displacement time series
# ==================================================================================================
MAX_SIGNAL_BYTES = 200_000_000  #: largest signal_file read (bytes)
GRID_POINTS_PER_PERIOD = 40  #: samples of the stored signal per period of the highest component


class _IrregularConfig(PluginConfig):
    x: float = Field(0.0, description="horizontal position of the paddle face at rest (m); the water is "
                     "on its +x side")
    depth: float | None = Field(None, gt=0.0, description="still-water depth at the paddle (m); default: "
                                "the experiment's reference depth")
    top: float | None = Field(None, description="vertical coordinate of the paddle's top (m); default "
                              "still_water_level + max(depth/2, 3 Hm0) (a signal file: 4 max|X| for 3 Hm0)")
    spectrum: Literal["jonswap", "pierson_moskowitz"] | None = Field(
        None, description="target spectrum of the waves (give it with hm0 and tp), or use signal_file")
    hm0: float | None = Field(None, gt=0.0, description="target spectral wave height Hm0 = 4 sqrt(m0) (m) "
                              "of the generated (linear, far-field) waves")
    tp: float | None = Field(None, gt=0.0, description="peak period Tp (s); also the unit of ramp_periods "
                             "(with a signal_file only needed for a ramp)")
    gamma: float = Field(3.3, ge=1.0, le=20.0, description="JONSWAP peak enhancement factor (-)")
    sigma_a: float = Field(0.07, gt=0.0, le=0.5, description="JONSWAP peak width below fp (-)")
    sigma_b: float = Field(0.09, gt=0.0, le=0.5, description="JONSWAP peak width above fp (-)")
    f_min: float | None = Field(None, gt=0.0, description="lowest generated frequency (Hz); default 0.5/tp")
    f_max: float | None = Field(None, gt=0.0, description="highest generated frequency (Hz); default 3/tp")
    n_components: int = Field(300, ge=1, le=10_000, description="number of components N between f_min and "
                              "f_max, equally spaced by df = (f_max - f_min)/N; the signal repeats after "
                              "1/df (120 Tp with the defaults)")
    seed: int = Field(0, ge=0, description="seed of the random phases (-): the same seed gives the same waves")
    signal_file: str | None = Field(None, description="CSV of the paddle's displacement at the still-water "
                                    "level: columns t (s, from start_time) and X (m), optional header and "
                                    "# comments; interpolated by cubic Hermite splines. A relative path is "
                                    "taken from the experiment file's folder")
    ramp_periods: float | None = Field(None, ge=0.0, description="half-cosine ramp over this many peak "
                                       "periods (-); default 2 with a spectrum, 0 with a signal_file")
    start_time: float = Field(0.0, ge=0.0, description="the paddle rests until this time, then starts its "
                              "ramp (s)")

    @model_validator(mode="after")
    def _one_source(self):
        if (self.spectrum is None) == (self.signal_file is None):
            which = "both" if self.spectrum is not None else "neither"
            raise ValueError(f"give either spectrum (with hm0 and tp) or signal_file (a CSV of t, X); got {which}")
        if self.spectrum is not None:
            missing = [n for n in ("hm0", "tp") if getattr(self, n) is None]
            if missing:
                raise ValueError(f"spectrum: {self.spectrum} needs {' and '.join(missing)} (m, s)")
            f_min = self.f_min if self.f_min is not None else 0.5 / self.tp
            f_max = self.f_max if self.f_max is not None else 3.0 / self.tp
            if not f_max > f_min:
                raise ValueError(f"f_max = {f_max:.4g} Hz must be above f_min = {f_min:.4g} Hz")
        else:
            # values, not model_fields_set: a dumped experiment (a sweep point, a checkpoint) lists every field
            fields = type(self).model_fields
            extra = [n for n in ("f_max", "f_min", "gamma", "hm0", "n_components", "seed", "sigma_a", "sigma_b")
                     if getattr(self, n) != fields[n].default]
            if extra:
                raise ValueError(f"{', '.join(extra)}: only with a spectrum; a signal_file gives the motion itself")
            if self.ramp_periods and self.tp is None:
                raise ValueError("ramp_periods with a signal_file needs tp (s), the unit of the ramp")
        return self


@dataclass(frozen=True)
class IrregularDesign:
    """Derived quantities of an irregular paddle in a given scene (SI units)."""

    type: str
    source: str  # 'jonswap', 'pierson_moskowitz' or 'file <path>'
    x: float
    bed: float
    still_water_level: float
    top: float
    depth: float
    hm0: float  # target (spectrum) or 0 for a file (m)
    tp: float  # peak period (s), 0 if unknown
    n_components: int
    df: float  # component spacing (Hz); 0 for a file
    repeat_period: float  # 1/df (s); the file's duration for a file
    f_min: float  # lowest and highest component (Hz); 0 for a file
    f_max: float
    seed: int
    stroke: float  # max X - min X at the still-water level (m)
    max_displacement: float  # max |X| (m)
    max_velocity: float  # max |U| (m/s), ramp not included
    ramp_time: float  # (s)
    start_time: float  # (s)
    hinge_below_bed: float  # l (m); 0 unless a flap
    grid_interval: float  # the stored signal's sampling (s); a file's mean interval
    grid_points: int


@dataclass(frozen=True)
class PaddleSignal:
    """The displacement X (m) and velocity U (m/s) of the still-water-level point of a paddle, sampled at
    the times ``t`` (s from the start of the motion); the compiled signal interpolates them by cubic
    Hermite splines (exact X and U at the samples, C1 in between).  ``periodic``: t[-1] - t[0] is the
    repeat period and the signal wraps (X[-1] = X[0]); otherwise it holds X[0] before t[0] and X[-1]
    after t[-1], at rest.  ``components``: the linear components it was made from (None for a file)."""

    t: np.ndarray
    X: np.ndarray
    U: np.ndarray
    periodic: bool
    components: object = None


def _spectral_signal(c, depth, g, transfer) -> PaddleSignal:
    """The paddle displacement of the components c (sphframe.analysis.spectra.WaveComponents) at depth h:
    A_n = a_n / transfer(k_n h) (Biesel: far-field wave amplitude / paddle displacement amplitude at the
    still-water level = H/S), X(t) = sum A_n sin(2 pi f_n t + phi_n), whose far-field elevation is
    eta(t) = sum a_n cos(2 pi f_n t + phi_n) (the regular paddle's phase).  X and U on a uniform grid of
    GRID_POINTS_PER_PERIOD samples per period of the highest component over the repeat period 1/df,
    by one inverse FFT (exact: the frequencies are whole multiples of df)."""
    k = np.asarray(linear.wavenumber(1.0 / c.frequencies, depth, g))
    A = c.amplitudes / np.asarray(transfer(k * depth))
    n = int(GRID_POINTS_PER_PERIOD * int(c.harmonics.max()))
    if n > MAX_SAMPLES:
        raise ExperimentError(f"the irregular signal would need {n:.3g} samples over its repeat period: use "
                              f"fewer n_components or a lower f_max/f_min ratio")
    spec = np.zeros(n, complex)
    spec[c.harmonics] = A * np.exp(1j * c.phases)
    omega = 2.0 * np.pi * np.arange(n) * c.df
    X = np.imag(np.fft.ifft(spec)) * n
    U = np.real(np.fft.ifft(spec * omega)) * n
    t = np.arange(n + 1) / (n * c.df)
    return PaddleSignal(t, np.r_[X, X[0]], np.r_[U, U[0]], True, c)


def read_signal_file(path) -> PaddleSignal:
    """A paddle signal from a CSV file of (t s, X m) rows (comma, semicolon or white space separated;
    ``#`` comments and one header line allowed; further columns ignored).  Raises ExperimentError
    naming the file and the fault: missing or unreadable, too large, a row that is not two numbers,
    fewer than 2 rows, times not strictly increasing or negative, values not finite."""
    label = f"wavemakers signal_file {str(path)!r}"
    text = read_regular_text(Path(path), "wavemakers signal_file", MAX_SIGNAL_BYTES, "a CSV file of t (s), X (m)")
    rows, header_seen = [], False
    for lineno, line in enumerate(text.splitlines(), 1):
        s = line.split("#", 1)[0].strip()
        if not s:
            continue
        parts = [v for v in s.replace(",", " ").replace(";", " ").split()]
        try:
            if len(parts) < 2:
                raise ValueError
            rows.append((float(parts[0]), float(parts[1])))
        except ValueError:
            if not rows and not header_seen:
                header_seen = True  # one header line before the data
                continue
            raise ExperimentError(f"{label}: line {lineno} is not two numbers t (s), X (m): {line.strip()[:60]!r}") \
                from None
    if len(rows) < 2:
        raise ExperimentError(f"{label}: needs at least 2 rows of t (s), X (m); found {len(rows)}")
    if len(rows) > MAX_SAMPLES:
        raise ExperimentError(f"{label}: {len(rows):,} rows, more than {MAX_SAMPLES:,}")
    data = np.asarray(rows, float)
    t, X = data[:, 0], data[:, 1]
    if not np.all(np.isfinite(data)):
        i = int(np.argmin(np.isfinite(data).all(axis=1)))
        raise ExperimentError(f"{label}: row {i + 1} has a value that is not finite: {rows[i]}")
    if t[0] < 0:
        raise ExperimentError(f"{label}: times must be >= 0 s (from start_time); the first is {t[0]:g} s")
    steps = np.diff(t)
    if np.any(steps <= 0):
        i = int(np.argmax(steps <= 0))
        raise ExperimentError(f"{label}: times must increase strictly; row {i + 2} (t = {t[i + 1]:g} s) does not "
                              f"follow row {i + 1} (t = {t[i]:g} s)")
    U = np.gradient(X, t, edge_order=2) if t.size >= 3 else np.full(2, (X[1] - X[0]) / (t[1] - t[0]))
    return PaddleSignal(t, X, U, False, None)


def compile_signal(sig: PaddleSignal):
    """Compiled ``signal(t) -> (X, U)`` interpolating ``sig`` by cubic Hermite splines (t in s from the
    start of the motion).  Uniformly sampled signals index their interval directly; others search it."""
    tg, Xg, Ug = (np.ascontiguousarray(a, dtype=np.float64) for a in (sig.t, sig.X, sig.U))
    n = tg.size - 1  # intervals
    t_first, t_last = float(tg[0]), float(tg[-1])
    step = (t_last - t_first) / n
    uniform = bool(np.all(np.abs(np.diff(tg) - step) <= 1e-9 * max(step, 1e-300) + 1e-12 * abs(t_last)))
    periodic = bool(sig.periodic)
    span = t_last - t_first
    inv_step = 1.0 / step

    @njit(inline="always")
    def signal(t):
        s = t - t_first
        if periodic:
            s = s % span
        elif s <= 0.0:
            return Xg[0], 0.0
        elif s >= span:
            return Xg[n], 0.0
        if uniform:
            i = int(s * inv_step)
            if i >= n:
                i = n - 1
            h = step
            u = s * inv_step - i
        else:
            i = np.searchsorted(tg, t_first + s, side="right") - 1
            if i < 0:
                i = 0
            elif i >= n:
                i = n - 1
            h = tg[i + 1] - tg[i]
            u = (t_first + s - tg[i]) / h
        x0, x1, v0, v1 = Xg[i], Xg[i + 1], Ug[i] * h, Ug[i + 1] * h
        u2 = u * u
        u3 = u2 * u
        X = (2.0 * u3 - 3.0 * u2 + 1.0) * x0 + (u3 - 2.0 * u2 + u) * v0 + (3.0 * u2 - 2.0 * u3) * x1 + (u3 - u2) * v1
        dX = (6.0 * u2 - 6.0 * u) * (x0 - x1) + (3.0 * u2 - 4.0 * u + 1.0) * v0 + (3.0 * u2 - 2.0 * u) * v1
        return X, dX / h

    return signal


class _Irregular(Wavemaker):
    """Common logic of the irregular paddles: the signal (from the spectrum or the file), its design."""

    base_dir: Path | None = None  # folder of the experiment file (set by the Simulation) for signal_file

    def __init__(self, config=None):
        super().__init__(config)
        self._cache = {}

    def _hinge(self) -> float:
        return 0.0

    @abc.abstractmethod
    def _transfer(self, kh, depth):
        """Biesel's H/S (-) at relative depth kh (array)."""

    def _label(self):
        return f"wavemaker {self.type_name} at x = {self.config.x:g} m"

    def signal_path(self) -> Path:
        p = Path(self.config.signal_file)
        if not p.is_absolute() and self.base_dir is not None:
            p = Path(self.base_dir) / p
        return p

    def paddle_signal(self, ctx) -> tuple[PaddleSignal, float]:
        """(the sampled paddle signal, the depth at the paddle), computed once per scene."""
        c = self.config
        depth = c.depth if c.depth is not None else ctx.depth
        key = ("signal", depth, ctx.g)
        if key not in self._cache:
            if not depth > 0.0:
                raise ExperimentError(f"{self._label()}: the depth at the paddle is {depth} m: set wavemakers.depth (m)")
            if c.spectrum is not None:
                from sphframe.analysis.spectra import random_phase_components

                comps = random_phase_components(c.spectrum, c.hm0, c.tp, c.gamma, c.sigma_a, c.sigma_b, c.f_min,
                                                c.f_max, c.n_components, c.seed)
                sig = _spectral_signal(comps, depth, ctx.g, lambda kh: self._transfer(kh, depth))
            else:
                sig = read_signal_file(self.signal_path())
            self._cache[key] = (sig, depth)
        return self._cache[key]

    def design(self, ctx) -> IrregularDesign:
        c = self.config
        sig, depth = self.paddle_signal(ctx)
        comps = sig.components
        ramp_periods = c.ramp_periods if c.ramp_periods is not None else (2.0 if c.spectrum else 0.0)
        tp = c.tp or 0.0
        xmax = float(np.max(np.abs(sig.X)))
        if c.signal_file is not None and ramp_periods == 0.0 and abs(sig.X[0]) > 1e-3 * max(xmax, 1e-300):
            raise ExperimentError(f"{self._label()}: signal_file {c.signal_file!r} starts at X = {sig.X[0]:.4g} m, "
                                  f"not at the rest position 0: the paddle would jump; start the signal at 0 or "
                                  f"give tp and ramp_periods")
        swl = ctx.still_water_level
        height = c.hm0 if c.hm0 is not None else 0.0
        default_top = swl + max(0.5 * depth, 3.0 * height if comps is not None else 4.0 * xmax)
        top = c.top if c.top is not None else default_top
        if not top > swl:
            raise ExperimentError(f"{self._label()}: top = {top:g} m must lie above the still-water level {swl:g} m: "
                                  f"raise wavemakers.top")
        source = c.spectrum if comps is not None else f"file {self.signal_path()}"
        return IrregularDesign(
            type=self.type_name, source=source, x=c.x, bed=swl - depth, still_water_level=swl, top=top, depth=depth,
            hm0=height, tp=tp, n_components=int(comps.frequencies.size) if comps is not None else 0,
            df=comps.df if comps is not None else 0.0,
            repeat_period=comps.repeat_period if comps is not None else float(sig.t[-1] - sig.t[0]),
            f_min=float(comps.frequencies[0]) if comps is not None else 0.0,
            f_max=float(comps.frequencies[-1]) if comps is not None else 0.0,
            seed=c.seed if comps is not None else 0, stroke=float(sig.X.max() - sig.X.min()), max_displacement=xmax,
            max_velocity=float(np.max(np.abs(sig.U))), ramp_time=ramp_periods * tp, start_time=c.start_time,
            hinge_below_bed=self._hinge(), grid_interval=float((sig.t[-1] - sig.t[0]) / (sig.t.size - 1)),
            grid_points=int(sig.t.size))

    def signal(self, ctx):
        """Compiled ``signal(t) -> (X, U)`` of the still-water-level point (unramped, t from start_time)."""
        return compile_signal(self.paddle_signal(ctx)[0])

    def rest_polyline(self, ctx):
        if ctx.dim != 2:
            raise ExperimentError("wavemakers are 2D (scenes are 2D): use dim: 2")
        d = self.design(ctx)
        warn_breaking(self, d.hm0, d.tp, d.depth, ctx.g, "Hm0")
        return np.array([[d.x, d.top], [d.x, d.bed]], float)

    def summary(self, ctx):
        out = asdict(self.design(ctx))
        out["wavemaker"] = out.pop("type")
        return out


class IrregularPistonConfig(_IrregularConfig):
    type: Literal["irregular_piston"] = "irregular_piston"
    awas: AwasConfig | None = _AWAS_FIELD

    @model_validator(mode="after")
    def _awas_spectrum(self):
        if self.awas is not None and self.awas.enabled and self.spectrum is None:
            raise ValueError("awas: the absorption's target elevation is made from the spectrum's components: "
                             "use spectrum (with hm0, tp), or remove awas with a signal_file")
        return self


def spectral_target(sig: PaddleSignal, depth, g, offset) -> PaddleSignal:
    """The linear elevation (m) at ``offset`` (m) in front of a piston moved by the spectral signal ``sig``,
    on the signal's grid: for each component X_n = A_n sin(w_n t + phi_n),
    eta_n = A_n [T_n cos(w_n t + phi_n - k_n x) + E_n(x) sin(w_n t + phi_n)] (linear.piston_near_field),
    summed by one inverse FFT (with its exact time derivative), periodic like the signal."""
    c = sig.components
    omega = 2.0 * np.pi * c.frequencies
    k, T, E = (np.atleast_1d(v) for v in linear.piston_near_field(omega, depth, offset, g))
    n = sig.t.size - 1
    spec = np.zeros(n, complex)
    spec[c.harmonics] = c.amplitudes / T * np.exp(1j * c.phases) * (T * np.exp(-1j * k * offset) - 1j * E)
    w = 2.0 * np.pi * np.arange(n) * c.df
    eta = np.real(np.fft.ifft(spec)) * n
    deta = np.real(np.fft.ifft(spec * 1j * w)) * n
    return PaddleSignal(sig.t, np.r_[eta, eta[0]], np.r_[deta, deta[0]], True, None)


class IrregularPiston(_AbsorbingPiston, _Irregular):
    """Piston making irregular waves: a JONSWAP/PM spectrum (random phases from a seed, first order through
    Biesel's piston transfer function) or a displacement time series (signal_file)."""

    type_name = "irregular_piston"
    Config = IrregularPistonConfig

    def _transfer(self, kh, depth):
        return linear.piston_transfer(kh)

    def _awas_params(self, ctx):
        d = self.design(ctx)
        return d.x, d.depth, d.tp, d.start_time, d.ramp_time

    def _awas_target(self, ctx, offset):
        d = self.design(ctx)
        sig, depth = self.paddle_signal(ctx)
        eta = compile_signal(spectral_target(sig, depth, ctx.g, offset))
        ramp = _ramp(d.ramp_time)

        def target(t):
            return ramp(t)[0] * eta(t)[0]

        return target

    def build(self, ctx):
        return self._piston(ctx, self.signal(ctx))


class IrregularFlapConfig(_IrregularConfig):
    type: Literal["irregular_flap"] = "irregular_flap"
    hinge_below_bed: float = Field(0.0, ge=0.0, description="depth of the hinge below the bed (m): 0 = "
                                   "hinged at the bed")


class IrregularFlap(_Irregular):
    """Flap (hinged at or below the bed) making irregular waves from a spectrum or a signal_file; X is the
    displacement of its still-water-level point."""

    type_name = "irregular_flap"
    Config = IrregularFlapConfig

    def _hinge(self):
        return self.config.hinge_below_bed

    def _transfer(self, kh, depth):
        return linear.piston_flap_transfer(kh, depth, self.config.hinge_below_bed)

    def design(self, ctx):
        d = super().design(ctx)
        arm = d.depth + d.hinge_below_bed
        if d.max_displacement > 0.5 * arm:
            raise ExperimentError(
                f"{self._label()}: the largest displacement {d.max_displacement:.4g} m at the still-water level "
                f"turns the flap by more than 30 degrees about its hinge {arm:.4g} m below (linear theory assumes "
                f"small rotations): lower hm0 (or the signal), or hinge it deeper (hinge_below_bed)")
        return d

    def build(self, ctx):
        d = self.design(ctx)
        return flap_kinematics(self.signal(ctx), _ramp(d.ramp_time), d.start_time,
                               d.depth + d.hinge_below_bed, d.bed - d.hinge_below_bed)


@hookimpl
def sphframe_register(registry):
    for cls in (Piston, Flap, Flexible, IrregularPiston, IrregularFlap):
        registry.register(cls)
