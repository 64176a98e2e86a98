"""The ensemble perturbation (``perturbation: {seed, fraction}``): a reproducible random displacement of
the initial fluid lattice; seed 0 is the unperturbed run, bit for bit."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from sphframe.experiment.config import load_experiment
from sphframe.run.simulation import Simulation

DAM_BREAK = Path(__file__).resolve().parents[1] / "examples" / "dam_break_2d.yaml"
SMALL = ["dx=0.0146", "probes=[]", "output.snapshots=false", "time.end=0.01"]


def _state(*extra):
    sim = Simulation(load_experiment(DAM_BREAK, SMALL + list(extra)))
    return sim.state


def test_seed_zero_is_the_unperturbed_lattice_bit_for_bit():
    plain, zero = _state(), _state("perturbation.seed=0", "perturbation.fraction=0.2")
    for name in ("pos", "vel", "rho", "mass", "kind"):
        assert np.array_equal(getattr(plain, name), getattr(zero, name)), name


def test_a_seed_moves_only_the_fluid_within_its_fraction_of_dx_and_is_reproducible():
    plain = _state()
    a, again, other = (_state(f"perturbation.seed={s}", "perturbation.fraction=0.1") for s in (7, 7, 8))
    fluid = plain.kind == 0
    assert np.array_equal(a.pos, again.pos) and not np.array_equal(a.pos, other.pos)
    shift = np.abs(a.pos - plain.pos)
    assert np.all(shift[:, ~fluid] == 0.0)  # walls stay where they are
    assert 0.05 * 0.0146 < shift[:, fluid].max() <= 0.1 * 0.0146 + 1e-15
    assert np.array_equal(a.pos0[:, fluid], a.pos[:, fluid])  # the paddles' and probes' rest positions follow
    # the density is hydrostatic at each particle's new depth: deeper particles are denser
    f = np.flatnonzero(fluid)
    deeper = a.pos[1, f] < plain.pos[1, f]
    assert np.all(a.rho[f][deeper] >= plain.rho[f][deeper])


@pytest.mark.parametrize("assignment, words", [
    ("perturbation.fraction=0.5", ["perturbation.fraction", "0.25"]),
    ("perturbation.seed=-1", ["perturbation.seed"]),
])
def test_a_bad_perturbation_is_one_line_naming_the_field(tmp_path, capsys, assignment, words):
    from sphframe.cli import main

    assert main(["validate", str(DAM_BREAK), "--set", assignment]) == 2
    err = capsys.readouterr().err
    assert "Traceback" not in err and all(w in err for w in words), err
