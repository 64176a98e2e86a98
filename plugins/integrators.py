"""Time integrators: Monaghan's (1989) predictor-corrector (the paper's) and a symplectic
(position-Verlet) scheme, both with the variable step of Monaghan & Kos (1999) and two force
evaluations per step; and the Verlet scheme of Monaghan (1992) with a corrective step every N steps
(DualSPHysics' default), one force evaluation per step."""
from __future__ import annotations

import math
from typing import Literal

import numpy as np
from numba import njit, prange
from pydantic import Field

from sphframe.interfaces import Integrator, PluginConfig
from sphframe.registry import hookimpl

FLUID = 0


@njit(parallel=True, cache=True)
def _half_step(pos, vel, rho, pos_n, vel_n, rho_n, acc, drho, xsph, kind, hdt, wall_density, rho0,
               use_xsph):
    """Store the state at t^n, then advance fluid by hdt from it (walls: density only)."""
    dim = pos.shape[0]
    for i in prange(rho.shape[0]):
        rho_n[i] = rho[i]
        for d in range(dim):
            pos_n[d, i] = pos[d, i]
            vel_n[d, i] = vel[d, i]
        if kind[i] == FLUID:
            for d in range(dim):
                u = vel[d, i]
                if use_xsph:
                    u += xsph[d, i]
                vel[d, i] = vel_n[d, i] + hdt * acc[d, i]
                pos[d, i] = pos_n[d, i] + hdt * u
            rho[i] = rho_n[i] + hdt * drho[i]
        elif wall_density:
            r = rho_n[i] + hdt * drho[i]
            rho[i] = r if r > rho0 else rho0


@njit(parallel=True, cache=True)
def _pc_full_step(pos, vel, rho, pos_n, vel_n, rho_n, acc, drho, xsph, kind, dt, wall_density, rho0,
                  use_xsph):
    """phi^{n+1} = phi^n + dt * rate(phi^{n+1/2}) (Monaghan 1989 corrector + extrapolation)."""
    dim = pos.shape[0]
    for i in prange(rho.shape[0]):
        if kind[i] == FLUID:
            for d in range(dim):
                u = vel[d, i]  # velocity at the half step
                if use_xsph:
                    u += xsph[d, i]
                pos[d, i] = pos_n[d, i] + dt * u
                vel[d, i] = vel_n[d, i] + dt * acc[d, i]
            rho[i] = rho_n[i] + dt * drho[i]
        elif wall_density:
            r = rho_n[i] + dt * drho[i]
            rho[i] = r if r > rho0 else rho0


@njit(parallel=True, cache=True)
def _symplectic_full_step(pos, vel, rho, pos_n, vel_n, rho_n, acc, drho, xsph, kind, dt, wall_density,
                          rho0, use_xsph):
    """v^{n+1} = v^n + dt a^{n+1/2}; r^{n+1} = r^n + dt (v^n + v^{n+1})/2;
    rho^{n+1} = rho^n (2 - e)/(2 + e), e = -dt drho^{n+1/2}/rho^{n+1/2}."""
    dim = pos.shape[0]
    for i in prange(rho.shape[0]):
        if kind[i] == FLUID or wall_density:
            e = -dt * drho[i] / rho[i]
            r = rho_n[i] * (2.0 - e) / (2.0 + e)
            if kind[i] != FLUID and r < rho0:
                r = rho0
            rho[i] = r
        if kind[i] == FLUID:
            for d in range(dim):
                v_new = vel_n[d, i] + dt * acc[d, i]
                u = 0.5 * (v_new + vel_n[d, i])
                if use_xsph:
                    u += xsph[d, i]
                pos[d, i] = pos_n[d, i] + dt * u
                vel[d, i] = v_new


@njit(parallel=True, cache=True)
def _verlet_step(pos, vel, rho, vel_m1, rho_m1, acc, drho, xsph, kind, dt, span, corrective, wall_density,
                 rho0, use_xsph):
    """r^{n+1} = r^n + dt u^n + dt^2/2 a^n (u = v [+ the position terms]);
    leapfrog: v^{n+1} = v^{n-1} + span a^n, rho^{n+1} = rho^{n-1} + span drho^n (span = t^{n+1} - t^{n-1});
    corrective: v^{n+1} = v^n + dt a^n, rho^{n+1} = rho^n + dt drho^n.
    (vel_m1, rho_m1) <- (v^n, rho^n); walls: density only, not below rho0."""
    dim = pos.shape[0]
    for i in prange(rho.shape[0]):
        if kind[i] == FLUID:
            for d in range(dim):
                v = vel[d, i]
                u = v
                if use_xsph:
                    u += xsph[d, i]
                pos[d, i] += dt * u + 0.5 * dt * dt * acc[d, i]
                if corrective:
                    vel[d, i] = v + dt * acc[d, i]
                else:
                    vel[d, i] = vel_m1[d, i] + span * acc[d, i]
                vel_m1[d, i] = v
            r_n = rho[i]
            if corrective:
                rho[i] = r_n + dt * drho[i]
            else:
                rho[i] = rho_m1[i] + span * drho[i]
            rho_m1[i] = r_n
        elif wall_density:
            r_n = rho[i]
            if corrective:
                r = r_n + dt * drho[i]
            else:
                r = rho_m1[i] + span * drho[i]
            rho[i] = r if r > rho0 else rho0
            rho_m1[i] = r_n


class _StepConfig(PluginConfig):
    cfl: float = Field(0.2, gt=0.0, le=1.0, description="Courant number of the variable step (-)")
    dt_max: float | None = Field(None, gt=0.0, description="upper bound on the time step (s)")
    dt_min: float = Field(1e-9, gt=0.0, description="a step below this is reported as a blow-up (s)")


class _VariableStep(Integrator):
    """The variable step of Monaghan & Kos (1999), from the rates of the last evaluation."""

    def time_step(self, sim) -> float:
        """dt = CFL min(min_a sqrt(h/|f_a|), min_a h/(c_a + max_b h|v_ab.r_ab|/(r_ab^2+eta^2)))."""
        amax, cv = sim.dt_limits()
        h = sim.ctx.h
        dt_f = math.sqrt(h / amax) if amax > 0.0 else math.inf
        dt = self.config.cfl * min(dt_f, cv)
        dt = min(dt, sim.viscous_dt)
        if self.config.dt_max is not None:
            dt = min(dt, self.config.dt_max)
        if not dt >= self.config.dt_min:
            sim.fail(f"time step {dt:.3g} s fell below dt_min = {self.config.dt_min:g} s "
                     f"(max |a| = {amax:.3g} m/s^2): the flow is blowing up")
        return dt


class _TwoStage(_VariableStep):
    """Two evaluations per step (t^n and the half step); subclasses pick the full-step update kernel."""

    full_step = None

    def setup(self, sim):
        dim, n = sim.state.pos.shape
        self.pos_n = np.zeros((dim, n))
        self.vel_n = np.zeros((dim, n))
        self.rho_n = np.zeros(n)

    def step(self, sim) -> float:
        s = sim.state
        t = sim.time
        sim.compute_rates()
        dt = self.time_step(sim)
        r = sim.rates
        wall_density = sim.boundary.fluid_like
        _half_step(s.pos, s.vel, s.rho, self.pos_n, self.vel_n, self.rho_n, r.acc, r.drho, r.xsph,
                   s.kind, 0.5 * dt, wall_density, sim.ctx.rho0, sim.use_xsph)
        sim.move_paddles(t + 0.5 * dt)
        sim.compute_rates()
        type(self).full_step(s.pos, s.vel, s.rho, self.pos_n, self.vel_n, self.rho_n, r.acc, r.drho,
                             r.xsph, s.kind, dt, wall_density, sim.ctx.rho0, sim.use_xsph)
        sim.move_paddles(t + dt)
        return dt


class PredictorCorrectorConfig(_StepConfig):
    type: Literal["predictor_corrector"] = "predictor_corrector"


class PredictorCorrector(_TwoStage):
    """Predictor-corrector of Monaghan (1989), as in SPHysics: half step with the rates at t^n, rates
    at the half step, then phi^{n+1} = 2 phi^{n+1/2} - phi^n."""

    type_name = "predictor_corrector"
    Config = PredictorCorrectorConfig
    full_step = _pc_full_step


class SymplecticConfig(_StepConfig):
    type: Literal["symplectic"] = "symplectic"


class Symplectic(_TwoStage):
    """Symplectic position-Verlet scheme (Leimkuhler et al. 1996; DualSPHysics' form), second order,
    time reversible, with the density update rho^{n+1} = rho^n (2 - e)/(2 + e)."""

    type_name = "symplectic"
    Config = SymplecticConfig
    full_step = _symplectic_full_step


class VerletConfig(_StepConfig):
    type: Literal["verlet"] = "verlet"
    corrective_every: int = Field(40, ge=1, description="take the corrective (Euler-like) step every N "
                                  "steps, the first step included (steps; 1: every step; 40, "
                                  "DualSPHysics' default, held to cfl 0.2 in the measured cases, cfl 0.3 "
                                  "needed 20 or fewer)")


class Verlet(_VariableStep):
    """Verlet scheme of Monaghan (1992) as in DualSPHysics: ONE force evaluation per step, at t^n.

    r^{n+1} = r^n + dt u^n + dt^2/2 a^n (u^n = v^n + the position terms, when there are),
    v^{n+1} = v^{n-1} + (dt^{n-1} + dt^n) a^n, rho^{n+1} = rho^{n-1} + (dt^{n-1} + dt^n) drho^n;
    every ``corrective_every`` steps (the first step included, where there is no v^{n-1}) the
    corrective step v^{n+1} = v^n + dt a^n, rho^{n+1} = rho^n + dt drho^n couples the two leapfrog
    chains again.  Variable step: the leapfrog increment spans t^{n+1} - t^{n-1} = dt^{n-1} + dt^n
    (exact for a constant acceleration; DualSPHysics uses 2 dt^n, the same for a constant step).
    dt^n comes from the rates of the one evaluation at t^n (Monaghan & Kos 1999, as the others).
    Its stable Courant number is lower than the two-stage schemes': with the corrective step every 40
    steps the still tank and the flat flume blew up at cfl 0.25-0.3 and held at 0.2; every 20 steps
    they held at 0.3 (docs/records/validation.md, "One force evaluation per step").

    Between steps it keeps v^{n-1}, rho^{n-1} (per particle: registered in ``sim.carried``, so the
    memory sort permutes them with the state), dt^{n-1} and its step counter: a checkpoint saves them
    all (the integrator's arrays and scalars).  A particle relocated by a pump restarts its chains
    (v^{n-1} = v^n).  The settling phase's damping acts on the velocity after each step, so each
    chain is damped every other step."""

    type_name = "verlet"
    Config = VerletConfig
    evaluations_per_step = 1

    def setup(self, sim):
        dim, n = sim.state.pos.shape
        self.vel_m1 = np.zeros((dim, n))
        self.rho_m1 = np.zeros(n)
        self.dt_m1 = 0.0  # the previous step (s)
        self.count = 0  # steps taken
        self.corrective_steps = 0  # of which corrective
        self.corrective = False  # the last step was corrective
        self._sim = sim
        sim.carried += [self.vel_m1, self.rho_m1]
        sim.on_relocated.append(self._relocated)

    def _relocated(self, index):
        """Particles moved by the scene (a pump) keep no history: v^{n-1} = v^n, rho^{n-1} = rho^n."""
        s = self._sim.state
        self.vel_m1[:, index] = s.vel[:, index]
        self.rho_m1[index] = s.rho[index]

    def step(self, sim) -> float:
        s = sim.state
        t = sim.time
        sim.compute_rates()
        dt = self.time_step(sim)
        r = sim.rates
        corrective = self.count % self.config.corrective_every == 0
        _verlet_step(s.pos, s.vel, s.rho, self.vel_m1, self.rho_m1, r.acc, r.drho, r.xsph, s.kind, dt,
                     self.dt_m1 + dt, corrective, sim.boundary.fluid_like, sim.ctx.rho0, sim.use_xsph)
        sim.move_paddles(t + dt)
        self.count += 1
        self.corrective_steps += corrective
        self.corrective = corrective
        self.dt_m1 = dt
        return dt


@hookimpl
def sphframe_register(registry):
    for cls in (PredictorCorrector, Symplectic, Verlet):
        registry.register(cls)
