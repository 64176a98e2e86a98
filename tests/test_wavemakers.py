"""Wavemakers: design (stroke from Biesel's transfer functions, the paper's 0.624 m piston), compiled
kinematics (velocity = d position / dt, normals perpendicular to the face, the flap's rotation, the
flexible paddle's cosh profile, Madsen's second-order term), configuration errors, and a flume run
in which each paddle makes the linear-theory wave height."""
import math

import numpy as np
import pytest

from sphframe.analysis import linear
from sphframe.experiment.config import ExperimentError, make_experiment
from sphframe.core.context import BuildContext
from sphframe.registry import get_registry


def context(depth=3.0, swl=3.0):
    return BuildContext(dim=2, dx=0.05, h=0.065, rho0=1000.0, c0=50.0, gamma=7.0,
                        gravity=(0.0, -9.81, 0.0), still_water_level=swl, depth=depth, support=0.13)


def paddle(kind, **cfg):
    cls = get_registry().get("wavemaker", kind)
    return cls(cls.Config(type=kind, **cfg))


# ---- design ------------------------------------------------------------------------------------
def test_paper_piston_amplitude_makes_one_metre_waves():
    """Case 3.1: a 0.624 m piston amplitude at h = 3 m, T = 4.73 s gives H = 1.0 m (kh = 0.81)."""
    d = paddle("piston", period=4.73, amplitude=0.624).design(context())
    assert d.height == pytest.approx(1.0, abs=2e-3)
    assert d.kh == pytest.approx(0.8075, abs=1e-3) and d.wavelength == pytest.approx(23.34, abs=0.01)
    back = paddle("piston", period=4.73, height=1.0).design(context())
    assert back.amplitude == pytest.approx(0.624, abs=1e-3)
    assert back.stroke == pytest.approx(linear.stroke_for_height(1.0, 4.73, 3.0))


@pytest.mark.parametrize("kind, extra, ratio", [
    ("piston", {}, lambda kh, h: linear.piston_transfer(kh)),
    ("flap", {}, lambda kh, h: linear.flap_transfer(kh)),
    ("flap", {"hinge_below_bed": 1.5}, lambda kh, h: linear.piston_flap_transfer(kh, h, 1.5)),
    ("flexible", {}, lambda kh, h: math.tanh(kh)),  # Biesel's integral over the cosh profile
])
def test_transfer_functions(kind, extra, ratio):
    for T in (2.0, 4.73, 9.0):
        d = paddle(kind, period=T, height=0.5, **extra).design(context())
        assert d.transfer == pytest.approx(ratio(d.kh, 3.0), rel=1e-9)
        assert d.stroke == pytest.approx(0.5 / d.transfer, rel=1e-9)
        assert d.height == pytest.approx(0.5)
        s = paddle(kind, period=T, stroke=d.stroke, **extra).design(context())
        assert s.height == pytest.approx(0.5) and s.amplitude == pytest.approx(d.stroke / 2)


def test_summary_and_defaults():
    wm = paddle("piston", period=4.73, amplitude=0.624, second_order=True)
    ctx = context(depth=3.0, swl=3.5)  # bed at 0.5 m
    s = wm.summary(ctx)
    for key in ("stroke", "amplitude", "height", "k", "wavelength", "kh", "transfer", "second_order_amplitude"):
        assert key in s
    a2, valid = linear.madsen_second_order_amplitude(s["height"], 4.73, 3.0)
    assert valid and s["second_order_amplitude"] == pytest.approx(a2)
    # the face goes from the top down to the bed: the water (+x) is on the left of the walk
    line = wm.rest_polyline(ctx)
    assert line.tolist() == [[0.0, 3.5 + max(1.5, 1.5 * s["height"])], [0.0, 0.5]]


def test_explicit_depth_and_top_place_the_face():
    wm = paddle("flap", period=2.0, height=0.2, x=1.0, depth=1.0, top=4.0)
    assert wm.rest_polyline(context(depth=3.0, swl=3.5)).tolist() == [[1.0, 4.0], [1.0, 2.5]]


# ---- kinematics --------------------------------------------------------------------------------
def _fd(kin, t, x0, y0, e=1e-6):
    a, b = kin(t + e, x0, y0, 0.0), kin(t - e, x0, y0, 0.0)
    return (a[0] - b[0]) / (2 * e), (a[1] - b[1]) / (2 * e)


def _tangent(kin, t, x0, y0, e=1e-5):
    a, b = kin(t, x0, y0 + e, 0.0), kin(t, x0, y0 - e, 0.0)
    v = np.array([a[0] - b[0], a[1] - b[1]])
    return v / np.hypot(*v)


@pytest.mark.parametrize("kind, extra", [("piston", {}), ("piston", {"second_order": True}),
                                         ("flap", {}), ("flap", {"hinge_below_bed": 1.0}), ("flexible", {})])
def test_velocity_is_the_rate_of_position_and_normals_are_perpendicular(kind, extra):
    wm = paddle(kind, period=4.73, height=1.0, ramp_periods=2, **extra)
    ctx = context()
    kin = wm.build(ctx)
    for t in (0.0, 0.7, 4.0, 9.0, 13.1, 30.2):  # inside and after the 9.46 s ramp
        for y0 in (0.0, 0.8, 2.2, 2.9, 3.6):  # below the SWL and above it (y0 = SWL is a kink of the profile)
            x, y, _, u, v, _, nx, ny, _ = kin(t, 0.0, y0, 0.0)
            fu, fv = _fd(kin, t, 0.0, y0)
            assert u == pytest.approx(fu, abs=1e-6) and v == pytest.approx(fv, abs=1e-6)
            assert math.hypot(nx, ny) == pytest.approx(1.0)
            assert abs(np.dot([nx, ny], _tangent(kin, t, 0.0, y0))) < 1e-6
            assert nx > 0.8  # into the water, +x
    # at rest at t = 0, on the rest line
    assert kin(0.0, 0.0, 1.0, 0.0)[:5] == pytest.approx((0.0, 1.0, 0.0, 0.0, 0.0))


def test_piston_motion():
    wm = paddle("piston", period=2.0, amplitude=0.1, ramp_periods=1)
    kin = wm.build(context(depth=1.0, swl=1.0))
    for t in (2.3, 3.1, 5.77):  # after the ramp: X = A sin wt at every height
        for y0 in (0.0, 0.5, 1.2):
            assert kin(t, 0.0, y0, 0.0)[0] == pytest.approx(0.1 * math.sin(math.pi * t))
    # half-cosine ramp over one period (2 s): envelope (1 - cos(pi t / 2)) / 2
    for t in (0.25, 0.5, 1.0, 1.5):
        envelope = 0.5 * (1 - math.cos(math.pi * t / 2.0))
        assert kin(t, 0.0, 0.5, 0.0)[0] == pytest.approx(envelope * 0.1 * math.sin(math.pi * t))
    # Madsen: + a2 sin 2wt
    wm2 = paddle("piston", period=2.0, amplitude=0.1, ramp_periods=1, second_order=True)
    ctx = context(depth=1.0, swl=1.0)
    a2 = wm2.design(ctx).second_order_amplitude
    assert abs(a2) > 1e-5
    kin2 = wm2.build(ctx)
    t = 3.3
    assert kin2(t, 0.0, 0.2, 0.0)[0] == pytest.approx(0.1 * math.sin(math.pi * t) + a2 * math.sin(2 * math.pi * t))


def test_flap_rotates_about_its_hinge():
    l = 0.5
    wm = paddle("flap", period=2.0, amplitude=0.2, ramp_periods=0, hinge_below_bed=l)
    kin = wm.build(context(depth=1.0, swl=1.0))
    for t in (0.3, 0.5, 1.4):
        xs = 0.2 * math.sin(math.pi * t)
        swl_point = kin(t, 0.0, 1.0, 0.0)
        assert swl_point[0] == pytest.approx(xs)  # the SWL point moves by exactly X(t)
        for y0 in (0.0, 0.4, 1.0, 1.5):
            x, y = kin(t, 0.0, y0, 0.0)[:2]
            assert math.hypot(x, y + l) == pytest.approx(y0 + l)  # distance to the hinge kept
            assert x == pytest.approx(xs * (y0 + l) / (1.0 + l))  # a straight, rotated face


def test_flexible_follows_the_linear_velocity_profile():
    T, h = 2.0, 1.0
    wm = paddle("flexible", period=T, height=0.1, ramp_periods=0)
    ctx = context(depth=h, swl=h)
    kin = wm.build(ctx)
    d = wm.design(ctx)
    t = T  # X = A sin wt: the paddle's velocity is maximal after whole periods
    z = np.linspace(-h, -0.05, 8)  # up from the SWL
    u = np.array([kin(t, 0.0, h + zi, 0.0)[3] for zi in z])
    assert np.allclose(u, linear.linear_velocity_profile(d.height, T, h, z), rtol=1e-9)
    assert kin(t, 0.0, 1.4, 0.0)[3] == pytest.approx(d.amplitude * d.omega)  # rigid above the SWL


# ---- configuration errors ----------------------------------------------------------------------
SCENE = [{"type": "flume", "still_water_level": 0.5, "segments": [{"type": "flat", "length": 3.0}]}]


@pytest.mark.parametrize("wm, words", [
    ({"type": "piston", "period": 2.0}, ["exactly one of height", "none"]),
    ({"type": "piston", "period": 2.0, "height": 0.1, "amplitude": 0.05}, ["exactly one", "height and amplitude"]),
    ({"type": "flap", "period": 2.0, "height": 0.1, "second_order": True}, ["piston only", "type: piston"]),
    ({"type": "piston", "period": 10.0, "height": 0.3, "depth": 0.5, "second_order": True},
     ["second_order", "26.3", "second_order: false"]),
    ({"type": "piston", "period": -1.0, "height": 0.1}, ["period"]),
    ({"type": "flexible", "period": 2.0, "height": 0.1, "hinge_below_bed": 1.0}, ["hinge_below_bed", "unknown field"]),
])
def test_bad_wavemakers_name_the_field_and_the_fix(wm, words):
    with pytest.raises(ExperimentError) as err:
        make_experiment(name="bad", dx=0.05, scene=SCENE, wavemakers=[wm], time={"end": 1})
    msg = str(err.value)
    assert "wavemakers.0" in msg
    for w in words:
        assert w in msg, msg


def test_errors_found_when_the_scene_is_built():
    from sphframe.run.simulation import Simulation

    # Madsen's validity needs the depth: here it comes from the scene (0.5 m)
    exp = make_experiment(name="bad", dx=0.05, scene=SCENE, time={"end": 1},
                          wavemakers=[{"type": "piston", "period": 10.0, "height": 0.3, "second_order": True}])
    with pytest.raises(ExperimentError, match=r"second_order.*8 pi\^2/3.*second_order: false"):
        Simulation(exp)
    exp = make_experiment(name="bad", dx=0.05, scene=SCENE, time={"end": 1},
                          wavemakers=[{"type": "flap", "period": 10.0, "stroke": 0.8}])
    with pytest.raises(ExperimentError, match=r"30 degrees.*hinge_below_bed"):
        Simulation(exp)
    exp = make_experiment(name="bad", dx=0.05, scene=SCENE, time={"end": 1},
                          wavemakers=[{"type": "piston", "period": 2.0, "height": 0.1, "top": 0.4}])
    with pytest.raises(ExperimentError, match=r"top = 0.4 m.*raise wavemakers.top"):
        Simulation(exp)


# ---- waves in a flume ----------------------------------------------------------------------------
# Three flat flumes side by side in ONE simulation (one compilation): a piston, a bed-hinged flap and
# the flexible paddle, each asked for the same wave, H = 0.2 h at kh = 1.2 (h = 0.4 m, T = 1.27 s,
# L = 2.09 m), dx = h/10, half-cosine ramp over one period, CFL 0.3 (stable here; 0.2 costs 1.5x).
# Each flume is 1.8 L long: the waves its end wall reflects reach the gauges (0.2 and 0.3 L) only
# after the run's 4.3 periods (at the group velocity).
H_DEPTH, KH, RES = 0.4, 1.2, 10
WAVE_H = 0.2 * H_DEPTH
K = KH / H_DEPTH
PERIOD = 2 * math.pi / math.sqrt(9.81 * K * math.tanh(KH))
WAVELENGTH = 2 * math.pi / K
FLUME_L = 1.8 * WAVELENGTH
GAUGE_AT = (0.2, 0.3, 1.3)  # in wavelengths from the paddle (0.2 L = 1.05 h: evanescent modes < 1 %)
KINDS = ("piston", "flap", "flexible")
END = 4.3 * PERIOD


def run_three_flumes(out, res, length, end, gauges_at):
    """Three flat flumes side by side in one simulation, a piston, a flap and a flexible paddle,
    each asked for the same wave; returns the Simulation and each paddle's gauge records."""
    from sphframe.run.output import read_probe
    from sphframe.run.simulation import Simulation

    scene, wavemakers, probes = [], [], []
    for j, kind in enumerate(KINDS):
        x0 = j * (length + 1.0)
        scene.append({"type": "flume", "x0": x0, "still_water_level": H_DEPTH, "behind_paddle": 0.2,
                      "segments": [{"type": "flat", "length": length}]})
        wavemakers.append({"type": kind, "x": x0, "period": PERIOD, "height": WAVE_H, "ramp_periods": 1})
        probes.append({"type": "gauge", "name": kind, "x": [x0 + f * WAVELENGTH for f in gauges_at],
                       "interval": PERIOD / 40})
    exp = make_experiment(name="flumes", dx=H_DEPTH / res, scene=scene, wavemakers=wavemakers, probes=probes,
                          integrator={"type": "predictor_corrector", "cfl": 0.3},
                          time={"end": end, "output_interval": end}, output={"path": str(out), "snapshots": False})
    sim = Simulation(exp)
    assert sim.run().status == "completed"
    return sim, {kind: read_probe(out, kind)[1] for kind in KINDS}


@pytest.fixture(scope="module")
def flume_run(tmp_path_factory):
    return run_three_flumes(tmp_path_factory.mktemp("waves") / "flumes.h5", RES, FLUME_L, END, GAUGE_AT)


def _waves(data, j):
    """Zero up- and down-crossing waves at gauge j once the ramp's full-height waves have arrived
    (the ramp's end travels at the group velocity)."""
    from sphframe.analysis.waves import zero_crossing

    n = 0.5 * (1 + 2 * KH / math.sinh(2 * KH))
    cg = n * WAVELENGTH / PERIOD
    t = data[:, 0]
    keep = t > PERIOD + GAUGE_AT[j] * WAVELENGTH / cg + 0.3 * PERIOD
    return [zero_crossing(t[keep], data[keep, j + 1], kind=kind) for kind in ("up", "down")]


@pytest.fixture(scope="module")
def measured(flume_run):
    _, series = flume_run
    out = {}
    for kind in KINDS:
        waves = _waves(series[kind], 0) + _waves(series[kind], 1)
        heights = np.concatenate([w.heights for w in waves])
        assert heights.size >= 5, kind  # two gauges, up- and down-crossing: 1-2 waves each
        out[kind] = dict(H=heights.mean(), T=np.mean(np.concatenate([w.periods for w in waves])),
                         each=heights / WAVE_H)
    print({k: (round(v["H"] / WAVE_H, 3), np.round(v["each"], 3).tolist()) for k, v in out.items()})
    return out


def test_each_paddle_is_designed_for_the_same_wave(flume_run):
    sim, _ = flume_run
    strokes = {wm.type_name: wm.design(sim.ctx).stroke for wm in sim.wavemakers}
    # the transfer functions differ: at kh = 1.2 the flap needs 1.8x, the flexible paddle 1.4x the piston's stroke
    assert strokes["flap"] / strokes["piston"] == pytest.approx(
        linear.piston_transfer(KH) / linear.flap_transfer(KH), rel=1e-6)
    assert strokes["flexible"] / strokes["piston"] == pytest.approx(linear.piston_transfer(KH) / math.tanh(KH))


def test_waves_have_the_paddle_period(measured):
    for kind, m in measured.items():
        assert m["T"] == pytest.approx(PERIOD, rel=0.03), kind


def test_paddles_make_the_linear_theory_height(measured):
    """Each paddle's wave height against linear theory (Biesel), and the three against each other.

    At this default-suite resolution (H = 2 dx, h = 10 dx) the repulsive paddles make 0.77-0.82 of
    linear theory at 0.2-0.3 L (dynamic walls: 0.88-0.91), and the still water carries +-0.25 dx of
    surface noise from the initial wall transients.  At dx = h/20 the same paddles make 0.95-1.03
    (the opt-in test below, the acceptance check), so the deficit here is resolution.  The waves
    also lose height as they travel, by about 25 % per wavelength at h/10 and h/20 alike (see
    docs/records/validation.md), which is why the gauges sit close to the paddle.  So the absolute check
    here allows 0.65-1.1, and the sharp check is the comparison between paddles: they share the flume, the wave
    and the propagation loss, so a wrong transfer function (the flap needs 1.8x the piston's stroke,
    the flexible paddle 1.4x) or a stroke/amplitude mix-up (2x) shows as a mismatch far beyond the
    12 % allowed."""
    heights = {kind: m["H"] / WAVE_H for kind, m in measured.items()}
    for kind, ratio in heights.items():
        assert 0.65 < ratio < 1.1, f"{kind}: H / H_linear = {ratio:.3f} ({heights})"
    ref = np.mean(list(heights.values()))
    for kind, ratio in heights.items():
        assert abs(ratio / ref - 1) < 0.12, f"{kind}: H / H_linear = {ratio:.3f} vs the mean {ref:.3f}"


# ---- the acceptance resolution: dx = h/20 (H = 4 dx), opt-in (about 3 min on one thread) ----------
# Same wave and paddles; shorter flumes (1.4 L: the end wall's reflection reaches the gauge at 0.2 L
# after 3.6 T) and a shorter run (3.6 T).  The generated wave is read 0.2 L = 1.05 h from the paddle,
# where the evanescent modes are below 1 % and the propagation loss (see above) has not yet set in.
@pytest.mark.validation
def test_paddles_make_the_linear_theory_height_at_h_over_20(tmp_path):
    from sphframe.analysis.waves import zero_crossing

    length, at = 1.4 * WAVELENGTH, 0.2
    _, series = run_three_flumes(tmp_path / "flumes20.h5", 20, length, 3.6 * PERIOD, (at,))
    n = 0.5 * (1 + 2 * KH / math.sinh(2 * KH))
    cg = n * WAVELENGTH / PERIOD
    ratios = {}
    for kind in KINDS:
        data = series[kind]
        t = data[:, 0]
        keep = (t > PERIOD + at * WAVELENGTH / cg + 0.3 * PERIOD) & (t < (2 * length - at * WAVELENGTH) / cg)
        heights = np.concatenate([zero_crossing(t[keep], data[keep, 1], kind=k).heights for k in ("up", "down")])
        assert heights.size >= 2, kind  # up- and down-crossing heights of the full waves (1-2 each)
        ratios[kind] = heights.mean() / WAVE_H
    print({k: round(v, 3) for k, v in ratios.items()})
    for kind, ratio in ratios.items():
        assert abs(ratio - 1.0) < 0.10, f"{kind}: H / H_linear = {ratio:.3f} at dx = h/20 ({ratios})"


def test_far_gauge_reads_still_water_before_the_waves_arrive(flume_run):
    """1.3 L from the paddle nothing arrives before 1.3 L / sqrt(g h) = 1.1 T: eta ~ 0 to a fraction
    of dx (the engine's start-up transient from the end wall gives about 0.2 dx)."""
    _, series = flume_run
    dx = H_DEPTH / RES
    for kind in KINDS:
        data = series[kind]
        early = data[:, 0] < 0.9 * PERIOD
        assert early.sum() > 20
        assert np.abs(data[early, 3]).max() < 0.3 * dx, kind
        assert abs(data[early, 3].mean()) < 0.15 * dx, kind
        assert np.isfinite(data[:, 1:]).all()
