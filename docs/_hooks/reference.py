"""MkDocs hook: the reference pages, generated from the code at build time.

- reference/cli.md: every ``sphframe`` subcommand's ``--help`` (the argparse parser of ``sphframe.cli``);
- reference/schema.md: the experiment schema (``sphframe.config.schema()``, the pydantic models) as tables:
  every scene primitive, flume segment, wavemaker, probe and setting with its fields, types, units and defaults;
- reference/plugins.md: the plugin families (``sphframe.interfaces``) and the built-in plugins with
  their settings (the registry: what ``sphframe plugins`` lists);
- reference/api.md: the Python API (mkdocstrings directives for the public names of ``sphframe``,
  resolved to wherever their code lives, so that moving a module does not break the page).

Only public import paths are used: the names ``sphframe`` exports, ``sphframe.cli`` and ``sphframe.interfaces``.
"""
from __future__ import annotations

import argparse
import inspect
import json
import os

from mkdocs.structure.files import File

# the site documents sphframe's own plugins, whatever else is installed where it is built
os.environ["SPHFRAME_DISABLE_PLUGIN_AUTOLOAD"] = "1"

GENERATED = ("reference/cli.md", "reference/schema.md", "reference/plugins.md", "reference/api.md")


def on_files(files, config):
    pages = {
        "reference/cli.md": cli_page(),
        "reference/schema.md": schema_page(),
        "reference/plugins.md": plugins_page(),
        "reference/api.md": api_page(),
    }
    for uri, text in pages.items():
        old = files.get_file_from_path(uri)
        if old is not None:
            files.remove(old)
        files.append(File.generated(config, uri, content=text))
    return files


# ------------------------------------------------------------------------------------------- CLI
def _subparsers(parser: argparse.ArgumentParser):
    for action in parser._actions:  # argparse has no public accessor for subcommands
        if isinstance(action, argparse._SubParsersAction):
            helps = {a.dest: a.help for a in action._choices_actions}
            for name, sub in action.choices.items():
                yield name, helps.get(name, ""), sub


def cli_page() -> str:
    os.environ["COLUMNS"] = "100"  # argparse wraps to the terminal; fix it so the page does not vary
    from sphframe.cli import build_parser

    parser = build_parser()
    out = ["# Command line", "",
           "Generated from the argparse parser of `sphframe.cli` when the site is built: this is what "
           "`sphframe COMMAND --help` prints.", "",
           "```text", parser.format_help().rstrip(), "```", ""]
    for name, help_, sub in _subparsers(parser):
        help_ = (help_ or "").strip()
        out += [f"## `sphframe {name}`", "", help_[:1].upper() + help_[1:] + ".", "",
                "```text", sub.format_help().rstrip(), "```", ""]
    return "\n".join(out)


# ---------------------------------------------------------------------------------------- schema
def _cell(text) -> str:
    """Text for one Markdown table cell: on one line, pipes escaped, and < > & outside code spans
    written as entities (a description's '<name>.h5' is not an HTML tag)."""
    parts = str(text).replace("\n", " ").split("`")
    for i in range(0, len(parts), 2):
        parts[i] = parts[i].replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;")
    return "`".join(parts).replace("|", "\\|").strip()


def _ref_name(ref: str) -> str:
    return ref.rsplit("/", 1)[-1]


_LINK_PAGE = [""]  # the page the model anchors are on ("" this page; "schema.md" from the plugins page)


def _type(s: dict) -> str:
    """A JSON-schema type as short Markdown, with links to the models it names."""
    if "$ref" in s:
        name = _ref_name(s["$ref"])
        return f"[{name}]({_LINK_PAGE[0]}#{name.lower()})"
    if "const" in s:
        return f"`{json.dumps(s['const'])}`"
    if "enum" in s:
        return " or ".join(f"`{json.dumps(v)}`" for v in s["enum"])
    for key in ("anyOf", "oneOf", "allOf"):
        if key in s:
            parts = [_type(x) for x in s[key]]
            return " or ".join(dict.fromkeys(parts))
    t = s.get("type")
    if t == "array":
        if "prefixItems" in s:
            return "[" + ", ".join(_type(x) for x in s["prefixItems"]) + "]"
        if "items" in s:
            return f"list of {_type(s['items'])}"
        return "list"
    if t == "object":
        extra = s.get("additionalProperties")
        if isinstance(extra, dict):
            return f"mapping to {_type(extra)}"
        return "mapping"
    if t is None:
        return "any"
    return {"number": "number", "integer": "integer", "string": "string", "boolean": "boolean",
            "null": "null"}.get(t, str(t))


def _limits(s: dict) -> str:
    found = []
    for sub in [s] + s.get("anyOf", []):
        for key, sym in (("minimum", ">="), ("exclusiveMinimum", ">"), ("maximum", "<="),
                         ("exclusiveMaximum", "<"), ("minItems", "items >="), ("maxItems", "items <=")):
            if key in sub:
                found.append(f"{sym} {sub[key]}")
    return ", ".join(dict.fromkeys(found))


def _fields_table(model: dict) -> list[str]:
    props = model.get("properties", {})
    if not props:
        return ["No fields.", ""]
    required = set(model.get("required", []))
    rows = ["| field | type | default | description |", "|---|---|---|---|"]
    for name, p in props.items():
        if name in required:
            default = "**required**"
        elif "default" in p:
            default = f"`{json.dumps(p['default'])}`"
        else:
            default = ""
        desc = p.get("description", "")
        lim = _limits(p)
        if lim:
            desc = f"{desc} ({lim})" if desc else lim
        rows.append(f"| `{name}` | {_cell(_type(p))} | {_cell(default)} | {_cell(desc)} |")
    return rows + [""]


def _refs(s) -> list[str]:
    """Model names a schema names directly (through lists, unions and mappings)."""
    found = []
    if isinstance(s, dict):
        if "$ref" in s:
            found.append(_ref_name(s["$ref"]))
        for key in ("anyOf", "oneOf", "allOf", "prefixItems"):
            for x in s.get(key, []):
                found += _refs(x)
        for key in ("items", "additionalProperties"):
            if isinstance(s.get(key), dict):
                found += _refs(s[key])
    return list(dict.fromkeys(found))


GROUPS = [  # (top-level field(s), heading, intro)
    (("scene",), "Scene primitives", "The items of `scene:`, chosen by `type:`."),
    (("wavemakers",), "Wavemakers", "The items of `wavemakers:`, chosen by `type:`."),
    (("probes",), "Probes", "The items of `probes:`, chosen by `type:`; each writes a table of the run file."),
    (("kernel", "viscosity", "boundary", "integrator"), "Physics",
     "One per family, chosen by `type:` (`sphframe plugins` lists the installed ones)."),
    (("terms",), "Equation terms", "The items of `terms:`, chosen by `type:`."),
]


def schema_page() -> str:
    from sphframe import experiment_model  # what sphframe.config.schema() and `sphframe schema` return

    s = experiment_model().model_json_schema()
    defs = s.get("$defs", {})
    out = ["# Experiment schema", "",
           "Generated from the pydantic models of the experiment (`sphframe.experiment_model()`) when the site is built (the JSON schema "
           "that `sphframe schema` prints).  Units are in each field's description; every model refuses "
           "fields it does not know.  Values given as `--set PATH=VALUE` are validated the same way.", "",
           "## The experiment file", "", "The top-level fields.", ""]
    out += _fields_table(s)
    done: set[str] = set()

    def model_section(name: str, level: int) -> list[str]:
        done.add(name)
        m = defs[name]
        lines = [f"{'#' * level} {name} {{ #{name.lower()} }}", ""]
        if m.get("description"):
            lines += [m["description"].strip(), ""]
        return lines + _fields_table(m)

    for fields, heading, intro in GROUPS:
        names = [n for f in fields for n in _refs(s["properties"].get(f, {})) if n in defs]
        names = [n for n in dict.fromkeys(names) if n not in done]
        if not names:
            continue
        out += [f"## {heading}", "", intro, ""]
        for n in names:
            out += model_section(n, 3)
    # what the groups' models name in turn (flume segments, the pump, absorption, ...), then the rest
    rest: list[str] = []
    frontier = list(done)
    while frontier:
        n = frontier.pop(0)
        for p in defs[n].get("properties", {}).values():
            for r in _refs(p):
                if r in defs and r not in done and r not in rest:
                    rest.append(r)
                    frontier.append(r)
    for n in s["properties"].values():
        for r in _refs(n):
            if r in defs and r not in done and r not in rest:
                rest.append(r)
    rest += [n for n in defs if n not in done and n not in rest]
    if rest:
        out += ["## Settings and nested models", "",
                "Flume segments, the pump, active absorption, output, time, stability and the other "
                "models the sections above refer to.", ""]
        for n in rest:
            if n not in done:
                out += model_section(n, 3)
    return "\n".join(out)


# --------------------------------------------------------------------------------------- plugins
def plugins_page() -> str:
    import sphframe.interfaces as interfaces
    from sphframe import get_registry

    families = [c for c in interfaces.Plugin.__subclasses__()]
    reg = get_registry()
    builtin = [i for i in reg.all() if i.source.split()[0] == "sphframe"]
    _LINK_PAGE[0] = "schema.md"
    out = ["# Plugin families", "",
           "Every piece of physics and every probe and metric is a plugin: a class deriving from one of "
           "the families of `sphframe.interfaces`, registered through a pluggy entry point "
           "([writing a plugin](../plugins.md)).  The built-in plugins below are registered exactly as a "
           "third-party package registers its own; `sphframe plugins` lists what is installed, third-party "
           "plugins included.  Generated from the registry when the site is built.", ""]
    for fam in families:
        name = fam.family
        out += [f"## {fam.__name__} (`{name}`)", "",
                f"Interface: [`sphframe.interfaces.{fam.__name__}`](#sphframe.interfaces.{fam.__name__}).  "
                f"Chosen in an experiment with `type:`.", ""]
        mine = [i for i in builtin if i.family == name]
        for info in mine:
            out += [f"### `{info.name}`", "", f"`{info.module}`", ""]
            doc = info.cls.describe()
            if doc:
                out += [doc, ""]
            out += _fields_table(info.cls.Config.model_json_schema() | {"properties": {
                k: v for k, v in info.cls.Config.model_json_schema().get("properties", {}).items()
                if k != "type"}})
    _LINK_PAGE[0] = ""
    out += ["## The interfaces", "",
            "::: sphframe.interfaces", "    options:", "      show_root_heading: false",
            "      members_order: source", ""]
    return "\n".join(out)


# ------------------------------------------------------------------------------------------- API
API_GROUPS = [
    ("Running an experiment", ["run_experiment", "Simulation", "RunResult", "RunInterrupted", "SimulationError"]),
    ("Experiments", ["load_experiment", "make_experiment", "experiment_model", "ExperimentError"]),
    ("The plugin registry", ["get_registry", "register", "hookimpl"]),
    ("Errors", ["PluginBuildError"]),
]


def api_page() -> str:
    import sphframe
    import sphframe.interfaces as interfaces

    public = [n for n in sphframe.__all__ if not n.startswith("_")]
    grouped = {n for _, names in API_GROUPS for n in names}
    family_names = [n for n in public if n not in grouped and hasattr(interfaces, n)]
    other = [n for n in public if n not in grouped and n not in family_names]
    out = ["# Python API", "",
           "The names `sphframe` exports (`from sphframe import Simulation, load_experiment, ...`), from their "
           "docstrings.  The plugin interfaces (" + ", ".join(f"`{n}`" for n in family_names) +
           ") are on the page of the [plugin families](plugins.md#the-interfaces).  A script that runs an "
           "experiment with a probe of its own: `examples/custom_probe.py`.", ""]
    for heading, names in API_GROUPS + [("Other names", other)]:
        names = [n for n in names if n in public]
        if not names:
            continue
        out += [f"## {heading}", ""]
        for n in names:
            obj = getattr(sphframe, n)
            target = getattr(obj, "__wrapped__", obj)
            if not (inspect.isclass(target) or inspect.isfunction(target)):
                # an instance (e.g. pluggy's marker): no docstring of its own to render
                kind = type(target)
                out += [f"### `{n}`", "", f"An instance of `{kind.__module__}.{kind.__qualname__}`: "
                        f"`{_cell(repr(target))}`.", ""]
                continue
            path = f"{target.__module__}.{getattr(target, '__qualname__', n)}"
            # headed by the public name (``sphframe.Simulation``), wherever the code lives
            out += [f"::: {path}", "    options:", "      show_root_heading: true",
                    f'      heading: "sphframe.{n}"', f'      toc_label: "{n}"', "      heading_level: 3", ""]
    return "\n".join(out)
