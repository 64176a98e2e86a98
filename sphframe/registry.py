"""Plugin discovery (pluggy + entry points) and the registry of plugin classes.

Every plugin module, built-in or third-party, is found through the ``sphframe`` entry-point group and
implements the hook ``sphframe_register(registry)``, in which it calls ``registry.register(cls)``.
Each module's hook is called on its own, so a broken or clashing third-party plugin is reported (with
its distribution's name) and skipped while the others load.

Set ``SPHFRAME_DISABLE_PLUGIN_AUTOLOAD=1`` to load only sphframe's own plugins.
"""
from __future__ import annotations

import functools
import os
import warnings
from dataclasses import dataclass, field
from importlib import metadata

import pluggy

from .interfaces import FAMILIES, Plugin

PROJECT = "sphframe"
ENTRY_POINT_GROUP = "sphframe"
DISABLE_ENV = "SPHFRAME_DISABLE_PLUGIN_AUTOLOAD"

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
        known = self.plugins[family].get(name)
        if known is not None and known.cls is not cls:
            raise PluginError(
                f"duplicate {family} plugin name {name!r}: {self._source} ({cls.__module__}) "
                f"clashes with the one from {known.source} ({known.module}); "
                f"rename its type_name or uninstall one of the two distributions"
            )
        self.plugins[family][name] = PluginInfo(cls, family, name, self._source)
        return cls

    # ---- look-up -------------------------------------------------------------------------------
    def get(self, family: str, name: str) -> type[Plugin]:
        try:
            return self.plugins[family][name].cls
        except KeyError:
            known = ", ".join(sorted(self.plugins.get(family, {}))) or "none"
            raise PluginError(f"unknown {family} type {name!r}; installed: {known}") from None

    def names(self, family: str) -> list[str]:
        return sorted(self.plugins[family])

    def config_models(self, family: str) -> list[type]:
        return [info.cls.Config for _, info in sorted(self.plugins[family].items())]

    def all(self):
        for family, plugins in self.plugins.items():
            for name in sorted(plugins):
                yield plugins[name]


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
    """Discover every plugin module and return a fresh registry."""
    if autoload is None:
        autoload = os.environ.get(DISABLE_ENV, "").strip().lower() not in ("1", "true", "yes")
    pm = pluggy.PluginManager(PROJECT)
    pm.add_hookspecs(_Specs)
    registry = Registry()
    eps = sorted(metadata.entry_points(group=ENTRY_POINT_GROUP), key=lambda e: (not _is_own(e), e.name))
    if not any(_is_own(ep) for ep in eps):
        # Running from a source tree that was not pip-installed: register the built-ins directly.
        import importlib

        for mod in ("kernels", "viscosity", "boundaries", "integrators", "probes", "wavemakers", "gauges",
                    "coastal_probes", "metrics"):
            _register_module(pm, registry, importlib.import_module(f"sphframe_plugins.{mod}"),
                             f"{PROJECT} (source tree)")
    for ep in eps:
        if not autoload and not _is_own(ep):
            continue
        label = _dist_label(ep)
        try:
            module = ep.load()
        except Exception as exc:  # a broken plugin must not stop the others
            registry.problems.append(f"cannot import plugin {ep.value!r} from {label}: {exc!r}")
            continue
        _register_module(pm, registry, module, label)
    for problem in registry.problems:
        warnings.warn(problem, RuntimeWarning, stacklevel=2)
    return registry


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
    autoload = os.environ.get(DISABLE_ENV, "").strip().lower() not in ("1", "true", "yes")
    return _default_registry(autoload)


def register(cls: type[Plugin]) -> type[Plugin]:
    """Register a plugin class from user code (no entry point needed); usable as a decorator."""
    return get_registry().register(cls)
