"""Tests of sphframe.analysis.overtopping: discharge statistics and EurOtop (PHYSICS.md §3, §5)."""

import numpy as np
import pytest

from sphframe.analysis import eurotop_smooth_slope, mean_discharge, per_wave_statistics

g = 9.81


def synthetic_record(volumes, boundaries, dt=1e-3):
    """Cumulative volume with each wave's volume delivered as a smooth pulse inside the wave."""
    t = np.arange(boundaries[0] - 1.0, boundaries[-1] + 1.0, dt)
    v = np.zeros_like(t)
    for vol, a, b in zip(volumes, boundaries[:-1], boundaries[1:]):
        # volume arrives between 20 % and 60 % of the wave (a run-up tongue crossing the crest)
        s = np.clip((t - (a + 0.2 * (b - a))) / (0.4 * (b - a)), 0.0, 1.0)
        v += vol * 0.5 * (1 - np.cos(np.pi * s))
    return t, v


def test_mean_discharge_linear_ramp():
    t = np.linspace(0.0, 50.0, 1001)
    v = 0.2 * t + 3.0
    assert mean_discharge(t, v, 10.0, 40.0) == pytest.approx(0.2, rel=1e-12)
    assert mean_discharge(t, v, 10.02, 39.97) == pytest.approx(0.2, rel=1e-12)  # interpolated ends
    with pytest.raises(ValueError):
        mean_discharge(t, v, 40.0, 10.0)
    with pytest.raises(ValueError):
        mean_discharge(t, v, 10.0, 60.0)


def test_per_wave_statistics_regular_waves():
    T, H = 4.73, 1.0
    volumes = np.array([0.05, 0.9, 1.2, 0.7, 1.0, 1.1, 0.4, 2.0])  # m³/m per wave
    bounds = 12.0 + T * np.arange(volumes.size + 1)  # first arrival at 12 s
    t, v = synthetic_record(volumes, bounds)
    st = per_wave_statistics(t, v, bounds, 2, 6, H)  # the paper: 2nd to 6th wave
    sel = volumes[1:6]
    np.testing.assert_allclose(st.volumes, sel, rtol=1e-9)
    np.testing.assert_allclose(st.durations, T)
    assert st.Q == pytest.approx(sel.sum() / (5 * T), rel=1e-9)
    assert st.Q == pytest.approx(mean_discharge(t, v, bounds[1], bounds[6]), rel=1e-12)
    scale = H * np.sqrt(g * H)
    mu_i = sel / T / scale
    assert st.mu == pytest.approx(st.Q / scale, rel=1e-12)
    np.testing.assert_allclose(st.mu_i, mu_i, rtol=1e-9)
    assert st.sigma == pytest.approx(np.std(mu_i, ddof=1), rel=1e-9)
    assert st.cv == pytest.approx(np.std(mu_i, ddof=1) / np.mean(mu_i), rel=1e-9)
    # hand value: volumes 0.9, 1.2, 0.7, 1.0, 1.1 -> mean 0.98, sample std 0.19235
    assert st.cv == pytest.approx(0.192354 / 0.98, rel=1e-5)
    pop = per_wave_statistics(t, v, bounds, 2, 6, H, ddof=0)
    assert pop.sigma == pytest.approx(np.std(mu_i), rel=1e-9)


def test_per_wave_statistics_unequal_waves():
    bounds = np.array([0.0, 4.0, 9.0, 12.0, 18.0])
    volumes = np.array([0.3, 1.0, 0.6, 1.8])
    t, v = synthetic_record(volumes, bounds)
    H = 0.4
    st = per_wave_statistics(t, v, bounds, 2, 4, H)
    # Q is the window volume over the window duration, not the mean of the q_i
    assert st.Q == pytest.approx(3.4 / 14.0, rel=1e-9)
    np.testing.assert_allclose(st.discharges, [1.0 / 5, 0.6 / 3, 1.8 / 6], rtol=1e-9)
    assert st.n1 == 2 and st.n2 == 4 and st.volumes.size == 3


def test_per_wave_statistics_errors():
    bounds = np.arange(0.0, 30.0, 5.0)
    t, v = synthetic_record(np.ones(5), bounds)
    with pytest.raises(ValueError):
        per_wave_statistics(t, v, bounds, 2, 6, 1.0)  # only 5 waves
    with pytest.raises(ValueError):
        per_wave_statistics(t, v, bounds, 0, 3, 1.0)  # 1-based
    with pytest.raises(ValueError):
        per_wave_statistics(t, v, bounds[::-1], 1, 3, 1.0)


# --- EurOtop ---------------------------------------------------------------------------------

def test_eurotop_check_value():
    q = eurotop_smooth_slope(2.0, 5.0, 3.0, 5.0, coefficients="design")
    assert float(f"{q * 1e3:.4g}") == 0.8414  # l/s/m, PHYSICS.md §5


def test_eurotop_mean_value_by_hand():
    Hm0, T, cot, Rc = 2.0, 5.0, 3.0, 5.0
    L0 = g * T**2 / (2 * np.pi)
    xi = (1 / cot) / np.sqrt(Hm0 / L0)
    expected = np.sqrt(g * Hm0**3) * 0.023 / np.sqrt(1 / cot) * xi * np.exp(-((2.7 * Rc / (xi * Hm0)) ** 1.3))
    q = eurotop_smooth_slope(Hm0, T, cot, Rc)
    assert q == pytest.approx(expected, rel=1e-12)
    assert q < eurotop_smooth_slope(Hm0, T, cot, Rc, coefficients="design")


def test_eurotop_cap_and_factors():
    Hm0 = 2.0
    # steep slope, long wave: large ξ, the non-breaking maximum governs
    q = eurotop_smooth_slope(Hm0, 10.0, 1.0, 0.0, coefficients="design")
    assert q == pytest.approx(0.1035 * np.sqrt(g * Hm0**3), rel=1e-12)
    q = eurotop_smooth_slope(Hm0, 10.0, 1.0, 1.0)
    assert q == pytest.approx(0.09 * np.exp(-(1.5 * 1.0 / Hm0) ** 1.3) * np.sqrt(g * Hm0**3), rel=1e-12)
    base = eurotop_smooth_slope(Hm0, 5.0, 3.0, 3.0)
    assert eurotop_smooth_slope(Hm0, 5.0, 3.0, 3.0, gamma_f=0.6) < base
    Rc = np.array([0.5, 1.0, 2.0, 4.0])
    qs = eurotop_smooth_slope(Hm0, 5.0, 3.0, Rc)
    assert qs.shape == Rc.shape and np.all(np.diff(qs) < 0)
    with pytest.raises(ValueError):
        eurotop_smooth_slope(Hm0, 5.0, 3.0, -1.0)
    with pytest.raises(ValueError):
        eurotop_smooth_slope(Hm0, 5.0, 3.0, 1.0, coefficients="median")
