"""The free-surface gauge: exact for still water and for a prescribed sinusoidal surface built by hand
(particles laid out in columns carrying their volume), blind to spray above a gap, robust to the
lattice's position under the window, and clear errors for gauges placed out of the water."""
import math

import numpy as np
import pytest

from sphframe.experiment.config import ExperimentError, make_experiment
from sphframe.run.simulation import Simulation

H0, DX, LENGTH = 0.4, 0.02, 4.0
GAUGES = [0.7, 1.0, 1.33, 2.05, 2.5, 3.1]


@pytest.fixture(scope="module")
def tank():
    """A flat flume built but not run: the gauge only needs the particle arrays."""
    exp = make_experiment(
        name="gauge", dx=DX,
        scene=[{"type": "flume", "still_water_level": H0, "segments": [{"type": "flat", "length": LENGTH}]}],
        probes=[{"type": "gauge", "name": "g", "x": GAUGES, "interval": 0.01},
                {"type": "gauge", "name": "wide", "x": GAUGES, "window": 0.15, "interval": 0.01}],
        time={"end": 0.1})
    sim = Simulation(exp)
    return sim, sim.probes[0], sim.probes[1]


def lay_out_surface(sim, eta, n_rows=16):
    """Replace the fluid by columns dx apart, each with n_rows particles evenly spread from the bed to
    the surface H0 + eta(x), carrying their volume (density m / area): a discrete free surface."""
    s = sim.state
    f = np.flatnonzero(s.kind == 0)
    xs = (np.arange(int(LENGTH / DX)) + 0.5) * DX
    assert len(f) >= len(xs) * n_rows
    k = 0
    for x in xs:
        top = H0 + eta(x)
        dy = top / n_rows
        for j in range(n_rows):
            i = f[k]
            s.pos[0, i] = x
            s.pos[1, i] = (j + 0.5) * dy
            s.rho[i] = s.mass[i] / (DX * dy)
            k += 1
    for i in f[k:]:  # park the remaining particles far above the water, out of every column
        s.pos[0, i] = -10.0
        s.pos[1, i] = 0.0


def test_still_water_reads_zero_and_columns_are_named(tank):
    sim, g, _ = tank
    assert g.columns() == ["eta_x0.7", "eta_x1", "eta_x1.33", "eta_x2.05", "eta_x2.5", "eta_x3.1"]
    assert g.units() == ["m"] * len(GAUGES)
    # the rest state calibrates the bed: the column is H0 thick (the lattice is dx/2 off the bed)
    assert np.allclose(g._d0, H0, rtol=5e-3)
    assert np.allclose(g.sample(sim), 0.0, atol=1e-12)


def test_prescribed_sinusoid(tank):
    sim, g, wide = tank
    saved = sim.state.pos.copy(), sim.state.rho.copy()
    try:
        a, L = 0.03, 1.6  # amplitude 1.5 dx, wavelength 80 dx

        def eta(x):
            return a * math.cos(2 * math.pi * x / L + 0.4)

        lay_out_surface(sim, eta)
        got = np.asarray(g.sample(sim))
        want = np.array([eta(x) for x in GAUGES])
        # the kernel smooths over +-4 dx: attenuation (k R)^2 / 24 = 0.4 % here
        assert np.max(np.abs(got - want)) < 0.02 * DX, (got, want)
        # a wider window smooths more: still within 0.1 dx, and visibly attenuated at the crests
        got_w = np.asarray(wide.sample(sim))
        assert np.max(np.abs(got_w - want)) < 0.1 * DX
        # a uniform rise of the whole surface by 0.3 dx reads 0.3 dx everywhere
        lay_out_surface(sim, lambda x: 0.3 * DX)
        assert np.allclose(g.sample(sim), 0.3 * DX, atol=1e-3 * DX)
    finally:
        sim.state.pos[:], sim.state.rho[:] = saved


def test_spray_above_a_gap_is_ignored_but_a_connected_crest_counts(tank):
    sim, g, _ = tank
    s = sim.state
    saved = s.pos.copy(), s.rho.copy()
    try:
        lay_out_surface(sim, lambda x: 0.0)
        base = np.asarray(g.sample(sim))
        spare = np.flatnonzero((s.kind == 0) & (s.pos[0] < -5))
        # a droplet and a thin jet 3 dx above the water at the first gauge
        for n, i in enumerate(spare[:5]):
            s.pos[0, i] = GAUGES[0] + (n - 2) * DX
            s.pos[1, i] = H0 + 3 * DX
        spray = np.asarray(g.sample(sim))
        assert np.allclose(spray, base, atol=1e-12)
        # the same particles resting on the surface are water: the column rises by their volume
        for n, i in enumerate(spare[:5]):
            s.pos[1, i] = H0 + 0.5 * DX
        wet = np.asarray(g.sample(sim))
        assert wet[0] - base[0] == pytest.approx(5 * DX * DX * (1 / (5 * DX)), rel=0.15)  # ~ one dx layer
        assert np.allclose(wet[1:], base[1:], atol=1e-12)
    finally:
        s.pos[:], s.rho[:] = saved


def test_lattice_position_under_the_window_does_not_matter(tank):
    """Moving the whole lattice sideways by fractions of dx changes the reading by < 0.5 % of dx."""
    sim, g, _ = tank
    s = sim.state
    saved = s.pos.copy()
    try:
        f = s.kind == 0
        readings = []
        for shift in np.linspace(0.0, DX, 7):
            s.pos[0, f] = saved[0, f] + shift
            readings.append(g.thickness(sim).copy())
        readings = np.asarray(readings)
        assert np.ptp(readings, axis=0).max() < 0.005 * DX
    finally:
        s.pos[:] = saved


def test_gauge_on_dry_bed_or_outside_is_an_error():
    scene = [{"type": "flume", "still_water_level": 0.3,
              "segments": [{"type": "flat", "length": 1.0}, {"type": "slope", "ratio": 2, "to_freeboard": 0.2}]}]
    # refused when the experiment is validated (the gauge's placement check), before any particle is built
    with pytest.raises(ExperimentError, match=r"probes.0 \(type gauge\): the gauge at x = 1.8 m is not in the "
                                              r"water at rest .* move it into the still water \(x = 0 to 1.6 m\)"):
        make_experiment(name="dry", dx=0.02, scene=scene, time={"end": 0.1},
                        probes=[{"type": "gauge", "x": [0.5, 1.8]}])
    with pytest.raises(ExperimentError, match="distinct"):
        make_experiment(name="dup", dx=0.02, scene=scene, time={"end": 0.1},
                        probes=[{"type": "gauge", "x": [0.5, 0.5]}])
