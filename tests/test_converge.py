"""The convergence advisor: dx ladders, and the whole path (sweep -> metric -> GCI -> advice) with a
metric of known order written in user code, on a LocalCluster."""
import csv
from typing import Literal

import pytest

from sphframe.experiment.config import ExperimentError
from sphframe.studies.converge import ladder, report, run_convergence
from sphframe.interfaces import Metric, MetricConfig
from sphframe.studies.sweep import SweepSpec

TANK = dict(name="box", dx=0.02, sound_speed_coefficient=10.0,
            scene=[{"type": "tank", "lower": [0, 0], "upper": [0.2, 0.2]},
                   {"type": "fluid_block", "lower": [0, 0], "upper": [0.2, 0.1]}],
            time={"end": 1.0, "max_steps": 2, "output_interval": 1.0})


class ManufacturedConfig(MetricConfig):
    type: Literal["manufactured"] = "manufactured"


class Manufactured(Metric):
    """1 + 30 dx^2, read from the run file: second order, limit 1 (-)."""

    type_name = "manufactured"
    Config = ManufacturedConfig

    def compute(self, run):
        return 1.0 + 30.0 * float(run.attrs["dx"]) ** 2


def test_ladders():
    assert ladder(start=0.2, ratio=2.0, levels=3) == pytest.approx([0.2, 0.1, 0.05])
    assert ladder(dx=[0.05, 0.2, 0.1]) == [0.2, 0.1, 0.05]
    with pytest.raises(ExperimentError, match="at least 3"):
        ladder(dx=[0.1, 0.1, 0.05])
    with pytest.raises(ExperimentError, match="ratio > 1"):
        ladder(start=0.2, ratio=0.5, levels=3)


def test_advisor_finds_the_order_and_the_coarsest_adequate_dx(tmp_path, registry):
    if "manufactured" not in registry.names("metric"):
        registry.register(Manufactured)  # a metric in user code: metrics run in this process
    spec = SweepSpec(experiment=TANK, grid={"dx": [0.04, 0.02, 0.01]}, metrics=["manufactured", "steps"],
                     workers=2)
    (row, steps) = run_convergence(spec, tmp_path, tolerance=0.02, log=lambda *a: None)
    assert row["kind"] == "monotone" and row["p"] == pytest.approx(2.0, abs=1e-9)
    assert row["phi_ext"] == pytest.approx(1.0, abs=1e-12)
    # 1 + 30 dx^2: 1.003 at 0.01, 1.012 at 0.02, 1.048 at 0.04 -> 0.02 is the coarsest within 2 %
    assert row["recommended_dx"] == 0.02 and row["deviation"] == pytest.approx(0.012)
    assert row["saving"] == pytest.approx(1.0 - row["wall_recommended_s"] / row["wall_finest_s"])
    assert steps["levels"] == 3 and "kind" in steps
    with open(tmp_path / "convergence.csv") as f:
        levels = list(csv.DictReader(f))
    assert [float(r["dx"]) for r in levels if r["metric"] == "manufactured"] == [0.04, 0.02, 0.01]
    assert (tmp_path / "convergence_manufactured.png").stat().st_size > 10_000
    assert "monotone" in report([row, steps], 0.02)

    lines = []  # a finer level later: only that one runs
    spec.grid["dx"] = [0.04, 0.02, 0.01, 0.005]
    (row, _) = run_convergence(spec, tmp_path, tolerance=0.02, log=lines.append)
    assert "3 cached" in lines[0] and "1 to run" in lines[0]
    assert row["levels"] == 4 and row["phi_fine"] == pytest.approx(1.00075)


def test_too_few_levels_is_said_not_hidden(tmp_path):
    spec = SweepSpec(experiment=TANK, grid={"dx": [0.04, 0.02, 0.01]}, metrics=["mu"], workers=1,
                     set=["time.max_steps=1"])
    (row,) = run_convergence(spec, tmp_path, log=lambda *a: None)
    assert row["levels"] == 0 and "need 3" in row["note"]


def test_command_line_refuses_bad_ladders_before_running(tmp_path, capsys):
    from conftest import ROOT
    from sphframe.cli import main

    exp = str(ROOT / "examples" / "dam_break_2d.yaml")
    assert main(["converge", exp, "--metric", "front_rms", "--dx", "0.02", "0.01", "--out", str(tmp_path)]) == 2
    assert "at least 3" in capsys.readouterr().err
    assert main(["converge", exp, "--dx", "0.02", "0.01", "0.005", "--out", str(tmp_path)]) == 2
    assert "--metric" in capsys.readouterr().err
    assert main(["converge", exp, "--metric", "mu", "--start", "0.1", "--ratio", "2", "--levels", "3",
                 "--tolerance", "2", "--out", str(tmp_path)]) == 2
    assert "--tolerance" in capsys.readouterr().err
    assert not (tmp_path / "runs").exists() or not list((tmp_path / "runs").iterdir())
