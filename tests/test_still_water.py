"""Hydrostatic tank, with the walls of each boundary plugin: after settling, the interior pressure is
rho g (H - y) to 5 % (L2 over particles), the initial transient decays, and no particle crosses a
wall (the run checks that every step and would raise)."""
import json

import numpy as np
import pytest

from sphframe.experiment.config import make_experiment
from sphframe.run.output import read_probe
from sphframe.run.simulation import Simulation

WIDTH, DEPTH, DX = 0.4, 0.3, 0.0125


# (boundary, delta-SPH coefficient): density diffusion must leave the hydrostatic state alone
@pytest.fixture(scope="module", params=[("repulsive", 0.0), ("dynamic", 0.0), ("dynamic", 0.1)],
                ids=["repulsive", "dynamic", "dynamic-ddt"])
def settled(request, tmp_path_factory):
    boundary, delta = request.param
    out = tmp_path_factory.mktemp("still") / f"{boundary}{delta}.h5"
    exp = make_experiment(
        name="still_water", preset="paper", dx=DX, sound_speed_coefficient=10.0, shepard_every=30,
        scene=[{"type": "tank", "lower": [0, 0], "upper": [WIDTH, 1.5 * DEPTH]},
               {"type": "fluid_block", "lower": [0, 0], "upper": [WIDTH, DEPTH]}],
        boundary={"type": boundary}, density_diffusion=delta, viscosity={"type": "artificial", "alpha": 0.1},
        probes=[{"type": "energy", "interval": 0.05}],
        time={"end": 3.0, "output_interval": 1.0}, output={"path": str(out)})
    sim = Simulation(exp)
    result = sim.run()
    return f"{boundary}, delta = {delta}", sim, result, out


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


@pytest.mark.parametrize("boundary", ["repulsive", "dynamic"])
def test_wall_crossing_is_caught_beyond_the_tolerance_only(boundary):
    """A fluid particle a few hundredths of dx behind the bed line (a jet grazing a crest edge) is
    not a crossing; one more than half a particle spacing behind it is, and the run stops
    naming that particle and the wall particle it went through."""
    from sphframe.run.simulation import SimulationError

    exp = make_experiment(
        name="cross", dx=0.05, boundary={"type": boundary},
        scene=[{"type": "tank", "lower": [0, 0], "upper": [0.5, 0.4]},
               {"type": "fluid_block", "lower": [0, 0], "upper": [0.5, 0.2]}],
        time={"end": 1.0}, output={"path": None})
    sim = Simulation(exp)
    s = sim.state
    fluid = np.flatnonzero(s.kind == 0)
    bed = np.flatnonzero((s.kind != 0) & (np.abs(s.normal[1] - 1.0) < 1e-12))
    line = s.pos[1, bed].max() + (0.5 * 0.05 if boundary == "dynamic" else 0.0)  # the bed's wall line
    i = fluid[np.argmin(np.abs(s.pos[0, fluid] - 0.25) + s.pos[1, fluid])]  # a bottom particle mid-tank
    x_wall = s.pos[0, bed][np.argmin(np.abs(s.pos[0, bed] - s.pos[0, i]))]
    s.pos[0, i] = x_wall
    s.pos[1, i] = line - 0.2 * 0.05
    sim.compute_rates()
    sim.check()  # a graze: no error
    s.pos[1, i] = line - 0.6 * 0.05
    sim.compute_rates()
    with pytest.raises(SimulationError, match=rf"fluid particle {int(s.pid[i])} .*crossed the wall"):
        sim.check()


@pytest.mark.parametrize("boundary", [{"type": "repulsive"}, {"type": "dynamic", "layers": 1}],
                         ids=["repulsive", "dynamic"])
def test_fluid_behind_a_thin_wall_is_not_a_crossing(boundary):
    """Water under a thin plate (the pocket of a recurve wall under its crown) lies behind the
    plate's upper face: 2.5 dx below the plate line it is not a crossing, 1 dx below it is."""
    from sphframe.run.simulation import SimulationError

    dx = 0.05
    exp = make_experiment(
        name="plate", dx=dx, boundary=boundary,
        scene=[{"type": "tank", "lower": [0, 0], "upper": [1.0, 0.8]},
               {"type": "fluid_block", "lower": [0, 0], "upper": [1.0, 0.3]},
               {"type": "wall", "points": [[0.3, 0.6], [0.7, 0.6]]}],  # fluid side up
        time={"end": 1.0}, output={"path": None})
    sim = Simulation(exp)
    s = sim.state
    i = np.flatnonzero(s.kind == 0)[np.argmax(s.pos[1, s.kind == 0])]  # a surface particle
    s.pos[0, i] = 0.5  # a drop thrown up under the plate
    s.pos[1, i] = 0.6 - 2.5 * dx
    sim.compute_rates()
    sim.check()  # under the plate: no error
    s.pos[1, i] = 0.6 - 1.0 * dx
    sim.compute_rates()
    with pytest.raises(SimulationError, match=rf"fluid particle {int(s.pid[i])} .*crossed the wall"):
        sim.check()


def test_lost_particles_can_be_removed_instead_of_stopping(tmp_path):
    """stability.lost_particles: remove -- a particle pushed through the bed (and one thrown out of
    the domain) is taken out: the run goes on, the removals are in the output's `lost` table with
    the reason, the fluid mass drops by exactly their mass, their snapshot positions are NaN; past
    max_lost_fraction the run stops naming that field."""
    import h5py

    from sphframe.run.simulation import SimulationError

    def build(path, max_lost):
        exp = make_experiment(
            name="lost", dx=0.05, stability={"lost_particles": "remove", "max_lost_fraction": max_lost},
            scene=[{"type": "tank", "lower": [0, 0], "upper": [0.5, 0.4]},
                   {"type": "fluid_block", "lower": [0, 0], "upper": [0.5, 0.2]}],
            probes=[{"type": "monitor", "interval": 0.01}],
            time={"end": 0.02, "output_interval": 0.01}, output={"path": str(path)})
        return Simulation(exp)

    sim = build(tmp_path / "lost.h5", 0.05)  # 40 fluid particles: up to 2 may go
    s = sim.state
    fluid = np.flatnonzero(s.kind == 0)
    a, b = fluid[0], fluid[-1]
    pid_a, pid_b = int(s.pid[a]), int(s.pid[b])
    bed = np.flatnonzero((s.kind != 0) & (np.abs(s.normal[1] - 1.0) < 1e-12))
    s.pos[:, a] = [s.pos[0, bed[len(bed) // 2]], s.pos[1, bed].max() - 0.03]  # 0.6 dx behind the bed
    s.pos[1, b] = 5.0  # far above the domain
    mass0, mass_lost = s.mass[s.kind == 0].sum(), s.mass[a] + s.mass[b]
    result = sim.run()
    assert result.status == "completed" and result.lost == 2
    with h5py.File(tmp_path / "lost.h5") as f:
        lost = f["lost"][...]
        reasons = [r.decode() if isinstance(r, bytes) else r for r in f["lost_reason"][...]]
        assert sorted(lost[:, 2].astype(int).tolist()) == sorted([pid_a, pid_b])
        assert any("crossed the wall" in r for r in reasons) and any("left the domain" in r for r in reasons)
        assert f.attrs["n_lost"] == 2
        last = f["snapshots"][sorted(f["snapshots"])[-1]]["pos"][...]
        assert np.isnan(last[:, [pid_a, pid_b]]).all() and np.isfinite(np.delete(last, [pid_a, pid_b], 1)).all()
        cols = json.loads(f["probes/monitor"].attrs["columns"])
        mon = f["probes/monitor"][...]
    m = mon[:, cols.index("fluid_mass")]
    assert m[0] == pytest.approx(mass0, rel=1e-12) and m[-1] == pytest.approx(mass0 - mass_lost, rel=1e-12)
    from sphframe.analysis.run import analyse_run

    notes = analyse_run(tmp_path / "lost.h5", verbose=False).notes
    volume = mass_lost / 1000.0
    assert any(f"2 fluid particles were removed" in n and f"{volume:.4g} m^3/m" in n for n in notes), notes
    # one removal too many: a clear stop that names the limit
    sim = build(tmp_path / "lost2.h5", 0.0)
    sim.state.pos[1, np.flatnonzero(sim.state.kind == 0)[-1]] = 5.0
    with pytest.raises(SimulationError, match=r"1 fluid particles removed.*stability.max_lost_fraction"):
        sim.run()


def test_the_verlet_integrator_keeps_the_tank_still(tmp_path):
    """One force evaluation per step (integrator verlet, a corrective step every 40) holds the tank of
    the `dynamic-ddt` case above to the same bounds, on a coarser lattice (dx = 0.025 m, 192 fluid
    particles, 3 s: a few seconds).  Measured 2026-12-24: pressure L2 1.8 % (predictor-corrector 1.4 %),
    late/early kinetic energy 0.08 (0.09), at half the evaluations (docs/records/validation.md)."""
    dx = 0.025
    out = tmp_path / "verlet.h5"
    exp = make_experiment(
        name="still_water", preset="paper", dx=dx, sound_speed_coefficient=10.0, shepard_every=30,
        scene=[{"type": "tank", "lower": [0, 0], "upper": [WIDTH, 1.5 * DEPTH]},
               {"type": "fluid_block", "lower": [0, 0], "upper": [WIDTH, DEPTH]}],
        boundary={"type": "dynamic"}, density_diffusion=0.1, viscosity={"type": "artificial", "alpha": 0.1},
        integrator={"type": "verlet"}, probes=[{"type": "energy", "interval": 0.05}],
        time={"end": 3.0, "output_interval": 3.0}, output={"path": str(out)})
    sim = Simulation(exp)
    result = sim.run()
    assert result.status == "completed" and sim.evaluations == sim.step_count
    s = sim.state
    f = s.kind == 0
    x, y = s.pos[0, f], s.pos[1, f]
    p = sim.pressure()[f]
    surface = y.max() + 0.5 * dx
    ref = sim.ctx.rho0 * 9.81 * (surface - y)
    k = sim.ctx.support
    inner = (x > k) & (x < WIDTH - k) & (y > k) & (y < surface - k)
    l2 = np.sqrt(np.mean((p[inner] - ref[inner]) ** 2) / np.mean(ref[inner] ** 2))
    assert inner.sum() > 60
    assert l2 < 0.05, f"pressure L2 error {l2:.3f}"
    assert abs(surface - DEPTH) < dx
    t, ke = read_probe(out, "energy")[1][:, :2].T
    early, late = ke[t <= 0.6].max(), ke[t >= 2.5].mean()
    assert early > 0.0 and late < 0.25 * early, f"KE {late:.3g} late vs {early:.3g} early"
    assert np.sqrt(2 * late / s.mass[f].sum()) < 0.01 * np.sqrt(9.81 * DEPTH)
    assert (x > 0).all() and (x < WIDTH).all() and (y > 0).all() and not sim.rates.flags.any()
