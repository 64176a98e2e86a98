"""Hydrostatic tank, with the walls of each boundary plugin: after settling, the interior pressure is
rho g (H - y) to 5 % (L2 over particles), the initial transient decays, and no particle crosses a
wall (the run checks that every step and would raise)."""
import numpy as np
import pytest

from sphframe.config import make_experiment
from sphframe.output import read_probe
from sphframe.simulation import Simulation

WIDTH, DEPTH, DX = 0.4, 0.3, 0.0125


@pytest.fixture(scope="module", params=["repulsive", "dynamic"])
def settled(request, tmp_path_factory):
    out = tmp_path_factory.mktemp("still") / f"{request.param}.h5"
    exp = make_experiment(
        name="still_water", dx=DX, sound_speed_coefficient=10.0, shepard_every=30,
        scene=[{"type": "tank", "lower": [0, 0], "upper": [WIDTH, 1.5 * DEPTH]},
               {"type": "fluid_block", "lower": [0, 0], "upper": [WIDTH, DEPTH]}],
        boundary={"type": request.param}, viscosity={"type": "artificial", "alpha": 0.1},
        probes=[{"type": "energy", "interval": 0.05}],
        time={"end": 3.0, "output_interval": 1.0}, output={"path": str(out)})
    sim = Simulation(exp)
    result = sim.run()
    return request.param, sim, result, out


def test_interior_pressure_is_hydrostatic(settled):
    name, sim, result, _ = settled
    s = sim.state
    f = s.kind == 0
    x, y = s.pos[0, f], s.pos[1, f]
    p = sim.pressure()[f]
    surface = y.max() + 0.5 * DX  # the settled free surface
    ref = sim.ctx.rho0 * 9.81 * (surface - y)
    k = sim.ctx.support
    inner = (x > k) & (x < WIDTH - k) & (y > k) & (y < surface - k)
    l2 = np.sqrt(np.mean((p[inner] - ref[inner]) ** 2) / np.mean(ref[inner] ** 2))
    assert inner.sum() > 300
    assert l2 < 0.05, f"{name}: pressure L2 error {l2:.3f}"
    # the water neither gained nor lost height: volume is conserved to a layer of particles
    assert abs(surface - DEPTH) < DX


def test_transient_decays(settled):
    name, sim, result, out = settled
    cols, data = read_probe(out, "energy")
    t, ke = data[:, 0], data[:, 1]
    early = ke[t <= 0.6].max()
    late = ke[t >= 2.5].mean()
    assert early > 0.0
    assert late < 0.25 * early, f"{name}: KE {late:.3g} late vs {early:.3g} early"
    # quiescent: rms velocity well below the shallow-water speed sqrt(gH)
    mass = sim.state.mass[sim.state.kind == 0].sum()
    assert np.sqrt(2 * late / mass) < 0.01 * np.sqrt(9.81 * DEPTH)


def test_no_particle_crossed_a_wall(settled):
    name, sim, result, _ = settled
    assert result.status == "completed" and result.time >= 3.0
    s = sim.state
    f = s.kind == 0
    assert (s.pos[0, f] > 0).all() and (s.pos[0, f] < WIDTH).all() and (s.pos[1, f] > 0).all()
    assert not sim.rates.flags.any()
