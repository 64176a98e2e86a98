"""The flume's return pump (``scene.N.pump``): overtopped water back onto the flume's free surface.

A small flume whose reservoir behind the crest holds a block of water at the start: the pump must
move it onto the outlet at its rate, keep every particle and its mass, leave the overtopping section
uncounted (a pumped particle jumps over it), resume from a checkpoint bit for bit, and refuse bad
pump settings with one line naming the field."""
import subprocess
import sys

import h5py
import numpy as np
import pytest

from sphframe.experiment.config import ExperimentError, make_experiment
from sphframe.analysis.run import read_run
from sphframe.core.particles import FLUID
from sphframe.run.simulation import Simulation

DX = 0.05
RATE = 0.1  # m^2/s
BLOCK = ([3.6, 0.22], [4.4, 0.42])  # m: 0.8 x 0.2 m of water in the reservoir (floor 0.2 m)


def flume(**pump):
    pump = {"intake": "reservoir", "outlet": [0.5, 1.5], "rate": RATE, **pump}
    return {"type": "flume", "still_water_level": 0.5, "segments": [
        {"type": "flat", "length": 2.0},
        {"type": "slope", "ratio": 2, "to_freeboard": 0.1},          # up to the crest at 0.6 m, x = 3.2
        {"type": "flat", "length": 0.3, "label": "crest"},
        {"type": "vertical", "height": -0.4},                          # reservoir floor at 0.2 m
        {"type": "flat", "length": 1.0, "label": "reservoir"}], "pump": pump}


def experiment(end=0.6, checkpoint=None, **pump):
    fields = dict(name="pump", dx=DX, scene=[flume(**pump), {"type": "fluid_block", "lower": BLOCK[0],
                                                             "upper": BLOCK[1]}],
                  kernel={"type": "wendland_c2"}, boundary={"type": "dynamic"},
                  probes=[{"type": "overtopping", "x": 3.2, "interval": 0.01}],
                  time={"end": end, "output_interval": 0.1}, output={"snapshots": False})
    if checkpoint is not None:
        fields["checkpoint"] = checkpoint
    return make_experiment(**fields)


@pytest.fixture(scope="module")
def pumped(tmp_path_factory):
    path = tmp_path_factory.mktemp("pump") / "pump.h5"
    sim = Simulation(experiment(), output_path=path)
    block = (sim.state.pos[0] > 3.5) & (sim.state.kind == FLUID)
    ids = np.sort(sim.state.pid[block])
    n_fluid, mass = sim.state.count(FLUID), sim.state.mass[sim.state.kind == FLUID].sum()
    sim.run()
    return sim, path, ids, n_fluid, mass


def test_the_pump_moves_the_reservoir_water_at_its_rate(pumped):
    sim, path, ids, n_fluid, mass = pumped
    vol = DX * DX
    pump = sim.pumps[0]
    assert abs(pump.returned_volume - RATE * sim.time) <= vol  # the capacity used, to one particle
    assert pump.returned == round(pump.returned_volume / vol)
    s = sim.state
    back = np.isin(s.pid, ids) & (s.pos[0] < 3.2)  # reservoir water now seaward of the crest
    assert back.sum() == pump.returned
    # every particle and its mass kept; nothing lost
    assert s.count(FLUID) == n_fluid and s.mass[s.kind == FLUID].sum() == pytest.approx(mass, rel=1e-12)
    assert not sim.lost
    run = read_run(path)
    returned = run.probes["pump"].column("returned_volume")
    assert returned[-1] == pytest.approx(pump.returned_volume) and np.all(np.diff(returned) >= 0.0)
    # the jumps over the crest section are not crossings
    over = run.probes["overtopping"]
    assert over.column("cumulative_volume")[-1] == 0.0 and over.column("seaward_crossings")[-1] == 0.0


def test_pumped_water_lands_on_the_outlet_surface(tmp_path):
    sim = Simulation(experiment(end=0.08), output_path=tmp_path / "p.h5")
    sim.run()
    s = sim.state
    moved = (s.kind == FLUID) & (s.pos[0] < 3.2) & (s.pos[1] > 0.5)  # above the still water
    assert 0 < moved.sum() <= sim.pumps[0].returned
    assert np.all((s.pos[0, moved] > 0.5) & (s.pos[0, moved] < 1.5))
    # none closer than 0.9 dx to another fluid particle
    fluid = np.flatnonzero(s.kind == FLUID)
    for i in np.flatnonzero(moved):
        d = np.hypot(*(s.pos[:, fluid] - s.pos[:, i:i + 1]))
        assert np.sort(d)[1] > 0.9 * DX


def test_no_pump_leaves_the_reservoir_water_where_it_is(tmp_path):
    exp = experiment(end=0.1)
    exp.scene[0].pump = None
    sim = Simulation(exp, output_path=tmp_path / "p.h5")
    sim.run()
    assert sim.pumps == [] and (sim.state.pos[0, sim.state.kind == FLUID] > 3.5).sum() > 0
    assert "pump" not in read_run(tmp_path / "p.h5").probes


def test_resume_with_a_pump_is_bit_for_bit(tmp_path):
    ref = Simulation(experiment(end=0.3), output_path=tmp_path / "ref.h5")
    ref.run()
    cut = Simulation(experiment(end=0.3, checkpoint={"interval": 0.15}), output_path=tmp_path / "cut.h5")
    cut.exp.time.max_steps = None
    stop_at = 0.16

    class Stop(Exception):
        pass

    def stop_after_checkpoint(info):
        if cut.time > stop_at:
            raise Stop
    try:
        cut.run(progress=stop_after_checkpoint, progress_every=0.0)
    except Stop:
        pass
    again = Simulation(experiment(end=0.3, checkpoint={"interval": 0.15}), output_path=tmp_path / "cut.h5")
    again.run(resume=True)
    order_a, order_b = np.argsort(ref.state.pid), np.argsort(again.state.pid)
    assert np.array_equal(ref.state.pos[:, order_a], again.state.pos[:, order_b])
    assert again.pumps[0].returned_volume == ref.pumps[0].returned_volume


@pytest.mark.parametrize("pump, field", [
    ({"intake": "tank"}, "no segment is labelled 'tank'"),
    ({"outlet": [1.5, 0.5]}, "pump.outlet: give [x_from, x_to]"),
    ({"outlet": [3.6, 4.0]}, "pump.outlet [3.6, 4] m is not over the still water"),
    ({"outlet": [0.5, 0.52]}, "pump.outlet [0.5, 0.52] m is shorter than dx"),
    ({"rate": 0.0}, "rate"),
])
def test_bad_pump_settings_name_the_field(pump, field):
    with pytest.raises(ExperimentError) as err:
        Simulation(experiment(**pump), output_path=None)
    lines = str(err.value).strip().splitlines()  # the validation's header line, then one per field
    assert field in lines[-1] and "scene.0" in lines[-1] and len(lines) <= 2


def test_bad_pump_on_the_command_line_exits_2(tmp_path):
    yaml = tmp_path / "e.yaml"
    import json
    exp = experiment().model_dump(mode="json")
    exp["scene"][0]["pump"]["intake"] = "tank"
    yaml.write_text(json.dumps(exp))
    r = subprocess.run([sys.executable, "-m", "sphframe.cli", "validate", str(yaml)], capture_output=True,
                       text=True)
    assert r.returncode == 2 and "no segment is labelled 'tank'" in r.stderr
    assert "Traceback" not in r.stderr


def test_a_relocated_particle_counts_again_in_first_mode(pumped):
    sim = pumped[0]
    probe = next(p for p in sim.probes if p.type_name == "overtopping")
    i = int(np.flatnonzero(sim.state.kind == FLUID)[0])
    j = sim.state.pid[i]
    probe._counted[j] = 1  # as if it had overtopped once already
    probe._side[j] = -probe._side[j]
    probe.relocated(sim, np.array([i]))
    assert probe._counted[j] == 0
    assert probe._side[j] == (1 if sim.state.pos[0, i] > probe.config.x else -1)


def test_in_turn_placement_fills_the_outlet_columns_one_after_another(tmp_path):
    sim = Simulation(experiment(end=0.08, placement="in_turn"), output_path=tmp_path / "p.h5")
    sim.run()
    s, pump = sim.state, sim.pumps[0]
    moved = (s.kind == FLUID) & (s.pos[0] < 3.2) & (s.pos[1] > 0.5)
    n = int(moved.sum())
    assert n == pump.returned >= 2 and pump.next_column == n
    centres = 0.5 + (np.arange(n) + 0.5) * DX  # the outlet [0.5, 1.5] m holds 20 columns from 0.5 m
    assert np.allclose(np.sort(s.pos[0, moved]), centres, atol=0.1 * DX)
