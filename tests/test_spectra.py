"""Irregular-wave spectra (sphframe.analysis.spectra): the target spectra, random-phase synthesis, spectral
moments and parameters of records with known answers, and the Mansard & Funke three-gauge separation of
synthetic incident + reflected seas.  Pure numpy/scipy; each test prints what it measured."""
import math
import warnings

import numpy as np
import pytest

from sphframe.analysis import linear
from sphframe.analysis import spectra as sp

HM0, TP = 0.10, 1.5  # m, s


# ---- target spectra ------------------------------------------------------------------------------
@pytest.mark.parametrize("gamma", [1.0, 2.0, 3.3, 7.0])
def test_spectra_hold_hm0_and_peak_at_fp(gamma):
    f = np.linspace(1e-4, 30.0 / TP, 600_001)
    S = sp.jonswap(f, HM0, TP, gamma)
    m0 = np.trapezoid(S, f)
    assert 4.0 * math.sqrt(m0) == pytest.approx(HM0, rel=1e-6)
    assert f[np.argmax(S)] == pytest.approx(1.0 / TP, rel=1e-4)
    if gamma == 1.0:
        assert np.allclose(S, sp.pierson_moskowitz(f, HM0, TP), rtol=1e-12, atol=0)
    # the peak: PM's value times gamma (times C)
    assert sp.jonswap(1.0 / TP, HM0, TP, gamma) == pytest.approx(
        sp.jonswap_normalisation(gamma) * gamma * sp.pierson_moskowitz(1.0 / TP, HM0, TP), rel=1e-12)


def test_jonswap_normalisation_against_goda():
    assert sp.jonswap_normalisation(1.0) == pytest.approx(1.0, abs=1e-9)
    c = sp.jonswap_normalisation(3.3)
    print(f"C(3.3) = {c:.5f}, Goda 1 - 0.287 ln 3.3 = {1 - 0.287 * math.log(3.3):.5f}")
    assert c == pytest.approx(0.6558, abs=2e-4)
    for g in (2.0, 3.3, 5.0):
        assert sp.jonswap_normalisation(g) == pytest.approx(1 - 0.287 * math.log(g), rel=3e-3)
    with pytest.raises(ValueError, match="gamma"):
        sp.jonswap_normalisation(0.5)


# ---- synthesis -----------------------------------------------------------------------------------
def test_components_are_a_periodic_band_with_the_target_variance():
    c = sp.random_phase_components("jonswap", HM0, TP, n_components=300, seed=4)
    fp = 1.0 / TP
    assert c.frequencies.size == 300
    assert c.frequencies.min() >= 0.5 * fp - 1e-12 and c.frequencies.max() < 3.0 * fp
    assert c.df == pytest.approx(2.5 * fp / 300)
    assert np.allclose(c.frequencies / c.df, np.round(c.frequencies / c.df), atol=1e-9)  # whole multiples
    assert np.allclose(np.diff(c.frequencies), c.df)
    assert 4.0 * math.sqrt(c.m0) == pytest.approx(HM0, rel=1e-12)
    assert c.repeat_period == pytest.approx(120 * TP)
    t = np.linspace(0.0, 20.0, 101)
    assert np.allclose(c.elevation(t + c.repeat_period), c.elevation(t), atol=1e-9 * HM0)
    # amplitudes follow the spectrum's shape (rescaled to the band's Hm0)
    S = sp.jonswap(c.frequencies, HM0, TP)
    ratio = c.amplitudes / np.sqrt(2 * S * c.df)
    assert np.allclose(ratio, ratio[0], rtol=1e-12) and 1.0 < ratio[0] < 1.02


def test_same_seed_same_sea_other_seed_other_sea():
    a = sp.random_phase_components("pierson_moskowitz", HM0, TP, seed=11)
    b = sp.random_phase_components("pierson_moskowitz", HM0, TP, seed=11)
    c = sp.random_phase_components("pierson_moskowitz", HM0, TP, seed=12)
    assert np.array_equal(a.phases, b.phases) and np.array_equal(a.amplitudes, b.amplitudes)
    assert not np.allclose(a.phases, c.phases)
    t = np.linspace(0, 60, 600)
    assert np.array_equal(a.elevation(t), b.elevation(t))
    assert np.max(np.abs(a.elevation(t) - c.elevation(t))) > 0.3 * HM0


@pytest.mark.parametrize("spectrum", ["jonswap", "pierson_moskowitz"])
@pytest.mark.parametrize("seed", [1, 2])
def test_synthesised_sea_has_the_target_spectrum(spectrum, seed):
    """The linear elevation at x = 0 from the components, 500 Tp at Tp/20: Welch's estimate gives the
    target Hm0 within 2 % and Tp within 5 %."""
    c = sp.random_phase_components(spectrum, HM0, TP, seed=seed)
    t = np.arange(0.0, 500 * TP, TP / 20)
    p = sp.spectral_parameters(sp.wave_spectrum(t, c.elevation(t)))
    e_h, e_t = p.hm0 / HM0 - 1, p.tp / TP - 1
    print(f"{spectrum} seed {seed}: Hm0 error {e_h * 100:+.2f} %, Tp error {e_t * 100:+.2f} %")
    assert abs(e_h) < 0.02
    assert abs(e_t) < 0.05


def test_band_and_count_options_and_errors():
    c = sp.random_phase_components("jonswap", HM0, TP, f_min=0.4, f_max=1.6, n_components=60, seed=0)
    assert c.frequencies.size == 60 and c.df == pytest.approx(0.02)
    assert c.frequencies[0] == pytest.approx(0.4) and c.frequencies[-1] == pytest.approx(1.58)
    for kw, words in (({"f_min": 1.0, "f_max": 0.5}, "f_max"), ({"n_components": 0}, "n_components"),
                      ({"seed": -1}, "seed"), ({"hm0": -1.0}, "hm0")):
        args = dict(spectrum="jonswap", hm0=HM0, tp=TP) | kw
        with pytest.raises(ValueError, match=words):
            sp.random_phase_components(**args)
    with pytest.raises(ValueError, match="spectrum"):
        sp.random_phase_components("bretschneider", HM0, TP)


# ---- moments and parameters of known records -----------------------------------------------------
@pytest.mark.parametrize("method", ["welch", "periodogram"])
def test_single_sinusoid(method):
    """a cos(2 pi f0 t): m0 = a^2/2, Hm0 = 2 sqrt 2 a, and every period is 1/f0.  f0 falls between
    bins of the estimate (leakage) for the Welch method."""
    a, f0 = 0.05, 0.6137
    t = np.arange(0.0, 600.0, 0.05)
    spec = sp.wave_spectrum(t, a * np.cos(2 * np.pi * f0 * t + 0.4), method=method)
    p = sp.spectral_parameters(spec)
    errs = {k: v for k, v in (("Hm0", p.hm0 / (2 * math.sqrt(2) * a) - 1), ("Tp", p.tp * f0 - 1),
                              ("Tm-1,0", p.tm10 * f0 - 1), ("Tm01", p.tm01 * f0 - 1), ("Tm02", p.tm02 * f0 - 1))}
    print(method, {k: f"{v * 100:+.3f} %" for k, v in errs.items()}, f"df = {spec.df:.4f} Hz")
    assert abs(errs["Hm0"]) < 2e-3
    for k in ("Tm-1,0", "Tm01", "Tm02"):
        assert abs(errs[k]) < 2e-3, k
    assert abs(errs["Tp"]) < (0.01 if method == "welch" else 0.03)  # the periodogram's bins: no leakage help


def test_jonswap_realisation_matches_the_target_moments():
    """A 500 Tp JONSWAP record: the periods from the moments agree with those of the target spectrum
    (integrated over the generated band) within 1 %."""
    c = sp.random_phase_components("jonswap", HM0, TP, seed=7)
    f = np.linspace(c.frequencies[0] - c.df / 2, c.frequencies[-1] + c.df / 2, 200_001)
    S = sp.jonswap(f, HM0, TP)
    m = {n: np.trapezoid(f**n * S, f) for n in (-1, 0, 1, 2)}
    target = {"tm10": m[-1] / m[0], "tm01": m[0] / m[1], "tm02": math.sqrt(m[0] / m[2])}
    t = np.arange(0.0, 500 * TP, TP / 20)
    p = sp.spectral_parameters(sp.wave_spectrum(t, c.elevation(t)))
    got = {"tm10": p.tm10, "tm01": p.tm01, "tm02": p.tm02}
    print({k: f"{got[k]:.4f} s vs {target[k]:.4f} s ({(got[k] / target[k] - 1) * 100:+.2f} %)" for k in got})
    for k in got:
        assert got[k] == pytest.approx(target[k], rel=0.01), k
    assert target["tm10"] == pytest.approx(TP / 1.1, rel=0.02)  # EurOtop's Tp = 1.1 Tm-1,0 for JONSWAP 3.3


def test_uneven_sampling_is_resampled_and_band_limits_apply():
    a, f0 = 0.03, 0.8
    rng = np.random.default_rng(0)
    t = np.cumsum(0.02 + 0.004 * rng.random(20000))  # probes sample at the first step after their time
    spec = sp.wave_spectrum(t, a * np.sin(2 * np.pi * f0 * t))
    assert spec.resampled and spec.dt == pytest.approx(np.median(np.diff(t)))
    p = sp.spectral_parameters(spec)
    assert p.hm0 == pytest.approx(2 * math.sqrt(2) * a, rel=5e-3) and p.tp == pytest.approx(1 / f0, rel=5e-3)
    # a band that leaves the wave out has (almost) nothing in it
    hi = sp.spectral_parameters(spec, f_min=2.0)
    assert hi.m0 < 1e-4 * p.m0 and hi.f_min >= 2.0


def test_record_errors():
    t = np.arange(100) * 0.1
    with pytest.raises(ValueError, match="increasing"):
        sp.wave_spectrum(t[::-1], np.sin(t))
    with pytest.raises(ValueError, match="finite"):
        sp.wave_spectrum(t, np.where(t > 5, np.nan, 0.0))
    with pytest.raises(ValueError, match="longer than the record"):
        sp.wave_spectrum(t, np.sin(t), segment_duration=100.0)
    with pytest.raises(ValueError, match="method"):
        sp.wave_spectrum(t, np.sin(t), method="fft")
    with pytest.raises(ValueError, match="m0 = 0"):
        sp.spectral_parameters(sp.wave_spectrum(t, np.zeros_like(t)))


# ---- Mansard & Funke ---------------------------------------------------------------------------
DEPTH = 0.5
LP = linear.wavelength(TP, DEPTH)
GOOD = np.array([2.0, 2.0 + LP / 10, 2.0 + LP / 4])  # x12 = Lp/10, x13 = Lp/4


def sea(positions, kr, phase, seed=3, n_periods=300):
    """eta_p(t) of an incident JONSWAP sea and its reflection Kr e^{i phase} (reflected at x = 0)."""
    c = sp.random_phase_components("jonswap", HM0, TP, seed=seed)
    k = np.asarray(linear.wavenumber(1 / c.frequencies, DEPTH))
    t = np.arange(0.0, n_periods * TP, TP / 20)
    ph = np.outer(t, 2 * np.pi * c.frequencies) + c.phases
    return t, [np.cos(ph - k * x) @ c.amplitudes + kr * np.cos(ph + k * x + phase) @ c.amplitudes
               for x in positions]


@pytest.mark.parametrize("kr", [0.0, 0.3, 1.0])
def test_mansard_funke_recovers_kr_and_the_incident_sea(kr):
    t, etas = sea(GOOD, kr, phase=0.7)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # good spacing: no warning
        r = sp.reflection_mansard_funke(t, *etas, GOOD, DEPTH)
    print(f"Kr {kr}: estimated {r.kr:.4f} (error {r.kr - kr:+.4f}), incident Hm0 error "
          f"{(r.hm0_incident / HM0 - 1) * 100:+.2f} %, Tp error {(r.tp / TP - 1) * 100:+.2f} %, "
          f"noise/signal {r.noise_ratio:.1e}")
    assert abs(r.kr - kr) < 0.02
    assert r.hm0_incident == pytest.approx(HM0, rel=0.02)
    assert r.hm0_reflected == pytest.approx(kr * HM0, abs=0.02 * HM0)
    assert r.tp == pytest.approx(TP, rel=0.05)
    assert r.incident.hm0 == pytest.approx(r.hm0_incident, rel=1e-12)
    assert not r.spacing_warnings and r.noise_ratio < 1e-3


def test_mansard_funke_spacing_rules():
    assert sp.mansard_funke_spacing(0.1, 0.25, 1.0) == []
    assert any("L/10" in b for b in sp.mansard_funke_spacing(0.02, 0.25, 1.0))
    assert any("L/6" in b for b in sp.mansard_funke_spacing(0.1, 0.5, 1.0))
    assert any("L/5" in b for b in sp.mansard_funke_spacing(0.1, 0.2, 1.0))
    assert any("3L/10" in b for b in sp.mansard_funke_spacing(0.1, 0.3, 1.0))


def test_mansard_funke_warns_on_bad_spacing_and_refuses_a_singular_one():
    close = np.array([2.0, 2.0 + 0.02 * LP, 2.0 + 0.05 * LP])  # gauges bunched within Lp/20
    t, etas = sea(close, 0.3, 0.7, n_periods=120)
    with pytest.warns(RuntimeWarning, match=r"x12 = 0\.02\d L \(should be about L/10\); x13 = 0\.05\d L"):
        sp.reflection_mansard_funke(t, *etas, close, DEPTH)
    with pytest.raises(ValueError, match="Mansard-Funke gauge spacing"):
        sp.reflection_mansard_funke(t, *etas, close, DEPTH, strict=True)
    half = np.array([2.0, 2.0 + LP / 2, 2.0 + LP])  # every spacing a multiple of Lp/2 at the peak
    t, etas = sea(half, 0.3, 0.7, n_periods=120)
    with pytest.raises(ValueError, match="singular"):
        sp.reflection_mansard_funke(t, *etas, half, DEPTH, f_min=0.5 / TP, f_max=2 / TP)
    with pytest.raises(ValueError, match="increasing"):
        sp.reflection_mansard_funke(t, *etas, half[::-1], DEPTH)
