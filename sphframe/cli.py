"""Command line: ``sphframe run|validate|plugins|schema|analyse|render``.

Errors in the user's input (experiment, overrides, existing output, a refused resume) and exceptions
raised by plugin code while a run is built (PluginBuildError: the plugin, its distribution and the
message) print one clear message and exit with status 2 (``run --debug`` and ``validate --debug``
also print the traceback); a run that blows up or fills the disk prints the diagnostic and exits
with status 3 (its output file keeps everything written so far); a command stopped by SIGTERM / SIGINT
exits with 143 / 130 after one line (a run says how to resume it).  Both signals are caught from the
first instruction on: a run stopped while it is built or compiled marks its run file ``interrupted``
(or has written none yet).
"""
from __future__ import annotations

import os
import signal
import sys

from sphframe.errors import Interrupted, note_signal, pending_signal


def _stop_at_once(signum, frame):
    note_signal(signum)  # kept should the raise land where ctypes swallows it (a callback from LLVM)
    raise Interrupted(f"interrupted by {signal.Signals(signum).name}", signum)


def _quiet_swallowed_interrupts(unraisable):
    """sys.unraisablehook: an Interrupted swallowed by a ctypes callback is not printed (the signal is
    pending and acted on at the next step or at the command's end); anything else as Python prints it."""
    if isinstance(unraisable.exc_value, Interrupted):
        return
    sys.__unraisablehook__(unraisable)


def _catch_signals() -> dict:
    """SIGTERM and SIGINT raise :class:`~sphframe.errors.Interrupted` from now on; the previous handlers."""
    sys.unraisablehook = _quiet_swallowed_interrupts
    return {sig: signal.signal(sig, _stop_at_once) for sig in (signal.SIGTERM, signal.SIGINT)}


def _interrupted(exc) -> int:
    """One line for a command a signal stopped; its exit status, 128 + the signal."""
    from sphframe.errors import clear_signal

    clear_signal()
    signum = getattr(exc, "signum", signal.SIGINT)  # a bare KeyboardInterrupt: Ctrl-C under other handlers
    print(f"\ninterrupted by {signal.Signals(signum).name}; what was written so far is kept", file=sys.stderr)
    return 128 + signum


def _is_the_command() -> bool:
    """This process is ``sphframe ...`` or ``python -m sphframe.cli`` (not a program importing the module,
    nor a worker process it started)."""
    if __name__ == "__main__":
        return True
    return os.path.basename(sys.argv[0] if sys.argv else "") == "sphframe" and not _in_a_child_process()


def _in_a_child_process() -> bool:
    """Started by multiprocessing (its name is set before the parent's main module is imported again;
    ``parent_process()`` only after)."""
    import multiprocessing

    return multiprocessing.current_process().name != "MainProcess"


def _is_a_worker_of_the_command() -> bool:
    """This process was started by ``sphframe ...`` (a sweep's Dask worker, which imports the command's
    main module first)."""
    if __name__ == "__mp_main__":
        return True
    return os.path.basename(sys.argv[0] if sys.argv else "") == "sphframe" and _in_a_child_process()


if _is_the_command():  # from its first instruction on: the imports below take most of a second
    _catch_signals()
elif _is_a_worker_of_the_command():  # Ctrl-C reaches the whole process group: the command stops its workers
    signal.signal(signal.SIGINT, signal.SIG_IGN)
try:
    import argparse
    import json
    import textwrap
    import threading
    import traceback

    from sphframe.experiment.config import ExperimentError, load_experiment
    from sphframe.studies.sweep import fmt_duration as _fmt_time
    from sphframe.experiment.presets import PRESETS
except Interrupted as _exc:
    sys.exit(_interrupted(_exc))


def progress_line(info) -> str:
    """One progress line.  The first step holds the loop's compilation: until a few steps after it the
    line says so instead of a rate and an ETA that would count it (sphframe.run.callbacks.Progress)."""
    line = f"t = {info['time']:.4f}/{info['end']:g} s | dt = {info['dt']:.3e} s | steps {info['steps']}"
    rate, eta = info["particle_steps_per_s"], info["eta"]
    if rate == rate:
        line += f" | {rate / 1e6:.2f} M particle-steps/s"
    if eta == eta:
        line += f" | ETA {_fmt_time(eta)}"
    elif info.get("compiling"):
        line += " | ETA --"
    else:
        line += f" | first step {info['compile_wall']:.1f} s (compiling) | ETA after a few more steps"
    if info.get("lost"):
        line += f" | {info['lost']} lost"
    return line


def _progress_printer(stream):
    def show(info):
        line = progress_line(info)
        stream.write("\r" + line if stream.isatty() else line + "\n")
        stream.flush()

    return show


def _warning_printer():
    """Early warnings: one line on stderr each, on a line of its own when the progress line is a
    terminal's (rewritten in place with \\r)."""
    def show(line):
        sys.stderr.write(("\n" if sys.stdout.isatty() else "") + line + "\n")
        sys.stderr.flush()

    return show


def _one_line_setup_warnings():
    """Warnings a run's plugins give while it is built (sphframe.errors.SetupWarning, e.g. a wave
    above its breaking limit): one ``warning: ...`` line on stderr each, not Python's two."""
    import warnings

    from sphframe.errors import SetupWarning

    shown = warnings.showwarning

    def show(message, category, filename, lineno, file=None, line=None):
        if issubclass(category, SetupWarning):
            sys.stderr.write(f"warning: {message}\n")
            sys.stderr.flush()
        else:
            shown(message, category, filename, lineno, file, line)

    warnings.showwarning = show


def _print_warnings(rows, stream):
    """The run's early warnings in its final summary (the output's `warnings` table holds them)."""
    if rows:
        print(f"{len(rows)} early warning(s) (the output's `warnings` table; docs/stability.md):", file=stream)
        for row in rows:
            print(f"  {row[-1]}", file=stream)


def _resume_command(args) -> str:
    import shlex

    parts = ["sphframe", "run", args.experiment] + [f"--set {shlex.quote(a)}" for a in args.set]
    if args.method:
        parts += ["--method", shlex.quote(args.method)]
    if args.output:
        parts += ["-o", args.output]
    return " ".join(parts + ["--resume"])


def _load(args):
    """The experiment of a run or validate command: the file, its method (``--method``), then ``--set``."""
    from sphframe.experiment.presets import Method

    method = []
    if args.method:
        try:
            method = Method.parse(args.method).overrides
        except ValueError as exc:
            raise ExperimentError(str(exc)) from None
    return load_experiment(args.experiment, [*method, *args.set])


def cmd_run(args) -> int:
    from sphframe.run.checkpoint import check_resume
    from sphframe.run.output import DiskFull
    from sphframe.run.simulation import Simulation, SimulationError, output_path_of

    exp = _load(args)
    if args.resume:
        if args.overwrite:
            raise ExperimentError("--resume continues the output file; --overwrite would replace it: give one")
        check_resume(exp, output_path_of(exp, args.output))  # before building: refusals are immediate
    sim = Simulation(exp, overwrite=True if args.overwrite else None, output_path=args.output)
    s = sim.state
    print(f"{exp.name}: {s.n} particles ({s.count(0)} fluid), dx = {exp.dx} m, h = {sim.ctx.h:.4g} m, "
          f"c0 = {sim.ctx.c0:.4g} m/s; output {sim.output_path()}" + ("; resuming" if args.resume else ""))
    print(f"physics: {_physics(exp)}")
    if not args.quiet:
        print("first step: compiling the time loop (up to a minute; quick when numba's cache holds these "
              "plugins)", flush=True)
    try:
        result = sim.run(progress=None if args.quiet else _progress_printer(sys.stdout),
                         progress_every=args.progress_every, resume=args.resume, warn=_warning_printer())
    except SimulationError as exc:
        print(f"\nrun stopped: {exc}\noutput so far kept in {sim.output_path()}", file=sys.stderr)
        _print_warnings(sim.warnings, sys.stderr)
        return 3
    except DiskFull as exc:
        print(f"\nrun stopped: {exc}; output so far kept in {sim.output_path()} (status failed)", file=sys.stderr)
        return 3
    except Interrupted as exc:  # RunInterrupted, or a signal while the file was being opened
        ckpt = getattr(exc, "checkpoint", None)
        if sim.writer is None:
            print(f"\n{exc}: no run file written yet", file=sys.stderr)
            return 128 + exc.signum
        if ckpt is not None:
            how = f"checkpoint {ckpt}; resume with: {_resume_command(args)}"
        elif exp.checkpoint is not None:
            how = "no checkpoint yet: run it again (--overwrite)"
        else:
            how = "no checkpoint (add a `checkpoint:` section to make a run resumable)"
        print(f"\n{exc}: output so far kept in {sim.output_path()}; {how}", file=sys.stderr)
        return 128 + exc.signum
    print(f"\ndone: {result.steps} steps to t = {result.time:.4g} s in {result.wall_time:.1f} s wall "
          f"({s.n * result.steps / max(result.wall_time, 1e-9) / 1e6:.2f} M particle-steps/s); "
          f"output {result.output}")
    _print_warnings(sim.warnings, sys.stdout)
    if result.lost:
        print(f"{result.lost} fluid particles removed (stability.lost_particles: remove): each is in the "
              f"output's `lost` table; `sphframe analyse` gives their volume")
    return 0


def cmd_validate(args) -> int:
    exp = _load(args)
    if args.build:
        from sphframe.run.simulation import Simulation

        sim = Simulation(exp)
        print(f"{args.experiment}: valid; {sim.state.n} particles ({sim.state.count(0)} fluid)")
    else:
        print(f"{args.experiment}: valid ({exp.name}, dx = {exp.dx} m)")
    print(f"physics: {_physics(exp)}")
    return 0


def _physics(exp) -> str:
    """One line: the preset and what the experiment resolved to."""
    return (f"preset {exp.preset}: {exp.kernel.type} kernel (h_factor {exp.h_factor:g}), {exp.viscosity.type} viscosity, "
            f"{exp.boundary.type} walls, {exp.integrator.type}, density diffusion {exp.density_diffusion:g}"
            + "".join(f", {t.type}" for t in exp.terms))


def cmd_presets(args) -> int:
    from sphframe.experiment.presets import DEFAULT_PRESET

    for preset in PRESETS.values():
        mark = "  (the default)" if preset.name == DEFAULT_PRESET else ""
        print(f"{preset.name}{mark}\n{textwrap.indent(textwrap.fill(preset.summary, 90), '    ')}")
        print(textwrap.indent(textwrap.fill("evidence: " + preset.evidence, 90), "    "))
        print(textwrap.indent(textwrap.fill("sets: " + "  ".join(preset.assignments), 90), "    "))
    return 0


def _choices(annotation) -> list:
    """The values a field's annotation allows by name: its Literal values and Enum members (through
    Optional, unions, lists and Annotated)."""
    import enum
    from typing import Literal, get_args, get_origin

    if get_origin(annotation) is Literal:
        return list(get_args(annotation))
    if isinstance(annotation, type) and issubclass(annotation, enum.Enum):
        return [m.value for m in annotation]
    return [c for a in get_args(annotation) for c in _choices(a)]


def _models_in(annotation) -> list:
    """The pydantic models a field holds (itself, list items, members of a union)."""
    from typing import get_args

    from pydantic import BaseModel

    if isinstance(annotation, type) and issubclass(annotation, BaseModel):
        return [annotation]
    return [m for a in get_args(annotation) for m in _models_in(a)]


def _type_name(model) -> str | None:
    field = model.model_fields.get("type")
    return field.default if field is not None and isinstance(field.default, str) else None


def _print_fields(model, indent: int, seen: set) -> None:
    """A model's fields, one line each (description, choices, default), then the models its fields
    hold (a flume's segments and pump, a probe's reference), indented under the field."""
    pad = " " * indent
    nested = []
    for name, field in model.model_fields.items():
        if name == "type":
            continue
        default = "required" if field.is_required() else f"default {field.get_default(call_default_factory=True)!r}"
        choices = [c for c in _choices(field.annotation) if c is not None]
        one_of = f" (one of: {', '.join(str(c) for c in choices)})" if choices else ""
        print(f"{pad}- {name}: {field.description or ''}{one_of} [{default}]")
        models = [m for m in _models_in(field.annotation) if m not in seen]
        if models:
            nested.append((name, models))
    for name, models in nested:
        for m in models:
            seen.add(m)
            kind = _type_name(m)
            head = f"{name}: type {kind}" if kind else f"{name}:"
            doc = " ".join((m.__doc__ or "").strip().split("\n\n")[0].split())
            print(f"{pad}  {head}" + (f" -- {doc}" if doc and kind else ""))
            _print_fields(m, indent + 4, seen)


def cmd_plugins(args) -> int:
    from typing import get_args

    from sphframe.experiment.config import SceneItem
    from sphframe.registry import get_registry

    reg = get_registry()
    for info in reg.all():
        print(f"{info.family:<11} {info.name:<20} {info.source}  ({info.module})")
        doc = info.cls.describe()
        if doc:
            print(textwrap.indent(textwrap.fill(doc, 90), " " * 14))
        _print_fields(info.cls.Config, 14, set())
    union = get_args(SceneItem)[0]
    print("\nscene primitives (the items of `scene:`, chosen by `type:`):")
    for model in get_args(union):
        print(f"{'scene':<11} {_type_name(model):<20} ({model.__module__})")
        doc = " ".join((model.__doc__ or "").strip().split("\n\n")[0].split())
        if doc:
            print(textwrap.indent(textwrap.fill(doc, 90), " " * 14))
        _print_fields(model, 14, set())
    if reg.problems:
        print("\nproblems:")
        for p in reg.problems:
            print(f"  {p}")
    return 0


def cmd_schema(args) -> int:
    from sphframe.experiment.config import schema

    text = json.dumps(schema(), indent=2)
    if args.output:
        from sphframe.run.output import OutputError

        try:
            with open(args.output, "w") as f:
                f.write(text + "\n")
        except OSError as exc:
            raise OutputError(f"schema --output {args.output}: cannot write ({exc.strerror or exc})") \
                from None
    else:
        print(text)
    return 0


def _times(text: str) -> list[float]:
    try:
        return [float(v) for v in text.replace(",", " ").split()]
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected comma-separated times in s, got {text!r}") from None


def _columns(text: str) -> list[str]:
    names = [v for v in text.replace(",", " ").split() if v]
    if len(names) != 3:
        raise argparse.ArgumentTypeError(f"expected three comma-separated gauge columns (seaward first), got "
                                         f"{text!r}")
    return names


def cmd_analyse(args) -> int:
    from sphframe.analysis.run import RunAnalysisError, analyse_run

    result = analyse_run(args.run, n1=args.n1, n2=args.n2, period=args.period, height=args.height,
                         wave_times=args.wave_times, hm0=args.hm0, cot_alpha=args.cot_alpha, rc=args.rc,
                         lead=args.lead, threshold=args.threshold, n_harmonics=args.harmonics, tm=args.tm,
                         toe_gauge=args.toe_gauge, wave_lag=args.wave_lag,
                         reflection_gauges=args.reflection_gauges, reflection_depth=args.reflection_depth)
    print(result.report())
    if args.plot or args.plot_dir:
        from sphframe.analysis.plots import plot_analysis

        pngs = plot_analysis(result, args.plot_dir)
        from sphframe.run.output import shown_path

        for png in pngs:
            print(f"figure: {shown_path(png)}")
        if not pngs:
            print("no figure: the run has no gauge, overtopping, front or energy probe")
    if args.json:
        try:
            with open(args.json, "w") as f:
                json.dump(result.to_dict(), f, indent=1)
        except OSError as exc:
            raise RunAnalysisError(f"--json {args.json}: cannot write ({exc.strerror})") from None
        print(f"results written to {args.json}")
    return 0


def cmd_render(args) -> int:
    from pathlib import Path

    from sphframe.analysis.render import plot_probes, render_run
    from sphframe.run.output import shown_path

    out = Path(args.out) if args.out else Path(args.run).parent / f"{Path(args.run).stem}_frames"
    if args.probes:
        png = plot_probes(args.run, out / f"{Path(args.run).stem}_probes.png")
        print(f"probe time series: {shown_path(png)}")
    if not args.probes or args.snapshots:
        files = render_run(args.run, out, field=args.field, every=args.every, xlim=args.xlim, ylim=args.ylim,
                           vmin=args.vmin, vmax=args.vmax, dpi=args.dpi)
        print(f"{len(files)} {args.field} frames written to {shown_path(out)}")
    return 0


def cmd_study(args) -> int:
    from pathlib import Path

    from sphframe.studies.study import Method, run_study

    try:
        methods = [Method.parse(m) for m in (args.method or ["paper"])]
    except ValueError as exc:
        raise ExperimentError(str(exc)) from None
    rows, csv_path, png = run_study(args.scene, args.resolutions, methods, Path(args.out), workers=args.workers,
                                    threads=args.threads_per_worker)
    print(f"results: {csv_path}\nPareto chart: {png}")
    return 0


def sweep_spec_from_args(args):
    """The sweep of ``sphframe sweep``: a sweep file extended by the options, or the experiment file
    with the options; also (spec, base folder of its relative paths)."""
    from pathlib import Path

    from sphframe.studies.study import Method
    from sphframe.studies.sweep import SweepSpec, is_sweep_file, load_sweep, parse_axis, parse_metric

    if is_sweep_file(args.experiment):
        spec, base = load_sweep(args.experiment)
        data = spec.model_dump()
    else:
        data, base = {"experiment": str(Path(args.experiment).resolve())}, Path.cwd()
    data["set"] = list(data.get("set", [])) + list(args.set)
    data["grid"] = {**data.get("grid", {}), **dict(parse_axis(g) for g in args.grid)}
    try:
        methods = [Method.parse(m) for m in args.method]
    except ValueError as exc:
        raise ExperimentError(str(exc)) from None
    data["methods"] = {**data.get("methods", {}), **{m.name: m.overrides for m in methods}}
    data["metrics"] = list(data.get("metrics", [])) + [parse_metric(m) for m in args.metric]
    for key in ("workers", "threads_per_worker", "scheduler", "dashboard"):
        if getattr(args, key) is not None:
            data[key] = getattr(args, key)
    data["zip"] = data.get("zip", False) or args.zip
    data["retry_failed"] = data.get("retry_failed", False) or args.retry_failed
    if getattr(args, "cached_only", False):
        data["run"] = False
    data["reuse_older_code"] = data.get("reuse_older_code", False) or getattr(args, "reuse_older_code", False)
    try:
        return SweepSpec.model_validate(data), base
    except Exception as exc:  # pydantic's ValidationError
        from sphframe.experiment.config import format_errors

        raise ExperimentError(format_errors(exc, "sweep")) from None


def cmd_sweep(args) -> int:
    from sphframe.studies.sweep import run_sweep

    spec, base = sweep_spec_from_args(args)
    if not spec.grid and not spec.methods:
        raise ExperimentError("sweep: no axis: give --grid PATH=V1,V2,... or --method (or grid: in the sweep file)")
    result = run_sweep(spec, args.out, base_dir=base, quiet=args.quiet)
    if args.quiet:
        print(result.summary())
    return 0


def cmd_converge(args) -> int:
    from sphframe.studies.converge import ladder, report, run_convergence

    spec, base = sweep_spec_from_args(args)
    if "dx" in spec.grid:
        raise ExperimentError("converge: dx is the convergence axis: give it with --dx, not --grid")
    spec.grid["dx"] = ladder(args.dx, args.start, args.ratio, args.levels)
    summary = run_convergence(spec, args.out, tolerance=args.tolerance, base_dir=base, quiet=args.quiet)
    print(report(summary, args.tolerance))
    print(f"tables: {args.out}/convergence.csv, {args.out}/convergence_summary.csv")
    return 0


def cmd_stability(args) -> int:
    from sphframe.analysis.outcomes import Thresholds
    from sphframe.studies.stability import restate, run_stability

    accept = [a.strip() for a in args.accept.split(",") if a.strip()]
    if not 0.0 <= args.paired < 1.0:
        raise ExperimentError(f"--paired {args.paired}: give a fraction of the fluid particles, 0 <= f < 1")
    th = Thresholds(args.clump, args.noise, args.paired)
    if args.restate:
        rows, env, charts = restate(args.out, accept=accept, thresholds=th)
        first = next(k[len("largest_acceptable_"):] for k in env[0] if k.startswith("largest_acceptable_"))
    else:
        spec, base = sweep_spec_from_args(args)
        rows, env, charts = run_stability(spec, args.out, accept=accept, thresholds=th, base_dir=base,
                                          quiet=args.quiet)
        first = list(spec.grid)[0]
    for e in env:
        others = ", ".join(f"{k}={v}" for k, v in e.items() if k not in ("method", "tried", "failures")
                           and not k.startswith("largest_"))
        best = e[f"largest_acceptable_{first}"]
        print(f"{e['method'] or 'base'}{' (' + others + ')' if others else ''}: largest {'/'.join(accept)} "
              f"{first} = {best if best is not None else 'none'} (tried {e['tried']}; failures: {e['failures'] or '-'})")
    print(f"outcomes: {args.out}/stability.csv; envelope: {args.out}/envelope.csv; maps: "
          + ", ".join(str(c) for c in charts))
    return 0


def _cluster_options(parser):
    """Where a sweep's runs go: a local cluster's size, or a running scheduler."""
    parser.add_argument("--workers", type=int, default=None, help="local cluster: worker processes (default 2)")
    parser.add_argument("--threads-per-worker", dest="threads_per_worker", type=int, default=None,
                        help="numba threads per run (default 1)")
    parser.add_argument("--scheduler", default=None, metavar="ADDRESS",
                        help="a running Dask scheduler (tcp://host:8786) instead of a local cluster")
    parser.add_argument("--dashboard", default=None, metavar="ADDRESS",
                        help="local cluster: serve Dask's dashboard at ADDRESS (e.g. 127.0.0.1:8787); default none")
    parser.add_argument("--cached-only", action="store_true",
                        help="run nothing: report from the runs already in the folder (the rest stays pending)")
    parser.add_argument("--reuse-older-code", dest="reuse_older_code", action="store_true",
                        help="take a point from a finished run of the same experiment and versions made before "
                             "a physics file was edited (its row says `cached, older code`; you vouch that the "
                             "edit left the results alone)")


METHOD_HELP = ("the physics: a preset (" + ", ".join(PRESETS) + "; `sphframe presets`), whatever the file "
               "says, or label:path=value,... of one's own; --set lines go on top")


def _shown(text: str) -> str:
    return text if len(text) <= 40 else f"{text[:37]}... ({len(text):,} characters)"


def _int(text: str) -> int:
    """A whole number of the command line (``type=int``): at most MAX_INT_DIGITS digits, within 64 bits."""
    from sphframe.limits import MAX_INT_DIGITS

    digits = len(text.strip().lstrip("+-").replace("_", ""))
    if digits > MAX_INT_DIGITS:
        raise argparse.ArgumentTypeError(f"a number of {digits:,} digits: at most {MAX_INT_DIGITS} are allowed")
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {_shown(text)!r}") from None
    if abs(value) > 2**63 - 1:
        raise argparse.ArgumentTypeError(f"{_shown(text)} is out of range (at most 2**63 - 1 in size)")
    return value


def _float(text: str) -> float:
    """A number of the command line (``type=float``): finite (1e999 overflows to infinity: refused)."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {_shown(text)!r}") from None
    if value != value or value in (float("inf"), float("-inf")):
        raise argparse.ArgumentTypeError(f"{_shown(text)} is not a finite number")
    return value


def _int_within(low: int, high: int):
    def parse(text: str) -> int:
        value = _int(text)
        if not low <= value <= high:
            raise argparse.ArgumentTypeError(f"{value} is outside {low}..{high}")
        return value

    return parse


class _Parser(argparse.ArgumentParser):
    """argparse with one-line errors (``error: sphframe run: argument --n1: ... (see sphframe run
    --help)``, exit 2) and bounded numbers for ``type=int`` / ``type=float`` (:func:`_int`, :func:`_float`)."""

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self.register("type", int, _int)
        self.register("type", float, _float)

    def error(self, message):
        self.exit(2, f"error: {self.prog}: {' '.join(message.split())} (see {self.prog} --help)\n")


def build_parser() -> argparse.ArgumentParser:
    p = _Parser(prog="sphframe", description="SPH for coastal engineering")
    sub = p.add_subparsers(dest="command", required=True)
    r = sub.add_parser("run", help="run an experiment file",
                       description="Runs EXPERIMENT and writes its run file (HDF5).  Where the run file goes: "
                       "a relative path given on the command line (-o, or --set output.path=) is taken from "
                       "the working directory; one written in the experiment file (output.path), and the "
                       "default <name>.h5, from the experiment file's folder.  Messages name the run file "
                       "as you can paste it.")
    r.add_argument("experiment")
    r.add_argument("--set", action="append", default=[], metavar="PATH=VALUE",
                   help="override a field, e.g. --set dx=0.01 --set time.end=1 (validated like the file; "
                   "--set output.path=X is a path from the working directory, as -o is)")
    r.add_argument("--method", default=None, metavar="NAME[:PATH=VALUE,...]",
                   help=METHOD_HELP)
    r.add_argument("--output", "-o", default=None, help="output HDF5 file, from the working directory (default "
                   "output.path, or <name>.h5, beside the experiment file)")
    r.add_argument("--overwrite", action="store_true", help="replace an existing output file (when this run ends)")
    r.add_argument("--resume", action="store_true",
                   help="continue the run of the output file from its checkpoint (same experiment and --set)")
    r.add_argument("--quiet", "-q", action="store_true", help="no progress display")
    r.add_argument("--progress-every", type=float, default=2.0, help="seconds between progress lines")
    r.add_argument("--debug", action="store_true", help="on an error, also print the traceback (e.g. of "
                   "the plugin code that raised)")
    r.set_defaults(func=cmd_run)
    v = sub.add_parser("validate", help="validate an experiment file")
    v.add_argument("experiment")
    v.add_argument("--set", action="append", default=[], metavar="PATH=VALUE")
    v.add_argument("--method", default=None, metavar="NAME[:PATH=VALUE,...]", help=METHOD_HELP)
    v.add_argument("--build", action="store_true", help="also build the particles and the plugins' "
                   "compiled pieces (checks geometry and plugin code; does not compile the loops)")
    v.add_argument("--debug", action="store_true", help="on an error, also print the traceback")
    v.set_defaults(func=cmd_validate)
    pr = sub.add_parser("presets", help="the physics presets: what each sets, and its evidence")
    pr.set_defaults(func=cmd_presets)
    pl = sub.add_parser("plugins", help="list installed plugins and their settings")
    pl.set_defaults(func=cmd_plugins)
    s = sub.add_parser("schema", help="print the JSON schema of experiment files")
    s.add_argument("--output", "-o", default=None)
    s.set_defaults(func=cmd_schema)
    a = sub.add_parser("analyse", help="wave, overtopping and wall-force analysis of a run file",
                       description="Gauges (eta* columns): zero-crossing H, T and harmonic amplitudes; "
                       "overtopping probes: Q, mu = Q/(H sqrt(gH)), sigma, sigma/mu over waves n1..n2 "
                       "(boundaries t_first + (j - lead) T, or --wave-times) and the EurOtop smooth-slope "
                       "band.  Irregular waves (an irregular wavemaker, or --hm0/--tm given): Hm0, Tp, Tm-1,0, "
                       "Tm01, Tm02 at each gauge, and per-wave overtopping volumes between the toe gauge's zero "
                       "down-crossings (N_ow, Pov, Vmax, q) beside EurOtop's q band, Pov and Vmax.  Front probes "
                       "of a dam break: against Koshizuka & Oka's and Martin & Moyce's data; energy probes: the "
                       "budget.  Values not given are taken from the run file where it has them; statistics over "
                       "waves the record does not hold whole are refused.  --plot writes the figures as PNG.")
    a.add_argument("run", help="run output (HDF5)")
    a.add_argument("--n1", type=int, default=2, help="first wave of the statistics (1-based, default 2)")
    a.add_argument("--n2", type=int, default=6, help="last wave of the statistics (inclusive, default 6)")
    a.add_argument("--period", "-T", type=float, default=None, help="wave period T (s)")
    a.add_argument("--height", "-H", type=float, default=None, help="reference wave height H of mu (m)")
    a.add_argument("--wave-times", type=_times, default=None, metavar="T0,T1,...",
                   help="explicit wave boundaries (s) instead of multiples of T from the first overtopping")
    a.add_argument("--lead", type=float, default=0.25,
                   help="waves start this many periods before the first overtopping event (default 0.25)")
    a.add_argument("--threshold", type=float, default=None,
                   help="cumulative volume marking the first overtopping event: the record stays above it from "
                   "then on (m^3/m; default five particle volumes, 5 dx^2)")
    a.add_argument("--hm0", type=float, default=None,
                   help="EurOtop Hm0 at the toe (m; default: the toe gauge's spectral Hm0 for irregular waves, "
                   "else H); giving it adds the irregular-wave analysis")
    a.add_argument("--tm", type=float, default=None,
                   help="EurOtop Tm-1,0 at the toe (s; default the toe gauge's); giving it adds the irregular-wave "
                   "analysis (spectra at the gauges, per-wave volumes, Pov, Vmax)")
    a.add_argument("--toe-gauge", default=None, metavar="COLUMN",
                   help="irregular waves: the gauge (eta_x9.5 or probe/eta_x9.5) whose zero down-crossings bound the "
                   "waves and whose spectrum gives Hm0, Tm-1,0 (default the gauge nearest the overtopping section, "
                   "seaward)")
    a.add_argument("--wave-lag", type=float, default=None,
                   help="irregular waves: shift of the toe gauge's down-crossings (s; default the quiet lag)")
    a.add_argument("--reflection-gauges", type=_columns, default=None, metavar="A,B,C",
                   help="irregular waves: three gauge columns (eta_x3.4,eta_x3.72,eta_x4.2) for the Mansard-Funke "
                   "separation: Kr, and the incident Hm0 and Tm-1,0 as EurOtop's inputs (unless --hm0/--tm)")
    a.add_argument("--reflection-depth", type=float, default=None,
                   help="still-water depth at the --reflection-gauges (m; default the flume's at the middle one)")
    a.add_argument("--cot-alpha", type=float, default=None, help="EurOtop: cotangent of the seaward slope (-)")
    a.add_argument("--rc", type=float, default=None,
                   help="EurOtop: crest freeboard Rc (m; default the probe's y_min minus the still-water level)")
    a.add_argument("--harmonics", type=int, default=4, help="harmonics analysed at the gauges (default 4)")
    a.add_argument("--json", default=None, metavar="OUT.json", help="also write the results as JSON")
    a.add_argument("--plot", action="store_true",
                   help="also write the figures as PNG beside the run (cumulative overtopping with the wave "
                   "windows, per-wave volumes, gauges and spectra, incident/reflected spectra, a dam break's "
                   "front, energy)")
    a.add_argument("--plot-dir", default=None, metavar="DIR", help="write the --plot figures into DIR (implies --plot)")
    a.set_defaults(func=cmd_analyse)
    rd = sub.add_parser("render", help="PNG snapshots of the particles, or probe time series")
    rd.add_argument("run", help="run output (HDF5)")
    rd.add_argument("--field", choices=("velocity", "pressure"), default="velocity",
                    help="colour the fluid by |v| (m/s) or p (Pa)")
    rd.add_argument("--every", type=int, default=1, help="render every N-th snapshot")
    rd.add_argument("--out", "-o", default=None, help="output folder (default <run>_frames next to the run)")
    rd.add_argument("--probes", action="store_true", help="plot the probe time series (instead of frames)")
    rd.add_argument("--snapshots", action="store_true", help="with --probes: render the frames as well")
    rd.add_argument("--xlim", type=float, nargs=2, default=None, metavar=("MIN", "MAX"), help="view x range (m)")
    rd.add_argument("--ylim", type=float, nargs=2, default=None, metavar=("MIN", "MAX"), help="view y range (m)")
    rd.add_argument("--vmin", type=float, default=None, help="colour scale minimum (m/s or Pa)")
    rd.add_argument("--vmax", type=float, default=None, help="colour scale maximum (m/s or Pa)")
    rd.add_argument("--dpi", type=_int_within(10, 1200), default=120, help="resolution (dots per inch, 10 to 1200)")
    rd.set_defaults(func=cmd_render)
    st = sub.add_parser("study", help="accuracy against cost over resolutions and methods (CSV + Pareto PNG)")
    st.add_argument("scene", choices=("dam_break", "still_water", "saville"))
    st.add_argument("--resolutions", type=int, nargs="+", default=[20, 30, 40],
                    help="particles across the column width (dam_break), the depth (still_water) or the "
                    "wave height (saville)")
    st.add_argument("--method", action="append", default=None, metavar="NAME[:PATH=VALUE,...]",
                    help=f"a preset ({', '.join(PRESETS)}) or name:overrides; repeat")
    st.add_argument("--out", "-o", default="study", help="output folder (the runs: <out>/<scene>/runs, cached)")
    st.add_argument("--workers", type=int, default=1, help="runs side by side (default 1: clean timings)")
    st.add_argument("--threads-per-worker", dest="threads_per_worker", type=int, default=1,
                    help="numba threads per run (default 1)")
    st.set_defaults(func=cmd_study)
    sw = sub.add_parser("sweep", help="many runs of one experiment on Dask: a results table of metrics",
                        description="Runs every point of the axes (the product, or --zip), caches each run "
                        "by the hash of its validated experiment and the code versions in OUT/runs, and "
                        "writes OUT/results.csv as runs finish; the same command again runs only what is "
                        "missing.  EXP is an experiment file or a sweep file (docs/sweeps.md).")
    sw.add_argument("experiment", help="experiment file, or sweep file (YAML/TOML with `experiment:`)")
    sw.add_argument("--grid", action="append", default=[], metavar="PATH=V1,V2,...",
                    help="an axis: a field and its values (in the field's unit), e.g. --grid dx=0.02,0.01")
    sw.add_argument("--method", action="append", default=[], metavar="NAME[:PATH=VALUE,...]",
                    help="a value of the `method` axis: a preset (see `sphframe study --help`) or overrides")
    sw.add_argument("--zip", action="store_true", help="pair the axes value by value instead of every combination")
    sw.add_argument("--set", action="append", default=[], metavar="PATH=VALUE", help="override for every point")
    sw.add_argument("--metric", action="append", default=[], metavar="NAME[:OPTION=VALUE,...]",
                    help="a metric plugin (`sphframe plugins`), e.g. --metric mu --metric gauge_height:column=eta_x6")
    sw.add_argument("--out", "-o", default="sweep", help="sweep folder: runs/, results.csv (default ./sweep)")
    _cluster_options(sw)
    sw.add_argument("--retry-failed", action="store_true", help="rerun points whose cached run blew up")
    sw.add_argument("--quiet", "-q", action="store_true", help="no line per run, only the summary")
    sw.set_defaults(func=cmd_sweep)
    cv = sub.add_parser("converge", help="convergence advisor: GCI over particle spacings, the coarsest "
                        "adequate dx", description="Runs EXP at each dx (a sweep: cached, resumable), then per "
                        "metric the apparent order, Richardson extrapolation and Grid Convergence Index "
                        "(Celik et al. 2008) from the three finest levels, and the coarsest dx whose value "
                        "is within --tolerance of the extrapolated one, with its wall-time saving.")
    cv.add_argument("experiment", help="experiment file, or sweep file (YAML/TOML with `experiment:`)")
    cv.add_argument("--metric", action="append", default=[], metavar="NAME[:OPTION=VALUE,...]",
                    help="metric plugin(s) to assess, e.g. --metric mu")
    cv.add_argument("--dx", type=float, nargs="+", default=None, metavar="D", help="particle spacings (m)")
    cv.add_argument("--start", type=float, default=None, help="coarsest spacing (m) of a geometric ladder")
    cv.add_argument("--ratio", type=float, default=None, help="refinement ratio between levels (> 1; Celik: >= 1.3)")
    cv.add_argument("--levels", type=int, default=None, help="number of levels (>= 3)")
    cv.add_argument("--tolerance", type=float, default=0.05,
                    help="relative distance to the extrapolated value that is good enough (default 0.05)")
    cv.add_argument("--method", action="append", default=[], metavar="NAME[:PATH=VALUE,...]",
                    help="assess each of several methods (presets or overrides)")
    cv.add_argument("--set", action="append", default=[], metavar="PATH=VALUE", help="override for every run")
    cv.add_argument("--out", "-o", default="converge", help="folder (default ./converge)")
    _cluster_options(cv)
    cv.add_argument("--quiet", "-q", action="store_true", help="no line per run")
    cv.set_defaults(func=cmd_converge, grid=[], zip=False, retry_failed=False)
    sb = sub.add_parser("stability", help="stability map: outcomes over axes and methods, the stable envelope",
                        description="Runs EXP over the axes (every combination) for each method (a sweep: cached, "
                        "resumable), classifies each run (stable, noisy, clumped, lost, penetrated, blew_up; "
                        "sphframe/analysis/outcomes.py) and gives, per method, the largest acceptable value of the first "
                        "axis (docs/stability.md).  Runs need snapshots for the clump and noise measures.")
    sb.add_argument("experiment", help="experiment file, or sweep file (YAML/TOML with `experiment:`)")
    sb.add_argument("--axis", dest="grid", action="append", default=[], metavar="PATH=V1,V2,...",
                    help="an axis of the map; the first is the one whose largest stable value is reported")
    sb.add_argument("--method", action="append", default=[], metavar="NAME[:PATH=VALUE,...]",
                    help="a method: a preset (see `sphframe study --help`) or overrides; repeat")
    sb.add_argument("--set", action="append", default=[], metavar="PATH=VALUE", help="override for every run")
    sb.add_argument("--metric", action="append", default=[], metavar="NAME[:OPTION=VALUE,...]",
                    help="more metrics for the results table")
    sb.add_argument("--accept", default="stable", help="outcomes that count as stable for the envelope "
                    "(comma-separated, default stable; e.g. stable,noisy)")
    sb.add_argument("--clump", type=float, default=0.5, help="a pair closer than this many dx is a clump (default 0.5)")
    sb.add_argument("--noise", type=float, default=1e-3,
                    help="density scatter / rho0 above which a run is noisy (default 1e-3)")
    sb.add_argument("--paired", type=float, default=0.0,
                    help="clumped only when more than this fraction of the fluid is paired closer than --clump "
                         "(default 0: any pair)")
    sb.add_argument("--restate", action="store_true",
                    help="classify the runs already in --out again (other thresholds) and rewrite its tables "
                         "and maps; nothing runs")
    sb.add_argument("--out", "-o", default="stability", help="folder (default ./stability)")
    _cluster_options(sb)
    sb.add_argument("--quiet", "-q", action="store_true", help="no line per run")
    sb.set_defaults(func=cmd_stability, zip=False, retry_failed=False)
    return p


def main(argv=None) -> int:
    """``sphframe ...``; SIGTERM and SIGINT raise :class:`~sphframe.errors.Interrupted` while it runs (a
    run's own handlers take over while it steps), one line and exit 128 + signal; the previous handlers
    return at the end."""
    if threading.current_thread() is not threading.main_thread():  # (signals reach the main thread only)
        return _main(argv)
    previous = _catch_signals()
    try:
        status = _main(argv)
        signum = pending_signal()
        if signum is not None and status == 0:  # a signal whose raise was swallowed (in compiled code)
            return _interrupted(Interrupted("", signum))
        return status
    except KeyboardInterrupt as exc:  # before a command's own handling: while its modules are imported
        return _interrupted(exc)
    finally:
        for sig, old in previous.items():
            signal.signal(sig, old if old is not None else signal.SIG_DFL)


def _main(argv=None) -> int:
    from sphframe.analysis.plots import PlotError
    from sphframe.analysis.run import RunAnalysisError
    from sphframe.run.output import OutputError
    from sphframe.analysis.render import RenderError

    args = build_parser().parse_args(argv)
    _one_line_setup_warnings()
    try:
        status = args.func(args)
        sys.stdout.flush()  # a closed pipe shows here, not at exit
        return status
    except BrokenPipeError:
        # the reader of stdout went away (`sphframe plugins | head`): stop quietly; stdout goes to
        # /dev/null so that the interpreter's last flush does not complain either
        import os

        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return 0
    except (ExperimentError, OutputError, RunAnalysisError, RenderError, PlotError) as exc:
        if getattr(args, "debug", False):
            traceback.print_exc()
        # arguments and file names that are not valid UTF-8 reach Python as lone surrogates
        text = str(exc).encode("utf-8", "backslashreplace").decode("utf-8")
        print(f"error: {text}", file=sys.stderr)
        return 2
    except KeyboardInterrupt as exc:
        return _interrupted(exc)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
