"""Never silently wrong: a checkpoint is verified against its digests before a resume uses it, and a
resume checks that the run file and the checkpoint are of the same run and the same moment.  Every
damage is one line (exit 2), never a traceback and never a completed run with another result.

The runs are the tiny dam break (800 fluid particles) for a few steps, in process (its loops are
compiled once per worker)."""
from __future__ import annotations

import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import h5py
import numpy as np
import pytest

from conftest import ROOT
from sphframe.cli import main
from sphframe.experiment.config import load_experiment
from sphframe.run.checkpoint import (CheckpointDamaged, ResumeError, check_resume, checkpoint_path,
                                     read_checkpoint)
from sphframe.run.simulation import Simulation

DAM = ROOT / "examples" / "dam_break_2d.yaml"
SETS = ["dx=0.0073", "time.end=0.004", "time.output_interval=0.001", "checkpoint={interval: 0.0015}",
        "probes=[{type: front, name: front, interval: 0.0005, band: [0.0, 0.05]}, {type: energy, interval: 0.001}]"]


def experiment(out):
    return load_experiment(DAM, [*SETS, f"output.path={out}"])


class Crash(Exception):
    pass


class CrashAt(Simulation):
    """Stops at t >= crash_at as a killed run would (after its checkpoints, with rows written since);
    ``copy_first``: a folder into which the run file and the checkpoint are copied when the first
    checkpoint has been written (an earlier moment of the same run)."""

    crash_at = 0.0035
    copy_first = None

    def write_checkpoint(self):
        path = super().write_checkpoint()
        if self.copy_first is not None and not (self.copy_first / "run.h5").exists():
            shutil.copy(self.writer.path, self.copy_first / "run.h5")
            shutil.copy(path, self.copy_first / "run.ckpt.h5")
        return path

    def on_step(self):
        if self.time >= self.crash_at:
            raise Crash


def cut_run(folder, copy_first=None):
    """A run stopped at t = 0.0035 s into ``folder/run.h5`` with its checkpoint (t = 0.003 s)."""
    folder.mkdir(parents=True, exist_ok=True)
    out = folder / "run.h5"
    sim = CrashAt(experiment(out))
    sim.copy_first = copy_first
    with pytest.raises(Crash):
        sim.run()
    return out


def state_of(sim):
    s = sim.state
    return {"steps": sim.step_count, "time": sim.time, **{k: getattr(s, k).copy() for k in ("pos", "vel", "rho")}}


def same_state(a, b) -> bool:
    return a["steps"] == b["steps"] and a["time"] == b["time"] and all(
        np.array_equal(a[k], b[k], equal_nan=True) for k in ("pos", "vel", "rho"))


@pytest.fixture(scope="module")
def pair(tmp_path_factory):
    """(folder holding run.h5 and run.ckpt.h5 of a cut run, folder holding the copies taken at its
    first checkpoint, the final state of its uncorrupted resume)."""
    root = tmp_path_factory.mktemp("integrity")
    (root / "early").mkdir()
    cut_run(root / "cut", copy_first=root / "early")
    work = root / "reference"
    shutil.copytree(root / "cut", work)
    sim = Simulation(experiment(work / "run.h5"))
    assert sim.run(resume=True).status == "completed"
    return root / "cut", root / "early", state_of(sim)


def copy_pair(src, dst, ckpt_from=None):
    dst.mkdir(parents=True, exist_ok=True)
    shutil.copy(src / "run.h5", dst / "run.h5")
    shutil.copy((ckpt_from or src) / "run.ckpt.h5", dst / "run.ckpt.h5")
    return dst / "run.h5"


def refused(capsys, out, *fragments):
    """``sphframe run --resume -o out`` exits 2 with one `error:` line naming every fragment."""
    argv = ["run", str(DAM), "-q", *[a for s in SETS for a in ("--set", s)], "-o", str(out), "--resume"]
    code = main(argv)
    err = capsys.readouterr().err
    assert code == 2 and err.startswith("error:") and err.count("\n") == 1 and "Traceback" not in err, err
    for fragment in fragments:
        assert fragment in err, f"{fragment!r} not in {err!r}"
    return err


# ---- digests -------------------------------------------------------------------------------------------
def test_a_checkpoint_records_the_digest_of_every_dataset(pair):
    cut, _, _ = pair
    stored = read_checkpoint(checkpoint_path(cut / "run.h5"))
    with h5py.File(checkpoint_path(cut / "run.h5")) as f:
        digests = json.loads(f.attrs["digests"])
        dtype, shape, sha = digests["datasets"]["state/pos"]
        assert (dtype, tuple(shape)) == (f["state/pos"].dtype.str, f["state/pos"].shape) and len(sha) == 64
        assert set(digests["datasets"]) == set(stored.arrays) and "rates/acc" in stored.arrays


def _flip(path, name):
    with h5py.File(path, "a") as f:
        data = f[name][...]
        data.flat[0] = np.nextafter(data.flat[0], np.inf)  # one bit of one value
        f[name][...] = data


def _retype(path, name):
    with h5py.File(path, "a") as f:
        data = f[name][...]
        del f[name]
        f.create_dataset(name, data=data.astype(np.float32))


def _reshape(path, name):
    with h5py.File(path, "a") as f:
        data = f[name][...]
        del f[name]
        f.create_dataset(name, data=data[..., :-1])


def _delete(path, name):
    with h5py.File(path, "a") as f:
        del f[name]


def _attribute(path, value):
    with h5py.File(path, "a") as f:
        f.attrs["scalars"] = value


@pytest.mark.parametrize("damage,fragment", [
    (lambda p: _flip(p, "state/pos"), "the bytes of state/pos do not match their SHA-256 digest"),
    (lambda p: _flip(p, "state/vel"), "the bytes of state/vel do not match their SHA-256 digest"),
    (lambda p: _retype(p, "state/rho"), "state/rho has dtype <f4, <f8 was written"),
    (lambda p: _reshape(p, "state/vel"), "state/vel has shape"),
    (lambda p: _delete(p, "rates"), "rates/"),
    (lambda p: _delete(p, "state/pos"), "state/pos is missing"),
    (lambda p: _attribute(p, "{not json"), "its attributes do not match their SHA-256 digest"),
    (lambda p: _attribute(p, json.dumps({"time": 1.0})), "its attributes do not match"),
    (lambda p: p.write_bytes(p.read_bytes()[: p.stat().st_size // 2]), "not a readable HDF5 file"),
    (lambda p: p.write_bytes(b""), "(empty)"),
    (lambda p: (p.unlink(), p.mkdir()), "(a folder, not a file)"),
], ids=["pos-bit", "vel-bit", "dtype", "shape", "no-group", "no-dataset", "bad-json", "other-json", "truncated",
        "empty", "folder"])
def test_a_damaged_checkpoint_is_one_line_saying_what_to_do(pair, tmp_path, capsys, damage, fragment):
    out = copy_pair(pair[0], tmp_path)
    ckpt = checkpoint_path(out)
    damage(ckpt)
    before = out.read_bytes()
    refused(capsys, out, f"checkpoint {ckpt} is damaged", fragment, "delete it and run again without --resume",
            "or restore it")
    assert out.read_bytes() == before  # the refused resume touched nothing
    with pytest.raises(CheckpointDamaged):  # and the simulation refuses it too, before it writes
        Simulation(experiment(out)).run(resume=True)
    assert out.read_bytes() == before


def test_a_checkpoint_of_the_old_format_is_refused(pair, tmp_path, capsys):
    out = copy_pair(pair[0], tmp_path)
    with h5py.File(checkpoint_path(out), "a") as f:
        f.attrs["format"] = 1
    refused(capsys, out, "format 1", "without digests", "run again without --resume")


# ---- the run file and its checkpoint: one run, one moment ------------------------------------------------
def test_a_run_file_older_than_its_checkpoint_is_refused(pair, tmp_path, capsys):
    cut, early, _ = pair
    out = copy_pair(early, tmp_path, ckpt_from=cut)  # the file restored from a backup taken earlier
    refused(capsys, out, f"run file {out} is older than its checkpoint",
            "restore the run file that was written with the checkpoint", "or run again without --resume")


def test_a_checkpoint_older_than_its_run_file_is_refused(pair, tmp_path, capsys):
    cut, early, _ = pair
    out = copy_pair(cut, tmp_path, ckpt_from=early)  # the file went on; its checkpoint is an old copy
    refused(capsys, out, f"is older than run file {out}", "restore the checkpoint written last with the file")


def test_a_run_file_missing_snapshots_or_rows_is_refused(pair, tmp_path, capsys):
    out = copy_pair(pair[0], tmp_path)
    with h5py.File(out, "a") as f:
        del f["snapshots/000001"]
    refused(capsys, out, "older than its checkpoint", "holds 2 of the 3 snapshots")
    out = copy_pair(pair[0], tmp_path)
    with h5py.File(out, "a") as f:
        f["probes/front"].resize(2, axis=0)
    refused(capsys, out, "older than its checkpoint", "probe front holds 2 of the")


def test_a_run_file_of_another_moment_is_refused(pair, tmp_path, capsys):
    out = copy_pair(pair[0], tmp_path)
    with h5py.File(out, "a") as f:
        rows = f["probes/energy"]
        n = json.loads(h5py.File(checkpoint_path(out)).attrs["probe_rows"])["energy"]
        rows[n - 1, 0] += 1e-6  # its last counted row is not the one the checkpoint saw
    refused(capsys, out, "do not hold the same run up to the checkpoint", "restore the pair")


def test_a_checkpoint_of_another_run_is_refused(pair, tmp_path, capsys):
    other = cut_run(tmp_path / "other")  # the same experiment, another run id
    out = copy_pair(pair[0], tmp_path / "mixed", ckpt_from=other.parent)
    refused(capsys, out, "belongs to another run", "restore the run file or the checkpoint")


def test_a_kill_while_the_checkpoint_was_renamed_still_resumes(pair, tmp_path):
    """The file names the new checkpoint as pending, the old one as written: either is its own."""
    cut, early, final = pair
    out = copy_pair(cut, tmp_path)
    with h5py.File(out, "a") as f, h5py.File(early / "run.ckpt.h5") as old:
        assert f.attrs["checkpoint_pending"] == f.attrs["checkpoint_step"]
        f.attrs["checkpoint_step"] = old.attrs["steps"]  # killed after the rename, before the second mark
    assert check_resume(experiment(out), out) == checkpoint_path(out)
    sim = Simulation(experiment(out))
    assert sim.run(resume=True).status == "completed" and same_state(state_of(sim), final)


def test_a_resume_after_the_checks_is_still_bit_for_bit(pair, tmp_path):
    out = copy_pair(pair[0], tmp_path)
    sim = Simulation(experiment(out))
    assert sim.run(resume=True).status == "completed" and same_state(state_of(sim), pair[2])


def test_a_resume_with_a_name_too_long_is_one_line(tmp_path, capsys):
    refused(capsys, tmp_path / ("a" * 300 + ".h5"), "cannot read run file", "File name too long")


# ---- random damage: a bit-exact resume or one line, never another result -----------------------------------
from hypothesis import HealthCheck, given, seed, settings, strategies as st  # noqa: E402

from sphframe.errors import ExperimentError  # noqa: E402
from sphframe.run.output import OutputError  # noqa: E402


# a fixed seed and no example database: the same examples every time; half of the damage falls into the
# first 4 kB of a file (the superblock, the root's attributes and the first object headers)
@seed(35)
@settings(max_examples=32, deadline=None, database=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])
@given(which=st.sampled_from(["run.ckpt.h5", "run.h5"]),
       where=st.one_of(st.integers(0, 4095), st.floats(0.0, 1.0, exclude_max=True)),
       length=st.integers(1, 64), mask=st.integers(1, 255))
def test_random_damage_resumes_bit_for_bit_or_is_refused_in_one_line(pair, tmp_path_factory, which, where, length,
                                                                      mask):
    cut, _, final = pair
    out = copy_pair(cut, tmp_path_factory.mktemp("damaged"))
    target = out.parent / which
    raw = bytearray(target.read_bytes())
    start = min(where, len(raw) - 1) if isinstance(where, int) else int(where * len(raw))
    for i in range(start, min(start + length, len(raw))):
        raw[i] ^= mask
    target.write_bytes(bytes(raw))
    sim = None
    try:
        sim = Simulation(experiment(out))
        result = sim.run(resume=True)
    except (OutputError, ExperimentError) as exc:  # what `sphframe run` prints as one `error:` line, exit 2
        assert "\n" not in str(exc) and str(exc), repr(exc)
        return
    assert result.status == "completed"
    assert same_state(state_of(sim), final), f"{which}: bytes {start}..{start + length} ^ {mask} gave another result"


# ---- signals from the first instruction ---------------------------------------------------------------------
def _command(out, console: bool):
    script = Path(sys.executable).parent / "sphframe"
    head = [str(script)] if console and script.exists() else [sys.executable, "-m", "sphframe.cli"]
    return head + ["run", str(DAM), "-q", *[a for s in SETS for a in ("--set", s)], "-o", str(out)]


def _catches_sigterm(pid) -> bool:
    """The process has a handler for SIGTERM (Python has none of its own): sphframe's first instruction ran."""
    try:
        with open(f"/proc/{pid}/status") as f:
            caught = next(int(line.split()[1], 16) for line in f if line.startswith("SigCgt:"))
    except (OSError, StopIteration):
        return False
    return bool(caught >> (signal.SIGTERM - 1) & 1)


@pytest.mark.parametrize("sig,when,console", [
    (signal.SIGTERM, "first", False),
    (signal.SIGINT, "first", True),
    (signal.SIGTERM, "file", True),
    (signal.SIGINT, "file", False),
], ids=["term-first", "int-first-console", "term-file-console", "int-file"])
def test_a_signal_during_start_up_is_one_line_and_an_interrupted_file(tmp_path, sig, when, console):
    """``first``: as soon as sphframe's handlers are in place (before its imports; where /proc cannot
    tell, 0.3 s after the start), ``file``: once the run file exists (the run is set up or compiles)."""
    out = tmp_path / "early.h5"
    env = {**os.environ, "NUMBA_NUM_THREADS": "1"}
    proc = subprocess.Popen(_command(out, console), env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    t0 = time.monotonic()
    if when == "file":
        while not out.exists() and proc.poll() is None and time.monotonic() - t0 < 60:
            time.sleep(0.005)
        time.sleep(0.05)
    elif os.path.exists(f"/proc/{proc.pid}/status"):
        while not _catches_sigterm(proc.pid) and proc.poll() is None and time.monotonic() - t0 < 60:
            time.sleep(0.001)
    else:
        time.sleep(0.3)
    assert proc.poll() is None, proc.communicate()
    proc.send_signal(sig)
    _, err = proc.communicate(timeout=60)
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert proc.returncode == 128 + sig, err
    assert len(lines) == 1 and "Traceback" not in err and signal.Signals(sig).name in lines[0], err
    if when == "file" or out.exists():
        with h5py.File(out) as f:
            assert f.attrs["status"] == "interrupted", dict(f.attrs)


def test_a_signal_whose_raise_compiled_code_swallowed_still_stops_the_run(tmp_path, capsys):
    """A raise from a signal handler that lands in a ctypes callback (LLVM's object cache while a loop
    compiles) is swallowed and printed as 'Exception ignored': the signal stays pending, the run stops on
    it (here: pending before the run starts), nothing is printed for the swallowed raise, and the
    command exits 128 + signal with one line."""
    import ctypes

    from sphframe.cli import _quiet_swallowed_interrupts
    from sphframe.errors import Interrupted, clear_signal, note_signal, pending_signal

    previous_hook = sys.unraisablehook
    sys.unraisablehook = _quiet_swallowed_interrupts
    try:
        @ctypes.CFUNCTYPE(None)
        def callback():  # what LLVM's notify callback does when the handler raises inside it
            note_signal(signal.SIGTERM)
            raise Interrupted("interrupted by SIGTERM", signal.SIGTERM)

        callback()  # swallowed by ctypes
    finally:
        sys.unraisablehook = previous_hook
    assert "Exception ignored" not in capsys.readouterr().err
    assert pending_signal() == signal.SIGTERM
    out = tmp_path / "swallowed.h5"
    try:
        code = main(["run", str(DAM), "-q", *[a for s in SETS for a in ("--set", s)], "-o", str(out)])
    finally:
        clear_signal()
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 128 + signal.SIGTERM and len(err) == 1 and "SIGTERM" in err[0], err
    with h5py.File(out) as f:
        assert f.attrs["status"] == "interrupted"
    assert pending_signal() is None


# ---- Ctrl-C on a sweep ----------------------------------------------------------------------------------------
def test_ctrl_c_on_a_sweep_stops_its_cluster_in_seconds_and_keeps_the_finished_points(tmp_path):
    """SIGINT to the sweep's process group (what a terminal's Ctrl-C sends) once the first of 200 points
    is done: the workers ignore it, the sweep closes its cluster and exits 130 with one line."""
    import csv
    import threading

    ends = ",".join(f"{0.003 + i * 1e-6:.6f}" for i in range(200))
    out = tmp_path / "sw"
    cmd = [sys.executable, "-m", "sphframe.cli", "sweep", str(DAM), "--set", "dx=0.0073", "--set",
           "time.output_interval=0.001", "--grid", f"time.end={ends}", "-o", str(out), "--workers", "2"]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True,
                            env={**os.environ, "PYTHONUNBUFFERED": "1", "NUMBA_NUM_THREADS": "1"})
    first = threading.Event()

    def read():
        for line in proc.stdout:
            if line.startswith("[") and "/200]" in line:
                first.set()

    threading.Thread(target=read, daemon=True).start()
    try:
        first.wait(90)
        assert proc.poll() is None, proc.stderr.read()
        os.killpg(proc.pid, signal.SIGINT)
        t0 = time.monotonic()
        err = proc.stderr.read()
        proc.wait(30)
        took = time.monotonic() - t0
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert proc.returncode == 130 and took < 15, (proc.returncode, took, err[-2000:])
    assert len(lines) == 1 and "Traceback" not in err and "SIGINT" in lines[0], err[-2000:]
    for _ in range(50):  # the workers went with the cluster
        try:
            os.killpg(proc.pid, 0)
        except ProcessLookupError:
            break
        time.sleep(0.1)
    else:
        raise AssertionError("processes of the sweep outlived it")
    with open(out / "results.csv") as f:
        rows = list(csv.DictReader(f))
    done = [r for r in rows if r["status"] == "completed"]
    assert len(rows) == 200 and done, "the first point's row was not kept"
    finals = [p for p in (out / "runs").glob("*.h5") if not p.name.endswith(".partial.h5")]
    assert {r["key"] for r in done} <= {p.stem for p in finals}
    for p in finals:  # every finished run file is whole: a rerun takes it from the cache
        with h5py.File(p) as f:
            assert f.attrs["status"] == "completed"
