"""The Verlet neighbour list: its content, when it is rebuilt, and that the rates it gives are those
of a fresh list.

The list holds, for every particle, the others within support x (1 + skin); it is rebuilt once any
particle has moved half the skin since it was built, so that no pair can enter the support unseen.
"""
import numpy as np
import pytest

from conftest import ROOT
from sphframe.experiment.config import load_experiment
from sphframe.core.particles import FLUID
from sphframe.run.simulation import Simulation

L = 0.146


def _sim(*overrides):
    exp = load_experiment(ROOT / "examples" / "dam_break_2d.yaml",
                          ["dx=0.0073", "output.snapshots=false", "probes=[]", *overrides])  # the dx of test_restart, test_threads, test_terms: one compiled loop
    return Simulation(exp)


@pytest.fixture(scope="module", params=["repulsive", "dynamic"])
def sim(request):
    s = _sim(f"boundary.type={request.param}")
    s.sort_memory()
    for _ in range(5):  # a state in motion, not the lattice
        s.time += s.integrator.step(s)
    return s


def _brute_force_rows(sim):
    pos, kind = sim.state.pos, sim.state.kind
    d2 = ((pos[:, :, None] - pos[:, None, :]) ** 2).sum(axis=0)
    near = d2 < sim._list_radius**2
    np.fill_diagonal(near, False)
    fluid = kind == FLUID
    near[np.ix_(~fluid, ~fluid)] = False  # wall-wall pairs never interact
    if not sim.boundary.fluid_like:
        near[~fluid, :] = False  # repulsive wall particles take no part in the pair loop
    return [set(np.flatnonzero(row)) for row in near]


def _rates_copy(sim):
    r = sim.rates
    return r.acc.copy(), r.drho.copy(), r.sig.copy()


@pytest.mark.parametrize("jitter", [0.0, 1.0], ids=["as run", "jittered"])
def test_list_holds_exactly_the_pairs_within_support_plus_skin(sim, jitter):
    """Also with the fluid jittered by up to a particle spacing, so that every offset of a particle
    within its cell occurs (pairs beyond the support but inside the skin lie up to two cells of side
    support apart: the cells must be as large as the listed radius)."""
    pos0 = sim.state.pos.copy()
    fluid = sim.state.kind == FLUID
    rng = np.random.default_rng(7)
    try:
        sim.state.pos[:, fluid] += jitter * sim.ctx.dx * rng.uniform(-1.0, 1.0, (2, fluid.sum()))
        sim.invalidate_neighbours()
        sim.update_neighbours()
        expected = _brute_force_rows(sim)
        got = [set(sim._nbr[i, :sim._nnb[i]].tolist()) for i in range(sim.state.n)]
        assert got == expected
        assert sum(map(len, expected)) > 10 * sim.state.count(FLUID)  # not vacuous
    finally:
        sim.state.pos[...] = pos0
        sim.invalidate_neighbours()


def test_list_is_kept_below_half_the_skin_and_rebuilt_beyond(sim):
    slack = 0.5 * sim.exp.neighbour_skin * sim.ctx.support  # half the skin
    pos0 = sim.state.pos.copy()
    i = int(np.flatnonzero(sim.state.kind == FLUID)[0])
    try:
        sim.invalidate_neighbours()
        sim.compute_rates()
        builds = sim.list_builds
        tau = sim.rates.tau.copy()  # the SPS stress is lagged: each evaluation uses the last one's
        sim.state.pos[0, i] = pos0[0, i] + 0.99 * slack
        sim.compute_rates()
        assert sim.list_builds == builds  # kept
        kept = _rates_copy(sim)
        sim.state.pos[0, i] = pos0[0, i] + 1.01 * slack
        sim.compute_rates()
        assert sim.list_builds == builds + 1  # rebuilt
        sim.state.pos[0, i] = pos0[0, i] + 0.99 * slack
        sim.invalidate_neighbours()
        sim.rates.tau[...] = tau
        sim.compute_rates()  # the state of `kept` with a fresh list: the same rates
        for a, b in zip(kept, _rates_copy(sim)):
            np.testing.assert_allclose(a, b, rtol=1e-12, atol=1e-12 * np.abs(b).max())
    finally:
        sim.state.pos[...] = pos0
        sim.invalidate_neighbours()


def test_a_particle_arriving_from_beyond_the_list_is_seen(sim):
    """Move a fluid particle next to a far one: the displacement forces a rebuild, and the newcomer
    acts on its new neighbour as a fresh list says."""
    s = sim.state
    pos0 = s.pos.copy()
    fluid = np.flatnonzero(s.kind == FLUID)
    a, b = int(fluid[0]), int(fluid[-1])
    try:
        sim.invalidate_neighbours()
        sim.compute_rates()
        assert b not in set(sim._nbr[a, :sim._nnb[a]].tolist())
        before = sim.rates.acc[:, a].copy()
        tau = sim.rates.tau.copy()  # the SPS stress is lagged: each evaluation uses the last one's
        s.pos[:, b] = s.pos[:, a] + np.array([0.3, 0.2]) * sim.ctx.dx
        sim.compute_rates()
        assert b in set(sim._nbr[a, :sim._nnb[a]].tolist())
        after = sim.rates.acc[:, a].copy()
        assert np.abs(after - before).max() > 0.01 * np.abs(before).max()
        sim.invalidate_neighbours()
        sim.rates.tau[...] = tau
        sim.compute_rates()
        np.testing.assert_allclose(sim.rates.acc[:, a], after, rtol=1e-12)
    finally:
        s.pos[...] = pos0
        sim.invalidate_neighbours()


def test_rows_that_overflow_are_widened():
    sim = _sim()
    sim.sort_memory()
    sim.compute_rates()
    ref = _rates_copy(sim)
    sim._nbr = np.zeros((sim.state.n, 3), np.uint32)  # far too narrow
    sim.invalidate_neighbours()
    sim.compute_rates()
    assert sim._nbr.shape[1] > sim._nnb.max() > 3
    for a, b in zip(ref, _rates_copy(sim)):
        np.testing.assert_array_equal(a, b)


def test_zero_skin_rebuilds_at_every_evaluation():
    sim = _sim("neighbour_skin=0")
    sim.sort_memory()
    for _ in range(3):
        sim.time += sim.integrator.step(sim)
    assert sim.list_builds == sim.evaluations == 6


def test_memory_is_sorted_when_the_list_is_due_anyway():
    sim = _sim("resort_every=2")
    sim.sort_memory()
    every = sim.exp.resort_every
    sim.time += sim.integrator.step(sim)
    sim.step_count = every  # due, but the list was just built
    sorted_at = sim._sorted_at
    sim.sort_memory_if_due()
    assert sim._sorted_at == sorted_at
    sim.state.pos[0, np.flatnonzero(sim.state.kind == FLUID)[0]] += 1.1 * np.sqrt(sim._list_slack2)
    sim.sort_memory_if_due()  # due and the list is stale: sorted now
    assert sim._sorted_at == every
    sim.compute_rates()
    sim.step_count = every + 4 * every  # the list fresh, but 4 x resort_every steps since the sort
    sim.sort_memory_if_due()
    assert sim._sorted_at == 5 * every
