"""Irregular waves: target spectra, random-phase synthesis, spectral analysis of records, and
incident/reflected separation with three gauges (Mansard & Funke 1980).

Units (SI throughout): frequency f in Hz, spectral density S(f) in m²/Hz (one-sided: the variance
of the elevation is ∫_0^∞ S df), elevations in m, times in s, depth in m.

Target spectra
--------------
Pierson-Moskowitz, written with the spectral height Hm0 and the peak period Tp = 1/fp (the form of
Goda 1988 / Bretschneider, which has m0 = Hm0²/16 exactly):

    S_PM(f) = (5/16) Hm0² fp⁴ f⁻⁵ exp[-(5/4) (fp/f)⁴].

JONSWAP (Hasselmann et al. 1973), the PM shape sharpened by the peak enhancement γ:

    S_J(f) = C(γ) S_PM(f) γ^r,   r = exp[-(f - fp)² / (2 σ² fp²)],
    σ = σ_a = 0.07 for f ≤ fp,  σ = σ_b = 0.09 for f > fp,

with the normalisation C(γ) that keeps m0 = Hm0²/16: computed here by quadrature
(:func:`jonswap_normalisation`; C(3.3) = 0.6558; Goda's approximation 1 - 0.287 ln γ is within
0.3 % of it for 1 ≤ γ ≤ 5 and 1.8 % low at γ = 7).

Synthesis (:func:`random_phase_components`)
-------------------------------------------
N components of equal spacing df = (f_max - f_min)/N; the frequencies are the N whole multiples
of df in [f_min, f_max), f_n = j_n df, so the signal repeats exactly after T_R = 1/df.  Defaults:
f_min = 0.5 fp, f_max = 3 fp, N = 300 (T_R = 120 Tp).  Amplitudes a_n = √(2 S(f_n) df)
(deterministic amplitudes, the "random phase" method), rescaled so that 4 √(Σ a_n²/2) is exactly
Hm0 (the energy of the tails outside the band -- 1.5 % of m0 above 3 fp for PM -- is put back
into the band); phases φ_n uniform in [0, 2π) from ``numpy.random.default_rng(seed)``, so a seed
gives the same signal on any machine.  The elevation at the reference point x = 0 is

    eta(t) = Σ a_n cos(2π f_n t + φ_n).

Analysis (:func:`wave_spectrum`, :func:`spectral_parameters`)
------------------------------------------------------------
Welch's method (``scipy.signal.welch``; scipy is an optional dependency, ``pip install
sphframe[analysis]``): a Hann window, segments of ``segment_duration`` (default an eighth of the
record, so about 15 half-overlapping segments, but at least 20 mean zero-crossing periods -- the
whole record when it is shorter -- so that a short model record keeps a resolution of about
fp/20) and 50 % overlap, the mean removed per segment,
density scaling; the resolution is df = 1/segment_duration.  ``method="periodogram"`` is the
numpy-only alternative: non-overlapping segments, no window (boxcar), the mean removed, the
periodograms averaged (Bartlett).  A record whose sampling is not uniform (probes sample at the
first time step after their interval) is first interpolated linearly onto a uniform grid at its
median interval.

Moments m_n = Σ f_k^n S(f_k) df over the bins inside the band (f = 0 excluded), from which

    Hm0 = 4 √m0,  Tm-1,0 = m_-1/m0,  Tm01 = m0/m1,  Tm02 = √(m0/m2),
    Tp = 1/fp, fp the highest bin refined by the vertex of the parabola fitted to the bins within
    ±10 % of it (:func:`peak_frequency`).

Reflection (:func:`reflection_mansard_funke`)
---------------------------------------------
Three gauges at x1 < x2 < x3 (the incident waves travel towards +x).  At each frequency the
Fourier coefficients B_p of the gauges are fitted in the least-squares sense (Mansard & Funke 1980)
by an incident and a reflected wave, B_p = Z_I e^{-i k x_p} + Z_R e^{+i k x_p} + noise, k from the
linear dispersion relation at the gauges' depth.  Averaged over Welch segments this needs only
the gauges' cross-spectral matrix G_pq (``scipy.signal.csd``): with P = (AᴴA)⁻¹Aᴴ, A_p =
(e^{-ikx_p}, e^{ikx_p}), S_I = P₀ G P₀ᴴ and S_R = P₁ G P₁ᴴ.  Kr = √(m0_R/m0_I) and the incident
Hm0 = 4 √m0_I over the band (default 0.4 fp .. 3 fp, fp the incident spectrum's peak).  The fit is
singular where all three gauge spacings are whole multiples of half a wavelength; Mansard & Funke's
spacing rules at the peak wavelength Lp (x12 ≈ Lp/10, Lp/6 < x13 < Lp/3, x13 ≠ Lp/5, x13 ≠ 3Lp/10)
are checked, and bins where the fit is ill-conditioned are replaced by their neighbours.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field

import numpy as np

from sphframe.analysis.linear import G, wavenumber

__all__ = [
    "pierson_moskowitz",
    "jonswap",
    "jonswap_normalisation",
    "target_spectrum",
    "WaveComponents",
    "random_phase_components",
    "SpectrumEstimate",
    "SpectralParameters",
    "wave_spectrum",
    "spectral_moment",
    "spectral_parameters",
    "peak_frequency",
    "MansardFunkeResult",
    "mansard_funke_spacing",
    "reflection_mansard_funke",
]


def _require_scipy(what):
    try:
        import scipy.signal as signal
    except ImportError:  # pragma: no cover - scipy is installed where the tests run
        raise ImportError(
            f"{what} needs scipy (scipy.signal): install it with `pip install 'sphframe[analysis]'` "
            f"or `pip install scipy`"
        ) from None
    return signal


def _pos(name, v):
    v = float(v)
    if not (math.isfinite(v) and v > 0):
        raise ValueError(f"{name} must be finite and > 0, got {v!r}")
    return v


# ==================================================================================================
# target spectra
# ==================================================================================================
def pierson_moskowitz(f, hm0, tp):
    """Pierson-Moskowitz spectral density S(f) (m²/Hz) for Hm0 (m) and peak period Tp (s).

    S(f) = (5/16) Hm0² fp⁴ f⁻⁵ exp[-(5/4)(fp/f)⁴], fp = 1/Tp; ∫_0^∞ S df = Hm0²/16.
    S(0) = 0.  ``f`` in Hz (scalar or array).
    """
    hm0, tp = _pos("hm0", hm0), _pos("tp", tp)
    fp = 1.0 / tp
    f = np.asarray(f, dtype=float)
    out = np.zeros_like(f)
    ok = f > 0
    x = fp / f[ok]
    out[ok] = 5.0 / 16.0 * hm0**2 / fp * x**5 * np.exp(-1.25 * x**4)
    return float(out) if out.ndim == 0 else out


def _peak_factor(x, gamma, sigma_a, sigma_b):
    """γ^r at x = f/fp."""
    sigma = np.where(x <= 1.0, sigma_a, sigma_b)
    return gamma ** np.exp(-((x - 1.0) ** 2) / (2.0 * sigma**2))


def jonswap_normalisation(gamma=3.3, sigma_a=0.07, sigma_b=0.09):
    """C(γ) = 1 / ∫ s_PM(x) γ^r(x) dx, s_PM(x) = 5 x⁻⁵ exp(-1.25 x⁻⁴) (unit area, x = f/fp).

    Computed as 1 / (1 + ∫ s_PM (γ^r - 1) dx): γ^r - 1 vanishes (< 1e-12 relative) outside
    1 - 12 σ_a < x < 1 + 12 σ_b, where the integral is taken by the composite Simpson rule on
    8001 points (relative error < 1e-10).  Goda's approximation: 1 - 0.287 ln γ.
    """
    gamma, sigma_a, sigma_b = _pos("gamma", gamma), _pos("sigma_a", sigma_a), _pos("sigma_b", sigma_b)
    if gamma < 1.0:
        raise ValueError(f"gamma (peak enhancement) must be >= 1, got {gamma}")
    x = np.linspace(max(1.0 - 12.0 * sigma_a, 0.05), 1.0 + 12.0 * sigma_b, 8001)
    y = 5.0 * x**-5 * np.exp(-1.25 * x**-4) * (_peak_factor(x, gamma, sigma_a, sigma_b) - 1.0)
    h = x[1] - x[0]
    integral = h / 3.0 * (y[0] + y[-1] + 4.0 * y[1:-1:2].sum() + 2.0 * y[2:-1:2].sum())
    return 1.0 / (1.0 + integral)


def jonswap(f, hm0, tp, gamma=3.3, sigma_a=0.07, sigma_b=0.09):
    """JONSWAP spectral density S(f) (m²/Hz) for Hm0 (m), peak period Tp (s), peak enhancement γ (-).

    S(f) = C(γ) S_PM(f) γ^r, r = exp[-(f - fp)²/(2 σ² fp²)], σ = σ_a (f ≤ fp) or σ_b (f > fp),
    C(γ) from :func:`jonswap_normalisation`, so that ∫_0^∞ S df = Hm0²/16.  γ = 1 gives PM.
    """
    c = jonswap_normalisation(gamma, sigma_a, sigma_b)
    f = np.asarray(f, dtype=float)
    s = np.asarray(pierson_moskowitz(f, hm0, tp))
    x = f * float(tp)
    out = c * s * _peak_factor(x, gamma, sigma_a, sigma_b)
    return float(out) if out.ndim == 0 else out


def target_spectrum(kind, hm0, tp, gamma=3.3, sigma_a=0.07, sigma_b=0.09):
    """The spectrum ``kind`` ('jonswap' or 'pierson_moskowitz') as a function S(f) (m²/Hz)."""
    if kind == "jonswap":
        return lambda f: jonswap(f, hm0, tp, gamma, sigma_a, sigma_b)
    if kind in ("pierson_moskowitz", "pm"):
        return lambda f: pierson_moskowitz(f, hm0, tp)
    raise ValueError(f"spectrum must be 'jonswap' or 'pierson_moskowitz', got {kind!r}")


# ==================================================================================================
# synthesis
# ==================================================================================================
@dataclass(frozen=True)
class WaveComponents:
    """Linear components eta(t) = Σ a_n cos(2π f_n t + φ_n) at the reference point x = 0.

    frequencies : f_n (Hz), whole multiples j_n df of df; amplitudes : a_n (m); phases : φ_n (rad).
    df : spacing (Hz); repeat_period : T_R = 1/df (s), after which the signal repeats exactly.
    harmonics : j_n = f_n / df (integers).
    """

    frequencies: np.ndarray
    amplitudes: np.ndarray
    phases: np.ndarray
    df: float
    harmonics: np.ndarray
    hm0: float
    tp: float
    spectrum: str
    seed: int

    @property
    def repeat_period(self) -> float:
        return 1.0 / self.df

    @property
    def m0(self) -> float:
        """Variance Σ a_n²/2 (m²)."""
        return float(np.sum(self.amplitudes**2) / 2.0)

    def elevation(self, t, chunk=4096):
        """eta(t) (m) at x = 0, summed over the components (``t`` in s, scalar or array)."""
        t = np.asarray(t, dtype=float)
        flat = t.ravel()
        out = np.empty_like(flat)
        w = 2.0 * np.pi * self.frequencies
        for i in range(0, flat.size, chunk):
            tt = flat[i:i + chunk]
            out[i:i + chunk] = np.cos(np.outer(tt, w) + self.phases) @ self.amplitudes
        return float(out[0]) if t.ndim == 0 else out.reshape(t.shape)


def random_phase_components(spectrum="jonswap", hm0=1.0, tp=1.0, gamma=3.3, sigma_a=0.07, sigma_b=0.09,
                            f_min=None, f_max=None, n_components=300, seed=0):
    """N random-phase components of a target spectrum (see the module doc for the method).

    Parameters
    ----------
    spectrum : 'jonswap' or 'pierson_moskowitz'.
    hm0 : target spectral height Hm0 (m); tp : peak period Tp (s).
    gamma, sigma_a, sigma_b : JONSWAP peak enhancement (-) and widths (-); unused for PM.
    f_min, f_max : band (Hz), default 0.5/Tp and 3/Tp.
    n_components : N (-), the band is split into N equal intervals df = (f_max - f_min)/N.
    seed : integer seed of ``numpy.random.default_rng`` for the phases.

    Returns a :class:`WaveComponents` whose variance is exactly Hm0²/16.
    """
    hm0, tp = _pos("hm0", hm0), _pos("tp", tp)
    fp = 1.0 / tp
    f_min = 0.5 * fp if f_min is None else _pos("f_min", f_min)
    f_max = 3.0 * fp if f_max is None else _pos("f_max", f_max)
    if not f_max > f_min:
        raise ValueError(f"f_max = {f_max} Hz must be above f_min = {f_min} Hz")
    n = int(n_components)
    if n < 1:
        raise ValueError(f"n_components must be >= 1, got {n_components}")
    seed = int(seed)
    if seed < 0:
        raise ValueError(f"seed must be >= 0, got {seed}")
    df = (f_max - f_min) / n
    j0 = math.ceil(f_min / df - 1e-9)
    j = j0 + np.arange(n)
    f = j * df
    s = np.asarray(target_spectrum(spectrum, hm0, tp, gamma, sigma_a, sigma_b)(f), dtype=float)
    if not np.any(s > 0):
        raise ValueError(f"the {spectrum} spectrum has no energy in {f_min:.4g}..{f_max:.4g} Hz")
    a = np.sqrt(2.0 * s * df)
    a *= hm0 / (4.0 * math.sqrt(np.sum(a**2) / 2.0))
    phases = np.random.default_rng(seed).uniform(0.0, 2.0 * np.pi, n)
    return WaveComponents(f, a, phases, df, j, hm0, tp, spectrum, seed)


# ==================================================================================================
# spectral analysis
# ==================================================================================================
@dataclass(frozen=True)
class SpectrumEstimate:
    """A one-sided spectral density estimate.

    f : frequencies (Hz), f[0] = 0; S : density (m²/Hz); df : resolution (Hz) = 1/segment_duration;
    segment_duration (s), n_segments, overlap (-), window, method; dt : sampling interval used (s);
    resampled : True when the record was interpolated onto a uniform grid first.
    """

    f: np.ndarray
    S: np.ndarray
    df: float
    segment_duration: float
    n_segments: int
    overlap: float
    window: str
    method: str
    dt: float
    resampled: bool


def _uniform(t, *etas):
    """(dt, [eta on a uniform grid], resampled): linear interpolation at the median interval when the
    sampling deviates from uniform by more than 0.1 % of the interval."""
    t = np.asarray(t, dtype=float)
    if t.ndim != 1 or t.size < 8:
        raise ValueError("t must be a 1-D array with at least 8 samples")
    d = np.diff(t)
    if np.any(d <= 0) or not np.all(np.isfinite(t)):
        raise ValueError("t must be finite and strictly increasing")
    out = []
    for eta in etas:
        e = np.asarray(eta, dtype=float)
        if e.shape != t.shape:
            raise ValueError(f"eta has shape {e.shape}, t has shape {t.shape}")
        if not np.all(np.isfinite(e)):
            raise ValueError("eta must be finite (drop NaN samples first)")
        out.append(e)
    dt = float(np.median(d))
    if np.max(np.abs(d - dt)) <= 1e-3 * dt:
        return dt, out, False
    n = int(math.floor((t[-1] - t[0]) / dt + 1e-9)) + 1
    tu = t[0] + dt * np.arange(n)
    return dt, [np.interp(tu, t, e) for e in out], True


def _mean_crossing_samples(e):
    """Mean number of samples between zero up-crossings of e - mean(e) (0 with fewer than 2 crossings)."""
    d = e - e.mean()
    idx = np.flatnonzero((d[:-1] < 0) & (d[1:] >= 0))
    return (idx[-1] - idx[0]) / (idx.size - 1) if idx.size >= 2 else 0.0


def _nperseg(n, dt, segment_duration, e=None, fraction=8):
    """Samples per segment: the given duration, else the record / ``fraction`` but at least 20 mean
    zero-crossing periods of ``e`` (or the whole record when shorter), so that a short record keeps a
    resolution of about fp/20 instead of being cut into segments a few waves long."""
    if segment_duration is None:
        nz = _mean_crossing_samples(e) if e is not None else 0.0
        nper = max(n // fraction, min(n, int(round(20 * nz))), min(n, 16))
    else:
        nper = int(round(_pos("segment_duration", segment_duration) / dt))
        if nper > n:
            raise ValueError(f"segment_duration = {segment_duration} s is longer than the record "
                             f"({n * dt:.4g} s)")
    if nper < 8:
        raise ValueError(f"segments of {nper} samples are too short: use a longer segment_duration")
    return nper


def wave_spectrum(t, eta, segment_duration=None, overlap=0.5, method="welch"):
    """Spectral density (m²/Hz) of an elevation record eta(t) (m, s).

    Parameters
    ----------
    t, eta : the record (s, m), at least 8 samples; non-uniform sampling is interpolated (module doc).
    segment_duration : length of the averaged segments (s), i.e. the resolution df = 1/segment;
        default an eighth of the record, but at least 20 mean zero-crossing periods (or the whole
        record when it is shorter).
    overlap : fraction of overlap of the Welch segments (-), default 0.5.
    method : 'welch' (Hann window, scipy.signal.welch, needs scipy) or 'periodogram' (numpy only:
        non-overlapping boxcar segments, Bartlett's average).

    Returns a :class:`SpectrumEstimate`.
    """
    dt, (e,), resampled = _uniform(t, eta)
    n = e.size
    nper = _nperseg(n, dt, segment_duration, e)
    fs = 1.0 / dt
    if method == "welch":
        if not 0.0 <= overlap < 1.0:
            raise ValueError(f"overlap must be in [0, 1), got {overlap}")
        signal = _require_scipy("wave_spectrum(method='welch')")
        nover = int(round(overlap * nper))
        f, S = signal.welch(e, fs=fs, window="hann", nperseg=nper, noverlap=nover, detrend="constant",
                            scaling="density")
        nseg = 1 + (n - nper) // (nper - nover)
        return SpectrumEstimate(f, S, fs / nper, nper * dt, nseg, nover / nper, "hann", "welch", dt, resampled)
    if method == "periodogram":
        nseg = n // nper
        segs = e[: nseg * nper].reshape(nseg, nper)
        segs = segs - segs.mean(axis=1, keepdims=True)
        X = np.fft.rfft(segs, axis=1)
        S = np.mean(np.abs(X) ** 2, axis=0) * (2.0 * dt / nper)
        S[0] /= 2.0
        if nper % 2 == 0:
            S[-1] /= 2.0
        f = np.fft.rfftfreq(nper, dt)
        return SpectrumEstimate(f, S, fs / nper, nper * dt, nseg, 0.0, "boxcar", "periodogram", dt, resampled)
    raise ValueError(f"method must be 'welch' or 'periodogram', got {method!r}")


def _band(f, f_min, f_max):
    sel = f > 0
    if f_min is not None:
        sel &= f >= f_min
    if f_max is not None:
        sel &= f <= f_max
    return sel


def spectral_moment(f, S, n, f_min=None, f_max=None):
    """m_n = Σ f_k^n S(f_k) df (m² Hz^n) over the equally spaced bins f_min <= f_k <= f_max, f_k > 0."""
    f, S = np.asarray(f, float), np.asarray(S, float)
    df = f[1] - f[0]
    sel = _band(f, f_min, f_max)
    return float(np.sum(f[sel] ** n * S[sel]) * df)


def peak_frequency(f, S, f_min=None, f_max=None, window=0.1):
    """fp (Hz): the highest bin f_k in the band, refined by the vertex of the parabola fitted (least
    squares) to the bins within ±``window`` f_k of it (at least its two neighbours; default ±10 %).

    Fitting over ±10 % rather than through three bins keeps a single noisy bin of a fine-resolution
    estimate from moving the peak: over 12 seeds of 500 Tp records (segments of 62 Tp) the worst Tp
    error fell from 9.7 % to 3.9 % (Pierson-Moskowitz) and from 3.7 % to 1.7 % (JONSWAP 3.3); the
    fit's own bias on the exact spectra is +0.7 % in fp for both.  Not refined (the bin itself) at
    the band's edges, when the parabola opens upwards or when its vertex lies outside the window.
    """
    f, S = np.asarray(f, float), np.asarray(S, float)
    idx = np.flatnonzero(_band(f, f_min, f_max))
    if idx.size == 0:
        raise ValueError("no frequency bin in the band")
    k = int(idx[np.argmax(S[idx])])
    df = f[1] - f[0]
    half = max(float(window) * f[k], 1.01 * df)
    sel = idx[np.abs(f[idx] - f[k]) <= half]
    if sel.size < 3 or sel[0] == k or sel[-1] == k:
        return float(f[k])
    c2, c1, _ = np.polyfit(f[sel] - f[k], S[sel], 2)
    if not c2 < 0:
        return float(f[k])
    vertex = -c1 / (2.0 * c2)
    if abs(vertex) > half:
        return float(f[k])
    return float(f[k] + vertex)


@dataclass(frozen=True)
class SpectralParameters:
    """Spectral wave parameters of one record (m, s) over the band f_min..f_max (Hz).

    m_1, m0, m1, m2 : moments m_-1 (m² s), m0 (m²), m1 (m²/s), m2 (m²/s²).
    hm0 = 4 √m0; tp = 1/fp (parabolic refinement over ±10 % of fp); tm10 = m_-1/m0; tm01 = m0/m1; tm02 = √(m0/m2).
    df : resolution (Hz).
    """

    m_1: float
    m0: float
    m1: float
    m2: float
    hm0: float
    tp: float
    fp: float
    tm10: float
    tm01: float
    tm02: float
    f_min: float
    f_max: float
    df: float


def spectral_parameters(spec, f_min=None, f_max=None):
    """Hm0, Tp, Tm-1,0, Tm01, Tm02 from a :class:`SpectrumEstimate` (or a pair (f, S)), band f_min..f_max
    (Hz; default every bin above 0)."""
    if isinstance(spec, SpectrumEstimate):
        f, S = spec.f, spec.S
    else:
        f, S = (np.asarray(a, float) for a in spec)
    sel = _band(f, f_min, f_max)
    if not sel.any():
        raise ValueError("no frequency bin in the band")
    m = {n: spectral_moment(f, S, n, f_min, f_max) for n in (-1, 0, 1, 2)}
    if not m[0] > 0:
        raise ValueError("the record has no variance in the band (m0 = 0)")
    fp = peak_frequency(f, S, f_min, f_max)
    return SpectralParameters(m[-1], m[0], m[1], m[2], 4.0 * math.sqrt(m[0]), 1.0 / fp, fp, m[-1] / m[0],
                              m[0] / m[1], math.sqrt(m[0] / m[2]), float(f[sel][0]), float(f[sel][-1]),
                              float(f[1] - f[0]))


# ==================================================================================================
# incident / reflected separation: Mansard & Funke (1980)
# ==================================================================================================
def mansard_funke_spacing(x12, x13, wavelength):
    """The spacing rules of Mansard & Funke (1980) at a wavelength L (m) that (x12, x13) (m) break.

    Rules: x12 ≈ L/10 (taken as 0.07 L <= x12 <= 0.13 L), L/6 < x13 < L/3, x13 ≠ L/5 and
    x13 ≠ 3L/10 (taken as at least 0.02 L away).  Returns a list of readable violations ([] if none).
    """
    L = _pos("wavelength", wavelength)
    a, b = float(x12) / L, float(x13) / L
    bad = []
    if not 0.07 <= a <= 0.13:
        bad.append(f"x12 = {a:.3f} L (should be about L/10)")
    if not 1.0 / 6.0 < b < 1.0 / 3.0:
        bad.append(f"x13 = {b:.3f} L (should lie between L/6 and L/3)")
    for r, name in ((0.2, "L/5"), (0.3, "3L/10")):
        if abs(b - r) < 0.02:
            bad.append(f"x13 = {b:.3f} L (too close to {name})")
    return bad


@dataclass(frozen=True)
class MansardFunkeResult:
    """Incident and reflected spectra from three gauges (m²/Hz over f in Hz).

    f, S_incident, S_reflected, S_noise (the least-squares residual per gauge); conditioning :
    1 - |Σ_p e^{2ikx_p}|²/9 per bin (0 = singular, 1 = best); replaced : bins whose conditioning was
    below the limit and whose S_I, S_R were interpolated from their neighbours.
    band : (f_min, f_max) of the moments (Hz); m0_incident, m0_reflected (m²); kr = √(m0_R/m0_I);
    hm0_incident, hm0_reflected (m); tp (s, of the incident spectrum); wavelength_peak Lp (m);
    spacing_warnings : the Mansard-Funke rules broken at Lp; noise_ratio : Σ S_noise / Σ (S_I + S_R).
    """

    f: np.ndarray
    S_incident: np.ndarray
    S_reflected: np.ndarray
    S_noise: np.ndarray
    conditioning: np.ndarray
    replaced: np.ndarray
    band: tuple
    m0_incident: float
    m0_reflected: float
    kr: float
    hm0_incident: float
    hm0_reflected: float
    tp: float
    wavelength_peak: float
    spacing_warnings: list = field(default_factory=list)
    noise_ratio: float = float("nan")

    @property
    def incident(self) -> SpectralParameters:
        """Spectral parameters of the incident spectrum over the band."""
        return spectral_parameters((self.f, self.S_incident), *self.band)


def reflection_mansard_funke(t, eta1, eta2, eta3, positions, depth, f_min=None, f_max=None,
                             segment_duration=None, overlap=0.5, min_conditioning=0.05, strict=False,
                             g=G):
    """Incident/reflected separation of an irregular sea with three gauges (Mansard & Funke 1980).

    Parameters
    ----------
    t : common time axis (s); eta1, eta2, eta3 : elevations (m) at the three gauges.
    positions : (x1, x2, x3) (m), increasing in the direction of the incident waves.
    depth : still-water depth at the gauges (m).
    f_min, f_max : band of the moments (Hz), default 0.4 fp .. 3 fp with fp the peak of the incident
        spectrum (also the peak at which the spacing rules are checked).
    segment_duration, overlap : Welch segments, as :func:`wave_spectrum`, but the default segment is
        a quarter of the record (not an eighth; at least 20 mean zero-crossing periods of gauge 1 or
        the whole record): each bin's phases k x_p must hold across the
        window's leakage (two bins of Hann), and finer bins keep k closer to the components'
        (a synthetic Kr = 0 reads 0.014 with eighths, 0.007 with quarters).
    min_conditioning : bins whose conditioning 1 - |Σ e^{2ikx_p}|²/9 is below this are replaced by
        linear interpolation between the nearest good bins (default 0.05).
    strict : raise ValueError when a Mansard-Funke spacing rule is broken at the peak wavelength
        (otherwise a RuntimeWarning).  The fit is refused (ValueError) when it is (nearly) singular at
        the peak: conditioning there below ``min_conditioning``.

    Returns a :class:`MansardFunkeResult` (the method is in the module doc).
    """
    signal = _require_scipy("reflection_mansard_funke")
    x = np.asarray(positions, dtype=float)
    if x.shape != (3,) or not np.all(np.isfinite(x)) or not (x[0] < x[1] < x[2]):
        raise ValueError(f"positions must be three increasing gauge positions x1 < x2 < x3 (m), got {positions!r}")
    depth = _pos("depth", depth)
    dt, es, _ = _uniform(t, eta1, eta2, eta3)
    n = es[0].size
    nper = _nperseg(n, dt, segment_duration, es[0], fraction=4)
    if not 0.0 <= overlap < 1.0:
        raise ValueError(f"overlap must be in [0, 1), got {overlap}")
    nover = int(round(overlap * nper))
    fs = 1.0 / dt
    kw = dict(fs=fs, window="hann", nperseg=nper, noverlap=nover, detrend="constant", scaling="density")
    # M[p, q] = E[B_p conj(B_q)] (scaled); scipy's csd(x, y) averages conj(X) Y
    f = None
    M = None
    for p in range(3):
        for q in range(3):
            f, c = signal.csd(es[q], es[p], **kw)
            if M is None:
                M = np.empty((3, 3, f.size), complex)
            M[p, q] = c
    ok = f > 0
    k = np.zeros_like(f)
    k[ok] = wavenumber(1.0 / f[ok], depth, g)
    ph = np.exp(2j * np.outer(k, x))  # (nf, 3)
    cond = 1.0 - np.abs(ph.sum(axis=1)) ** 2 / 9.0
    S_I = np.zeros_like(f)
    S_R = np.zeros_like(f)
    S_N = np.zeros_like(f)
    good = ok & (cond >= min_conditioning)
    for i in np.flatnonzero(good):
        A = np.column_stack([np.exp(-1j * k[i] * x), np.exp(1j * k[i] * x)])  # (3, 2)
        P = np.linalg.solve(A.conj().T @ A, A.conj().T)  # (2, 3) least-squares operator
        Mi = M[:, :, i]
        S_I[i] = np.real(P[0] @ Mi @ P[0].conj())
        S_R[i] = np.real(P[1] @ Mi @ P[1].conj())
        Q = np.eye(3) - A @ P
        S_N[i] = np.real(np.trace(Q @ Mi @ Q.conj().T)) / 3.0
    replaced = ok & ~good
    if replaced.any() and good.sum() >= 2:
        for arr in (S_I, S_R, S_N):
            arr[replaced] = np.interp(f[replaced], f[good], arr[good])
    # the incident peak: the spacing rules and the default band refer to it (a gauge's own spectrum
    # is distorted by the partial standing wave when the reflection is strong)
    lo0 = None if f_min is None else float(f_min)
    hi0 = None if f_max is None else float(f_max)
    fp = peak_frequency(f, S_I, lo0, hi0)
    lo = 0.4 * fp if f_min is None else float(f_min)
    hi = 3.0 * fp if f_max is None else float(f_max)
    Lp = 2.0 * np.pi / wavenumber(1.0 / fp, depth, g)
    x12, x13 = x[1] - x[0], x[2] - x[0]
    cond_peak = float(1.0 - abs(np.exp(2j * (2.0 * np.pi / Lp) * x).sum()) ** 2 / 9.0)
    bad = mansard_funke_spacing(x12, x13, Lp)
    if cond_peak < min_conditioning:
        raise ValueError(f"Mansard-Funke: the gauge spacings x12 = {x12:.4g} m, x13 = {x13:.4g} m are (nearly) "
                         f"whole multiples of half the peak wavelength Lp = {Lp:.4g} m: the separation is singular "
                         f"there (conditioning {cond_peak:.3f} < {min_conditioning:g}; use x12 ≈ Lp/10, "
                         f"Lp/6 < x13 < Lp/3)")
    if bad:
        msg = (f"Mansard-Funke gauge spacing at the peak wavelength Lp = {Lp:.4g} m (Tp = {1 / fp:.4g} s, "
               f"h = {depth:g} m): " + "; ".join(bad))
        if strict:
            raise ValueError(msg)
        warnings.warn(msg, RuntimeWarning, stacklevel=2)
    m0_i = spectral_moment(f, S_I, 0, lo, hi)
    m0_r = spectral_moment(f, S_R, 0, lo, hi)
    if not m0_i > 0:
        raise ValueError("Mansard-Funke: no incident energy in the band")
    sel = _band(f, lo, hi)
    noise = float(np.sum(S_N[sel]) / np.sum(S_I[sel] + S_R[sel]))
    tp_i = 1.0 / peak_frequency(f, S_I, lo, hi)
    return MansardFunkeResult(f, S_I, S_R, S_N, cond, replaced, (lo, hi), m0_i, m0_r, math.sqrt(m0_r / m0_i),
                              4.0 * math.sqrt(m0_i), 4.0 * math.sqrt(m0_r), tp_i, float(Lp), bad, noise)
