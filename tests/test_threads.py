"""Gather loops own particle i: the rates do not depend on the number of threads (bitwise)."""
import numba
import numpy as np
import pytest

from conftest import ROOT
from sphframe.config import load_experiment
from sphframe.simulation import Simulation


@pytest.mark.skipif(numba.config.NUMBA_NUM_THREADS < 2, reason="needs two numba threads")
def test_two_threads_give_the_same_rates():
    exp = load_experiment(ROOT / "examples" / "dam_break_2d.yaml", ["dx=0.0073", "time.end=0.01"])
    sim = Simulation(exp)
    for _ in range(5):  # some motion, so that every term is non-zero
        sim.time += sim.integrator.step(sim)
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
