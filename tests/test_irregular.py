"""Irregular waves end to end: the irregular piston and flap (their paddle motion makes the target spectrum
through Biesel's transfer functions, seeded, C1 kinematics), paddle motion from a CSV signal file, per-wave
overtopping statistics of irregular seas, EurOtop (2018) checked against values worked by hand, the
irregular section of `sphframe analyse`, and one short flume run with the compiled irregular piston."""
import json
import math
import time

import numpy as np
import pytest

from sphframe.analysis import linear
from sphframe.analysis import overtopping as ot
from sphframe.analysis import spectra as sp
from sphframe.experiment.config import ExperimentError, load_experiment, make_experiment
from sphframe.core.context import BuildContext
from sphframe.registry import get_registry

G = 9.81
DEPTH, HM0, TP = 0.5, 0.05, 1.5  # m, m, s: kh = 1.17 at the peak


def context(depth=DEPTH, swl=DEPTH):
    return BuildContext(dim=2, dx=0.02, h=0.026, rho0=1000.0, c0=20.0, gamma=7.0, gravity=(0.0, -G, 0.0),
                        still_water_level=swl, depth=depth, support=0.052)


def paddle(kind, **cfg):
    cls = get_registry().get("wavemaker", kind)
    return cls(cls.Config(type=kind, **cfg))


def transfer(kind, f, depth=DEPTH, hinge=0.0):
    """Biesel's far-field wave amplitude / SWL paddle amplitude at frequencies f (0 at f = 0)."""
    out = np.zeros_like(f)
    ok = f > 0
    kh = np.asarray(linear.wavenumber(1 / f[ok], depth)) * depth
    out[ok] = linear.piston_transfer(kh) if kind == "irregular_piston" else linear.piston_flap_transfer(kh, depth, hinge)
    return out


def sampled(kin, t, y0=0.2):
    return np.array([kin(ti, 0.0, y0, 0.0) for ti in t])


# ---- spectral paddles ------------------------------------------------------------------------------
@pytest.mark.parametrize("kind, spectrum, seed", [
    ("irregular_piston", "jonswap", 1), ("irregular_piston", "jonswap", 2),
    ("irregular_piston", "pierson_moskowitz", 1), ("irregular_piston", "pierson_moskowitz", 2),
    ("irregular_flap", "jonswap", 1),
])
def test_paddle_motion_makes_the_target_spectrum(kind, spectrum, seed):
    """The compiled kinematics sampled over 500 Tp after the ramp; the displacement's Welch spectrum
    times Biesel's (a / X)^2 is the far-field wave spectrum: Hm0 within 2 %, Tp within 5 % of the target."""
    wm = paddle(kind, spectrum=spectrum, hm0=HM0, tp=TP, seed=seed)
    ctx = context()
    kin = wm.build(ctx)
    d = wm.design(ctx)
    t = d.ramp_time + np.arange(0.0, 500 * TP, TP / 20)
    y_swl = DEPTH  # the flap's still-water-level point moves by X exactly
    X = sampled(kin, t, y_swl)[:, 0]
    spec = sp.wave_spectrum(t, X)
    p = sp.spectral_parameters((spec.f, spec.S * transfer(kind, spec.f) ** 2))
    e_h, e_t = p.hm0 / HM0 - 1, p.tp / TP - 1
    print(f"{kind} {spectrum} seed {seed}: Hm0 error {e_h * 100:+.2f} %, Tp error {e_t * 100:+.2f} %; "
          f"stroke {d.stroke * 1e3:.1f} mm, {d.grid_points} stored samples")
    assert abs(e_h) < 0.02
    assert abs(e_t) < 0.05


def test_seed_reproduces_the_motion():
    ctx = context()
    t = np.linspace(0.0, 200.0, 997)
    a = sampled(paddle("irregular_piston", spectrum="jonswap", hm0=HM0, tp=TP, seed=5).build(ctx), t)
    b = sampled(paddle("irregular_piston", spectrum="jonswap", hm0=HM0, tp=TP, seed=5).build(ctx), t)
    c = sampled(paddle("irregular_piston", spectrum="jonswap", hm0=HM0, tp=TP, seed=6).build(ctx), t)
    assert np.array_equal(a, b)
    assert np.max(np.abs(a[:, 0] - c[:, 0])) > 0.3 * np.max(np.abs(a[:, 0]))


def test_stored_signal_matches_the_component_sum_and_wraps():
    """The cubic Hermite interpolation of the stored signal against X = sum A_n sin(2 pi f_n t + phi_n),
    A_n = a_n / transfer(k_n h), and the exact wrap after the repeat period 1/df."""
    wm = paddle("irregular_piston", spectrum="jonswap", hm0=HM0, tp=TP, seed=3, ramp_periods=0)
    ctx = context()
    kin = wm.build(ctx)
    sig, _ = wm.paddle_signal(ctx)
    c = sig.components
    A = c.amplitudes / transfer("irregular_piston", c.frequencies)
    w = 2 * np.pi * c.frequencies
    t = np.random.default_rng(1).uniform(0.01, 3 * c.repeat_period, 300)
    X = np.sin(np.outer(t, w) + c.phases) @ A
    U = np.cos(np.outer(t, w) + c.phases) @ (A * w)
    got = sampled(kin, t)
    err_x, err_u = np.max(np.abs(got[:, 0] - X)), np.max(np.abs(got[:, 3] - U))
    print(f"interpolation error: X {err_x:.1e} m of {np.max(np.abs(X)):.3g} m, U {err_u:.1e} m/s of "
          f"{np.max(np.abs(U)):.3g} m/s")
    assert err_x < 1e-6 * np.max(np.abs(X)) and err_u < 1e-4 * np.max(np.abs(U))
    T_r = c.repeat_period
    for t0 in (0.3, 17.0):
        assert kin(t0 + T_r, 0, 0.2, 0)[0] == pytest.approx(kin(t0, 0, 0.2, 0)[0], abs=1e-9)


@pytest.mark.parametrize("kind, extra", [("irregular_piston", {}), ("irregular_flap", {}),
                                         ("irregular_flap", {"hinge_below_bed": 0.4})])
def test_velocity_is_the_rate_of_position_and_the_paddle_starts_at_rest(kind, extra):
    wm = paddle(kind, spectrum="jonswap", hm0=HM0, tp=TP, seed=2, start_time=0.5, **extra)
    ctx = context()
    kin = wm.build(ctx)
    e = 1e-6
    for t in (0.7, 1.9, 3.0, 3.6, 40.2):  # inside and after the 3 s ramp, which starts at 0.5 s
        for y0 in (0.0, 0.25, 0.49, 0.6):
            a, b, m = kin(t + e, 0.0, y0, 0.0), kin(t - e, 0.0, y0, 0.0), kin(t, 0.0, y0, 0.0)
            assert m[3] == pytest.approx((a[0] - b[0]) / (2 * e), abs=1e-6)
            assert m[4] == pytest.approx((a[1] - b[1]) / (2 * e), abs=1e-6)
            assert math.hypot(m[6], m[7]) == pytest.approx(1.0) and m[6] > 0.9
    for t in (0.0, 0.3, 0.5):
        assert kin(t, 0.0, 0.3, 0.0)[:5] == pytest.approx((0.0, 0.3, 0.0, 0.0, 0.0))


def test_design_summary_and_defaults():
    wm = paddle("irregular_piston", spectrum="pierson_moskowitz", hm0=HM0, tp=TP, n_components=250)
    ctx = context(swl=0.8)  # bed at 0.3 m
    s = wm.summary(ctx)
    assert s["wavemaker"] == "irregular_piston" and s["source"] == "pierson_moskowitz"
    assert s["n_components"] == 250 and s["df"] == pytest.approx(2.5 / TP / 250)
    assert s["repeat_period"] == pytest.approx(100 * TP) and s["ramp_time"] == pytest.approx(2 * TP)
    assert 0.5 / TP - 1e-9 <= s["f_min"] < s["f_max"] < 3 / TP
    assert wm.rest_polyline(ctx) == pytest.approx(np.array([[0.0, 0.8 + max(0.25, 3 * HM0)], [0.0, 0.3]]))
    json.dumps(s)  # written to the run file's /meta


@pytest.mark.parametrize("wm, words", [
    ({"type": "irregular_piston"}, ["either spectrum", "neither"]),
    ({"type": "irregular_piston", "spectrum": "jonswap", "hm0": 0.1}, ["needs tp"]),
    ({"type": "irregular_piston", "spectrum": "jonswap", "hm0": 0.1, "tp": 1.0, "signal_file": "x.csv"},
     ["either spectrum", "both"]),
    ({"type": "irregular_piston", "signal_file": "x.csv", "hm0": 0.1}, ["hm0", "only with a spectrum"]),
    ({"type": "irregular_piston", "signal_file": "x.csv", "ramp_periods": 2}, ["ramp_periods", "needs tp"]),
    ({"type": "irregular_piston", "spectrum": "jonswap", "hm0": 0.1, "tp": 1.0, "f_min": 3.5}, ["f_max", "above"]),
    ({"type": "irregular_flap", "spectrum": "jonswap", "hm0": 0.1, "tp": 1.0, "gamma": 0.5}, ["gamma"]),
    ({"type": "irregular_piston", "spectrum": "bretschneider", "hm0": 0.1, "tp": 1.0}, ["spectrum"]),
])
def test_bad_irregular_configs_name_the_field(wm, words):
    scene = [{"type": "flume", "still_water_level": 0.5, "segments": [{"type": "flat", "length": 3.0}]}]
    with pytest.raises(ExperimentError) as err:
        make_experiment(name="bad", dx=0.05, scene=scene, wavemakers=[wm], time={"end": 1})
    msg = str(err.value)
    assert "wavemakers.0" in msg
    for w in words:
        assert w in msg, msg


def test_flap_refuses_large_rotations():
    wm = paddle("irregular_flap", spectrum="jonswap", hm0=0.4, tp=3.0)
    with pytest.raises(ExperimentError, match="30 degrees.*hinge_below_bed"):
        wm.build(context(depth=0.3, swl=0.3))


# ---- paddle motion from a file -----------------------------------------------------------------
def write_signal(path, t, x, header="t (s), X (m)"):
    with open(path, "w") as f:
        f.write("# lab paddle signal\n" + (header + "\n" if header else ""))
        for a, b in zip(t, x):
            f.write(f"{float(a)!r}, {float(b)!r}\n")
    return path


def truth(t):
    return 0.03 * np.sin(2 * np.pi * t / 1.3) * (1 - np.exp(-t))  # starts at rest at X = 0


def test_signal_file_reproduces_the_samples_and_interpolates_between(tmp_path):
    ts = np.arange(0.0, 20.0, 0.05)
    path = write_signal(tmp_path / "paddle.csv", ts, truth(ts))
    wm = paddle("irregular_piston", signal_file=str(path))
    ctx = context()
    kin = wm.build(ctx)
    at = sampled(kin, ts[1:])
    assert np.max(np.abs(at[:, 0] - truth(ts[1:]))) < 1e-12  # the samples themselves
    mid = ts[1:-1] + 0.025
    got = sampled(kin, mid)
    err = np.max(np.abs(got[:, 0] - truth(mid)))
    lin = np.max(np.abs(0.5 * (truth(mid - 0.025) + truth(mid + 0.025)) - truth(mid)))
    print(f"between samples: Hermite error {err:.1e} m, linear interpolation's {lin:.1e} m")
    assert err < 0.05 * lin  # the cubic Hermite spline, not straight lines
    e = 1e-6  # velocity: the rate of the position, continuous across samples
    for t in (3.0, 3.05 - 1e-9, 3.05 + 1e-9, 11.111):
        a, b = kin(t + e, 0, 0.2, 0)[0], kin(t - e, 0, 0.2, 0)[0]
        assert kin(t, 0, 0.2, 0)[3] == pytest.approx((a - b) / (2 * e), abs=1e-6)
    end = kin(25.0, 0, 0.2, 0)  # after the last sample: held, at rest
    assert end[0] == pytest.approx(truth(ts[-1])) and end[3] == 0.0
    d = wm.design(ctx)
    assert d.source.startswith("file") and d.ramp_time == 0.0 and d.grid_points == ts.size


def test_signal_file_uneven_times_with_ramp_and_relative_path(tmp_path):
    ts = np.sort(np.r_[0.0, np.random.default_rng(2).uniform(0.0, 10.0, 300), 10.0])
    ts = ts[np.r_[True, np.diff(ts) > 1e-6]]
    write_signal(tmp_path / "sig.txt", ts, truth(ts) + 0.01, header="")
    (tmp_path / "exp.yaml").write_text(
        "name: filepaddle\ndx: 0.05\ntime: {end: 1.0}\n"
        "scene: [{type: flume, still_water_level: 0.5, segments: [{type: flat, length: 2.0}]}]\n"
        "wavemakers: [{type: irregular_piston, signal_file: sig.txt, tp: 1.3, ramp_periods: 1}]\n")
    from sphframe.run.simulation import Simulation

    sim = Simulation(load_experiment(tmp_path / "exp.yaml"))  # sig.txt is next to the experiment file
    (wm,) = sim.wavemakers
    kin = wm.build(sim.ctx)
    for t in ts[ts > 1.3][::37]:  # after the ramp: the samples
        assert kin(t, 0, 0.2, 0)[0] == pytest.approx(truth(t) + 0.01, abs=1e-12)
    assert kin(0.0, 0, 0.2, 0)[0] == 0.0  # ramped from rest although the file starts at 0.01 m


def test_signal_file_experiment_survives_its_own_dump(tmp_path):
    """A sweep hands its workers the dumped experiment, every field written out: the defaults of the
    spectrum fields must not read as given beside the signal_file (they did, and every point was invalid)."""
    from sphframe.experiment.config import validate

    write_signal(tmp_path / "sig.txt", np.linspace(0.0, 2.0, 50), np.zeros(50), header="")
    (tmp_path / "exp.yaml").write_text(
        "name: filepaddle\ndx: 0.05\ntime: {end: 1.0}\n"
        "scene: [{type: flume, still_water_level: 0.5, segments: [{type: flat, length: 2.0}]}]\n"
        f"wavemakers: [{{type: irregular_piston, signal_file: {tmp_path / 'sig.txt'}, tp: 1.3, ramp_periods: 1}}]\n")
    exp = load_experiment(tmp_path / "exp.yaml")
    again = validate(exp.model_dump(mode="json"), "dumped", None)
    assert again.wavemakers[0].signal_file == exp.wavemakers[0].signal_file
    data = exp.model_dump(mode="json")
    data["wavemakers"][0]["seed"] = 4  # a real spectrum field beside the file is still refused
    with pytest.raises(ExperimentError, match="seed: only with a spectrum"):
        validate(data, "dumped", None)


def test_a_swept_signal_file_resolves_like_sphframe_run_and_its_content_is_in_the_key(tmp_path, monkeypatch):
    """A relative signal_file resolves against the experiment file's folder in a sweep's worker too
    (whatever the worker's directory), and a new signal in the same file is a new run key."""
    from sphframe.studies.sweep import SweepSpec, expand, prepare, run_point

    folder = tmp_path / "case"
    folder.mkdir()
    ts = np.linspace(0.0, 2.0, 201)
    write_signal(folder / "sig.txt", ts, 0.01 * np.sin(2 * np.pi * ts), header="")
    (folder / "exp.yaml").write_text(
        "name: filepaddle\ndx: 0.05\ntime: {end: 0.02, output_interval: 0.02}\noutput: {snapshots: false}\n"
        "scene: [{type: flume, still_water_level: 0.5, segments: [{type: flat, length: 2.0}]}]\n"
        "wavemakers: [{type: irregular_piston, signal_file: sig.txt}]\n")
    spec = SweepSpec(experiment=str(folder / "exp.yaml"), grid={"integrator.cfl": [0.2]})
    (point,) = expand(spec)
    prepare([point], spec, tmp_path)
    monkeypatch.chdir(tmp_path)  # not the experiment's folder
    out = run_point(point.experiment.model_dump(mode="json"), str(tmp_path / "runs" / f"{point.key}.h5"), 1,
                    str(point.experiment._source_path))
    assert out["status"] == "done", out
    lost = run_point(point.experiment.model_dump(mode="json"), str(tmp_path / "other" / "k.h5"), 1)
    assert lost["status"] == "invalid" and "sig.txt" in lost["message"]  # what the workers did before
    write_signal(folder / "sig.txt", ts, 0.02 * np.sin(2 * np.pi * ts), header="")
    (again,) = expand(spec)
    prepare([again], spec, tmp_path)
    assert again.key != point.key


@pytest.mark.parametrize("content, words", [
    (None, ["cannot read"]),
    ("t, X\n0, 0\n0.1, abc\n", ["line 3", "not two numbers"]),
    ("0, 0\n", ["at least 2 rows", "found 1"]),
    ("0, 0\n0.2, 0.01\n0.1, 0.02\n", ["increase strictly", "row 3"]),
    ("0, 0\n0.1, nan\n", ["not finite"]),
    ("-1, 0\n0.1, 0.0\n", [">= 0 s"]),
    ("0, 0.02\n0.1, 0.03\n", ["starts at X = 0.02", "ramp_periods"]),
])
def test_bad_signal_files_raise_an_error_naming_the_file(tmp_path, content, words):
    path = tmp_path / "lab_signal.csv"
    if content is not None:
        path.write_text(content)
    wm = paddle("irregular_piston", signal_file=str(path))
    with pytest.raises(ExperimentError) as err:
        wm.build(context())
    msg = str(err.value)
    assert "lab_signal.csv" in msg, msg
    for w in words:
        assert w in msg, msg


@pytest.mark.parametrize("kind", ["fifo", "folder"])
def test_a_signal_file_that_is_not_a_regular_file_is_refused_without_reading_it(tmp_path, kind):
    """A FIFO would block the read forever: it is refused at once, as a folder is, naming the file."""
    import os
    import threading

    path = tmp_path / "lab_signal.csv"
    if kind == "fifo":
        os.mkfifo(path)
    else:
        path.mkdir()
    wm = paddle("irregular_piston", signal_file=str(path))
    outcome = {}

    def build():
        try:
            wm.build(context())
        except ExperimentError as exc:
            outcome["msg"] = str(exc)

    worker = threading.Thread(target=build, daemon=True)
    worker.start()
    worker.join(10.0)
    assert not worker.is_alive(), "reading the signal file blocked"
    assert "lab_signal.csv" in outcome["msg"] and "not a regular file" in outcome["msg"], outcome


# ---- per-wave overtopping of irregular seas ----------------------------------------------------
BOUNDS = np.array([10.0, 11.3, 13.1, 14.0, 15.6, 17.9, 19.0, 20.4, 22.2, 23.5, 25.0])  # 10 waves (s)
PER_WAVE = np.array([0.0, 0.004, 0.0, 0.0, 0.021, 0.0, 0.0007, 0.0, 0.0, 0.0093])  # m^3/m


def cumulative(t, bounds=BOUNDS, volumes=PER_WAVE, start=0.45, length=0.35):
    """Each wave's tongue crosses from `start` to `start + length` of the wave (smooth ramps)."""
    v = np.zeros_like(t)
    for t0, t1, vol in zip(bounds[:-1], bounds[1:], volumes):
        a = t0 + start * (t1 - t0)
        s = np.clip((t - a) / (length * (t1 - t0)), 0.0, 1.0)
        v += vol * 0.5 * (1 - np.cos(np.pi * s))
    return v


def test_per_wave_volumes_pov_vmax_q():
    t = np.arange(5.0, 30.0, 0.01)
    r = ot.irregular_overtopping(t, cumulative(t), BOUNDS, threshold=1e-4)
    assert np.allclose(r.volumes, PER_WAVE, atol=1e-12)
    assert r.n_waves == 10 and r.n_overtopping == 4 and r.pov == pytest.approx(0.4)
    assert r.vmax == pytest.approx(0.021)
    assert r.q == pytest.approx(PER_WAVE.sum() / 15.0)
    assert r.mean_volume == pytest.approx(PER_WAVE.sum() / 4) and r.mean_period == pytest.approx(1.5)
    assert r.exceedance.tolist() == pytest.approx([0.021, 0.0093, 0.004, 0.0007])
    # a threshold above the small tongue drops it
    assert ot.irregular_overtopping(t, cumulative(t), BOUNDS, threshold=1e-3).n_overtopping == 3
    none = ot.irregular_overtopping(t, np.zeros_like(t), BOUNDS)
    assert none.pov == 0 and none.vmax == 0 and math.isnan(none.mean_volume)
    with pytest.raises(ValueError, match="increasing"):
        ot.irregular_overtopping(t, cumulative(t), BOUNDS[::-1])
    with pytest.raises(ValueError, match="outside the record"):
        ot.irregular_overtopping(t, cumulative(t), np.r_[BOUNDS, 40.0])


def test_boundaries_from_a_toe_gauge_and_the_quiet_lag():
    """Waves at the toe with down-crossings at BOUNDS - 0.6 s; the tongues arrive 0.6 s later than
    at BOUNDS' own waves.  The quiet lag moves the down-crossings between the tongues, and the
    per-wave volumes come out whole (no tongue split between two waves)."""
    t = np.arange(5.0, 30.0, 0.01)
    toe = np.zeros_like(t)
    b = BOUNDS - 0.6
    for t0, t1 in zip(b[:-1], b[1:]):  # one sine wave per interval, down-crossing at both ends
        inside = (t >= t0) & (t < t1)
        toe[inside] = -0.05 * np.sin(2 * np.pi * (t[inside] - t0) / (t1 - t0))
    down = ot.wave_boundaries(t, toe, kind="down")
    assert np.allclose(down, b[1:], atol=0.011)  # b[0]: the record is flat before it, no crossing
    v = cumulative(t)
    split = ot.irregular_overtopping(t, v, down + 0.6 + 0.55 * 1.5)  # boundaries across the tongues
    lag = ot.quiet_lag(t, v, down, max_lag=1.5)
    r = ot.irregular_overtopping(t, v, down + lag)
    print(f"quiet lag {lag:.3f} s; volumes {np.round(r.volumes * 1e3, 3).tolist()} l/m")
    assert (split.volumes > 1e-6).sum() > (PER_WAVE > 0).sum()  # badly placed boundaries split tongues
    assert 0.6 - 0.05 * 1.5 <= lag <= 0.6 + 0.45 * 1.5 + 0.05 * 1.5  # between the tongues
    assert np.allclose(r.volumes, PER_WAVE[1:], atol=1e-9)  # each tongue whole, in its own wave


# ---- EurOtop (2018) against hand-worked numbers ---------------------------------------------------
def test_eurotop_smooth_slope_by_hand():
    """Hm0 = 2 m, Tm-1,0 = 6 s, cot alpha = 3, Rc = 3 m, no reductions (gamma = 1), EurOtop 2018 eqs.
    5.10-5.13 worked by hand (5 significant digits):

        L_m-1,0 = g T^2 / (2 pi) = 9.81 * 36 / 6.28319 = 56.207 m;  s = Hm0 / L = 0.035583
        xi = tan(alpha) / sqrt(s) = 0.33333 / 0.18863 = 1.7671
        mean (5.10):  0.023 / sqrt(1/3) * xi = 0.039837 * 1.7671 = 0.070397
                      (2.7 * 3 / (1.7671 * 2))^1.3 = 2.2919^1.3 = 2.9393,  exp(-2.9393) = 0.052907
                      q* = 0.070397 * 0.052907 = 0.0037245
        cap (5.11):   0.09 exp(-(1.5 * 3 / 2)^1.3) = 0.09 exp(-2.8697) = 0.0051027  (not active)
        q = q* sqrt(g Hm0^3) = 0.0037245 * 8.8589 = 0.032995 m^3/s/m
        design (5.12): 0.026 * 1.73205 * 1.7671 * exp(-(2.5 * 3 / 3.5342)^1.3) = 0.079578 * exp(-2.6601)
                      = 0.0055685 -> q = 0.049331 m^3/s/m (cap 5.13: 0.1035 exp(-(2.025)^1.3) = 0.0077 not active)
        5 % (a, b = 0.023 - 1.645 * 0.003, 2.7 + 1.645 * 0.20 = 0.018065, 3.029):
                      0.018065 * 1.73205 * 1.7671 * exp(-(9.087 / 3.5342)^1.3) = 0.055292 * exp(-3.4133)
                      = 0.0018225 -> q5 = 0.016145 m^3/s/m
        Ru2% (5.1): min(1.65 * 1.7671, 4 - 1.5 / sqrt(1.7671)) * Hm0 = min(2.9157, 2.8716) * 2 = 5.7432 m
        Pov = exp(-(sqrt(-ln 0.02) * Rc / Ru2%)^2) = exp(-(1.9779 * 0.52236)^2) = exp(-1.0674) = 0.34388
        Weibull b = 0.73 + 55 (q / (g Hm0 Tm-1,0))^0.8 = 0.73 + 55 * (2.8028e-4)^0.8 = 0.73 + 0.07913 = 0.80913
        N_w = 1000, Tm = 6 / 1.1 = 5.4545 s:  mean V = q Tm / Pov = 0.52336 m^3/m;
        a = 0.52336 / Gamma(1 + 1/b) = 0.52336 / Gamma(2.2359) = 0.52336 / 1.1240 = 0.46563
        Vmax = a (ln(Pov N_w))^(1/b) = 0.46563 * ln(343.88)^1.2359 = 0.46563 * 5.8404^1.2359 = 4.124 m^3/m
    """
    args = (2.0, 6.0, 3.0, 3.0)
    q = ot.eurotop_smooth_slope(*args)
    assert q == pytest.approx(0.032995, rel=1e-3)
    assert ot.eurotop_smooth_slope(*args, coefficients="design") == pytest.approx(0.049331, rel=1e-3)
    q5, q95 = ot.eurotop_smooth_slope_band(*args)
    assert q5 == pytest.approx(0.016145, rel=2e-3)
    assert q5 < q < q95
    assert ot.eurotop_runup_2percent(2.0, 6.0, 3.0) == pytest.approx(5.7432, rel=1e-4)
    v = ot.eurotop_overtopping_volumes(q, *args, n_waves=1000)
    assert v.pov == pytest.approx(0.34388, rel=1e-3)
    assert v.b == pytest.approx(0.80913, rel=1e-4)
    assert v.mean_volume == pytest.approx(0.52336, rel=1e-3)
    assert v.a == pytest.approx(0.46563, rel=2e-3)
    assert v.vmax == pytest.approx(4.124, rel=3e-3)
    # a crest at the 2 % run-up level is overtopped by 2 % of the waves; Rc <= 0: every wave
    assert ot.eurotop_overtopping_volumes(q, 2.0, 6.0, 3.0, 5.7432, 1000).pov == pytest.approx(0.02, rel=1e-3)
    assert ot.eurotop_overtopping_volumes(q, 2.0, 6.0, 3.0, 0.0, 1000).pov == 1.0


# ---- `sphframe analyse` on a synthetic irregular run ----------------------------------------------
class _Cfg:
    def __init__(self, **kw):
        self.kw = kw

    def model_dump_json(self):
        return json.dumps(self.kw)


class Probe:
    """Stands in for a probe plugin when writing a run file by hand."""

    def __init__(self, name, type_name, columns, units, **cfg):
        self.name, self.type_name = name, type_name
        self._cols, self._units = columns, units
        self.config = _Cfg(type=type_name, name=name, **cfg)

    def columns(self):
        return self._cols

    def units(self):
        return self._units


def write_irregular_run(path, toe_x=9.0, section=12.0):
    """A run file (sphframe.run.output layout) with a JONSWAP gauge record and tongues overtopping after
    some of its waves."""
    from sphframe.run.output import OutputWriter

    c = sp.random_phase_components("jonswap", 0.1, 1.5, seed=9)
    dt, end = 0.02, 400.0
    t = np.arange(0.0, end, dt)
    eta = c.elevation(t)
    eta[t < 2.0] = 0.0
    down = ot.wave_boundaries(t, eta, "down")
    heights = ot.irregular_overtopping(t, np.cumsum(np.abs(eta)), down).volumes  # any positive proxy
    vols = np.where(heights > np.quantile(heights, 0.8), 0.002 * heights / heights.max(), 0.0)
    v = cumulative(t, down + 0.8, vols, start=0.3, length=0.3)
    w = OutputWriter(path, overwrite=True)
    exp = {"name": "irr", "dx": 0.02, "wavemakers": [{"type": "irregular_piston", "spectrum": "jonswap", "hm0": 0.1,
                                                       "tp": 1.5, "seed": 9}]}
    n = 4
    w.write_header(json.dumps(exp), {"sphframe": "test"}, dict(dim=2, dx=0.02, still_water_level=0.5, rho0=1000.0),
                   {"pid": np.arange(n), "kind": np.zeros(n, np.int8), "mass": np.ones(n)})
    w.write_meta("structure", {"cot_alpha": 3.0, "Rc": 0.12})
    gauge = Probe("gauges", "gauge", [f"eta_x{toe_x:g}", "eta_x2"], ["m", "m"])
    over = Probe("crest", "overtopping", ["cumulative_volume", "particles_crossed", "rate", "seaward_crossings"],
                 ["m^3/m", "-", "m^3/s/m", "-"], x=section, y_min=0.62)
    for p in (gauge, over):
        w.add_probe(p)
    for k in range(t.size):
        w.probe_row("gauges", t[k], (eta[k], eta[k]))
        w.probe_row("crest", t[k], (v[k], 0.0, 0.0, 0.0))
    w.close("completed", steps=1, time=float(t[-1]))
    return path, t, eta, v, down


def test_analyse_reports_spectra_and_irregular_overtopping_beside_eurotop(tmp_path, capsys):
    from sphframe.analysis.run import analyse_run
    from sphframe.cli import main

    path, t, eta, v, down = write_irregular_run(tmp_path / "irr.h5")
    r = analyse_run(path)
    assert r.irregular
    spec = {s.column: s for s in r.spectra}
    p = spec["eta_x9"].params
    assert p.hm0 == pytest.approx(0.1, rel=0.02) and p.tp == pytest.approx(1.5, rel=0.05)
    (io,) = r.irregular_overtopping
    assert io.toe == "gauges/eta_x9"  # nearest seaward of the section at x = 12 m
    st = io.stats
    ref = ot.irregular_overtopping(t, v, down[(down + io.lag >= t[0]) & (down + io.lag <= t[-1])] + io.lag,
                                   threshold=0.5 * 0.02**2)
    assert st.n_overtopping == ref.n_overtopping and st.vmax == pytest.approx(ref.vmax)
    assert 0.1 < st.pov < 0.3 and st.n_waves > 200
    assert io.inputs["Hm0"][0] == pytest.approx(p.hm0) and io.inputs["Tm10"][0] == pytest.approx(p.tm10)
    assert io.eurotop_mean == pytest.approx(ot.eurotop_smooth_slope(p.hm0, p.tm10, 3.0, 0.12))
    lo, hi = io.eurotop_band
    assert lo < io.eurotop_mean < hi
    assert io.eurotop_volumes.n_waves == st.n_waves
    # the regular section's EurOtop uses the same spectral Hm0 and Tm-1,0
    assert r.overtopping[0].eurotop_mean == pytest.approx(io.eurotop_mean)
    text = r.report()
    for words in ("spectra (Welch", "gauges/eta_x9: Hm0 = ", "irregular overtopping crest", "Pov = ",
                  "EurOtop 2018 smooth slope", "5-95 %", "simulated / EurOtop mean: q"):
        assert words in text, text
    # options: --tm and --hm0 replace the spectral values; a named toe gauge
    r2 = analyse_run(path, hm0=0.09, tm=1.3, toe_gauge="eta_x2", wave_lag=0.0)
    io2 = r2.irregular_overtopping[0]
    assert io2.toe == "gauges/eta_x2" and io2.lag == 0.0
    assert io2.eurotop_mean == pytest.approx(ot.eurotop_smooth_slope(0.09, 1.3, 3.0, 0.12))
    assert main(["analyse", str(path), "--tm", "1.3", "--toe-gauge", "eta_x9", "--json", str(tmp_path / "r.json")]) == 0
    out = capsys.readouterr().out
    assert "Tm10 = 1.3 (option)" in out
    d = json.loads((tmp_path / "r.json").read_text())
    assert d["irregular_overtopping"][0]["stats"]["n_overtopping"] == st.n_overtopping
    assert main(["analyse", str(path), "--toe-gauge", "eta_x99"]) == 2
    assert "toe gauge 'eta_x99'" in capsys.readouterr().err


def write_reflected_run(path, kr=0.5, hm0=0.1, tp=1.5, depth=0.5, seed=4):
    """A run file whose gauges see an incident JONSWAP sea and its reflection Kr (phase 0.7 rad at x = 0):
    a Mansard-Funke triple at 3.0 / 3.0 + Lp/10 / 3.0 + Lp/4 m and a toe gauge at 5 m, in a flat flume
    scene of depth ``depth``; tongues overtop a section at 8 m after the largest waves."""
    from sphframe.run.output import OutputWriter

    lp = linear.wavelength(tp, depth)
    xs = [3.0, round(3.0 + lp / 10, 4), round(3.0 + lp / 4, 4), 5.0]
    c = sp.random_phase_components("jonswap", hm0, tp, seed=seed)
    k = np.asarray(linear.wavenumber(1 / c.frequencies, depth))
    dt = tp / 20
    t = np.arange(0.0, 300 * tp, dt)
    ph = np.outer(t, 2 * np.pi * c.frequencies) + c.phases
    etas = [np.cos(ph - k * x) @ c.amplitudes + kr * np.cos(ph + k * x + 0.7) @ c.amplitudes for x in xs]
    down = ot.wave_boundaries(t, etas[-1], "down")
    proxy = ot.irregular_overtopping(t, np.cumsum(np.abs(etas[-1])), down).volumes
    v = cumulative(t, down + 0.8, np.where(proxy > np.quantile(proxy, 0.8), 0.002, 0.0), start=0.3, length=0.3)
    exp = {"name": "refl", "dx": 0.02,
           "scene": [{"type": "flume", "still_water_level": depth, "segments": [
               {"type": "flat", "length": 6.0}, {"type": "slope", "ratio": 3, "to_freeboard": 0.1},
               {"type": "flat", "length": 1.0}]}],
           "wavemakers": [{"type": "irregular_piston", "spectrum": "jonswap", "hm0": hm0, "tp": tp, "seed": seed}]}
    w = OutputWriter(path, overwrite=True)
    w.write_header(json.dumps(exp), {"sphframe": "test"}, dict(dim=2, dx=0.02, still_water_level=depth, rho0=1000.0),
                   {"pid": np.arange(4), "kind": np.zeros(4, np.int8), "mass": np.ones(4)})
    gauge = Probe("gauges", "gauge", [f"eta_x{x:g}" for x in xs], ["m"] * 4)
    over = Probe("crest", "overtopping", ["cumulative_volume", "particles_crossed", "rate", "seaward_crossings"],
                 ["m^3/m", "-", "m^3/s/m", "-"], x=8.0)
    for pr in (gauge, over):
        w.add_probe(pr)
    for i in range(t.size):
        w.probe_row("gauges", t[i], tuple(e[i] for e in etas))
        w.probe_row("crest", t[i], (v[i], 0.0, 0.0, 0.0))
    w.close("completed", steps=1, time=float(t[-1]))
    return path, xs


def test_analyse_separates_the_incident_sea_for_eurotop(tmp_path, capsys):
    """--reflection-gauges: Kr and the incident Hm0 / Tm-1,0 from the triple are EurOtop's inputs; without it
    the toe gauge's total Hm0 (incident + reflected: sqrt(1 + Kr^2) times higher) is, with a note."""
    from sphframe.analysis.run import analyse_run
    from sphframe.cli import main

    path, xs = write_reflected_run(tmp_path / "refl.h5", kr=0.5)
    triple = [f"eta_x{x:g}" for x in xs[:3]]
    r = analyse_run(path, reflection_gauges=list(reversed(triple)))  # any order: sorted by x
    rf = r.reflection
    with capsys.disabled():
        print(f"Kr {rf.kr:.4f} (0.5), incident Hm0 {rf.hm0_incident:.4f} m (0.1), Tm-1,0 {rf.incident.tm10:.4f} s, "
              f"depth {rf.depth} m from {rf.depth_source}")
    assert rf.gauges == tuple(f"gauges/{c}" for c in triple) and rf.positions == tuple(xs[:3])
    assert rf.depth == pytest.approx(0.5) and "flume" in rf.depth_source
    assert rf.kr == pytest.approx(0.5, abs=0.03) and rf.hm0_incident == pytest.approx(0.1, rel=0.03)
    assert not rf.notes  # good spacing: no warning
    (io,) = r.irregular_overtopping
    assert io.inputs["Hm0"] == (rf.hm0_incident, f"incident Hm0 of the Mansard-Funke triple {', '.join(rf.gauges)}")
    assert io.inputs["Tm10"][0] == pytest.approx(rf.incident.tm10)
    assert io.inputs["cot_alpha"][0] == pytest.approx(3.0) and io.inputs["Rc"][0] == pytest.approx(0.1)
    assert io.eurotop_mean == pytest.approx(ot.eurotop_smooth_slope(rf.hm0_incident, rf.incident.tm10, 3.0, 0.1))
    assert not any("total (incident + reflected)" in n for n in io.notes)
    # without the triple: the toe gauge's total height, about sqrt(1.25) x the incident one, and the note
    (io0,) = analyse_run(path).irregular_overtopping
    assert io0.inputs["Hm0"][0] > 1.05 * rf.hm0_incident and any("--reflection-gauges" in n for n in io0.notes)
    # options still win; the depth as an option
    r2 = analyse_run(path, reflection_gauges=triple, reflection_depth=0.5, hm0=0.09)
    assert r2.irregular_overtopping[0].inputs["Hm0"] == (0.09, "option") and r2.reflection.depth_source == "option"
    # the command line
    assert main(["analyse", str(path), "--reflection-gauges", ",".join(triple)]) == 0
    out = capsys.readouterr().out
    assert "incident / reflected (Mansard-Funke" in out and f"Kr = {rf.kr:.3g}" in out
    for bad, words in ((["--reflection-gauges", "eta_x3,eta_x99,eta_x5"], "'eta_x99' is not a gauge column"),
                       (["--reflection-gauges", ",".join(triple), "--reflection-depth", "-1"], "reflection_depth")):
        assert main(["analyse", str(path), *bad]) == 2
        err = capsys.readouterr().err
        assert words in err and "Traceback" not in err, err
    with pytest.raises(SystemExit) as exc:  # argparse: usage and one error line
        main(["analyse", str(path), "--reflection-gauges", "eta_x3,eta_x5"])
    assert exc.value.code == 2 and "three comma-separated gauge columns" in capsys.readouterr().err


# ---- a short flume run with the compiled irregular piston -----------------------------------------
def test_short_flume_run_with_the_irregular_piston(tmp_path):
    """A tiny flat flume (h = 0.3 m, dx = h/6, 1.6 m) driven by a JONSWAP piston for 3 s: the run completes,
    the paddle particles sit where the compiled kinematics puts them, and waves reach the gauges."""
    from sphframe.run.output import read_probe
    from sphframe.run.simulation import Simulation

    start = time.perf_counter()
    out = tmp_path / "irregular_flume.h5"
    exp = make_experiment(
        name="irregular_flume", dx=0.05,
        scene=[{"type": "flume", "still_water_level": 0.3, "behind_paddle": 0.2,
                "segments": [{"type": "flat", "length": 1.6}]}],
        wavemakers=[{"type": "irregular_piston", "spectrum": "jonswap", "hm0": 0.03, "tp": 1.1, "seed": 1,
                     "ramp_periods": 1}],
        probes=[{"type": "gauge", "name": "g", "x": [0.5, 0.8], "interval": 0.05}],
        integrator={"type": "predictor_corrector", "cfl": 0.3}, time={"end": 3.0, "output_interval": 3.0},
        output={"path": str(out), "snapshots": False})
    sim = Simulation(exp)
    assert sim.run().status == "completed"
    (wm,) = sim.wavemakers
    kin = wm.build(sim.ctx)
    s = sim.state
    paddle_ = np.flatnonzero(s.kind == 2)
    assert paddle_.size > 5
    expected = np.array([kin(sim.time, s.pos0[0, i], s.pos0[1, i], 0.0) for i in paddle_])
    assert np.allclose(s.pos[:, paddle_].T, expected[:, :2], atol=1e-9)  # the mover ran the compiled kinematics
    assert np.allclose(s.vel[:, paddle_].T, expected[:, 3:5], atol=1e-9)
    assert np.ptp(expected[:, 0] - s.pos0[0, paddle_]) < 1e-12 and abs(expected[0, 0] - s.pos0[0, paddle_[0]]) > 0
    _, g = read_probe(out, "g")
    late = g[:, 0] > 1.5
    std = g[late, 1:].std(axis=0)
    print(f"run {time.perf_counter() - start:.1f} s wall; eta std at the gauges {np.round(std * 1e3, 2).tolist()} mm "
          f"(target Hm0/4 = 7.5 mm, ramp 1.1 s)")
    assert np.all(np.isfinite(g[:, 1:]))
    assert np.all(std > 0.15 * 0.03 / 4)


# Opt-in (about 55 min on 2 threads): validation/irregular_generation.py at Hm0/dx = 14, the acceptance of
# the irregular generation (docs/irregular.md, "Generation in the flume"): the gauge one peak wavelength
# from the paddle within 10 % of the target Hm0 and Tp within 5 %.  Measured 2026-12-20: 0.911 at 1 Lp,
# 0.886 at 1.5 Lp (missed there), Tp 0.890 s against 0.897 s.
def _generation_script():
    """validation/irregular_generation.py as a module (a fresh one each call: its settings are globals)."""
    import importlib.util
    import sys
    from pathlib import Path

    folder = Path(__file__).resolve().parent.parent / "validation"
    if str(folder) not in sys.path:
        sys.path.insert(0, str(folder))  # the script imports its sibling resumable.py
    spec = importlib.util.spec_from_file_location("irregular_generation", folder / "irregular_generation.py")
    ig = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(ig)
    return ig


def test_generation_flume_gauges_stop_short_of_the_sponge_and_the_run_covers_their_windows():
    ig = _generation_script()
    assert ig.gauges() == (0.5, 1.0, 1.5) and ig.end_time() == pytest.approx(14.0 * ig.TP)
    ig.FLAT = 3.6
    assert ig.gauges() == (0.5, 1.0, 1.5, 2.0, 2.5) and ig.sponge_start() == pytest.approx(2.7)
    assert ig.end_time() > ig.window(2.5 * ig.LP)[1] > 14.0 * ig.TP
    assert ig.results_dir().name == "irregular_generation_L3.6"
    exp = ig.experiment("unused.h5")
    assert exp.probes[0].x == pytest.approx([g * ig.LP for g in ig.gauges()])
    assert exp.time.end == pytest.approx(ig.end_time())


def test_generation_flume_as_an_experiment_file_for_sweeps(tmp_path):
    """--write-experiment: the script's flume as YAML, the same experiment as the script runs."""
    ig = _generation_script()
    ig.RESOLUTION, ig.DX, ig.FLAT = 7.0, ig.HM0 / 7.0, 3.6
    ig.write_experiment(tmp_path / "flume.yaml")
    exp = load_experiment(tmp_path / "flume.yaml")
    script = ig.experiment(tmp_path / "x.h5")
    assert exp.dx == pytest.approx(ig.DX) and exp.time.end == pytest.approx(ig.end_time())
    assert exp.probes[0].x == pytest.approx(script.probes[0].x) and len(exp.probes[0].x) == 5
    assert exp.wavemakers[0].hm0 == ig.HM0 and exp.terms[0].x_start == pytest.approx(2.7 * ig.LP)
    assert exp.output.snapshots is False
    assert exp.model_dump(exclude={"output"}) == script.model_dump(exclude={"output"})


@pytest.mark.validation
def test_irregular_sea_reaches_the_target_hm0_one_wavelength_from_the_paddle(tmp_path):
    ig = _generation_script()
    ig.RESOLUTION, ig.DX = 14.0, ig.HM0 / 14.0
    ig.run(tmp_path)
    data = np.loadtxt(tmp_path / "record.csv", delimiter=",", skiprows=1)
    rows = {r["x_over_Lp"]: r for r in ig.summarise(data[:, 0], data)}
    print(rows)
    assert set(rows) == set(ig.gauges())
    one = rows[1.0]
    assert abs(one["measured_over_target"] - 1.0) <= 0.10, one
    assert abs(one["Tp_measured"] / ig.TP - 1.0) <= 0.05, one


@pytest.mark.validation
def test_irregular_sea_with_kernel_correction_reaches_the_target_hm0_one_to_two_wavelengths_out(tmp_path):
    """Hm0/dx = 10 with the term kernel_correction (about 45 min on 2 threads): the gauges at 1 and
    1.5 Lp measure Hm0 within 10 % of the target (docs/irregular.md: 0.922 and 0.926 on 2026-12-21)."""
    ig = _generation_script()
    ig.KERNEL_CORRECTION = True
    assert any(t["type"] == "kernel_correction" for t in ig.experiment(tmp_path / "x.h5").model_dump()["terms"])
    ig.run(tmp_path)
    data = np.loadtxt(tmp_path / "record.csv", delimiter=",", skiprows=1)
    rows = {r["x_over_Lp"]: r for r in ig.summarise(data[:, 0], data)}
    print(rows)
    for x in (1.0, 1.5):
        assert abs(rows[x]["measured_over_target"] - 1.0) <= 0.10, rows[x]
        assert abs(rows[x]["Tp_measured"] / ig.TP - 1.0) <= 0.05, rows[x]


def test_analyse_plot_irregular_sea(tmp_path, capsys):
    """--plot on an irregular sea with a Mansard-Funke triple: the cumulative volume against EurOtop's q and
    the per-wave volumes against its Weibull distribution, the gauges and spectra (with the target), and the
    incident / reflected spectra."""
    import matplotlib.image as mpimg

    from sphframe.cli import main

    path, xs = write_reflected_run(tmp_path / "refl.h5", kr=0.5)
    triple = ",".join(f"eta_x{x:g}" for x in xs[:3])
    assert main(["analyse", str(path), "--reflection-gauges", triple, "--plot-dir", str(tmp_path / "f")]) == 0
    capsys.readouterr()
    names = sorted(p.name for p in (tmp_path / "f").glob("*.png"))
    assert names == ["refl_gauges.png", "refl_overtopping_crest.png", "refl_reflection.png"]
    for name in names:
        png = tmp_path / "f" / name
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 20_000
        img = mpimg.imread(png)[..., :3]
        assert len(np.unique((img * 255).astype(np.uint8).reshape(-1, 3), axis=0)) > 20
