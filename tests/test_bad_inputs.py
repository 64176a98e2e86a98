"""Bad input of every kind gets a clear `error:` message naming the field or the path and exit
status 2, never a traceback (issue 14, input hardening).

Each case is built from a known-good experiment by one mutation and runs ``sphframe.cli.main``
in-process.  ``validate`` checks the file; ``validate --build`` also builds the particles (size
estimate, fluid outside the walls); output-path cases use ``run``, which refuses the output file
before the first step is compiled or taken.
"""
from __future__ import annotations

import copy
import errno
import os
from pathlib import Path
from typing import Literal

import h5py
import numpy as np
import pytest
import yaml

from sphframe.cli import main

# a tank with a water block: validates and builds (221 particles) in milliseconds
BASE = {
    "name": "tank",
    "dx": 0.02,
    "scene": [{"type": "tank", "lower": [0.0, 0.0], "upper": [0.4, 0.4]},
              {"type": "fluid_block", "lower": [0.0, 0.0], "upper": [0.2, 0.2]}],
    "probes": [{"type": "energy", "interval": 0.01}],
    "time": {"end": 0.01, "output_interval": 0.005},
}

# every section, scene primitive and probe, with every optional float set (validated only)
RICH = {
    "name": "rich", "dx": 0.02, "h_factor": 0.92, "rho0": 1000.0, "gamma": 7.0,
    "sound_speed_coefficient": 10.0, "sound_speed": 20.0, "depth": 0.2, "still_water_level": 0.2,
    "gravity": [0.0, -9.81], "xsph_epsilon": 0.0, "density_diffusion": 0.1, "neighbour_skin": 0.1,
    "domain": {"lower": [-1.0, -1.0], "upper": [8.0, 3.0]},
    "scene": [
        {"type": "tank", "lower": [0.0, 0.0], "upper": [0.4, 0.4]},
        {"type": "fluid_block", "lower": [0.0, 0.0], "upper": [0.2, 0.2], "surface": 0.2},
        {"type": "wall", "points": [[1.0, 0.0], [1.5, 0.0], [1.5, 0.5]]},
        {"type": "fluid_polygon", "points": [[1.0, 0.0], [1.4, 0.0], [1.4, 0.2]], "surface": 0.2},
        {"type": "flume", "still_water_level": 0.5, "x0": 2.0, "bed_level": 0.0, "behind_paddle": 0.5,
         "wall_top": 1.2,
         "segments": [{"type": "flat", "length": 1.0}, {"type": "slope", "ratio": 5.0, "to_depth": 0.25},
                      {"type": "vertical", "height": 0.1},
                      {"type": "arc", "radius": 0.1, "angle": 90.0, "start_direction": 0.0}]},
    ],
    "time": {"end": 0.01, "output_interval": 0.005, "max_steps": 10},
    "relaxation": {"duration": 0.01, "time_scale": 0.001},
    "stability": {"density_min": 0.8, "density_max": 1.2, "max_lost_fraction": 0.001},
    "viscosity": {"type": "sps", "nu": 1e-6, "cs": 0.12, "ci": 0.0066, "filter_length": 0.02},
    "integrator": {"type": "predictor_corrector", "cfl": 0.2, "dt_max": 0.001, "dt_min": 1e-9},
    "boundary": {"type": "repulsive", "coefficient": 0.4, "spacing_factor": 0.5},
    "wavemakers": [{"type": "flap", "x": 2.0, "depth": 0.5, "period": 1.0, "height": 0.05,
                    "ramp_periods": 2.0, "start_time": 0.0, "top": 1.0, "hinge_below_bed": 0.1}],
    "probes": [
        {"type": "energy", "interval": 0.01},
        {"type": "front", "interval": 0.01, "band": [0.0, 0.05], "max_gap": 0.1},
        {"type": "particle_count", "interval": 0.01, "lower": [0.0, 0.0], "upper": [1.0, 1.0]},
        {"type": "pressure", "interval": 0.01, "point": [0.1, 0.05]},
        {"type": "gauge", "interval": 0.02, "x": [2.5, 3.0], "window": 0.08, "max_gap": 0.04},
        {"type": "overtopping", "interval": 0.01, "x": 4.0, "y_min": 0.5},
        {"type": "wall_force", "interval": 0.01, "p0": [1.5, 0.0], "p1": [1.5, 0.5], "offset": 0.02,
         "spacing": 0.02, "min_coverage": 0.2, "moment_about": [1.5, 0.0]},  # on scene.2's vertical wall
        {"type": "monitor", "interval": 0.05},
    ],
}

# every float field of RICH (list items by index); plugin alternatives are in PLUGIN_FLOATS
FLOAT_FIELDS = """
dx h_factor rho0 gamma sound_speed_coefficient sound_speed depth still_water_level xsph_epsilon
density_diffusion neighbour_skin gravity.0 gravity.1 domain.lower.0 domain.upper.1
time.end time.output_interval relaxation.duration relaxation.time_scale
stability.density_min stability.density_max stability.max_lost_fraction
scene.0.lower.0 scene.0.upper.1 scene.1.lower.1 scene.1.upper.0 scene.1.surface scene.2.points.1.0
scene.3.points.2.1 scene.3.surface scene.4.still_water_level scene.4.x0 scene.4.bed_level
scene.4.behind_paddle scene.4.wall_top scene.4.segments.0.length scene.4.segments.1.ratio
scene.4.segments.1.to_depth scene.4.segments.2.height scene.4.segments.3.radius
scene.4.segments.3.angle scene.4.segments.3.start_direction
viscosity.nu viscosity.cs viscosity.ci viscosity.filter_length integrator.cfl integrator.dt_max
integrator.dt_min boundary.coefficient boundary.spacing_factor
wavemakers.0.x wavemakers.0.depth wavemakers.0.period wavemakers.0.height wavemakers.0.ramp_periods
wavemakers.0.start_time wavemakers.0.top wavemakers.0.hinge_below_bed
probes.0.interval probes.1.band.0 probes.1.max_gap probes.2.lower.0 probes.2.upper.1 probes.3.point.0
probes.4.x.0 probes.4.window probes.4.max_gap probes.4.interval probes.5.x probes.5.y_min
probes.6.p0.0 probes.6.p1.1 probes.6.offset probes.6.spacing probes.6.min_coverage
probes.6.moment_about.0 probes.7.interval
""".split()

# (section path, the section with the float field `field` to spoil)
PLUGIN_FLOATS = [
    ("viscosity", {"type": "artificial", "alpha": 0.1}, "alpha"),
    ("viscosity", {"type": "laminar", "nu": 1e-6}, "nu"),
    ("integrator", {"type": "symplectic", "cfl": 0.2}, "cfl"),
    ("wavemakers.0", {"type": "piston", "period": 1.0, "stroke": 0.1}, "stroke"),
    ("wavemakers.0", {"type": "flexible", "period": 1.0, "amplitude": 0.05}, "amplitude"),
    ("scene.4.segments.1", {"type": "slope", "ratio": 5.0, "rise": 0.2}, "rise"),
    ("scene.4.segments.1", {"type": "slope", "ratio": 5.0, "length": 1.0}, "length"),
    ("scene.4.segments.1", {"type": "slope", "ratio": 5.0, "to_freeboard": -0.25}, "to_freeboard"),
]

BAD_NUMBERS = {"nan": float("nan"), "inf": float("inf"), "-inf": float("-inf"), "true": True,
               "false": False, "abc": "abc"}


@pytest.fixture
def tmp_path(tmp_path_factory):
    """A fresh folder named case<N>: pytest's own repeats the test id, so a message would seem to
    name any field of the id through the file's path."""
    return tmp_path_factory.mktemp("case")


def _keys(path: str):
    return [int(k) if k.isdigit() else k for k in path.split(".")]


def mutated(base, path: str, value):
    """A deep copy of ``base`` with ``path`` set to ``value`` (``DELETE`` removes it)."""
    data = copy.deepcopy(base)
    *parents, last = _keys(path)
    node = data
    for k in parents:
        node = node[k]
    if value is DELETE:
        del node[last]
    else:
        node[last] = value
    return data


DELETE = object()


def field_of(path: str) -> str:
    """The field a message must name: the path without trailing list indices."""
    keys = path.split(".")
    while keys and keys[-1].isdigit():
        keys.pop()
    return ".".join(keys)


def write(tmp_path, content, name="exp.yaml") -> Path:
    p = tmp_path / name
    if isinstance(content, dict):
        content = yaml.safe_dump(content, sort_keys=False)
    if isinstance(content, bytes):
        p.write_bytes(content)
    else:
        p.write_text(content)
    return p


def refused(capsys, argv, *fragments, one_line=True):
    """Run the CLI; it must exit 2 with an `error:` message naming every fragment, no traceback."""
    code = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    assert code == 2, f"exit {code}; stdout: {out[-400:]!r}; stderr: {err[-400:]!r}"
    assert err.startswith("error:") and "Traceback" not in err, err
    lines = err.rstrip("\n").split("\n")
    if one_line:
        assert len(lines) == 1, err
    else:  # a validation report: a header, then one indented line per invalid field (at most 21)
        assert len(lines) <= 23 and all(line.startswith("  ") for line in lines[1:]), err
    for fragment in fragments:
        assert fragment in err, f"{fragment!r} not in {err!r}"
    return err


def validate_refuses(capsys, tmp_path, content, *fragments, build=False, one_line=True, name="exp.yaml"):
    p = write(tmp_path, content, name)
    argv = ["validate", p] + (["--build"] if build else [])
    return refused(capsys, argv, *fragments, one_line=one_line)


# ---- the bases are valid --------------------------------------------------------------------------
@pytest.mark.parametrize("base,build", [(BASE, True), (RICH, False)], ids=["base", "rich"])
def test_the_bases_are_valid(tmp_path, capsys, base, build):
    p = write(tmp_path, base)
    assert main(["validate", str(p)] + (["--build"] if build else [])) == 0
    assert "valid" in capsys.readouterr().out


# ---- every float field: NaN, +-inf, booleans and text are refused, naming the field --------------
FLOAT_CASES = [(path, bad) for path in FLOAT_FIELDS for bad in ("nan", "inf", "-inf", "true")]
FLOAT_CASES += [(path, bad) for path in FLOAT_FIELDS[::6] for bad in ("false", "abc")]


@pytest.mark.parametrize("path,bad", FLOAT_CASES, ids=[f"{p}={b}" for p, b in FLOAT_CASES])
def test_float_field(tmp_path, capsys, path, bad):
    data = mutated(RICH, path, BAD_NUMBERS[bad])
    validate_refuses(capsys, tmp_path, data, field_of(path), one_line=False)


PLUGIN_CASES = [(sec, cfg, f, bad) for sec, cfg, f in PLUGIN_FLOATS for bad in ("nan", "inf", "true")]


@pytest.mark.parametrize("section,config,field,bad", PLUGIN_CASES,
                         ids=[f"{s}.{c['type']}.{f}={b}" for s, c, f, b in PLUGIN_CASES])
def test_plugin_float_field(tmp_path, capsys, section, config, field, bad):
    data = mutated(RICH, section, {**config, field: BAD_NUMBERS[bad]})
    validate_refuses(capsys, tmp_path, data, f"{section}.{field}", one_line=False)


INT_FIELDS = ["shepard_every", "resort_every", "time.max_steps", "stability.check_every"]


@pytest.mark.parametrize("path", INT_FIELDS)
def test_boolean_for_an_integer(tmp_path, capsys, path):
    data = mutated(RICH, path, True)
    validate_refuses(capsys, tmp_path, data, field_of(path), "boolean", one_line=False)


def test_boolean_for_a_literal_number(tmp_path, capsys):
    data = mutated(RICH, "probes.5.direction", True)  # Literal[1, -1]: lax mode would read 1
    validate_refuses(capsys, tmp_path, data, "probes.5.direction", one_line=False)


def test_boolean_for_an_integer_plugin_field(tmp_path, capsys):
    data = mutated(RICH, "boundary", {"type": "dynamic", "layers": True})
    validate_refuses(capsys, tmp_path, data, "boundary.layers", one_line=False)


# ---- required fields --------------------------------------------------------------------------------
REQUIRED = ["name", "dx", "scene", "time", "time.end", "scene.0.lower", "scene.1.upper", "scene.2.points",
            "scene.3.points", "scene.4.still_water_level", "scene.4.segments.0.length",
            "wavemakers.0.period", "probes.2.lower", "probes.3.point", "probes.4.x",
            "probes.6.p0"]


@pytest.mark.parametrize("path", REQUIRED)
def test_required_field_removed(tmp_path, capsys, path):
    data = mutated(RICH, path, DELETE)
    validate_refuses(capsys, tmp_path, data, field_of(path), "required field is missing", one_line=False)


# ---- the file itself ------------------------------------------------------------------------------
BASE_TEXT = yaml.safe_dump(BASE, sort_keys=False)
DEEP = "[" * 100_000 + "]" * 100_000

FILE_CASES = {
    "duplicate top-level key": (BASE_TEXT + "dx: 0.03\n", ["key 'dx' is given twice", "lines 2 and"]),
    "duplicate nested key": (BASE_TEXT.replace("  end: 0.01\n", "  end: 0.01\n  end: 0.02\n"),
                             ["key 'end' is given twice"]),
    "duplicate key in a flow mapping": (BASE_TEXT.replace("- type: energy", "- {type: energy, type: front}")
                                        .replace("  interval: 0.01\n", "", 1), ["key 'type' is given twice"]),
    "duplicate key in a scene item": (BASE_TEXT.replace("  upper:\n  - 0.2", "  upper: [0.3, 0.2]\n  upper:\n  - 0.2"),
                                      ["key 'upper' is given twice"]),
    "100k-deep nesting as the file": (DEEP, ["nested too deeply"]),
    "100k-deep nesting as a value": (BASE_TEXT.replace("dx: 0.02", "dx: " + DEEP), ["nested too deeply"]),
    "binary garbage": (bytes(range(256)) * 8, ["not UTF-8"]),
    "non-UTF-8 byte in a value": (BASE_TEXT.replace("name: tank", "name: caf\udce9").encode("utf-8", "surrogateescape"),
                                  ["not UTF-8", "line 1"]),
    "non-UTF-8 byte in a comment": (("# r\udcf6hre\n" + BASE_TEXT).encode("utf-8", "surrogateescape"), ["not UTF-8"]),
    "UTF-16 file": (BASE_TEXT.encode("utf-16"), ["not UTF-8"]),
    "NUL byte": (BASE_TEXT.replace("name: tank", "name: ta\x00nk").encode(), ["cannot parse"]),
    "control character": (BASE_TEXT.replace("name: tank", "name: ta\x07nk").encode(), ["cannot parse"]),
    "unclosed list": ("name: [unclosed\n", ["cannot parse"]),
    "tab indentation": (BASE_TEXT.replace("  end: 0.01", "\tend: 0.01"), ["cannot parse"]),
    "empty file": ("", ["top level must be a mapping"]),
    "a list at the top level": ("- 1\n- 2\n", ["top level must be a mapping"]),
    "a number at the top level": ("3.5\n", ["top level must be a mapping"]),
    "unhashable key": ("[1, 2]: 3\n", ["cannot parse"]),
}


@pytest.mark.parametrize("case", list(FILE_CASES))
def test_bad_file(tmp_path, capsys, case):
    content, fragments = FILE_CASES[case]
    validate_refuses(capsys, tmp_path, content, "exp.yaml", *fragments)


@pytest.mark.parametrize("field", ["dx", "gravity", "scene", "probes", "viscosity", "unknown"])
def test_nesting_that_parses_is_refused_by_validation(tmp_path, capsys, field):
    text = yaml.safe_dump({k: v for k, v in BASE.items() if k != field}, sort_keys=False)
    validate_refuses(capsys, tmp_path, text + f"{field}: " + "[" * 400 + "]" * 400 + "\n", f"{field}",
                     one_line=False)


TOML_BASE = """name = "tank"
dx = 0.02
[[scene]]
type = "tank"
lower = [0, 0]
upper = [0.4, 0.4]
[[scene]]
type = "fluid_block"
lower = [0, 0]
upper = [0.2, 0.2]
[time]
end = 0.01
"""

TOML_CASES = {
    "duplicate key": (TOML_BASE.replace("dx = 0.02", "dx = 0.02\ndx = 0.03"), ["cannot parse"]),
    "100k-deep nesting": (TOML_BASE.replace("dx = 0.02", "dx = " + DEEP), ["nested too deeply"]),
    "nan": (TOML_BASE.replace("dx = 0.02", "dx = nan"), ["dx"]),
    "boolean for a number": (TOML_BASE.replace("dx = 0.02", "dx = true"), ["dx", "boolean"]),
    "binary garbage": (bytes(range(255, -1, -1)) * 8, ["not UTF-8"]),
}


@pytest.mark.parametrize("case", list(TOML_CASES))
def test_bad_toml(tmp_path, capsys, case):
    content, fragments = TOML_CASES[case]
    one_line = not any(f in ("dx",) for f in fragments)
    validate_refuses(capsys, tmp_path, content, "exp.toml", *fragments, name="exp.toml", one_line=one_line)


def test_file_over_the_size_limit(tmp_path, capsys):
    from sphframe.limits import MAX_FILE_BYTES

    text = BASE_TEXT + ("# padding\n" * (MAX_FILE_BYTES // 10 + 1))
    validate_refuses(capsys, tmp_path, text, "larger than", f"{MAX_FILE_BYTES:,} bytes")


@pytest.mark.skipif(not os.path.exists("/dev/zero"), reason="needs /dev/zero")
def test_endless_file_is_refused_as_not_a_regular_file(tmp_path, capsys):
    link = tmp_path / "zero.yaml"
    link.symlink_to("/dev/zero")
    refused(capsys, ["validate", link], "zero.yaml", "is a character device, not a regular file")


def test_directory_as_the_experiment(tmp_path, capsys):
    folder = tmp_path / "exp.yaml"
    folder.mkdir()
    refused(capsys, ["validate", folder], str(folder), "is a folder")
    refused(capsys, ["validate", tmp_path], str(tmp_path), "is a folder")


def test_missing_file_and_unknown_format(tmp_path, capsys):
    refused(capsys, ["validate", tmp_path / "nope.yaml"], "nope.yaml", "does not exist")
    refused(capsys, ["validate", write(tmp_path, BASE_TEXT, "exp.txt")], "exp.txt", "unknown experiment format")


@pytest.mark.skipif(os.geteuid() == 0, reason="root reads files whatever their permissions")
def test_unreadable_file(tmp_path, capsys):
    p = write(tmp_path, BASE_TEXT)
    p.chmod(0)
    refused(capsys, ["validate", p], "exp.yaml", "cannot read experiment file", "Permission denied")


def test_non_utf8_file_name(tmp_path, capsys):
    p = write(tmp_path, BASE_TEXT.replace("dx: 0.02", "dx: -1"), "caf\udce9.yaml")
    refused(capsys, ["validate", p], "dx:", one_line=False)


# ---- overrides --------------------------------------------------------------------------------
SET_CASES = {
    "non-UTF-8 value": ("name=caf\udce9", "--set name"),
    "nested too deeply": ("dx=" + DEEP, "nested too deeply"),
    "duplicate key in the value": ("time={end: 1, end: 2}", "key 'end' is given twice"),
    "unparseable value": ("dx=[1", "--set dx"),
    "no assignment": ("dx", "expected path.to.field=value"),
    "index out of range": ("scene.7.lower=[0, 0]", "not a valid index"),
    "into a value": ("dx.x=1", "is a value, not a section"),
    "append to a value": ("dx+=[0.1]", "dx is not a list"),
}


@pytest.mark.parametrize("case", list(SET_CASES))
def test_bad_override(tmp_path, capsys, case):
    assignment, fragment = SET_CASES[case]
    err = refused(capsys, ["validate", write(tmp_path, BASE), "--set", assignment], fragment)
    assert len(err) < 400, err


# ---- names, lists, intervals ----------------------------------------------------------------------
BAD_NAMES = ["../x", "/abs/x", "a/b", "a\\b", "..", ".", ".hidden", "-x", "x y", "caf\u00e9", "x" * 101, "",
             "x\ny"]


@pytest.mark.parametrize("name", BAD_NAMES, ids=[repr(n)[:20] for n in BAD_NAMES])
def test_name_must_be_a_plain_file_stem(tmp_path, capsys, name):
    validate_refuses(capsys, tmp_path, mutated(BASE, "name", name), "name:", one_line=False)


def test_name_of_another_type(tmp_path, capsys):
    validate_refuses(capsys, tmp_path, mutated(BASE, "name", 12), "name:", one_line=False)


LIST_CASES = {
    "10,001 gauge positions": ("probes.4.x", [2.0 + 1e-4 * i for i in range(10_001)], "probes.4.x"),
    "10,001 polygon points": ("scene.3.points", [[1.0 + 1e-5 * i, 0.1 * (i % 2)] for i in range(10_001)],
                              "scene.3.points"),
    "10,001 scene items": ("scene", [RICH["scene"][1]] * 10_001, "scene"),
    "10,001 flume bed points": ("scene.4", {"type": "flume", "still_water_level": 0.5,
                                            "bed": [[i * 0.01, 0.0] for i in range(10_001)]}, "scene.4.bed"),
    "flume arcs expanding past 10,000 bed vertices": (
        "scene.4.segments", [{"type": "flat", "length": 1.0}]
        + [{"type": "arc", "radius": 1.0, "angle": 360.0 * (-1) ** k} for k in range(200)], "scene.4"),
}


@pytest.mark.parametrize("case", list(LIST_CASES))
def test_list_too_long(tmp_path, capsys, case):
    path, value, fragment = LIST_CASES[case]
    validate_refuses(capsys, tmp_path, mutated(RICH, path, value), fragment, "10,000", one_line=False)


def test_many_invalid_items_are_summarised(tmp_path, capsys):
    err = validate_refuses(capsys, tmp_path, mutated(RICH, "probes.4.x", ["abc"] * 5000), "probes.4.x",
                           "... and 4980 more", one_line=False)
    assert err.count("\n") == 22


INTERVAL_CASES = {
    "output_interval 1e-15 s": ("time.output_interval", 1e-15, "time.output_interval"),
    "output_interval below 1e-6 s": ("time.output_interval", 5e-7, "shortest allowed interval"),
    "1e8 snapshots": ("time", {"end": 100.0, "output_interval": 1e-6}, "samples over time.end"),
    "probe interval 1e-300 s": ("probes.0.interval", 1e-300, "probes.0.interval"),
    "gauge interval 1e-7 s": ("probes.4.interval", 1e-7, "probes.4.interval"),
    "1e8 probe samples": ("time.end", 2e5, "probes.0.interval"),
}


@pytest.mark.parametrize("case", list(INTERVAL_CASES))
def test_sampling_interval_bounds(tmp_path, capsys, case):
    path, value, fragment = INTERVAL_CASES[case]
    data = mutated(RICH, path, value)
    if path == "time.end":
        data["time"]["output_interval"] = 1.0
    validate_refuses(capsys, tmp_path, data, fragment, one_line=False)


def test_user_probe_interval_is_bounded(tmp_path):
    from sphframe.experiment.config import ExperimentError, load_experiment
    from sphframe.interfaces import PluginConfig, Probe
    from sphframe.run.simulation import Simulation

    class TinyConfig(PluginConfig):
        type: Literal["tiny"] = "tiny"
        interval: float = 1e-300  # a user-code config without bounds

    class Tiny(Probe):
        type_name = "tiny"
        Config = TinyConfig

        def sample(self, sim):
            return (0.0,)

    with pytest.raises(ExperimentError, match="probe tiny: interval"):
        Simulation(load_experiment(write(tmp_path, BASE)), probes=[Tiny()])


PROBE_NAMES = ["", "a/b", ".."]


@pytest.mark.parametrize("name", PROBE_NAMES)
def test_probe_name_must_name_a_dataset(tmp_path, capsys, name):
    data = mutated(BASE, "probes.0.name", name)
    validate_refuses(capsys, tmp_path, data, "probes.0.name", one_line=False)


def test_wall_with_a_repeated_point(tmp_path, capsys):
    data = mutated(RICH, "scene.2.points", [[1.0, 0.0], [1.0, 0.0], [1.5, 0.5]])
    validate_refuses(capsys, tmp_path, data, "scene.2", "same point", one_line=False)


# ---- geometry that only the build can judge ---------------------------------------------------------
BUILD_CASES = {
    "fluid polygon outside the tank": (
        "scene.1", {"type": "fluid_polygon", "points": [[1.0, 0.0], [1.4, 0.0], [1.4, 0.3]]},
        ["scene.1 (fluid_polygon)", "move it inside"]),
    "fluid polygon on the dry side of a wall": (
        "scene", [{"type": "wall", "points": [[0.0, 0.0], [1.0, 0.0]]},
                  {"type": "fluid_polygon", "points": [[0.0, -0.5], [1.0, -0.5], [1.0, -0.1]]}],
        ["scene.1 (fluid_polygon)", "wet side"]),
    "fluid block outside the tank": (
        "scene.1", {"type": "fluid_block", "lower": [1.0, 0.0], "upper": [1.2, 0.2]}, ["scene.1 (fluid_block)"]),
    "dx = 1e-5 m": ("dx", 1e-5, ["dx = 1e-05 m", "e+08 particles", "GB of memory", "20,000,000"]),
    "1e7 m tank": ("scene.0.upper", [1e7, 0.4], ["particles", "wall", "use a larger dx"]),
    "1e300 m tank": ("scene.0.upper", [1e300, 1e300], ["particles", "GB of memory"]),
    "1e300 m fluid block": (
        "scene", [{"type": "fluid_block", "lower": [-1e300, -1e300], "upper": [1e300, 1e300]}],
        ["particles"]),
    "dx = 1e-300 m": ("dx", 1e-300, ["particles"]),
    "huge domain": ("domain", {"lower": [-1e300, -1e300], "upper": [1e300, 1e300]},
                    ["domain", "neighbour-search cells"]),
    "1e6 m domain": ("domain", {"lower": [-1e6, -1.0], "upper": [1e6, 1.0]}, ["neighbour-search cells"]),
    "sound speed 1e300 m/s": ("sound_speed", 1e300, ["Tait stiffness", "use physical values"]),
    "gravity 1e300 m/s^2": ("gravity", [0.0, -1e300], ["speed of sound c0"]),
    "rho0 1e308 kg/m^3": ("rho0", 1e308, ["Tait stiffness", "rho0"]),
}


@pytest.mark.parametrize("case", list(BUILD_CASES))
def test_build_refuses(tmp_path, capsys, case):
    path, value, fragments = BUILD_CASES[case]
    validate_refuses(capsys, tmp_path, mutated(BASE, path, value), *fragments, build=True)


FAR_WALLS = [{"type": "wall", "points": [[5e4, 5e4], [5e4 + 1.0, 5e4]]}]  # a 5e4 m box, few particles
BEFORE_BUILD = {
    "dx = 1e-5 m": (mutated(BASE, "dx", 1e-5), "particles"),
    "huge domain": (mutated(BASE, "domain", {"lower": [-1e300, -1e300], "upper": [1e300, 1e300]}), "cells"),
    "walls 5e4 m apart": (mutated(BASE, "scene", BASE["scene"] + FAR_WALLS), "cells"),
}


@pytest.mark.parametrize("case", list(BEFORE_BUILD))
def test_size_guards_run_before_any_allocation(tmp_path, monkeypatch, case):
    """The particle estimate and the cell count refuse the scene before the scene builder runs."""
    from sphframe.experiment import scene
    from sphframe.experiment.config import ExperimentError, load_experiment
    from sphframe.run.simulation import Simulation

    def never(*args, **kwargs):
        raise AssertionError("the scene was built")

    monkeypatch.setattr(scene, "build_particles", never)
    monkeypatch.setattr(scene, "lattice_block", never)
    data, fragment = BEFORE_BUILD[case]
    exp = load_experiment(write(tmp_path, data))
    with pytest.raises(ExperimentError, match=fragment):
        Simulation(exp)


def test_estimate_is_close_to_the_built_count(tmp_path):
    from sphframe.experiment.config import load_experiment
    from sphframe.experiment.scene import estimate_particles
    from sphframe.run.simulation import Simulation

    exp = load_experiment(write(tmp_path, mutated(BASE, "dx", 0.005)))
    sim = Simulation(exp)
    fluid, wall = estimate_particles(exp, sim.boundary, [])
    assert fluid == pytest.approx(sim.state.count(0), rel=0.05)
    assert fluid + wall == pytest.approx(sim.state.n, rel=0.05)


# ---- output paths (`run` refuses the file before the first step) ----------------------------------
def test_output_is_a_folder(tmp_path, capsys):
    p = write(tmp_path, BASE)
    folder = tmp_path / "out"
    folder.mkdir()
    refused(capsys, ["run", p, "-q", "-o", folder], str(folder), "is a folder")
    refused(capsys, ["run", p, "-q", "-o", folder, "--overwrite"], str(folder), "is a folder")


def test_output_path_in_the_experiment_is_a_folder(tmp_path, capsys):
    (tmp_path / "out").mkdir()
    p = write(tmp_path, {**BASE, "output": {"path": str(tmp_path / "out"), "overwrite": True}})
    refused(capsys, ["run", p, "-q"], "out", "is a folder")


def test_output_path_with_a_nul_character(tmp_path, capsys):
    p = write(tmp_path, BASE_TEXT + 'output: {path: "run\\0.h5"}\n')
    refused(capsys, ["validate", p], "output.path", "NUL", one_line=False)


def test_output_parent_is_a_file(tmp_path, capsys):
    p = write(tmp_path, BASE)
    (tmp_path / "file.txt").write_text("not a folder")
    target = tmp_path / "file.txt" / "sub" / "run.h5"
    refused(capsys, ["run", p, "-q", "-o", target], str(target), "is a file, not a folder")


def _unwritable_folder(tmp_path) -> Path:
    if os.geteuid() != 0:
        folder = tmp_path / "locked"
        folder.mkdir()
        folder.chmod(0o555)
        return folder
    if Path("/sys").is_dir():  # root writes anywhere but into sysfs
        return Path("/sys")
    pytest.skip("no unwritable folder for root")


def test_output_folder_not_writable(tmp_path, capsys):
    p = write(tmp_path, BASE)
    target = _unwritable_folder(tmp_path) / "run.h5"
    refused(capsys, ["run", p, "-q", "-o", target], str(target), "cannot create output file")


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes read-only files")
def test_read_only_target_with_overwrite(tmp_path, capsys):
    p = write(tmp_path, BASE)
    target = tmp_path / "run.h5"
    target.write_bytes(b"precious")
    target.chmod(0o444)
    refused(capsys, ["run", p, "-q", "-o", target, "--overwrite"], str(target), "Permission denied")
    assert target.read_bytes() == b"precious"


def test_h5py_refusing_the_target_is_reported(tmp_path, capsys, monkeypatch):
    """What a read-only target with --overwrite gives a user who is not root."""
    from sphframe.run import output

    def refuse(path, mode):
        raise PermissionError(errno.EACCES, "Unable to synchronously create file (unable to open file:\n"
                              f"name = '{path}', errno = 13)")

    monkeypatch.setattr(output.h5py, "File", refuse)
    p = write(tmp_path, BASE)
    refused(capsys, ["run", p, "-q", "-o", tmp_path / "run.h5", "--overwrite"], "run.h5", "Permission denied")


def test_existing_output_is_kept(tmp_path, capsys):
    p = write(tmp_path, BASE)
    (tmp_path / "tank.h5").write_bytes(b"precious")
    refused(capsys, ["run", p, "-q"], "tank.h5", "already exists")
    assert (tmp_path / "tank.h5").read_bytes() == b"precious"


def test_schema_output_is_a_folder(tmp_path, capsys):
    refused(capsys, ["schema", "-o", tmp_path], str(tmp_path), "cannot write")


# ---- analyse and render on files that are not sound runs ---------------------------------------------
def _run_file(path: Path) -> Path:
    """A small file with a run's layout: root attributes, particles, snapshots and a gauge probe."""
    rng = np.random.default_rng(0)
    with h5py.File(path, "w") as f:
        f.attrs.update(status="completed", experiment='{"name": "x"}', dx=0.01, rho0=1000.0)
        g = f.create_group("particles")
        g["kind"], g["pid"], g["mass"] = np.zeros(50, np.int8), np.arange(50), np.ones(50)
        for k in range(3):
            s = f.create_group(f"snapshots/{k:06d}")
            s.attrs.update(time=0.1 * k, step=k)
            s["pos"], s["vel"] = rng.random((2, 50)), rng.random((2, 50))
            s["rho"], s["pressure"] = np.ones(50), np.ones(50)
        ds = f.create_dataset("probes/gauge", data=np.column_stack([np.arange(100) * 0.01, rng.random(100)]))
        ds.attrs.update(columns='["time", "eta_x1"]', units='["s", "m"]', type="gauge", config="{}")
        f.create_group("meta")
    return path


def _spoil(raw: bytes, signature: bytes) -> bytes:
    """Overwrite every occurrence of an HDF5 structure's signature (and what follows it)."""
    b = bytearray(raw)
    i = b.find(signature)
    assert i >= 0, signature
    while i >= 0:
        b[i:i + len(signature) + 16] = b"\xff" * (len(signature) + 16)
        i = b.find(signature, i + 1)
    return bytes(b)


DAMAGE = {
    "B-tree": lambda raw: _spoil(raw, b"TREE"),
    "symbol table": lambda raw: _spoil(raw, b"SNOD"),
    "local heap": lambda raw: _spoil(raw, b"HEAP"),
    "attribute": lambda raw: _spoil(raw, b"columns"),
    "zeros in the middle": lambda raw: raw[:len(raw) // 2] + bytes(4096) + raw[len(raw) // 2 + 4096:],
    "truncated": lambda raw: raw[:len(raw) // 2],
    "not HDF5": lambda raw: b"hello, not a run\n",
    "empty": lambda raw: b"",
}
COMMANDS = {"analyse": ["analyse"], "render": ["render"], "render --probes": ["render", "--probes"]}
# damage that leaves what a command reads intact is not an error for it
INTACT = {("zeros in the middle", "analyse"), ("zeros in the middle", "render --probes"),
          ("attribute", "render")}
READ_CASES = [(d, c) for d in DAMAGE for c in COMMANDS if (d, c) not in INTACT]


@pytest.mark.parametrize("damage,command", READ_CASES, ids=[f"{d}-{c}" for d, c in READ_CASES])
def test_damaged_run_file(tmp_path, capsys, damage, command):
    raw = _run_file(tmp_path / "good.h5").read_bytes()
    bad = tmp_path / "bad.h5"
    bad.write_bytes(DAMAGE[damage](raw))
    argv = COMMANDS[command] + [bad] + (["-o", tmp_path / "frames"] if command.startswith("render") else [])
    refused(capsys, argv, str(bad))


@pytest.mark.parametrize("command", list(COMMANDS))
def test_run_file_is_a_folder_or_missing(tmp_path, capsys, command):
    refused(capsys, COMMANDS[command] + [tmp_path], str(tmp_path), "is a folder")
    refused(capsys, COMMANDS[command] + [tmp_path / "nope.h5"], "nope.h5", "does not exist")


def test_render_into_a_file(tmp_path, capsys):
    run = _run_file(tmp_path / "good.h5")
    (tmp_path / "frames").write_text("a file")
    refused(capsys, ["render", run, "-o", tmp_path / "frames"], "frames", "cannot create the output folder")


def test_read_probe_names_a_missing_probe(tmp_path):
    from sphframe.run.output import OutputError, read_probe

    run = _run_file(tmp_path / "good.h5")
    with pytest.raises(OutputError, match="no probe named 'nope'.*gauge"):
        read_probe(run, "nope")


# ---- one mechanism for every configuration model ------------------------------------------------------
def test_every_config_model_is_strict(registry):
    from sphframe.experiment import config, flume
    from sphframe.limits import StrictModel

    models = [m for fam in registry.plugins for m in registry.config_models(fam)]
    models += [config.FluidBlock, config.FluidPolygon, config.Wall, config.Tank, config.TimeSettings,
               config.Stability, config.Relaxation, config.Output, config.Domain, flume.Flume,
               flume.FlatSegment, flume.SlopeSegment, flume.VerticalSegment, flume.ArcSegment,
               config.experiment_model(registry)]
    for model in models:
        assert issubclass(model, StrictModel), model
        assert model.model_config.get("allow_inf_nan") is False, model
