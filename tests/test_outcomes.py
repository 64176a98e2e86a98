"""The outcome classifier of stability maps, on run files built to show each outcome, and on real
stable runs that must not be flagged."""
import h5py
import numpy as np
import pytest

from sphframe.analysis.outcomes import classify, snapshot_measures

DX, RHO0 = 0.01, 1000.0


def lattice(n=20):
    x, y = np.meshgrid((np.arange(n) + 0.5) * DX, (np.arange(n) + 0.5) * DX, indexing="ij")
    return np.vstack([x.ravel(), y.ravel()])


def hydrostatic(pos):
    return RHO0 * (1.0 + 9.81 * (0.2 - pos[1]) / 100.0)  # a smooth, linear field


def write_run(path, snaps, status="completed", message="", lost=()):
    """A run file in sphframe's layout with the given (time, pos, rho) snapshots."""
    n = snaps[0][1].shape[1]
    with h5py.File(path, "w") as f:
        f.attrs.update(status=status, message=message, dx=DX, rho0=RHO0)
        f.create_dataset("particles/kind", data=np.zeros(n, np.int8))
        for k, (t, pos, rho) in enumerate(snaps):
            g = f.create_group(f"snapshots/{k:06d}")
            g.attrs["time"] = t
            g.create_dataset("pos", data=pos)
            g.create_dataset("rho", data=rho)
        f.create_dataset("lost", data=np.array([r[:6] for r in lost], float).reshape(-1, 6))
        f.create_dataset("lost_reason", data=[r[6] for r in lost], dtype=h5py.string_dtype())
    return path


def test_a_smooth_lattice_is_stable(tmp_path):
    pos = lattice()
    c = classify(write_run(tmp_path / "a.h5", [(0.0, pos, hydrostatic(pos)), (1.0, pos, hydrostatic(pos))]))
    assert c.outcome == "stable" and c.events == {}
    assert c.min_pair == pytest.approx(1.0) and c.max_noise < 1e-12


def test_noise_clumps_losses_crossings_and_blow_ups_are_each_seen_with_their_first_time(tmp_path):
    pos = lattice()
    rng = np.random.default_rng(1)
    noisy = hydrostatic(pos) * (1.0 + 3e-3 * rng.standard_normal(pos.shape[1]))
    c = classify(write_run(tmp_path / "n.h5", [(0.0, pos, hydrostatic(pos)), (0.5, pos, noisy)]))
    assert c.outcome == "noisy" and c.first("noisy") == 0.5 and 2e-3 < c.max_noise < 4e-3

    clumped = pos.copy()
    clumped[:, 1] = clumped[:, 0] + [0.3 * DX, 0.0]  # two particles 0.3 dx apart
    c = classify(write_run(tmp_path / "c.h5", [(0.0, pos, hydrostatic(pos)), (0.7, clumped, hydrostatic(pos))]))
    assert c.outcome == "clumped" and c.first("clumped") == 0.7 and c.min_pair == pytest.approx(0.3)

    left = (1.2, 10, 7, 0.5, 9.0, 0.0, "left the domain [0, 0]..[1, 1] m")
    c = classify(write_run(tmp_path / "l.h5", [(0.0, pos, hydrostatic(pos))], lost=[left]))
    assert c.outcome == "lost" and c.first("lost") == 1.2

    crossed = (2.5, 40, 9, 0.1, -0.01, 0.0, "crossed the wall at wall particle 401 ([0.1, 0.0] m, wall)")
    c = classify(write_run(tmp_path / "p.h5", [(0.0, pos, hydrostatic(pos))], lost=[left, crossed]))
    assert c.outcome == "penetrated" and c.first("penetrated") == 2.5 and c.first("lost") == 1.2

    c = classify(write_run(tmp_path / "s.h5", [(0.0, pos, hydrostatic(pos))], status="failed",
                           message="t = 0.31 s, step 99: fluid particle 3 at [0.1, 0.2] m: crossed the wall at ..."))
    assert c.outcome == "penetrated" and c.first("penetrated") == 0.31

    c = classify(write_run(tmp_path / "b.h5", [(0.0, pos, hydrostatic(pos)), (0.3, clumped, noisy)], status="failed",
                           message="t = 0.42 s, step 120: fluid particle 3: non-finite position (NaN/inf)"))
    assert c.outcome == "blew_up" and c.first("blew_up") == 0.42
    assert set(c.events) == {"blew_up", "clumped", "noisy"}


def test_a_paired_fraction_threshold_tells_a_few_close_pairs_from_bulk_pairing(tmp_path):
    from sphframe.analysis.outcomes import Thresholds

    pos = lattice()  # 400 particles
    one = pos.copy()
    one[:, 1] = one[:, 0] + [0.3 * DX, 0.0]  # one pair: 2 of 400 particles paired
    bulk = pos.copy()
    bulk[1, ::2] += 0.7 * DX  # every other particle (even row) 0.3 dx from the next row: all paired
    path = write_run(tmp_path / "c.h5", [(0.0, pos, hydrostatic(pos)), (0.5, one, hydrostatic(pos))])
    c = classify(path)
    assert c.outcome == "clumped" and c.max_paired == pytest.approx(2 / 400)
    assert classify(path, Thresholds(paired=0.01)).outcome == "stable"
    c = classify(write_run(tmp_path / "b.h5", [(0.0, pos, hydrostatic(pos)), (0.9, bulk, hydrostatic(pos))]),
                 Thresholds(paired=0.01))
    assert c.outcome == "clumped" and c.first("clumped") == 0.9 and c.max_paired == pytest.approx(1.0)


def test_measures_skip_removed_particles_and_need_two():
    pos = lattice(5)
    pos[:, 3] = np.nan  # a removed particle's snapshot position
    d, noise, paired = snapshot_measures(pos, hydrostatic(np.nan_to_num(pos)), DX, RHO0)
    assert d == pytest.approx(1.0)
    assert np.isnan(snapshot_measures(pos[:, :1], np.ones(1), DX, RHO0)[0])


def test_a_settled_tank_is_stable_and_its_metrics_say_so(tmp_path):
    from conftest import ROOT  # noqa: F401  (conftest pins one numba thread)
    from sphframe.analysis.run import read_run
    from sphframe.experiment.config import make_experiment
    from sphframe.run.simulation import Simulation
    from sphframe.studies.sweep import build_metrics

    exp = make_experiment(name="tank", dx=0.02, sound_speed_coefficient=10.0, shepard_every=30,
                          scene=[{"type": "tank", "lower": [0, 0], "upper": [0.4, 0.3]},
                                 {"type": "fluid_block", "lower": [0, 0], "upper": [0.4, 0.2]}],
                          boundary={"type": "dynamic"}, viscosity={"type": "artificial"},
                          time={"end": 0.5, "output_interval": 0.25}, output={"path": str(tmp_path / "t.h5")})
    Simulation(exp).run()
    c = classify(tmp_path / "t.h5")
    assert c.outcome == "stable", c.events
    run = read_run(tmp_path / "t.h5")
    outcome, pair, noise = build_metrics(["outcome", "min_pair_distance", "density_noise"])
    assert outcome.evaluate(run) == 0.0 and 0.5 < pair.evaluate(run) <= 1.0 and noise.evaluate(run) < 1e-3
