"""Physics presets: an experiment starts from one (``preset:``; the file's own fields win), ``--method``
puts one on top of the file, every command takes the same names, and a preset's name is a label of the
fields it resolved to (not part of a run's identity)."""
from __future__ import annotations

from pathlib import Path

import pytest

from sphframe.cli import main
from sphframe.errors import ExperimentError
from sphframe.experiment.config import load_experiment, make_experiment
from sphframe.experiment.presets import DEFAULT_PRESET, PRESETS, Method, apply_preset, preset_layer

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
DAM = str(EXAMPLES / "dam_break_2d.yaml")
SCENE = [{"type": "tank", "lower": [0, 0], "upper": [1.0, 0.6]},
         {"type": "fluid_block", "lower": [0, 0], "upper": [0.4, 0.3]}]


def small(**fields):
    return make_experiment(name="t", dx=0.05, scene=SCENE, time={"end": 0.1, "output_interval": 0.1}, **fields)


@pytest.mark.parametrize("name", list(PRESETS))
def test_every_preset_validates_on_the_examples(name):
    for example in ("dam_break_2d.yaml", "saville_1to3.yaml", "dike_1to3_jonswap.yaml"):
        exp = load_experiment(EXAMPLES / example, Method.parse(name).overrides)
        assert exp.preset == name
    assert PRESETS[name].summary and PRESETS[name].evidence


def test_an_experiment_starts_from_its_preset_and_its_own_fields_win():
    exp = small(preset="recommended")
    assert (exp.kernel.type, exp.h_factor, exp.boundary.type, exp.density_diffusion) == ("wendland_c2", 1.1, "dynamic", 0.1)
    own = small(preset="recommended", kernel={"type": "quadratic"}, h_factor=1.0)
    assert (own.kernel.type, own.h_factor, own.boundary.type) == ("quadratic", 1.0, "dynamic")
    paper = small(preset="paper")
    assert (paper.kernel.type, paper.h_factor, paper.boundary.type, paper.density_diffusion) == \
        ("quadratic", 0.92, "repulsive", 0.0)
    assert small().preset == DEFAULT_PRESET


def test_sections_and_terms_merge_beneath_the_file():
    # a section of the same type (or none) is merged into the preset's; another type replaces it
    data = apply_preset({"preset": "recommended", "boundary": {"coefficient": 2.0}, "terms": [{"type": "xsph"}]})
    assert data["boundary"] == {"type": "dynamic", "coefficient": 2.0}
    kgc = apply_preset({"preset": "recommended_kgc", "terms": [{"type": "kernel_correction", "walls": False}]})
    assert kgc["terms"] == [{"type": "kernel_correction", "walls": False}]
    both = apply_preset({"preset": "recommended_kgc", "terms": [{"type": "xsph", "epsilon": 0.5}]})
    assert [t["type"] for t in both["terms"]] == ["kernel_correction", "xsph"]
    # the file gives density diffusion as a term itself: the preset's shorthand steps aside
    dd = apply_preset({"preset": "recommended", "terms": [{"type": "density_diffusion", "delta": 0.05}]})
    assert "density_diffusion" not in dd
    exp = small(preset="recommended", terms=[{"type": "density_diffusion", "delta": 0.05}])
    assert exp.terms[0].delta == 0.05


def test_method_goes_on_top_of_the_file():
    # the Saville file names the paper's physics itself: a preset: line would leave it, --method does not
    SAVILLE = EXAMPLES / "saville_1to3.yaml"
    assert load_experiment(SAVILLE, ["preset=recommended"]).kernel.type == "quadratic"
    exp = load_experiment(SAVILLE, Method.parse("recommended").overrides)
    assert (exp.preset, exp.kernel.type, exp.boundary.type) == ("recommended", "wendland_c2", "dynamic")
    back = load_experiment(EXAMPLES / "dike_1to3_jonswap.yaml", Method.parse("paper").overrides)
    assert (back.kernel.type, back.boundary.type, back.h_factor, back.density_diffusion) == \
        ("quadratic", "repulsive", 0.92, 0.0)


def test_a_preset_is_a_layer_of_assignments():
    assert preset_layer("recommended")["kernel"] == {"type": "wendland_c2"}
    assert preset_layer("recommended_kgc")["terms"] == [{"type": "kernel_correction"}]


def test_unknown_preset_is_one_line_listing_them(capsys):
    assert main(["run", DAM, "--method", "fastest"]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "--method 'fastest'" in err and all(n in err for n in PRESETS)
    assert main(["validate", DAM, "--set", "preset=fastest"]) == 2
    assert "preset: unknown preset 'fastest'" in capsys.readouterr().err
    with pytest.raises(ExperimentError, match="unknown preset"):
        small(preset="fastest")


def test_validate_and_presets_commands_say_the_physics(capsys):
    assert main(["validate", DAM, "--method", "recommended_kgc"]) == 0
    out = capsys.readouterr().out
    assert "preset recommended_kgc: wendland_c2 kernel (h_factor 1.1)" in out and "kernel_correction" in out
    assert main(["presets"]) == 0
    out = capsys.readouterr().out
    for preset in PRESETS.values():
        assert preset.name in out
    assert "(the default)" in out and "evidence:" in out


def test_the_preset_label_is_not_part_of_a_runs_identity():
    from sphframe.registry import get_registry
    from sphframe.run.checkpoint import experiment_changes
    from sphframe.studies.sweep import run_key

    # dbc is the paper's physics with dynamic walls: with repulsive walls set, the same fields as paper's
    labelled = load_experiment(DAM, ["preset=dbc", "boundary.type=repulsive"])
    plain = load_experiment(DAM, ["preset=paper"])
    assert labelled.preset != plain.preset
    assert run_key(labelled, get_registry()) == run_key(plain, get_registry())
    assert experiment_changes(labelled.model_dump_json(), plain.model_dump_json()) == []
    other = load_experiment(DAM, ["preset=dbc"])
    assert run_key(other, get_registry()) != run_key(plain, get_registry())
