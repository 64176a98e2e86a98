"""Tests of sphframe.analysis.linear against PHYSICS.md §3-4 and linear-theory limits."""

import numpy as np
import pytest

from sphframe.analysis import (
    biesel_transfer,
    deep_water_wavelength,
    flap_transfer,
    linear_velocity_profile,
    madsen_second_order_amplitude,
    piston_flap_transfer,
    piston_transfer,
    stroke_for_height,
    wavelength,
    wavenumber,
)

g = 9.81


# --- dispersion relation -------------------------------------------------------------------

def test_dispersion_residual_over_wide_range():
    T, h = np.meshgrid(np.geomspace(0.3, 30.0, 25), np.geomspace(0.01, 500.0, 25))
    k = wavenumber(T, h)
    assert k.shape == T.shape
    omega2 = (2 * np.pi / T) ** 2
    assert np.max(np.abs(g * k * np.tanh(k * h) - omega2) / omega2) < 1e-12
    kh = k * h
    assert kh.min() < 1e-2 and kh.max() > 50  # both limits are really exercised


def test_dispersion_limits():
    T = 2.0
    omega = 2 * np.pi / T
    assert wavenumber(T, 1000.0) == pytest.approx(omega**2 / g, rel=1e-12)  # deep water
    h = 1e-5  # kh ≈ 0.003, O((kh)²/6) = 2e-6 from the shallow limit
    assert wavenumber(T, h) == pytest.approx(omega / np.sqrt(g * h), rel=1e-5)  # shallow water
    assert deep_water_wavelength(T) == pytest.approx(g * T**2 / (2 * np.pi), rel=1e-14)
    assert wavelength(T, 1000.0) == pytest.approx(deep_water_wavelength(T), rel=1e-12)


def test_scalar_in_scalar_out_and_validation():
    assert isinstance(wavenumber(4.73, 3.0), float)
    assert isinstance(wavelength(4.73, 3.0), float)
    with pytest.raises(ValueError):
        wavenumber(-1.0, 3.0)
    with pytest.raises(ValueError):
        wavenumber(4.0, 0.0)


@pytest.mark.parametrize(
    "T, h, L_paper",
    [(4.73, 3.0, 23.4), (3.79, 1.15, 12.0), (5.2, 6.0, 34.0)],  # PHYSICS.md §3, cases 3.1-3.3
)
def test_paper_wavelengths(T, h, L_paper):
    assert wavelength(T, h) == pytest.approx(L_paper, rel=0.01)


def test_paper_case_31_values():
    L = wavelength(4.73, 3.0)
    assert L == pytest.approx(23.342, abs=1e-3)
    assert wavenumber(4.73, 3.0) * 3.0 == pytest.approx(0.8075, abs=1e-4)  # kh ≈ 0.81


# --- wavemaker transfer functions ----------------------------------------------------------

def piston_ref(kh):  # PHYSICS.md §4, as written there
    return 2 * (np.cosh(2 * kh) - 1) / (np.sinh(2 * kh) + 2 * kh)


def flap_ref(kh):  # PHYSICS.md §4, as written there
    return 4 * np.sinh(kh) * (kh * np.sinh(kh) - np.cosh(kh) + 1) / (kh * (np.sinh(2 * kh) + 2 * kh))


KH = np.array([0.05, 0.3, 0.8075, 1.5, 3.0, 8.0])


def test_closed_forms_match_physics_md():
    np.testing.assert_allclose(piston_transfer(KH), piston_ref(KH), rtol=1e-12)
    np.testing.assert_allclose(flap_transfer(KH), flap_ref(KH), rtol=1e-12)


def test_transfer_limits():
    kh = 1e-4
    assert piston_transfer(kh) == pytest.approx(kh, rel=1e-6)  # shallow: H/S = kh
    assert flap_transfer(kh) == pytest.approx(kh / 2, rel=1e-6)  # shallow: H/S = kh/2
    assert piston_transfer(40.0) == pytest.approx(2.0, rel=1e-12)  # deep: H/S = 2
    assert flap_transfer(40.0) == pytest.approx(2.0 * (1 - 1 / 40.0), rel=1e-12)
    assert piston_transfer(800.0) == pytest.approx(2.0)  # no overflow
    assert np.all(flap_transfer(KH) < piston_transfer(KH))


def test_general_profile_integral_reproduces_closed_forms():
    for kh in KH:
        assert biesel_transfer(kh, lambda s: np.ones_like(s)) == pytest.approx(piston_ref(kh), rel=1e-12)
        assert biesel_transfer(kh, lambda s: s) == pytest.approx(flap_ref(kh), rel=1e-12)


@pytest.mark.parametrize("l", [0.0, 0.5, 3.0, 20.0])
def test_piston_flap_against_integral(l):
    h = 3.0
    for kh in KH:
        numeric = biesel_transfer(kh, lambda s: (s * h + l) / (h + l))  # x(z) = [1 + (z-h)/(h+l)]
        assert piston_flap_transfer(kh, h, l) == pytest.approx(numeric, rel=1e-12)


def test_piston_flap_limits():
    assert piston_flap_transfer(KH, 3.0, 0.0) == pytest.approx(flap_transfer(KH), rel=1e-14)
    np.testing.assert_allclose(piston_flap_transfer(KH, 3.0, np.inf), piston_transfer(KH), rtol=1e-14)
    np.testing.assert_allclose(piston_flap_transfer(KH, 3.0, 1e9), piston_transfer(KH), rtol=1e-8)
    vals = [piston_flap_transfer(0.8, 3.0, l) for l in (0.0, 1.0, 5.0, 50.0)]
    assert np.all(np.diff(vals) > 0)  # deeper hinge -> more piston-like -> more efficient


def test_paper_piston_amplitude():
    S = stroke_for_height(1.0, 4.73, 3.0, kind="piston")
    assert S / 2 == pytest.approx(0.624, abs=5e-4)  # PHYSICS.md §3: amplitude 0.624 m


def test_stroke_for_height_kinds():
    H, T, h = 0.4, 3.79, 1.15
    kh = wavenumber(T, h) * h
    assert stroke_for_height(H, T, h, "piston") == pytest.approx(H / piston_ref(kh), rel=1e-12)
    assert stroke_for_height(H, T, h, "flap") == pytest.approx(H / flap_ref(kh), rel=1e-12)
    S_pf = stroke_for_height(H, T, h, "piston_flap", hinge_below_bed=0.7)
    assert S_pf == pytest.approx(H / piston_flap_transfer(kh, h, 0.7), rel=1e-12)
    assert stroke_for_height(H, T, h, "piston") < S_pf < stroke_for_height(H, T, h, "flap")
    with pytest.raises(ValueError):
        stroke_for_height(H, T, h, "plunger")


# --- Madsen second order and velocity profile ----------------------------------------------

def test_madsen_value_and_validity():
    H, T, h = 1.0, 4.73, 3.0
    kh = wavenumber(T, h) * h
    expected = H**2 / (32 * h) * (3 * np.cosh(kh) / np.sinh(kh) ** 3 - 2 / piston_ref(kh))
    a2, valid = madsen_second_order_amplitude(H, T, h)
    assert a2 == pytest.approx(expected, rel=1e-12)
    assert a2 == pytest.approx(0.03195, abs=1e-5)
    assert valid  # H L²/h³ = 20.2 < 8π²/3 = 26.3
    assert madsen_second_order_amplitude(H, T, h, strict=True)[0] == a2


def test_madsen_invalid_long_wave():
    a2, valid = madsen_second_order_amplitude(1.0, 8.0, 3.0)  # H L²/h³ ≈ 60
    assert not valid and a2 > 0
    with pytest.raises(ValueError, match="8π²/3"):
        madsen_second_order_amplitude(1.0, 8.0, 3.0, strict=True)


def test_madsen_vanishes_in_deep_water():
    # the correction tends to H²/(32h)(0 - 2/2) -> -H²/(32 h) (bounded, small) in deep water
    a2, valid = madsen_second_order_amplitude(0.1, 1.0, 50.0)
    assert valid and a2 == pytest.approx(-0.1**2 / (32 * 50.0), rel=1e-6)


def test_velocity_profile():
    H, T, h = 1.0, 4.73, 3.0
    k, omega = wavenumber(T, h), 2 * np.pi / T
    assert linear_velocity_profile(H, T, h, 0.0) == pytest.approx(H * omega / 2 / np.tanh(k * h), rel=1e-12)
    assert linear_velocity_profile(H, T, h, -h) == pytest.approx(H * omega / 2 / np.sinh(k * h), rel=1e-12)
    # depth-integrated flux amplitude = (H/2) c (linearised continuity)
    z = np.linspace(-h, 0, 20001)
    u = linear_velocity_profile(H, T, h, z)
    flux = np.sum(0.5 * (u[1:] + u[:-1]) * np.diff(z))
    assert flux == pytest.approx(H / 2 * omega / k, rel=1e-7)
    # shallow-water limit: uniform u = (H/2) sqrt(g/h)
    assert linear_velocity_profile(0.01, 60.0, 1.0, -0.5) == pytest.approx(0.005 * np.sqrt(g / 1.0), rel=1e-3)
    with pytest.raises(ValueError):
        linear_velocity_profile(H, T, h, 0.1)
    with pytest.raises(ValueError):
        linear_velocity_profile(H, T, h, -3.5)
