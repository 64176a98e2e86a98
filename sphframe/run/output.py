"""One HDF5 file per run (layout in docs/output.md).

/                      attrs: sphframe_version, plugins (JSON), experiment (JSON), created, run_id,
                              status ('running' | 'completed' | 'failed' | 'interrupted'), message,
                              checkpoint_step, checkpoint_pending (the step of its checkpoint),
                              steps, time, wall_time, resumes, dim, dx, h, c0, rho0,
                              host (JSON: the machine, host_info()), host_by_segment (resumed runs)
/particles             datasets: pid, kind, mass (static, in pid order)
/snapshots/<NNNNNN>    attrs: time (s), step; datasets pos (dim, N), vel (dim, N), rho, pressure,
                       and the terms' saved fields by name (particles in pid order; attrs units)
/probes/<name>         dataset (n_samples, 1 + n_columns): time then the columns;
                       attrs columns, units (JSON lists), type, config (JSON)
/meta/<key>            attrs: derived quantities reported by plugins (e.g. wavemaker strokes)
/lost, /lost_reason    the fluid particles removed (stability.lost_particles: remove)
/warnings, /warning_quantity, /warning_text
                       the early warnings (sphframe.run.monitor), written when the run ends

The file is flushed after every snapshot, so a run that stops (blow-up, a signal, a full disk)
keeps all that was written.  Beside it: ``<stem>.xdmf`` (sphframe.run.xdmf) and, with a ``checkpoint:``
section, ``<stem>.ckpt.h5`` (sphframe.run.checkpoint).
"""
from __future__ import annotations

import datetime as _dt
import errno
import functools
import json
import os
import stat
import uuid
from contextlib import contextmanager
from pathlib import Path

import h5py
import numpy as np

from sphframe.run.xdmf import write_xdmf_file, xdmf_path, xdmf_text


class OutputError(RuntimeError):
    """The output file cannot be written or a run file cannot be read; the message says why."""


#: what h5py raises on a damaged file (bad B-tree, attribute or heap), besides OSError
READ_ERRORS = (OSError, KeyError, ValueError, TypeError, RuntimeError)


def _guarded(doing: str):
    """Decorator of an :class:`OutputWriter` method: its h5py failure (a damaged run file, a failing
    disk: OSError, KeyError, ValueError, RuntimeError) is one OutputError naming the file and what it
    was ``doing``."""
    def decorate(method):
        @functools.wraps(method)
        def wrapper(self, *args, **kwargs):
            try:
                return method(self, *args, **kwargs)
            except OutputError:
                raise
            except READ_ERRORS as exc:
                raise OutputError(f"run file {self.writing_to}: {doing} failed ({type(exc).__name__}: "
                                  f"{_one_line(exc)}): the file is damaged or its disk failed; restore it, or run "
                                  f"again without --resume (--overwrite)") from None
        return wrapper
    return decorate


def shown_path(path) -> Path:
    """``path`` as a user can paste it: relative to the working directory when it lies under it,
    else absolute (``..`` folded, symlinks kept)."""
    a = Path(os.path.abspath(path))
    try:
        return a.relative_to(os.getcwd())
    except ValueError:
        return a


def _one_line(exc) -> str:
    """An OSError's reason on one line (h5py's messages span lines and repeat the file name)."""
    if isinstance(exc, OSError) and exc.errno:
        return os.strerror(exc.errno)
    return " ".join(str(exc).split())


def check_target(path: Path, overwrite: bool) -> None:
    """Refuse, before anything is written, an output path that cannot become a new HDF5 file."""
    try:
        _check_target(path, overwrite)
    except OSError as exc:  # a name too long for the file system, a loop of links, ...
        raise OutputError(f"cannot create output file {path}: {exc.strerror or exc}: choose another path "
                          f"with -o / output.path") from None


def _check_target(path: Path, overwrite: bool) -> None:
    if path.is_dir():
        raise OutputError(f"output file {path} is a folder: give a file name, e.g. {path / 'run.h5'}")
    if path.exists() and not overwrite:
        raise OutputError(
            f"output file {path} already exists: set output.overwrite: true "
            f"(or --overwrite / --set output.path=NEW.h5) to replace it")
    folder = next((p for p in path.parents if p.exists()), None)
    if folder is not None and not folder.is_dir():
        raise OutputError(f"cannot create output file {path}: {folder} is a file, not a folder: "
                          f"choose another path with -o / output.path")


class DiskFull(OutputError):
    """Too little room for the next write.  The writer stops before HDF5 would fail half-way
    through a write (which leaves a file it cannot open, and can crash the process)."""


UNITS = {"pos": "m", "vel": "m/s", "rho": "kg/m^3", "pressure": "Pa"}  # of the snapshot datasets
_MARGIN = 64 * 1024  # bytes kept free for closing a file: root attributes, the lost table, metadata


def free_bytes(path, size: int = 0) -> int:
    """Bytes a file at ``path`` (now ``size`` bytes) can still grow by: free space on its file system,
    and the process's file-size limit (RLIMIT_FSIZE, `ulimit -f`)."""
    import resource

    st = os.statvfs(Path(path).parent)
    free = st.f_bavail * st.f_frsize
    soft = resource.getrlimit(resource.RLIMIT_FSIZE)[0]
    if soft != resource.RLIM_INFINITY:
        free = min(free, soft - size)
    return free


def host_info() -> dict:
    """The machine a run (or a resumed segment of one) ran on: CPU model, architecture, system, C
    library and Python.  Provenance only, not part of the run key: the same code and experiment
    can differ in the last bits between machines (the C library picks its maths routines by the
    CPU's features), and a chaotic run such as a breaking wave then follows another path, so a
    rerun that does not match bit for bit is first checked against this."""
    import platform

    cpu = platform.processor() or ""
    try:
        with open("/proc/cpuinfo") as f:
            cpu = next((line.split(":", 1)[1].strip() for line in f if line.startswith("model name")), cpu)
    except OSError:
        pass
    libc = " ".join(platform.libc_ver()).strip()
    return {"cpu": cpu, "machine": platform.machine(), "system": platform.platform(terse=True),
            "libc": libc, "python": platform.python_version()}


def versions(registry) -> dict:
    from importlib import metadata

    from sphframe import __version__

    out = {"sphframe": __version__}
    for info in registry.all():
        out[f"{info.family}:{info.name}"] = info.source
    try:
        out["numba"] = metadata.version("numba")
        out["numpy"] = metadata.version("numpy")
    except metadata.PackageNotFoundError:  # pragma: no cover
        pass
    return out


def is_locked(exc) -> bool:
    """True when h5py could not open a file because another process holds its HDF5 lock: the
    errno of a busy lock (EAGAIN / EWOULDBLOCK, raised as BlockingIOError).  Classified by errno,
    not by the message: a truncated file's message names its "sblock", which contains "lock"."""
    return isinstance(exc, OSError) and exc.errno in (errno.EAGAIN, errno.EWOULDBLOCK)


def _lock_failed(exc) -> bool:
    """True when HDF5 could not take the file's lock at all (busy, or a file system without locks)."""
    return is_locked(exc) or (isinstance(exc, OSError) and "unable to lock file" in str(exc))


def damage(path, exc) -> str:
    """One line for a file h5py cannot open: damaged (truncated, or not HDF5 at all) and what to
    do, or h5py's reason on one line."""
    text = str(exc)
    if "truncated file" in text:
        return f"{path} is damaged (truncated?): delete or restore it"
    if "file signature not found" in text:
        return f"{path} is damaged or not an HDF5 file (no HDF5 signature): delete or restore it"
    return f"{path} cannot be opened ({_one_line(exc)})"


def held_by_writer(path) -> bool:
    """True when another process has the HDF5 file ``path`` open for writing (it holds the lock)."""
    try:
        h5py.File(path, "r", locking=True).close()
    except OSError as exc:
        return is_locked(exc)
    return False


class OutputWriter:
    """Writes one run file.  A new file is created exclusively (two runs never both write it); with
    ``overwrite`` an existing one is left alone while the run writes ``<name>.tmp-<pid>`` beside it,
    moved over it when the run ends.  ``resume=True`` opens an existing file to append to it (see
    :meth:`resume_at`).  Every write first checks that it fits (:class:`DiskFull` otherwise)."""

    def __init__(self, path: str | Path, overwrite: bool = False, resume: bool = False):
        self.path = Path(path)
        self.f = None
        self._tmp: Path | None = None
        self._probes: dict[str, h5py.Dataset] = {}
        self._buffers: dict[str, list] = {}
        self._snapshots: list[tuple[str, float]] = []  # (group, time s), for the XDMF file
        self.n_snapshots = 0
        self._shape = None  # (dim, particles), once known
        if resume:
            if not os.access(self.path.parent, os.W_OK):  # checked before the file is touched
                raise OutputError(f"cannot resume {self.path}: its folder {self.path.parent} is read-only, and a "
                                  f"run writes its checkpoints and viewer index (.xdmf) beside the file: make the "
                                  f"folder writable, or copy the run file and its .ckpt.h5 to a writable folder")
            try:
                self.f = h5py.File(self.path, "a")
            except OSError as exc:
                why = ("another run is writing it (it holds the file's lock)" if is_locked(exc)
                       else damage(self.path, exc))
                raise OutputError(f"cannot reopen {self.path} to resume it: {why}") from None
            a = self.f.attrs
            self._shape = (int(a["dim"]), int(a["n_particles"])) if "dim" in a and "n_particles" in a else None
            return
        check_target(self.path, overwrite)
        if self.path.exists():  # and overwrite: written beside it, moved over it at the end
            if held_by_writer(self.path):
                raise OutputError(f"output file {self.path} is being written by another run (it holds the "
                                  f"file's lock): not replaced; wait for that run or choose another -o")
            if not os.access(self.path, os.W_OK):
                raise OutputError(f"cannot create output file {self.path}: Permission denied: choose another "
                                  f"path with -o / output.path, or make the file writable")
            self._tmp = self.path.with_name(f"{self.path.name}.tmp-{os.getpid()}")
            self._tmp.unlink(missing_ok=True)
        try:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            self.f = h5py.File(self._tmp or self.path, "x")
        except FileExistsError:
            raise OutputError(f"output file {self.path} was created by another run just now: not "
                              f"replaced; choose another -o") from None
        except OSError as exc:
            raise OutputError(f"cannot create output file {self.path}: {_one_line(exc)}: choose another path "
                              f"with -o / output.path, or make its folder writable") from None
        self.f.attrs["status"] = "running"
        self.f.attrs["created"] = _dt.datetime.now(_dt.timezone.utc).isoformat()
        self.f.attrs["run_id"] = uuid.uuid4().hex

    @property
    def run_id(self) -> str:
        return str(self.f.attrs.get("run_id", ""))

    @property
    def writing_to(self) -> Path:
        """The file being written: ``path``, or the temporary file of an overwrite."""
        return self._tmp or self.path

    def _room(self, nbytes: int, what: str):
        reserve = _MARGIN + sum(8 * ds.chunks[0] * ds.shape[1] for ds in self._probes.values())
        free = free_bytes(self.writing_to, self.f.id.get_filesize())
        if free < nbytes + reserve:
            raise DiskFull(f"disk full: {what} needs {(nbytes + reserve) / 1e6:.3g} MB, "
                           f"{max(free, 0) / 1e6:.3g} MB left for {self.writing_to}")

    # ---- metadata --------------------------------------------------------------------------------
    @_guarded("writing the header")
    def write_header(self, experiment_json: str, version_info: dict, attrs: dict, static: dict):
        self._room(sum(np.asarray(v).nbytes for v in static.values()) + len(experiment_json), "the header")
        f = self.f
        f.attrs["experiment"] = experiment_json
        f.attrs["plugins"] = json.dumps(version_info)
        f.attrs["sphframe_version"] = version_info.get("sphframe", "")
        f.attrs["host"] = json.dumps(host_info())
        for k, v in attrs.items():
            f.attrs[k] = v
        n = attrs.get("n_particles", len(next(iter(static.values()), ())))
        self._shape = (int(attrs["dim"]), int(n)) if "dim" in attrs else None
        g = f.create_group("particles")
        for k, v in static.items():
            g.create_dataset(k, data=v)
        f.create_group("snapshots")
        f.create_group("probes")
        f.create_group("meta")
        f.flush()

    @_guarded("naming the checkpoint")
    def mark_checkpoint(self, step: int, done: bool):
        """Name the checkpoint of step ``step`` in the file: ``checkpoint_pending`` before it is renamed
        into place, ``checkpoint_step`` once it is (a resume checks that the two files go together)."""
        self.f.attrs["checkpoint_step" if done else "checkpoint_pending"] = int(step)
        self.f.flush()

    @_guarded("writing the metadata")
    def write_meta(self, key: str, values: dict):
        g = self.f["meta"].require_group(key)
        for k, v in values.items():
            g.attrs[k] = v

    @_guarded("reopening it to resume")
    def resume_at(self, n_snapshots: int, probe_rows: dict[str, int], threads: int | None = None):
        """Continue the file from a checkpoint taken when it held ``n_snapshots`` snapshots and
        ``probe_rows[name]`` rows of each probe: what was written after it goes, so that nothing is
        written twice.  ``threads``: this segment's numba threads, appended to the attribute
        ``threads_by_segment`` (the first segment's count is the header's ``threads``); this
        machine is appended to ``host_by_segment`` (JSON list, starting with the header's ``host``)."""
        try:
            self._resume_at(n_snapshots, probe_rows, threads)
        except BaseException:
            try:
                self.f.close()
            finally:
                self.f = None
            raise

    def _resume_at(self, n_snapshots, probe_rows, threads):
        a = self.f.attrs  # the attributes first: a file that cannot take them loses nothing
        a["status"] = "running"
        a["message"] = ""
        a["resumes"] = int(a.get("resumes", 0)) + 1
        if threads is not None:
            before = str(a.get("threads_by_segment", a.get("threads", "")))
            a["threads_by_segment"] = f"{before},{int(threads)}" if before else str(int(threads))
        hosts = json.loads(a.get("host_by_segment", "[]")) or ([json.loads(a["host"])] if "host" in a else [])
        a["host_by_segment"] = json.dumps(hosts + [host_info()])
        self.f.flush()
        snaps = self.f["snapshots"]
        for key in list(snaps):
            if int(key) >= n_snapshots:
                del snaps[key]
        self._snapshots = [(k, float(snaps[k].attrs["time"])) for k in sorted(snaps)]
        self.n_snapshots = n_snapshots
        for name, rows in probe_rows.items():
            ds = self._probes[name] = self.f["probes"][name]
            ds.resize(rows, axis=0)
            self._buffers[name] = []
        self.f.flush()

    # ---- data ------------------------------------------------------------------------------------
    @_guarded("writing a snapshot")
    def snapshot(self, step: int, time: float, fields: dict):
        self._room(sum(v.nbytes for v in fields.values()) + 16 * 1024, f"snapshot {self.n_snapshots}")
        key = f"{self.n_snapshots:06d}"
        g = self.f["snapshots"].create_group(key)
        g.attrs["time"] = time
        g.attrs["step"] = step
        for k, v in fields.items():
            ds = g.create_dataset(k, data=v)
            if k in UNITS:
                ds.attrs["units"] = UNITS[k]
        self.n_snapshots += 1
        self._snapshots.append((key, float(time)))
        self.flush()
        if self._tmp is None:  # (an overwrite's XDMF file is written when its file is in place)
            self.write_xdmf()

    @_guarded("flushing")
    def flush(self):
        """Probe rows and everything else to disk."""
        self.flush_probes()
        self.f.flush()

    @_guarded("adding a probe")
    def add_probe(self, probe):
        cols = list(probe.columns())
        ds = self.f["probes"].create_dataset(probe.name, shape=(0, 1 + len(cols)),
                                             maxshape=(None, 1 + len(cols)), dtype="f8",
                                             chunks=(256, 1 + len(cols)))
        ds.attrs["columns"] = json.dumps(["time"] + cols)
        ds.attrs["units"] = json.dumps(["s"] + list(probe.units()))
        ds.attrs["type"] = probe.type_name
        ds.attrs["config"] = probe.config.model_dump_json()
        self._probes[probe.name] = ds
        self._buffers[probe.name] = []

    def probe_rows(self) -> dict[str, int]:
        """Rows of each probe in the file and in the buffer."""
        return {name: ds.shape[0] + len(self._buffers[name]) for name, ds in self._probes.items()}

    def probe_row(self, name: str, time: float, row):
        self._buffers[name].append((time, *row))
        if len(self._buffers[name]) >= 256:
            self._flush_probe(name)

    @_guarded("writing probe rows")
    def _flush_probe(self, name, check: bool = True):
        rows = self._buffers[name]
        if not rows:
            return
        ds = self._probes[name]
        if check:
            self._room(8 * len(rows) * ds.shape[1], f"probe {name}")
        n = ds.shape[0]
        ds.resize(n + len(rows), axis=0)
        ds[n:] = np.asarray(rows, float)
        rows.clear()

    def flush_probes(self, check: bool = True):
        for name in self._probes:
            self._flush_probe(name, check)

    @_guarded("writing the lost table")
    def write_lost(self, rows):
        """The ``lost`` table: one row per removed fluid particle (time s, step, pid, x, y, z m) and
        the reason in ``lost_reason`` (stability.lost_particles: remove); empty when none was."""
        self._room(sum(64 + len(r[6]) for r in rows), "the lost table")
        if "lost" in self.f:
            del self.f["lost"], self.f["lost_reason"]
        data = np.array([r[:6] for r in rows], float).reshape(-1, 6)
        ds = self.f.create_dataset("lost", data=data)
        ds.attrs["columns"] = json.dumps(["time", "step", "pid", "x", "y", "z"])
        ds.attrs["units"] = json.dumps(["s", "-", "-", "m", "m", "m"])
        self.f.create_dataset("lost_reason", data=[r[6] for r in rows], dtype=h5py.string_dtype())

    @_guarded("writing the warnings table")
    def write_warnings(self, rows):
        """The ``warnings`` table: one row per early warning (time s, step, value, x, y, z m), the
        quantity in ``warning_quantity`` and the printed line in ``warning_text``; empty when none was."""
        self._room(sum(96 + len(r[7]) for r in rows), "the warnings table")
        for name in ("warnings", "warning_quantity", "warning_text"):
            if name in self.f:
                del self.f[name]
        data = np.array([(r[0], r[1], *r[3:7]) for r in rows], float).reshape(-1, 6)
        ds = self.f.create_dataset("warnings", data=data)
        ds.attrs["columns"] = json.dumps(["time", "step", "value", "x", "y", "z"])
        ds.attrs["units"] = json.dumps(["s", "-", "see warning_quantity", "m", "m", "m"])
        self.f.create_dataset("warning_quantity", data=[r[2] for r in rows], dtype=h5py.string_dtype())
        self.f.create_dataset("warning_text", data=[r[7] for r in rows], dtype=h5py.string_dtype())

    def write_xdmf(self):
        """``<stem>.xdmf`` beside the file: its snapshots for ParaView (sphframe.run.xdmf)."""
        if self._shape is None:
            return
        text = xdmf_text(self.path.name, *self._shape, self._snapshots)
        try:
            write_xdmf_file(xdmf_path(self.path), text)
        except OSError as exc:
            raise DiskFull(f"cannot write {xdmf_path(self.path)}: {exc.strerror}") from None

    def close(self, status: str, message: str = "", **attrs):
        """Mark the file (its rows are flushed into the reserve every write kept), close it, move an
        overwrite's file into place (unless another run now writes the target: then it stays
        beside it, and the message says so) and write the XDMF file."""
        if self.f is None:
            return
        self.flush_probes(check=False)
        if self._tmp is not None and held_by_writer(self.path):
            message += (f" (not moved over {self.path}, which another run is writing: this run's "
                        f"file is {self._tmp})")
            self.path, self._tmp = self._tmp, None
        try:
            self.f.attrs["status"] = status
            self.f.attrs["message"] = message
            for k, v in attrs.items():
                self.f.attrs[k] = v
        except READ_ERRORS as exc:  # a damaged file: closed all the same, then said
            try:
                self.f.close()
            except READ_ERRORS:
                pass
            self.f = None
            raise OutputError(f"run file {self.writing_to}: cannot mark it {status} ({type(exc).__name__}: "
                              f"{_one_line(exc)}): the file is damaged or its disk failed") from None
        self.f.close()
        self.f = None
        if self._tmp is not None:
            os.replace(self._tmp, self.path)
            self._tmp = None
        try:
            self.write_xdmf()
        except DiskFull:
            pass  # the run file is complete; the viewer's index can be rebuilt (write_xdmf)


def open_run(path):
    """Open a run file for reading, also while its run is still writing it.

    The writer holds HDF5's file lock; a reader then opens without locking and sees what the
    writer last flushed (after every snapshot, and every 256 rows of each probe), with the root
    attribute ``status`` still ``running``."""
    try:
        return h5py.File(path, "r")
    except OSError as exc:
        if not _lock_failed(exc):
            raise
        return h5py.File(path, "r", locking=False)


@contextmanager
def reading(path, error: type[Exception] = OutputError):
    """``with reading(path, error) as f``: the run file open for reading (see :func:`open_run`).  A
    missing file, one that is not HDF5 and any h5py failure while the block reads it (a damaged
    file: OSError, KeyError, ValueError, RuntimeError) are raised as ``error`` with one line naming
    the file; ``error`` and OutputError raised in the block pass through."""
    path = Path(path)
    try:
        mode = os.stat(path).st_mode
    except (FileNotFoundError, NotADirectoryError):
        raise error(f"run file {path} does not exist") from None
    except OSError as exc:  # a name too long for the file system, a loop of links, ...
        raise error(f"cannot read run file {path}: {exc.strerror or exc}") from None
    if not stat.S_ISREG(mode):
        what = "is a folder" if stat.S_ISDIR(mode) else "is not a regular file"
        raise error(f"run file {path} {what}")
    try:
        f = open_run(path)
    except OSError as exc:
        raise error(f"run file {damage(path, exc)}") from None
    except READ_ERRORS as exc:
        raise error(f"{path} is not a readable HDF5 run file ({_one_line(exc)})") from None
    try:
        with f:
            yield f
    except (error, OutputError):
        raise
    except READ_ERRORS as exc:
        raise error(f"cannot read run file {path}: {_one_line(exc)} (damaged or not a sphframe run)") \
            from None


def read_probe(path, name):
    """(columns, data) of one probe's time series from a run file."""
    with reading(path) as f:
        names = sorted(f["probes"]) if "probes" in f else []
        if name not in names:
            raise OutputError(f"no probe named {name!r} in {path}; it has: {', '.join(names) or 'none'}")
        ds = f["probes"][name]
        return json.loads(ds.attrs["columns"]), ds[...]


def read_snapshots(path):
    """Iterate (time, dict of arrays) over the snapshots of a run file."""
    with reading(path) as f:
        kind = f["particles/kind"][...]
        for key in sorted(f["snapshots"]):
            g = f["snapshots"][key]
            data = {k: g[k][...] for k in g}
            data["kind"] = kind
            yield float(g.attrs["time"]), data


def write_xdmf(h5_path) -> Path:
    """(Re)write the XDMF file of a finished or running run file from its contents."""
    h5_path = Path(h5_path)
    with open_run(h5_path) as f:
        snaps = [(k, float(f["snapshots"][k].attrs["time"])) for k in sorted(f["snapshots"])]
        text = xdmf_text(h5_path.name, int(f.attrs["dim"]), int(f.attrs["n_particles"]), snaps)
    out = xdmf_path(h5_path)
    write_xdmf_file(out, text)
    return out
