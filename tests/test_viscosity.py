"""Viscous terms on prescribed velocity fields (no time stepping): the SPS stress of a uniform shear
matches the Smagorinsky closure, and the laminar term of a parabolic profile gives nu * laplacian(u)."""
import numpy as np
import pytest

from sphframe.experiment.config import make_experiment
from sphframe.run.simulation import Simulation

DX = 0.01
GAMMA = 3.0  # shear rate (1/s)


def _box(viscosity):
    exp = make_experiment(name="shear", dx=DX, gravity=[0.0, 0.0], sound_speed=20.0, viscosity=viscosity,
                          scene=[{"type": "fluid_block", "lower": [0, 0], "upper": [0.3, 0.3]}],
                          time={"end": 1.0})
    return Simulation(exp)


def _interior(sim, margin=0.06):
    x, y = sim.state.pos
    return (sim.state.kind == 0) & (x > margin) & (x < 0.3 - margin) & (y > margin) & (y < 0.3 - margin)


@pytest.mark.parametrize("lagged", [True, False])
def test_sps_stress_of_uniform_shear(lagged):
    sim = _box({"type": "sps", "lagged_stress": lagged})
    s = sim.state
    s.rho[:] = sim.ctx.rho0
    s.vel[0] = GAMMA * s.pos[1]
    s.vel[1] = 0.0
    sim.compute_rates()
    if lagged:  # the stress of this state is what the next evaluation uses
        sim.compute_rates()
    inner = _interior(sim)
    tau = sim.rates.tau[:, inner] * sim.ctx.rho0**2  # stored as stress / rho^2
    cs, ci = 0.12, 0.0066
    delta = np.sqrt(2) * DX / 2
    rho = sim.ctx.rho0
    expect_xy = rho * (cs * delta) ** 2 * GAMMA**2  # 2 rho nu_t S_xy, nu_t = (Cs D)^2 |S|, |S| = gamma
    expect_iso = -2.0 / 3.0 * rho * ci * delta**2 * GAMMA**2
    # the SPH gradient of a linear field on this lattice (h = 1.3 dx, quadratic kernel) is ~2 % high,
    # and the stress is quadratic in it: 6 % tolerance (a wrong factor or sign is far outside)
    assert np.median(tau[1]) == pytest.approx(expect_xy, rel=0.06)
    assert np.median(tau[0]) == pytest.approx(expect_iso, rel=0.06)
    assert np.median(tau[2]) == pytest.approx(expect_iso, rel=0.06)


def test_laminar_term_is_nu_laplacian():
    nu = 1e-3
    sim = _box({"type": "laminar", "nu": nu})
    s = sim.state
    s.rho[:] = sim.ctx.rho0
    a = 2.0  # u = a y^2  ->  nu d2u/dy2 = 2 a nu
    s.vel[0] = a * s.pos[1] ** 2
    s.vel[1] = 0.0
    sim.compute_rates()
    inner = _interior(sim)
    # uniform density: the pressure term vanishes, the acceleration is the viscous term alone
    ax = sim.rates.acc[0, inner]
    assert np.median(ax) == pytest.approx(2 * a * nu, rel=0.05)
    assert np.abs(sim.rates.acc[1, inner]).max() < 1e-3 * 2 * a * nu + 1e-12


def test_lagged_stress_follows_its_particle_when_memory_is_resorted():
    """The lagged SPS stress is read by the next evaluation: a re-sort of particle memory must carry
    it with the particles (it once stayed in place, so each particle used another's stress)."""
    import numpy as np

    from conftest import ROOT
    from sphframe.experiment.config import load_experiment
    from sphframe.run.simulation import Simulation

    sim = Simulation(load_experiment(ROOT / "examples" / "dam_break_2d.yaml", ["dx=0.0073", "time.end=0.01"]))
    for _ in range(30):
        sim.time += sim.integrator.step(sim)
    tau = sim.rates.tau
    assert np.abs(tau).max() > 0
    by_pid = tau[:, np.argsort(sim.state.pid)].copy()
    order_before = sim.state.pid.copy()
    sim.sort_memory()
    assert not np.array_equal(order_before, sim.state.pid)  # memory order changed
    assert np.array_equal(tau[:, np.argsort(sim.state.pid)], by_pid)
