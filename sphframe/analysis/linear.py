"""Linear (first-order) wave theory and wavemaker transfer functions.

Conventions (SI units throughout): ``period`` T in s, ``depth`` h in m, ``g`` in m/s²,
wave height H = crest-to-trough (m), paddle stroke S = full excursion at the still-water
level (m), i.e. the paddle moves between -S/2 and +S/2.  Reference: PHYSICS.md §4.

Biesel's far-field transfer function for a paddle whose horizontal displacement is
``(S/2) f(z) cos(ωt)``, with z measured up from the bed (0 ≤ z ≤ h) and f(h) = 1, is

    H / S = 4 sinh(kh) / (sinh 2kh + 2kh) · k ∫_0^h f(z) cosh(kz) dz.

f = 1 gives the piston, f = z/h the flap hinged at the bed and f = (z + l)/(h + l) the
piston-flap hinged a distance l below the bed (the SPHysics paddle).  The closed forms used
below follow from ``k ∫_0^h z cosh(kz) dz = h sinh kh - (cosh kh - 1)/k`` and
``(cosh kh - 1)/sinh kh = tanh(kh/2)``, which give the overflow-safe forms
piston = 2 tanh kh / (1 + 2kh/sinh 2kh) and flap = piston · (1 - tanh(kh/2)/kh).
"""

from __future__ import annotations

import numpy as np

G = 9.81

__all__ = [
    "wavenumber",
    "wavelength",
    "deep_water_wavelength",
    "piston_transfer",
    "flap_transfer",
    "piston_flap_transfer",
    "biesel_transfer",
    "stroke_for_height",
    "madsen_second_order_amplitude",
    "linear_velocity_profile",
    "evanescent_wavenumbers",
    "piston_near_field",
]


def _positive(name, value):
    arr = np.asarray(value, dtype=float)
    if not np.all(np.isfinite(arr)) or np.any(arr <= 0):
        raise ValueError(f"{name} must be finite and > 0, got {value!r}")
    return arr


def _out(arr):
    """Return a Python float for 0-d results, the array otherwise."""
    return float(arr) if np.ndim(arr) == 0 else arr


def wavenumber(period, depth, g=G, tol=1e-12, max_iter=50):
    """Wavenumber k (rad/m) solving the linear dispersion relation ω² = g k tanh(kh).

    Parameters
    ----------
    period : float or array, wave period T (s), > 0.
    depth : float or array, still-water depth h (m), > 0 (broadcast against ``period``).
    g : gravity (m/s²).
    tol : relative tolerance on kh of the Newton iteration (default 1e-12).

    Newton iteration on F(y) = y tanh y - ω²h/g for y = kh, started from the explicit
    approximation of Fenton & McKee (1990), y0 = x / tanh(x^(3/4))^(2/3) with x = ω²h/g
    (error < 2 %), which converges in 2-4 iterations for any depth.
    Returns a float for scalar input, an array otherwise.
    """
    T = _positive("period", period)
    h = _positive("depth", depth)
    x = (2.0 * np.pi / T) ** 2 * h / g  # deep-water k0*h
    y = x / np.tanh(x**0.75) ** (2.0 / 3.0)
    for _ in range(max_iter):
        th = np.tanh(y)
        step = (y * th - x) / (th + y * (1.0 - th**2))
        y = y - step
        if np.all(np.abs(step) <= tol * y):
            break
    else:  # pragma: no cover - the iteration converges quadratically from y0
        raise RuntimeError("dispersion relation: Newton iteration did not converge")
    return _out(y / h)


def wavelength(period, depth, g=G):
    """Linear wavelength L = 2π/k (m) for period T (s) in depth h (m)."""
    return _out(2.0 * np.pi / np.asarray(wavenumber(period, depth, g)))


def miche_limit(period, depth, g=G):
    """Miche's (1944) breaking limit H_max = 0.142 L tanh(kh) (m) of a wave of period T (s) in depth
    h (m), L and k from linear dispersion: 0.142 L0 in deep water, 0.89 h in shallow water."""
    k = np.asarray(wavenumber(period, depth, g))
    return _out(0.142 * 2.0 * np.pi / k * np.tanh(k * np.asarray(depth, float)))


def deep_water_wavelength(period, g=G):
    """Deep-water wavelength L0 = g T² / (2π) (m) for period T (s)."""
    T = _positive("period", period)
    return _out(g * T**2 / (2.0 * np.pi))


def _biesel_factor(kh):
    """4 sinh kh / (sinh 2kh + 2kh) = 2 / (cosh kh + kh / sinh kh)."""
    return 2.0 / (np.cosh(kh) + kh / np.sinh(kh))


def _piston(kh):
    """Piston H/S in the overflow-safe form 2 tanh kh / (1 + 2kh / sinh 2kh)."""
    with np.errstate(over="ignore"):
        return 2.0 * np.tanh(kh) / (1.0 + 2.0 * kh / np.sinh(2.0 * kh))


def piston_transfer(kh):
    """Piston wavemaker height-to-stroke ratio H/S (-) for relative depth kh (-).

    H/S = 2 (cosh 2kh - 1) / (sinh 2kh + 2kh)  (Biesel; S = full stroke).
    Limits: kh (shallow water), 2 (deep water).
    """
    kh = _positive("kh", kh)
    return _out(_piston(kh))


def flap_transfer(kh):
    """Bed-hinged flap wavemaker H/S (-) for relative depth kh (-); S = stroke at the SWL.

    H/S = 4 sinh kh (kh sinh kh - cosh kh + 1) / [kh (sinh 2kh + 2kh)].
    Limits: kh/2 (shallow water), 2 (deep water).
    """
    kh = _positive("kh", kh)
    return _out(_piston(kh) * (1.0 - np.tanh(0.5 * kh) / kh))


def piston_flap_transfer(kh, depth, hinge_depth_below_bed):
    """Piston-flap wavemaker H/S (-), hinge a distance l (m) below the bed (SPHysics paddle).

    Paddle displacement x(z, t) = [1 + (z - h)/(h + l)] (S/2) cos ωt, z up from the bed,
    so that the stroke at the SWL is S.  Integrating Biesel's formula over this profile:

        H/S = 4 sinh kh / (sinh 2kh + 2kh) · [sinh kh - (cosh kh - 1) / (k (h + l))],  k = kh/h.

    l = 0 gives :func:`flap_transfer`, l → ∞ gives :func:`piston_transfer`.

    Parameters
    ----------
    kh : relative depth (-).
    depth : still-water depth h at the paddle (m).
    hinge_depth_below_bed : l (m), ≥ 0 (``np.inf`` for a piston).
    """
    kh = _positive("kh", kh)
    h = _positive("depth", depth)
    l = np.asarray(hinge_depth_below_bed, dtype=float)
    if np.any(l < 0) or np.any(np.isnan(l)):
        raise ValueError("hinge_depth_below_bed must be >= 0")
    rel = (h + l) / h  # (h + l)/h, k (h + l) = kh * rel
    return _out(_piston(kh) * (1.0 - np.tanh(0.5 * kh) / (kh * rel)))


def biesel_transfer(kh, profile, n_points=64):
    """H/S (-) for an arbitrary paddle profile by Gauss-Legendre quadrature of Biesel's formula.

    H/S = 4 sinh kh / (sinh 2kh + 2kh) · ∫_0^1 f(s) kh cosh(kh s) ds,  s = z/h (z up from bed).

    Parameters
    ----------
    kh : float, relative depth (-).
    profile : callable f(s) giving the displacement relative to the SWL displacement,
        vectorised over s ∈ [0, 1] (f(1) = 1 for S to be the stroke at the SWL).
    n_points : number of Gauss-Legendre nodes (exact for polynomials of degree < 2 n_points).
    """
    kh = float(_positive("kh", kh))
    nodes, weights = np.polynomial.legendre.leggauss(n_points)
    s = 0.5 * (nodes + 1.0)
    integral = 0.5 * np.sum(weights * np.asarray(profile(s), dtype=float) * kh * np.cosh(kh * s))
    return float(_biesel_factor(kh) * integral)


def stroke_for_height(H, period, depth, kind="piston", hinge_below_bed=0.0, g=G):
    """Full paddle stroke S (m) that generates a first-order wave of height H (m).

    Parameters
    ----------
    H : target wave height (m).
    period : wave period T (s).
    depth : still-water depth at the paddle h (m).
    kind : 'piston', 'flap' (hinged at the bed) or 'piston_flap' (hinged ``hinge_below_bed``
        metres below the bed).
    hinge_below_bed : l (m), used only for kind='piston_flap'.

    The piston amplitude (half stroke) is ``S/2``; e.g. H = 1 m, h = 3 m, T = 4.73 s gives
    S/2 = 0.624 m (the paper's case 3.1).
    """
    kh = np.asarray(wavenumber(period, depth, g)) * np.asarray(depth, dtype=float)
    if kind == "piston":
        ratio = piston_transfer(kh)
    elif kind == "flap":
        ratio = flap_transfer(kh)
    elif kind == "piston_flap":
        ratio = piston_flap_transfer(kh, depth, hinge_below_bed)
    else:
        raise ValueError(f"kind must be 'piston', 'flap' or 'piston_flap', got {kind!r}")
    return _out(np.asarray(H, dtype=float) / ratio)


def madsen_second_order_amplitude(H, period, depth, g=G, strict=False):
    """Second-order piston displacement amplitude a2 (m) of Madsen (1971).

    The piston motion X(t) = (S/2) sin ωt + a2 sin 2ωt with

        a2 = H² / (32 h) · (3 cosh kh / sinh³ kh - 2 / m1),   m1 = piston H/S,

    suppresses the spurious free second harmonic.  The theory is valid for
    H L² / h³ < 8π²/3 (≈ 26.3).

    Parameters
    ----------
    H : wave height (m); period : T (s); depth : h at the paddle (m).
    strict : if True raise ValueError when the validity condition fails.

    Returns
    -------
    (a2, valid) : a2 in m (float or array) and the validity flag (bool or bool array).
    """
    Ha = _positive("H", H)
    h = _positive("depth", depth)
    k = np.asarray(wavenumber(period, h, g))
    kh = k * h
    m1 = _piston(kh)
    a2 = Ha**2 / (32.0 * h) * (3.0 * np.cosh(kh) / np.sinh(kh) ** 3 - 2.0 / m1)
    ursell = Ha * (2.0 * np.pi / k) ** 2 / h**3
    limit = 8.0 * np.pi**2 / 3.0
    valid = ursell < limit
    if strict and not np.all(valid):
        raise ValueError(
            f"Madsen second-order theory not valid: H L²/h³ = {np.max(ursell):.3g} "
            f">= 8π²/3 = {limit:.3g} (wave too long/high for this depth)"
        )
    return _out(a2), (bool(valid) if np.ndim(valid) == 0 else valid)


def linear_velocity_profile(H, period, depth, z, g=G):
    """Amplitude of the linear horizontal orbital velocity u(z) (m/s).

    u(z) = (H ω / 2) cosh k(z + h) / sinh kh, z up from the SWL (m), -h ≤ z ≤ 0;
    the velocity itself is u(z) cos(kx - ωt).
    """
    h = float(_positive("depth", depth))
    za = np.asarray(z, dtype=float)
    if np.any(za < -h * (1 + 1e-12)) or np.any(za > 0):
        raise ValueError(f"z must lie in [-h, 0] = [{-h}, 0] (up from the SWL)")
    omega = 2.0 * np.pi / float(_positive("period", period))
    k = wavenumber(period, h, g)
    return _out(0.5 * np.asarray(H, dtype=float) * omega * np.cosh(k * (za + h)) / np.sinh(k * h))


def evanescent_wavenumbers(omega, depth, n_modes, g=G):
    """The first ``n_modes`` evanescent wave numbers k_n (rad/m) of angular frequency ω (rad/s) in depth
    h (m): the roots of ω² = -g k_n tan(k_n h) with k_n h in ((n - 1/2)π, nπ), by bisection (to
    machine precision).  ``omega`` may be an array: the result has shape omega.shape + (n_modes,)."""
    w = _positive("omega", omega)
    h = float(_positive("depth", depth))
    x = (w**2 * h / g)[..., None]  # ω² h / g
    n = np.arange(1, int(n_modes) + 1, dtype=float)
    lo = np.broadcast_to((n - 0.5) * np.pi, x.shape[:-1] + n.shape).copy()
    hi = np.broadcast_to(n * np.pi, lo.shape).copy()
    for _ in range(80):  # q tan q + x increases from -inf to x > 0 over the interval
        mid = 0.5 * (lo + hi)
        neg = mid * np.tan(mid) + x < 0.0
        lo = np.where(neg, mid, lo)
        hi = np.where(neg, hi, mid)
    return 0.5 * (lo + hi) / h


def piston_near_field(omega, depth, x, g=G, n_modes=None):
    """Linear elevation near a piston wavemaker (Havelock 1929; Dean & Dalrymple 1991, ch. 6).

    For the face displacement X(t) = A sin ωt the elevation at distance x (m) in front of the face is

        eta(x, t) = A [T cos(kx - ωt) + E(x) sin ωt],

    T = H/S = 4 sinh² kh / (sinh 2kh + 2kh) (the progressive wave, Biesel's transfer function) and
    E(x) = Σ_n 4 sin² k_n h / (sin 2k_n h + 2 k_n h) exp(-k_n x) the evanescent modes' standing part
    (k_n the evanescent wave numbers), which is in phase with the displacement and dies out within
    about a depth of the paddle.  Returns (k, T, E) for ω (rad/s, scalar or array), depth h (m),
    x >= 0 (m).  The series is summed until exp(-k_n x) < 1e-14 (at most 4000 modes; at x = 0 its
    terms fall as n^-3)."""
    w = _positive("omega", omega)
    h = float(_positive("depth", depth))
    x = float(x)
    if not (np.isfinite(x) and x >= 0.0):
        raise ValueError(f"x must be finite and >= 0 (m from the face), got {x!r}")
    k = np.asarray(wavenumber(2.0 * np.pi / w, h, g))
    kh = k * h
    T = _piston(kh)
    if n_modes is None:
        n_modes = 4000 if x <= 0.0 else int(min(4000, max(8, np.ceil(32.3 * h / (np.pi * x)) + 1)))
    kn = evanescent_wavenumbers(w, h, n_modes, g)
    q = kn * h
    E = np.sum(4.0 * np.sin(q) ** 2 / (np.sin(2.0 * q) + 2.0 * q) * np.exp(-kn * x), axis=-1)
    return _out(k), _out(T), _out(E)
