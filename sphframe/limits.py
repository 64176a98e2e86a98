"""Input limits and the strict base model that every configuration model derives from.

The limits keep a mistyped experiment from running for hours or exhausting memory before it is
refused (docs/output.md, "Input limits"):

* the experiment file is at most ``MAX_FILE_BYTES``, a regular file (not a FIFO or a device),
  with at most ``MAX_VALUES`` values and ``MAX_NESTING`` levels of nesting once its YAML aliases
  are expanded (counted on the parsed node graph, before any Python object is built) and no
  integer longer than ``MAX_INT_DIGITS`` digits; the same holds for sweep files and for the values
  of ``--set``, ``--grid`` and ``--metric``;
* any list in it (scene items, polyline points, gauge positions, probes, ...) has at most
  ``MAX_LIST_ITEMS`` items;
* snapshot and probe intervals are at least ``MIN_INTERVAL`` seconds and give at most
  ``MAX_SAMPLES`` samples over ``time.end``;
* a scene is refused before any particle is allocated when its particle estimate exceeds
  ``MAX_PARTICLES`` (about ``BYTES_PER_PARTICLE`` bytes each) or its cell grid ``MAX_CELLS``.

``StrictModel`` rejects NaN and +-inf in every float field (pydantic's ``allow_inf_nan=False``),
a boolean where a number is expected (pydantic's lax mode would read ``true`` as 1) and lists longer
than ``MAX_LIST_ITEMS``, in one place for the experiment, its scene primitives and every plugin's
configuration.
"""
from __future__ import annotations

import types
import typing
from typing import Any, Literal, Union

from pydantic import BaseModel, ConfigDict, model_validator
from pydantic_core import PydanticCustomError

MAX_FILE_BYTES = 1_000_000  #: largest experiment file (bytes)
MAX_VALUES = 200_000  #: most values (scalars, lists, mappings) in a file, aliases expanded (-)
MAX_NESTING = 100  #: deepest nesting of lists and mappings in a file, aliases expanded (levels)
MAX_INT_DIGITS = 100  #: longest integer in a file or on the command line (digits)
MAX_LIST_ITEMS = 10_000  #: longest list in an experiment (items)
MIN_INTERVAL = 1.0e-6  #: shortest snapshot or probe interval (s)
MAX_SAMPLES = 10_000_000  #: most snapshots or samples of one probe over time.end (-)
MAX_PARTICLES = 20_000_000  #: most particles of a scene, estimated before building it (-)
BYTES_PER_PARTICLE = 550  #: memory per particle of a run, neighbour list included (bytes)
MAX_CELLS = 50_000_000  #: most cells of the neighbour-search grid (-)


def check_sampling(label: str, interval: float, end: float) -> None:
    """Refuse (ValueError) an interval (s) below MIN_INTERVAL or giving more than MAX_SAMPLES
    samples over the end time ``end`` (s): the run loop would take forever to schedule them."""
    if interval < MIN_INTERVAL:
        raise ValueError(f"{label} = {interval:g} s is below the shortest allowed interval, "
                         f"{MIN_INTERVAL:g} s: use a longer one")
    if end / interval > MAX_SAMPLES:
        raise ValueError(f"{label} = {interval:g} s gives {end / interval:.3g} samples over time.end = "
                         f"{end:g} s, more than {MAX_SAMPLES:.0e}: use an interval of at least "
                         f"{end / MAX_SAMPLES:.3g} s")


def _members(ann) -> tuple:
    """The alternatives of a union (``X | Y``, ``Optional``), or the annotation itself."""
    origin = typing.get_origin(ann)
    if origin is typing.Annotated:
        return _members(typing.get_args(ann)[0])
    if origin is Union or origin is types.UnionType:
        return tuple(m for a in typing.get_args(ann) for m in _members(a))
    return (ann,)


def _is_bool(ann) -> bool:
    return ann is bool or (typing.get_origin(ann) is Literal and any(isinstance(v, bool)
                                                                      for v in typing.get_args(ann)))


def _is_number(ann) -> bool:
    if ann in (int, float):
        return True
    return typing.get_origin(ann) is Literal and any(isinstance(v, (int, float)) and not isinstance(v, bool)
                                                      for v in typing.get_args(ann))


def _item_types(ann, n: int) -> list | None:
    """Annotations of the n items of a list/tuple value under ``ann``, or None if no member is one."""
    for member in _members(ann):
        origin, args = typing.get_origin(member), typing.get_args(member)
        if origin in (list, set, frozenset) and args:
            return [args[0]] * n
        if origin is tuple and args:
            if len(args) == 2 and args[1] is Ellipsis:
                return [args[0]] * n
            return list(args[:n]) + [Any] * max(0, n - len(args))
    return None


def _too_long(value, path: tuple = ()) -> tuple | None:
    """(path, length) of the first list (nested lists included) longer than MAX_LIST_ITEMS."""
    if not isinstance(value, (list, tuple)):
        return None
    if len(value) > MAX_LIST_ITEMS:
        return path, len(value)
    return next(filter(None, (_too_long(v, path + (k,)) for k, v in enumerate(value))), None)


def spell_booleans(ann, value):
    """``value`` with every boolean given where ``ann`` expects a number replaced by its YAML
    spelling ('true', 'false'): pydantic's lax mode would read it as 1 or 0, while the text fails
    the number parser with the field's exact location."""
    members = _members(ann)
    if isinstance(value, bool):
        if any(_is_number(m) for m in members) and not any(_is_bool(m) for m in members):
            return "true" if value else "false"
        return value
    if isinstance(value, (list, tuple)):
        items = _item_types(ann, len(value))
        if items:
            return type(value)(spell_booleans(sub, v) for sub, v in zip(items, value))
    return value


class StrictModel(BaseModel):
    """Base of every configuration model: unknown fields, non-finite floats, booleans given for
    numbers and over-long lists are refused, each naming its field."""

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)

    @model_validator(mode="before")
    @classmethod
    def _strict_values(cls, data):
        if not isinstance(data, dict):
            return data
        out = dict(data)
        for name, value in data.items():
            field = cls.model_fields.get(name) if isinstance(name, str) else None
            if field is None:
                continue
            long = _too_long(value, (name,))
            if long:
                path, n = long
                raise PydanticCustomError(
                    "too_long_list", "{field} has {n} items; at most {limit} are allowed (see 'Input limits' "
                    "in docs/output.md)", {"field": ".".join(map(str, path)), "path": path,
                                           "n": f"{n:,}", "limit": f"{MAX_LIST_ITEMS:,}"})
            out[name] = spell_booleans(field.annotation, value)
        return out
