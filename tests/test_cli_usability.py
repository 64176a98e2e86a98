"""The command line as a new user meets it: where run files go and how messages name them, the
progress line while the loop compiles, a closed pipe, what `sphframe plugins` lists, the sweep's
wall_time without the compilation, a local cluster that takes no fixed port, the converge chart's axis."""
from __future__ import annotations

import os
import subprocess
import sys
import warnings
from pathlib import Path
from types import SimpleNamespace

import pytest

from sphframe.cli import main
from sphframe.experiment.config import load_experiment
from sphframe.run import simulation as simulation_module
from sphframe.run.simulation import Simulation, output_path_of

ROOT = Path(__file__).resolve().parents[1]

EXPERIMENT = """\
name: tiny
dx: 0.02
scene:
  - {type: tank, lower: [0.0, 0.0], upper: [0.2, 0.2]}
  - {type: fluid_block, lower: [0.0, 0.0], upper: [0.1, 0.1]}
time: {end: 0.01}
"""


def _experiment(folder: Path, extra: str = "") -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / "exp.yaml"
    path.write_text(EXPERIMENT + extra)
    return path


# ---- paths -------------------------------------------------------------------------------------
def test_a_command_line_path_is_from_the_working_directory_a_file_path_from_the_file(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    exp_file = _experiment(tmp_path / "cases", "output: {path: from_file.h5}\n")
    for given in (Path("cases/exp.yaml"), exp_file):  # relative or absolute: the same pasteable path
        assert output_path_of(load_experiment(given)) == Path("cases/from_file.h5")
        # --set output.path= and -o are command-line paths: from the working directory
        assert output_path_of(load_experiment(given, ["output.path=out/run.h5"])) == Path("out/run.h5")
        assert output_path_of(load_experiment(given, ["output={path: run.h5}"])) == Path("run.h5")
        assert output_path_of(load_experiment(given), "o.h5") == Path("o.h5")
        assert output_path_of(load_experiment(given), tmp_path / "o.h5") == Path("o.h5")
    # the default <name>.h5 beside the experiment file
    assert output_path_of(load_experiment(_experiment(tmp_path / "other"))) == Path("other/tiny.h5")


def test_a_run_file_outside_the_working_directory_is_named_by_its_absolute_path(tmp_path, monkeypatch):
    (tmp_path / "work").mkdir()
    monkeypatch.chdir(tmp_path / "work")
    exp = load_experiment(_experiment(tmp_path / "cases"))
    assert output_path_of(exp) == tmp_path / "cases" / "tiny.h5"
    assert output_path_of(exp, "../cases/x.h5") == tmp_path / "cases" / "x.h5"


def test_run_names_the_run_file_as_it_can_be_pasted(tmp_path, monkeypatch, capsys):
    """The refusal to replace a run file names it relative to the working directory, where
    --set output.path= put it (not beside the experiment)."""
    monkeypatch.chdir(tmp_path)
    exp_file = _experiment(tmp_path / "cases")
    (tmp_path / "mine.h5").write_bytes(b"")
    assert main(["run", str(exp_file), "--set", "output.path=mine.h5", "-q"]) == 2
    err = capsys.readouterr().err
    assert "output file mine.h5 already exists" in err and "Traceback" not in err


def test_run_help_says_where_relative_paths_start(capsys):
    with pytest.raises(SystemExit):
        main(["run", "--help"])
    text = " ".join(capsys.readouterr().out.split())
    assert "from the working directory" in text and "from the experiment file's folder" in text


# ---- progress --------------------------------------------------------------------------------
def _progress_at(monkeypatch, now, step_count, time, first_step_wall, mark=(0.0005, 1)):
    """The progress callback's report at wall clock ``now`` (its run started at 0), the first step having
    taken ``first_step_wall`` s and ended at ``mark`` = (time, steps)."""
    from sphframe.run.callbacks import Progress

    progress = Progress(report=None, clock=lambda: now)
    progress.t0, progress.first_wall, progress.mark = 0.0, first_step_wall, mark or (0.0, 0)
    fake = SimpleNamespace(time=time, step_count=step_count, dt=5e-4, lost=[], state=SimpleNamespace(n=1000),
                           exp=SimpleNamespace(time=SimpleNamespace(end=10.0)))
    return progress.info(fake)


def test_no_eta_until_steps_past_the_compiling_first_step(monkeypatch):
    from sphframe.cli import progress_line

    # the first step took 30 s (the loop's compilation): right after it, no rate and no ETA
    info = _progress_at(monkeypatch, now=30.0, step_count=1, time=0.0005, first_step_wall=30.0)
    assert info["eta"] != info["eta"] and not info["compiling"]
    line = progress_line(info)
    assert "compiling" in line and "first step 30.0 s" in line and "M particle-steps/s" not in line
    # 2 s later, 1000 more steps took the run from 0.0005 to 1.0005 s: the ETA is that rate's, 18 s
    # for the 9 s left (the whole wall time would have said 32 / 1.0005 * 9 = 288 s)
    info = _progress_at(monkeypatch, now=32.0, step_count=1001, time=1.0005, first_step_wall=30.0)
    assert info["eta"] == pytest.approx(2.0 / 1.0 * 8.9995)
    assert info["particle_steps_per_s"] == pytest.approx(1000 * 1000 / 2.0)
    assert "ETA 00:18" in progress_line(info) and "0.50 M particle-steps/s" in progress_line(info)
    # before the first step: nothing measured
    info = _progress_at(monkeypatch, now=5.0, step_count=0, time=0.0, first_step_wall=float("nan"), mark=None)
    assert info["compiling"] and "ETA --" in progress_line(info)
    # at the end nothing is left, however short the run was
    info = _progress_at(monkeypatch, now=30.5, step_count=3, time=10.0, first_step_wall=30.0)
    assert info["eta"] == 0.0 and "ETA 00:00" in progress_line(info) and "compiling" not in progress_line(info)


def test_a_real_run_records_the_first_step_and_then_gives_an_eta(tmp_path):
    from sphframe.run.callbacks import Progress

    exp = load_experiment(_experiment(tmp_path), ["time.end=0.004"])
    seen = []
    Simulation(exp, output_path=tmp_path / "r.h5").run(progress=seen.append, progress_every=0.0)
    first = seen[0]
    assert first["steps"] == 1 and first["eta"] != first["eta"] and first["compile_wall"] > 0
    assert all(i["eta"] != i["eta"] for i in seen[:-1] if i["steps"] < 1 + Progress.ETA_AFTER)
    assert seen[-1]["time"] >= 0.004 - 1e-12 and seen[-1]["eta"] == 0.0


# ---- a closed pipe -----------------------------------------------------------------------------
@pytest.mark.parametrize("command", [["plugins"], ["schema"]])
def test_a_reader_that_goes_away_ends_the_command_quietly(command):
    """`sphframe plugins | head`: the reader closes the pipe before the command has written."""
    env = {**os.environ, "PYTHONUNBUFFERED": "0"}
    proc = subprocess.Popen([sys.executable, "-m", "sphframe.cli", *command], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, env=env)
    proc.stdout.close()  # before the first line: the first write meets a closed pipe
    err = proc.stderr.read().decode()
    assert proc.wait(timeout=120) == 0, err
    assert err == "", err


# ---- sphframe plugins --------------------------------------------------------------------------
def test_plugins_lists_the_scene_primitives_and_the_choices_of_fields(capsys):
    from typing import get_args

    from sphframe.experiment.config import SceneItem
    from sphframe.experiment.flume import Segment

    assert main(["plugins"]) == 0
    out = capsys.readouterr().out
    for model in get_args(get_args(SceneItem)[0]):  # every primitive, from the models
        assert f"scene       {model.model_fields['type'].default}" in out
    for model in get_args(get_args(Segment)[0]):  # the flume's segments with their fields
        assert f"segments: type {model.model_fields['type'].default}" in out
    assert "- to_freeboard:" in out and "- intake:" in out  # a segment's field, the pump's
    # a Literal field's choices: the spectra of the irregular wavemakers, the pump's placement
    assert "(one of: jonswap, pierson_moskowitz)" in out and "(one of: lowest, in_turn)" in out


# ---- metrics -----------------------------------------------------------------------------------
def test_wall_time_leaves_out_the_compiling_first_step():
    from sphframe_plugins.metrics import CompileTime, WallTime

    run = SimpleNamespace(attrs={"wall_time": 40.0, "first_step_wall": 33.0})
    assert WallTime(WallTime.Config()).compute(run) == pytest.approx(7.0)
    assert WallTime(WallTime.Config(exclude_first_step=False)).compute(run) == 40.0
    assert CompileTime(CompileTime.Config()).compute(run) == 33.0
    assert "compilation" in WallTime.describe()


# ---- Dask --------------------------------------------------------------------------------------
def test_a_local_cluster_takes_no_fixed_port_and_warns_of_none():
    """With port 8787 taken (another cluster's dashboard), the sweep's cluster says nothing."""
    import socket

    from sphframe.studies.sweep import _Cluster

    held = socket.socket()
    try:
        held.bind(("127.0.0.1", 8787))
        held.listen()
    except OSError:
        pass  # already taken by someone else: as good
    try:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            cluster = _Cluster(workers=1, threads=1)
        try:
            port = cluster.cluster.scheduler.http_server.port
        finally:
            cluster.close()
    finally:
        held.close()
    assert port != 8787
    assert not [w for w in caught if "already in use" in str(w.message)], [str(w.message) for w in caught]


# ---- converge ----------------------------------------------------------------------------------
def test_the_converge_chart_labels_dx_as_the_particle_spacing(tmp_path, monkeypatch):
    import matplotlib.pyplot as plt

    from sphframe.studies.convergence import convergence_chart, gci_three_levels

    figures = []
    monkeypatch.setattr(plt, "close", figures.append)
    dx, phi = [0.04, 0.02, 0.01], [1.3, 1.1, 1.05]
    convergence_chart(tmp_path / "c.png", dx, phi, [1.0, 8.0, 64.0], gci_three_levels(dx, phi), "mu")
    labels = [ax.get_xlabel() for ax in figures[0].axes]
    assert labels == ["particle spacing dx (m)"] * 2
