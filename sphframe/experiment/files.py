"""Experiment data before validation: experiment files read within the input limits (YAML with
duplicate keys refused, TOML, JSON), ``--set`` assignments applied to that data, and the top-level
fields that stand for a built-in equation term.

Every YAML text (a file, a ``--set``, ``--grid`` or ``--metric`` value) is parsed in two stages:
PyYAML composes a node graph (an alias is the same node as its anchor, so the graph is as small as
the text), :func:`_check_graph` counts the values and the depth the aliases expand to, and only
then are Python objects built.  An alias bomb is refused in milliseconds, before it exists."""
from __future__ import annotations

import os
import re
import stat
import tomllib
from pathlib import Path
from typing import Any

import yaml

from sphframe.errors import ExperimentError
from sphframe.limits import MAX_FILE_BYTES, MAX_INT_DIGITS, MAX_NESTING, MAX_VALUES

#: the top-level fields that stand for a built-in term: field -> (term type, its config field)
TERM_SHORTHANDS = {"density_diffusion": ("density_diffusion", "delta"), "xsph_epsilon": ("xsph", "epsilon")}

_INT_TAG = "tag:yaml.org,2002:int"
_LIMITS = "see 'Input limits' in docs/output.md"


def _dotted(path) -> str:
    return ".".join(str(p) for p in path if p is not None)


class _Limits:
    """PyYAML's safe loading (see :func:`load_yaml`), except that a key given twice in one mapping
    is an error (PyYAML would silently keep the last one), and that the input limits hold: nesting at
    most MAX_NESTING levels (checked while composing), integers of at most MAX_INT_DIGITS digits, and
    at most MAX_VALUES values with the aliases expanded (checked on the node graph before
    construction).  Keys merged in with ``<<: *anchor`` may still be overridden."""

    def __init__(self, stream):
        super().__init__(stream)
        self._path: list = []  # the keys and indices down to the node being composed
        self._nodes = 0  # the nodes composed so far (aliases not expanded)

    def compose_node(self, parent, index):
        if isinstance(parent, yaml.SequenceNode):
            part = index
        elif isinstance(parent, yaml.MappingNode):
            part = index.value if isinstance(index, yaml.ScalarNode) else "(a key)"
        else:
            part = None
        self._path.append(part)
        self._nodes += 1
        try:
            if self._nodes > MAX_VALUES:  # refused as soon as it is passed, not at the end of the file
                raise yaml.composer.ComposerError(
                    None, None, f"{_dotted(self._path[:2]) or 'the file'} holds more than {MAX_VALUES:,} values; "
                    f"at most {MAX_VALUES:,} are allowed ({_LIMITS})", self.peek_event().start_mark)
            if len(self._path) > MAX_NESTING + 1:
                where = _dotted(self._path[:2]) or "the top level"
                raise yaml.composer.ComposerError(
                    None, None, f"{where}: lists or sections nested too deeply (more than {MAX_NESTING} levels; "
                    f"{_LIMITS})", self.peek_event().start_mark)
            node = super().compose_node(parent, index)
            if isinstance(node, yaml.ScalarNode) and node.tag == _INT_TAG:
                digits = len(node.value.replace("_", "").lstrip("+-"))
                if digits > MAX_INT_DIGITS:
                    where = _dotted(self._path) or "the value"
                    raise yaml.composer.ComposerError(
                        None, None, f"{where}: an integer of {digits:,} digits; at most {MAX_INT_DIGITS} are "
                        f"allowed", node.start_mark)
            return node
        finally:
            self._path.pop()

    def get_single_data(self):
        node = self.get_single_node()
        if node is None:
            return None
        _check_graph(node)
        return self.construct_document(node)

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


class _Loader(_Limits, yaml.SafeLoader):
    """The limits on PyYAML's pure-Python safe loader."""


try:  # libyaml scans and parses in C (7 times faster); the composer stays PyYAML's own, with the limits
    from yaml.cyaml import CParser as _CParser

    class _FastLoader(_Limits, yaml.composer.Composer, _CParser, yaml.constructor.SafeConstructor,
                      yaml.resolver.Resolver):
        """The limits on libyaml's parser (text that is valid UTF-8 only: libyaml encodes it)."""

        def __init__(self, stream):
            self._path = []  # the keys and indices down to the node being composed
            self._nodes = 0  # the nodes composed so far (aliases not expanded)
            _CParser.__init__(self, stream)
            yaml.composer.Composer.__init__(self)
            yaml.constructor.SafeConstructor.__init__(self)
            yaml.resolver.Resolver.__init__(self)
except ImportError:  # PyYAML built without libyaml
    _FastLoader = _Loader


def _children(node) -> list:
    if isinstance(node, yaml.SequenceNode):
        return node.value
    if isinstance(node, yaml.MappingNode):
        return [n for pair in node.value for n in pair]
    return []


def _check_graph(root) -> None:
    """Refuse (ComposerError) a node graph whose aliases make it cyclic, or which, with its aliases
    expanded, holds more than MAX_VALUES values or nests deeper than MAX_NESTING levels.  Sizes are
    counted once per distinct node (an alias is its anchor's node), so the check takes time in
    proportion to the text, however far the aliases would expand."""
    size: dict[int, int] = {}
    height: dict[int, int] = {}
    active: set[int] = set()
    stack = [(root, False)]
    while stack:
        node, done = stack.pop()
        k = id(node)
        if done:
            kids = _children(node)
            size[k] = min(MAX_VALUES + 1, 1 + sum(size[id(c)] for c in kids))
            height[k] = 1 + max((height[id(c)] for c in kids), default=0)
            active.discard(k)
            continue
        if k in size:
            continue
        if k in active:
            raise yaml.composer.ComposerError(None, None, "an alias refers to a list or mapping that contains "
                                              "it (a structure without end): remove that alias",
                                              node.start_mark)
        active.add(k)
        stack.append((node, True))
        stack.extend((c, False) for c in _children(node))
    big, deep = size[id(root)] > MAX_VALUES, height[id(root)] > MAX_NESTING + 1
    if not (big or deep):
        return
    # name the top-level field that passes the limit, and mark where its value starts
    where, mark = "the file", root.start_mark
    if isinstance(root, yaml.MappingNode) and root.value:
        # the last of the largest: an alias bomb's use comes after the anchors it expands
        key, value = max(reversed(root.value), key=lambda kv: (size if big else height)[id(kv[1])])
        where, mark = (key.value if isinstance(key, yaml.ScalarNode) else "a key"), value.start_mark
    aliased = " through its aliases (*name)" if len(size) < size[id(root)] or deep else ""
    if big:
        what = f"{where} holds more than {MAX_VALUES:,} values{aliased}; at most {MAX_VALUES:,} are allowed"
    else:
        what = f"{where}: lists or sections nested too deeply (more than {MAX_NESTING} levels){aliased}"
    raise yaml.composer.ComposerError(None, None, f"{what} ({_LIMITS})", mark)


def parse_message(exc, text: str = "") -> str:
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
    """Parse YAML text with :class:`_Loader`: safe tags only (a ``!!python/...`` tag is an error, never
    run), duplicate keys refused, the input limits checked before any object is built."""
    try:
        text.encode("utf-8")
        loader = _FastLoader
    except UnicodeEncodeError:  # lone surrogates (a command-line argument that is not UTF-8)
        loader = _Loader
    return yaml.load(text, Loader=loader)  # noqa: S506 (safe constructors only)


_KINDS = ((stat.S_ISFIFO, "a FIFO (named pipe)"), (stat.S_ISCHR, "a character device"),
          (stat.S_ISBLK, "a block device"), (stat.S_ISSOCK, "a socket"), (stat.S_ISDIR, "a folder"))


def _read_text(path: Path, what: str = "experiment file") -> str:
    """An experiment file's text (:func:`read_regular_text` within MAX_FILE_BYTES)."""
    return read_regular_text(path, what, MAX_FILE_BYTES, "a .yaml or .toml file")


def read_regular_text(path, what: str, max_bytes: int, kind_hint: str) -> str:
    """The text of the file ``what`` at ``path``: a regular file (a FIFO would block the read forever, a
    device never end), at most ``max_bytes``, UTF-8; every fault is one ExperimentError naming the file
    (``kind_hint`` says what the file should be).  The file is opened without blocking and checked with
    fstat, so a FIFO is refused at once and not waited on."""
    try:
        fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK | getattr(os, "O_CLOEXEC", 0))
    except OSError as exc:
        raise ExperimentError(f"cannot read {what} {path}: {exc.strerror or exc}") from None
    try:
        mode = os.fstat(fd).st_mode
        if not stat.S_ISREG(mode):
            kind = next((name for test, name in _KINDS if test(mode)), "not a regular file")
            raise ExperimentError(f"{path} is {kind}, not a regular file: give the {what} itself "
                                  f"({kind_hint})")
        os.set_blocking(fd, True)
        with os.fdopen(fd, "rb", closefd=False) as f:
            raw = f.read(max_bytes + 1)
    except OSError as exc:
        raise ExperimentError(f"cannot read {what} {path}: {exc.strerror or exc}") from None
    finally:
        os.close(fd)
    if len(raw) > max_bytes:
        raise ExperimentError(f"{path} is larger than {max_bytes:,} bytes, the limit for a {what}: is it the "
                              f"right file? ({_LIMITS})")
    try:
        return raw.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        line = raw[:exc.start].count(b"\n") + 1
        raise ExperimentError(f"{path}: not UTF-8 text (byte 0x{raw[exc.start]:02x} on line {line}): save "
                              f"the file as UTF-8") from None


def _check_tree(data, source: str) -> None:
    """The input limits on data parsed from TOML (which has no aliases): at most MAX_VALUES values,
    MAX_NESTING levels and integers of at most MAX_INT_DIGITS digits, each refusal naming the field."""
    count, stack = 0, [(data, ())]
    while stack:
        value, path = stack.pop()
        count += 1
        if count > MAX_VALUES:
            raise ExperimentError(f"{source}: more than {MAX_VALUES:,} values; at most {MAX_VALUES:,} are allowed "
                                  f"({_LIMITS})")
        if len(path) > MAX_NESTING:
            raise ExperimentError(f"{source}: {_dotted(path[:1])}: lists or sections nested more than "
                                  f"{MAX_NESTING} levels; {_LIMITS})")
        if isinstance(value, int) and not isinstance(value, bool) and abs(value) >= 10**MAX_INT_DIGITS:
            raise ExperimentError(f"{source}: {_dotted(path) or 'the value'}: an integer of more than "
                                  f"{MAX_INT_DIGITS} digits; at most {MAX_INT_DIGITS} are allowed")
        if isinstance(value, dict):
            stack.extend((v, path + (k,)) for k, v in value.items())
        elif isinstance(value, list):
            stack.extend((v, path + (i,)) for i, v in enumerate(value))


def _long_number_line(text: str) -> int | None:
    """The line of the first run of more than MAX_INT_DIGITS digits in ``text``."""
    m = re.search(r"\d(?:_?\d){%d,}" % MAX_INT_DIGITS, text)
    return text[:m.start()].count("\n") + 1 if m else None


def read_file(path: str | Path, what: str = "experiment file") -> dict:
    path = Path(path)
    try:
        mode = os.stat(path).st_mode
    except (FileNotFoundError, NotADirectoryError):
        raise ExperimentError(f"{what} {path} does not exist") from None
    except OSError as exc:  # a name too long, a loop of links, no permission on a folder ...
        raise ExperimentError(f"cannot read {what} {path}: {exc.strerror or exc}") from None
    if stat.S_ISDIR(mode):
        raise ExperimentError(f"{path} is a folder, not an {what}: give the .yaml or .toml file")
    suffix = path.suffix.lower()
    if suffix not in (".toml", ".yaml", ".yml", ".json"):
        raise ExperimentError(f"{path}: unknown experiment format {path.suffix!r}; use .yaml or .toml")
    text = _read_text(path, what)
    try:
        data = tomllib.loads(text) if suffix == ".toml" else load_yaml(text)
    except (yaml.YAMLError, tomllib.TOMLDecodeError) as exc:
        raise ExperimentError(f"{path}: cannot parse: {parse_message(exc, text)}") from None
    except RecursionError:
        raise ExperimentError(f"{path}: cannot parse: lists or sections nested too deeply") from None
    except ValueError:  # tomllib: an integer past Python's int-string limit (4,300 digits)
        line = _long_number_line(text)
        raise ExperimentError(f"{path}: cannot parse: an integer of more than {MAX_INT_DIGITS} digits"
                              + (f" on line {line}" if line else "") + f"; at most {MAX_INT_DIGITS} are allowed") \
            from None
    if suffix == ".toml":
        _check_tree(data, str(path))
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
    if len(assignment) > MAX_FILE_BYTES:
        raise ExperimentError(f"--set {path[:60]}: the assignment is longer than {MAX_FILE_BYTES:,} characters "
                              f"({_LIMITS})")
    append = path.endswith("+")
    path = path[:-1] if append else path
    try:
        value = load_yaml(raw)
    except (yaml.YAMLError, RecursionError) as exc:
        why = parse_message(exc, raw) if isinstance(exc, yaml.YAMLError) else "nested too deeply"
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
