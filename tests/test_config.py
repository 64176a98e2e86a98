"""Experiments as data: loading, overrides, schema, and clear errors for bad input."""
import json
import subprocess
import sys
import textwrap

import pytest

from sphframe.experiment.config import ExperimentError, apply_override, load_experiment, make_experiment, schema

GOOD = textwrap.dedent("""
    name: tank
    dx: 0.02
    scene:
      - {type: tank, lower: [0, 0], upper: [0.4, 0.4]}
      - {type: fluid_block, lower: [0, 0], upper: [0.2, 0.2]}
    probes:
      - {type: energy, interval: 0.01}
    time: {end: 0.01}
""")


def write(tmp_path, text, name="exp.yaml"):
    p = tmp_path / name
    p.write_text(text)
    return p


def test_good_file_validates_with_plugin_defaults(tmp_path):
    exp = load_experiment(write(tmp_path, GOOD))  # the default preset, `recommended_h15`
    assert exp.preset == "recommended_h15" and exp.kernel.type == "wendland_c2" and exp.viscosity.type == "sps"
    assert exp.h_factor == 1.5 and exp.boundary.layers == 5
    assert exp.boundary.type == "dynamic" and exp.integrator.type == "predictor_corrector"
    paper = load_experiment(write(tmp_path, GOOD), ["preset=paper"])
    assert paper.kernel.type == "quadratic" and paper.boundary.type == "repulsive" and paper.h_factor == 0.92
    assert exp.viscosity.cs == 0.12 and exp.viscosity.ci == 0.0066
    assert exp.xsph_epsilon == 0.0


def test_toml_and_yaml_give_the_same_experiment(tmp_path):
    toml = textwrap.dedent("""
        name = "tank"
        dx = 0.02
        [[scene]]
        type = "tank"
        lower = [0, 0]
        upper = [0.4, 0.4]
        [[scene]]
        type = "fluid_block"
        lower = [0, 0]
        upper = [0.2, 0.2]
        [[probes]]
        type = "energy"
        interval = 0.01
        [time]
        end = 0.01
    """)
    a = load_experiment(write(tmp_path, GOOD))
    b = load_experiment(write(tmp_path, toml, "exp.toml"))
    assert a.model_dump() == b.model_dump()


def test_overrides_are_validated_like_the_file(tmp_path):
    exp = load_experiment(write(tmp_path, GOOD), ["dx=0.01", "viscosity.type=artificial",
                                                  "viscosity.alpha=0.2", "scene.1.upper=[0.3, 0.2]"])
    assert exp.dx == 0.01 and exp.viscosity.alpha == 0.2 and exp.scene[1].upper == [0.3, 0.2]
    with pytest.raises(ExperimentError, match=r"viscosity\.alpha"):
        load_experiment(write(tmp_path, GOOD), ["viscosity.type=artificial", "viscosity.alpha=-1"])
    with pytest.raises(ExperimentError, match="not a valid index"):
        apply_override({"scene": [1]}, "scene.5.x=1")


def test_an_appending_override_keeps_the_list_and_adds_to_it():
    data = {"terms": [{"type": "sponge"}], "scene": [{"x": [1, 2]}]}
    apply_override(data, "terms+=[{type: kernel_correction}, {type: xsph}]")
    apply_override(data, "scene.0.x+=3")
    apply_override(data, "probes+=[{type: energy}]")  # absent: a new list
    assert data == {"terms": [{"type": "sponge"}, {"type": "kernel_correction"}, {"type": "xsph"}],
                    "scene": [{"x": [1, 2, 3]}], "probes": [{"type": "energy"}]}
    with pytest.raises(ExperimentError, match=r"dx\+=\.\.\.: dx is not a list"):
        apply_override({"dx": 0.1}, "dx+=0.2")


def test_python_api_builds_the_same_experiment(tmp_path):
    from sphframe.experiment.config import FluidBlock, Tank

    exp = make_experiment(name="tank", dx=0.02, scene=[Tank(lower=[0, 0], upper=[0.4, 0.4]),
                                                       FluidBlock(lower=[0, 0], upper=[0.2, 0.2])],
                          probes=[{"type": "energy", "interval": 0.01}], time={"end": 0.01})
    assert exp.model_dump() == load_experiment(write(tmp_path, GOOD)).model_dump()


def test_schema_is_exportable_and_carries_units():
    s = schema()
    text = json.dumps(s)
    assert "kg/m^3" in text and "(m)" in text and "(s)" in text
    props = s["properties"]
    assert {"kernel", "viscosity", "boundary", "integrator", "probes", "scene"} <= set(props)


BAD = [
    # (override or edit, expected fragment naming the field)
    (["kernel.type=gaussian_typo"], "kernel: unknown type 'gaussian_typo'"),
    (["dx=-0.01"], "dx: Input should be greater than 0"),
    (["dx=fine"], "dx: Input should be a valid number"),
    (["viscosity.cs=3"], "viscosity.cs (type sps)"),
    (["integrator.cfl=0"], "integrator.cfl (type predictor_corrector)"),
    (["time.end=-1"], "time.end"),
    (["gravity=[0, -9.81, 0]"], "gravity has 3 components"),
    (["scene.1.upper=[0.1]"], "scene.1"),
    (["scene.1.lower=[0.3, 0.3]"], "upper [0.2, 0.2] must exceed lower"),
    (["dx=0.15"], "dx = 0.15 m is too coarse for scene.1"),
    (["boundary.spacing_factor=5"], "boundary.spacing_factor (type dynamic)"),  # the default preset's walls
    (["probes.0.type=unknown_probe"], "probes.0: unknown type 'unknown_probe'"),
    (["colour=blue"], "colour: unknown field"),
    (["stability.density_max=0.5"], "stability.density_max"),
]


@pytest.mark.parametrize("overrides,fragment", BAD, ids=[b[1][:30] for b in BAD])
def test_bad_input_names_the_field(tmp_path, overrides, fragment):
    with pytest.raises(ExperimentError) as err:
        load_experiment(write(tmp_path, GOOD), overrides)
    assert fragment in str(err.value)


def test_missing_required_field(tmp_path):
    with pytest.raises(ExperimentError, match="time: required field is missing"):
        load_experiment(write(tmp_path, GOOD.replace("time: {end: 0.01}", "")))


def test_fluid_crossing_a_wall_is_rejected_at_build(tmp_path):
    from sphframe.run.simulation import Simulation

    exp = load_experiment(write(tmp_path, GOOD), ["scene.1.upper=[0.6, 0.2]"])
    with pytest.raises(ExperimentError, match=r"scene.1 \(fluid_block\) overlaps scene.0 \(tank\)"):
        Simulation(exp)


def test_unparseable_file(tmp_path):
    with pytest.raises(ExperimentError, match="cannot parse"):
        load_experiment(write(tmp_path, "name: [unclosed"))
    with pytest.raises(ExperimentError, match="does not exist"):
        load_experiment(tmp_path / "nope.yaml")


def test_cli_reports_errors_without_traceback(tmp_path):
    p = write(tmp_path, GOOD)
    out = subprocess.run([sys.executable, "-m", "sphframe.cli", "validate", str(p), "--set", "dx=-1",
                          "--set", "kernel.type=nope"], capture_output=True, text=True)
    assert out.returncode == 2
    assert "Traceback" not in out.stderr
    assert "dx:" in out.stderr and "kernel: unknown type 'nope'" in out.stderr


def test_existing_output_is_not_overwritten(tmp_path):
    p = write(tmp_path, GOOD)
    target = tmp_path / "tank.h5"
    target.write_bytes(b"precious results")
    out = subprocess.run([sys.executable, "-m", "sphframe.cli", "run", str(p), "-q"],
                         capture_output=True, text=True)
    assert out.returncode == 2 and "already exists" in out.stderr and "Traceback" not in out.stderr
    assert target.read_bytes() == b"precious results"
