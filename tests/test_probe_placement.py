"""Probes checked where they stand, when the experiment is validated (sphframe.experiment.geometry and
the probes' check_placement hooks) and the breaking-limit warning of the paddles.  Validation only:
no particle is built, nothing is compiled."""
import math
import warnings

import pytest

from conftest import ROOT
from sphframe.analysis import linear
from sphframe.errors import ExperimentError, SetupWarning
from sphframe.experiment.config import load_experiment, make_experiment
from sphframe.experiment.geometry import SceneGeometry

SAVILLE = ROOT / "examples" / "saville_1to3.yaml"
CONFIG_3 = ["scene.0.segments.1.to_depth=1.5"]

# a 0.4 m deep flume: 2 m flat, a 1:2 slope up to 0.2 m above the water, a vertical end wall
FLUME = {"type": "flume", "still_water_level": 0.4, "behind_paddle": 0.4,
         "segments": [{"type": "flat", "length": 2.0, "label": "flat"},
                      {"type": "slope", "ratio": 2, "to_freeboard": 0.2, "label": "face"},
                      {"type": "flat", "length": 0.5, "label": "crest"}]}
TANK = [{"type": "tank", "lower": [0, 0], "upper": [1.0, 0.6]},
        {"type": "fluid_block", "lower": [0, 0], "upper": [1.0, 0.4]}]
PISTON = {"type": "piston", "x": 0.0, "period": 1.5, "height": 0.05}


def experiment(probes, scene=None, wavemakers=(PISTON,), **fields):
    return make_experiment(name="placed", dx=0.025, scene=scene or [FLUME], wavemakers=list(wavemakers),
                           probes=probes, time={"end": 1.0}, **fields)


def refused(probe, **kw) -> str:
    with pytest.raises(ExperimentError) as exc:
        experiment([probe], **kw)
    line = str(exc.value).splitlines()[-1]
    assert "probes.0 (type " + probe["type"] + "): " in line
    return line


# ---- wall_force -----------------------------------------------------------------------------------
def test_a_wall_force_segment_in_open_water_is_refused():
    line = refused({"type": "wall_force", "p0": [1.0, 0.1], "p1": [1.0, 0.3]})
    assert "is not on a wall: its point [1, 0.1] m is in the open water, 0.1 m from scene.0 (flume)" in line
    assert "p0: [1, 0], p1: [1, 0] (the nearest wall points)" in line  # the bed under it


def test_a_wall_force_segment_half_below_the_bed_is_refused():
    # the tank's right wall from 0.2 m below its bottom to 0.2 m above it
    line = refused({"type": "wall_force", "p0": [1.0, -0.2], "p1": [1.0, 0.2]}, scene=TANK, wavemakers=())
    assert "[1, -0.2] m is below the bed, 0.2 m from scene.0 (tank)" in line and "p0: [1, 0]" in line  # the nearest wall point of p0: the corner


def test_a_wall_force_segment_walked_against_the_wall_is_refused_and_one_on_it_accepted():
    line = refused({"type": "wall_force", "p0": [1.0, 0.4], "p1": [1.0, 0.0]}, scene=TANK, wavemakers=())
    assert "runs against scene.0 (tank)" in line and "swap p0 and p1" in line
    exp = experiment([{"type": "wall_force", "p0": [0.0, 0.4], "p1": [0.0, 0.0]},     # down the left wall
                      {"type": "wall_force", "p0": [0.0, 0.0], "p1": [1.0, 0.0]},     # the bottom
                      {"type": "wall_force", "p0": [1.01, 0.0], "p1": [1.01, 0.4]}],  # up the right, 0.4 dx off
                     scene=TANK, wavemakers=())
    assert len(exp.probes) == 3


# ---- gauges ---------------------------------------------------------------------------------------
def test_a_gauge_inside_its_window_of_the_paddle_is_refused():
    line = refused({"type": "gauge", "x": [0.05, 1.0]})
    assert "0.05 m from the paddle wavemakers.0 (piston)" in line and "move it to x >= 0.1 m" in line


def test_a_gauge_out_of_the_water_is_refused():
    line = refused({"type": "gauge", "x": [1.0, 2.9]})  # on the dry crest, past the shoreline at 2.8 m
    assert "x = 2.9 m is not in the water at rest" in line and "0 to 2.8 m" in line


def test_a_gauge_inside_its_window_of_a_wall_is_refused():
    line = refused({"type": "gauge", "x": [0.95], "window": 0.1}, scene=TANK, wavemakers=())
    assert "from the wall of scene.0 (tank) at x = 1 m" in line and "x <= 0.9 m" in line


def test_gauges_in_the_water_clear_of_walls_and_paddles_are_accepted():
    exp = experiment([{"type": "gauge", "x": [0.1, 1.0, 2.5]}])  # 2.5 m: on the face, 0.15 m deep
    assert exp.probes[0].x == [0.1, 1.0, 2.5]


# ---- overtopping ----------------------------------------------------------------------------------
def test_an_overtopping_section_needs_x_or_the_segment_it_crosses():
    line = refused({"type": "overtopping"})
    assert "give x (m), the section's position, or at: the label of the flume segment" in line
    assert experiment([{"type": "overtopping", "at": "crest"}]).probes[0].x == pytest.approx(3.2)


def test_an_overtopping_section_left_in_the_reservoir_is_refused():
    # Saville configuration 3 with configuration 1's section, x = 28.5 m
    with pytest.raises(ExperimentError) as exc:
        load_experiment(SAVILLE, CONFIG_3 + ["probes.1.at=null", "probes.1.x=28.5"])
    line = str(exc.value).splitlines()[-1]
    assert "probes.1 (type overtopping): x = 28.5 m stands over a dry hollow" in line
    assert "at: crest (its seaward edge is x = 23.25 m)" in line


def test_an_overtopping_section_not_on_the_segment_it_names_is_refused():
    with pytest.raises(ExperimentError, match=r"x = 28.5 m is not on segment 'crest' of scene.0 "
                                              r"\(x = 23.25 to 24.25 m\)"):
        load_experiment(SAVILLE, CONFIG_3 + ["probes.1.x=28.5"])
    with pytest.raises(ExperimentError, match=r"at: 'top' names no flume segment \(labels: flat, "
                                              r"foreshore, face, crest, back, reservoir\)"):
        load_experiment(SAVILLE, ["probes.1.at=top"])


@pytest.mark.parametrize("sets, x", [([], 28.5), (["scene.0.segments.2.to_freeboard=1.0"], 30.0),
                                     (CONFIG_3, 23.25), (CONFIG_3 + ["scene.0.segments.2.to_freeboard=1.0"], 24.75)])
def test_the_saville_section_follows_the_crest_in_all_four_configurations(sets, x):
    exp = load_experiment(SAVILLE, sets)
    assert exp.probes[1].x == pytest.approx(x) and exp.probes[1].at == "crest"
    assert load_experiment(SAVILLE, sets + [f"probes.1.x={x}"]).probes[1].x == pytest.approx(x)


def test_the_cli_refuses_a_misplaced_probe_in_one_line(capsys):
    from sphframe.cli import main

    assert main(["validate", str(SAVILLE), "--set", "probes.0.x=[0.05, 6.0]"]) == 2
    err = capsys.readouterr().err
    assert "Traceback" not in err and "probes.0 (type gauge): the gauge at x = 0.05 m" in err


def test_the_geometry_of_a_flume():
    exp = experiment([])
    g = SceneGeometry(exp)
    assert g.still_water_level == 0.4 and g.paddles == [("wavemakers.0 (piston)", 0.0)]
    assert g.depth_at(1.0) == pytest.approx(0.4) and g.depth_at(2.4) == pytest.approx(0.2)
    assert g.depth_at(2.9) == 0.0 and g.solid_top(2.9) == pytest.approx(0.45)  # on the 1:2 face
    assert g.water_spans() == [(0.0, pytest.approx(2.8))]
    span = g.segment("crest")
    assert (span.x_from, span.x_to) == (pytest.approx(3.2), pytest.approx(3.7))


# ---- the breaking limit -----------------------------------------------------------------------------
def paddle(**config):
    from sphframe.core.context import BuildContext
    from sphframe.registry import get_registry

    cls = get_registry().get("wavemaker", config["type"])
    ctx = BuildContext(dim=2, dx=0.025, h=0.03, rho0=1000.0, c0=20.0, gamma=7.0, gravity=(0.0, -9.81, 0.0),
                       still_water_level=0.4, depth=0.4, support=0.06)
    return cls(cls.Config(**config)), ctx


def test_a_wave_above_the_breaking_limit_of_its_depth_warns_at_start():
    wm, ctx = paddle(type="piston", x=0.0, period=1.5, height=0.5)
    with pytest.warns(SetupWarning) as caught:
        wm.rest_polyline(ctx)
        wm.rest_polyline(ctx)  # built twice: warned once
    assert len(caught) == 1
    text = str(caught[0].message)
    assert "H = 0.5 m is above the breaking limit at the paddle's depth 0.4 m" in text
    k = linear.wavenumber(1.5, 0.4)
    limit = 0.142 * 2 * math.pi / k * math.tanh(0.4 * k)  # 0.89 h in shallow water; here kh = 0.96
    assert f"Miche's H_max = 0.142 L tanh(kh) = {limit:.3g} m" in text and limit == pytest.approx(0.277, abs=1e-3)
    assert f"set height: {0.9 * limit:.3g} (90 % of the limit)" in text
    wm, ctx = paddle(type="piston", x=0.0, period=1.5, height=0.1)
    with warnings.catch_warnings():
        warnings.simplefilter("error", SetupWarning)
        wm.rest_polyline(ctx)


def test_an_irregular_sea_above_the_breaking_limit_warns_with_its_hm0():
    wm, ctx = paddle(type="irregular_piston", x=0.0, spectrum="jonswap", hm0=0.5, tp=1.5)
    with pytest.warns(SetupWarning, match=r"Hm0 = 0.5 m is above the breaking limit .* set hm0: 0.249"):
        wm.rest_polyline(ctx)


def test_the_cli_prints_a_setup_warning_as_one_line(capsys):
    from sphframe.cli import _one_line_setup_warnings

    with warnings.catch_warnings():
        warnings.simplefilter("always")
        _one_line_setup_warnings()
        warnings.warn("a wave above its breaking limit", SetupWarning)
    assert capsys.readouterr().err == "warning: a wave above its breaking limit\n"


def test_a_section_placed_by_its_segment_is_the_same_run_as_one_given_its_x():
    from sphframe.registry import get_registry
    from sphframe.studies.sweep import run_key

    registry = get_registry()
    by_label = load_experiment(SAVILLE)  # at: crest
    by_x = load_experiment(SAVILLE, ["probes.1.at=null", "probes.1.x=28.5"])
    assert run_key(by_label, registry, with_code=False) == run_key(by_x, registry, with_code=False)
    moved = load_experiment(SAVILLE, ["probes.1.at=null", "probes.1.x=28.6"])
    assert run_key(moved, registry, with_code=False) != run_key(by_x, registry, with_code=False)
