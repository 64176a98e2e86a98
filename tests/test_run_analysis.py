"""Run-file analysis (sphframe.analysis.run), rendering (sphframe.render) and the `analyse` and
`render` commands, on a synthetic run file with known gauge and overtopping records."""
import json
import math

import numpy as np
import pytest

from sphframe.analysis import eurotop_smooth_slope
from sphframe.analysis.run import RunAnalysisError, analyse_run
from sphframe.cli import main
from sphframe.output import OutputWriter

G = 9.81
T, H = 3.79, 0.40  # case 3.2 of the paper
A1, A2 = 0.19, 0.025  # fundamental and second-harmonic amplitudes at the first gauge (m)
T_SIGNAL = 2.0  # waves reach the first gauge at this time (s)
DELAY = 0.7  # travel time to the second gauge (s)
T_FIRST = 12.0  # first overtopping event (s)
VOLUMES = np.array([0.004, 0.011, 0.015, 0.009, 0.013, 0.012, 0.010, 0.014, 0.008])  # m^3/m per wave
DURATION = 0.3 * T  # each tongue crosses the crest during 0.3 T
DX, SWL, CREST = 0.01292, 1.15, 1.684
END = T_FIRST + (len(VOLUMES) - 0.5) * T
DT = 0.01


def eta1(t):
    tau = np.clip(t - T_SIGNAL, 0.0, None)
    w = 2 * np.pi / T
    return np.where(t > T_SIGNAL, A1 * np.sin(w * tau) + A2 * np.sin(2 * w * tau), 0.0)


def eta2(t):
    return 0.9 * eta1(t - DELAY)


def cumulative(t):
    v = np.zeros_like(t)
    for j, vol in enumerate(VOLUMES):
        s = np.clip((t - (T_FIRST + j * T)) / DURATION, 0.0, 1.0)
        v += vol * 0.5 * (1.0 - np.cos(np.pi * s))
    return v


class _Cfg:
    def __init__(self, **kw):
        self.kw = kw

    def model_dump_json(self):
        return json.dumps(self.kw)


class _Probe:
    def __init__(self, name, type_name, columns, units, **cfg):
        self.name, self.type_name = name, type_name
        self._cols, self._units = columns, units
        self.config = _Cfg(type=type_name, name=name, **cfg)

    def columns(self):
        return self._cols

    def units(self):
        return self._units


def write_run(path, experiment=None, meta=None, snapshots=True, section=30.0, y_min=CREST, swl=SWL):
    """A run file in the layout of sphframe.output, with known records."""
    w = OutputWriter(path, overwrite=True)
    # particles: a fluid block, a wall below it, a paddle at its left
    xs, ys = np.meshgrid(np.arange(30) * 0.02 + 0.01, np.arange(12) * 0.02 + 0.01)
    fluid = np.vstack([xs.ravel(), ys.ravel()])
    wall = np.vstack([np.arange(32) * 0.02 - 0.01, np.full(32, -0.01)])
    paddle = np.vstack([np.full(14, -0.01), np.arange(14) * 0.02 + 0.01])
    pos = np.hstack([fluid, wall, paddle])
    kind = np.r_[np.zeros(fluid.shape[1]), np.ones(32), np.full(14, 2)].astype(np.int8)
    n = pos.shape[1]
    exp = experiment if experiment is not None else {
        "name": "synthetic", "dx": DX, "wavemakers": [{"type": "piston", "period": T, "height": H}]}
    w.write_header(json.dumps(exp), {"sphframe": "test"},
                   dict(dim=2, dx=DX, still_water_level=swl, rho0=1000.0),
                   {"pid": np.arange(n), "kind": kind, "mass": np.ones(n)})
    for key, values in (meta or {}).items():
        w.write_meta(key, values)
    gauge = _Probe("gauges", "gauge", ["eta_x9.5", "eta_x10.0"], ["m", "m"])
    over = _Probe("crest", "overtopping", ["cumulative_volume", "particles_crossed", "rate",
                                           "seaward_crossings"], ["m^3/m", "-", "m^3/s/m", "-"],
                  x=section, y_min=y_min)
    for p in (gauge, over):
        w.add_probe(p)
    t = np.arange(int(round(END / DT)) + 1) * DT
    e1, e2, v = eta1(t), eta2(t), cumulative(t)
    for k in range(t.size):
        w.probe_row("gauges", t[k], (e1[k], e2[k]))
        w.probe_row("crest", t[k], (v[k], round(v[k] / DX**2), 0.0, 0.0))
    if snapshots:
        rng = np.random.default_rng(1)
        for k in range(3):
            p = pos.copy()
            p[1, kind == 0] += 0.01 * k * np.sin(3 * p[0, kind == 0])
            vel = np.zeros((2, n))
            vel[0, kind == 0] = 0.5 * k * p[1, kind == 0] + 0.01 * rng.random((kind == 0).sum())
            w.snapshot(10 * k, 0.5 * k, {"pos": p, "vel": vel, "rho": np.full(n, 1000.0),
                                         "pressure": 1000 * G * (0.24 - p[1])})
    w.close("completed", steps=100, time=float(t[-1]))
    return path


@pytest.fixture(scope="module")
def run_file(tmp_path_factory):
    return write_run(tmp_path_factory.mktemp("ana") / "synthetic.h5")


def _expected_height(amp1, amp2):
    tau = np.linspace(0.0, T, 200001)
    w = 2 * np.pi / T
    y = amp1 * np.sin(w * tau) + amp2 * np.sin(2 * w * tau)
    return y.max() - y.min()


def test_gauges_heights_periods_harmonics(run_file):
    r = analyse_run(run_file, n1=2, n2=6)
    assert [(g.column, g.x) for g in r.gauges] == [("eta_x9.5", 9.5), ("eta_x10.0", 10.0)]
    g1, g2 = r.gauges
    assert g1.used == (2, 6)
    assert g1.mean_height == pytest.approx(_expected_height(A1, A2), rel=1e-4)
    assert g2.mean_height == pytest.approx(0.9 * _expected_height(A1, A2), rel=1e-4)
    np.testing.assert_allclose(g1.waves.periods, T, rtol=1e-6)
    assert g1.mean_period == pytest.approx(T, rel=1e-6)
    # the first complete wave starts one period after the signal reaches the gauge
    assert g1.waves.crossing_times[0] == pytest.approx(T_SIGNAL + T, abs=1e-6)
    assert g2.waves.crossing_times[0] == pytest.approx(T_SIGNAL + DELAY + T, abs=1e-6)
    np.testing.assert_allclose(g1.harmonics.amplitudes, [A1, A2, 0, 0], atol=1e-9)
    np.testing.assert_allclose(g2.harmonics.amplitudes, [0.9 * A1, 0.9 * A2, 0, 0], atol=1e-9)
    assert g1.harmonics.n_periods == 5 and g1.harmonic_period == T


def test_overtopping_statistics_recovered(run_file):
    r = analyse_run(run_file, n1=2, n2=6)
    assert r.inputs["T"] == (T, "experiment wavemakers.0.period")
    assert r.inputs["H"] == (H, "experiment wavemakers.0.height")
    (ov,) = r.overtopping
    assert ov.total_volume == pytest.approx(VOLUMES.sum(), rel=1e-12)
    # the first event: the cumulative volume passes five particle volumes, 5 dx^2, early in the first tongue
    s = math.acos(1.0 - 2.0 * (5 * DX**2) / VOLUMES[0]) / math.pi
    assert ov.t_first == pytest.approx(T_FIRST + s * DURATION, abs=2e-4)
    sel = VOLUMES[1:6]
    np.testing.assert_allclose(ov.stats.volumes, sel, rtol=1e-9)
    np.testing.assert_allclose(ov.stats.durations, T, rtol=1e-12)
    Q = sel.sum() / (5 * T)
    assert ov.Q == pytest.approx(Q, rel=1e-9)
    scale = H * math.sqrt(G * H)
    assert ov.mu == pytest.approx(Q / scale, rel=1e-9)
    mu_i = sel / T / scale
    assert ov.stats.sigma == pytest.approx(np.std(mu_i, ddof=1), rel=1e-9)
    assert ov.stats.cv == pytest.approx(np.std(sel, ddof=1) / sel.mean(), rel=1e-9)
    assert ov.window == pytest.approx((ov.t_first - 0.25 * T + T, ov.t_first - 0.25 * T + 6 * T))
    # EurOtop needs cot alpha: not in the file, so not computed, and the report says so
    assert ov.eurotop_mean is None and any("cot alpha" in n for n in ov.notes)


def test_overtopping_explicit_wave_times_and_eurotop(run_file):
    bounds = T_FIRST - 0.5 * T + T * np.arange(len(VOLUMES) + 1)
    bounds[-1] = END
    r = analyse_run(run_file, n1=2, n2=7, wave_times=bounds, cot_alpha=1.5)
    (ov,) = r.overtopping
    sel = VOLUMES[1:7]
    np.testing.assert_allclose(ov.stats.volumes, sel, rtol=1e-9)
    assert ov.Q == pytest.approx(sel.sum() / (6 * T), rel=1e-9)
    # Rc from the probe's y_min and the still-water level: the paper's 0.534 m
    assert ov.eurotop_inputs["Rc"][0] == pytest.approx(CREST - SWL, rel=1e-12)
    assert ov.eurotop_mean == pytest.approx(eurotop_smooth_slope(H, T, 1.5, CREST - SWL), rel=1e-12)
    assert ov.eurotop_design == pytest.approx(
        eurotop_smooth_slope(H, T, 1.5, CREST - SWL, coefficients="design"), rel=1e-12)
    assert ov.eurotop_design > ov.eurotop_mean > 0


def test_inputs_from_meta_and_fallbacks(tmp_path):
    path = write_run(tmp_path / "bare.h5", experiment={"name": "bare"},
                     meta={"structure": {"cot_alpha": 1.5, "Rc": 0.5}}, snapshots=False)
    r = analyse_run(path)  # no period or height anywhere: from the first gauge
    assert r.inputs["T"][0] == pytest.approx(T, rel=1e-6) and "eta_x9.5" in r.inputs["T"][1]
    assert r.inputs["H"][0] == pytest.approx(_expected_height(A1, A2), rel=1e-4)
    (ov,) = r.overtopping
    assert ov.eurotop_inputs["cot_alpha"] == (1.5, "/meta/structure.cot_alpha")
    assert ov.eurotop_inputs["Rc"] == (0.5, "/meta/structure.Rc")  # explicit meta before the probe's y_min
    assert ov.Q == pytest.approx(VOLUMES[1:6].sum() / (5 * T), rel=1e-6)
    r2 = analyse_run(path, height=H, period=T, rc=0.5, hm0=0.5)
    ov2 = r2.overtopping[0]
    assert ov2.mu == pytest.approx(ov2.Q / (H * math.sqrt(G * H)), rel=1e-12)
    assert ov2.eurotop_mean == pytest.approx(eurotop_smooth_slope(0.5, T, 1.5, 0.5), rel=1e-12)


def test_structure_from_the_flume_scene(tmp_path):
    """Case 3.1 configuration 1: 1:10 slope to ds = 0.75 m, 1:3 face to Rc = 0.5 m, then the crest."""
    flume = {"type": "flume", "still_water_level": 3.0,
             "segments": [{"type": "flat", "length": 2.0}, {"type": "slope", "ratio": 10, "to_depth": 0.75},
                          {"type": "slope", "ratio": 3, "to_freeboard": 0.5},
                          {"type": "flat", "length": 1.0, "label": "crest"}]}
    exp = {"name": "saville", "scene": [flume], "wavemakers": [{"type": "piston", "period": T, "height": H}]}
    crest_x = 2.0 + 22.5 + 3.75
    path = write_run(tmp_path / "flume.h5", experiment=exp, snapshots=False, section=crest_x + 0.1,
                     y_min=None, swl=3.0)
    (ov,) = analyse_run(path).overtopping
    assert ov.eurotop_inputs["cot_alpha"][0] == pytest.approx(3.0, rel=1e-12)
    assert ov.eurotop_inputs["Rc"][0] == pytest.approx(0.5, rel=1e-12)
    assert ov.eurotop_mean == pytest.approx(eurotop_smooth_slope(H, T, 3.0, 0.5), rel=1e-12)
    vertical = dict(flume, segments=[{"type": "flat", "length": 2.0}, {"type": "vertical", "height": 3.5},
                                     {"type": "flat", "length": 1.0}])
    path = write_run(tmp_path / "wall.h5", experiment=dict(exp, scene=[vertical]), snapshots=False,
                     section=2.5, y_min=None, swl=3.0)
    (ov,) = analyse_run(path).overtopping
    assert ov.eurotop_mean is None and any("vertical" in n for n in ov.notes)


def test_analysis_errors(run_file, tmp_path):
    with pytest.raises(RunAnalysisError, match="n2"):
        analyse_run(run_file, n1=2, n2=12)  # only 9 waves after the first overtopping
    with pytest.raises(RunAnalysisError, match="does not exist"):
        analyse_run(tmp_path / "missing.h5")
    with pytest.raises(RunAnalysisError, match="n1"):
        analyse_run(run_file, n1=3, n2=2)
    junk = tmp_path / "junk.h5"
    junk.write_text("not hdf5")
    with pytest.raises(RunAnalysisError, match="HDF5"):
        analyse_run(junk)


def test_report_and_json(run_file, tmp_path, capsys):
    out = tmp_path / "res.json"
    assert main(["analyse", str(run_file), "--n1", "2", "--n2", "6", "--cot-alpha", "1.5",
                 "--json", str(out)]) == 0
    text = capsys.readouterr().out
    Q = VOLUMES[1:6].sum() / (5 * T)
    assert f"Q = {Q:.4g} m^3/s/m" in text
    assert f"mu = Q/(H sqrt(gH)) = {Q / (H * math.sqrt(G * H)):.4g}" in text
    assert "EurOtop" in text and "eta_x10.0" in text
    d = json.loads(out.read_text())
    assert d["overtopping"][0]["Q"] == pytest.approx(Q, rel=1e-9)
    assert d["gauges"][0]["harmonics"]["amplitudes"][0] == pytest.approx(A1, abs=1e-9)


def test_cli_user_errors_exit_2(run_file, tmp_path, capsys):
    assert main(["analyse", str(tmp_path / "nope.h5")]) == 2
    err = capsys.readouterr().err
    assert err.startswith("error:") and err.count("\n") == 1 and "does not exist" in err
    assert main(["analyse", str(run_file), "--n2", "20"]) == 2
    assert "lower --n2" in capsys.readouterr().err
    bare = write_run(tmp_path / "nosnap.h5", snapshots=False)
    assert main(["render", str(bare), "--out", str(tmp_path / "f")]) == 2
    assert "no particle snapshot" in capsys.readouterr().err


# ---------------------------------------------------------------------------------------------------
def _image_stats(path):
    import matplotlib.image as mpimg

    img = mpimg.imread(path)[..., :3]
    colours = np.unique((img * 255).astype(np.uint8).reshape(-1, 3), axis=0)
    grey = np.all(np.abs(img - 0.6) < 0.02, axis=-1).sum()
    return img, len(colours), grey


@pytest.mark.parametrize("field", ["velocity", "pressure"])
def test_render_frames(run_file, tmp_path, field):
    from sphframe.render import render_run

    files = render_run(run_file, tmp_path, field=field, every=1)
    assert [f.name for f in files] == [f"synthetic_{field}_{k:06d}.png" for k in range(3)]
    for f in files:
        assert f.stat().st_size > 10_000
        img, n_colours, grey = _image_stats(f)
        assert n_colours > 50  # a colour map over the fluid, not a blank figure
        assert grey > 100  # the wall particles are drawn in grey
    assert len(render_run(run_file, tmp_path / "sub", field=field, every=2)) == 2


def test_render_cli_and_probe_plot(run_file, tmp_path, capsys):
    out = tmp_path / "frames"
    assert main(["render", str(run_file), "--every", "2", "--out", str(out), "--field", "pressure"]) == 0
    assert len(list(out.glob("*.png"))) == 2
    assert main(["render", str(run_file), "--probes", "--out", str(out)]) == 0
    png = out / "synthetic_probes.png"
    assert png.stat().st_size > 10_000
    _, n_colours, _ = _image_stats(png)
    assert n_colours > 20
    assert main(["render", str(run_file), "--every", "0"]) == 2


def test_gauge_waves_are_counted_from_their_arrival():
    """Still-water noise (zero crossings 5 mm high) before the waves reach a gauge is not counted
    as waves: wave 1 is the first wave at least 10 % of H high."""
    from sphframe.analysis.run import _analyse_gauge

    t = np.arange(0.0, 20.0, 0.005)
    noise = 0.0025 * np.sin(2 * np.pi * t / 0.15) * (t < 4.0)
    wave = 0.2 * np.sin(2 * np.pi * (t - 4.0) / T) * (t >= 4.0)
    for H_ref in (0.4, None):  # the target height, or (unknown) the record's highest wave
        g = _analyse_gauge("gauges", "eta_x1.5", t, noise + wave, 2, 4, T, 2, H_ref)
        assert g.waves.crossing_times[0] == pytest.approx(4.0, abs=0.01)
        assert g.used == (2, 4)
        assert g.mean_height == pytest.approx(0.4, rel=1e-3)
        assert "not counted" in g.note
    # without noise nothing is dropped
    g = _analyse_gauge("gauges", "eta_x1.5", t, wave, 2, 3, T, 2, 0.4)
    assert g.note == "" and np.all(g.waves.heights > 0.39)
