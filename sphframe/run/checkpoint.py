"""Checkpoints: the whole state of a run, from which it continues bit for bit.

``<stem>.ckpt.h5`` beside the run file ``<stem>.h5`` (written to ``.tmp``, fsynced and renamed over
the last one, so a kill at any moment leaves the previous checkpoint or the new one):

/            attrs: format, run_id (the run file's), experiment (JSON), file (the file the run
             wrote), n_snapshots and probe_rows (JSON: what the run file held at the checkpoint),
             scalars (JSON: the ``saved`` attributes of the model, the simulation and its callbacks:
             time, step_count, dt, evaluations, the lost table, the Verlet list's bookkeeping; the
             warnings table, wall time so far; the probe, snapshot and checkpoint schedules, the
             energy reference of the early warnings)
/state/      every per-particle array, in memory order (the order of the sums in the pair loop)
/rates/      every rates array (the lagged SPS stress ``tau`` is read before it is recomputed)
/sim/        the model's Verlet list: _nbr, _nnb, _pos_ref; the paddles' run-time state _paddle_state (AWAS)
/integrator/, /probes/<name>/, /pumps/<name>/ (a flume's return pump)
             the numpy arrays of the object's ``__dict__`` as datasets (numpy scalars as 0-d
             datasets), its int/float/bool/str/None attributes as JSON in attrs ``scalars``

The cell arrays are not saved: every use of them starts by binning the particles again.
"""
from __future__ import annotations

import json
import os
from dataclasses import fields
from pathlib import Path

import h5py
import numpy as np

from sphframe.experiment.reference import without_references
from sphframe.run.output import DiskFull, OutputError, damage, free_bytes, is_locked

FORMAT = 1
#: model attributes a checkpoint holds besides the particle and rates arrays (group /sim/)
MODEL_ARRAYS = ("_nbr", "_nnb", "_pos_ref", "_paddle_state")  # _paddle_state: paddles' run-time state
#: experiment fields a resume may change
IGNORED = (("output", "path"), ("output", "overwrite"), ("checkpoint",), ("preset",))  # a preset is its resolved fields


class ResumeError(OutputError):
    """This output file cannot be resumed; the message says why."""


def checkpoint_path(output) -> Path:
    output = Path(output)
    return output.with_name(output.stem + ".ckpt.h5")


# ---- generic object state ------------------------------------------------------------------------
def _object_state(obj) -> tuple[dict, dict]:
    """(arrays, JSON-able scalars) of an object's attributes: numpy arrays (numpy scalars as 0-d
    arrays) and int/float/bool/str/None values; anything else (configs, compiled functions) is left
    to the object's constructor and ``setup``."""
    arrays, scalars = {}, {}
    for name, value in vars(obj).items():
        if isinstance(value, np.generic):
            value = np.asarray(value)
        if isinstance(value, np.ndarray):
            if value.dtype.kind in "biuf":
                arrays[name] = value
        elif value is None or isinstance(value, (bool, int, float, str)):
            scalars[name] = value
    return arrays, scalars


def _restore_object(obj, group):
    for name, ds in group.items():
        data = ds[()]
        current = getattr(obj, name, None)
        if ds.ndim == 0:
            setattr(obj, name, data)  # a numpy scalar of the saved type
        elif isinstance(current, np.ndarray) and current.shape == data.shape and current.dtype == data.dtype:
            current[...] = data  # in place: other references to the array stay valid
        else:
            setattr(obj, name, data)
    for name, value in json.loads(group.attrs["scalars"]).items():
        setattr(obj, name, value)


def _write_group(group, arrays: dict, scalars: dict | None = None):
    for name, value in arrays.items():
        group.create_dataset(name, data=value)
    if scalars is not None:
        group.attrs["scalars"] = json.dumps(scalars)


# ---- the scalars: what the model, the simulation and its callbacks name in ``saved`` --------------
def _scalar_owners(sim) -> list:
    return [sim.model, sim, *sim.active_callbacks]


def saved_scalars(sim) -> dict:
    """{name: value} of every owner's ``saved`` attributes (a name saved twice is a programming error)."""
    scalars = {}
    for owner in _scalar_owners(sim):
        for name in owner.saved:
            if name in scalars:
                raise ValueError(f"{type(owner).__name__}.saved: {name!r} is already saved by another part of the run")
            scalars[name] = getattr(owner, name)
    return scalars


def restore_scalars(sim, scalars: dict, path):
    """Set every owner's ``saved`` attributes from the checkpoint's ``scalars`` (ones no owner names,
    a callback the resumed run does not have, are left)."""
    for owner in _scalar_owners(sim):
        for name in owner.saved:
            if name not in scalars:
                raise ResumeError(f"{path}: the checkpoint holds no {name!r} of {type(owner).__name__}: resume "
                                  f"with the callbacks the run had")
            setattr(owner, name, scalars[name])
    sim.model.lost = [tuple(row) for row in sim.model.lost]
    sim.warnings = [tuple(row) for row in sim.warnings]


# ---- save and load -------------------------------------------------------------------------------
def save(sim, path, writer) -> Path:
    """Write the checkpoint of the simulation ``sim`` (at a step boundary, while it runs) atomically
    to ``path``; ``writer`` is its open output (flushed first, so the file holds every row the
    checkpoint counts)."""
    path = Path(path)
    writer.flush()
    s = sim.state
    groups = {
        "state": ({name: getattr(s, name) for name in s.PER_PARTICLE}, None),
        "rates": ({f.name: getattr(sim.rates, f.name) for f in fields(sim.rates)}, None),
        "sim": ({name: getattr(sim.model, name) for name in MODEL_ARRAYS}, None),
        "integrator": _object_state(sim.integrator),
    }
    for p in sim.probes:
        groups[f"probes/{p.name}"] = _object_state(p)
    for p in sim.pumps:
        groups[f"pumps/{p.name}"] = _object_state(p)
    nbytes = sum(a.nbytes for arrays, _ in groups.values() for a in arrays.values())
    need = nbytes + 256 * 1024 + 4 * len(sim.exp.model_dump_json())
    free = free_bytes(path)
    if free < need:
        raise DiskFull(f"disk full: the checkpoint needs {need / 1e6:.3g} MB, {max(free, 0) / 1e6:.3g} MB "
                       f"left for {path}")
    scalars = saved_scalars(sim)
    tmp = path.with_name(path.name + ".tmp")
    try:
        with h5py.File(tmp, "w") as f:
            f.attrs.update(format=FORMAT, run_id=writer.run_id, experiment=sim.exp.model_dump_json(),
                           file=str(writer.writing_to), n_snapshots=writer.n_snapshots,
                           probe_rows=json.dumps(writer.probe_rows()), scalars=json.dumps(scalars),
                           time=sim.time, steps=sim.step_count)
            for name, (arrays, obj_scalars) in groups.items():
                _write_group(f.create_group(name), arrays, obj_scalars)
        fd = os.open(tmp, os.O_RDONLY)
        try:
            os.fsync(fd)
        finally:
            os.close(fd)
        os.replace(tmp, path)
        dfd = os.open(path.parent, os.O_RDONLY)
        try:
            os.fsync(dfd)
        finally:
            os.close(dfd)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    return path


def load(sim, path) -> dict:
    """Restore the simulation ``sim`` (built from the same experiment, its run's callbacks composed,
    not yet started) from the checkpoint ``path``;
    returns what the run file held then: {run_id, n_snapshots, probe_rows}."""
    with h5py.File(path, "r") as f:
        if int(f.attrs.get("format", -1)) != FORMAT:
            raise ResumeError(f"{path}: checkpoint format {f.attrs.get('format')} is not {FORMAT} "
                              f"(written by another sphframe version)")
        s = sim.state
        for name in s.PER_PARTICLE:
            data = f["state"][name][()]
            if data.shape != getattr(s, name).shape:
                raise ResumeError(f"{path}: {name} has shape {data.shape}, the run has {getattr(s, name).shape}")
            getattr(s, name)[...] = data
        for fld in fields(sim.rates):
            getattr(sim.rates, fld.name)[...] = f["rates"][fld.name][()]
        for name in MODEL_ARRAYS:
            if name in f["sim"]:  # a checkpoint from before paddles had run-time state has none
                setattr(sim.model, name, np.ascontiguousarray(f["sim"][name][()]))
        restore_scalars(sim, json.loads(f.attrs["scalars"]), path)
        _restore_object(sim.integrator, f["integrator"])
        saved = set(f["probes"]) if "probes" in f else set()
        names = {p.name for p in sim.probes}
        if saved != names:
            raise ResumeError(f"{path}: the checkpoint has the probes {sorted(saved)}, the run {sorted(names)} "
                              f"(pass the same user-code probes)")
        for p in sim.probes:
            _restore_object(p, f["probes"][p.name])
        for p in sim.pumps:  # the experiment is the checkpoint's, so its pumps are too
            _restore_object(p, f["pumps"][p.name])
        return {"run_id": str(f.attrs["run_id"]), "n_snapshots": int(f.attrs["n_snapshots"]),
                "probe_rows": json.loads(f.attrs["probe_rows"])}


# ---- may this file be resumed? ---------------------------------------------------------------------
def experiment_changes(stored, current) -> list[str]:
    """Dotted paths of the fields in which two experiments (JSON text or dicts) differ, the output
    path, the overwrite flag and the checkpoint section left out."""
    a = json.loads(stored) if isinstance(stored, str) else stored
    b = json.loads(current) if isinstance(current, str) else current
    for exp in (a, b):
        without_references(exp)  # a probe's published value to compare with is not part of the run
        for keys in IGNORED:
            node = exp
            for k in keys[:-1]:
                node = node.get(k) or {}
            if isinstance(node, dict):
                node.pop(keys[-1], None)
    return _diff(a, b, "")


def _diff(a, b, path: str) -> list[str]:
    if isinstance(a, dict) and isinstance(b, dict):
        out = []
        for k in list(a) + [k for k in b if k not in a]:
            p = f"{path}.{k}" if path else str(k)
            out += [p] if (k not in a or k not in b) else _diff(a[k], b[k], p)
        return out
    if isinstance(a, list) and isinstance(b, list) and len(a) == len(b):
        return [d for i, (u, v) in enumerate(zip(a, b)) for d in _diff(u, v, f"{path}.{i}")]
    return [] if a == b else [path or "(the whole experiment)"]


def check_resume(exp, output) -> Path:
    """The checkpoint from which the run of ``output`` continues with experiment ``exp``; raises
    :class:`ResumeError` (one line) when it cannot: no such file, completed, another experiment,
    no checkpoint, a checkpoint of another run, a file another run is writing."""
    output = Path(output)
    ckpt = checkpoint_path(output)
    if not output.exists():
        raise ResumeError(f"--resume: {output} does not exist: nothing to resume (run without --resume)")
    try:
        f = h5py.File(output, "r")
    except OSError as exc:
        if is_locked(exc):
            raise ResumeError(f"--resume: {output} is being written by another run (it holds the file's "
                              f"lock)") from None
        raise ResumeError(f"--resume: {damage(output, exc)}") from None
    with f:
        status = str(f.attrs.get("status", ""))
        stored = f.attrs.get("experiment")
        run_id = str(f.attrs.get("run_id", ""))
    if status == "completed":
        raise ResumeError(f"--resume: {output} is a completed run: nothing to resume")
    if stored is None:
        raise ResumeError(f"--resume: {output} has no stored experiment (not a sphframe run file?)")
    changes = experiment_changes(stored, exp.model_dump_json())
    if changes:
        raise ResumeError(f"--resume refused: the experiment differs from the one {output} was run with in "
                          f"{', '.join(changes)}: resume with the same file and --set options, or start a "
                          f"new run (another -o)")
    if not ckpt.exists():
        raise ResumeError(f"--resume: no checkpoint {ckpt} (the run had no `checkpoint:` section, or stopped "
                          f"before its first one): start it again with --overwrite")
    with h5py.File(ckpt, "r") as c:
        ck_id, ck_file = str(c.attrs.get("run_id", "")), str(c.attrs.get("file", ""))
    if ck_id != run_id:
        hint = (f": it is that of {ck_file}, the file of a killed --overwrite run; move that file over "
                f"{output} to resume it" if ck_file and Path(ck_file).exists() else "")
        raise ResumeError(f"--resume: checkpoint {ckpt} belongs to another run than {output}{hint}")
    return ckpt
