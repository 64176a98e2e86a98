"""Gather loops own particle i: results do not depend on the number of threads (bitwise), nor on
whether the loops were compiled serially (one-thread runs) or in parallel."""
import numba
import numpy as np
import pytest

from conftest import ROOT
from sphframe.experiment.config import load_experiment
from sphframe.run.simulation import Simulation

pytestmark = pytest.mark.skipif(numba.config.NUMBA_NUM_THREADS < 2, reason="needs two numba threads")


def _sim(threads):
    numba.set_num_threads(threads)
    try:
        return Simulation(load_experiment(ROOT / "examples" / "dam_break_2d.yaml", ["dx=0.0073", "time.end=0.01"]))
    finally:
        numba.set_num_threads(1)


def _steps(sim, threads, n):
    numba.set_num_threads(threads)
    try:
        for _ in range(n):
            sim.time += sim.integrator.step(sim)
    finally:
        numba.set_num_threads(1)
    s = sim.state
    return [a.copy() for a in (s.pos, s.vel, s.rho, sim.rates.tau)]


def test_two_threads_give_the_same_rates():
    sim = _sim(2)
    assert sim.physics.rates.targetoptions.get("parallel")
    _steps(sim, 2, 5)  # some motion, so that every term is non-zero
    results = []
    tau_in = sim.rates.tau.copy()  # the lagged SPS stress is an input as well as an output
    try:
        for threads in (1, 2):
            numba.set_num_threads(threads)
            sim.rates.tau[...] = tau_in
            sim.compute_rates()
            r = sim.rates
            results.append([a.copy() for a in (r.acc, r.drho, r.tau, r.sig)])
    finally:
        numba.set_num_threads(1)
    for a, b in zip(*results):
        assert np.array_equal(a, b)
    assert np.abs(results[0][2]).max() > 0  # the SPS stress is exercised


def test_serial_loops_of_one_thread_runs_equal_the_parallel_ones():
    serial, parallel = _sim(1), _sim(2)
    assert not serial.physics.rates.targetoptions.get("parallel")
    assert parallel.physics.rates.targetoptions.get("parallel")
    a, b = _steps(serial, 1, 40), _steps(parallel, 2, 40)
    for x, y in zip(a, b):
        assert np.array_equal(x, y)
    assert np.abs(a[1]).max() > 0.01  # the column has started to fall
