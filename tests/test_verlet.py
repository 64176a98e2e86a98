"""The Verlet integrator (``integrator.type: verlet``, Monaghan 1992 with DualSPHysics' corrective step):
one force evaluation per step, the leapfrog and corrective updates as written, the corrective step
every ``corrective_every`` steps, its history (v^{n-1}, rho^{n-1}) carried through the memory sort and
reset for relocated particles, and a bad ``corrective_every`` refused in one line.  A still tank kept
still: tests/test_still_water.py (the ``verlet`` case); resume bit for bit: tests/test_restart.py."""
import numpy as np
import pytest

from conftest import ROOT
from sphframe.errors import ExperimentError
from sphframe.experiment.config import load_experiment
from sphframe.run.simulation import Simulation

DAM = ROOT / "examples" / "dam_break_2d.yaml"


def _sim(*overrides):
    exp = load_experiment(DAM, ["dx=0.0073", "output.snapshots=false", "probes=[]", "output.path=null",
                                *overrides])  # the dx of test_restart and test_neighbour_list
    return Simulation(exp)


def test_one_evaluation_per_step_and_a_corrective_step_every_n():
    sim = _sim("integrator.type=verlet", "integrator.corrective_every=5")
    assert type(sim.integrator).evaluations_per_step == 1
    corrective = []
    for _ in range(23):
        sim.model.step()
        corrective.append(sim.integrator.corrective)
    assert sim.step_count == sim.evaluations == 23
    assert [k for k, c in enumerate(corrective) if c] == [0, 5, 10, 15, 20]  # the first step included
    assert sim.integrator.corrective_steps == 5 and sim.integrator.count == 23
    pc = _sim("integrator.type=predictor_corrector")
    for _ in range(3):
        pc.model.step()
    assert pc.evaluations == 2 * pc.step_count == 6


def test_the_updates_are_leapfrog_and_corrective_with_the_rates_of_the_one_evaluation():
    sim = _sim("integrator.type=verlet", "integrator.corrective_every=3")
    s, r, integ = sim.state, sim.rates, sim.integrator
    fluid = s.kind == 0
    wall = ~fluid
    for k in range(6):
        pos, vel, rho = s.pos.copy(), s.vel.copy(), s.rho.copy()
        vel_m1, rho_m1, dt_m1 = integ.vel_m1.copy(), integ.rho_m1.copy(), integ.dt_m1
        dt = integ.step(sim.model)  # the step alone (no settling phase, filter or checks)
        sim.model.time += dt
        assert dt == integ.time_step(sim.model)  # dt from the rates the step evaluated
        acc, drho = r.acc[:, fluid], r.drho
        if k % 3 == 0:  # corrective: v^{n+1} = v^n + dt a^n
            assert integ.corrective
            assert np.array_equal(s.vel[:, fluid], vel[:, fluid] + dt * acc)
            expect_rho = rho + dt * drho
        else:  # leapfrog over t^{n+1} - t^{n-1}
            assert not integ.corrective
            assert np.array_equal(s.vel[:, fluid], vel_m1[:, fluid] + (dt_m1 + dt) * acc)
            expect_rho = rho_m1 + (dt_m1 + dt) * drho
        assert np.array_equal(s.rho[fluid], expect_rho[fluid])
        assert np.array_equal(s.rho[wall], np.maximum(expect_rho[wall], sim.ctx.rho0))  # dynamic walls
        u = vel[:, fluid] + (r.xsph[:, fluid] if sim.use_xsph else 0.0)
        assert np.array_equal(s.pos[:, fluid], pos[:, fluid] + (dt * u + 0.5 * dt * dt * acc))
        assert np.array_equal(integ.vel_m1, vel) and np.array_equal(integ.rho_m1, rho)
        assert integ.dt_m1 == dt
    assert sim.evaluations == 6


def test_the_history_follows_the_memory_sort_and_is_reset_for_relocated_particles():
    sim = _sim("integrator.type=verlet")
    for _ in range(4):
        sim.model.step()
    integ, s = sim.integrator, sim.state
    by_pid = {int(p): (integ.vel_m1[:, i].copy(), integ.rho_m1[i]) for i, p in enumerate(s.pid)}
    rng = np.random.default_rng(1)
    s.pos[:, s.kind == 0] += rng.uniform(-1e-3, 1e-3, s.pos[:, s.kind == 0].shape)  # a new cell order
    sim.sort_memory()
    assert not np.array_equal(s.pid, np.sort(s.pid))  # the memory order did change
    for i, p in enumerate(s.pid):
        v, rho = by_pid[int(p)]
        assert np.array_equal(integ.vel_m1[:, i], v) and integ.rho_m1[i] == rho
    moved = np.flatnonzero(s.kind == 0)[:7]
    sim.relocated(moved)  # what a return pump does after placing particles
    assert np.array_equal(integ.vel_m1[:, moved], s.vel[:, moved])
    assert np.array_equal(integ.rho_m1[moved], s.rho[moved])


@pytest.mark.parametrize("value,why", [("0", "greater than or equal to 1"), ("-3", "greater than or equal to 1"),
                                       ("2.5", "valid integer"), ("true", "a boolean, not a number")])
def test_a_bad_corrective_every_is_one_line_of_the_report(capsys, value, why):
    """`sphframe validate` exits 2 with the report: its header and one line, the field's, no traceback."""
    from sphframe.cli import main

    code = main(["validate", str(DAM), "--set", "integrator.type=verlet", "--set",
                 f"integrator.corrective_every={value}"])
    err = capsys.readouterr().err
    lines = err.rstrip("\n").split("\n")
    assert code == 2 and err.startswith("error:") and "Traceback" not in err, err
    assert len(lines) == 2 and lines[1].strip().startswith("integrator.corrective_every (type verlet):"), err
    assert why in lines[1], err
    with pytest.raises(ExperimentError, match="integrator.corrective_every"):
        load_experiment(DAM, ["integrator.type=verlet", f"integrator.corrective_every={value}"])
