"""sphframe: weakly-compressible SPH for coastal engineering.

Layers (see docs/architecture.md): ``interfaces`` (the plugin families; docs/plugins.md) -> ``registry``
(pluggy discovery) -> ``config`` (experiments as pydantic data) -> ``scene`` (particles) ->
``engine`` (plugins composed into compiled loops) -> ``simulation`` (run loop, checks) -> ``output``.
Submodules are imported lazily so that ``sphframe.analysis`` stays light.
"""
from __future__ import annotations

__version__ = "0.1.0"

_LAZY = {
    "Simulation": "simulation", "SimulationError": "simulation", "RunResult": "simulation",
    "RunInterrupted": "simulation",
    "load_experiment": "config", "make_experiment": "config", "experiment_model": "config",
    "ExperimentError": "config", "Kernel": "interfaces", "Viscosity": "interfaces",
    "Boundary": "interfaces", "Wavemaker": "interfaces", "Integrator": "interfaces",
    "Probe": "interfaces", "PluginConfig": "interfaces", "get_registry": "registry",
    "register": "registry", "hookimpl": "registry", "run_experiment": "api",
    "Term": "interfaces", "TermFunctions": "interfaces", "TermEnv": "interfaces", "PrePass": "interfaces",
    "FieldSpec": "interfaces", "PairArrays": "interfaces", "ProbeConfig": "interfaces", "Metric": "interfaces",
    "PluginBuildError": "errors",
}

__all__ = sorted(_LAZY) + ["__version__"]


def __getattr__(name):
    mod = _LAZY.get(name)
    if mod is None:
        raise AttributeError(f"module 'sphframe' has no attribute {name!r}")
    import importlib

    return getattr(importlib.import_module(f"sphframe.{mod}"), name)
