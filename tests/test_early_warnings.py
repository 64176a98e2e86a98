"""Early warnings (sphframe.run.monitor): a run pushed past its envelope warns before it blows up, a
settled tank does not warn and is bit-identical without the monitor, warnings_as_errors stops the
run with the warning, and the monitor's numbers match a brute-force computation."""
import math

import h5py
import numpy as np
import pytest

from conftest import ROOT  # noqa: F401  (conftest pins one numba thread)
from sphframe.experiment.config import load_experiment, make_experiment
from sphframe.analysis.outcomes import classify
from sphframe.run.monitor import Settings, advice
from sphframe.run.simulation import Simulation, SimulationError

DAM_BREAK = str(ROOT / "examples" / "dam_break_2d.yaml")
# the first map's blow-up (docs/stability.md): L/dx = 10, c0 = 20 sqrt(gH), CFL 1.0 (test_stability_map's scene)
PUSHED = ["--set", "dx=0.0146", "--set", "time.end=0.06", "--set", "time.output_interval=0.03",
          "--set", "integrator.cfl=1.0", "--set", "preset=paper"]  # the paper's physics: its envelope is measured


def tank(path, **stability):
    """test_outcomes.py's settled tank (its compiled loop is shared)."""
    return make_experiment(name="tank", dx=0.02, sound_speed_coefficient=10.0, shepard_every=30,
                           scene=[{"type": "tank", "lower": [0, 0], "upper": [0.4, 0.3]},
                                  {"type": "fluid_block", "lower": [0, 0], "upper": [0.4, 0.2]}],
                           boundary={"type": "dynamic"}, viscosity={"type": "artificial"},
                           time={"end": 0.5, "output_interval": 0.25}, output={"path": str(path)},
                           stability=stability)


def test_a_run_pushed_past_its_envelope_warns_before_it_blows_up(tmp_path, capsys):
    from sphframe.cli import main

    out = tmp_path / "pushed.h5"
    assert main(["run", DAM_BREAK, *PUSHED, "-o", str(out), "--quiet"]) == 3
    err = capsys.readouterr().err
    printed = err.index("warning: max |rho/rho0 - 1| = ")
    assert printed < err.index("run stopped: ")
    assert "set integrator.cfl: 0.2 (today 1; " in err.splitlines()[err[:printed].count("\n")]
    c = classify(out)
    assert c.outcome == "blew_up" and "outside the band" in c.events["blew_up"][1]
    times = {q: t for q, t, _ in c.warnings}
    assert times["density"] < c.first("blew_up") and times["energy"] < c.first("blew_up")
    assert err.count("warning: max |rho/rho0") == 2  # printed once, and listed once in the summary
    with h5py.File(out) as f:
        assert f["warnings"].shape == (len(c.warnings), 6) and f.attrs["status"] == "failed"


def test_warnings_as_errors_stops_the_run_with_the_warning(tmp_path):
    exp = load_experiment(DAM_BREAK, [a for a in PUSHED if a != "--set"] + [
        "stability.warnings_as_errors=true", f"output.path={tmp_path / 'w.h5'}"])
    with pytest.raises(SimulationError, match=r"early warning \(stability.warnings_as_errors\): warning: "):
        Simulation(exp).run(warn=None)
    c = classify(tmp_path / "w.h5")
    assert c.outcome == "blew_up" and len(c.warnings) == 1
    quantity, t, line = c.warnings[0]
    assert c.first("blew_up") == pytest.approx(t, abs=1e-6) and t < 0.045  # the blow-up comes at 0.0515 s
    with h5py.File(tmp_path / "w.h5") as f:
        assert f.attrs["status"] == "failed" and line in f.attrs["message"] and len(f["snapshots"]) >= 1


def test_a_settled_tank_gives_no_warning_and_the_monitor_changes_nothing(tmp_path, capsys):
    watched = Simulation(tank(tmp_path / "on.h5", monitor_every=1))
    result = watched.run()
    assert result.status == "completed" and result.warnings == () and capsys.readouterr().err == ""
    assert classify(tmp_path / "on.h5").warnings == []
    reading = watched.read_monitor()  # far from every level, not just under them (closest pair 0.75 dx
    # with the default preset's h = 1.5 sqrt(2) dx; a clumping patch reads 0.515 dx, monitor.py)
    assert reading.density < 0.02 and reading.pair > 0.7 and reading.wall == 0
    assert abs(watched.energy_growth(reading)) < 0.01
    off = Simulation(tank(tmp_path / "off.h5", monitor_every=0))
    off.run()
    for name in ("pos", "vel", "rho"):
        assert np.array_equal(getattr(watched.state, name), getattr(off.state, name))


def _elastic(rho, rho0, B, gamma):
    """Internal energy per mass of the Tait fluid by quadrature of p / rho^2 (J/kg)."""
    r = np.linspace(rho0, rho, 2001)
    p = B * ((r / rho0) ** gamma - 1.0)
    return np.trapezoid(p / r**2, r)


def _segment_distance(p, a, b):
    t = np.clip(np.dot(p - a, b - a) / np.dot(b - a, b - a), 0.0, 1.0)
    return np.linalg.norm(p - (a + t * (b - a)))


@pytest.mark.parametrize("boundary", ["repulsive", "dynamic"])
def test_the_monitor_matches_a_brute_force_computation(boundary):
    dx = 0.05
    exp = make_experiment(name="m", dx=dx, boundary={"type": boundary}, stability={"warn_wall_distance": 0.3},
                          scene=[{"type": "tank", "lower": [0, 0], "upper": [0.5, 0.4]},
                                 {"type": "fluid_block", "lower": [0, 0], "upper": [0.5, 0.2]}],
                          time={"end": 1.0}, output={"path": None})
    sim = Simulation(exp)
    s, ctx = sim.state, sim.ctx
    fluid = np.flatnonzero(s.kind == 0)
    rng = np.random.default_rng(3)
    s.pos[:, fluid] += rng.uniform(-0.2, 0.2, (2, fluid.size)) * dx
    s.vel[:, fluid] = rng.normal(0.0, 0.3, (2, fluid.size))
    s.rho[fluid] *= 1.0 + rng.uniform(-0.03, 0.03, fluid.size)
    bed = np.flatnonzero((s.kind != 0) & (np.abs(s.normal[1] - 1.0) < 1e-12) & (np.abs(s.pos[0] - 0.25) < 0.15))
    bed = bed[s.pos[1, bed] == s.pos[1, bed].max()]  # the first layer
    bottom = fluid[(s.pos[1, fluid] < dx) & (np.abs(s.pos[0, fluid] - 0.25) < 0.15)][:3]
    s.pos[0, bottom] = s.pos[0, bed[[0, 2, 4]]] + 0.15 * dx  # three particles close to bed particles
    s.pos[1, bottom] = s.pos[1, bed[0]] + np.array([0.1, 0.15, 0.2]) * dx
    sim.update_neighbours()
    r = sim.read_monitor()

    dev = np.abs(s.rho[fluid] / ctx.rho0 - 1.0)
    assert r.density == dev.max() and r.density_at == fluid[np.argmax(dev)]
    d = np.linalg.norm(s.pos[:, fluid, None] - s.pos[:, None, fluid], axis=0) + np.diag(np.full(fluid.size, np.inf))
    assert r.pair == pytest.approx(d.min() / dx, rel=1e-12)
    assert r.pair_at in fluid[np.flatnonzero(d.min(axis=1) == d.min())]
    if boundary == "repulsive":  # distance to the tank's wall lines
        corners = np.array([[0, 0.4], [0, 0], [0.5, 0], [0.5, 0.4]], float)
        near = np.array([min(_segment_distance(s.pos[:, i], a, b) for a, b in zip(corners, corners[1:]))
                         for i in fluid])
    else:  # distance to the nearest wall particle
        walls = np.flatnonzero(s.kind != 0)
        near = np.linalg.norm(s.pos[:, fluid, None] - s.pos[:, None, walls], axis=0).min(axis=1)
    assert r.wall == np.count_nonzero(near < 0.3 * dx) >= 3
    assert r.wall_min == pytest.approx(near.min() / dx, rel=1e-9)
    g = np.asarray(ctx.gravity[:2])
    energy = sum(s.mass[i] * (0.5 * s.vel[:, i] @ s.vel[:, i] - g @ s.pos[:, i]
                              + _elastic(s.rho[i], ctx.rho0, ctx.B, ctx.gamma)) for i in fluid)
    assert r.energy == pytest.approx(energy, rel=1e-9)
    assert r.energy_at == fluid[np.argmax(np.sum(s.vel[:, fluid] ** 2, axis=0))]
    budget = np.sum(s.mass[fluid] * 9.81 * (s.pos[1, fluid] - s.pos[1, fluid].min())) \
        + 0.5 * np.sum(s.mass[fluid] * np.sum(s.vel[:, fluid] ** 2, axis=0))
    assert sim.monitor.budget(s) == pytest.approx(budget, rel=1e-12)
    assert math.isfinite(r.energy)


# ---- the early warnings' advice ---------------------------------------------------------------------
def test_the_advice_never_says_what_the_run_already_does_and_quotes_a_value():
    dam = load_experiment(ROOT / "examples" / "dam_break_2d.yaml", ["preset=paper"])  # CFL 0.2, repulsive walls, SPS
    dike = load_experiment(ROOT / "examples" / "dike_1to3_jonswap.yaml")  # CFL 0.3, dynamic walls
    assert "set boundary.coefficient: 0.8 (2x today's 0.4" in advice("wall", "line", dam)
    for q in ("density", "energy"):
        assert "integrator.cfl: 0.2" not in advice(q, "line", dam)  # it is 0.2 already
        assert advice(q, "particle", dike).startswith("set integrator.cfl: 0.2 (today 0.3")
    assert "boundary.type: dynamic" not in advice("pair", "particle", dike)
    assert advice("pair", "particle", dike).startswith("set viscosity.type: artificial")
    calm = Settings(cfl=0.2, fluid_like=True, boundary="dynamic", viscosity="artificial", density_diffusion=0.1)
    assert advice("energy", "particle", calm).startswith("set integrator.cfl: 0.1 (half today's 0.2)")
    assert advice("pair", "particle", calm).startswith("add the term tensile_correction with eps_neg: 0.4")
    tc = Settings(**{**calm.__dict__, "tensile_eps_neg": 0.4})
    assert advice("pair", "particle", tc).startswith("set the tensile_correction term's eps_neg: 0.8")


def test_the_default_levels_pass_the_example_dam_break_and_catch_the_blow_up():
    """The example dam break (L/dx = 40, CFL 0.2, read every step, 2026-12-24) reached max |rho/rho0 - 1|
    = 0.0755 at its impact on the far wall and a closest pair of 1.0e-4 dx, and completed; the CFL 1.0
    blow-up at L/dx = 10 passed 0.08 at 0.0395 s, 0.012 s before it left the band (docs/stability.md)."""
    from sphframe.experiment.config import Stability
    from sphframe.run.monitor import Reading, crossed_levels

    st = Stability()
    impact = Reading(density=0.0755, density_at=0, pair=1.0e-4, pair_at=0, wall=0, wall_at=0, wall_min=0.5,
                     energy=0.0, energy_at=0)
    assert crossed_levels(impact, st, 0.023, "line") == []
    blow_up = Reading(**{**impact.__dict__, "density": 0.0818})
    assert [q for q, *_ in crossed_levels(blow_up, st, 0.328, "line")] == ["density", "energy"]
