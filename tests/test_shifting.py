"""The particle-shifting term (plugins/terms.py, Shifting): zero on a regular lattice and at rest,
a displaced particle is pushed back, the free surface is left alone, the shift is -A h |v| grad C
as computed independently here, and the density rate is untouched."""
import numpy as np
import pytest

from sphframe.experiment.config import make_experiment
from sphframe.core.particles import FLUID
from sphframe.run.simulation import Simulation

DX = 0.02


def _sim(terms):
    exp = make_experiment(name="shift", dx=DX, terms=terms, boundary={"type": "dynamic"},
                          kernel={"type": "wendland_c2"}, h_factor=1.1,
                          scene=[{"type": "tank", "lower": [0, 0], "upper": [0.6, 0.4]},
                                 {"type": "fluid_block", "lower": [0, 0], "upper": [0.6, 0.3]}],
                          time={"end": 0.01}, output={"snapshots": False})
    return Simulation(exp)


@pytest.fixture(scope="module")
def shifted():
    return _sim([{"type": "shifting"}])  # the 2D default: 1.9


def _shift(sim, speed=1.0, displace=None):
    s = sim.state
    fluid = np.flatnonzero(s.kind == FLUID)
    s.vel[:, :] = 0.0
    s.vel[0, fluid] = speed
    pos0 = s.pos.copy()
    if displace is not None:
        i, d = displace
        s.pos[:, i] += d
    sim.compute_rates()
    out = sim.rates.xsph.copy(), sim.rates.drho.copy()
    s.pos[:, :] = pos0
    return out


def _centre(sim):
    s = sim.state
    fluid = np.flatnonzero(s.kind == FLUID)
    return fluid[np.argmin(np.hypot(s.pos[0, fluid] - 0.3, s.pos[1, fluid] - 0.15))]


def test_a_regular_lattice_and_still_water_are_not_shifted(shifted):
    s = shifted.state
    fluid = np.flatnonzero(s.kind == FLUID)
    inner = fluid[(s.pos[0, fluid] > 0.1) & (s.pos[0, fluid] < 0.5) & (s.pos[1, fluid] > 0.08)
                  & (s.pos[1, fluid] < 0.22)]
    sh, _ = _shift(shifted)
    assert np.abs(sh[:, inner]).max() < 1e-12
    top = fluid[s.pos[1, fluid] > s.pos[1, fluid].max() - 1.5 * DX]  # the two surface layers: div r < 1.9
    assert np.all(sh[:, top] == 0.0)
    i = _centre(shifted)
    still, _ = _shift(shifted, speed=0.0, displace=(i, np.array([0.3 * DX, 0.0])))
    assert np.all(still == 0.0)  # the shift scales with |v|: none at rest


def test_a_displaced_particle_is_pushed_back_by_minus_a_h_v_grad_c(shifted):
    s, ctx = shifted.state, shifted.ctx
    i = _centre(shifted)
    d = np.array([0.3 * DX, -0.2 * DX])
    sh, _ = _shift(shifted, speed=1.5, displace=(i, d))
    assert np.dot(sh[:, i], d) < 0 and np.linalg.norm(sh[:, i]) > 0.05
    # independently: grad C = sum_j V_j grad W(r_ij) over fluid and wall neighbours, Wendland C2 (2D)
    p = s.pos[:, i] + d
    r = p[:, None] - s.pos
    r[:, i] = np.inf
    q = np.hypot(*r) / ctx.h
    near = q < 2.0
    alpha = 7.0 / (4.0 * np.pi * ctx.h**2)
    dw = alpha * (-5.0 * q[near] * (1 - q[near] / 2) ** 3) / ctx.h  # dW/dr
    vol = s.mass[near] / s.rho[near]
    grad = (vol * dw / (q[near] * ctx.h) * r[:, near]).sum(axis=1)
    assert sh[:, i] == pytest.approx(-2.0 * ctx.h * 1.5 * grad, rel=1e-9)


def test_shifting_leaves_the_density_rate_alone(shifted):
    plain = _sim([])
    i = _centre(shifted)
    d = (i, np.array([0.25 * DX, 0.1 * DX]))
    _, drho_shifted = _shift(shifted, displace=d)
    _, drho_plain = _shift(plain, displace=d)
    assert np.array_equal(drho_shifted, drho_plain)
