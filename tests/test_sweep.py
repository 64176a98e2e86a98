"""Sweeps on Dask: points, keys, metrics, caching, invalid points, a killed worker, concurrent
compilation of one loop in two workers (loopback only: LocalClusters of 2 worker processes)."""
import csv
import json
import os
import platform
import random
import shutil
import signal
import threading
import time

import numba
import numpy as np
import pytest

from conftest import ROOT
from sphframe.experiment.config import ExperimentError
from sphframe.studies.sweep import (SweepSpec, _Cluster, _outcome, describe_run, expand, parse_axis, parse_metric, prepare,
                            run_sweep)

DAM = str(ROOT / "examples" / "dam_break_2d.yaml")
TINY = ["dx=0.0073", "time.end=0.03", "time.output_interval=0.03"]  # 800 fluid particles, ~0.5 s a run


def spec(**kw):
    return SweepSpec(**{"experiment": DAM, "set": TINY, "workers": 2, **kw})


def read_table(path):
    with open(path) as f:
        return list(csv.DictReader(f))


# ---- points and keys (no cluster) ------------------------------------------------------------------
def test_grid_zip_and_method_axes_expand_in_order():
    s = spec(grid={"integrator.cfl": [0.2, 0.3], "dx": [0.01, 0.0073]}, methods={"a": [], "b": ["xsph_epsilon=0.5"]})
    points = expand(s)
    assert len(points) == 8
    assert points[0].values == {"method": "a", "integrator.cfl": 0.2, "dx": 0.01}
    assert points[-1].values == {"method": "b", "integrator.cfl": 0.3, "dx": 0.0073}
    assert points[-1].overrides == TINY + ["xsph_epsilon=0.5", "integrator.cfl=0.3", "dx=0.0073"]
    zipped = expand(spec(grid={"integrator.cfl": [0.2, 0.3], "dx": [0.01, 0.0073]}, zip=True))
    assert [p.values for p in zipped] == [{"integrator.cfl": 0.2, "dx": 0.01}, {"integrator.cfl": 0.3, "dx": 0.0073}]
    with pytest.raises(ExperimentError, match="same number of values"):
        expand(spec(grid={"integrator.cfl": [0.2, 0.3], "dx": [0.01]}, zip=True))


def test_run_key_follows_the_physics_not_the_output_path():
    s = spec(grid={"integrator.cfl": [0.2, 0.2, 0.3]},
             set=TINY + ["output.path=/somewhere/else.h5", "output.overwrite=false"])
    points = expand(s)
    prepare(points, s, ".")
    other = expand(spec(grid={"integrator.cfl": [0.2]}))
    prepare(other, spec(), ".")
    assert len(points[0].key) == 16
    assert points[0].key == points[1].key == other[0].key  # output settings are not part of the run
    assert points[2].key != points[0].key


def test_invalid_points_and_bad_metrics_are_reported_not_raised():
    s = spec(grid={"integrator.cfl": [0.2, -1.0]})
    points = expand(s)
    prepare(points, s, ".")
    assert points[0].error == "" and points[1].experiment is None
    assert "integrator.cfl" in points[1].error and "greater than 0" in points[1].error
    assert parse_axis("dx=0.02,0.01") == ("dx", [0.02, 0.01])
    assert parse_metric("gauge_height:column=eta_x6,n1=3") == {"type": "gauge_height", "column": "eta_x6", "n1": 3}
    from sphframe.studies.sweep import build_metrics

    with pytest.raises(ExperimentError, match="unknown metric type 'nope'"):
        build_metrics(["nope"])
    with pytest.raises(ExperimentError, match="column"):
        build_metrics([{"type": "gauge_height"}])  # its column is required
    with pytest.raises(ExperimentError, match="repeat"):
        build_metrics(["mu", {"type": "q", "name": "mu"}])


def test_a_worker_that_died_twice_is_a_failed_row_with_the_reason():
    from types import SimpleNamespace

    from distributed import KilledWorker

    class Dead:
        def result(self):
            raise KilledWorker("sphframe-run-x", SimpleNamespace(address="tcp://127.0.0.1:1"), 1)

    out = _outcome(Dead())
    assert out["status"] == "error" and "died 2 times" in out["message"] and "127.0.0.1:1" in out["message"]


# ---- on a LocalCluster ---------------------------------------------------------------------------
def test_four_point_sweep_then_all_cached(tmp_path, capsys):
    """The README's path: the command line on its own LocalCluster of 2 worker processes."""
    from sphframe.cli import main

    out = tmp_path / "sw"
    args = ["sweep", DAM, *sum((["--set", s] for s in TINY), []), "--grid", "integrator.cfl=0.2,0.3",
            "--grid", "xsph_epsilon=0,0.1", "--metric", "front_rms", "--metric", "wall_time", "--metric", "n_lost",
            "--metric", "mu", "--workers", "2", "--threads-per-worker", "1", "--out", str(out)]
    assert main(args) == 0
    printed = capsys.readouterr().out
    rows = read_table(out / "results.csv")
    assert len(rows) == 4 and {r["status"] for r in rows} == {"completed"}
    assert {(r["integrator.cfl"], r["xsph_epsilon"]) for r in rows} == {(a, b) for a in ("0.2", "0.3") for b in ("0", "0.1")}
    for r in rows:
        assert 0.0 < float(r["front_rms"]) < 0.5 and float(r["n_lost"]) == 0 and float(r["wall_time"]) > 0
        assert r["threads"] == "1" and int(r["particles"]) > 800 and r["source"] == "ran"
        assert np.isnan(float(r["mu"])) and "overtopping" in r["notes"]  # no overtopping probe: NaN + reason
    assert printed.count("completed") == 4 and "[4/4]" in printed
    files = sorted((out / "runs").glob("*.h5"))
    assert len(files) == 4 and not list((out / "runs").glob("*.partial.h5"))
    stamps = [f.stat().st_mtime_ns for f in files]

    assert main(args) == 0  # the same sweep again runs nothing
    printed = capsys.readouterr().out
    assert "4 cached" in printed and "0 ran" in printed
    assert [f.stat().st_mtime_ns for f in sorted((out / "runs").glob("*.h5"))] == stamps
    again = read_table(out / "results.csv")
    assert [r["source"] for r in again] == ["cached"] * 4
    assert [r["front_rms"] for r in again] == [r["front_rms"] for r in rows]


@pytest.fixture(scope="module")
def cluster():
    c = _Cluster(workers=2, threads=1)
    yield c
    c.close()


def test_workers_pin_numba_before_it_loads(cluster):
    def threads():
        import numba

        return numba.config.NUMBA_NUM_THREADS

    assert set(cluster.client.run(threads).values()) == {1}  # the machine has more cores than that


def test_one_invalid_point_leaves_three_good_rows(tmp_path, cluster):
    s = spec(grid={"integrator.cfl": [0.2, 0.25, -1.0, 0.3]}, metrics=["front_rms"],
             scheduler=cluster.client.scheduler.address)
    lines = []
    result = run_sweep(s, tmp_path / "sw", log=lines.append)
    rows = read_table(result.csv)
    assert [r["status"] for r in rows] == ["completed", "completed", "invalid", "completed"]
    assert "integrator.cfl" in rows[2]["message"] and "greater than 0" in rows[2]["message"]
    assert all(float(r["front_rms"]) > 0 for r in rows if r["status"] == "completed")
    assert any("point 2: invalid" in line for line in lines)
    assert result.counts == {"points": 4, "ran": 3, "cached": 0, "failed": 1, "pending": 0}


def test_a_killed_worker_is_retried_and_every_row_ends_done(tmp_path, cluster):
    s = spec(grid={"integrator.cfl": [0.2, 0.21, 0.22]}, set=["dx=0.0073", "time.end=0.25", "time.output_interval=0.25"],
             scheduler=cluster.client.scheduler.address)
    out = tmp_path / "sw"
    result = {}
    runner = threading.Thread(target=lambda: result.update(r=run_sweep(s, out, log=lambda *a: None)))
    runner.start()
    deadline = time.time() + 120
    while not list((out / "runs").glob("*.partial.h5")) and time.time() < deadline:
        time.sleep(0.05)
    assert list((out / "runs").glob("*.partial.h5")), "no run started"
    time.sleep(0.5)
    pid = sorted(cluster.client.run(os.getpid).values())[0]
    os.kill(pid, signal.SIGKILL)
    runner.join(timeout=300)
    assert not runner.is_alive()
    rows = read_table(result["r"].csv)
    assert len(rows) == 3
    assert [r["status"] for r in rows] == ["completed"] * 3, rows  # the killed run was retried once


def test_two_workers_compiling_one_loop_at_once_give_correct_results(tmp_path, cluster):
    """Both workers compile the same new loop at the same moment (a sound speed no other run used:
    the engine's disk cache misses) and write the same cache entry; both results and a run in
    this process that loads that entry are identical bit for bit."""
    from sphframe.experiment.config import load_experiment
    from sphframe.run.output import read_snapshots
    from sphframe.run.simulation import Simulation

    c0 = f"sound_speed={30.0 + random.random():.12f}"
    s = spec(grid={"name": ["a", "b"]}, set=TINY + [c0], scheduler=cluster.client.scheduler.address)
    result = run_sweep(s, tmp_path / "sw", log=lambda *a: None)
    rows = result.rows
    assert [r["status"] for r in rows] == ["completed", "completed"]
    assert rows[0]["first_step_s"] > 1.0 and rows[1]["first_step_s"] > 1.0  # both compiled
    here = Simulation(load_experiment(DAM, TINY + [c0, "name=c"]), output_path=tmp_path / "c.h5")
    here.run()
    finals = []
    for path in [tmp_path / "sw" / "runs" / f"{r['key']}.h5" for r in rows] + [tmp_path / "c.h5"]:
        *_, (t, snap) = read_snapshots(path)
        finals.append((t, snap["pos"], snap["vel"], snap["rho"]))
    for other in finals[1:]:
        assert other[0] == finals[0][0]
        for a, b in zip(other[1:], finals[0][1:]):
            assert np.array_equal(a, b)


def test_variant_axes_are_bundles_of_overrides():
    s = spec(methods={"paper": []}, variants={"config": {"c1": [], "c3": ["xsph_epsilon=0.5"]}},
             grid={"dx": [0.01, 0.0073]})
    points = expand(s)
    assert [tuple(p.values.values()) for p in points] == [("paper", "c1", 0.01), ("paper", "c1", 0.0073),
                                                         ("paper", "c3", 0.01), ("paper", "c3", 0.0073)]
    assert points[2].overrides == TINY + ["xsph_epsilon=0.5", "dx=0.01"]
    with pytest.raises(ExperimentError, match="variants.config"):
        expand(spec(variants={"config": {}}))


def test_run_point_resumes_a_partial_run_from_its_checkpoint(tmp_path):
    """A run cut short leaves <key>.partial.h5 and its checkpoint: the next run_point continues it
    (bit for bit) instead of starting over; an experiment without checkpoints starts over."""
    import h5py

    from sphframe.run.checkpoint import checkpoint_path
    from sphframe.experiment.config import validate
    from sphframe.run.simulation import Simulation
    from sphframe.studies.sweep import run_point

    data = prepare_one(TINY + ["checkpoint={interval: 0.01}"])

    class Cut(Simulation):
        def on_step(self):
            if self.time >= 0.015:
                raise RuntimeError("worker killed")

    assert run_point(data, str(tmp_path / "a" / "k.h5"), 1)["status"] == "done"
    (tmp_path / "b").mkdir()
    partial = tmp_path / "b" / "k.partial.h5"
    n_cut = numba.get_num_threads()
    with pytest.raises(RuntimeError):
        Cut(validate(data), output_path=partial).run()
    assert checkpoint_path(partial).exists()
    assert run_point(data, str(tmp_path / "b" / "k.h5"), 1)["status"] == "done"
    assert sorted(p.name for p in (tmp_path / "b").iterdir()) == ["k.h5", "k.xdmf"]
    assert "k.h5:/snapshots/000001/pos" in (tmp_path / "b" / "k.xdmf").read_text()
    with h5py.File(tmp_path / "a" / "k.h5") as a, h5py.File(tmp_path / "b" / "k.h5") as b:
        assert b.attrs["resumes"] == 1 and b.attrs["status"] == a.attrs["status"] == "completed"
        assert b.attrs["threads"] == n_cut and b.attrs["threads_by_segment"] == f"{n_cut},1"
        host = json.loads(b.attrs["host"])  # the machine, for reruns that do not match bit for bit
        assert host["machine"] and host["python"] == platform.python_version() and "cpu" in host
        assert json.loads(b.attrs["host_by_segment"]) == [host, host]
        assert "host_by_segment" not in a.attrs and json.loads(a.attrs["host"]) == host
        assert np.array_equal(a["snapshots/000001/pos"][...], b["snapshots/000001/pos"][...])
        assert np.array_equal(a["probes/front"][...], b["probes/front"][...])
    # a run resumed on another thread count says so in its row's notes
    shutil.copy(tmp_path / "b" / "k.h5", tmp_path / "mixed.h5")
    with h5py.File(tmp_path / "mixed.h5", "a") as f:
        f.attrs["threads"], f.attrs["threads_by_segment"] = 1, "1,2"
    assert "threads by resumed segment: 1,2" in describe_run(tmp_path / "mixed.h5", [])["notes"]
    assert "threads" not in describe_run(tmp_path / "a" / "k.h5", [])["notes"]
    with h5py.File(tmp_path / "mixed.h5", "a") as f:
        f.attrs["host_by_segment"] = json.dumps([host, dict(host, cpu="Other CPU")])
    assert f"CPU by resumed segment: {host['cpu']}, Other CPU" in describe_run(tmp_path / "mixed.h5", [])["notes"]
    assert "CPU" not in describe_run(tmp_path / "b" / "k.h5", [])["notes"]
    # without a checkpoint section the leftover partial file is replaced by a fresh run
    plain = prepare_one(TINY)
    (tmp_path / "c").mkdir()
    with pytest.raises(RuntimeError):
        Cut(validate(plain), output_path=tmp_path / "c" / "k.partial.h5").run()
    assert run_point(plain, str(tmp_path / "c" / "k.h5"), 1)["status"] == "done"
    with h5py.File(tmp_path / "c" / "k.h5") as c:
        assert "resumes" not in c.attrs and c.attrs["status"] == "completed"
    assert sorted(p.name for p in (tmp_path / "c").iterdir()) == ["k.h5", "k.xdmf"]


def test_run_point_cut_twice_still_resumes(tmp_path, monkeypatch):
    """An attempt that finds a stale partial file (cut before its first checkpoint) starts over in
    the partial file itself, so that its checkpoints resume after the next cut; the checkpoint of a
    killed attempt that wrote beside a stale partial file (partial.tmp-<pid>) is resumed too."""
    import h5py

    from sphframe.run.checkpoint import checkpoint_path
    from sphframe.experiment.config import validate
    from sphframe.run.simulation import Simulation
    from sphframe.studies.sweep import run_point
    from sphframe.run.xdmf import xdmf_path

    data = prepare_one(TINY + ["checkpoint={interval: 0.01}"])
    assert run_point(data, str(tmp_path / "a" / "k.h5"), 1)["status"] == "done"

    def cut_at(t):
        def on_step(self):
            if self.time >= t:
                raise RuntimeError("worker killed")
        return on_step

    for case in ("b", "c"):
        (tmp_path / case).mkdir()
        partial = tmp_path / case / "k.partial.h5"
        with monkeypatch.context() as m:
            m.setattr(Simulation, "on_step", cut_at(0.005))  # before the first checkpoint
            with pytest.raises(RuntimeError):
                Simulation(validate(data), output_path=partial).run()
            assert partial.exists() and not checkpoint_path(partial).exists()
            m.setattr(Simulation, "on_step", cut_at(0.015))
            if case == "b":  # the second attempt, cut after a checkpoint, through run_point
                assert run_point(data, str(tmp_path / case / "k.h5"), 1)["status"] == "error"
                assert not list((tmp_path / case).glob("*.tmp-*"))
            else:  # what a SIGKILLed overwrite of the stale file leaves: partial.tmp-<pid> + its checkpoint
                tmp = partial.with_name(partial.name + ".tmp-4242")
                with pytest.raises(RuntimeError):
                    Simulation(validate(data), output_path=tmp).run()
                checkpoint_path(tmp).replace(checkpoint_path(partial))
                xdmf_path(tmp).unlink()  # (an overwrite writes its XDMF file once in place)
                with h5py.File(checkpoint_path(partial), "r+") as c:
                    assert c.attrs["file"] == str(tmp)
        assert checkpoint_path(partial).exists()
        assert run_point(data, str(tmp_path / case / "k.h5"), 1)["status"] == "done"
        assert sorted(p.name for p in (tmp_path / case).iterdir()) == ["k.h5", "k.xdmf"]
        with h5py.File(tmp_path / "a" / "k.h5") as a, h5py.File(tmp_path / case / "k.h5") as b:
            assert b.attrs["resumes"] == 1 and b.attrs["status"] == "completed"
            assert np.array_equal(a["snapshots/000001/pos"][...], b["snapshots/000001/pos"][...])


def prepare_one(sets):
    """The validated experiment (as JSON) of the dam break with ``sets``, as a sweep hands it to a worker."""
    from sphframe.experiment.config import load_experiment

    return load_experiment(DAM, sets).model_dump(mode="json")


def test_cached_only_reports_without_running(tmp_path):
    s = spec(grid={"integrator.cfl": [0.2, 0.3]}, run=False, metrics=["steps"])
    result = run_sweep(s, tmp_path / "sw", log=lambda *a: None)
    assert [r["status"] for r in result.rows] == ["pending", "pending"]
    assert not list((tmp_path / "sw" / "runs").iterdir())


def test_reuse_older_code_takes_a_run_made_before_a_physics_edit_and_says_so(tmp_path, monkeypatch):
    """A physics file edited since a run changes every key: the run is pending again, unless the user
    vouches for it with reuse_older_code; then the same experiment's file is reported as `cached, older
    code`, and a point of another experiment still is not."""
    import sphframe.studies.sweep as sweep_mod
    from sphframe.studies.sweep import run_point

    s = spec(grid={"integrator.cfl": [0.2, 0.3]}, run=False, metrics=["steps"])
    points = expand(s)
    prepare(points, s, ROOT)
    runs = tmp_path / "sw" / "runs"
    assert run_point(points[0].experiment.model_dump(mode="json"), str(runs / f"{points[0].key}.h5"), 1)["status"] == "done"
    now = run_sweep(s, tmp_path / "sw", log=lambda *a: None)
    assert [r["source"] for r in now.rows] == ["cached", ""] and float(now.rows[0]["steps"]) > 0

    monkeypatch.setattr(sweep_mod, "_file_digest", lambda paths: "an edited physics file")
    edited = run_sweep(s, tmp_path / "sw", log=lambda *a: None)
    assert [r["status"] for r in edited.rows] == ["pending", "pending"]
    reused = run_sweep(s.model_copy(update={"reuse_older_code": True}), tmp_path / "sw", log=lambda *a: None)
    assert [r["source"] for r in reused.rows] == ["cached, older code", ""]
    assert reused.rows[0]["key"] == points[0].key and reused.rows[0]["steps"] == now.rows[0]["steps"]
    assert reused.rows[1]["status"] == "pending" and reused.counts["cached"] == 1
    assert reused.counts["failed"] == 0 and reused.counts["pending"] == 1  # not run is not failed
    assert "0 failed or invalid, 1 pending (not run)" in reused.summary()


def test_a_second_sweep_with_another_grid_keeps_the_earlier_results_in_the_table(tmp_path, monkeypatch):
    """A sweep into a folder that holds another grid's results keeps their rows after its own (source
    `earlier sweep`), also when their run files are gone; a finished point with the same axis values
    (here: the same cfl after a physics edit) replaces the earlier row, a pending one (even with the
    same key, its file gone) does not."""
    import sphframe.studies.sweep as sweep_mod
    from sphframe.studies.sweep import run_point

    out, quiet = tmp_path / "sw", (lambda *a: None)
    first = spec(grid={"integrator.cfl": [0.2]}, run=False, metrics=["steps"])
    p02 = expand(first)
    prepare(p02, first, ROOT)
    assert run_point(p02[0].experiment.model_dump(mode="json"), str(out / "runs" / f"{p02[0].key}.h5"), 1)["status"] == "done"
    steps = run_sweep(first, out, log=quiet).rows[0]["steps"]

    second = run_sweep(spec(grid={"integrator.cfl": [0.3]}, run=False, metrics=["steps"]), out, log=quiet)
    table = read_table(second.csv)
    assert len(second.rows) == 1 and second.counts == {"points": 1, "ran": 0, "cached": 0, "failed": 0, "pending": 1}
    assert [(r["integrator.cfl"], r["status"], r["source"], r["point"]) for r in table] == [
        ("0.3", "pending", "", "0"), ("0.2", "completed", "earlier sweep", "")]
    assert table[1]["key"] == p02[0].key and table[1]["steps"] == str(steps)

    (out / "runs" / f"{p02[0].key}.h5").unlink()  # the runs folder lost: the table is the only record
    both = spec(grid={"integrator.cfl": [0.2, 0.3]}, run=False, metrics=["steps"])
    run_sweep(both, out, log=quiet)
    table = read_table(out / "results.csv")
    assert [(r["integrator.cfl"], r["status"], r["source"]) for r in table] == [
        ("0.2", "pending", ""), ("0.3", "pending", ""), ("0.2", "completed", "earlier sweep")]

    monkeypatch.setattr(sweep_mod, "_file_digest", lambda paths: "an edited physics file")
    edited = expand(both)
    prepare(edited, both, ROOT)
    assert edited[0].key != p02[0].key
    assert run_point(edited[0].experiment.model_dump(mode="json"), str(out / "runs" / f"{edited[0].key}.h5"), 1)["status"] == "done"
    table = read_table(run_sweep(both, out, log=quiet).csv)
    assert [(r["integrator.cfl"], r["status"], r["source"]) for r in table] == [
        ("0.2", "completed", "cached"), ("0.3", "pending", "")]


def test_gauge_harmonic_is_the_steady_height_after_a_front_that_gauge_height_would_count():
    """A regular wave whose first periods at the gauge are a growing front: gauge_height over waves
    2-4 reads the front, gauge_harmonic over the last periods reads the steady height; the period comes
    from the wavemaker; a window outside the record is a reason, not a number."""
    from sphframe.analysis.run import ProbeRecord, RunFile
    from sphframe.interfaces import MetricUnavailable
    from sphframe.studies.sweep import build_metrics

    T, H = 0.6, 0.01
    t = np.arange(0.0, 8.0, T / 37)
    envelope = np.clip((t - 1.0) / (4 * T), 0.0, 1.0)  # a front arriving at 1 s, full height 4 periods later
    eta = 0.5 * H * envelope * np.sin(2 * np.pi * t / T) + 0.0004 * np.sin(6 * np.pi * t / T)  # and a harmonic
    probe = ProbeRecord("g", "gauge", ["time", "eta_x1"], ["s", "m"], {}, np.c_[t, eta])
    run = RunFile(path=None, attrs={}, experiment={"wavemakers": [{"type": "piston", "period": T}]}, meta={},
                  probes={"g": probe})
    steady, front, early, outside = build_metrics([
        {"type": "gauge_harmonic", "column": "eta_x1"}, {"type": "gauge_height", "column": "eta_x1", "n1": 2, "n2": 4},
        {"type": "gauge_harmonic", "column": "eta_x1", "t_end": 2.5, "n_periods": 2, "name": "early"},
        {"type": "gauge_harmonic", "column": "eta_x1", "t_end": 9.0, "name": "outside"}])
    assert steady.evaluate(run) == pytest.approx(H, rel=1e-6)
    assert front.evaluate(run) < 0.8 * H
    assert early.evaluate(run) < 0.5 * H
    with pytest.raises(MetricUnavailable, match="not inside the record"):
        outside.compute(run)
    run.experiment = {"wavemakers": [{"type": "irregular_piston"}]}
    with pytest.raises(MetricUnavailable, match="period"):
        steady.compute(run)


# ---- the cache holds each point's own run -----------------------------------------------------------
def test_a_foreign_run_file_under_a_points_key_is_not_reported_cached(tmp_path):
    """A finished run file copied under another point's key (its name is all that matches) is not
    reported as that point's: the point is pending again, with a log line and a note; the same with
    the stamped key removed (the stored experiment alone gives it away); the point's own file stays
    cached."""
    import h5py

    from sphframe.studies.sweep import run_point

    s = spec(grid={"integrator.cfl": [0.2, 0.3]}, run=False, metrics=["steps"])
    points = expand(s)
    prepare(points, s, ROOT)
    runs = tmp_path / "sw" / "runs"
    own = runs / f"{points[0].key}.h5"
    assert run_point(points[0].experiment.model_dump(mode="json"), str(own), 1)["status"] == "done"
    with h5py.File(own, "r") as f:
        assert f.attrs["sweep_key"] == points[0].key
    foreign = runs / f"{points[1].key}.h5"
    for unstamped in (False, True):
        shutil.copy(own, foreign)
        if unstamped:
            with h5py.File(foreign, "a") as f:
                del f.attrs["sweep_key"]
        lines = []
        result = run_sweep(s, tmp_path / "sw", log=lines.append)
        assert [r["source"] for r in result.rows] == ["cached", ""], result.rows
        assert result.rows[1]["status"] == "pending" and result.counts["cached"] == 1
        why = "its stored experiment is not this point's" if unstamped else f"made for run key {points[0].key}"
        assert why in result.rows[1]["notes"], result.rows[1]
        assert any(f"point 1 (integrator.cfl=0.3): runs/{foreign.name} is not this point's run" in line
                   and why in line for line in lines), lines
        assert read_table(result.csv)[1]["status"] == "pending"
    foreign.write_bytes(own.read_bytes()[:4096])  # a truncated file under the key: damaged, not cached
    lines = []
    result = run_sweep(s, tmp_path / "sw", log=lines.append)
    assert [r["source"] for r in result.rows] == ["cached", ""] and result.rows[1]["status"] == "pending"
    assert f"runs/{foreign.name} is damaged (truncated?): not used" in result.rows[1]["notes"], result.rows[1]
    assert any(f"runs/{foreign.name} is damaged (truncated?): the point runs again" in line for line in lines), lines


def test_a_truncated_partial_run_is_discarded_and_run_again(tmp_path):
    """A `.partial.h5` cut short (truncated: h5py's message names its "sblock") is not taken for a file
    another run holds locked: it is discarded, the point runs from the start and says so, every time."""
    import h5py

    from sphframe.studies.sweep import run_point

    data = prepare_one(TINY)
    good = tmp_path / "a" / "k.h5"
    assert run_point(data, str(good), 1)["status"] == "done"
    (tmp_path / "b").mkdir()
    partial = tmp_path / "b" / "k.partial.h5"
    raw = good.read_bytes()
    partial.write_bytes(raw[:len(raw) // 2])
    with pytest.raises(OSError, match="sblock"):
        h5py.File(partial, "r")
    out = run_point(data, str(tmp_path / "b" / "k.h5"), 1)
    assert out["status"] == "done", out
    assert "k.partial.h5 is damaged (truncated?): discarded, the run started over" in out["notes"]
    assert sorted(p.name for p in (tmp_path / "b").iterdir()) == ["k.h5", "k.xdmf"]
    with h5py.File(tmp_path / "b" / "k.h5", "r") as f:
        assert f.attrs["status"] == "completed"
