"""Tests of sphframe.analysis.waves on synthetic signals with known content."""

import numpy as np
import pytest

from sphframe.analysis import harmonic_amplitudes, reflection_goda_suzuki, wavenumber, zero_crossing

T = 3.79  # case 3.2 period (s)
OMEGA = 2 * np.pi / T
AMPS = np.array([0.18, 0.045, 0.02, 0.01])  # fundamental + 3 harmonics (m), cf. case 3.2 gauges
PHASES = np.array([0.3, -1.1, 2.0, 0.7])


def nonlinear_signal(t, amps=AMPS, phases=PHASES, mean=0.0):
    n = np.arange(1, len(amps) + 1)
    return mean + np.sum(amps[:, None] * np.cos(np.outer(n, OMEGA * t) - phases[:, None]), axis=0)


# --- zero crossing -------------------------------------------------------------------------

@pytest.mark.parametrize("kind", ["up", "down"])
def test_zero_crossing_sine(kind):
    dt = T / 37.3  # non-integer number of samples per period
    t = np.arange(0.0, 12.5 * T, dt) + 0.123
    a = 0.2
    res = zero_crossing(t, a * np.sin(OMEGA * t), kind=kind)
    assert res.n_waves == (11 if kind == "up" else 12)  # up: t = T..12T, down: 0.5T..12.5T
    np.testing.assert_allclose(res.periods, T, rtol=1e-3)
    np.testing.assert_allclose(res.heights, 2 * a, rtol=1e-3)
    assert res.mean_height == pytest.approx(2 * a, rel=1e-3)
    assert res.mean_period == pytest.approx(T, rel=1e-4)
    # up-crossings of sin are at t = jT, down-crossings at (j + 1/2) T
    offset = 0.0 if kind == "up" else 0.5
    phase = (res.crossing_times / T - offset) % 1.0
    assert np.all(np.minimum(phase, 1 - phase) < 1e-4)
    assert res.crossing_times.size == res.n_waves + 1


def test_zero_crossing_nonlinear_signal():
    dt = T / 23.7  # coarse, non-integer sampling: parabolic peak refinement matters here
    t = np.arange(0.0, 10 * T, dt)
    eta = nonlinear_signal(t)
    dense = nonlinear_signal(np.linspace(0, T, 200001))
    H_true = dense.max() - dense.min()
    res = zero_crossing(t, eta)
    assert res.n_waves == 9
    # linear interpolation of the crossing times at 23.7 samples per period: ~0.1 % per wave
    np.testing.assert_allclose(res.periods, T, rtol=3e-3)
    assert res.mean_period == pytest.approx(T, rel=5e-4)
    np.testing.assert_allclose(res.heights, H_true, rtol=0.01)


def test_zero_crossing_varying_waves():
    # three wave trains with different heights and periods, joined at up-crossings
    spec = [(0.3, 2.0), (0.5, 3.0), (0.2, 2.5)] * 2
    t_parts, e_parts, t0 = [], [], 0.0
    for H, Tw in spec:
        tt = np.arange(0.0, Tw, Tw / 60.7)
        t_parts.append(t0 + tt)
        e_parts.append(H / 2 * np.sin(2 * np.pi * tt / Tw))
        t0 += Tw
    t, eta = np.concatenate(t_parts), np.concatenate(e_parts)
    t, eta = np.append(t, t0), np.append(eta, 0.0)
    res = zero_crossing(t, eta)
    # the first up-crossing is the sample at t = 0 on the level, which is not a crossing: the
    # first detected crossing is at the start of wave 2
    np.testing.assert_allclose(res.heights, [H for H, _ in spec[1:]], rtol=5e-3)
    np.testing.assert_allclose(res.periods, [Tw for _, Tw in spec[1:]], rtol=5e-3)


def test_zero_crossing_level_and_errors():
    t = np.linspace(0, 10 * T, 2001)
    res = zero_crossing(t, 0.05 + 0.1 * np.sin(OMEGA * t), level=0.05)
    np.testing.assert_allclose(res.heights, 0.2, rtol=1e-3)
    assert zero_crossing(t, np.zeros_like(t)).n_waves == 0
    with pytest.raises(ValueError):
        zero_crossing(t, np.zeros(5))
    with pytest.raises(ValueError):
        zero_crossing(t, np.zeros_like(t), kind="sideways")


# --- harmonic amplitudes -------------------------------------------------------------------

def test_harmonics_non_integer_samples_per_period():
    dt = T / 41.37
    t = np.arange(0.0, 8.6 * T, dt)
    extra = 0.004 * np.cos(5 * OMEGA * t + 0.4) + 0.003 * np.cos(6 * OMEGA * t)  # not fitted
    eta = nonlinear_signal(t, mean=0.012) + extra
    res = harmonic_amplitudes(t, eta, T, t_start=1.234)
    assert res.n_periods == 8
    assert res.t_end - res.t_start == pytest.approx(8 * T)
    np.testing.assert_allclose(res.amplitudes, AMPS, rtol=0.01)
    np.testing.assert_allclose(res.frequencies, np.arange(1, 5) / T)
    assert res.mean == pytest.approx(0.012, abs=1e-4)
    np.testing.assert_allclose(np.angle(np.exp(1j * (res.phases - PHASES))), 0, atol=0.01)


def test_harmonics_irregular_sampling_and_noise():
    rng = np.random.default_rng(1)
    t = np.sort(rng.uniform(0.0, 12 * T, 6000))  # SPH output at a variable time step
    eta = nonlinear_signal(t) + 2e-4 * rng.standard_normal(t.size)
    res = harmonic_amplitudes(t, eta, T, n_periods=10, t_start=0.5)
    assert res.n_periods == 10
    np.testing.assert_allclose(res.amplitudes, AMPS, rtol=0.01)


def test_harmonics_exact_for_pure_harmonic_signal():
    t = np.linspace(0, 5 * T, 777)
    res = harmonic_amplitudes(t, nonlinear_signal(t), T, n_harmonics=4)
    np.testing.assert_allclose(res.amplitudes, AMPS, rtol=1e-10)
    res6 = harmonic_amplitudes(t, nonlinear_signal(t), T, n_harmonics=6)
    np.testing.assert_allclose(res6.amplitudes, np.r_[AMPS, 0, 0], atol=1e-12)


def test_harmonics_errors():
    t = np.linspace(0, 3 * T, 300)
    eta = nonlinear_signal(t)
    with pytest.raises(ValueError):
        harmonic_amplitudes(t, eta, T, n_periods=4)  # record too short
    with pytest.raises(ValueError):
        harmonic_amplitudes(t, eta, T, t_start=2.5 * T)  # less than one period left
    with pytest.raises(ValueError):
        harmonic_amplitudes(t[::40], eta[::40], T)  # below Nyquist for the 4th harmonic


# --- Goda & Suzuki -------------------------------------------------------------------------

def two_gauge_record(a_i, kr, phase_r, x1, dl, h, t, second=0.0):
    k = wavenumber(T, h)

    def eta(x):
        inc = a_i * np.cos(OMEGA * t - k * x) + second * np.cos(2 * (OMEGA * t - k * x))
        ref = kr * a_i * np.cos(OMEGA * t + k * x + phase_r)
        return inc + ref

    return eta(x1), eta(x1 + dl)


@pytest.mark.parametrize("kr, dl", [(0.35, 2.0), (0.0, 3.0), (0.8, 4.5), (0.2, 1.0)])
def test_goda_suzuki_recovers_kr(kr, dl):
    h = 1.15
    t = np.arange(0.0, 30.0, 0.0137)
    e1, e2 = two_gauge_record(0.2, kr, 1.3, 9.5, dl, h, t, second=0.03)
    res = reflection_goda_suzuki(t, e1, e2, dl, h, T, t_start=3.0)
    assert res.incident_amplitude == pytest.approx(0.2, rel=1e-3)
    assert res.reflected_amplitude == pytest.approx(kr * 0.2, abs=2e-4)
    assert res.kr == pytest.approx(kr, abs=1e-3)
    assert res.spacing_over_wavelength == pytest.approx(dl * wavenumber(T, h) / (2 * np.pi))


def test_goda_suzuki_gauge_order_matters():
    h, dl = 1.15, 2.0
    t = np.arange(0.0, 30.0, 0.02)
    e1, e2 = two_gauge_record(0.2, 0.4, 0.0, 0.0, dl, h, t)
    swapped = reflection_goda_suzuki(t, e2, e1, dl, h, T)  # gauge 2 placed on the paddle side
    assert swapped.kr == pytest.approx(1 / 0.4, rel=1e-3)


def test_goda_suzuki_spacing_checks():
    h = 1.15
    L = 2 * np.pi / wavenumber(T, h)
    t = np.arange(0.0, 30.0, 0.02)
    dl = 0.02 * L
    e1, e2 = two_gauge_record(0.2, 0.3, 0.0, 0.0, dl, h, t)
    with pytest.warns(RuntimeWarning, match="0.05-0.45"):
        res = reflection_goda_suzuki(t, e1, e2, dl, h, T)
    assert res.kr == pytest.approx(0.3, abs=1e-3)  # noise-free, so still correct
    with pytest.raises(ValueError, match="outside"):
        reflection_goda_suzuki(t, e1, e2, dl, h, T, strict=True)
    with pytest.raises(ValueError):  # Δl = L/2: singular
        reflection_goda_suzuki(t, e1, e2, 0.5 * L, h, T)
