"""The walls' friction (``boundary.viscosity_factor`` of dynamic walls): the viscous force of wall
particles on the fluid is scaled by the factor, 0 leaves free slip, and the fluid-fluid part is
untouched."""
import numpy as np
import pytest

from sphframe.experiment.config import ExperimentError, make_experiment
from sphframe.run.simulation import Simulation

DX = 0.02


def _acc(factor, viscosity):
    """Fluid accelerations of a layer sliding at 0.5 m/s over the bed of a tank of dynamic walls,
    without gravity (so without pressure: every density is rho0)."""
    exp = make_experiment(
        name="slide", dx=DX, sound_speed=20.0, gravity=[0.0, 0.0], density_diffusion=0.0,
        scene=[{"type": "tank", "lower": [0, 0], "upper": [0.4, 0.4]},
               {"type": "fluid_block", "lower": [0, 0], "upper": [0.4, 0.3]}],
        boundary={"type": "dynamic", "viscosity_factor": factor}, viscosity=viscosity,
        time={"end": 1.0}, output={"snapshots": False})
    sim = Simulation(exp)
    s = sim.state
    fluid = s.kind == 0
    s.vel[0, fluid] = 0.5
    sim.compute_rates()
    return sim.rates.acc[:, fluid].copy(), s.pos[:, fluid].copy()


def test_the_walls_viscous_force_scales_with_the_factor_and_vanishes_at_0():
    """Uniform velocity, no pressure, laminar viscosity: the only force is the walls' friction.  The
    bed drags the sliding layer at factor 1, half as hard at 0.5, not at all at 0 (free slip).  (The
    factor scales whatever the viscosity's pair term returns, SPS's too: one line of the engine.)"""
    laminar = {"type": "laminar", "nu": 1.0e-3}
    full, pos = _acc(1.0, laminar)
    none, _ = _acc(0.0, laminar)
    half, _ = _acc(0.5, laminar)
    bed = pos[1] < 1.5 * DX
    assert (full[0, bed] < 0.0).all()
    assert np.abs(none).max() == 0.0
    np.testing.assert_allclose(half, 0.5 * full, rtol=1e-12, atol=0.0)


def test_a_factor_outside_0_1_names_the_field():
    with pytest.raises(ExperimentError, match="viscosity_factor"):
        make_experiment(name="bad", dx=DX, scene=[{"type": "tank", "lower": [0, 0], "upper": [0.4, 0.4]}],
                        boundary={"type": "dynamic", "viscosity_factor": 1.5})
