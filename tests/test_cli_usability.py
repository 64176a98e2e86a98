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
