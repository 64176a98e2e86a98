"""Time-series analysis of free-surface elevation records (regular waves).

Inputs are a time vector ``t`` (s, strictly increasing, not necessarily uniform) and the
surface elevation ``eta`` (m) above the still-water level.  Reference: PHYSICS.md §4.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np

from sphframe.analysis.linear import G, wavenumber

__all__ = [
    "ZeroCrossingResult",
    "HarmonicResult",
    "ReflectionResult",
    "zero_crossing",
    "harmonic_amplitudes",
    "reflection_goda_suzuki",
]


def _series(t, *etas):
    t = np.asarray(t, dtype=float)
    if t.ndim != 1 or t.size < 3:
        raise ValueError("t must be a 1-D array with at least 3 samples")
    if np.any(np.diff(t) <= 0):
        raise ValueError("t must be strictly increasing")
    out = []
    for eta in etas:
        eta = np.asarray(eta, dtype=float)
        if eta.shape != t.shape:
            raise ValueError(f"eta has shape {eta.shape}, t has shape {t.shape}")
        out.append(eta)
    return t, out


@dataclass(frozen=True)
class ZeroCrossingResult:
    """Per-wave zero-crossing statistics.

    heights : H_i (m), crest-to-trough height of each wave.
    periods : T_i (s), time between successive crossings.
    crossing_times : the N + 1 crossing times (s) bounding the N waves.
    """

    heights: np.ndarray
    periods: np.ndarray
    crossing_times: np.ndarray

    @property
    def n_waves(self) -> int:
        """Number of complete waves."""
        return int(self.heights.size)

    @property
    def mean_height(self) -> float:
        """Mean wave height (m); NaN without complete waves."""
        return float(np.mean(self.heights)) if self.heights.size else float("nan")

    @property
    def mean_period(self) -> float:
        """Mean wave period (s); NaN without complete waves."""
        return float(np.mean(self.periods)) if self.periods.size else float("nan")


def _extremum(t, eta, i, sign):
    """Value of the extremum near sample i refined by a parabola through i-1, i, i+1."""
    if i == 0 or i == eta.size - 1:
        return eta[i]
    y0, y1, y2 = eta[i - 1], eta[i], eta[i + 1]
    x0, x2 = t[i - 1] - t[i], t[i + 1] - t[i]
    # parabola y = y1 + b x + c x² through the three points
    den = x0 * x2 * (x0 - x2)
    c = (x2 * (y0 - y1) - x0 * (y2 - y1)) / den
    b = (x0**2 * (y2 - y1) - x2**2 * (y0 - y1)) / den
    if sign * c >= 0:  # not a proper maximum (sign=+1) or minimum (sign=-1)
        return eta[i]
    xv = -b / (2.0 * c)
    if not x0 <= xv <= x2:
        return eta[i]
    return y1 + b * xv + c * xv**2


def zero_crossing(t, eta, kind="up", level=0.0):
    """Zero up- or down-crossing analysis of a surface elevation record.

    Parameters
    ----------
    t : times (s), strictly increasing.
    eta : surface elevation (m).
    kind : 'up' (zero up-crossing, default) or 'down'.
    level : reference level (m) of the crossings, 0 = still-water level.

    Crossing times are found by linear interpolation between the two samples that straddle
    ``level`` (a sample exactly at the level counts as the end of the crossing).  A wave is the
    record between two successive crossings of the same kind: its period is their time
    difference and its height the maximum minus the minimum of eta in between, each extremum
    refined by a three-point parabola so that sampling does not bias the height.
    Returns a :class:`ZeroCrossingResult`.
    """
    t, (eta,) = _series(t, eta)
    if kind not in ("up", "down"):
        raise ValueError(f"kind must be 'up' or 'down', got {kind!r}")
    d = eta - level
    a, b = d[:-1], d[1:]
    idx = np.flatnonzero((a < 0) & (b >= 0) if kind == "up" else (a > 0) & (b <= 0))
    tc = t[idx] + (t[idx + 1] - t[idx]) * (-a[idx]) / (b[idx] - a[idx])
    heights = []
    for i0, i1 in zip(idx[:-1], idx[1:]):
        seg = slice(i0 + 1, i1 + 1)  # samples strictly inside the wave (plus the end sample)
        imax = i0 + 1 + int(np.argmax(eta[seg]))
        imin = i0 + 1 + int(np.argmin(eta[seg]))
        heights.append(_extremum(t, eta, imax, +1) - _extremum(t, eta, imin, -1))
    return ZeroCrossingResult(np.asarray(heights, dtype=float), np.diff(tc), tc)


@dataclass(frozen=True)
class HarmonicResult:
    """Harmonic decomposition eta ≈ mean + Σ_n amplitudes[n-1] cos(n ω t - phases[n-1]).

    frequencies : n / T (Hz), n = 1..n_harmonics.
    amplitudes : a_n (m).
    phases : φ_n (rad), relative to t = 0 of the input time axis.
    complex_amplitudes : Z_n = a_n exp(-i φ_n) (m), so that eta_n = Re(Z_n exp(i n ω t)).
    mean : mean level over the window (m).
    t_start, t_end : analysis window (s), covering ``n_periods`` whole periods.
    """

    frequencies: np.ndarray
    amplitudes: np.ndarray
    phases: np.ndarray
    complex_amplitudes: np.ndarray
    mean: float
    t_start: float
    t_end: float
    n_periods: int


def harmonic_amplitudes(t, eta, period, n_harmonics=4, t_start=None, n_periods=None):
    """Amplitudes (m) of the fundamental frequency 1/T and its harmonics 2/T, 3/T, ...

    Parameters
    ----------
    t : times (s), strictly increasing (uniform sampling not required).
    eta : surface elevation (m).
    period : wave period T (s) of the fundamental.
    n_harmonics : number of frequencies n/T, n = 1..n_harmonics (default 4: the main
        frequency and the next three harmonics).
    t_start : start of the analysis window (s), default t[0].
    n_periods : number of whole periods analysed, default as many as fit in the record.

    The window [t_start, t_start + n_periods T] holds an integer number of periods, so the
    harmonics are orthogonal over it; the mean and the cos/sin coefficients of each harmonic
    are obtained by least squares on the samples in the window (equivalent to an FFT of a
    uniformly resampled window, but exact for any sampling, including a non-integer number of
    samples per period).  Returns a :class:`HarmonicResult`.
    """
    t, (eta,) = _series(t, eta)
    T = float(period)
    if not T > 0:
        raise ValueError("period must be > 0")
    n_harmonics = int(n_harmonics)
    if n_harmonics < 1:
        raise ValueError("n_harmonics must be >= 1")
    t0 = float(t[0]) if t_start is None else float(t_start)
    if t0 < t[0] or t0 >= t[-1]:
        raise ValueError(f"t_start = {t0} outside the record [{t[0]}, {t[-1]}]")
    available = int(np.floor((t[-1] - t0) / T * (1 + 1e-9)))
    n_per = available if n_periods is None else int(n_periods)
    if n_per < 1 or n_per > available:
        raise ValueError(
            f"need 1 <= n_periods <= {available} whole periods of T = {T} s after t_start = {t0} s"
        )
    t1 = t0 + n_per * T
    eps = 1e-9 * T
    sel = (t >= t0 - eps) & (t < t1 - eps)  # half-open window: one sample per phase
    ts, es = t[sel], eta[sel]
    if ts.size < 2 * n_harmonics + 1:
        raise ValueError("too few samples in the analysis window")
    if np.max(np.diff(ts)) >= T / (2 * n_harmonics):
        raise ValueError(
            f"sampling too coarse for {n_harmonics} harmonics of T = {T} s (Nyquist limit)"
        )
    omega = 2.0 * np.pi / T
    n = np.arange(1, n_harmonics + 1)
    phase = np.outer(ts, n * omega)
    A = np.column_stack([np.ones_like(ts), np.cos(phase), np.sin(phase)])
    coef, *_ = np.linalg.lstsq(A, es, rcond=None)
    c, s = coef[1 : n_harmonics + 1], coef[n_harmonics + 1 :]
    Z = c - 1j * s
    return HarmonicResult(
        frequencies=n / T,
        amplitudes=np.abs(Z),
        phases=-np.angle(Z),
        complex_amplitudes=Z,
        mean=float(coef[0]),
        t_start=t0,
        t_end=t1,
        n_periods=n_per,
    )


@dataclass(frozen=True)
class ReflectionResult:
    """Incident/reflected separation at the fundamental frequency.

    incident_amplitude, reflected_amplitude : a_I, a_R (m) (heights are twice these).
    kr : reflection coefficient a_R / a_I (-).
    wavenumber : k (rad/m) used; spacing_over_wavelength : Δl/L (-).
    """

    incident_amplitude: float
    reflected_amplitude: float
    kr: float
    wavenumber: float
    spacing_over_wavelength: float


def reflection_goda_suzuki(
    t, eta1, eta2, spacing, depth, period, g=G, t_start=None, n_periods=None, strict=False
):
    """Two-gauge incident/reflected wave separation for regular waves (Goda & Suzuki 1976).

    Parameters
    ----------
    t : common time axis (s) of both gauges.
    eta1, eta2 : surface elevation (m) at gauge 1 and at gauge 2, gauge 2 lying ``spacing``
        metres further along the direction of the incident waves (away from the wavemaker).
    spacing : gauge spacing Δl (m).
    depth : water depth at the gauges (m); period : wave period T (s).
    t_start, n_periods : analysis window, see :func:`harmonic_amplitudes`.
    strict : if True raise ValueError when Δl/L is outside 0.05-0.45, otherwise warn.

    With eta(x, t) = Re{[a_I e^{-ikx} + a_R e^{ikx}] e^{iωt}} and the complex fundamental
    amplitudes Z1 (x = 0) and Z2 (x = Δl) from :func:`harmonic_amplitudes`:

        a_I = |Z1 e^{ikΔl} - Z2| / (2 |sin kΔl|),  a_R = |Z2 - Z1 e^{-ikΔl}| / (2 |sin kΔl|).

    Returns a :class:`ReflectionResult`.
    """
    t, (eta1, eta2) = _series(t, eta1, eta2)
    dl = float(spacing)
    if not dl > 0:
        raise ValueError("spacing must be > 0")
    k = wavenumber(period, depth, g)
    ratio = dl * k / (2.0 * np.pi)
    if not 0.05 <= ratio <= 0.45:
        msg = (
            f"Goda-Suzuki gauge spacing Δl/L = {ratio:.3f} outside the reliable range 0.05-0.45 "
            f"(Δl = {dl} m, L = {2 * np.pi / k:.3f} m)"
        )
        if strict or abs(np.sin(k * dl)) < 1e-6:
            raise ValueError(msg)
        warnings.warn(msg, RuntimeWarning, stacklevel=2)
    kw = dict(period=period, n_harmonics=1, t_start=t_start, n_periods=n_periods)
    z1 = harmonic_amplitudes(t, eta1, **kw).complex_amplitudes[0]
    z2 = harmonic_amplitudes(t, eta2, **kw).complex_amplitudes[0]
    e = np.exp(1j * k * dl)
    den = 2.0 * abs(np.sin(k * dl))
    a_i = abs(z1 * e - z2) / den
    a_r = abs(z2 - z1 / e) / den
    return ReflectionResult(float(a_i), float(a_r), float(a_r / a_i), float(k), float(ratio))
