"""Plugin discovery (pluggy + entry points) and the registry of plugin classes.

Every plugin module, built-in or third-party, is found through the ``sphframe`` entry-point group and
implements the hook ``sphframe_register(registry)``, in which it calls ``registry.register(cls)``.
Each module's hook is called on its own, so a broken third-party module is reported (with its
distribution's name) and skipped while the others load.

Precedence: sphframe's own modules register first (its entry points, then any module of
``BUILTIN_MODULES`` an out-of-date install does not list), then third-party entry points in the
order of their entry-point names.  A name registered twice in a family keeps the first
registration; the clash is recorded in ``registry.problems`` with both distributions, and only that
name is dropped: the rest of the clashing module registers normally.

Set ``SPHFRAME_DISABLE_PLUGIN_AUTOLOAD=1`` to load only sphframe's own plugins.
"""
from __future__ import annotations

import contextlib
import functools
import os
import warnings
from dataclasses import dataclass, field
from importlib import metadata

import pluggy

from sphframe.errors import PluginBuildError
from sphframe.interfaces import FAMILIES, Plugin

PROJECT = "sphframe"
ENTRY_POINT_GROUP = "sphframe"
DISABLE_ENV = "SPHFRAME_DISABLE_PLUGIN_AUTOLOAD"
#: sphframe's own plugin modules (``sphframe_plugins.<name>``), as listed in pyproject.toml
BUILTIN_MODULES = ("kernels", "viscosity", "boundaries", "integrators", "probes", "wavemakers", "gauges",
                   "coastal_probes", "metrics", "terms")

hookspec = pluggy.HookspecMarker(PROJECT)
hookimpl = pluggy.HookimplMarker(PROJECT)


class PluginError(Exception):
    """A plugin could not be loaded or registered."""


class _Specs:
    @hookspec
    def sphframe_register(self, registry: "Registry") -> None:
        """Register plugin classes: call ``registry.register(cls)`` for each."""


@dataclass
class PluginInfo:
    cls: type[Plugin]
    family: str
    name: str
    source: str  # distribution (and version) that provided it

    @property
    def module(self) -> str:
        return f"{self.cls.__module__}.{self.cls.__qualname__}"


@dataclass
class Registry:
    plugins: dict[str, dict[str, PluginInfo]] = field(
        default_factory=lambda: {f: {} for f in FAMILIES}
    )
    problems: list[str] = field(default_factory=list)
    _source: str = "user code"

    def register(self, cls: type[Plugin]) -> type[Plugin]:
        """Add a plugin class.  From user code an invalid class raises :class:`PluginError`; while a
        plugin module registers (its ``sphframe_register`` hook), an invalid class or a name taken
        already is recorded in ``problems`` and skipped, and the module's other classes register."""
        try:
            family = _family_of(cls)
            name = cls.type_name
            if not name:
                raise PluginError(f"{cls.__qualname__} from {self._source} has no type_name")
            type_field = cls.Config.model_fields.get("type")
            if type_field is None or type_field.default != name:
                raise PluginError(
                    f"{family} plugin {name!r} from {self._source}: its Config needs a field "
                    f"`type: Literal[{name!r}] = {name!r}`"
                )
        except PluginError as exc:
            if self._source == "user code":
                raise
            self.problems.append(str(exc))
            return cls
        known = self.plugins[family].get(name)
        if known is not None and known.cls is not cls:  # the first registration wins
            message = (f"duplicate {family} plugin name {name!r}: the one from {self._source} "
                       f"({cls.__module__}.{cls.__qualname__}) is ignored; the one from {known.source} "
                       f"({known.module}) is used: rename its type_name or uninstall one of the two "
                       f"distributions")
            if self._source == "user code":
                raise PluginError(message)
            self.problems.append(message)
            return cls
        if known is None:
            self.plugins[family][name] = PluginInfo(cls, family, name, self._source)
        return cls

    # ---- look-up -------------------------------------------------------------------------------
    def get(self, family: str, name: str) -> type[Plugin]:
        try:
            return self.plugins[family][name].cls
        except KeyError:
            known = ", ".join(sorted(self.plugins.get(family, {}))) or "none"
            raise PluginError(f"unknown {family} type {name!r}; installed: {known}{autoload_hint()}") from None

    def names(self, family: str) -> list[str]:
        return sorted(self.plugins[family])

    def config_models(self, family: str) -> list[type]:
        return [info.cls.Config for _, info in sorted(self.plugins[family].items())]

    def all(self):
        for family, plugins in self.plugins.items():
            for name in sorted(plugins):
                yield plugins[name]

    def origin(self, cls) -> str | None:
        """The distribution (and version) that registered ``cls``, or None."""
        for plugins in self.plugins.values():
            for info in plugins.values():
                if info.cls is cls:
                    return info.source
        return None


def autoload_disabled() -> bool:
    return os.environ.get(DISABLE_ENV, "").strip().lower() in ("1", "true", "yes")


def autoload_hint() -> str:
    """What an unknown-type message adds when third-party plugins are switched off."""
    if autoload_disabled():
        return f" ({DISABLE_ENV} is set, so only sphframe's own plugins are loaded: unset it)"
    return ""


def _family_of(cls) -> str:
    for family, base in FAMILIES.items():
        if isinstance(cls, type) and issubclass(cls, base):
            return family
    raise PluginError(f"{cls!r} does not derive from any of {', '.join(FAMILIES)} interfaces")


def _dist_label(ep) -> str:
    dist = getattr(ep, "dist", None)
    if dist is None:
        return f"entry point {ep.name}"
    return f"{dist.metadata['Name']} {dist.version}"


def _is_own(ep) -> bool:
    dist = getattr(ep, "dist", None)
    return dist is not None and dist.metadata["Name"].lower() == PROJECT


def build_registry(autoload: bool | None = None) -> Registry:
    """Discover every plugin module and return a fresh registry (precedence: module docstring)."""
    if autoload is None:
        autoload = not autoload_disabled()
    pm = pluggy.PluginManager(PROJECT)
    pm.add_hookspecs(_Specs)
    registry = Registry()
    eps = sorted(metadata.entry_points(group=ENTRY_POINT_GROUP), key=lambda e: (not _is_own(e), e.name))
    own = [ep for ep in eps if _is_own(ep)]
    for ep in own:
        _load_entry_point(pm, registry, ep)
    # Running from a source tree that was not pip-installed, or from an install made before a module
    # was added: register the built-ins directly (a module registered already is skipped).
    import importlib

    label = f"{PROJECT} (source tree)" if not own else _dist_label(own[0])
    for mod in BUILTIN_MODULES:
        _register_module(pm, registry, importlib.import_module(f"sphframe_plugins.{mod}"), label)
    if autoload:
        for ep in eps:
            if not _is_own(ep):
                _load_entry_point(pm, registry, ep)
    for problem in registry.problems:
        warnings.warn(problem, RuntimeWarning, stacklevel=2)
    return registry


def _load_entry_point(pm, registry, ep):
    label = _dist_label(ep)
    try:
        module = ep.load()
    except Exception as exc:  # a broken plugin must not stop the others
        registry.problems.append(f"cannot import plugin {ep.value!r} from {label}: {exc!r}")
        return
    _register_module(pm, registry, module, label)


def _register_module(pm, registry, module, label):
    if pm.is_registered(module):
        return
    try:
        pm.register(module, name=f"{label}:{module.__name__}")
        pm.check_pending()
    except Exception as exc:
        registry.problems.append(f"plugin module {module.__name__} from {label} is invalid: {exc}")
        if pm.is_registered(module):
            pm.unregister(module)
        return
    registry._source = label
    try:
        for impl in pm.hook.sphframe_register.get_hookimpls():
            if impl.plugin is module:
                impl.function(registry=registry)
    except Exception as exc:
        registry.problems.append(f"plugin module {module.__name__} from {label} failed: {exc}")
    finally:
        registry._source = "user code"


@functools.lru_cache(maxsize=None)
def _default_registry(autoload: bool) -> Registry:
    return build_registry(autoload)


def get_registry() -> Registry:
    """The process-wide registry (discovered once)."""
    return _default_registry(not autoload_disabled())


def register(cls: type[Plugin]) -> type[Plugin]:
    """Register a plugin class from user code (no entry point needed); usable as a decorator."""
    return get_registry().register(cls)


# ---- errors raised by plugin code ------------------------------------------------------------------
def plugin_label(plugin, registry: Registry | None = None) -> str:
    """``<family> plugin '<type>' from <distribution>`` for a plugin instance or class."""
    cls = plugin if isinstance(plugin, type) else type(plugin)
    family = getattr(cls, "family", "") or "unknown"
    source = registry.origin(cls) if registry is not None else None
    if source is None:
        source = get_registry().origin(cls)
    if source is None:  # not registered: an instance passed in from user code
        top = cls.__module__.partition(".")[0]
        dists = metadata.packages_distributions().get(top)
        source = f"{dists[0]} {metadata.version(dists[0])}" if dists else f"user code ({cls.__module__})"
    return f"{family} plugin {getattr(cls, 'type_name', '') or cls.__qualname__!r} from {source}"


@contextlib.contextmanager
def plugin_code(plugin, action: str, registry: Registry | None = None):
    """Run plugin code (``with plugin_code(kernel, "build"): ...``): an exception it raises becomes a
    one-line :class:`PluginBuildError` naming the plugin, its distribution, ``action`` and the
    message (the original is chained as its cause).  An ExperimentError, already a message for the
    user, passes unchanged."""
    from sphframe.errors import ExperimentError

    try:
        yield
    except ExperimentError:
        raise
    except Exception as exc:
        text = " ".join(str(exc).split()) or "(no message)"
        raise PluginBuildError(f"{plugin_label(plugin, registry)}: {action} failed: "
                               f"{type(exc).__name__}: {text}") from exc
