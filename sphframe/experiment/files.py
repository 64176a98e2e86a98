"""Experiment data before validation: experiment files read within the input limits (YAML with
duplicate keys refused, TOML, JSON), ``--set`` assignments applied to that data, and the top-level
fields that stand for a built-in equation term."""
from __future__ import annotations

import tomllib
from pathlib import Path
from typing import Any

import yaml

from sphframe.errors import ExperimentError
from sphframe.limits import MAX_FILE_BYTES

#: the top-level fields that stand for a built-in term: field -> (term type, its config field)
TERM_SHORTHANDS = {"density_diffusion": ("density_diffusion", "delta"), "xsph_epsilon": ("xsph", "epsilon")}


class _Loader(yaml.SafeLoader):
    """PyYAML's safe loader, except that a key given twice in one mapping is an error (PyYAML would
    silently keep the last one).  Keys merged in with ``<<: *anchor`` may still be overridden."""

    def construct_mapping(self, node, deep=False):
        if isinstance(node, yaml.MappingNode):
            seen: dict = {}
            for key_node, _ in node.value:
                if key_node.tag == "tag:yaml.org,2002:merge":
                    continue
                key = self.construct_object(key_node, deep=deep)
                line = key_node.start_mark.line + 1
                try:
                    first = seen.get(key)
                except TypeError:  # an unhashable key: the base class reports it
                    continue
                if first is not None:
                    where = f"line {line}" if first == line else f"lines {first} and {line}"
                    raise yaml.constructor.ConstructorError(None, None, f"key {key!r} is given twice "
                                                            f"({where}): keep one")
                seen[key] = line
        return super().construct_mapping(node, deep)


def _parse_message(exc, text: str = "") -> str:
    """One line: the problem and where (PyYAML's own text spans several lines)."""
    if isinstance(exc, yaml.reader.ReaderError):
        char = exc.character if isinstance(exc.character, int) else ord(exc.character)
        line = text[:exc.position].count("\n") + 1
        return f"unacceptable character #x{char:04x} on line {line}: {exc.reason}"
    if isinstance(exc, yaml.MarkedYAMLError) and exc.problem_mark is not None:
        mark = exc.problem_mark
        what = " ".join(filter(None, (exc.context, exc.problem)))
        return f"{what} (line {mark.line + 1}, column {mark.column + 1})"
    return " ".join(str(exc).split())


def load_yaml(text: str):
    """Parse YAML text with :class:`_Loader` (duplicate keys refused)."""
    return yaml.load(text, Loader=_Loader)  # noqa: S506 (a SafeLoader subclass)


def _read_text(path: Path) -> str:
    """The file's text: at most MAX_FILE_BYTES, UTF-8; every OSError becomes an ExperimentError."""
    try:
        with open(path, "rb") as f:
            raw = f.read(MAX_FILE_BYTES + 1)
    except OSError as exc:
        raise ExperimentError(f"cannot read experiment file {path}: {exc.strerror or exc}") from None
    if len(raw) > MAX_FILE_BYTES:
        raise ExperimentError(f"{path} is larger than {MAX_FILE_BYTES:,} bytes, the limit for an experiment "
                              f"file: is it the right file? (see 'Input limits' in docs/output.md)")
    try:
        return raw.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        line = raw[:exc.start].count(b"\n") + 1
        raise ExperimentError(f"{path}: not UTF-8 text (byte 0x{raw[exc.start]:02x} on line {line}): save "
                              f"the file as UTF-8") from None


def read_file(path: str | Path) -> dict:
    path = Path(path)
    if not path.exists():
        raise ExperimentError(f"experiment file {path} does not exist")
    if path.is_dir():
        raise ExperimentError(f"{path} is a folder, not an experiment file: give the .yaml or .toml file")
    suffix = path.suffix.lower()
    if suffix not in (".toml", ".yaml", ".yml", ".json"):
        raise ExperimentError(f"{path}: unknown experiment format {path.suffix!r}; use .yaml or .toml")
    text = _read_text(path)
    try:
        data = tomllib.loads(text) if suffix == ".toml" else load_yaml(text)
    except (yaml.YAMLError, tomllib.TOMLDecodeError) as exc:
        raise ExperimentError(f"{path}: cannot parse: {_parse_message(exc, text)}") from None
    except RecursionError:
        raise ExperimentError(f"{path}: cannot parse: lists or sections nested too deeply") from None
    if not isinstance(data, dict):
        raise ExperimentError(f"{path}: the top level must be a mapping of fields")
    return data


def apply_override(data: dict, assignment: str) -> None:
    """Apply one ``path.to.field=value`` override (value parsed as YAML; list items by index), or
    ``path.to.list+=value``: append value's items (a list) or value itself to that list (created
    if absent), e.g. ``terms+=[{type: kernel_correction}]`` keeps the experiment's own terms."""
    if "=" not in assignment:
        raise ExperimentError(f"--set {assignment!r}: expected path.to.field=value")
    path, raw = assignment.split("=", 1)
    append = path.endswith("+")
    path = path[:-1] if append else path
    try:
        value = load_yaml(raw)
    except (yaml.YAMLError, RecursionError) as exc:
        why = _parse_message(exc, raw) if isinstance(exc, yaml.YAMLError) else "nested too deeply"
        shown = raw if len(raw) <= 60 else raw[:57] + "..."
        raise ExperimentError(f"--set {path}: cannot parse value {shown!r}: {why}") from None
    keys = path.strip().split(".")
    node: Any = data
    for i, key in enumerate(keys):
        last = i == len(keys) - 1
        if isinstance(node, list):
            try:
                idx = int(key)
                node[idx]
            except (ValueError, IndexError):
                raise ExperimentError(f"--set {path}: {'.'.join(keys[:i]) or 'top'} is a list of "
                                      f"{len(node)} items; {key!r} is not a valid index") from None
            if last:
                node[idx] = _appended(node[idx], value, path) if append else value
            else:
                node = node[idx]
        elif isinstance(node, dict):
            if last:
                node[key] = _appended(node.get(key, []), value, path) if append else value
            else:
                node = node.setdefault(key, {})
        else:
            raise ExperimentError(f"--set {path}: {'.'.join(keys[:i])} is a value, not a section")


def _appended(current, value, path: str) -> list:
    if not isinstance(current, list):
        raise ExperimentError(f"--set {path}+=...: {path} is not a list; use {path}=value")
    return current + (value if isinstance(value, list) else [value])
