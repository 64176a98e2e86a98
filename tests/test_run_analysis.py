"""Run-file analysis (sphframe.analysis.run), rendering (sphframe.analysis.render) and the `analyse` and
`render` commands, on a synthetic run file with known gauge and overtopping records."""
import json
import math

import numpy as np
import pytest

from sphframe.analysis import eurotop_smooth_slope
from sphframe.analysis.run import RunAnalysisError, analyse_run
from sphframe.cli import main
from sphframe.run.output import OutputWriter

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


def write_run(path, experiment=None, meta=None, snapshots=True, section=30.0, y_min=CREST, swl=SWL, end=END,
              status="completed", volume=None, gauges=True, reference=None, extra_probes=()):
    """A run file in the layout of sphframe.run.output, with known records: the gauges (unless ``gauges``
    is False), the overtopping section (``volume(t)``, default the tongues of VOLUMES, and its
    ``reference``), and ``extra_probes`` ((probe, rows(t)) pairs), sampled every DT up to ``end``."""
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
                  x=section, y_min=y_min, **({"reference": reference} if reference else {}))
    for p in ([gauge] if gauges else []) + [over] + [p for p, _ in extra_probes]:
        w.add_probe(p)
    t = np.arange(int(round(end / DT)) + 1) * DT
    e1, e2, v = eta1(t), eta2(t), (volume or cumulative)(t)
    extra = [(p.name, rows(t)) for p, rows in extra_probes]
    for k in range(t.size):
        if gauges:
            w.probe_row("gauges", t[k], (e1[k], e2[k]))
        w.probe_row("crest", t[k], (v[k], round(v[k] / DX**2), 0.0, 0.0))
        for name, rows in extra:
            w.probe_row(name, t[k], tuple(r[k] for r in rows))
    if snapshots:
        rng = np.random.default_rng(1)
        for k in range(3):
            p = pos.copy()
            p[1, kind == 0] += 0.01 * k * np.sin(3 * p[0, kind == 0])
            vel = np.zeros((2, n))
            vel[0, kind == 0] = 0.5 * k * p[1, kind == 0] + 0.01 * rng.random((kind == 0).sum())
            w.snapshot(10 * k, 0.5 * k, {"pos": p, "vel": vel, "rho": np.full(n, 1000.0),
                                         "pressure": 1000 * G * (0.24 - p[1])})
    w.close(status, steps=100, time=float(t[-1]))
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
    from sphframe.analysis.render import render_run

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


# ---------------------------------------------------------------------------------------------------
# what the analysis refuses, and what it says
# ---------------------------------------------------------------------------------------------------
def test_interrupted_record_is_refused(tmp_path, capsys):
    """A run stopped half a period after its first overtopping holds no whole wave: waves 2..6 are
    refused in one line (not a Q over the half second left), as a record with 3 whole waves is."""
    short = write_run(tmp_path / "stopped.h5", snapshots=False, end=T_FIRST + 0.5 * T, status="interrupted")
    with pytest.raises(RunAnalysisError, match=r"holds no whole wave of T = 3\.79 s .*run status interrupted.*"
                                               r"fewer than n2 = 6: lower --n2 or run longer"):
        analyse_run(short)
    assert main(["analyse", str(short)]) == 2
    cap = capsys.readouterr()
    assert cap.err.startswith("error: overtopping probe crest") and cap.err.count("\n") == 1
    assert "waves 2..6: t =" not in cap.out and "Traceback" not in cap.err
    three = write_run(tmp_path / "three.h5", snapshots=False, end=T_FIRST + 3.2 * T, status="interrupted")
    with pytest.raises(RunAnalysisError, match="holds 3 whole waves"):
        analyse_run(three)
    (ov,) = analyse_run(three, n1=2, n2=3).overtopping  # the waves it does hold whole
    np.testing.assert_allclose(ov.stats.volumes, VOLUMES[1:3], rtol=1e-9)
    # stopped before any overtopping: "no overtopping" is not known either, nor on a run that completed
    # before the gauge in front of the section saw six waves (here 1), nor without a gauge to count them
    early = write_run(tmp_path / "early.h5", snapshots=False, end=T_FIRST - 1.0, status="interrupted")
    with pytest.raises(RunAnalysisError, match=r"gauges/eta_x10.0 in front of it recorded only 1 whole wave\(s\), "
                                               r"fewer than n2 = 6: whether waves 1..6 overtop is unknown: resume"):
        analyse_run(early)
    short = write_run(tmp_path / "short.h5", snapshots=False, end=T_FIRST - 1.0)
    with pytest.raises(RunAnalysisError, match=r"only 1 whole wave.*run longer \(time.end\)"):
        analyse_run(short)
    blind = write_run(tmp_path / "blind.h5", snapshots=False, end=T_FIRST - 1.0, gauges=False)
    with pytest.raises(RunAnalysisError, match="no gauge counts the waves that reached the structure"):
        analyse_run(blind)
    # a run whose gauge saw its waves and that never overtops says so, with Q = 0
    dry = write_run(tmp_path / "dry.h5", snapshots=False, volume=lambda t: 0.0 * t)
    (ov,) = analyse_run(dry).overtopping
    assert ov.Q == 0.0 and ov.mu == 0.0
    assert any("no overtopping in the whole record" in n and "whole waves at the gauge gauges/eta_x10.0" in n
               for n in ov.notes), ov.notes


def _blips(t):
    """One particle crosses at 5.0 s and comes back at 5.3 s; eight cross at 7.0 s and come back at 7.5 s;
    then the tongues of VOLUMES from T_FIRST."""
    v = cumulative(t)
    v += DX**2 * ((t >= 5.0) & (t < 5.3)) + 8 * DX**2 * ((t >= 7.0) & (t < 7.5))
    return v


def test_one_particle_blip_is_not_the_first_event(tmp_path, capsys):
    path = write_run(tmp_path / "blip.h5", snapshots=False, volume=_blips)
    r = analyse_run(path)
    (ov,) = r.overtopping
    assert ov.threshold == pytest.approx(5 * DX**2)
    s = math.acos(1.0 - 2.0 * (5 * DX**2) / VOLUMES[0]) / math.pi
    assert ov.t_first == pytest.approx(T_FIRST + s * DURATION, abs=2e-4)  # in the first tongue, not at 5 or 7 s
    np.testing.assert_allclose(ov.stats.volumes, VOLUMES[1:6], rtol=1e-9)
    assert any("1 earlier pass(es)" in n and "came back" in n for n in ov.notes)  # the eight particles
    # the half-particle threshold of before would have taken the single particle at 5.0 s, had it stayed
    stays = write_run(tmp_path / "spray.h5", snapshots=False,
                      volume=lambda t: cumulative(t) + DX**2 * (t >= 5.0))
    (ov2,) = analyse_run(stays).overtopping
    assert ov2.t_first > T_FIRST
    text = r.report()
    assert "(the volume stays above" in text and "5 particle volumes" in text


def test_round_off_volume_is_zero(tmp_path, capsys):
    """A wave in which as much water crossed back as crossed over has V_i = 0, not the round-off of the
    sums (here 0.1 + 0.2 before it and 0.3 after: 5.55e-17 apart)."""
    before, after = 0.1 + 0.2, 0.3
    assert before - after != 0.0  # the record's own difference is round-off, not 0

    def record(t):
        v = np.where(t < T_FIRST + 2.5 * T, before * np.clip((t - T_FIRST) / DURATION, 0, 1), after)
        return v + 0.1 * np.clip((t - (T_FIRST + 4.0 * T)) / DURATION, 0, 1)  # a last tongue in wave 5

    path = write_run(tmp_path / "zero.h5", snapshots=False, volume=record)
    r = analyse_run(path, n1=2, n2=6)
    (ov,) = r.overtopping
    assert ov.stats.volumes[1] == 0.0 and ov.stats.volumes[2] == 0.0  # waves 3 and 4
    text = r.report()
    line = next(ln for ln in text.splitlines() if "per wave V_i" in ln)
    assert "e-1" not in line and "[0, 0, 0, 0.1, 0]" in line, line


def test_period_note(tmp_path, run_file):
    text = analyse_run(run_file).report()
    assert "T = 3.79 s  (experiment wavemakers.0.period)" in text and "no wave period known" not in text
    assert "no wave period known" not in analyse_run(run_file, period=T).report()
    # no period anywhere (no wavemaker, no gauge): Q from the first event to the end, said as such
    bare = write_run(tmp_path / "noperiod.h5", experiment={"name": "bare"}, snapshots=False, gauges=False)
    r = analyse_run(bare)
    text = r.report()
    assert "no wave period known (give --period)" in text and "waves 2..6: t =" not in text
    assert "the first event to the record's end" in text
    (ov,) = r.overtopping
    assert ov.window == (ov.t_first, r.time)
    assert ov.Q == pytest.approx((VOLUMES.sum() - 5 * DX**2) / (r.time - ov.t_first), rel=1e-9)
    (ov,) = analyse_run(bare, period=T, height=H).overtopping
    np.testing.assert_allclose(ov.stats.volumes, VOLUMES[1:6], rtol=1e-9)


REF = {"mu": 61.2e-3, "sigma": 12.3e-3, "waves": [2, 6], "source": "Didier & Neves (2010) Table 2, configuration 1"}


def test_reference_value_beside_mu(tmp_path, capsys):
    path = write_run(tmp_path / "ref.h5", snapshots=False, reference=REF)
    r = analyse_run(path)
    (ov,) = r.overtopping
    assert ov.reference["ratio"] == pytest.approx(ov.mu / REF["mu"], rel=1e-12)
    text = r.report()
    assert (f"reference mu = 0.0612, sigma = 0.0123 (waves 2..6): {REF['source']}; mu / reference = "
            f"{ov.mu / REF['mu']:.3g}") in text
    assert "the reference is over waves" not in text
    assert "the reference is over waves 2..6, these statistics over waves 3..6" in analyse_run(path, n1=3).report()
    assert "reference mu" not in analyse_run(write_run(tmp_path / "noref.h5", snapshots=False)).report()


# the paper's Table 2 (docs/records/validation.md): mu, sigma of SPHysics at dx 0.05 m, waves 2-6
PAPER = {1: (61.2e-3, 12.3e-3), 2: (28.8e-3, 2.8e-3), 3: (66.2e-3, 13.2e-3), 4: (38.0e-3, 9.4e-3)}


def test_saville_example_names_each_configurations_reference():
    """The example's overtopping section carries configuration 1's paper values, and the --set lines of its
    header those of configurations 2-4; a reference is no part of a run's identity (sweep key, resume)."""
    import re
    import shlex
    from pathlib import Path

    from sphframe.run.checkpoint import experiment_changes
    from sphframe.experiment.config import load_experiment
    from sphframe.registry import get_registry
    from sphframe.studies.sweep import run_key

    path = Path(__file__).resolve().parents[1] / "examples" / "saville_1to3.yaml"
    head = path.read_text().split("\nname:")[0]
    exp = load_experiment(path)
    ref = exp.probes[1].reference
    assert (ref.mu, ref.sigma, ref.waves) == (*PAPER[1], (2, 6)) and "configuration 1" in ref.source
    for config in (2, 3, 4):
        block = re.search(rf"#   {config}: (--set .*?)(?=\n#   \d: |\n#\s*\n|\n[^#])", head, re.S).group(1)
        sets = [a for a in shlex.split(block.replace("\\\n#", " ")) if a != "--set"]
        ref = load_experiment(path, sets).probes[1].reference
        assert (ref.mu, ref.sigma) == PAPER[config] and f"configuration {config}" in ref.source, sets
    other = load_experiment(path, ["probes.1.reference.mu=0.05"])
    reg = get_registry()
    assert run_key(exp, reg) == run_key(other, reg)
    assert experiment_changes(exp.model_dump_json(), other.model_dump_json()) == []
    assert experiment_changes(exp.model_dump_json(), load_experiment(path, ["probes.1.x=29.0"]).model_dump_json())


# ---------------------------------------------------------------------------------------------------
# the dam break's front and energy; the figures
# ---------------------------------------------------------------------------------------------------
L_DB = 0.146


def write_dam_break(path, scale=1.05, height=2 * L_DB):
    """A dam-break run file (Koshizuka & Oka's tank, a column L_DB wide): its front is Koshizuka & Oka's
    data times ``scale``; the column's potential energy falls by 40 J/m, a quarter of it left as kinetic
    energy at the end."""
    from sphframe.analysis.reference import reference_data

    ko = reference_data("koshizuka_oka_1996_front.csv")
    exp = {"name": "dam_break_2d", "dx": L_DB / 40,
           "scene": [{"type": "tank", "lower": [0.0, 0.0], "upper": [4 * L_DB, 3 * L_DB]},
                     {"type": "fluid_block", "lower": [0.0, 0.0], "upper": [L_DB, height]}]}
    w = OutputWriter(path, overwrite=True)
    w.write_header(json.dumps(exp), {"sphframe": "test"}, dict(dim=2, dx=L_DB / 40, rho0=1000.0),
                   {"pid": np.arange(4), "kind": np.zeros(4, np.int8), "mass": np.ones(4)})
    front = _Probe("front", "front", ["position"], ["m"], band=[0.0, 0.05])
    energy = _Probe("energy", "energy", ["kinetic", "potential"], ["J/m", "J/m"])
    w.add_probe(front)
    w.add_probe(energy)
    t_ko = ko["T"] / math.sqrt(2 * G / L_DB)
    t = np.unique(np.r_[np.linspace(0.0, 0.27, 271), t_ko[t_ko <= 0.27]])  # sampled at the data's times too
    x = scale * L_DB * np.interp(t * math.sqrt(2 * G / L_DB), ko["T"], ko["Z"])
    ep = 120.0 - 40.0 * (1 - np.exp(-t / 0.05))
    ek = (120.0 - ep) * (1 - 0.75 * t / t[-1])
    for k in range(t.size):
        w.probe_row("front", t[k], (x[k],))
        w.probe_row("energy", t[k], (ek[k], ep[k]))
    w.close("completed", steps=10, time=float(t[-1]))
    return path


def test_dam_break_front_and_energy_reported(tmp_path):
    r = analyse_run(write_dam_break(tmp_path / "db.h5"))
    (fr,) = r.fronts
    assert fr.column.width == pytest.approx(L_DB) and fr.column.height == pytest.approx(2 * L_DB)
    ko = next(c for c in fr.comparisons if c.label.startswith("Koshizuka"))
    assert ko.rms == pytest.approx(0.05, rel=1e-9) and ko.max_abs == pytest.approx(0.05, rel=1e-9)
    assert ko.T[-1] <= 0.27 * math.sqrt(2 * G / L_DB)  # only the data times within the record
    assert any(c.label.startswith("Martin & Moyce") for c in fr.comparisons)
    (e,) = r.energies
    assert e.unit == "J/m" and e.released == pytest.approx(40.0 * (1 - math.exp(-0.27 / 0.05)), rel=1e-9)
    assert e.change == pytest.approx(-0.75 * e.released, rel=1e-9)
    text = r.report()
    assert "against Koshizuka & Oka (1996): Z / Z_ref - 1 RMS 5 %, largest 5 %" in text
    assert "energy energy (J/m" in text and "(-75 % of the potential released)" in text
    assert "no gauge" not in text
    assert main(["analyse", str(tmp_path / "db.h5"), "--json", str(tmp_path / "db.json")]) == 0
    d = json.loads((tmp_path / "db.json").read_text())
    assert d["fronts"][0]["comparisons"][0]["rms"] == pytest.approx(ko.rms)
    assert d["energies"][0]["change"] == pytest.approx(e.change)
    # a column of another aspect: the front reported, not compared
    (fr,) = analyse_run(write_dam_break(tmp_path / "wide.h5", height=L_DB)).fronts
    assert not fr.comparisons and any("H/L = 1" in n and "not compared" in n for n in fr.notes)


def _is_png(path, min_bytes=10_000, min_colours=20):
    import matplotlib.image as mpimg

    data = path.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > min_bytes, path
    img = mpimg.imread(path)[..., :3]
    assert len(np.unique((img * 255).astype(np.uint8).reshape(-1, 3), axis=0)) > min_colours, path  # not blank
    return True


def test_plot_writes_the_figures(run_file, tmp_path, capsys):
    out = tmp_path / "figs"
    assert main(["analyse", str(run_file), "--plot-dir", str(out)]) == 0
    printed = capsys.readouterr().out
    pngs = sorted(p.name for p in out.glob("*.png"))
    assert pngs == ["synthetic_gauges.png", "synthetic_overtopping_crest.png"]
    for p in out.glob("*.png"):
        assert _is_png(p) and f"figure: {p}" in printed
    # --plot: beside the run
    db = write_dam_break(tmp_path / "db.h5")
    assert main(["analyse", str(db), "--plot"]) == 0
    for name in ("db_front.png", "db_energy.png"):
        assert _is_png(tmp_path / name)
    # a folder that cannot be made: one line, exit 2
    (tmp_path / "file").write_text("")
    assert main(["analyse", str(db), "--plot-dir", str(tmp_path / "file" / "sub")]) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: cannot write") and err.count("\n") == 1


def test_probe_figure_energy_panel_per_unit_width(tmp_path):
    """`sphframe render --probes`: the energy panel is the last and the lowest, in J/m in 2D, even for a
    file whose energy probe wrote J."""
    from sphframe.analysis.render import plot_probes

    energy = _Probe("energy", "energy", ["kinetic", "potential"], ["J", "J"])
    path = write_run(tmp_path / "e.h5", snapshots=False,
                     extra_probes=[(energy, lambda t: (0.5 + 0 * t, 5e4 + 1e3 * np.sin(t)))])
    import matplotlib.pyplot as plt

    saved = {}
    real = plt.Figure.savefig

    def keep(fig, *a, **kw):
        saved["axes"] = [(ax.get_title(), ax.get_ylabel(), ax.get_position().height) for ax in fig.axes]
        return real(fig, *a, **kw)

    plt.Figure.savefig = keep
    try:
        png = plot_probes(path, tmp_path / "p.png")
    finally:
        plt.Figure.savefig = real
    assert _is_png(png)
    titles = [a[0] for a in saved["axes"]]
    assert titles[-1] == "energy (energy, J/m)" and saved["axes"][-1][1] == "energy (J/m)"
    assert saved["axes"][-1][2] < 0.7 * min(a[2] for a in saved["axes"][:-1])


def test_a_window_of_few_particles_is_said_to_be_coarse(tmp_path, run_file):
    """Waves 2..6 that carry a handful of particle volumes (a coarse dx): Q is given with how much one
    particle moves it."""
    path = write_run(tmp_path / "few.h5", snapshots=False, volume=lambda t: 0.1 * cumulative(t))
    (ov,) = analyse_run(path).overtopping
    k = ov.Q * (ov.window[1] - ov.window[0]) / DX**2
    assert k < 50
    assert any(f"carried {k:.3g} particle volumes in all: one particle more or less moves Q by {100 / k:.2g} %" in n
               for n in ov.notes), ov.notes
    (ov,) = analyse_run(run_file).overtopping
    assert not any("particle volumes in all" in n for n in ov.notes)
