"""delta-SPH density diffusion (``density_diffusion``): a diffusion of density that conserves mass,
vanishes in the hydrostatic state, and scales with delta."""
import numpy as np
import pytest

from sphframe.experiment.config import make_experiment
from sphframe.run.simulation import Simulation

DX = 0.02


def _sim(delta, gravity):
    exp = make_experiment(
        name="ddt", dx=DX, sound_speed=20.0, gravity=gravity, density_diffusion=delta,
        scene=[{"type": "tank", "lower": [0, 0], "upper": [0.4, 0.4]},
               {"type": "fluid_block", "lower": [0, 0], "upper": [0.4, 0.3]}],
        boundary={"type": "dynamic"}, viscosity={"type": "laminar", "nu": 0.0},
        time={"end": 1.0}, output={"snapshots": False})
    return Simulation(exp)


def _diffusion(delta, gravity, bump=0.0):
    """The density rate delta-SPH adds, and the simulation, with fluid particle i0's density raised
    by ``bump`` (relative)."""
    rates = []
    for d in (0.0, delta):
        sim = _sim(d, gravity)
        s = sim.state
        f = np.flatnonzero(s.kind == 0)
        centre = np.array([0.2, 0.15])
        i0 = f[np.argmin(np.hypot(s.pos[0, f] - centre[0], s.pos[1, f] - centre[1]))]
        s.rho[i0] *= 1.0 + bump
        sim.compute_rates()
        rates.append(sim.rates.drho.copy())
    return rates[1] - rates[0], sim, i0


@pytest.mark.parametrize("delta", [0.1, 0.2])
def test_diffusion_spreads_a_density_excess_and_conserves_mass(delta):
    D, sim, i0 = _diffusion(delta, [0.0, 0.0], bump=0.01)
    s = sim.state
    fluid = s.kind == 0
    r = np.hypot(s.pos[0] - s.pos[0, i0], s.pos[1] - s.pos[1, i0])
    near = fluid & (r > 0) & (r < sim.ctx.support)
    assert D[i0] < 0.0  # the excess diffuses away ...
    assert (D[near] > 0.0).all()  # ... into the neighbours
    assert np.all(D[fluid & (r >= sim.ctx.support)] == 0.0)
    # mass: sum of V_a drho_a over all particles vanishes (the pair term is antisymmetric)
    V = s.mass / s.rho
    assert abs(np.sum(V[fluid] * D[fluid])) < 1e-9 * abs(V[i0] * D[i0])
    # the rate is 2 delta h c0 times a Laplacian: linear in delta, ~ c0 h delta rho / h^2
    scale = 2 * delta * sim.ctx.h * sim.ctx.c0 * 0.01 * s.rho[i0] / (1.01 * DX**2)
    assert 0.1 * scale < -D[i0] < 10 * scale


def test_diffusion_scales_with_delta():
    D1, _, i0 = _diffusion(0.1, [0.0, 0.0], bump=0.01)
    D2, _, _ = _diffusion(0.2, [0.0, 0.0], bump=0.01)
    np.testing.assert_allclose(D2, 2 * D1, rtol=1e-9, atol=1e-12 * abs(D1[i0]))


def test_hydrostatic_state_is_left_alone():
    """Without the hydrostatic correction the stratified density would diffuse (most at the surface
    and the bed, where the kernel is cut off); with it the rate is what the bump alone gives."""
    D, sim, i0 = _diffusion(0.1, [0.0, -9.81])
    fluid = sim.state.kind == 0
    Dbump, _, _ = _diffusion(0.1, [0.0, -9.81], bump=0.01)
    # the stratification's own diffusion is < 1 % of that of a 1 % bump anywhere in the tank
    assert np.abs(D[fluid]).max() < 0.01 * abs(Dbump[i0])


@pytest.mark.parametrize("boundary", ["dynamic", "repulsive"])
def test_shepard_filter_keeps_a_uniform_density_and_smooths_a_bump(boundary):
    """The Shepard filter (``shepard_every``) over the Verlet list: a uniform density is a fixed
    point whatever the particle arrangement; a single particle's excess is spread over its
    neighbours, and only fluid particles change."""
    exp = make_experiment(
        name="shepard", dx=DX, sound_speed=20.0, shepard_every=30,
        scene=[{"type": "tank", "lower": [0, 0], "upper": [0.4, 0.4]},
               {"type": "fluid_block", "lower": [0, 0], "upper": [0.4, 0.3]}],
        boundary={"type": boundary}, time={"end": 1.0}, output={"snapshots": False})
    sim = Simulation(exp)
    s = sim.state
    rho0 = sim.ctx.rho0
    s.rho[:] = rho0
    wall_rho = s.rho[s.kind != 0].copy()
    sim.filter_density()
    np.testing.assert_allclose(s.rho, rho0, rtol=1e-12)
    f = np.flatnonzero(s.kind == 0)
    i0 = f[np.argmin(np.hypot(s.pos[0, f] - 0.2, s.pos[1, f] - 0.15))]
    s.rho[i0] = 1.01 * rho0
    sim.filter_density()
    assert rho0 < s.rho[i0] < 1.005 * rho0  # the excess is spread out...
    # within 0.8 of the support: at its edge W_ab m_b is below rho0's last digit (Wendland, h 1.5 sqrt(2) dx)
    near = f[(np.hypot(s.pos[0, f] - s.pos[0, i0], s.pos[1, f] - s.pos[1, i0]) < 0.8 * sim.ctx.support) & (f != i0)]
    assert len(near) > 8 and np.all(s.rho[near] > rho0)  # ...over the neighbours
    np.testing.assert_array_equal(s.rho[s.kind != 0], wall_rho)
