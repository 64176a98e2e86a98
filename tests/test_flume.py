"""The flume primitive: the paper's geometries from named segments, water only below the still-water
level and seaward of the first place the bed reaches it, one wall polyline with the water on its
left, and validation errors that name the field and the fix.  Scenes are only built (no run)."""
from pathlib import Path

import numpy as np
import pytest

from sphframe.experiment.config import ExperimentError, expand_scene, load_experiment, make_experiment
from sphframe.experiment.flume import Flume
from sphframe.experiment.scene import points_in_polygon, segment_distance
from sphframe.run.simulation import Simulation

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"

# the paper's Table 1 (Didier & Neves 2010, case 3.1): ds, Rc, Lr, Ls (m)
TABLE_1 = [(0.75, 0.50, 22.50, 3.75), (0.75, 1.00, 22.50, 5.25), (1.50, 0.50, 15.00, 6.00),
           (1.50, 1.00, 15.00, 7.50)]


def saville(ds, Rc, flat=2.25, **extra):
    return dict(type="flume", still_water_level=3.0, segments=[
        {"type": "flat", "length": flat, "label": "flat"},
        {"type": "slope", "ratio": 10, "to_depth": ds, "label": "1:10 slope"},
        {"type": "slope", "ratio": 3, "to_freeboard": Rc, "label": "1:3 face"},
        {"type": "flat", "length": 1.0, "label": "crest"},
        {"type": "vertical", "height": -2.0, "label": "back"},
        {"type": "flat", "length": 3.0, "label": "reservoir"}], **extra)


@pytest.mark.parametrize("ds, Rc, Lr, Ls", TABLE_1)
def test_saville_slope_lengths_match_table_1(ds, Rc, Lr, Ls):
    f = Flume(**saville(ds, Rc))
    v = {label: (x, y) for label, x, y in f.vertices()}
    x_flat, y_flat = v["flat"]
    x_toe, y_toe = v["1:10 slope"]
    x_crest, y_crest = v["1:3 face"]
    assert x_toe - x_flat == pytest.approx(Lr, abs=1e-9)  # Lr = (3 - ds) * 10
    assert x_crest - x_toe == pytest.approx(Ls, abs=1e-9)  # Ls = (ds + Rc) * 3
    assert 3.0 - y_toe == pytest.approx(ds) and y_crest - 3.0 == pytest.approx(Rc)
    assert v["crest"] == pytest.approx((x_crest + 1.0, 3.0 + Rc))
    # the shoreline is on the 1:3 face, ds * 3 landward of the toe
    assert f.shoreline == pytest.approx(x_toe + 3.0 * ds)
    assert f.depth_at_paddle == 3.0


@pytest.fixture(scope="module")
def saville_sim():
    dx = 0.1
    exp = make_experiment(name="flume", preset="paper", dx=dx, scene=[saville(0.75, 0.5, behind_paddle=1.0)],
                          wavemakers=[{"type": "piston", "period": 4.73, "amplitude": 0.624}],
                          time={"end": 1.0})
    return Simulation(exp)


def test_water_only_below_swl_and_seaward_of_the_shoreline(saville_sim):
    sim = saville_sim
    s, dx = sim.state, sim.exp.dx
    flume = sim.exp.scene[0]
    f = s.kind == 0
    x, y = s.pos[0, f], s.pos[1, f]
    assert y.max() == pytest.approx(3.0 - 0.5 * dx)  # the lattice's top row sits dx/2 below the SWL
    assert x.min() > 0.0 and x.max() < flume.shoreline  # between the paddle and the shoreline
    # nothing in the reservoir behind the crest, nothing below the bed
    prof = flume.profile
    bed = np.interp(x, prof[:, 0], prof[:, 1])
    assert np.all(y - bed > 0.4 * dx)
    # the fill: the water area (polygon) / dx^2, less the particles clipped next to the bed
    poly = flume.water_polygon
    area = 0.5 * abs(np.dot(poly[:, 0], np.roll(poly[:, 1], -1)) - np.dot(poly[:, 1], np.roll(poly[:, 0], -1)))
    assert area == pytest.approx(2.25 * 3 + 22.5 * (3 + 0.75) / 2 + 0.75 * 2.25 / 2)
    assert 0.96 * area / dx**2 < f.sum() <= area / dx**2
    # still-water level and depth seen by the physics
    assert sim.ctx.still_water_level == 3.0 and sim.ctx.depth == pytest.approx(3.0)


def test_one_wall_polyline_with_the_water_on_its_left(saville_sim):
    sim = saville_sim
    flume = sim.exp.scene[0]
    prims = [p for k, p in expand_scene(sim.exp.scene)]
    assert [p.type for p in prims] == ["wall", "fluid_polygon"]
    wall = np.asarray(prims[0].points)
    # back wall top -> down behind the paddle -> bed -> end wall up; collinear vertices merged
    assert wall[0].tolist() == [-1.0, wall[0, 1]] and wall[1].tolist() == [-1.0, 0.0]
    assert wall[2].tolist() == [2.25, 0.0]  # the flat behind and in front of the paddle is one segment
    assert wall[-1, 0] == wall[-2, 0] and wall[-1, 1] > wall[-2, 1]
    # every fluid particle is on the left (wet side) of its nearest wall segment
    s = sim.state
    f = s.kind == 0
    px, py = s.pos[0, f], s.pos[1, f]
    best = np.full(px.shape, np.inf)
    side = np.zeros(px.shape)
    for a, b in zip(wall[:-1], wall[1:]):
        d, sd = segment_distance(px, py, a, b)
        closer = d < best
        best = np.where(closer, d, best)
        side = np.where(closer, sd, side)
    assert np.all(side > 0)
    # the wall particles' normals point into the water along the bed
    w = s.kind == 1
    on_flat = w & (np.abs(s.pos[1]) < 1e-9) & (s.pos[0] > 0.5) & (s.pos[0] < 2.0)
    assert on_flat.sum() > 5 and np.allclose(s.normal[:, on_flat].T, [0.0, 1.0])
    slope = w & (s.pos[0] > 5.0) & (s.pos[0] < 20.0)
    assert np.allclose(s.normal[:, slope].T, np.array([-1.0, 10.0]) / np.hypot(1, 10))
    assert flume.expand()[1].surface == 3.0


def test_polyline_bed_equals_segments():
    seg = Flume(**saville(1.5, 1.0, behind_paddle=1.0))
    poly = Flume(type="flume", still_water_level=3.0, bed=seg.profile.tolist())
    assert np.allclose(poly.wall_polyline, seg.wall_polyline)
    assert np.allclose(poly.water_polygon, seg.water_polygon)
    # a polyline that starts behind the paddle on a sloping stretch: the foot is interpolated
    p = Flume(type="flume", still_water_level=1.0, x0=1.0, bed=[[0, 0.2], [2, 0.0], [12, 1.5]])
    assert p.water_polygon[:2].tolist() == [[1.0, 1.0], [1.0, 0.1]]
    assert p.depth_at_paddle == pytest.approx(0.9)


def test_hollow_behind_a_dry_crest_stays_dry_and_a_submerged_one_connects():
    dry = Flume(type="flume", still_water_level=1.0, segments=[
        {"type": "flat", "length": 3}, {"type": "slope", "ratio": 2, "to_freeboard": 0.2},
        {"type": "slope", "ratio": 2, "to_depth": 0.5}, {"type": "flat", "length": 2}])
    assert dry.water_polygon[:, 0].max() == pytest.approx(3 + 2 * 1.0) == dry.shoreline
    wet = Flume(type="flume", still_water_level=1.0, segments=[
        {"type": "flat", "length": 3}, {"type": "slope", "ratio": 2, "to_depth": 0.2},
        {"type": "slope", "ratio": 2, "to_depth": 0.5}, {"type": "flat", "length": 2}])
    assert wet.shoreline is None
    assert wet.water_polygon[:, 0].max() == pytest.approx(3 + 1.6 + 0.6 + 2)


def test_recurve_arc_curls_back_seaward():
    f = Flume(type="flume", still_water_level=6.0, segments=[
        {"type": "flat", "length": 26}, {"type": "slope", "ratio": 3, "length": 21},
        {"type": "arc", "radius": 0.5, "angle": 180, "start_direction": 0, "label": "deflector"},
        {"type": "vertical", "height": 0.2}, {"type": "flat", "length": 1.0}])
    v = {label: (x, y) for label, x, y in f.vertices()}
    assert v["slope"] == pytest.approx((47.0, 7.0))  # 21 m at 1:3 rises 7 m: 1 m above the SWL
    assert v["deflector"] == pytest.approx((47.0, 8.0))  # a semicircle 1 m high
    prof = f.profile
    arc = prof[(prof[:, 1] > 7.0) & (prof[:, 1] < 8.0)]
    assert np.allclose(np.hypot(arc[:, 0] - 47.0, arc[:, 1] - 7.5), 0.5)
    assert arc[:, 0].max() == pytest.approx(47.5, abs=1e-3)  # bulges landward: concave to the sea
    assert f.shoreline == pytest.approx(26 + 18)


def test_flat_length_is_one_override(tmp_path):
    base = load_experiment(EXAMPLES / "saville_1to3.yaml")
    short = load_experiment(EXAMPLES / "saville_1to3.yaml", ["scene.0.segments.0.length=1.0"])
    db = {l: x for l, x, _ in base.scene[0].vertices()}
    ds = {l: x for l, x, _ in short.scene[0].vertices()}
    shift = db[next(iter(db))] - 1.0
    assert all(db[k] - ds[k] == pytest.approx(shift) for k in db)


@pytest.mark.parametrize("bad, words", [
    (dict(segments=[{"type": "flat", "length": 1}], bed=[[0, 0], [1, 0]]), ["segments", "bed"]),
    (dict(), ["segments", "bed"]),
    (dict(segments=[{"type": "slope", "ratio": 10, "rise": 1, "to_depth": 0.5}]), ["exactly one", "to_depth"]),
    (dict(segments=[{"type": "slope", "ratio": "1-10", "rise": 1}]), ["ratio", "V:H"]),
    (dict(segments=[{"type": "slope", "ratio": 0, "rise": 1}]), ["ratio", "vertical"]),
    (dict(segments=[{"type": "flat", "length": -2}]), ["length"]),
    (dict(segments=[{"type": "flat", "length": 5}], end_wall=False), ["end_wall"]),
    (dict(segments=[{"type": "flat", "length": 5}], wall_top=0.5), ["wall_top", "still-water"]),
    (dict(segments=[{"type": "flat", "length": 5}], bed_level=2.0), ["still_water_level", "bed_level"]),
    (dict(bed=[[1, 0], [5, 0], [6, 2]], x0=0.0), ["x0", "behind"]),
    (dict(bed=[[-1, 0], [5, 0], [6, 2]], behind_paddle=1.0), ["behind_paddle"]),
    (dict(segments=[{"type": "flat", "length": 5}, {"type": "arc", "radius": 1, "angle": 270},
                    {"type": "flat", "length": 5}]), ["crosses itself"]),
    (dict(segments=[{"type": "slope", "ratio": 10, "to_depth": 1.0}]), ["segments.0", "already"]),
])
def test_bad_flumes_name_the_field_and_the_fix(bad, words):
    item = dict(type="flume", still_water_level=1.0, **bad)
    with pytest.raises(ExperimentError) as err:
        make_experiment(name="bad", dx=0.05, scene=[item], time={"end": 1})
    msg = str(err.value)
    assert "scene.0" in msg
    for w in words:
        assert w in msg, msg


@pytest.mark.parametrize("name", ["saville_1to3.yaml", "lnec_2to3.yaml", "recurve_wall.yaml", "dike_1to3_jonswap.yaml"])
def test_examples_build(name):
    exp = load_experiment(EXAMPLES / name, ["dx=0.04"] if name in ("lnec_2to3.yaml", "dike_1to3_jonswap.yaml")
                          else ["dx=0.1"])
    sim = Simulation(exp)
    s = sim.state
    assert s.count(0) > 1000 and s.count(2) > 10
    f = s.kind == 0
    assert s.pos[1, f].max() < sim.ctx.still_water_level
    gauges = [p for p in sim.probes if p.type_name == "gauge"]
    assert gauges and all(np.allclose(g.sample(sim), 0.0) for g in gauges)


def test_dike_example_crest_freeboard_and_the_mansard_funke_triple():
    """The overtopping section is the crest's seaward edge, Rc = 0.05 m, and the gauges at 3.4 / 3.72 / 4.2 m
    keep Mansard & Funke's spacing rules at the target's peak wavelength."""
    from sphframe.analysis import linear
    from sphframe.analysis.spectra import mansard_funke_spacing

    exp = load_experiment(EXAMPLES / "dike_1to3_jonswap.yaml")
    flume = exp.scene[0]
    xs, ys = flume.profile[:, 0], flume.profile[:, 1]
    over = next(p for p in exp.probes if p.type == "overtopping")
    crest = float(np.interp(over.x, xs, ys))
    assert crest - flume.still_water_level == pytest.approx(0.05)
    assert float(np.interp(over.x - 1e-6, xs, ys)) < crest  # seaward of the section: the 1:3 face rising
    assert float(np.interp(over.x + 0.1, xs, ys)) == pytest.approx(crest)  # landward: the flat crest
    wm = exp.wavemakers[0]
    lp = linear.wavelength(wm.tp, flume.still_water_level - ys[0])
    gauge = next(p for p in exp.probes if p.type == "gauge")
    x1, x2, x3 = gauge.x[1:4]
    assert mansard_funke_spacing(x2 - x1, x3 - x1, lp) == []
    assert gauge.x[-1] == pytest.approx(xs[np.argmax(np.diff(ys) > 0)])  # the last gauge at the toe


def test_lnec_gauges_are_measured_from_the_ramp_start():
    exp = load_experiment(EXAMPLES / "lnec_2to3.yaml")
    flume = exp.scene[0]
    v = flume.vertices()
    ramp_start = v[0][1]  # end of the flat = start of the 1:20 ramp
    assert ramp_start - flume.x0 == pytest.approx(10.0)
    gauge = next(p for p in exp.probes if p.type == "gauge")
    assert np.allclose(np.asarray(gauge.x) - ramp_start, [9.5, 10.0, 10.5, 11.0])
    # the ramp reaches the toe at 0.216 m depth after 18.675 m, the crest is 1.684 m above the floor
    assert v[1][1] - ramp_start == pytest.approx(18.675) and 1.15 - v[1][2] == pytest.approx(0.216, abs=1e-3)
    assert v[2][2] == pytest.approx(1.684) and v[2][2] - 1.15 == pytest.approx(0.534)


# the overrides documented in the header of examples/saville_1to3.yaml, and the crest start they give
CONFIGS = {
    1: ([], 28.5),
    2: (["scene.0.segments.2.to_freeboard=1.0"], 30.0),
    3: (["scene.0.segments.1.to_depth=1.5"], 23.25),
    4: (["scene.0.segments.1.to_depth=1.5", "scene.0.segments.2.to_freeboard=1.0"], 24.75),
}


@pytest.mark.parametrize("config", sorted(CONFIGS))
def test_saville_example_configurations(config):
    sets, crest_start = CONFIGS[config]
    ds, Rc = TABLE_1[config - 1][:2]
    exp = load_experiment(EXAMPLES / "saville_1to3.yaml", sets + [f"probes.1.x={crest_start}"])
    v = {label: (x, y) for label, x, y in exp.scene[0].vertices()}
    assert v["face"] == pytest.approx((crest_start, 3.0 + Rc))
    assert v["foreshore"][1] == pytest.approx(3.0 - ds)
    assert exp.probes[1].type == "overtopping" and exp.probes[1].x == crest_start


def test_saville_example_runs(tmp_path):
    """A few steps of the coarse quick-look variant: the scene, the paddle and every probe work."""
    from sphframe.run.output import read_probe

    out = tmp_path / "saville.h5"
    exp = load_experiment(EXAMPLES / "saville_1to3.yaml", ["dx=0.1", "time.max_steps=10", f"output.path={out}"])
    sim = Simulation(exp)
    result = sim.run()
    assert result.steps == 10
    cols, data = read_probe(out, "gauges")
    assert cols == ["time", "eta_x1.5", "eta_x6", "eta_x12", "eta_x18"]
    assert np.abs(data[:, 1:]).max() < 0.1 * exp.dx
