"""The package's import graph, read with grimp (the library import-linter is built on): no import cycle
anywhere, and the layer contracts of pyproject.toml ``[tool.importlinter]`` kept, checked both by
import-linter itself and by grimp on the same contracts; a deliberately added upward import is caught."""
from __future__ import annotations

import tomllib
import warnings
from pathlib import Path

import grimp
import pytest

ROOT = Path(__file__).resolve().parents[1]
CONFIG = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["importlinter"]
LAYERS_CONTRACT = next(c for c in CONFIG["contracts"] if c["type"] == "layers")


def _layers(contract) -> list[grimp.Layer]:
    """The contract's layers, top first; ``a | b`` are independent siblings (import-linter's syntax)."""
    return [grimp.Layer(*[t.strip() for t in entry.split("|")], independent=True) for entry in contract["layers"]]


@pytest.fixture(scope="module")
def graph():
    return grimp.build_graph(*CONFIG["root_packages"], exclude_type_checking_imports=True)


def _edges(graph, package: str = "sphframe"):
    for importer in sorted(graph.find_descendants(package) | {package}):
        for imported in sorted(graph.find_modules_directly_imported_by(importer)):
            if imported == package or imported.startswith(package + "."):
                yield importer, imported


def _cycles(graph) -> list[str]:
    """Every direct import A -> B for which B also reaches A: the cycle, one line each."""
    found = []
    for a, b in _edges(graph):
        back = graph.find_shortest_chain(importer=b, imported=a)
        if back is not None:
            found.append(" -> ".join((a,) + tuple(back)))
    return found


def _illegal(graph) -> list[str]:
    deps = graph.find_illegal_dependencies_for_layers(layers=_layers(LAYERS_CONTRACT),
                                                      containers=set(LAYERS_CONTRACT["containers"]))
    def route(r) -> str:
        return " -> ".join(["|".join(sorted(r.heads)), *r.middle, "|".join(sorted(r.tails))])

    return sorted(f"{d.importer} -> {d.imported}: " + "; ".join(route(r) for r in d.routes) for d in deps)


def test_no_import_cycle_anywhere(graph):
    assert _cycles(graph) == []


def test_layer_contracts_kept(graph):
    assert _illegal(graph) == []


def test_import_linter_keeps_every_contract(monkeypatch):
    from importlinter.cli import lint_imports

    monkeypatch.chdir(ROOT)
    assert lint_imports(config_filename=str(ROOT / "pyproject.toml")) == 0


def test_an_upward_import_breaks_the_contract_and_makes_a_cycle():
    """The checks above can fail: the compiled core importing the run layer (an upward import, as a
    careless `from sphframe.run.simulation import Simulation` in engine.py would add) is reported, and so
    is the cycle it closes (the simulation imports the engine)."""
    g = grimp.build_graph(*CONFIG["root_packages"], exclude_type_checking_imports=True)
    assert _illegal(g) == [] and _cycles(g) == []
    g.add_import(importer="sphframe.core.engine", imported="sphframe.run.simulation")
    assert any(line.startswith("sphframe.core -> sphframe.run") for line in _illegal(g))
    assert any(c.startswith("sphframe.core.engine -> sphframe.run.simulation") for c in _cycles(g))


def test_the_built_in_plugins_are_never_imported_by_sphframe(graph):
    assert not [(a, b) for a, b in _edges(graph) if b.startswith("sphframe_plugins")]
    assert not any(graph.find_shortest_chain(importer=m, imported="sphframe_plugins") for m in
                   graph.find_descendants("sphframe"))


def test_old_module_paths_still_import_with_a_deprecation_warning():
    import importlib
    import sys

    import sphframe

    for old, new in sphframe._MOVED.items():
        sys.modules.pop(f"sphframe.{old}", None)
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            mod = importlib.import_module(f"sphframe.{old}")
        assert mod is importlib.import_module(f"sphframe.{new}"), old
        assert any(issubclass(w.category, DeprecationWarning) and f"sphframe.{new}" in str(w.message)
                   for w in caught), old
