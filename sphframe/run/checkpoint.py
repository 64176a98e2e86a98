"""Checkpoints: the whole state of a run, from which it continues bit for bit.

``<stem>.ckpt.h5`` beside the run file ``<stem>.h5`` (written to ``.tmp``, fsynced and renamed over
the last one, so a kill at any moment leaves the previous checkpoint or the new one):

/            attrs: format, run_id (the run file's), experiment (JSON), file (the file the run
             wrote), n_snapshots and probe_rows (JSON: what the run file held at the checkpoint),
             last_snapshot (JSON [step, time] of the last snapshot counted, or null), probe_last
             (JSON {probe: time of its last row counted}), digests (JSON, below),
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

Digests (format 2): the root attribute ``digests`` holds, for every dataset, its dtype, shape and the
SHA-256 of its bytes, and the SHA-256 of every other attribute of the file (root, groups,
datasets).  :func:`read_checkpoint` verifies all of them before anything is restored: flipped bytes,
an array of another dtype or shape, a missing or extra dataset, a damaged attribute, a truncated or
empty file each give one line (:class:`CheckpointDamaged`) saying to delete the checkpoint and rerun,
or to restore it.  A checkpoint of format 1 (no digests) is refused, as one that cannot be checked.

The run file names the checkpoint that belongs to it: ``checkpoint_pending`` (the step of a checkpoint
being written, set before it is renamed into place) and ``checkpoint_step`` (set once it is); a resume
needs the checkpoint's step to be one of them, its run id to be the file's, and the file to hold the
snapshots and probe rows the checkpoint counts, ending where they ended then (:func:`check_resume`).
"""
from __future__ import annotations

import hashlib
import json
import os
import stat
from dataclasses import fields
from pathlib import Path

import h5py
import numpy as np

from sphframe.experiment.reference import without_references
from sphframe.run.output import READ_ERRORS, DiskFull, OutputError, damage, free_bytes, is_locked

FORMAT = 2  #: 2: digests of every dataset and attribute (1: none)
#: model attributes a checkpoint holds besides the particle and rates arrays (group /sim/)
MODEL_ARRAYS = ("_nbr", "_nnb", "_pos_ref", "_paddle_state")  # _paddle_state: paddles' run-time state
#: experiment fields a resume may change
IGNORED = (("output", "path"), ("output", "overwrite"), ("checkpoint",), ("preset",))  # a preset is its resolved fields


class ResumeError(OutputError):
    """This output file cannot be resumed; the message says why."""


class CheckpointDamaged(ResumeError):
    """The checkpoint is not what was written (a digest does not match, a part is missing, the file
    is truncated or not HDF5); the message says what and what to do."""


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


def _restore_object(obj, arrays: dict, scalars: dict):
    """Set ``obj``'s attributes from a checkpoint group's datasets (``arrays``) and scalars."""
    for name, data in arrays.items():
        current = getattr(obj, name, None)
        if np.ndim(data) == 0:
            setattr(obj, name, data)  # a numpy scalar of the saved type
        elif isinstance(current, np.ndarray) and current.shape == data.shape and current.dtype == data.dtype:
            current[...] = data  # in place: other references to the array stay valid
        else:
            setattr(obj, name, data)
    for name, value in scalars.items():
        setattr(obj, name, value)


def _write_group(group, arrays: dict, scalars: dict | None = None):
    for name, value in arrays.items():
        group.create_dataset(name, data=value)
    if scalars is not None:
        group.attrs["scalars"] = json.dumps(scalars)


# ---- digests ---------------------------------------------------------------------------------------
def array_digest(value) -> list:
    """[dtype, shape, SHA-256 of the bytes] of an array (or numpy scalar), as a checkpoint records it."""
    a = np.ascontiguousarray(value)
    return [a.dtype.str, list(a.shape), hashlib.sha256(a.tobytes()).hexdigest()]


def _plain(value):
    """An attribute's value as JSON can hold it (numpy scalars and arrays as numbers and lists)."""
    if isinstance(value, bytes):
        return value.decode("utf-8", "surrogateescape")
    if isinstance(value, (np.generic, np.ndarray)):
        return value.tolist()
    return value


def attributes_digest(f) -> str:
    """SHA-256 of every attribute in the open file ``f`` (root, groups, datasets; the root's
    ``digests`` left out), by object path and name."""
    items = []

    def add(path, obj):
        for name in sorted(obj.attrs):
            if not (path == "/" and name == "digests"):
                items.append([path, name, _plain(obj.attrs[name])])

    add("/", f)
    f.visititems(lambda name, obj: add(name, obj))
    items.sort(key=lambda item: (item[0], item[1]))
    return hashlib.sha256(json.dumps(items, default=str).encode("utf-8", "surrogateescape")).hexdigest()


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
def file_moment(f, n_snapshots: int, probe_rows: dict) -> dict:
    """Where the first ``n_snapshots`` snapshots and ``probe_rows[name]`` rows of each probe of the run
    file ``f`` end: ``last_snapshot`` [step, time] (None without one) and ``probe_last`` {probe: time of
    its last row, None without rows}.  A checkpoint records it; a resume compares the file's."""
    last = None
    if n_snapshots:
        g = f["snapshots"][f"{n_snapshots - 1:06d}"]
        last = [int(g.attrs["step"]), float(g.attrs["time"])]
    probes = {name: float(f["probes"][name][rows - 1, 0]) if rows else None for name, rows in probe_rows.items()}
    return {"last_snapshot": last, "probe_last": probes}


def save(sim, path, writer) -> Path:
    """Write the checkpoint of the simulation ``sim`` (at a step boundary, while it runs) atomically
    to ``path``; ``writer`` is its open output (flushed first, so the file holds every row the
    checkpoint counts; it is told the checkpoint's step before and after the rename)."""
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
    rows = writer.probe_rows()
    moment = file_moment(writer.f, writer.n_snapshots, rows)
    tmp = path.with_name(path.name + ".tmp")
    try:
        with h5py.File(tmp, "w") as f:
            f.attrs.update(format=FORMAT, run_id=writer.run_id, experiment=sim.exp.model_dump_json(),
                           file=str(writer.writing_to), n_snapshots=writer.n_snapshots,
                           probe_rows=json.dumps(rows), last_snapshot=json.dumps(moment["last_snapshot"]),
                           probe_last=json.dumps(moment["probe_last"]), scalars=json.dumps(scalars),
                           time=sim.time, steps=sim.step_count)
            datasets = {}
            for name, (arrays, obj_scalars) in groups.items():
                _write_group(f.create_group(name), arrays, obj_scalars)
                datasets.update({f"{name}/{k}": array_digest(v) for k, v in arrays.items()})
            f.attrs["digests"] = json.dumps({"datasets": datasets, "attributes": attributes_digest(f)})
        fd = os.open(tmp, os.O_RDONLY)
        try:
            os.fsync(fd)
        finally:
            os.close(fd)
        writer.mark_checkpoint(sim.step_count, done=False)
        os.replace(tmp, path)
        dfd = os.open(path.parent, os.O_RDONLY)
        try:
            os.fsync(dfd)
        finally:
            os.close(dfd)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    writer.mark_checkpoint(sim.step_count, done=True)
    return path


class Stored:
    """A checkpoint's contents, verified against its digests (:func:`read_checkpoint`): ``attrs``
    (the root attributes, JSON ones decoded), ``arrays`` {"group/name": data}, ``scalars`` {group:
    its JSON scalars}, ``groups`` (every group's path)."""

    JSON_ATTRS = ("probe_rows", "last_snapshot", "probe_last", "scalars")

    def __init__(self, path: Path, f):
        self.path = path
        self.arrays: dict = {}
        self.groups: set[str] = set()

        def visit(name, obj):
            if isinstance(obj, h5py.Dataset):
                self.arrays[name] = obj[()]
            else:
                self.groups.add(name)

        f.visititems(visit)
        self.attrs = {k: _plain(f.attrs[k]) for k in f.attrs}
        for k in self.JSON_ATTRS:
            self.attrs[k] = json.loads(self.attrs[k])
        self.scalars = {g: json.loads(_plain(f[g].attrs["scalars"])) for g in self.groups if "scalars" in f[g].attrs}

    def group(self, name: str) -> dict:
        """{dataset name: data} of the datasets directly in group ``name``."""
        head = name + "/"
        return {k[len(head):]: v for k, v in self.arrays.items() if k.startswith(head) and "/" not in k[len(head):]}

    def children(self, name: str) -> set[str]:
        head = name + "/"
        return {g[len(head):] for g in self.groups if g.startswith(head) and "/" not in g[len(head):]}


def damaged(path, what: str) -> CheckpointDamaged:
    return CheckpointDamaged(f"checkpoint {path} is damaged ({what}): delete it and run again without --resume "
                             f"(--overwrite), or restore it from a backup")


def read_checkpoint(path) -> Stored:
    """The checkpoint at ``path``, every dataset and attribute verified against its digests; raises
    :class:`CheckpointDamaged` (one line: what is damaged, what to do) or :class:`ResumeError` (an
    old format, a file another process holds)."""
    path = Path(path)
    try:
        st = os.stat(path)
    except OSError as exc:
        raise ResumeError(f"--resume: cannot read checkpoint {path}: {exc.strerror or exc}") from None
    if not stat.S_ISREG(st.st_mode):
        raise damaged(path, "a folder, not a file" if stat.S_ISDIR(st.st_mode) else "not a regular file")
    if st.st_size == 0:
        raise damaged(path, "empty")
    try:
        f = h5py.File(path, "r")
    except OSError as exc:
        if is_locked(exc):
            raise ResumeError(f"--resume: checkpoint {path} is held open by another process: wait for it") from None
        raise damaged(path, "not a readable HDF5 file: truncated or overwritten") from None
    except READ_ERRORS as exc:
        raise damaged(path, f"not a readable HDF5 file: {type(exc).__name__}") from None
    try:
        with f:
            return _verified(path, f)
    except ResumeError:
        raise
    except READ_ERRORS as exc:  # h5py on a damaged B-tree, heap or attribute; JSON that does not parse
        raise damaged(path, f"unreadable: {type(exc).__name__}") from None


def _verified(path: Path, f) -> Stored:
    fmt = _plain(f.attrs.get("format"))
    if fmt == 1:
        raise ResumeError(f"--resume: checkpoint {path} has format 1, written by an older sphframe without digests, "
                          f"so it cannot be checked: run again without --resume (--overwrite)")
    if fmt != FORMAT:
        raise damaged(path, f"format {fmt!r}, not {FORMAT}: if a newer sphframe wrote it, resume with that one")
    if "digests" not in f.attrs:
        raise damaged(path, "no digests")
    digests = json.loads(_plain(f.attrs["digests"]))
    if (not isinstance(digests, dict) or not isinstance(digests.get("datasets"), dict)
            or not isinstance(digests.get("attributes"), str)):
        raise damaged(path, "its digests attribute is malformed")
    if attributes_digest(f) != digests["attributes"]:
        raise damaged(path, "its attributes do not match their SHA-256 digest")
    stored = Stored(path, f)
    expected = digests["datasets"]
    missing = sorted(set(expected) - set(stored.arrays))
    if missing:
        raise damaged(path, f"{missing[0]} is missing")
    extra = sorted(set(stored.arrays) - set(expected))
    if extra:
        raise damaged(path, f"{extra[0]} was not written with it")
    for name, want in expected.items():
        got = array_digest(stored.arrays[name])
        if not (isinstance(want, list) and len(want) == 3):
            raise damaged(path, f"the digest of {name} is malformed")
        if got[0] != want[0]:
            raise damaged(path, f"{name} has dtype {got[0]}, {want[0]} was written")
        if got[1] != want[1]:
            raise damaged(path, f"{name} has shape {tuple(got[1])}, {tuple(want[1])} was written")
        if got[2] != want[2]:
            raise damaged(path, f"the bytes of {name} do not match their SHA-256 digest")
    return stored


def load(sim, source) -> dict:
    """Restore the simulation ``sim`` (built from the same experiment, its run's callbacks composed,
    not yet started) from a checkpoint (its path, or what :func:`read_checkpoint` read of it);
    returns what the run file held then: {run_id, n_snapshots, probe_rows}."""
    stored = source if isinstance(source, Stored) else read_checkpoint(source)
    path = stored.path
    s = sim.state
    state = stored.group("state")
    for name in s.PER_PARTICLE:
        data, current = state.get(name), getattr(s, name)
        if data is None:
            raise ResumeError(f"{path}: the checkpoint holds no state array {name!r} (written by another "
                              f"sphframe version): run again without --resume (--overwrite)")
        if data.shape != current.shape or data.dtype != current.dtype:
            raise ResumeError(f"{path}: {name} is {data.dtype}{data.shape}, the run has {current.dtype}"
                              f"{current.shape}: the checkpoint is not of this experiment")
        current[...] = data
    rates = stored.group("rates")
    for fld in fields(sim.rates):
        current = getattr(sim.rates, fld.name)
        data = rates.get(fld.name)
        if data is None or data.shape != current.shape:
            raise ResumeError(f"{path}: the checkpoint's rates {fld.name!r} do not fit the run: it is not of "
                              f"this experiment")
        current[...] = data
    model_arrays = stored.group("sim")
    for name in MODEL_ARRAYS:
        if name in model_arrays:  # a checkpoint from before paddles had run-time state has none
            setattr(sim.model, name, np.ascontiguousarray(model_arrays[name]))
    restore_scalars(sim, stored.attrs["scalars"], path)
    _restore_object(sim.integrator, stored.group("integrator"), stored.scalars.get("integrator", {}))
    saved = stored.children("probes")
    names = {p.name for p in sim.probes}
    if saved != names:
        raise ResumeError(f"{path}: the checkpoint has the probes {sorted(saved)}, the run {sorted(names)} "
                          f"(pass the same user-code probes)")
    for p in sim.probes:
        _restore_object(p, stored.group(f"probes/{p.name}"), stored.scalars.get(f"probes/{p.name}", {}))
    for p in sim.pumps:  # the experiment is the checkpoint's, so its pumps are too
        _restore_object(p, stored.group(f"pumps/{p.name}"), stored.scalars.get(f"pumps/{p.name}", {}))
    return {"run_id": str(stored.attrs["run_id"]), "n_snapshots": int(stored.attrs["n_snapshots"]),
            "probe_rows": stored.attrs["probe_rows"]}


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
    :class:`ResumeError` (one line) when it cannot (:func:`verified_resume`)."""
    return verified_resume(exp, output).path


def verified_resume(exp, output) -> Stored:
    """The verified checkpoint (:func:`read_checkpoint`) from which the run of ``output`` continues
    with experiment ``exp``; raises :class:`ResumeError` (one line) when it cannot: no such file,
    completed, another experiment, no checkpoint, a damaged one, a checkpoint of another run or of
    another moment than the file (:func:`_check_pair`), a file another run is writing."""
    output = Path(output)
    ckpt = checkpoint_path(output)
    try:
        if not output.exists():
            raise ResumeError(f"--resume: {output} does not exist: nothing to resume (run without --resume)")
    except OSError as exc:  # a name too long for the file system, a loop of links, ...
        raise ResumeError(f"--resume: cannot read run file {output}: {exc.strerror or exc}: give the run's "
                          f"file with -o") from None
    try:
        f = h5py.File(output, "r")
    except OSError as exc:
        if is_locked(exc):
            raise ResumeError(f"--resume: {output} is being written by another run (it holds the file's "
                              f"lock)") from None
        raise ResumeError(f"--resume: {damage(output, exc)}") from None
    except READ_ERRORS as exc:
        raise ResumeError(f"--resume: {output} is not a readable HDF5 run file ({type(exc).__name__}): "
                          f"restore it, or run again without --resume (--overwrite)") from None
    try:
        with f:
            return _check_file(exp, output, ckpt, f)
    except ResumeError:
        raise
    except READ_ERRORS as exc:
        raise ResumeError(f"--resume: run file {output} is damaged ({type(exc).__name__} reading it): restore it, "
                          f"or run again without --resume (--overwrite)") from None


def _check_file(exp, output: Path, ckpt: Path, f) -> Stored:
    status = str(_plain(f.attrs.get("status", "")))
    stored = f.attrs.get("experiment")
    if status == "completed":
        raise ResumeError(f"--resume: {output} is a completed run: nothing to resume")
    if stored is None:
        raise ResumeError(f"--resume: {output} has no stored experiment (not a sphframe run file?)")
    changes = experiment_changes(_plain(stored), exp.model_dump_json())
    if changes:
        raise ResumeError(f"--resume refused: the experiment differs from the one {output} was run with in "
                          f"{', '.join(changes)}: resume with the same file and --set options, or start a "
                          f"new run (another -o)")
    if not ckpt.exists() and not ckpt.is_symlink():
        raise ResumeError(f"--resume: no checkpoint {ckpt} (the run had no `checkpoint:` section, or stopped "
                          f"before its first one): start it again with --overwrite")
    c = read_checkpoint(ckpt)
    if str(c.attrs.get("run_id", "")) != str(_plain(f.attrs.get("run_id", ""))):
        ck_file = str(c.attrs.get("file", ""))
        overwrite_of = Path(ck_file).name.startswith(output.name + ".tmp-")
        hint = (f": it is that of {ck_file}, the file of a killed --overwrite run; move that file over "
                f"{output} to resume it" if overwrite_of and Path(ck_file).exists() else
                f": restore the run file or the checkpoint that goes with the other, or run again without "
                f"--resume (--overwrite)")
        raise ResumeError(f"--resume: checkpoint {ckpt} belongs to another run than {output}{hint}")
    _check_pair(output, ckpt, f, c)
    return c


def _check_pair(output: Path, ckpt: Path, f, c: Stored) -> None:
    """The run file ``f`` and the checkpoint ``c`` of one run are of the same moment: the file names
    the checkpoint's step (``checkpoint_step``, or ``checkpoint_pending`` when the run was killed while
    renaming it), holds the snapshots and probe rows the checkpoint counts, and they end where they
    ended when it was written."""
    step = int(c.attrs["steps"])
    marks = [int(_plain(f.attrs[k])) for k in ("checkpoint_step", "checkpoint_pending") if k in f.attrs]
    fix_file = (f"restore the run file that was written with the checkpoint, or run again without --resume "
                f"(--overwrite)")
    if step not in marks and (not marks or step > max(marks)):
        named = f"names the checkpoint of step {max(marks)}" if marks else "names no checkpoint"
        raise ResumeError(f"--resume: run file {output} is older than its checkpoint {ckpt} (the file {named}, "
                          f"the checkpoint is of step {step}): {fix_file}")
    if step not in marks:
        raise ResumeError(f"--resume: checkpoint {ckpt} is older than run file {output} (the checkpoint is of "
                          f"step {step}, the file went on to the checkpoint of step {max(marks)}): restore the "
                          f"checkpoint written last with the file, or run again without --resume (--overwrite)")
    n_snapshots, rows = int(c.attrs["n_snapshots"]), c.attrs["probe_rows"]
    snaps = f["snapshots"] if "snapshots" in f else {}
    have = sum(f"{k:06d}" in snaps for k in range(n_snapshots))
    if have < n_snapshots:
        raise ResumeError(f"--resume: run file {output} is older than its checkpoint {ckpt} (it holds {have} of "
                          f"the {n_snapshots} snapshots the checkpoint counts): {fix_file}")
    probes = f["probes"] if "probes" in f else {}
    for name, n in rows.items():
        held = probes[name].shape[0] if name in probes else 0
        if held < n:
            raise ResumeError(f"--resume: run file {output} is older than its checkpoint {ckpt} (probe {name} "
                              f"holds {held} of the {n} rows the checkpoint counts): {fix_file}")
    now = file_moment(f, n_snapshots, rows)
    if now != {"last_snapshot": c.attrs["last_snapshot"], "probe_last": c.attrs["probe_last"]}:
        raise ResumeError(f"--resume: run file {output} and checkpoint {ckpt} do not hold the same run up to the "
                          f"checkpoint (its last snapshot or probe rows differ): restore the pair, or run again "
                          f"without --resume (--overwrite)")
