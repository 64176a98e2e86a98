"""2D dam break (Koshizuka & Oka 1996 geometry): the surge front against the two experiments.

Both data sets are for a column twice as high as wide, compared in T = t sqrt(2g/L), Z = x/L, with
dynamic walls and artificial viscosity (the Pareto front of docs/records/performance.md's study).

* At L/dx = 20 (800 fluid particles, the test-sized resolution of the acceptance check) the front
  is within 10 % of every point of both data sets: measured worst 9.0 % (K&O) and 7.0 % (Martin &
  Moyce), RMS 4.6 % / 3.7 %.
* Refining makes the front lead the data more (worst 10.2 % at L/dx = 30, 14.1 % at 40, late in
  the record where K&O's front is ~10 % slower than Martin & Moyce's; docs/records/validation.md): the
  converged model runs ahead of these experiments, whose gates were lifted by hand and whose beds
  had friction the model does not have.  At L/dx = 40 the test holds the RMS error to 10 % and the
  worst point to 15 % (measured RMS 7.5 % / 8.3 %, worst 14.1 % / 13.3 %).
"""
import numpy as np
import pytest

from conftest import ROOT, load_csv
from sphframe.experiment.config import load_experiment
from sphframe.run.output import read_probe
from sphframe.run.simulation import Simulation

L = 0.146


# (L/dx, tolerance on the RMS error, tolerance on the worst point)
TOLERANCE = {20: (0.10, 0.10), 40: (0.10, 0.15)}


@pytest.fixture(scope="module", params=[20, 40], ids=["L/dx=20", "L/dx=40"])
def front(request, tmp_path_factory):
    out = tmp_path_factory.mktemp("db") / "db.h5"
    exp = load_experiment(ROOT / "examples" / "dam_break_2d.yaml",
                          ["preset=paper", "boundary.type=dynamic", "viscosity.type=artificial", "time.end=0.27",
                           f"dx={L / request.param}", "time.output_interval=0.27", f"output.path={out}"])
    sim = Simulation(exp)
    sim.run()
    _, data = read_probe(out, "front")
    T = data[:, 0] * np.sqrt(2 * 9.81 / L)
    return T, data[:, 1] / L, TOLERANCE[request.param], request.param


def test_front_starts_at_the_column_and_advances(front):
    T, Z, _, _ = front
    assert Z[0] == pytest.approx(1.0, abs=0.03)  # the last particle centre: dx/2 = 0.025 L in at L/dx = 20
    assert np.all(np.diff(Z) > -0.02)  # never retreats (beyond particle jitter)
    assert Z[-1] > 3.5


def test_front_against_koshizuka_oka(front):
    T, Z, (rms_tol, max_tol), _ = front
    ko = load_csv("koshizuka_oka_1996_front.csv")
    err = np.interp(ko["T"], T, Z) / ko["Z"] - 1.0
    assert np.sqrt(np.mean(err**2)) < rms_tol, np.round(err, 3)
    assert np.abs(err).max() < max_tol, np.round(err, 3)


def test_front_against_martin_moyce(front):
    T, Z, (rms_tol, max_tol), _ = front
    mm = load_csv("martin_moyce_1952_n2_2.csv")
    keep = mm["T"] <= T[-1]
    err = np.interp(mm["T"][keep], T, Z) / mm["Z"][keep] - 1.0
    assert keep.sum() >= 8
    assert np.sqrt(np.mean(err**2)) < rms_tol, np.round(err, 3)
    assert np.abs(err).max() < max_tol, np.round(err, 3)


@pytest.mark.parametrize("front", [20], indirect=True, ids=["L/dx=20"])
def test_fast_math_costs_no_accuracy_on_the_front(front, tmp_path):
    """The opt-in fast_math mode (pair loop with FMA contraction and reassociation) is not
    bit-identical to the strict default, but the front it computes stays within a tenth of a spacing
    of the strict run's and as close to the experiment (docs/records/performance.md)."""
    T, Z, (rms_tol, max_tol), res = front
    out = tmp_path / "fast.h5"
    exp = load_experiment(ROOT / "examples" / "dam_break_2d.yaml",
                          ["preset=paper", "boundary.type=dynamic", "viscosity.type=artificial", "time.end=0.27",
                           f"dx={L / res}", "time.output_interval=0.27", f"output.path={out}",
                           "fast_math=true"])
    Simulation(exp).run()
    _, data = read_probe(out, "front")
    Tf, Zf = data[:, 0] * np.sqrt(2 * 9.81 / L), data[:, 1] / L
    assert np.abs(np.interp(T, Tf, Zf) - Z).max() < 0.1 / res  # a tenth of a spacing (measured 0.001)
    ko = load_csv("koshizuka_oka_1996_front.csv")
    err = np.interp(ko["T"], Tf, Zf) / ko["Z"] - 1.0
    assert np.sqrt(np.mean(err**2)) < rms_tol and np.abs(err).max() < max_tol, np.round(err, 3)
