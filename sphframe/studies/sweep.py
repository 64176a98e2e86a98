"""Sweeps: many runs of one experiment on Dask, cached by content, resumable, one results table.

A sweep is a base experiment, axes (``grid``: field path -> values; ``methods``: named bundles of
overrides), ``set`` overrides applied to every point, and metrics (plugins of the ``metric``
family, computed from each finished run file).  ``run_sweep(spec, out)``:

1. expands the axes into points (the product, or with ``zip`` the axes side by side) and validates
   each point's experiment in this process: an invalid point is a row with status ``invalid`` and
   the validation message, the others go on;
2. keys each point by a hash of its validated experiment (as JSON, output path left out), the
   versions of sphframe, numba, numpy and of the plugins it uses, and a digest of the source of
   the code that decides what a run computes (``run_key``): the run file is ``<out>/runs/<key>.h5``;
3. a point whose run file exists (status ``completed``, or ``failed`` -- a blow-up is deterministic
   -- unless ``retry_failed``) and is the point's own run (the experiment stored in it gives the
   point's key again, and the key stamped into it when it finished is the point's) is ``cached``:
   nothing runs, its metrics are read from the file.  A file name is not trusted: another run's
   file under the point's key is not reported, the point runs again (a log line and the row's
   notes say so) and its run replaces the file;
4. the rest run on Dask (``run_point``, one run per worker at a time): a ``LocalCluster`` of
   ``workers`` processes with numba pinned to ``threads_per_worker`` threads before it loads, or the
   cluster at ``scheduler``.  A run writes ``<key>.partial.h5`` and renames it when it ends, so a
   sweep killed halfway resumes where it was (a run cut short continues from its checkpoint when
   the experiment has a ``checkpoint:`` section).  A worker that dies is retried once (the scheduler's
   ``allowed-failures``), then the row is failed with the reason;
5. ``<out>/results.csv`` (one row per point: the axis values, key, status, source, every metric,
   wall time, particles, threads, message, notes) is rewritten atomically as rows finish, and one
   line per finished run is logged with the counts and an ETA.

Metrics are evaluated in this process, on the finished files: a metric added to a sweep that has
already run is filled in from the cached files without running anything.
"""
from __future__ import annotations

import copy
import csv
import fcntl
import hashlib
import itertools
import json
import math
import os
import signal
import threading
import time
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml
from pydantic import BaseModel, ConfigDict, Field, ValidationError

from sphframe.errors import Interrupted
from sphframe.experiment.config import ExperimentError, apply_override, format_errors, read_file, term_configs, validate
from sphframe.experiment.files import parse_message, load_yaml

#: modules whose source decides what a run computes (with the plugins it uses): part of the run key
#: the source files a run executes (relative to the sphframe package), digested into its run key
_RUN_MODULES = ("core/context", "core/engine", "experiment/flume", "interfaces", "core/neighbours", "core/particles",
                "run/pump", "experiment/scene", "run/simulation", "core/terms")


class SweepSpec(BaseModel):
    """A sweep file (YAML/TOML) or the same built from the command line."""

    model_config = ConfigDict(extra="forbid")

    experiment: str | dict = Field(description="the base experiment: a file (relative to the sweep "
                                   "file) or the experiment itself as a mapping")
    set: list[str] = Field(default_factory=list, description="PATH=VALUE overrides applied to every point")
    grid: dict[str, list[Any]] = Field(default_factory=dict, description="axes: field path -> values "
                                       "(in the field's unit), e.g. {dx: [0.02, 0.01]}")
    methods: dict[str, list[str]] = Field(default_factory=dict, description="an axis `method`: name -> "
                                          "PATH=VALUE overrides, e.g. {paper: [], dbc: [boundary.type=dynamic]}")
    variants: dict[str, dict[str, list[str]]] = Field(default_factory=dict, description="more axes of "
                                                      "named override bundles: axis -> {name: [PATH=VALUE, ...]}, "
                                                      "e.g. {config: {c1: [], c3: [scene.0.segments.1.to_depth=1.5]}}")
    zip: bool = Field(False, description="pair the axes value by value (equal lengths) instead of "
                      "running every combination")
    metrics: list[str | dict] = Field(default_factory=list, description="metric plugins by type, or "
                                      "{type: ..., name: ..., option: value} (see `sphframe plugins`)")
    workers: int = Field(2, ge=1, le=1024, description="local cluster: worker processes, one run each at a time (-)")
    threads_per_worker: int = Field(1, ge=1, le=1024, description="numba threads of each run (-)")
    scheduler: str | None = Field(None, description="address of a running Dask scheduler "
                                  "(tcp://host:8786) instead of a local cluster")
    dashboard: str | None = Field(None, description="local cluster: serve Dask's dashboard at this address "
                                  "(e.g. 127.0.0.1:8787); default none (no dashboard, no port taken)")
    retry_failed: bool = Field(False, description="run again the points whose cached run blew up")
    run: bool = Field(True, description="false: run nothing, report what the cache holds (the rest stays "
                      "pending)")
    reuse_older_code: bool = Field(False, description="report a point from a finished run in the folder whose "
                                   "experiment and versions are the point's but whose code digest is older (an "
                                   "edit of a physics file since); its row says `cached, older code` (opt-in: "
                                   "sphframe cannot tell whether the edit changed the results)")


@dataclass
class Point:
    index: int
    values: dict[str, Any]  # axis label -> value (the method's name on the method axis)
    overrides: list[str]
    experiment: Any = None  # the validated experiment, or None when invalid
    key: str = ""
    error: str = ""
    key_without_code: str = ""  # the key less the code digest (reuse_older_code)
    note: str = ""  # what the sweep found of this point's run file (a foreign run replaced, ...)

    def label(self) -> str:
        return " ".join(f"{k}={v}" for k, v in self.values.items()) or "base"


@dataclass
class SweepResult:
    rows: list[dict]
    csv: Path
    counts: dict = field(default_factory=dict)

    def summary(self) -> str:
        """One line: points, ran, cached, failed or invalid, and pending where some were not run."""
        c = self.counts
        pending = f", {c['pending']} pending (not run)" if c.get("pending") else ""
        return (f"{c['points']} points: {c['ran']} ran, {c['cached']} cached, {c['failed']} failed or invalid"
                f"{pending}; results {self.csv}")


# ---- the spec ------------------------------------------------------------------------------------
def load_sweep(path: str | Path) -> tuple[SweepSpec, Path]:
    """A sweep file and the folder its relative paths start from."""
    data = read_file(path, "sweep file")
    try:
        return SweepSpec.model_validate(data), Path(path).resolve().parent
    except ValidationError as exc:
        raise ExperimentError(format_errors(exc, f"sweep {path}")) from None


def is_sweep_file(path: str | Path) -> bool:
    """Whether ``path`` is a sweep file (else an experiment file).  A file that cannot be read or
    parsed within the input limits is refused here, in one line (ExperimentError): it would be
    refused as an experiment just the same."""
    data = read_file(path, "sweep or experiment file")
    return "experiment" in data and "scene" not in data


def build_metrics(configs, registry=None):
    """Metric plugin instances from type names or mappings; one clear error per bad entry."""
    from sphframe.registry import PluginError, get_registry

    registry = registry or get_registry()
    metrics = []
    for k, item in enumerate(configs):
        data = {"type": item} if isinstance(item, str) else dict(item)
        try:
            cls = registry.get("metric", str(data.get("type")))
            metrics.append(cls(cls.Config.model_validate(data)))
        except PluginError as exc:
            raise ExperimentError(f"metrics.{k}: {exc} (see `sphframe plugins`)") from None
        except ValidationError as exc:
            raise ExperimentError(format_errors(exc, f"metrics.{k} ({data['type']})")) from None
    names = [m.name for m in metrics]
    dup = sorted({n for n in names if names.count(n) > 1})
    if dup:
        raise ExperimentError(f"metrics: column names repeat: {dup}; give each a `name:`")
    return metrics


def expand(spec: SweepSpec) -> list[Point]:
    """The sweep's points, in order: the method axis first, then the variant axes, then the grid axes
    as given (the last axis varies fastest)."""
    axes = []
    bundles = ({"method": spec.methods} if spec.methods else {}) | spec.variants
    for label, named in bundles.items():
        if not named:
            raise ExperimentError(f"variants.{label}: give at least one named bundle of overrides")
        axes.append((label, [(name, list(ovs)) for name, ovs in named.items()]))
    for path, values in spec.grid.items():
        if not values:
            raise ExperimentError(f"grid.{path}: give at least one value")
        axes.append((path, [(v, [f"{path}={json.dumps(v)}"]) for v in values]))
    if spec.zip and len({len(v) for _, v in axes}) > 1:
        sizes = {label: len(v) for label, v in axes}
        raise ExperimentError(f"zip: every axis needs the same number of values, got {sizes}")
    combos = zip(*(v for _, v in axes)) if spec.zip else itertools.product(*(v for _, v in axes))
    points = []
    for k, combo in enumerate(combos):
        values = {label: value for (label, _), (value, _) in zip(axes, combo)}
        overrides = list(spec.set) + [o for _, ovs in combo for o in ovs]
        points.append(Point(k, values, overrides))
    return points


def prepare(points: list[Point], spec: SweepSpec, base_dir: Path, registry=None) -> None:
    """Validate each point's experiment and key it; an invalid point keeps its message."""
    from sphframe.registry import get_registry

    registry = registry or get_registry()
    if isinstance(spec.experiment, str):
        source = Path(spec.experiment) if Path(spec.experiment).is_absolute() else base_dir / spec.experiment
        base = read_file(source)
    else:
        source, base = None, spec.experiment
    for p in points:
        data = copy.deepcopy(base)
        try:
            for o in p.overrides:
                apply_override(data, o)
            p.experiment = validate(data, f"point {p.index} ({p.label()})", registry)
        except ExperimentError as exc:
            p.error = str(exc)
            continue
        p.experiment._source_path = source
        p.key = run_key(p.experiment, registry)
        p.key_without_code = run_key(p.experiment, registry, with_code=False)


# ---- identity ------------------------------------------------------------------------------------
def _file_digest(paths) -> str:
    digest = hashlib.sha256()
    for path in sorted(set(paths)):
        with open(path, "rb") as f:
            digest.update(f.read())
    return digest.hexdigest()


def _plugins_used(exp, registry=None) -> list[tuple[str, Any]]:
    used = [(f, getattr(exp, f)) for f in ("kernel", "viscosity", "boundary", "integrator")]
    used += [("wavemaker", c) for c in exp.wavemakers] + [("probe", c) for c in exp.probes]
    used += [("term", c) for c in term_configs(exp, registry)]
    return used


def run_key(exp, registry, with_code: bool = True) -> str:
    """Content hash of a run: the validated experiment (output path, overwrite flag, checkpoint
    section and the probes' reference values left out), the versions of sphframe, numba, numpy and of each plugin the experiment uses,
    and a digest of the source files a run executes (sphframe's core and those plugins' modules;
    left out with ``with_code=False``, the key reuse_older_code matches on)."""
    import inspect
    import sys
    from importlib import metadata

    from sphframe import __version__
    from sphframe.experiment.reference import without_references

    data = exp.model_dump(mode="json")
    data["output"] = {k: v for k, v in data["output"].items() if k not in ("path", "overwrite")}
    data.pop("checkpoint", None)  # restart files change how a run survives, not what it computes
    data.pop("preset", None)  # a preset is the fields it resolved to, which are in the key
    without_references(data)  # nor does a probe's published value to compare with
    versions = {"sphframe": __version__, "numba": metadata.version("numba"), "numpy": metadata.version("numpy")}
    files = [Path(__file__).resolve().parents[1] / f"{m}.py" for m in _RUN_MODULES]
    for family, cfg in _plugins_used(exp, registry):
        info = registry.plugins[family][cfg.type]
        versions[f"{family}:{cfg.type}"] = info.source
        module = sys.modules.get(info.cls.__module__)
        src = inspect.getsourcefile(module) if module is not None else None
        if src:
            files.append(Path(src))
    inputs = _input_digests(exp)
    blob = json.dumps({"experiment": data, "versions": versions, **({"code": _file_digest(files)} if with_code else {}),
                       **({"inputs": inputs} if inputs else {})}, sort_keys=True, default=str)
    return hashlib.sha256(blob.encode()).hexdigest()[:16]


def _input_digests(exp) -> dict:
    """SHA-256 of each file the experiment reads (a wavemaker's signal_file), by the path as written,
    resolved as the run resolves it (against the experiment file's folder): a new signal in the same
    file is a new run.  Empty without such files, so those keys are unchanged."""
    src = getattr(exp, "_source_path", None)
    out = {}
    for wm in exp.wavemakers:
        name = getattr(wm, "signal_file", None)
        if not name:
            continue
        path = Path(name) if Path(name).is_absolute() or src is None else Path(src).parent / name
        if not path.is_file():  # missing, a folder, or a FIFO (reading one would wait forever)
            out[name] = "unreadable"  # the run itself says why, naming the file
            continue
        try:
            out[name] = _file_digest([path])
        except OSError:
            out[name] = "unreadable"  # the run itself says why, naming the file
    return out


# ---- one run (on a worker) -----------------------------------------------------------------------
def run_point(experiment: dict, path: str, threads: int, source: str | None = None) -> dict:
    """Run one validated experiment (as JSON) into ``path`` (written as ``.partial.h5``, renamed at
    the end, with its run key in the root attribute ``sweep_key``); returns ``{status, message,
    notes}``.  ``source``: the experiment file it came from, against whose folder relative paths in
    it (a signal_file) resolve, as in ``sphframe run``.  A ``.partial.h5`` left
    by a killed run resumes from its checkpoint when it has one (experiments with a ``checkpoint:``
    section); one that is damaged (truncated) is discarded and the run starts over, which ``notes``
    says.  Runs on a Dask worker."""
    import numba

    numba.set_num_threads(max(1, min(int(threads), numba.config.NUMBA_NUM_THREADS)))
    from sphframe.run.checkpoint import checkpoint_path
    from sphframe.run.simulation import Simulation, SimulationError
    from sphframe.run.output import write_xdmf
    from sphframe.run.xdmf import xdmf_path

    final = Path(path)
    partial = final.with_name(final.stem + ".partial.h5")
    try:
        exp = validate(experiment, f"run {final.stem}")
    except ExperimentError as exc:
        return {"status": "invalid", "message": str(exc)}
    if source is not None:
        exp._source_path = Path(source)
    notes: list[str] = []
    resume = _resumable(exp, partial, notes)
    try:
        sim = Simulation(exp, output_path=partial, overwrite=True)
    except ExperimentError as exc:
        return {"status": "invalid", "message": str(exc), "notes": "; ".join(notes)}
    try:
        sim.run(resume=resume)
    except SimulationError:
        pass  # the file says what failed, where and when
    except Exception as exc:  # not a property of the point: nothing is cached, a rerun tries again
        return {"status": "error", "message": f"{type(exc).__name__}: {exc}", "notes": "; ".join(notes)}
    _stamp(partial, final.stem)
    checkpoint_path(partial).unlink(missing_ok=True)
    os.replace(partial, final)
    xdmf_path(partial).unlink(missing_ok=True)
    write_xdmf(final)
    return {"status": "done", "message": "", "notes": "; ".join(notes)}


def _stamp(path: Path, key: str) -> None:
    """Store the run key in the finished run file (``sweep_key``), which the cache checks."""
    import h5py

    try:
        with h5py.File(path, "a") as f:
            f.attrs["sweep_key"] = key
    except OSError:
        pass  # (a full disk): the cache still checks the stored experiment


def _resumable(exp, partial: Path, notes: list | None = None) -> bool:
    """Whether the run of ``partial`` (this point's own scratch file) continues from its checkpoint.
    A checkpoint written by an overwrite of ``partial`` (an attempt that found a stale partial file:
    it wrote ``partial.tmp-<pid>``) carries that file: it is moved into place first.  When nothing can
    be resumed, every scratch file of the point goes, so that the fresh attempt writes ``partial``
    itself and its own checkpoints stay resumable after the next kill.  A partial file that cannot be
    opened (truncated) goes too, with a line in ``notes``; one another process holds locked stays."""
    import h5py

    from sphframe.run.checkpoint import ResumeError, check_resume, checkpoint_path
    from sphframe.run.output import damage, is_locked

    ckpt = checkpoint_path(partial)
    leftovers = sorted(partial.parent.glob(partial.name + ".tmp-*"))
    if ckpt.exists():
        try:
            with h5py.File(ckpt, "r") as c:
                owner = Path(str(c.attrs.get("file", "")))
            if owner in leftovers:
                with h5py.File(owner, "r"):
                    pass  # readable and not locked by a live writer
                os.replace(owner, partial)
        except OSError:
            pass  # unreadable or held by a live run: not ours to move
        try:
            return bool(check_resume(exp, partial))
        except ResumeError:
            pass  # another run's leftovers: start over
    if partial.exists():
        try:
            with h5py.File(partial, "r"):
                pass
        except OSError as exc:
            if is_locked(exc):
                return False  # a live run writes it (a duplicate attempt): leave its files alone
            if notes is not None:
                notes.append(f"{damage(partial.name, exc).split(':')[0]}: discarded, the run started over")
    for stale in (partial, ckpt, *partial.parent.glob(partial.name + ".tmp-*")):
        stale.unlink(missing_ok=True)
    return False


# ---- the results table ---------------------------------------------------------------------------
_RUN_FIELDS = ("wall_s", "first_step_s", "particles", "fluid", "steps", "threads")


def describe_run(path: Path, metrics) -> dict:
    """Status, cost and metric values of a finished run file (NaN and a note for each metric that
    cannot be computed)."""
    from sphframe.analysis.run import RunAnalysisError, read_run
    from sphframe.interfaces import MetricUnavailable

    try:
        run = read_run(path)
    except RunAnalysisError as exc:
        return {"status": "error", "message": str(exc)}
    a = run.attrs
    row = {"status": str(a.get("status", "unknown")), "message": str(a.get("message", "")),
           "wall_s": a.get("wall_time"), "first_step_s": a.get("first_step_wall"),
           "particles": a.get("n_particles"), "fluid": a.get("n_fluid"), "steps": a.get("steps"),
           "threads": a.get("threads")}
    notes = []
    by_segment = str(a.get("threads_by_segment", ""))
    if len(set(by_segment.split(","))) > 1:
        notes.append(f"threads by resumed segment: {by_segment}")
    cpus = [h.get("cpu", "?") for h in json.loads(a.get("host_by_segment", "[]"))]
    if len(set(cpus)) > 1:  # the wall time then sums different machines
        notes.append(f"CPU by resumed segment: {', '.join(cpus)}")
    for m in metrics:
        try:
            row[m.name] = m.evaluate(run)
        except MetricUnavailable as exc:
            row[m.name], _ = math.nan, notes.append(f"{m.name}: {exc}")
        except Exception as exc:  # a metric's bug must not lose the row
            row[m.name], _ = math.nan, notes.append(f"{m.name}: {type(exc).__name__}: {exc}")
    row["notes"] = "; ".join(notes)
    return row


def _columns(points, metrics) -> list[str]:
    axes = list(points[0].values) if points else []
    return (["point", *axes, "key", "status", "source", *[m.name for m in metrics], *_RUN_FIELDS,
             "message", "notes"])


def _earlier_rows(table: Path, rows: list[dict], axes: list[str]) -> list[dict]:
    """The finished rows of the folder's table that this sweep's points do not replace: those of an
    earlier sweep into the same folder with another grid.  A row is replaced by a finished point with
    its key or its axis values (a rerun with newer code); a pending point leaves the earlier result in
    place (its run file may be gone).  So a second sweep never drops a result from the table."""
    try:
        with open(table, newline="") as f:
            old = list(csv.DictReader(f))
    except (OSError, csv.Error, UnicodeDecodeError):
        return []
    finished = [r for r in rows if r["status"] in ("completed", "failed")]
    keys = {r["key"] for r in finished}
    done = {tuple(str(r.get(a)) for a in axes) for r in finished}
    return [{**r, "point": "", "source": "earlier sweep"} for r in old
            if r.get("status") in ("completed", "failed") and r.get("key") not in keys
            and tuple(str(r.get(a)) for a in axes) not in done]


def _write_results(table: Path, rows: list[dict], columns: list[str]) -> None:
    """This sweep's rows in point order, then the earlier sweeps' rows it does not replace."""
    earlier = _earlier_rows(table, rows, columns[1:columns.index("key")])
    extra = list(dict.fromkeys(c for r in earlier for c in r if c not in columns))
    write_table(table, rows + earlier, columns + extra)


def write_table(path: Path, rows: list[dict], columns: list[str]) -> None:
    """Write the results CSV aside and rename it over the old one (never half a table); a table that
    cannot be written (a full disk, a folder in its place) is an OutputError naming it."""
    from sphframe.run.output import OutputError

    tmp = path.with_name(path.name + ".tmp")
    try:
        with open(tmp, "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=columns, extrasaction="ignore")
            w.writeheader()
            for r in rows:
                w.writerow({k: ("" if v is None else v) for k, v in r.items()})
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except OSError as exc:
        raise OutputError(f"cannot write the results table {path}: {exc.strerror or exc}") from None


def _lock(out: Path):
    """One sweep at a time per folder (the lock goes with the process, also when it is killed)."""
    f = open(out / ".sweep.lock", "a+")
    try:
        fcntl.flock(f, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except OSError:
        f.close()
        raise ExperimentError(f"{out} is in use by another sweep: wait for it or give another --out") from None
    return f


# ---- Dask ----------------------------------------------------------------------------------------
@contextmanager
def _signals_deferred():
    """SIGTERM and SIGINT wait until the block is done, then raise :class:`Interrupted` (a Dask cluster
    stopped half started or half closed cannot be closed, and its processes outlive the sweep); a
    second signal raises at once.  Only in the main thread (elsewhere the block just runs)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    got: list[int] = []

    def handler(signum, frame):
        if got:
            raise Interrupted(f"interrupted by a second {signal.Signals(signum).name}", signum)
        got.append(signum)

    previous = {sig: signal.signal(sig, handler) for sig in (signal.SIGTERM, signal.SIGINT)}
    try:
        yield
    finally:
        for sig, old in previous.items():
            signal.signal(sig, old if old is not None else signal.SIG_DFL)
    if got:
        raise Interrupted(f"interrupted by {signal.Signals(got[0]).name}", got[0])


class _Cluster:
    """A Dask client on a LocalCluster (numba pinned in each worker before it loads) or on the
    scheduler at ``address``; a worker that dies is retried once.  A signal while the cluster starts
    or closes takes effect when that is done (:func:`_signals_deferred`).  (The worker processes of
    ``sphframe sweep`` ignore SIGINT, see sphframe.cli: a Ctrl-C, which reaches the whole process group,
    stops the sweep, which closes the cluster.)"""

    def __init__(self, workers: int, threads: int, address: str | None = None, dashboard: str | None = None):
        self.cluster = self.client = None
        try:
            with _signals_deferred():
                self._start(workers, threads, address, dashboard)
        except Interrupted:
            self.close()
            raise

    def _start(self, workers, threads, address, dashboard):
        import logging

        import dask
        from distributed import Client, LocalCluster

        with dask.config.set({"distributed.scheduler.allowed-failures": 1}):
            if address:
                self.client = Client(address)
            else:
                # without a dashboard the scheduler still serves HTTP (on 8787 by default, warning
                # "port 8787 is already in use" into the progress when another cluster has it): on a
                # free port then
                http = ({"dashboard": True, "dashboard_address": dashboard} if dashboard else
                        {"dashboard": False, "dashboard_address": "127.0.0.1:0"})
                self.cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                                            host="127.0.0.1", dashboard_address=dashboard,
                                            scheduler_kwargs=http, silence_logs=logging.ERROR,
                                            env={"NUMBA_NUM_THREADS": str(threads)})
                self.client = Client(self.cluster)

    def close(self):
        with _signals_deferred():
            if self.client is not None:
                self.client.close()
            if self.cluster is not None:
                self.cluster.close()


def _submit(client, points, runs: Path, threads: int):
    """One Dask task per distinct run key (points with the same experiment share their run)."""
    futures: dict = {}
    by_key: dict[str, list[Point]] = {}
    for p in points:
        by_key.setdefault(p.key, []).append(p)
    for key, same in by_key.items():
        src = getattr(same[0].experiment, "_source_path", None)
        fut = client.submit(run_point, same[0].experiment.model_dump(mode="json"), str(runs / f"{key}.h5"),
                            threads, str(src) if src is not None else None, key=f"sphframe-run-{key}", pure=False)
        futures[fut] = same
    return futures


def _outcome(fut) -> dict:
    from distributed import KilledWorker

    try:
        return fut.result()
    except KilledWorker as exc:
        last = getattr(exc.last_worker, "address", exc.last_worker)
        return {"status": "error", "message": f"the worker running it died {exc.allowed_failures + 1} times "
                f"(killed, or out of memory; the last was {last})"}
    except Exception as exc:  # a lost scheduler, a task that could not be sent, ...
        return {"status": "error", "message": f"the run could not complete on the cluster: "
                f"{type(exc).__name__}: {exc}"}


# ---- the sweep -----------------------------------------------------------------------------------
def _is_cached(path: Path, retry_failed: bool) -> bool:
    if not path.exists():
        return False
    from sphframe.run.output import open_run

    try:
        with open_run(path) as f:
            status = str(f.attrs.get("status", ""))
    except OSError:
        return False
    return status == "completed" or (status == "failed" and not retry_failed)


def _own_run(path: Path, p: Point, registry) -> str:
    """Why the finished run file ``path`` (``runs/<p.key>.h5``) is not point ``p``'s run, or '' when
    it is: the experiment stored in it, validated as the point's was (its signal files resolved as
    the point's are), gives the point's run key again with :func:`run_key`, and the key the sweep
    stamped into it (``sweep_key``, where it has one) is the point's.  A file name alone is never
    trusted: a run file copied or renamed under another point's key is caught here."""
    from sphframe.registry import get_registry
    from sphframe.run.output import open_run

    registry = registry or get_registry()
    try:
        with open_run(path) as f:
            stored, stamp = f.attrs.get("experiment"), f.attrs.get("sweep_key")
        exp = validate(json.loads(stored), f"run file {path.name}", registry)
    except (OSError, TypeError, ValueError, ExperimentError):  # json's errors are ValueErrors
        return "its stored experiment is missing or no longer valid"
    if stamp is not None and str(stamp) != p.key:
        return f"it was made for run key {stamp}"
    exp._source_path = getattr(p.experiment, "_source_path", None)
    if run_key(exp, registry) != p.key:
        return "its stored experiment is not this point's"
    return ""


def _damaged(path: Path) -> str:
    """``runs/<name> is damaged (...)`` for a run file that exists but cannot be opened (truncated,
    not HDF5), else '' (absent, readable, or held open by a live writer)."""
    from sphframe.run.output import damage, is_locked, open_run

    if not path.is_file():
        return ""
    try:
        with open_run(path):
            return ""
    except OSError as exc:
        return "" if is_locked(exc) else damage(f"runs/{path.name}", exc).split(":")[0]


def run_sweep(spec: SweepSpec, out: str | Path, base_dir: str | Path = ".", log=print,
              quiet: bool = False, registry=None) -> SweepResult:
    """Run (or resume) a sweep into folder ``out``; see the module docstring."""
    out = Path(out)
    runs = out / "runs"
    try:
        runs.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise ExperimentError(f"--out {out}: cannot create the sweep folder ({exc.strerror})") from None
    for name in ("results.csv", "sweep.json"):
        if (out / name).is_dir():
            raise ExperimentError(f"--out {out}: {out / name} is a folder, where the sweep writes its "
                                  f"{'results table' if name.endswith('csv') else 'spec'}: move it away or give "
                                  f"another --out")
    lock = _lock(out)
    try:
        from sphframe.registry import get_registry

        registry = registry or get_registry()
        metrics = build_metrics(spec.metrics, registry)
        points = expand(spec)
        prepare(points, spec, Path(base_dir), registry)
        return _execute(spec, points, metrics, out, log if not quiet else (lambda *a: None), registry)
    finally:
        lock.close()


def _older_runs(runs: Path, points, retry_failed: bool, registry) -> dict:
    """key_without_code -> file, of the finished runs in ``runs`` that no point's current key names
    (made by an older state of the code); a file whose stored experiment no longer validates is skipped."""
    from sphframe.analysis.run import RunAnalysisError, read_run

    current = {p.key for p in points}
    source = next((p.experiment._source_path for p in points if p.experiment is not None), None)
    found = {}
    for path in sorted(runs.glob("*.h5")):
        if path.stem in current or path.name.endswith(".partial.h5") or not _is_cached(path, retry_failed):
            continue
        try:
            exp = validate(read_run(path).experiment, f"run file {path.name}", registry)
        except (RunAnalysisError, ExperimentError):
            continue
        exp._source_path = source  # its signal files resolve as the points' do
        found.setdefault(run_key(exp, registry, with_code=False), path)
    return found


def _execute(spec, points, metrics, out: Path, log, registry=None) -> SweepResult:
    runs, table = out / "runs", out / "results.csv"
    columns = _columns(points, metrics)
    (out / "sweep.json").write_text(spec.model_dump_json(indent=1) + "\n")
    older = _older_runs(runs, points, spec.retry_failed, registry) if spec.reuse_older_code else {}
    rows, todo = [], []
    for p in points:
        row = {"point": p.index, **p.values, "key": p.key}
        own = runs / f"{p.key}.h5"
        hit = p.experiment is not None and _is_cached(own, spec.retry_failed)
        if hit and (foreign := _own_run(own, p, registry)):
            hit = False
            p.note = f"runs/{own.name} was not this point's run ({foreign}): not used, replaced by its own run"
            log(f"  point {p.index} ({p.label()}): runs/{own.name} is not this point's run ({foreign}): "
                f"not reported; the point runs again and its run replaces the file")
        elif p.experiment is not None and not hit and (damaged := _damaged(own)):
            p.note = f"{damaged}: not used, replaced by its own run"
            log(f"  point {p.index} ({p.label()}): {damaged}: the point runs again and its run replaces the file")
        if p.experiment is None:
            row.update(status="invalid", source="", message=p.error)
        elif hit:
            row.update(describe_run(own, metrics), source="cached")
        elif p.key_without_code in older:
            row.update(describe_run(older[p.key_without_code], metrics), source="cached, older code",
                       key=older[p.key_without_code].stem)
        else:
            row.update(status="pending", source="", notes=p.note)
            todo.append(p)
        rows.append(row)
    _write_results(table, rows, columns)
    cached = sum(r["source"].startswith("cached") for r in rows)
    log(f"sweep {out}: {len(points)} points, {cached} cached, {len(points) - cached - len(todo)} invalid, "
        f"{len(todo)} to run")
    for r in rows:
        if r["status"] == "invalid":
            log(f"  point {r['point']}: invalid: {r['message'].splitlines()[-1].strip()}")
    if todo and spec.run:
        _run_on_dask(spec, todo, rows, metrics, runs, log, lambda: _write_results(table, rows, columns))
    pending = sum(r["status"] == "pending" for r in rows)  # not run (run: false, --cached-only)
    counts = {"points": len(points), "ran": sum(r["source"] == "ran" for r in rows), "cached": cached,
              "failed": sum(r["status"] not in ("completed", "pending") for r in rows), "pending": pending}
    result = SweepResult(rows, table, counts)
    log(f"sweep done: {result.summary()}")
    return result


def _run_on_dask(spec, todo, rows, metrics, runs: Path, log, save):
    from distributed import as_completed

    cluster = _Cluster(spec.workers, spec.threads_per_worker, spec.scheduler, spec.dashboard)
    try:
        slots = spec.workers if spec.scheduler is None else max(1, len(cluster.client.nthreads()))
        t0, done = time.perf_counter(), 0
        futures = _submit(cluster.client, todo, runs, spec.threads_per_worker)
        for fut in as_completed(futures):
            outcome = _outcome(fut)
            for p in futures[fut]:
                row = rows[p.index]
                if outcome["status"] == "done":
                    row.update(describe_run(runs / f"{p.key}.h5", metrics), source="ran")
                else:
                    row.update(status=outcome["status"], message=outcome["message"], source="ran")
                row["notes"] = "; ".join(filter(None, (p.note, outcome.get("notes"), row.get("notes"))))
                if outcome.get("notes"):
                    log(f"  point {p.index} ({p.label()}): {outcome['notes']}")
            done += 1
            save()
            eta = (time.perf_counter() - t0) / done * (len(futures) - done)
            for p in futures[fut]:
                log(_line(rows, rows[p.index], p, metrics, len(futures) - done, eta, slots))
    finally:
        cluster.close()


def _line(rows, row, p, metrics, left, eta, slots) -> str:
    vals = " ".join(f"{m.name}={_fmt(row.get(m.name))}" for m in metrics)
    wall = row.get("wall_s")
    cost = f"{float(wall):.1f} s" if wall not in (None, "") else "-"
    finished = sum(r["status"] != "pending" for r in rows)
    text = f"[{finished}/{len(rows)}] {p.label()}: {row['status']} {cost} {vals}"
    if row["status"] != "completed" and row.get("message"):
        text += f" | {str(row['message']).splitlines()[-1][:160]}"
    return text + f" | {left} left, ETA {fmt_duration(eta)} on {slots} workers"


def fmt_duration(s: float) -> str:
    """Seconds as m:ss or h:mm:ss ('--' when unknown)."""
    if s != s or s == float("inf"):
        return "--"
    h, rem = divmod(int(round(s)), 3600)
    m, sec = divmod(rem, 60)
    return f"{h}:{m:02d}:{sec:02d}" if h else f"{m:02d}:{sec:02d}"


def is_finite_number(v) -> bool:
    """True for a value that reads as a finite float (a table cell, a metric)."""
    try:
        return math.isfinite(float(v))
    except (TypeError, ValueError):
        return False


def _fmt(v) -> str:
    try:
        return f"{float(v):.4g}"
    except (TypeError, ValueError):
        return "-"


# ---- command-line helpers ------------------------------------------------------------------------
def _parse_value(option: str, raw: str):
    """A command-line value parsed as YAML within the input limits (safe tags only: ``!!python/...``
    is refused, never run); every failure is one ExperimentError naming ``option``."""
    try:
        return load_yaml(raw)
    except (yaml.YAMLError, RecursionError) as exc:
        why = parse_message(exc, raw) if isinstance(exc, yaml.YAMLError) else "nested too deeply"
        shown = raw if len(raw) <= 60 else raw[:57] + "..."
        raise ExperimentError(f"{option}: cannot parse {shown!r}: {why}") from None


def parse_axis(text: str) -> tuple[str, list]:
    """``PATH=V1,V2,...`` (values parsed as YAML)."""
    path, sep, raw = text.partition("=")
    if not sep or not path.strip() or not raw.strip():
        raise ExperimentError(f"--grid {text[:80]!r}: expected PATH=V1,V2,... (e.g. dx=0.02,0.01)")
    return path.strip(), [_parse_value(f"--grid {path.strip()}", v) for v in raw.split(",")]


def parse_metric(text: str) -> dict:
    """``NAME`` or ``NAME:option=value,option=value`` (values parsed as YAML)."""
    name, _, rest = text.partition(":")
    out: dict = {"type": name.strip()}
    for item in filter(None, (s.strip() for s in rest.split(","))):
        key, sep, raw = item.partition("=")
        if not sep:
            raise ExperimentError(f"--metric {text[:80]!r}: expected NAME:option=value,...")
        out[key.strip()] = _parse_value(f"--metric {name.strip()}: {key.strip()}", raw)
    return out
