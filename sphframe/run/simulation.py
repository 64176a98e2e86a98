"""The simulation: a :class:`~sphframe.run.model.Model` and what happens around its time loop.

``Simulation(experiment, probes=[...], callbacks=[...])`` builds the model (or takes one:
``Simulation(model)``) and its probes; :meth:`Simulation.run` opens the output file, starts the
callbacks, steps the model to ``time.end`` calling every callback after each step, finishes the
callbacks and closes the file with the run's status::

    open the file (or reopen it and restore the checkpoint: model, schedules, wall time)
    callback.start(sim, resumed)            probes and a snapshot at the start time
    while t < time.end:  model.step();  callback.after_step(sim)   (sphframe.run.callbacks)
    callback.finish(sim, status)            the last snapshot, the signal handlers restored
    close the file: status, message, the lost and warnings tables

The built-in callbacks (``sphframe.run.callbacks``) are the early-warning monitor, ``on_step``,
checkpoints, signals, progress, probe sampling and snapshots.

What plugins receive: the plugins that act inside the time step (integrator, wavemakers, pumps) get
the model, which owns what they change.  Probes and callbacks get the simulation: they observe from
around the loop, and may reach the output file (``sim.writer``) or the other probes (``sim.probes``).
The simulation forwards every attribute it does not have itself to its model, read and written
(``sim.state`` is ``sim.model.state``; ``sim.time = 0`` sets the model's time), so a probe or script
written against the single class of earlier versions reads the same names from either.
"""
from __future__ import annotations

import math
import sys
import time as _time
from dataclasses import dataclass
from pathlib import Path

import numba

from sphframe.experiment.config import ExperimentError
from sphframe.interfaces import Probe
from sphframe.limits import check_sampling
from sphframe.core.particles import FLUID
from sphframe.registry import PluginError, get_registry, plugin_code
from sphframe.run.callbacks import (Callback, Checkpoints, EarlyWarnings, ProbeSampling, Progress, RunInterrupted,
                                    SignalStop, Snapshots, StepHook)
from sphframe.run.checkpoint import checkpoint_path, load as load_checkpoint, save as save_checkpoint, verified_resume
from sphframe.run.model import Model, Rates, SimulationError, instantiate
from sphframe.run.output import DiskFull, OutputError, OutputWriter, shown_path, versions
from sphframe.run.pump import PumpRecord

__all__ = ["Simulation", "SimulationError", "RunInterrupted", "RunResult", "Model", "Rates", "Callback",
           "output_path_of", "print_warning"]


@dataclass
class RunResult:
    status: str
    steps: int
    time: float
    wall_time: float
    output: Path | None
    particles: int = 0
    message: str = ""
    lost: int = 0  # fluid particles removed (stability.lost_particles: remove)
    warnings: tuple = ()  # the early-warning lines the run printed (stability.monitor_every)

    @property
    def particle_steps_per_second(self) -> float:
        return self.particles * self.steps / self.wall_time if self.wall_time > 0 else float("nan")


def print_warning(line: str):
    """The default warning stream of :meth:`Simulation.run`: one line on stderr."""
    print(line, file=sys.stderr, flush=True)


def output_path_of(exp, output_path=None) -> Path:
    """The run file of ``exp``: ``output_path``, else ``output.path``, else ``<name>.h5``.  A relative
    path given on the command line (``output_path``, ``-o``, ``--set output.path=``) is taken from the
    working directory, one written in the experiment file (and the default) from that file's folder;
    returned as a user can paste it (:func:`sphframe.run.output.shown_path`)."""
    if output_path is not None:
        return shown_path(output_path)
    p = Path(exp.output.path) if exp.output.path else Path(f"{exp.name}.h5")
    src = getattr(exp, "_source_path", None)
    if not p.is_absolute() and src is not None and not getattr(exp, "_output_from_command_line", False):
        p = Path(src).parent / p
    return shown_path(p)


def check_probes(probes, end: float):
    """Probe names are unique and every interval samples the run (one line naming the probe)."""
    names = [p.name for p in probes]
    dup = {n for n in names if names.count(n) > 1}
    if dup:
        raise ExperimentError(f"probes: names must be unique; repeated: {sorted(dup)} (give each a `name:`)")
    for p in probes:
        try:
            check_sampling(f"probe {p.name}: interval", p.interval, end)
        except ValueError as exc:
            raise ExperimentError(str(exc)) from None


def _ended_by(exc: BaseException, t: float) -> tuple[str, str]:
    """(status, message) of a run that ``exc`` ended at time ``t``."""
    if isinstance(exc, SimulationError):
        return "failed", str(exc)
    if isinstance(exc, KeyboardInterrupt):  # RunInterrupted, or a second signal
        return "interrupted", str(exc) or f"interrupted at t = {t:.6g} s"
    if isinstance(exc, OutputError):  # a full disk
        return "failed", f"t = {t:.6g} s: {exc}"
    if isinstance(exc, Exception):  # anything else (a plugin's bug, memory, disk) is not a completed run
        return "failed", f"t = {t:.6g} s: {type(exc).__name__}: {exc}"
    return "failed", "the run stopped without an error message"


class Simulation:
    """A model, its probes and the callbacks around its time loop (module docstring).

    ``Simulation(experiment, probes=[MyProbe(...)], callbacks=[MyCallback()])`` builds everything
    (``experiment`` may be a built :class:`Model`, whose registry is then used); ``run()`` integrates
    to ``experiment.time.end`` writing the HDF5 output.  Subclasses may override :meth:`extra_probes`
    or :meth:`on_step` (called every step with the simulation; keep it cheap).
    """

    #: scalar attributes a checkpoint saves and restores (JSON), besides the model's and the callbacks'
    saved = ("_wall_before", "_first_step_wall", "warnings")

    def __init__(self, experiment, probes: list[Probe] | tuple = (), registry=None,
                 output_path: str | Path | None = None, overwrite: bool | None = None,
                 callbacks: list[Callback] | tuple = ()):
        given = experiment if isinstance(experiment, Model) else None
        self.exp = given.exp if given else experiment
        self.registry = given.registry if given else (registry or get_registry())
        try:
            own = [instantiate(self.registry, "probe", c) for c in self.exp.probes]
        except PluginError as exc:
            raise ExperimentError(str(exc)) from None
        own += list(probes) + list(self.extra_probes())
        check_probes(own, self.exp.time.end)  # before the model: a bad probe costs no build
        self.model = given or Model(self.exp, self.registry)
        self.probes = own + [PumpRecord(p, self.exp.time.output_interval / 10.0) for p in self.model.pumps]
        check_probes(self.probes, self.exp.time.end)
        self.callbacks = list(callbacks)
        self.active_callbacks: list[Callback] = []  # the run's, composed by run()
        # (time s, step, quantity, value, x, y, z m, line) of each early warning
        self.warnings: list[tuple] = []
        self.writer = None
        self._output_path = output_path
        self._overwrite = overwrite
        self.model.on_relocated.append(self._probes_relocated)
        for probe in self.probes:
            with plugin_code(probe, "setup", self.registry):
                probe.setup(self)

    # ---- the model's attributes, read and written through the simulation ---------------------------
    def __getattr__(self, name):
        model = self.__dict__.get("model")
        if model is None:
            raise AttributeError(f"{type(self).__name__!r} object has no attribute {name!r} (no model yet)")
        return getattr(model, name)

    def __setattr__(self, name, value):
        model = self.__dict__.get("model")
        if (model is not None and name not in self.__dict__ and not hasattr(type(self), name)
                and hasattr(model, name)):
            setattr(model, name, value)
        else:
            object.__setattr__(self, name, value)

    def _probes_relocated(self, index):
        for probe in self.probes:
            with plugin_code(probe, "relocated", self.registry):
                probe.relocated(self, index)

    # ---- hooks for subclasses ----------------------------------------------------------------------
    def extra_probes(self):
        """Probes a subclass adds programmatically (called before the model is built)."""
        return []

    def on_step(self):
        """Called after every step (override in a subclass; keep it cheap)."""

    # ---- the callbacks -----------------------------------------------------------------------------
    def compose_callbacks(self, progress=None, progress_every: float = 2.0, write: bool = True,
                          warn=print_warning) -> list[Callback]:
        """The callbacks of a run (``sphframe.run.callbacks``): the built-ins, the user's after
        ``on_step`` (so that a checkpoint holds what they did at its step)."""
        exp = self.exp
        before = [EarlyWarnings(warn)] if exp.stability.monitor_every else []
        before.append(StepHook())
        after = [Checkpoints()] if write and exp.checkpoint is not None else []
        after.append(SignalStop())
        if progress is not None:
            after.append(Progress(progress, progress_every))
        after.append(ProbeSampling())
        if write and exp.output.snapshots:
            after.append(Snapshots())
        return before + self.callbacks + after

    def callback(self, kind: type):
        """The run's callback of class ``kind``, or None."""
        return next((c for c in self.active_callbacks if isinstance(c, kind)), None)

    def energy_growth(self, reading) -> float:
        """The early-warning monitor's energy growth of ``reading`` (NaN without the monitor)."""
        watcher = self.callback(EarlyWarnings)
        return watcher.energy_growth(self, reading) if watcher is not None else math.nan

    # ---- output ------------------------------------------------------------------------------------
    def output_path(self) -> Path:
        return output_path_of(self.exp, self._output_path)

    def _header(self, writer):
        s = self.state
        inv = s.pid.argsort(kind="stable")
        c = self.ctx
        attrs = dict(dim=c.dim, dx=c.dx, h=c.h, c0=c.c0, rho0=c.rho0, still_water_level=c.still_water_level,
                     depth=c.depth, support=c.support, n_fluid=s.count(FLUID), n_particles=s.n,
                     threads=numba.get_num_threads(),
                     domain_lower=self.lower, domain_upper=self.upper, name=self.exp.name)
        writer.write_header(self.exp.model_dump_json(), versions(self.registry), attrs,
                            {"pid": s.pid[inv], "kind": s.kind[inv], "mass": s.mass[inv]})
        for k, wm in enumerate(self.wavemakers):
            with plugin_code(wm, "summary", self.registry):
                summary = wm.summary(self.ctx)
            writer.write_meta(f"wavemaker_{k}", summary)

    # ---- the run -----------------------------------------------------------------------------------
    def run(self, progress=None, progress_every: float = 2.0, write: bool = True,
            resume: bool = False, warn=print_warning) -> RunResult:
        """Integrate to ``time.end``, writing the output file (none with ``write=False``).

        ``resume=True`` continues the run of the existing output file from its checkpoint, bit for
        bit, appending to that file; the experiment must be the one the file was run with
        (:func:`sphframe.run.checkpoint.check_resume`).  While run() runs in the main thread, SIGTERM
        and SIGINT stop it at the next step boundary: the file is flushed, a checkpoint written
        (with a ``checkpoint:`` section), the file marked ``interrupted`` and
        :class:`RunInterrupted` raised; a second signal stops at once.  ``warn(line)`` receives each
        early warning (default: printed to stderr; None: kept in the file and the result only);
        ``progress(info)`` a progress report every ``progress_every`` s of wall-clock time."""
        self.active_callbacks = self.compose_callbacks(progress, progress_every, write, warn)
        status, message = "failed", "the run stopped without an error message"
        started: list[Callback] = []
        try:
            self._open(write, resume)
            for cb in self.active_callbacks:
                cb.start(self, resume)
                started.append(cb)
            self._loop()
            self._finish(started, "completed")
            status, message = "completed", ""
        except BaseException as exc:
            status, message = _ended_by(exc, self.time)
            self._finish(started, status)
            raise
        finally:
            self._close(status, message)
        return RunResult(status, self.step_count, self.time, self.wall_time,
                         self.writer.path if self.writer else None, particles=self.state.n, message=message,
                         lost=len(self.lost), warnings=tuple(w[-1] for w in self.warnings))

    def _open(self, write: bool, resume: bool):
        """Open the output (or reopen it and restore the run from its checkpoint); start the clock."""
        exp = self.exp
        self.writer = None
        self._t0 = _time.perf_counter()
        self.last_checkpoint = (-1, self._t0)  # (step, wall clock) of this run's last checkpoint
        self._wall_before = 0.0  # wall time of the runs before this one (a resumed run)
        self._first_step_wall = math.nan  # the first step's wall time (holds a new loop's compilation)
        if resume:
            if not write:
                raise ValueError("resume=True continues an output file: it needs write=True")
            path = self.output_path()
            saved = load_checkpoint(self, verified_resume(exp, path))
            writer = OutputWriter(path, resume=True)
            writer.resume_at(saved["n_snapshots"], saved["probe_rows"], numba.get_num_threads())  # closes on failure
            self.writer = writer
        elif write:
            overwrite = exp.output.overwrite if self._overwrite is None else self._overwrite
            self.writer = OutputWriter(self.output_path(), overwrite=overwrite)
            self._header(self.writer)
            for p in self.probes:
                self.writer.add_probe(p)

    def _finished(self) -> bool:
        max_steps = self.exp.time.max_steps
        return self.time >= self.exp.time.end - 1e-12 or (max_steps is not None and self.step_count >= max_steps)

    def _loop(self):
        while not self._finished():
            self.model.step()
            if self._first_step_wall != self._first_step_wall:
                self._first_step_wall = _time.perf_counter() - self._t0
            for cb in self.active_callbacks:
                cb.after_step(self)

    def _finish(self, started: list[Callback], status: str):
        """Finish the started callbacks, each once (one that raises is not finished again)."""
        while started:
            started.pop(0).finish(self, status)

    def write_checkpoint(self) -> Path:
        """Write the checkpoint now (at a step boundary, with the output open): ``<stem>.ckpt.h5``."""
        wall_so_far = self._wall_before + (_time.perf_counter() - self._t0)
        keep, self._wall_before = self._wall_before, wall_so_far  # saved: the wall time up to here
        try:
            path = save_checkpoint(self, checkpoint_path(self.writer.path), self.writer)
        finally:
            self._wall_before = keep
        self.last_checkpoint = (self.step_count, _time.perf_counter())
        return path

    def _close(self, status: str, message: str):
        self.wall_time = self._wall_before + (_time.perf_counter() - self._t0)
        w = self.writer
        if w is None:
            return
        try:
            w.write_lost(self.lost)
        except DiskFull as exc:
            message += f" (lost table not written: {exc})"
        try:
            w.write_warnings(self.warnings)
        except DiskFull as exc:
            message += f" (warnings table not written: {exc})"
        first = self._first_step_wall
        w.close(status, message, steps=self.step_count, time=self.time, wall_time=self.wall_time,
                evaluations=self.evaluations, n_lost=len(self.lost), first_step_wall=first if first == first else 0.0)
        if status == "completed":
            checkpoint_path(w.path).unlink(missing_ok=True)  # nothing is left to resume
