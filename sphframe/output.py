"""One HDF5 file per run (layout in docs/output.md).

/                      attrs: sphframe_version, plugins (JSON), experiment (JSON), created,
                              status ('running' | 'completed' | 'failed'), message, steps, time,
                              wall_time, dim, dx, h, c0, rho0
/particles             datasets: pid, kind, mass (static, in pid order)
/snapshots/<NNNNNN>    attrs: time (s), step; datasets pos (dim, N), vel (dim, N), rho, pressure,
                       and the terms' saved fields by name (particles in pid order)
/probes/<name>         dataset (n_samples, 1 + n_columns): time then the columns;
                       attrs columns, units (JSON lists), type, config (JSON)
/meta/<key>            attrs: derived quantities reported by plugins (e.g. wavemaker strokes)

The file is flushed after every snapshot, so a run that stops (blow-up, Ctrl-C) keeps all that
was written.
"""
from __future__ import annotations

import datetime as _dt
import json
import os
from contextlib import contextmanager
from pathlib import Path

import h5py
import numpy as np


class OutputError(RuntimeError):
    """The output file cannot be written or a run file cannot be read; the message says why."""


def _one_line(exc) -> str:
    """An OSError's reason on one line (h5py's messages span lines and repeat the file name)."""
    if isinstance(exc, OSError) and exc.errno:
        return os.strerror(exc.errno)
    return " ".join(str(exc).split())


def check_target(path: Path, overwrite: bool) -> None:
    """Refuse, before anything is written, an output path that cannot become a new HDF5 file."""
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


def versions(registry) -> dict:
    from importlib import metadata

    from . import __version__

    out = {"sphframe": __version__}
    for info in registry.all():
        out[f"{info.family}:{info.name}"] = info.source
    try:
        out["numba"] = metadata.version("numba")
        out["numpy"] = metadata.version("numpy")
    except metadata.PackageNotFoundError:  # pragma: no cover
        pass
    return out


class OutputWriter:
    def __init__(self, path: str | Path, overwrite: bool = False):
        self.path = Path(path)
        self.f = None
        check_target(self.path, overwrite)
        try:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            self.f = h5py.File(self.path, "w")
        except OSError as exc:
            raise OutputError(f"cannot create output file {self.path}: {_one_line(exc)}: choose another path "
                              f"with -o / output.path, or make its folder writable") from None
        self.f.attrs["status"] = "running"
        self.f.attrs["created"] = _dt.datetime.now(_dt.timezone.utc).isoformat()
        self._probes: dict[str, h5py.Dataset] = {}
        self._buffers: dict[str, list] = {}
        self.n_snapshots = 0

    # ---- metadata --------------------------------------------------------------------------------
    def write_header(self, experiment_json: str, version_info: dict, attrs: dict, static: dict):
        f = self.f
        f.attrs["experiment"] = experiment_json
        f.attrs["plugins"] = json.dumps(version_info)
        f.attrs["sphframe_version"] = version_info.get("sphframe", "")
        for k, v in attrs.items():
            f.attrs[k] = v
        g = f.create_group("particles")
        for k, v in static.items():
            g.create_dataset(k, data=v)
        f.create_group("snapshots")
        f.create_group("probes")
        f.create_group("meta")
        f.flush()

    def write_meta(self, key: str, values: dict):
        g = self.f["meta"].require_group(key)
        for k, v in values.items():
            g.attrs[k] = v

    # ---- data ------------------------------------------------------------------------------------
    def snapshot(self, step: int, time: float, fields: dict):
        g = self.f["snapshots"].create_group(f"{self.n_snapshots:06d}")
        g.attrs["time"] = time
        g.attrs["step"] = step
        for k, v in fields.items():
            g.create_dataset(k, data=v)
        self.n_snapshots += 1
        self.flush_probes()
        self.f.flush()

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

    def probe_row(self, name: str, time: float, row):
        self._buffers[name].append((time, *row))
        if len(self._buffers[name]) >= 256:
            self._flush_probe(name)

    def _flush_probe(self, name):
        rows = self._buffers[name]
        if not rows:
            return
        ds = self._probes[name]
        n = ds.shape[0]
        ds.resize(n + len(rows), axis=0)
        ds[n:] = np.asarray(rows, float)
        rows.clear()

    def flush_probes(self):
        for name in self._probes:
            self._flush_probe(name)

    def write_lost(self, rows):
        """The ``lost`` table: one row per removed fluid particle (time s, step, pid, x, y, z m) and
        the reason in ``lost_reason`` (stability.lost_particles: remove); empty when none was."""
        if "lost" in self.f:
            del self.f["lost"], self.f["lost_reason"]
        data = np.array([r[:6] for r in rows], float).reshape(-1, 6)
        ds = self.f.create_dataset("lost", data=data)
        ds.attrs["columns"] = json.dumps(["time", "step", "pid", "x", "y", "z"])
        ds.attrs["units"] = json.dumps(["s", "-", "-", "m", "m", "m"])
        self.f.create_dataset("lost_reason", data=[r[6] for r in rows], dtype=h5py.string_dtype())

    def close(self, status: str, message: str = "", **attrs):
        if self.f is None:
            return
        self.flush_probes()
        self.f.attrs["status"] = status
        self.f.attrs["message"] = message
        for k, v in attrs.items():
            self.f.attrs[k] = v
        self.f.close()
        self.f = None


def open_run(path):
    """Open a run file for reading, also while its run is still writing it.

    The writer holds HDF5's file lock; a reader then opens without locking and sees what the
    writer last flushed (after every snapshot, and every 256 rows of each probe), with the root
    attribute ``status`` still ``running``."""
    try:
        return h5py.File(path, "r")
    except OSError as exc:
        if "lock" not in str(exc):
            raise
        return h5py.File(path, "r", locking=False)


#: what h5py raises on a damaged file (bad B-tree, attribute or heap), besides OSError
_READ_ERRORS = (OSError, KeyError, ValueError, TypeError, RuntimeError)


@contextmanager
def reading(path, error: type[Exception] = OutputError):
    """``with reading(path, error) as f``: the run file open for reading (see :func:`open_run`).  A
    missing file, one that is not HDF5 and any h5py failure while the block reads it (a damaged
    file: OSError, KeyError, ValueError, RuntimeError) are raised as ``error`` with one line naming
    the file; ``error`` and OutputError raised in the block pass through."""
    path = Path(path)
    if not path.is_file():
        what = "is a folder" if path.is_dir() else "does not exist"
        raise error(f"run file {path} {what}")
    try:
        f = open_run(path)
    except _READ_ERRORS as exc:
        raise error(f"{path} is not a readable HDF5 run file ({_one_line(exc)})") from None
    try:
        with f:
            yield f
    except (error, OutputError):
        raise
    except _READ_ERRORS as exc:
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
