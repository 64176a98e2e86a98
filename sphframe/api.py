"""Convenience entry points for scripts."""
from __future__ import annotations

from sphframe.experiment.config import load_experiment
from sphframe.run.simulation import Simulation


def run_experiment(path, overrides=(), probes=(), progress=None, **kwargs):
    """Load, validate, build and run an experiment file; returns (simulation, result)."""
    exp = load_experiment(path, overrides)
    sim = Simulation(exp, probes=probes, **kwargs)
    return sim, sim.run(progress=progress)
