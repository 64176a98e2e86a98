"""sphframe: weakly-compressible SPH for coastal engineering.

The package is layered; each layer imports only from the layers below it (``docs/architecture.md``;
the contracts are in ``pyproject.toml`` and checked by ``tests/test_layers.py``):

``cli`` -> ``api`` -> ``studies`` (sweeps, convergence, stability maps) -> ``analysis`` (run files,
waves, overtopping, figures) -> ``run`` (the model and the simulation around it: output, checkpoints,
monitor, pump) -> ``experiment`` (configuration models, scene primitives, presets) -> ``core`` (particles,
neighbours, the composition of plugins into compiled loops) -> ``registry`` -> ``interfaces`` (the
plugin families) -> ``limits``, ``errors``.

Submodules are imported lazily so that ``sphframe.analysis`` stays light.  Modules that moved in 0.2
keep their old paths for one release, with a DeprecationWarning (``_MOVED``).
"""
from __future__ import annotations

import importlib
import importlib.abc
import importlib.util
import sys
import warnings

__version__ = "0.1.0"

_LAZY = {
    "Simulation": "run.simulation", "SimulationError": "run.simulation", "RunResult": "run.simulation",
    "RunInterrupted": "run.simulation", "Model": "run.model", "Callback": "run.callbacks",
    "load_experiment": "experiment.config", "make_experiment": "experiment.config", "experiment_model": "experiment.config",
    "ExperimentError": "errors", "Kernel": "interfaces", "Viscosity": "interfaces",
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
    return getattr(importlib.import_module(f"sphframe.{mod}"), name)


#: old module path (before the layers) -> its module now; the old paths go in the release after 0.2
_MOVED = {
    "particles": "core.particles", "context": "core.context", "neighbours": "core.neighbours",
    "engine": "core.engine", "terms": "core.terms",
    "config": "experiment.config", "scene": "experiment.scene", "flume": "experiment.flume",
    "simulation": "run.simulation", "output": "run.output", "checkpoint": "run.checkpoint",
    "xdmf": "run.xdmf", "monitor": "run.monitor", "pump": "run.pump",
    "render": "analysis.render", "outcomes": "analysis.outcomes",
    "sweep": "studies.sweep", "converge": "studies.converge", "convergence": "studies.convergence",
    "stability": "studies.stability", "study": "studies.study",
}


class _MovedModules(importlib.abc.MetaPathFinder, importlib.abc.Loader):
    """``import sphframe.config`` imports ``sphframe.experiment.config`` (the same module object, so
    monkeypatching either name patches both) and warns that the path moved."""

    def find_spec(self, fullname, path=None, target=None):
        old = fullname.removeprefix(f"{__name__}.")
        if old != fullname and old in _MOVED:
            return importlib.util.spec_from_loader(fullname, self)
        return None

    def create_module(self, spec):
        old = spec.name.removeprefix(f"{__name__}.")
        new = f"{__name__}.{_MOVED[old]}"
        warnings.warn(f"{spec.name} moved to {new}; the old path will be removed in the next release",
                      DeprecationWarning, stacklevel=2)
        return importlib.import_module(new)

    def exec_module(self, module):
        pass


if not any(isinstance(f, _MovedModules) for f in sys.meta_path):
    sys.meta_path.append(_MovedModules())
