"""Active wave absorption at a piston (AWAS), the linear shallow-water form of Schaffer & Klopman (2000)
as DualSPHysics' AWAS-Zsurf applies it (Didier et al. 2012): the piston's velocity is corrected by

    U_c = -sqrt(g / h) (eta_m - eta_t)      (``gain: shallow_water``, the default; ``gain: design`` uses
                                         omega / m1(kh) at the wave period instead, m1 = H/S)

where eta_m (m) is the elevation measured in the run by a surface gauge just in front of the face (it
moves with the face) and eta_t (m) the elevation the paddle's own motion generates there by linear
wavemaker theory (progressive wave and evanescent near field, ``linear.piston_near_field``).  A wave
coming back to the paddle raises eta_m above eta_t and the piston gives way, so the wave is absorbed
instead of reflected (exactly so for long waves; for kh ~ 1 the shallow-water gain absorbs most of it).

The correction is a run-time state of the paddle (sphframe.interfaces.Wavemaker.feedback_size): once per
step, at the step boundary, :meth:`Absorber.update` measures eta_m (one compiled call over the particles,
``gauges.column_thickness``) and sets the state ``(t_n, X_c(t_n), U_c, eta_m, eta_t)``; the compiled
kinematics move the face by the generated motion plus X_c(t) = X_c(t_n) + U_c (t - t_n) during the step,
with velocity U + U_c.  As in DualSPHysics the correction starts after the paddle's ramp.  The
correction's displacement would drift (a mean set-down or mass flux seen by the gauge integrates into
X_c).  Two filters keep the piston home: the running mean of eta_m - eta_t (exponential, time scale
``mean_periods`` T, default 2) is taken out of the error, and a first-order drift correction
U_c -= X_c / (drift_periods T) (default 10) pulls X_c back to 0.  Both are high-passes whose corner
periods (2 pi x 2 T, 2 pi x 10 T) lie far above the wave period: at the wave period they cost 0.3 % and
0.01 % of the gain (phase leads of 4.5 and 0.9 degrees).
DualSPHysics' optional drift correction instead moves the paddle back over a fixed time once X_c passes a
threshold; its acceleration limit is not reproduced here.
"""
from __future__ import annotations

import math

from typing import Literal

import numpy as np
from numba import njit
from pydantic import Field

from sphframe.errors import ExperimentError
from sphframe.limits import StrictModel

from .gauges import column_thickness

#: entries of a piston's run-time state (Wavemaker.feedback_size)
STATE = ("t_update", "x_correction", "u_correction", "eta_measured", "eta_target", "error_mean")
T_UPDATE, X_CORR, U_CORR, ETA_M, ETA_T, ERR_MEAN = range(len(STATE))


class AwasConfig(StrictModel):
    """``awas:`` of a piston: active absorption from the elevation measured in front of the face."""

    enabled: bool = Field(True, description="correct the piston's motion from the measured elevation")
    gauge_offset: float | None = Field(None, gt=0.0, description="distance from the paddle face to the "
                                       "surface gauge that measures eta (m); the gauge moves with the face. "
                                       "Default window + dx, so that the gauge's window ends dx from the face")
    window: float | None = Field(None, gt=0.0, description="half-width R of the gauge's horizontal weighting "
                                 "(m), as the gauge probe's window; default 2 dx")
    start_time: float | None = Field(None, ge=0.0, description="the correction starts at this time (s); "
                                     "default the end of the paddle's ramp (start_time + ramp)")
    mean_periods: float | None = Field(2.0, gt=0.0, description="the running mean of eta_m - eta_t over "
                                       "this many wave periods (-, peak periods for a spectrum; exponential, "
                                       "updated from t = 0) is taken out of the error: a mean set-down is "
                                       "not a wave to absorb and would drive the piston away; null: none")
    gain: Literal["shallow_water", "design"] = Field(
        "shallow_water", description="velocity per elevation error G (1/s) of U_c = -G (eta_m - eta_t): "
        "'shallow_water' G = sqrt(g/h) (DualSPHysics' AWAS-Zsurf; exact for long waves, too high by the "
        "factor m1 / sqrt(kh tanh kh) for shorter ones: 1.16 at kh = 1.2), 'design' G = omega / m1(kh) at "
        "the wave period "
        "(the peak period for a spectrum), m1 = H/S Biesel's piston transfer: the linear gain that "
        "absorbs a progressive wave of that period exactly")
    drift_periods: float | None = Field(10.0, gt=0.0, description="drift correction: the correction's "
                                        "displacement X_c relaxes to 0 with the time scale drift_periods T "
                                        "(-, wave periods; peak periods for a spectrum): U_c -= X_c / "
                                        "(drift_periods T); null: none")


def awas_gain(kind, depth, period, g=9.81):
    """The AWAS gain G (1/s): 'shallow_water' sqrt(g/h); 'design' omega / m1(kh) at ``period`` (s), the
    piston velocity per unit elevation of a linear progressive wave (m1 = H/S, Biesel), which tends to
    sqrt(g/h) as kh -> 0.  depth h in m, g in m/s^2."""
    if kind == "shallow_water":
        return math.sqrt(g / depth)
    from sphframe.analysis import linear

    k = float(linear.wavenumber(period, depth, g))
    return float(2.0 * math.pi / period / linear.piston_transfer(k * depth))


def awas_velocity(eta_measured, eta_target, depth, g=9.81, gain=None):
    """The AWAS correction of the paddle velocity (m/s): U_c = -G (eta_m - eta_t), eta in m, depth h in m,
    g in m/s^2 (numpy arrays or floats); G (1/s) default sqrt(g/h)."""
    G = awas_gain("shallow_water", depth, None, g) if gain is None else float(gain)
    return -G * (np.asarray(eta_measured, float) - np.asarray(eta_target, float))


def absorbing_piston_kinematics(signal, ramp, t0):
    """The compiled kinematics of a piston driven by ``signal(t) -> (X, U)`` (t from ``t0``) with an AWAS
    correction read from ``state`` (:data:`STATE`): every particle moves by r X + X_c(t), with velocity
    dr X + r U + U_c, X_c(t) = X_c(t_n) + U_c (t - t_n)."""

    @njit
    def kinematics(t_abs, x0, y0, z0, state):
        t = t_abs - t0
        r, dr = ramp(t)
        X, U = signal(t)
        uc = state[2]
        xc = state[1] + uc * (t_abs - state[0])
        return x0 + r * X + xc, y0, z0, dr * X + r * U + uc, 0.0, 0.0, 1.0, 0.0, 0.0

    return kinematics


class Absorber:
    """The Python side of a piston's AWAS: the moving surface gauge and the update of the state.

    ``x_face`` (m) is the face at rest, ``depth`` h (m), ``period`` the wave (peak) period (s) of the drift
    correction, ``t0`` the paddle's start (s), ``start`` when the correction begins (s),
    ``make_target(offset)`` returns ``target(t)``, the linear elevation (m) at ``offset`` (m) from the face
    for t (s) from ``t0`` (the ramp included), ``kinematics`` the paddle's compiled kinematics (to find
    the face)."""

    def __init__(self, config: AwasConfig, sim, x_face, depth, period, t0, start, make_target, kinematics):
        ctx = sim.ctx
        if ctx.dim != 2:
            raise ExperimentError("awas: active absorption measures a 2D flume: use dim: 2")
        self.radius = config.window if config.window is not None else 2.0 * ctx.dx
        self.offset = config.gauge_offset if config.gauge_offset is not None else self.radius + ctx.dx
        self.x_face, self.depth, self.g = float(x_face), float(depth), float(ctx.g)
        self.gain = awas_gain(config.gain, self.depth, period, self.g)
        self.t0, self.start, self.kinematics = float(t0), float(start), kinematics
        self.target = make_target(self.offset)
        self.tau = config.drift_periods * period if config.drift_periods is not None else math.inf
        self.tau_mean = config.mean_periods * period if config.mean_periods is not None else None
        self._bin = 0.5 * ctx.dx
        self._gap_bins = 4  # 2 dx, the gauge probe's default
        self._y0 = float(sim.lower[-1])
        nb = int(math.ceil((sim.upper[-1] - sim.lower[-1]) / self._bin)) + 1
        self._occupied = np.zeros((1, nb), np.int8)
        self._xg = np.zeros(1)
        self._d = np.zeros(1)
        self._d0 = self.thickness(sim, self.x_face + self.offset)
        if self._d0 < ctx.dx:
            raise ExperimentError(f"awas: no water at rest at the gauge x = {self.x_face + self.offset:g} m in "
                                  f"front of the paddle: check awas.gauge_offset (m)")

    def thickness(self, sim, x) -> float:
        """The water-column thickness (m) at x (m) now (the gauge probe's measure)."""
        s = sim.state
        self._xg[0] = x
        column_thickness(s.pos, s.mass, s.rho, s.kind, self._xg, self.radius, self._y0, self._bin,
                         self._gap_bins, self._occupied, self._d)
        return float(self._d[0])

    def update(self, sim, state):
        """The state at the step boundary t = sim.time: X_c carried on, eta measured, U_c set."""
        t = sim.time
        dt = t - state[T_UPDATE]
        state[X_CORR] += state[U_CORR] * dt
        state[T_UPDATE] = t
        face = self.kinematics(t, self.x_face, 0.0, 0.0, state)[0]
        eta_m = self.thickness(sim, face + self.offset) - self._d0
        eta_t = self.target(t - self.t0)
        if self.tau_mean is not None:  # exponential running mean of the error (m)
            state[ERR_MEAN] += (1.0 - math.exp(-dt / self.tau_mean)) * (eta_m - eta_t - state[ERR_MEAN])
        uc = 0.0
        if t >= self.start - 1e-12:
            uc = float(awas_velocity(eta_m - state[ERR_MEAN], eta_t, self.depth, self.g, self.gain))
            uc -= state[X_CORR] / self.tau
        state[U_CORR] = uc
        state[ETA_M] = eta_m
        state[ETA_T] = eta_t
