"""Accuracy-against-cost study: method parsing, the Pareto front, and one tiny end-to-end study."""
import csv

import numpy as np
import pytest

from sphframe.studies.study import PRESETS, Method, pareto_front, run_study


def test_method_parsing():
    assert Method.parse("paper").overrides == [*PRESETS["paper"].assignments, "preset=paper"]
    m = Method.parse("mine:kernel.type=wendland_c2, viscosity.type=artificial")
    assert m.name == "mine" and m.overrides == ["kernel.type=wendland_c2", "viscosity.type=artificial"]
    with pytest.raises(ValueError, match="unknown preset"):
        Method.parse("nonsense")


def test_pareto_front_keeps_only_undominated_points():
    rows = [dict(wall_s=1, error=0.5), dict(wall_s=2, error=0.2), dict(wall_s=3, error=0.3),
            dict(wall_s=4, error=0.1), dict(wall_s=5, error=np.nan)]
    assert pareto_front(rows) == [0, 1, 3]


def test_still_water_study_writes_csv_and_chart(tmp_path):
    rows, csv_path, png = run_study("still_water", [8], [Method.parse("dbc_artificial")], tmp_path,
                                    log=lambda *a: None)
    assert rows[0]["status"] == "completed" and np.isfinite(rows[0]["error"])
    assert rows[0]["error"] < 0.3 and rows[0]["wall_s"] > 0
    with open(csv_path) as f:
        assert list(csv.DictReader(f))[0]["method"] == "dbc_artificial"
    assert png.stat().st_size > 10_000


def test_every_preset_and_scene_builds_a_valid_experiment():
    """Presets are overrides of the scenes' experiments: each must validate against every scene (a
    renamed field would otherwise surface only minutes into a study)."""
    from sphframe.studies.study import PRESETS, SCENES, study_sweep
    from sphframe.studies.sweep import expand, prepare

    for scene in SCENES:
        spec = study_sweep(scene, [10], [Method.parse(name) for name in PRESETS])
        points = expand(spec)
        prepare(points, spec, ".")
        assert len(points) == len(PRESETS)
        assert [p.error for p in points] == [""] * len(PRESETS)
    spec = study_sweep("saville", [20], [Method.parse("paper")])
    (point,) = expand(spec)
    prepare([point], spec, ".")
    exp = point.experiment
    assert exp.dx == pytest.approx(0.05) and exp.time.end >= 43.0  # the paper's dx; waves 2-6 end by 42.6 s


def test_command_line_offers_every_scene_and_preset():
    from sphframe.cli import build_parser
    from sphframe.studies.study import PRESETS, SCENES

    parser = build_parser()
    for scene in SCENES:
        assert parser.parse_args(["study", scene]).scene == scene
    study = next(a for a in parser._subparsers._group_actions[0].choices["study"]._actions
                 if "--method" in a.option_strings)
    assert all(name in study.help for name in PRESETS)
