"""Wave overtopping: discharge from a cumulative overtopped volume, and EurOtop (2018).

Discharges are per metre of crest length: volumes in m³/m, discharges q, Q in m³/s per m.
Reference: PHYSICS.md §3 (how the paper measures overtopping) and §5 (EurOtop).

Regular waves: :func:`per_wave_statistics` (the paper's μ, σ/μ).  Irregular waves:
:func:`irregular_overtopping` (the volume V_i of each wave between given boundaries, e.g. the zero
down-crossings of a toe gauge from :func:`wave_boundaries`, the fraction of overtopping waves
Pov = N_ow/N_w, the largest volume Vmax and the mean discharge q), against EurOtop (2018) for smooth
slopes: :func:`eurotop_smooth_slope` (mean and design q), :func:`eurotop_smooth_slope_band` (the 5 %
and 95 % values from the standard deviations of the coefficients), :func:`eurotop_runup_2percent`
and :func:`eurotop_overtopping_volumes` (Pov from the Rayleigh run-up distribution, the Weibull
distribution of the volumes and its Vmax).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from sphframe.analysis.linear import G

__all__ = ["OvertoppingStatistics", "mean_discharge", "per_wave_statistics", "eurotop_smooth_slope",
           "IrregularOvertopping", "irregular_overtopping", "wave_boundaries", "quiet_lag",
           "EUROTOP_SIGMA", "eurotop_smooth_slope_band", "eurotop_runup_2percent", "EurotopVolumes",
           "eurotop_overtopping_volumes"]


def _cumulative(t, cumulative_volume):
    t = np.asarray(t, dtype=float)
    v = np.asarray(cumulative_volume, dtype=float)
    if t.ndim != 1 or t.shape != v.shape or t.size < 2:
        raise ValueError("t and cumulative_volume must be 1-D arrays of equal length >= 2")
    if np.any(np.diff(t) <= 0):
        raise ValueError("t must be strictly increasing")
    return t, v


def _volume_at(t, v, times):
    times = np.asarray(times, dtype=float)
    if np.any(times < t[0]) or np.any(times > t[-1]):
        raise ValueError(f"times {times} outside the record [{t[0]}, {t[-1]}] s")
    return np.interp(times, t, v)


#: a net volume within this fraction of the record's largest |V| is round-off (a difference of equal sums
#: of particle volumes), and is 0: the record's own resolution is one particle volume, far larger
ROUND_OFF = 1e-9


def _volumes_between(t, v, bounds):
    """V(bounds[i+1]) - V(bounds[i]) (m^3/m), with differences that are round-off of the record set to 0."""
    vol = np.diff(_volume_at(t, v, bounds))
    scale = float(np.max(np.abs(v)))
    vol[np.abs(vol) <= ROUND_OFF * scale] = 0.0
    return vol


def mean_discharge(t, cumulative_volume, t_start, t_end):
    """Mean overtopping discharge Q (m³/s per m) over the window [t_start, t_end] (s).

    Q = [V(t_end) - V(t_start)] / (t_end - t_start), with the cumulative overtopped volume
    V (m³/m) linearly interpolated at the window ends.
    """
    t, v = _cumulative(t, cumulative_volume)
    if not t_end > t_start:
        raise ValueError("t_end must be > t_start")
    v0, v1 = _volume_at(t, v, [t_start, t_end])
    return float((v1 - v0) / (t_end - t_start))


@dataclass(frozen=True)
class OvertoppingStatistics:
    """Per-wave overtopping statistics over waves n1..n2 (1-based, inclusive).

    volumes : V_i (m³/m) overtopped during each selected wave.
    durations : T_i (s) of each selected wave.
    discharges : q_i = V_i / T_i (m³/s per m).
    mu_i : q_i / (H √(gH)) (-).
    Q : mean discharge Σ V_i / Σ T_i over the selected waves (m³/s per m).
    mu : Q / (H √(gH)) (-).
    sigma : standard deviation of mu_i (-) (with ``ddof``).
    cv : coefficient of variation sigma / mu (-).
    """

    n1: int
    n2: int
    volumes: np.ndarray
    durations: np.ndarray
    discharges: np.ndarray
    mu_i: np.ndarray
    Q: float
    mu: float
    sigma: float
    cv: float


def per_wave_statistics(t, cumulative_volume, wave_times, n1, n2, H, g=G, ddof=1):
    """Per-wave overtopping statistics in the paper's form (PHYSICS.md §3).

    Parameters
    ----------
    t : times (s) of the cumulative volume record.
    cumulative_volume : volume V(t) (m³/m) that has crossed the crest since the start.
    wave_times : increasing boundaries between waves (s): wave i (1-based) lasts from
        ``wave_times[i-1]`` to ``wave_times[i]``, so N + 1 times define N waves.  Use e.g.
        successive zero up-crossings at the structure, or t0 + j T from the first overtopping.
    n1, n2 : first and last wave used, 1-based and inclusive (the paper: 2 and 6 for case
        3.1, 2 and 7 for case 3.2).
    H : reference wave height (m) of the dimensionless discharge.
    g : gravity (m/s²).
    ddof : delta degrees of freedom of sigma; 1 (sample standard deviation, default) matches
        the paper's Table 6 better than 0 (σ/μ = 12.8 % reported; 12.1 % vs 10.8 % from the
        rounded values listed).

    Definitions: V_i = V(wave_times[i]) - V(wave_times[i-1]) (linear interpolation of V; a V_i within
    :data:`ROUND_OFF` of the record's largest |V| is 0),
    T_i = wave_times[i] - wave_times[i-1], q_i = V_i / T_i, μ_i = q_i / (H √(gH));
    Q = Σ V_i / Σ T_i over i = n1..n2 (the volume overtopped in the window divided by its
    duration), μ = Q / (H √(gH)), σ = std(μ_i) and cv = σ / μ.
    Returns an :class:`OvertoppingStatistics`.
    """
    t, v = _cumulative(t, cumulative_volume)
    w = np.asarray(wave_times, dtype=float)
    if w.ndim != 1 or w.size < 2 or np.any(np.diff(w) <= 0):
        raise ValueError("wave_times must be a strictly increasing 1-D array of >= 2 times")
    n1, n2 = int(n1), int(n2)
    if not 1 <= n1 <= n2 <= w.size - 1:
        raise ValueError(f"need 1 <= n1 <= n2 <= {w.size - 1} (number of waves), got {n1}, {n2}")
    if not H > 0:
        raise ValueError("H must be > 0")
    bounds = w[n1 - 1 : n2 + 1]
    vol = _volumes_between(t, v, bounds)
    dur = np.diff(bounds)
    q = vol / dur
    scale = H * np.sqrt(g * H)
    Q = float(vol.sum() / dur.sum())
    mu_i = q / scale
    mu = Q / scale
    sigma = float(np.std(mu_i, ddof=ddof)) if mu_i.size > ddof else float("nan")
    cv = sigma / mu if mu != 0 else float("nan")
    return OvertoppingStatistics(n1, n2, vol, dur, q, mu_i, Q, mu, sigma, cv)


_EUROTOP = {  # a, b, c, d of q* = a/√tanα γb ξ exp[-(b Rc/(ξ Hm0 γ...))^1.3], cap c exp[-(d ...)^1.3]
    "mean": (0.023, 2.7, 0.09, 1.5),
    "design": (0.026, 2.5, 0.1035, 1.35),
}


def eurotop_smooth_slope(
    Hm0,
    Tm10,
    cot_alpha,
    Rc,
    gamma_b=1.0,
    gamma_f=1.0,
    gamma_beta=1.0,
    gamma_v=1.0,
    coefficients="mean",
    g=G,
):
    """Mean overtopping discharge q (m³/s per m) of a smooth sloping structure, EurOtop (2018).

    q / √(g Hm0³) = (a / √tanα) γb ξ exp[-(b Rc / (ξ Hm0 γb γf γβ γv))^1.3],
    capped by      c exp[-(d Rc / (Hm0 γf γβ))^1.3],
    with the breaker parameter ξ = ξm-1,0 = tanα / √(Hm0 / L_m-1,0), L_m-1,0 = g Tm-1,0² / (2π) the
    deep-water wavelength of the spectral period Tm-1,0 (for regular waves use T).
    (a, b, c, d) = (0.023, 2.7, 0.09, 1.5) for coefficients='mean' (eqs. 5.10-5.11) and
    (0.026, 2.5, 0.1035, 1.35) for 'design' (design/assessment, eqs. 5.12-5.13); the 5 % and 95 %
    values of the mean formula: :func:`eurotop_smooth_slope_band`.

    Parameters
    ----------
    Hm0 : spectral wave height at the toe (m); Tm10 : period Tm-1,0 (s).
    cot_alpha : cotangent of the seaward slope (-); Rc : crest freeboard (m), >= 0.
    gamma_* : influence factors for berm, roughness, obliquity and wall (-).

    Check value: Hm0 = 2 m, T = 5 s, cotα = 3, Rc = 5 m, 'design' → 0.8414 l/s/m, obtained with
    L0 = gT²/2π, T taken as Tm-1,0 (the cap, 7.10 l/s/m, is not active there).
    Indicative only: the formula is for irregular waves and the toe wave height.
    """
    try:
        a, b, c, d = _EUROTOP[coefficients]
    except KeyError:
        raise ValueError(f"coefficients must be 'mean' or 'design', got {coefficients!r}") from None
    return _smooth_slope(Hm0, Tm10, cot_alpha, Rc, a, b, c, d, gamma_b, gamma_f, gamma_beta, gamma_v, g)


def _breaker(Hm0, Tm10, cot_alpha, g=G):
    """ξm-1,0 = tanα / √(Hm0 / L_m-1,0), L_m-1,0 = g Tm-1,0² / (2π) (-)."""
    Hm0 = np.asarray(Hm0, dtype=float)
    if np.any(Hm0 <= 0) or np.any(np.asarray(Tm10) <= 0) or np.any(np.asarray(cot_alpha) <= 0):
        raise ValueError("Hm0, Tm10 and cot_alpha must be > 0")
    L0 = g * np.asarray(Tm10, dtype=float) ** 2 / (2.0 * np.pi)
    return 1.0 / np.asarray(cot_alpha, dtype=float) / np.sqrt(Hm0 / L0)


def _smooth_slope(Hm0, Tm10, cot_alpha, Rc, a, b, c, d, gamma_b=1.0, gamma_f=1.0, gamma_beta=1.0, gamma_v=1.0,
                  g=G):
    """EurOtop eqs. 5.10-5.11 with the coefficients a, b (breaking) and c, d (cap)."""
    xi = _breaker(Hm0, Tm10, cot_alpha, g)
    Hm0 = np.asarray(Hm0, dtype=float)
    Rc = np.asarray(Rc, dtype=float)
    if np.any(Rc < 0):
        raise ValueError("Rc must be >= 0 (this form is for a positive freeboard)")
    tan_a = 1.0 / np.asarray(cot_alpha, dtype=float)
    breaking = a / np.sqrt(tan_a) * gamma_b * xi * np.exp(
        -((b * Rc / (xi * Hm0 * gamma_b * gamma_f * gamma_beta * gamma_v)) ** 1.3)
    )
    cap = c * np.exp(-((d * Rc / (Hm0 * gamma_f * gamma_beta)) ** 1.3))
    q = np.sqrt(g * Hm0**3) * np.minimum(breaking, cap)
    return float(q) if np.ndim(q) == 0 else q


# ==================================================================================================
# irregular waves
# ==================================================================================================
@dataclass(frozen=True)
class IrregularOvertopping:
    """Wave-by-wave overtopping of an irregular sea (volumes in m³/m, times in s).

    wave_times : the N_w + 1 boundaries of the N_w waves; volumes : V_i, the net volume that crossed
    during wave i (it can be slightly negative where water splashed back).
    threshold : a wave overtops when V_i > threshold.
    n_waves N_w, n_overtopping N_ow, pov = N_ow / N_w, vmax = the largest V_i (0 without overtopping),
    q = [V(t_N) - V(t_0)] / (t_N - t_0) (m³/s per m), duration = t_N - t_0, mean_period = duration / N_w,
    mean_volume = the mean V_i of the overtopping waves (NaN without), exceedance : the overtopping
    volumes sorted from the largest down.
    """

    wave_times: np.ndarray
    volumes: np.ndarray
    threshold: float
    n_waves: int
    n_overtopping: int
    pov: float
    vmax: float
    q: float
    duration: float
    mean_period: float
    mean_volume: float
    exceedance: np.ndarray


def irregular_overtopping(t, cumulative_volume, wave_times, threshold=0.0):
    """Individual overtopping volumes, Pov, Vmax and q from a cumulative volume record.

    Parameters
    ----------
    t : times (s) of the record; cumulative_volume : V(t) (m³/m) since the start.
    wave_times : increasing wave boundaries (s) inside the record: wave i lasts from wave_times[i-1]
        to wave_times[i] (N + 1 times for N waves), e.g. :func:`wave_boundaries` of a toe gauge.
    threshold : volume (m³/m) a wave must exceed to count as overtopping (default 0; in a particle
        model half a particle volume, dx²/2, keeps a single particle from counting as a wave).

    V_i = V(wave_times[i]) - V(wave_times[i-1]) (V linearly interpolated); N_ow = #(V_i > threshold);
    Pov = N_ow / N_w; Vmax = max V_i; q = Σ V_i / Σ T_i.  Returns an :class:`IrregularOvertopping`.
    """
    t, v = _cumulative(t, cumulative_volume)
    w = np.asarray(wave_times, dtype=float)
    if w.ndim != 1 or w.size < 2 or np.any(np.diff(w) <= 0) or not np.all(np.isfinite(w)):
        raise ValueError("wave_times must be a strictly increasing 1-D array of >= 2 finite times")
    thr = float(threshold)
    if not (math.isfinite(thr) and thr >= 0):
        raise ValueError(f"threshold must be >= 0 m^3/m, got {threshold}")
    vol = _volumes_between(t, v, w)
    over = vol > thr
    n_w, n_ow = int(vol.size), int(over.sum())
    duration = float(w[-1] - w[0])
    return IrregularOvertopping(
        wave_times=w, volumes=vol, threshold=thr, n_waves=n_w, n_overtopping=n_ow, pov=n_ow / n_w,
        vmax=float(vol.max()) if n_ow else 0.0, q=float(vol.sum() / duration), duration=duration,
        mean_period=duration / n_w, mean_volume=float(vol[over].mean()) if n_ow else float("nan"),
        exceedance=np.sort(vol[over])[::-1])


def wave_boundaries(t, eta, kind="down", lag=0.0, level=0.0):
    """Wave boundaries (s) from a gauge record: its zero down- (default) or up-crossings, shifted by
    ``lag`` (s), e.g. the travel time from the toe gauge to the crest, so that each wave's overtopping
    falls inside its own interval (see :func:`quiet_lag`)."""
    from sphframe.analysis.waves import zero_crossing

    return zero_crossing(t, eta, kind=kind, level=level).crossing_times + float(lag)


def quiet_lag(t, cumulative_volume, wave_times, max_lag, n_lags=50, window=None):
    """The shift (s) of the wave boundaries, in [0, max_lag), that puts them where the least water is
    crossing: for each of ``n_lags`` trial lags, the volume that crosses within ±window of the shifted
    boundaries (default window = max_lag / 20) is summed (absolute values); among the lags of smallest
    sum, the middle of the longest run is returned.  Boundaries shifted beyond the record are dropped
    from the sum.  Used with max_lag = the mean wave period, it keeps a tongue from being split
    between two waves without having to know the travel time from the gauge to the crest."""
    t, v = _cumulative(t, cumulative_volume)
    w = np.asarray(wave_times, dtype=float)
    max_lag = float(max_lag)
    if not max_lag > 0:
        raise ValueError("max_lag must be > 0 s")
    half = max_lag / 20.0 if window is None else float(window)
    lags = max_lag * np.arange(n_lags) / n_lags
    cost = np.empty(n_lags)
    for j, lag in enumerate(lags):
        b = w + lag
        b = b[(b - half >= t[0]) & (b + half <= t[-1])]
        cost[j] = np.abs(np.interp(b + half, t, v) - np.interp(b - half, t, v)).sum() if b.size else np.inf
    best = cost <= cost.min() + 1e-12 * max(abs(cost.min()), 1e-300)
    # longest run of best lags (not wrapping around)
    runs, start = [], None
    for j, ok in enumerate(np.r_[best, False]):
        if ok and start is None:
            start = j
        elif not ok and start is not None:
            runs.append((j - start, start))
            start = None
    length, start = max(runs)
    return float(lags[start + (length - 1) // 2])


#: standard deviations of the coefficients of EurOtop (2018) eqs. 5.10 (a = 0.023, b = 2.7) and
#: 5.11 (c = 0.09, d = 1.5), as given in the manual's text beside those equations (see docs/irregular.md)
EUROTOP_SIGMA = {"a": 0.003, "b": 0.20, "c": 0.0135, "d": 0.15}


def eurotop_smooth_slope_band(Hm0, Tm10, cot_alpha, Rc, gamma_b=1.0, gamma_f=1.0, gamma_beta=1.0, gamma_v=1.0,
                              z=1.645, g=G):
    """The 5 % and 95 % values (m³/s per m) of the EurOtop (2018) mean-value formula (eqs. 5.10-5.11).

    Each coefficient is moved by z σ (z = 1.645: 5 % and 95 % of a normal distribution) in the
    direction that lowers (q5) or raises (q95) the discharge, both coefficients of a formula together:
    q5 with (a - zσ_a, b + zσ_b) and the cap (c - zσ_c, d + zσ_d), q95 with the opposite signs; σ
    from :data:`EUROTOP_SIGMA`.  Moving both together makes a band somewhat wider than a strict 90 %
    interval of q.  Returns (q5, q95).
    """
    za = z * EUROTOP_SIGMA["a"]
    zb = z * EUROTOP_SIGMA["b"]
    zc = z * EUROTOP_SIGMA["c"]
    zd = z * EUROTOP_SIGMA["d"]
    kw = dict(gamma_b=gamma_b, gamma_f=gamma_f, gamma_beta=gamma_beta, gamma_v=gamma_v, g=g)
    lo = _smooth_slope(Hm0, Tm10, cot_alpha, Rc, 0.023 - za, 2.7 + zb, 0.09 - zc, 1.5 + zd, **kw)
    hi = _smooth_slope(Hm0, Tm10, cot_alpha, Rc, 0.023 + za, 2.7 - zb, 0.09 + zc, 1.5 - zd, **kw)
    return lo, hi


def eurotop_runup_2percent(Hm0, Tm10, cot_alpha, gamma_b=1.0, gamma_f=1.0, gamma_beta=1.0,
                           coefficients="mean", g=G):
    """Run-up level Ru2% (m) above the still-water level exceeded by 2 % of the waves, EurOtop (2018).

    Ru2% / Hm0 = c1 γb γf γβ ξ, at most c2 γf γβ (4 - 1.5 / √(γb ξ)), ξ = ξm-1,0 = tanα / √(Hm0 / L_m-1,0),
    L_m-1,0 = g Tm-1,0² / (2π); (c1, c2) = (1.65, 1.0) for 'mean', (1.75, 1.07) for 'design'
    (γf for the cap is EurOtop's γf,surging; equal to γf = 1 for smooth slopes).
    """
    c1, c2 = {"mean": (1.65, 1.0), "design": (1.75, 1.07)}.get(coefficients, (None, None))
    if c1 is None:
        raise ValueError(f"coefficients must be 'mean' or 'design', got {coefficients!r}")
    xi = _breaker(Hm0, Tm10, cot_alpha, g)
    rise = c1 * gamma_b * gamma_f * gamma_beta * xi
    cap = c2 * gamma_f * gamma_beta * (4.0 - 1.5 / np.sqrt(gamma_b * xi))
    out = np.asarray(Hm0, float) * np.minimum(rise, cap)
    return float(out) if np.ndim(out) == 0 else out


@dataclass(frozen=True)
class EurotopVolumes:
    """EurOtop (2018) prediction of the individual overtopping volumes for smooth slopes.

    ru2 : Ru2% (m); pov : Pov = exp[-(√(-ln 0.02) Rc / Ru2%)²] (-); n_waves N_w; n_overtopping
    N_ow = Pov N_w; b, a : shape (-) and scale (m³/m) of the Weibull distribution
    P(V ≤ x) = 1 - exp[-(x / a)^b] of the volumes of the overtopping waves; mean_volume = q Tm / Pov
    (m³/m); vmax = a (ln N_ow)^(1/b) (m³/m; NaN when N_ow ≤ 1); q (m³/s per m), mean_period Tm (s).
    """

    ru2: float
    pov: float
    n_waves: float
    n_overtopping: float
    b: float
    a: float
    mean_volume: float
    vmax: float
    q: float
    mean_period: float


def eurotop_overtopping_volumes(q, Hm0, Tm10, cot_alpha, Rc, n_waves, mean_period=None, gamma_b=1.0,
                                gamma_f=1.0, gamma_beta=1.0, runup="mean", g=G):
    """Pov, the Weibull distribution of the volumes and Vmax of EurOtop (2018), smooth slopes.

    Parameters
    ----------
    q : mean discharge (m³/s per m), e.g. :func:`eurotop_smooth_slope` or a measured one.
    Hm0, Tm10 : spectral height (m) and period Tm-1,0 (s) at the toe; cot_alpha (-); Rc (m).
    n_waves : number of incident waves N_w (-), e.g. the storm duration / Tm or a measured count.
    mean_period : Tm (s) of a = q Tm / (Pov Γ(1 + 1/b)); default Tm-1,0 / 1.1.
    runup : 'mean' or 'design' coefficients of :func:`eurotop_runup_2percent`.

    Pov = N_ow/N_w = exp[-(√(-ln 0.02) Rc / Ru2%)²] (Rayleigh-distributed run-up, 1 for Rc <= 0);
    b = 0.73 + 55 (q / (g Hm0 Tm-1,0))^0.8; a = q Tm / (Pov Γ(1 + 1/b)); Vmax = a (ln N_ow)^(1/b).
    Returns an :class:`EurotopVolumes`.
    """
    q = float(q)
    if not (math.isfinite(q) and q >= 0):
        raise ValueError(f"q must be >= 0, got {q}")
    n_waves = float(n_waves)
    if not n_waves > 0:
        raise ValueError(f"n_waves must be > 0, got {n_waves}")
    Tm = float(Tm10) / 1.1 if mean_period is None else float(mean_period)
    ru2 = eurotop_runup_2percent(Hm0, Tm10, cot_alpha, gamma_b, gamma_f, gamma_beta, runup, g)
    pov = 1.0 if Rc <= 0 else math.exp(-((math.sqrt(-math.log(0.02)) * Rc / ru2) ** 2))
    n_ow = pov * n_waves
    b = 0.73 + 55.0 * (q / (g * float(Hm0) * float(Tm10))) ** 0.8
    if pov > 0 and q > 0:
        mean_v = q * Tm / pov
        a = mean_v / math.gamma(1.0 + 1.0 / b)
        vmax = a * math.log(n_ow) ** (1.0 / b) if n_ow > 1 else float("nan")
    else:
        mean_v = a = 0.0
        vmax = float("nan")
    return EurotopVolumes(float(ru2), pov, n_waves, n_ow, b, a, mean_v, vmax, q, Tm)
