"""Runs that survive: checkpoints and --resume (bit for bit), SIGTERM/SIGINT, refused resumes, two runs
on one output path, a full disk, and the XDMF file ParaView opens.

Subprocess tests run ``sphframe run`` on the tiny dam break (800 fluid particles) with one numba
thread; they share one uninterrupted reference run."""
import json
import os
import resource
import signal
import subprocess
import sys
import time

import h5py
import numpy as np
import pytest

from conftest import ROOT
from sphframe.run.checkpoint import ResumeError, check_resume, checkpoint_path, experiment_changes
from sphframe.experiment.config import load_experiment
from sphframe.run.output import open_run
from sphframe.run.simulation import Simulation

DAM = str(ROOT / "examples" / "dam_break_2d.yaml")
DX = 0.0073
# checkpoints at t = 0.01, 0.02, ...; snapshots at 0.0075, 0.015, ...: after a checkpoint appears the
# run computes ~90 steps before it writes again, so a kill then finds the file as last flushed
CLI_SETS = [f"dx={DX}", "time.end=0.06", "time.output_interval=0.0075", "checkpoint={interval: 0.01}"]
ENV = {**os.environ, "NUMBA_NUM_THREADS": "1", "PYTHONDONTWRITEBYTECODE": "1"}


def cli(*args, sets=CLI_SETS, **kw):
    cmd = [sys.executable, "-m", "sphframe.cli", "run", DAM, "-q"]
    for s in sets:
        cmd += ["--set", s]
    return cmd + [str(a) for a in args]


def start(*args, sets=CLI_SETS, **kw):
    return subprocess.Popen(cli(*args, sets=sets), env=ENV, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, **kw)


def finish(proc, timeout=120):
    out, err = proc.communicate(timeout=timeout)
    return proc.returncode, out, err


def wait_for(cond, proc, timeout=90.0, poll=0.005):
    t0 = time.monotonic()
    while not cond():
        if proc.poll() is not None:
            raise AssertionError(f"the run ended (rc {proc.returncode}) before the awaited moment: "
                                 f"{proc.stderr.read()}")
        assert time.monotonic() - t0 < timeout, "timed out"
        time.sleep(poll)


def snapshots_and_probes(path):
    with h5py.File(path, "r") as f:
        snaps = {k: (float(g.attrs["time"]), {n: g[n][...] for n in ("pos", "vel", "rho", "pressure")})
                 for k, g in f["snapshots"].items()}
        probes = {k: f["probes"][k][...] for k in f["probes"]}
        return dict(f.attrs), snaps, probes


def assert_same_run(a, b):
    """Bit for bit: every snapshot's fields and every probe row (np.array_equal), steps, evaluations."""
    attrs_a, snaps_a, probes_a = snapshots_and_probes(a)
    attrs_b, snaps_b, probes_b = snapshots_and_probes(b)
    assert attrs_a["status"] == attrs_b["status"] == "completed"
    assert (attrs_a["steps"], attrs_a["evaluations"]) == (attrs_b["steps"], attrs_b["evaluations"])
    assert list(snaps_a) == list(snaps_b)  # the same snapshots, none written twice
    for key, (t, fields) in snaps_a.items():
        assert snaps_b[key][0] == t
        for name, value in fields.items():
            assert np.array_equal(value, snaps_b[key][1][name], equal_nan=True), (key, name)
    assert list(probes_a) == list(probes_b)
    for name, rows in probes_a.items():
        assert np.array_equal(rows, probes_b[name]), name


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    """An uninterrupted CLI run of the experiment the subprocess tests interrupt."""
    out = tmp_path_factory.mktemp("ref") / "ref.h5"
    r = subprocess.run(cli("-o", out), env=ENV, capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    assert not checkpoint_path(out).exists()  # a completed run leaves no checkpoint
    return out


# ---- restore, then continue, in process -------------------------------------------------------------
class Crash(Exception):
    pass


class CrashAt(Simulation):
    """Stops at t >= crash_at like a killed process would: after a checkpoint, with a snapshot and
    probe rows written since."""

    crash_at = 0.017

    def on_step(self):
        if self.time >= self.crash_at:
            raise Crash


PROBES = ("probes=[{type: front, name: front, interval: 0.005, band: [0.0, 0.05]}, {type: energy, interval: 0.01}, "
          "{type: overtopping, name: over, x: 0.145, interval: 0.002}, {type: monitor, interval: 0.004}]")


def experiment(out, *sets):
    return load_experiment(DAM, [f"dx={DX}", "time.end=0.03", "time.output_interval=0.005",
                                 "checkpoint={interval: 0.01}", PROBES, f"output.path={out}", "preset=paper", *sets])


@pytest.mark.parametrize("sets", [
    [],  # predictor-corrector, SPS with the lagged stress (the example's physics)
    ["integrator.type=symplectic"],
    ["integrator.type=symplectic", "viscosity.lagged_stress=false", "shepard_every=7"],
    # v^{n-1}, rho^{n-1}, dt^{n-1} and the step counter (the first step after the cut is a leapfrog one)
    ["integrator.type=verlet", "integrator.corrective_every=5"],
], ids=["pc-sps-lagged", "symplectic-sps-lagged", "symplectic-sps-shepard", "verlet-sps-lagged"])
def test_restore_then_continue_is_bit_for_bit(tmp_path, sets):
    ref, cut = tmp_path / "ref.h5", tmp_path / "cut.h5"
    Simulation(experiment(ref, *sets)).run()
    with pytest.raises(Crash):
        CrashAt(experiment(cut, *sets)).run()
    with h5py.File(cut) as f:  # the checkpoint is at t = 0.01; the file holds more than it counts
        assert f.attrs["status"] == "failed" and len(f["snapshots"]) == 4
    with h5py.File(checkpoint_path(cut)) as c:
        assert c.attrs["n_snapshots"] == 2 and 0.01 <= c.attrs["time"] < 0.0101  # before the one at 0.01
        if "integrator.type=verlet" in sets:  # resumed on a leapfrog step, which reads v^{n-1}, rho^{n-1}
            assert json.loads(c["integrator"].attrs["scalars"])["count"] % 5 != 0
    sim = Simulation(experiment(cut, *sets))
    result = sim.run(resume=True)
    assert result.status == "completed"
    assert_same_run(ref, cut)
    with h5py.File(cut) as f:
        assert f.attrs["resumes"] == 1
        over = f["probes/over"][...]  # water crosses its section before and after the checkpoint
        assert over[over[:, 0] < 0.01, 1].max() > 0.0 and over[over[:, 0] > 0.01, 3].min() > 0.0
    assert not checkpoint_path(cut).exists()


def test_wall_interval_checkpoints_and_a_completed_run_removes_its_checkpoint(tmp_path):
    written = []

    class Counting(Simulation):
        def write_checkpoint(self):
            written.append((self.step_count, super().write_checkpoint().exists()))
            return written[-1]

    out = tmp_path / "wall.h5"
    exp = load_experiment(DAM, [f"dx={DX}", "time.end=0.002", f"output.path={out}",
                                "checkpoint={wall_interval: 1.0e-6}"])  # every step
    result = Counting(exp).run()
    assert [s for s, _ in written] == list(range(1, result.steps + 1)) and all(ok for _, ok in written)
    assert not checkpoint_path(out).exists() and not list(tmp_path.glob("*.tmp"))


# ---- kill, signals and resume, through the CLI ----------------------------------------------------
def test_sigkill_then_resume_is_bit_for_bit(tmp_path, reference):
    out = tmp_path / "killed.h5"
    proc = start("-o", out)
    wait_for(checkpoint_path(out).exists, proc)
    proc.send_signal(signal.SIGKILL)
    assert finish(proc)[0] == -signal.SIGKILL
    with open_run(out) as f:
        assert f.attrs["status"] == "running"  # nobody marked it
    r = subprocess.run(cli("-o", out, "--resume"), env=ENV, capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    assert "resuming" in r.stdout
    assert_same_run(reference, out)


@pytest.mark.parametrize("sig, code", [(signal.SIGTERM, 143), (signal.SIGINT, 130)])
def test_a_signal_leaves_an_interrupted_file_and_a_checkpoint_that_resumes(tmp_path, reference, sig, code):
    out = tmp_path / "stopped.h5"
    proc = start("-o", out)
    wait_for(checkpoint_path(out).exists, proc)
    first = h5py.File(checkpoint_path(out)).attrs["steps"]
    proc.send_signal(sig)
    rc, _, err = finish(proc)
    assert rc == code
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert len(lines) == 1 and "resume with: sphframe run" in lines[0] and "--resume" in lines[0], err
    assert signal.Signals(sig).name in lines[0]
    with h5py.File(out) as f:
        assert f.attrs["status"] == "interrupted" and signal.Signals(sig).name in f.attrs["message"]
        steps = f.attrs["steps"]
    with h5py.File(checkpoint_path(out)) as c:
        assert c.attrs["steps"] == steps >= first  # the checkpoint is of the step where the signal stopped it
    r = subprocess.run(cli("-o", out, "--resume"), env=ENV, capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    assert_same_run(reference, out)


def test_a_signal_without_checkpoint_section_still_marks_the_file(tmp_path):
    out = tmp_path / "plain.h5"
    proc = start("-o", out, sets=CLI_SETS[:-1])

    def two_snapshots():
        try:
            with open_run(out) as f:
                return len(f["snapshots"]) >= 2
        except (OSError, KeyError):
            return False

    wait_for(two_snapshots, proc, poll=0.05)
    proc.send_signal(signal.SIGTERM)
    rc, _, err = finish(proc)
    assert rc == 143 and "no checkpoint" in err and "Traceback" not in err
    with h5py.File(out) as f:
        assert f.attrs["status"] == "interrupted" and "SIGTERM" in f.attrs["message"]
        assert len(f["snapshots"]) >= 2
    assert not checkpoint_path(out).exists()
    r = subprocess.run(cli("-o", out, "--resume", sets=CLI_SETS[:-1]), env=ENV, capture_output=True, text=True)
    assert r.returncode == 2 and "no checkpoint" in r.stderr


def test_a_resume_with_another_experiment_is_refused_naming_the_fields(tmp_path):
    out = tmp_path / "cut.h5"
    with pytest.raises(Crash):
        CrashAt(experiment(out)).run()
    assert check_resume(experiment(out), out) == checkpoint_path(out)
    # output path, overwrite and the checkpoint section may change
    assert check_resume(experiment(out, "output.overwrite=true", "checkpoint={wall_interval: 60}"), out)
    with pytest.raises(ResumeError, match=r"in time\.end, integrator\.cfl:"):
        check_resume(experiment(out, "integrator.cfl=0.3", "time.end=0.04"), out)
    stored = h5py.File(out).attrs["experiment"]
    assert experiment_changes(stored, json.dumps({**json.loads(stored), "probes": []})) == ["probes"]
    sets = [f"dx={DX}", "time.end=0.03", "time.output_interval=0.005", "checkpoint={interval: 0.01}", PROBES,
            "viscosity.cs=0.1"]
    r = subprocess.run(cli("-o", out, "--resume", sets=sets), env=ENV, capture_output=True, text=True)
    lines = [ln for ln in r.stderr.splitlines() if ln.strip()]
    assert r.returncode == 2 and len(lines) == 1 and "viscosity.cs" in lines[0] and "refused" in lines[0], r.stderr
    assert h5py.File(out).attrs["status"] == "failed"  # the refused resume touched nothing


# ---- two runs, one path ---------------------------------------------------------------------------
def test_a_concurrent_overwrite_leaves_the_first_runs_file_intact(tmp_path):
    out = tmp_path / "shared.h5"
    sets = [f"dx={DX}", "time.end=0.16", "time.output_interval=0.01"]  # ~10 s: the second starts meanwhile
    first = start("-o", out, sets=sets)

    def has_snapshot():
        try:
            with open_run(out) as f:
                return len(f["snapshots"]) >= 1
        except (OSError, KeyError):
            return False

    wait_for(has_snapshot, first, poll=0.02)
    second = subprocess.run(cli("-o", out, "--overwrite", sets=sets), env=ENV, capture_output=True, text=True)
    lines = [ln for ln in second.stderr.splitlines() if ln.strip()]
    assert second.returncode == 2 and len(lines) == 1 and "being written by another run" in lines[0]
    assert first.poll() is None  # the first run is still going, and finishes its file
    rc, _, err = finish(first)
    assert rc == 0, err
    with h5py.File(out) as f:
        assert f.attrs["status"] == "completed" and len(f["snapshots"]) == 17
        first_id = f.attrs["run_id"]
        f["snapshots/000016/pos"][...]
    # an overwrite of a finished file writes beside it and replaces it only at its end
    third = start("-o", out, "--overwrite", sets=[f"dx={DX}", "time.end=0.03"])
    wait_for(lambda: list(tmp_path.glob("shared.h5.tmp-*")), third, poll=0.02)
    with h5py.File(out) as f:  # meanwhile the old file is whole
        assert f.attrs["run_id"] == first_id and f.attrs["status"] == "completed"
    assert finish(third)[0] == 0
    with h5py.File(out) as f:
        assert f.attrs["run_id"] != first_id and f.attrs["status"] == "completed"
    assert not list(tmp_path.glob("shared.h5.tmp-*"))
    # without --overwrite an existing file is refused
    r = subprocess.run(cli("-o", out, sets=sets), env=ENV, capture_output=True, text=True)
    assert r.returncode == 2 and "already exists" in r.stderr


# ---- a full disk ----------------------------------------------------------------------------------
def test_a_full_disk_stops_the_run_cleanly(tmp_path, reference):
    out = tmp_path / "full.h5"
    limit = 300_000  # bytes: the header and a few snapshots fit (each is ~58 kB)

    def limited():
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)  # a write past the limit fails (EFBIG), no kill
        resource.setrlimit(resource.RLIMIT_FSIZE, (limit, limit))

    r = subprocess.run(cli("-o", out, sets=CLI_SETS[:-1]), env=ENV, capture_output=True, text=True,
                       preexec_fn=limited, timeout=300)
    lines = [ln for ln in r.stderr.splitlines() if ln.strip()]
    assert r.returncode == 3, r.stderr
    assert len(lines) == 1 and "disk full" in lines[0] and "Traceback" not in r.stderr, r.stderr
    assert out.stat().st_size <= limit
    with h5py.File(out) as f:
        assert f.attrs["status"] == "failed" and "disk full" in f.attrs["message"]
        n = len(f["snapshots"])
        assert 1 <= n < 9
        kept = {k: f["snapshots"][k]["pos"][...] for k in f["snapshots"]}
        assert f["probes/front"].shape[0] >= 1
    _, ref_snaps, _ = snapshots_and_probes(reference)
    for k, pos in kept.items():  # what was flushed is whole (and the same run as the reference)
        assert np.array_equal(pos, ref_snaps[k][1]["pos"], equal_nan=True)


# ---- ParaView ---------------------------------------------------------------------------------------
def test_the_xdmf_file_opens_in_vtk_with_every_snapshot_and_particle(tmp_path):
    pytest.importorskip("vtkmodules.vtkIOXdmf2", reason="vtk is not installed")
    from vtkmodules.util.numpy_support import vtk_to_numpy
    from vtkmodules.vtkCommonExecutionModel import vtkStreamingDemandDrivenPipeline as SDDP
    from vtkmodules.vtkIOXdmf2 import vtkXdmfReader

    out = tmp_path / "view.h5"
    exp = load_experiment(DAM, [f"dx={DX}", "time.end=0.02", "time.output_interval=0.005", f"output.path={out}"])
    Simulation(exp).run()
    xdmf = tmp_path / "view.xdmf"
    assert xdmf.exists() and '<Xdmf Version="3.0">' in xdmf.read_text()
    with h5py.File(out) as f:
        n = int(f.attrs["n_particles"])
        snaps = [(float(g.attrs["time"]), g["pos"][...], g["vel"][...], g["rho"][...]) for _, g in sorted(f["snapshots"].items())]
        assert f["snapshots/000000/pos"].attrs["units"] == "m" and f["snapshots/000000/rho"].attrs["units"] == "kg/m^3"
        assert f["snapshots/000000/vel"].attrs["units"] == "m/s" and f["snapshots/000000/pressure"].attrs["units"] == "Pa"
    assert len(snaps) == 5
    reader = vtkXdmfReader()
    reader.SetFileName(str(xdmf))
    reader.UpdateInformation()
    times = reader.GetOutputInformation(0).Get(SDDP.TIME_STEPS())
    assert list(times) == [t for t, *_ in snaps]
    for t, pos, vel, rho in snaps:
        reader.UpdateTimeStep(t)
        grid = reader.GetOutputDataObject(0)
        assert grid.GetNumberOfPoints() == n
        points = vtk_to_numpy(grid.GetPoints().GetData())
        assert np.array_equal(points[:, :2], pos.T) and not points[:, 2].any()
        data = grid.GetPointData()
        assert np.array_equal(vtk_to_numpy(data.GetArray("velocity"))[:, :2], vel.T)
        assert np.array_equal(vtk_to_numpy(data.GetArray("density")), rho)
        assert data.GetArray("pressure") is not None and data.GetArray("kind") is not None
