"""Callbacks around the time loop (sphframe.run.callbacks): a user callback sees start, every step and
finish in order; one that raises ends the run as failed with its file closed; the built-in ones are
composed as before; a callback's ``saved`` schedule survives a checkpoint; a Model stepped on its
own gives what the Simulation gives."""
import signal

import h5py
import numpy as np
import pytest

from conftest import ROOT
from sphframe.experiment.config import load_experiment
from sphframe.run.callbacks import (Callback, Checkpoints, EarlyWarnings, ProbeSampling, Progress, SignalStop,
                                    Snapshots, StepHook)
from sphframe.run.model import Model
from sphframe.run.simulation import Simulation

DAM = ROOT / "examples" / "dam_break_2d.yaml"


def experiment(out, *sets):
    return load_experiment(DAM, ["dx=0.0073", "time.end=0.004", "time.output_interval=0.002",
                                 f"output.path={out}", *sets])


class Recorder(Callback):
    def __init__(self):
        self.events = []

    def start(self, sim, resumed):
        self.events.append(("start", sim.time, resumed, sim.writer.n_snapshots))

    def after_step(self, sim):
        self.events.append(("step", sim.time, sim.step_count))

    def finish(self, sim, status):
        self.events.append(("finish", sim.time, status))


def test_a_user_callback_sees_start_every_step_and_finish_in_order(tmp_path):
    rec = Recorder()
    result = Simulation(experiment(tmp_path / "r.h5"), callbacks=[rec]).run()
    assert result.status == "completed" and result.steps > 3
    start, *steps, finish = rec.events
    assert start == ("start", 0.0, False, 0)  # before the probes and the snapshot of t = 0
    assert [e[0] for e in steps] == ["step"] * result.steps
    assert [e[2] for e in steps] == list(range(1, result.steps + 1))
    times = [e[1] for e in steps]
    assert all(a < b for a, b in zip(times, times[1:])) and times[-1] == result.time >= 0.004 - 1e-12
    assert finish == ("finish", result.time, "completed")


class Raises(Recorder):
    def after_step(self, sim):
        super().after_step(sim)
        if sim.step_count == 3:
            raise RuntimeError("a user callback's bug")


def test_a_callback_that_raises_ends_the_run_as_failed_with_its_file_closed(tmp_path):
    out = tmp_path / "raises.h5"
    before = signal.getsignal(signal.SIGINT)
    rec = Raises()
    with pytest.raises(RuntimeError, match="a user callback's bug"):
        Simulation(experiment(out), callbacks=[rec]).run()
    assert rec.events[-1][0] == "finish" and rec.events[-1][2] == "failed"  # it was finished too
    assert [e[0] for e in rec.events].count("step") == 3
    assert signal.getsignal(signal.SIGINT) is before  # the signal handlers are back
    with h5py.File(out, "a") as f:  # closed: it opens for writing
        assert f.attrs["status"] == "failed"
        assert "RuntimeError: a user callback's bug" in f.attrs["message"] and f.attrs["steps"] == 3


def test_the_built_in_callbacks_are_composed_as_before(tmp_path):
    mine = Recorder()
    full = Simulation(experiment(tmp_path / "c.h5", "stability.monitor_every=5", "checkpoint={interval: 0.01}",
                                 "output.snapshots=true"), callbacks=[mine])
    kinds = [type(c) for c in full.compose_callbacks(progress=print)]
    assert kinds == [EarlyWarnings, StepHook, Recorder, Checkpoints, SignalStop, Progress, ProbeSampling, Snapshots]
    assert [type(c) for c in full.compose_callbacks(write=False)] == [EarlyWarnings, StepHook, Recorder, SignalStop,
                                                                     ProbeSampling]
    bare = Simulation(experiment(tmp_path / "b.h5", "stability.monitor_every=0", "output.snapshots=false"))
    assert [type(c) for c in bare.compose_callbacks()] == [StepHook, SignalStop, ProbeSampling]


class Counter(Callback):
    """Counts steps; the count is in the checkpoint (``saved``).  ``cut_at``: stop there as a kill would."""

    saved = ("steps",)

    def __init__(self, cut_at=None):
        self.cut_at = cut_at

    def start(self, sim, resumed):
        if not resumed:
            self.steps = 0

    def after_step(self, sim):
        self.steps += 1
        if self.cut_at is not None and sim.time >= self.cut_at:
            raise KeyboardInterrupt


class MoreSaved(Counter):
    saved = ("steps", "other")


def test_a_callbacks_saved_attributes_survive_a_checkpoint(tmp_path):
    from sphframe.run.checkpoint import ResumeError

    out = tmp_path / "cut.h5"
    exp = experiment(out, "checkpoint={interval: 0.002}")
    with pytest.raises(KeyboardInterrupt):
        Simulation(exp, callbacks=[Counter(cut_at=0.003)]).run()  # after the checkpoint at 0.002 s
    with h5py.File(out) as f:
        assert f.attrs["status"] == "interrupted"
    with pytest.raises(ResumeError, match="holds no 'other' of MoreSaved: resume with the callbacks"):
        Simulation(exp, callbacks=[MoreSaved()]).run(resume=True)
    again = Counter()  # its start does not set `steps` on a resume: the checkpoint's count goes on
    result = Simulation(exp, callbacks=[again]).run(resume=True)
    assert result.status == "completed" and again.steps == result.steps


def test_a_model_stepped_alone_ends_where_the_simulation_ends(tmp_path):
    exp = experiment(tmp_path / "m.h5")
    sim = Simulation(exp)
    sim.run(write=False)
    model = Model(exp)
    while model.time < exp.time.end - 1e-12:
        model.step()
    assert model.step_count == sim.step_count and model.time == sim.time
    for name in ("pos", "vel", "rho"):
        assert np.array_equal(getattr(model.state, name), getattr(sim.state, name)), name
    assert sim.model.state is sim.state  # the simulation forwards to its model
    sim.time = 1.0
    assert sim.model.time == 1.0 and "time" not in vars(sim)
