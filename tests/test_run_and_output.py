"""A run's HDF5 file, user-code probes through the Python API, and blow-up diagnostics that keep
the output written so far."""
import json
import sys

import h5py
import numpy as np
import pytest

from conftest import ROOT
from sphframe.experiment.config import load_experiment
from sphframe.run.simulation import Simulation, SimulationError

sys.path.insert(0, str(ROOT / "examples"))
import custom_probe  # noqa: E402

DX = 0.0073  # L/dx = 20, test-sized


def test_user_probe_and_file_layout(tmp_path):
    out = tmp_path / "run.h5"
    cols, data = custom_probe.main(end=0.08, dx=DX, output=str(out))
    assert cols == ["time", "x", "y"]
    # the column falls: the centre of mass moves right and down, from (L/2, L) at rest
    assert data[0, 1] == pytest.approx(0.073, abs=0.002) and data[0, 2] == pytest.approx(0.146, abs=0.002)
    assert data[-1, 1] > data[0, 1] + 0.002 and data[-1, 2] < data[0, 2] - 0.002
    with h5py.File(out) as f:
        assert f.attrs["status"] == "completed"
        exp = json.loads(f.attrs["experiment"])
        assert exp["kernel"]["type"] == "wendland_c2" and exp["dx"] == DX  # the default preset, recommended
        plugins = json.loads(f.attrs["plugins"])
        assert plugins["sphframe"] and plugins["kernel:wendland_c2"].startswith("sphframe")
        snaps = sorted(f["snapshots"])
        times = [f["snapshots"][k].attrs["time"] for k in snaps]
        assert times[0] == 0.0 and times[-1] == pytest.approx(0.08, abs=1e-3)
        g = f["snapshots"][snaps[-1]]
        n = f.attrs["n_particles"]
        assert g["pos"].shape == (2, n) and g["rho"].shape == (n,)
        # snapshots are in permanent-id order: walls do not move
        walls = f["particles/kind"][...] == 1
        p0 = f["snapshots"][snaps[0]]["pos"][...]
        assert np.array_equal(p0[:, walls], g["pos"][...][:, walls])
        assert set(f["probes"]) == {"front", "energy", "centre_of_mass"}
        assert json.loads(f["probes/front"].attrs["units"]) == ["s", "m"]


def test_blow_up_is_diagnosed_and_output_kept(tmp_path):
    out = tmp_path / "blow.h5"
    # a far too large CFL makes the pressure waves unstable within a few steps
    exp = load_experiment(ROOT / "examples" / "dam_break_2d.yaml",
                          [f"dx={DX}", "time.end=0.2", "time.output_interval=0.0005", "integrator.cfl=1.0",
                           "sound_speed_coefficient=5", f"output.path={out}", "preset=paper"])
    sim = Simulation(exp)
    with pytest.raises(SimulationError) as err:
        sim.run()
    msg = str(err.value)
    assert "t = " in msg and "step" in msg and "fluid particle" in msg
    assert any(w in msg for w in ("density", "NaN", "crossed the wall", "left the domain"))
    with h5py.File(out) as f:
        assert f.attrs["status"] == "failed" and f.attrs["message"] == msg
        assert len(f["snapshots"]) >= 1
        assert f["probes/front"].shape[0] >= 1


def test_cli_run_shows_progress_and_exit_codes(tmp_path):
    import subprocess

    out = tmp_path / "cli.h5"
    r = subprocess.run([sys.executable, "-m", "sphframe.cli", "run", str(ROOT / "examples" / "dam_break_2d.yaml"),
                        "--set", f"dx={DX}", "--set", "time.end=0.01", "-o", str(out), "--progress-every", "0"],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert "particle-steps/s" in r.stdout and "ETA" in r.stdout and out.exists()


def test_a_running_file_can_be_read_and_analysed(tmp_path):
    """While the run still writes its file (HDF5's lock held), read_probe, read_snapshots and
    analyse_run see what was flushed (the snapshots so far and their probe rows), status 'running'."""
    from sphframe.analysis.run import analyse_run
    from sphframe.run.output import read_probe, read_snapshots

    out = tmp_path / "live.h5"
    seen = {}

    class Peek(Simulation):
        def on_step(self):
            if self.step_count == 40:
                cols, data = read_probe(out, "front")
                seen["front"] = data
                seen["snapshots"] = [t for t, _ in read_snapshots(out)]
                seen["status"] = analyse_run(out, verbose=False).status

    exp = load_experiment(ROOT / "examples" / "dam_break_2d.yaml",
                          [f"dx={DX}", "time.end=0.02", "time.output_interval=0.002", f"output.path={out}"])
    sim = Peek(exp)
    sim.run()
    assert seen["status"] == "running"
    assert len(seen["snapshots"]) >= 1 and seen["snapshots"][0] == 0.0
    assert seen["front"].shape[0] >= 1 and np.isfinite(seen["front"]).all()
    with h5py.File(out) as f:  # and the finished file is intact
        assert f.attrs["status"] == "completed" and len(f["snapshots"]) > len(seen["snapshots"])
