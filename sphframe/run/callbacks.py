"""Callbacks: what happens around a simulation's time loop.

A :class:`Callback` has three methods, each given the :class:`~sphframe.run.simulation.Simulation`
(which forwards the model's attributes: ``sim.time``, ``sim.state``, ``sim.step_count``, ...):

* ``start(sim, resumed)``: once, after the output file is open, before the first step;
  ``resumed``: the run continues from a checkpoint (the callback's ``saved`` attributes are back);
* ``after_step(sim)``: after every time step (keep it cheap: it runs once per step);
* ``finish(sim, status)``: once, when the loop has ended, before the file is closed; ``status`` is
  ``completed``, ``failed`` or ``interrupted``.  Every started callback is finished, also when another
  one raised.

An exception raised by a callback ends the run as ``failed`` (``KeyboardInterrupt``:
``interrupted``); the output file is closed with that status and the exception propagates.

``saved`` (a class attribute) names the callback's attributes that a checkpoint saves and a resume
restores (its schedule, say); they must be JSON-able (numbers, strings, lists) and unique among the
run's callbacks.

:meth:`Simulation.run` composes, in this order: :class:`EarlyWarnings` (with
``stability.monitor_every``), :class:`StepHook` (``Simulation.on_step``), the user's callbacks
(``Simulation(exp, callbacks=[...])``, in their order), :class:`Checkpoints` (with a ``checkpoint:``
section and an output file), :class:`SignalStop`, :class:`Progress` (with a ``progress`` function),
:class:`ProbeSampling`, :class:`Snapshots` (with ``output.snapshots`` and an output file).  A
checkpoint therefore holds what the user's callbacks did at its step, and is written before the probes
of that time sample (a resume samples them).
"""
from __future__ import annotations

import math
import signal
import threading
import time as _time
from pathlib import Path

import numpy as np

from sphframe.core.particles import LOST
from sphframe.errors import Interrupted, clear_signal, note_signal, pending_signal
from sphframe.run.checkpoint import checkpoint_path
from sphframe.run.monitor import advice, crossed_levels

EPS = 1e-12  # s: a time within EPS of a scheduled time has reached it


class RunInterrupted(Interrupted):
    """The run stopped on SIGTERM or SIGINT (at a step boundary, or at once before its first step was
    done); its file is marked ``interrupted``.  ``signum``: the signal; ``checkpoint``: the checkpoint
    to resume from (None without a ``checkpoint:`` section, or before the first one)."""

    def __init__(self, message: str, signum: int, checkpoint: Path | None = None):
        super().__init__(message, signum)
        self.checkpoint = checkpoint


class Callback:
    """Something done around the time loop (module docstring); override what you need."""

    saved: tuple[str, ...] = ()

    def start(self, sim, resumed: bool) -> None:
        """Once, before the first step (``resumed``: continuing from a checkpoint)."""

    def after_step(self, sim) -> None:
        """After every step."""

    def finish(self, sim, status: str) -> None:
        """Once, at the end (``completed``, ``failed`` or ``interrupted``), before the file closes."""


class StepHook(Callback):
    """Calls ``sim.on_step()`` after every step (the hook a Simulation subclass overrides)."""

    def after_step(self, sim):
        sim.on_step()


class ProbeSampling(Callback):
    """Each probe samples every ``interval`` s of simulated time, from the start; rows go to the file."""

    saved = ("next_probe",)

    def start(self, sim, resumed):
        if not resumed:
            self.next_probe = [sim.time for _ in sim.probes]
        self.after_step(sim)

    def after_step(self, sim):
        for k, p in enumerate(sim.probes):
            if sim.time >= self.next_probe[k] - EPS:
                row = p.sample(sim)
                if sim.writer is not None:
                    sim.writer.probe_row(p.name, sim.time, row)
                while self.next_probe[k] <= sim.time + EPS:
                    self.next_probe[k] += p.interval


def snapshot_fields(sim) -> dict:
    """Position, velocity, density, pressure and the terms' saved fields, in ``pid`` order."""
    s = sim.state
    inv = np.argsort(s.pid, kind="stable")
    pos = s.pos[:, inv]
    if sim.lost:
        pos[:, s.kind[inv] == LOST] = np.nan  # removed particles (see the `lost` table)
    out = {"pos": pos, "vel": s.vel[:, inv], "rho": s.rho[inv], "pressure": sim.pressure()[inv]}
    for f in sim.physics.fields:  # the terms' own fields
        if f.save:
            rows = s.extra[f.row:f.row + f.components, inv]
            out[f.name] = rows[0] if f.components == 1 else rows
    return out


class Snapshots(Callback):
    """A snapshot every ``time.output_interval`` s from the start, and one at the end of a completed run."""

    saved = ("next_snap", "last_snap")

    def start(self, sim, resumed):
        if not resumed:
            self.next_snap = sim.time
            self.last_snap = -math.inf
        self.after_step(sim)

    def after_step(self, sim):
        if sim.time >= self.next_snap - EPS:
            self.write(sim)

    def finish(self, sim, status):
        if status == "completed" and sim.time > self.last_snap:
            self.write(sim)

    def write(self, sim):
        sim.writer.snapshot(sim.step_count, sim.time, snapshot_fields(sim))
        self.last_snap = sim.time
        while self.next_snap <= sim.time + EPS:
            self.next_snap += sim.exp.time.output_interval


class Checkpoints(Callback):
    """``sim.write_checkpoint()`` every ``checkpoint.interval`` s of simulated time and every
    ``checkpoint.wall_interval`` s of wall-clock time."""

    saved = ("next_checkpoint",)

    def start(self, sim, resumed):
        if not resumed:
            c = sim.exp.checkpoint
            self.next_checkpoint = sim.time + (c.interval if c.interval else 0.0)

    def after_step(self, sim):
        c = sim.exp.checkpoint
        due = c.wall_interval is not None and _time.perf_counter() - sim.last_checkpoint[1] >= c.wall_interval
        if c.interval is not None and sim.time >= self.next_checkpoint - EPS:
            while self.next_checkpoint <= sim.time + EPS:
                self.next_checkpoint += c.interval
            due = True
        if due:
            sim.write_checkpoint()


class SignalStop(Callback):
    """While the run is in the main thread, SIGTERM and SIGINT stop it at the next step boundary (a
    checkpoint first, with a ``checkpoint:`` section, then :class:`RunInterrupted`); a second signal
    raises RunInterrupted at once, and so does a signal before the run's first step is done (it holds
    the loop's compilation, up to a minute: nothing is lost by stopping in it, and a resumed run keeps
    the checkpoint it resumed from).  The previous handlers return at the end."""

    def __init__(self):
        self.signum = None
        self._previous = {}

    def start(self, sim, resumed):
        self.signum = None
        if threading.current_thread() is not threading.main_thread():
            return
        first_step = sim.step_count
        resumed_from = checkpoint_path(sim.writer.path) if resumed and sim.writer is not None else None
        early = pending_signal()  # a signal in the build whose raise compiled code swallowed
        if early is not None:
            clear_signal()
            raise RunInterrupted(f"interrupted by {signal.Signals(early).name} while the run was built, at "
                                 f"t = {sim.time:.6g} s", signum=early, checkpoint=resumed_from)

        def handler(signum, frame):
            name = signal.Signals(signum).name
            again = self.signum is not None
            self.signum = signum  # acted on at the next step boundary, should a raise below be swallowed
            note_signal(signum)
            if again:
                raise RunInterrupted(f"stopped at once by a second {name} at t = {sim.time:.6g} s", signum=signum)
            if sim.step_count == first_step:
                raise RunInterrupted(f"interrupted by {name} before the first step was done (while compiling), at "
                                     f"t = {sim.time:.6g} s", signum=signum, checkpoint=resumed_from)

        self._previous = {sig: signal.getsignal(sig) for sig in (signal.SIGTERM, signal.SIGINT)}
        for sig in self._previous:
            signal.signal(sig, handler)

    def after_step(self, sim):
        if self.signum is None:
            return
        ckpt = None
        if sim.writer is not None and sim.exp.checkpoint is not None:
            ckpt = checkpoint_path(sim.writer.path)
            if sim.last_checkpoint[0] != sim.step_count:
                sim.write_checkpoint()
        raise RunInterrupted(f"interrupted by {signal.Signals(self.signum).name} at t = {sim.time:.6g} s, "
                             f"step {sim.step_count}", signum=self.signum, checkpoint=ckpt)

    def finish(self, sim, status):
        for sig, old in self._previous.items():
            signal.signal(sig, old if old is not None else signal.SIG_DFL)
        self._previous = {}
        clear_signal()  # acted on: the run stopped (or had ended) with it


class Progress(Callback):
    """``report(info)`` every ``every`` s of wall-clock time and at the end of a completed run; ``info``:
    time, end, dt, steps, particle_steps_per_s, eta, wall (s since this run started: a resumed run
    starts anew), lost, compiling and compile_wall.

    The first step of a run (of a resumed one too) holds the compilation of its loop, so the rate and
    the ETA count from the end of that step, once ``ETA_AFTER`` steps and 1 s of wall time have passed
    since (NaN before; 0 at the end); ``compiling`` is True until the first step is done and
    ``compile_wall`` is its wall time (s)."""

    ETA_AFTER = 2  #: steps after the first one before a rate and an ETA are shown

    def __init__(self, report, every: float = 2.0, clock=_time.perf_counter):
        self.report, self.every, self.clock = report, every, clock

    def start(self, sim, resumed):
        self.t0 = self.last = self.clock()
        self.first_wall = math.nan  # wall time of this run's first step
        self.mark = (sim.time, sim.step_count)  # where that step ended

    def after_step(self, sim):
        now = self.clock()
        if self.first_wall != self.first_wall:
            self.first_wall, self.mark = now - self.t0, (sim.time, sim.step_count)
        if now - self.last >= self.every:
            self.last = now
            self.report(self.info(sim))

    def finish(self, sim, status):
        if status == "completed":
            self.report(self.info(sim))

    def info(self, sim) -> dict:
        wall = self.clock() - self.t0
        first, (t_mark, steps_mark) = self.first_wall, self.mark
        eta = rate = math.nan
        if first == first:
            since, steps = wall - first, sim.step_count - steps_mark
            if steps >= self.ETA_AFTER and since >= 1.0 and sim.time > t_mark:
                eta = since / (sim.time - t_mark) * max(sim.exp.time.end - sim.time, 0.0)
                rate = sim.state.n * steps / since
        if sim.time >= sim.exp.time.end - 1e-12:
            eta = 0.0  # the end: nothing left, however short the run
        return dict(time=sim.time, end=sim.exp.time.end, dt=sim.dt, steps=sim.step_count,
                    particle_steps_per_s=rate, eta=eta, wall=wall, lost=len(sim.lost),
                    compiling=first != first, compile_wall=first)


class EarlyWarnings(Callback):
    """Every ``stability.monitor_every`` steps the early-warning monitor (sphframe.run.monitor) reads
    the state; ``warn(line)`` receives each warning (None: kept in the file and the result only)."""

    saved = ("_energy0", "_energy_budget")

    def __init__(self, warn=None):
        self._warn = warn
        self._energy0 = self._energy_budget = math.nan  # J (J/m in 2D), set when a new run starts

    def start(self, sim, resumed):
        """The energy reference of a new run: its energy now and its budget."""
        if not resumed:
            self._energy0 = sim.read_monitor().energy
            self._energy_budget = sim.monitor.budget(sim.state)

    def after_step(self, sim):
        if sim.step_count % sim.exp.stability.monitor_every == 0:
            self.watch(sim)

    def energy_growth(self, sim, reading) -> float:
        """(energy now - at the start) / budget (-); NaN where it is not checked: with wavemakers
        or pumps (their work is not known) or without a budget."""
        if sim.wavemakers or sim.pumps or not self._energy_budget > 0.0:
            return math.nan
        return (reading.energy - self._energy0) / self._energy_budget

    def watch(self, sim):
        """Evaluate the monitor; each quantity past its level (``stability.warn_*``) is reported once:
        one line to the run's warning stream, a row of the output's ``warnings`` table and, with
        ``stability.warnings_as_errors``, the end of the run as a failure."""
        reading = sim.read_monitor()
        wall_kind = "line" if sim.monitor.line_walls else "particle"
        warned = {w[2] for w in sim.warnings}
        st, s = sim.exp.stability, sim.state
        for quantity, value, i, what in crossed_levels(reading, st, self.energy_growth(sim, reading), wall_kind):
            if quantity in warned:
                continue
            xyz = [float(v) for v in s.pos[:, i]] + [0.0] * (3 - s.dim) if i >= 0 else [math.nan] * 3
            where = " ".join(f"{c}={v:.4g}" for c, v in zip("xyz", xyz[:s.dim]))
            line = (f"warning: {what} at {where} m, t={sim.time:.4g} s (step {sim.step_count}): "
                    f"{advice(quantity, wall_kind, sim.exp)}")
            sim.warnings.append((sim.time, sim.step_count, quantity, float(value), *xyz, line))
            if st.warnings_as_errors:
                sim.fail(f"early warning (stability.warnings_as_errors): {line}")
            if self._warn is not None:
                self._warn(line)
