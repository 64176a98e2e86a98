"""Wave overtopping: discharge from a cumulative overtopped volume, and EurOtop (2018).

Discharges are per metre of crest length: volumes in m³/m, discharges q, Q in m³/s per m.
Reference: PHYSICS.md §3 (how the paper measures overtopping) and §5 (EurOtop).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .linear import G

__all__ = ["OvertoppingStatistics", "mean_discharge", "per_wave_statistics", "eurotop_smooth_slope"]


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

    Definitions: V_i = V(wave_times[i]) - V(wave_times[i-1]) (linear interpolation of V),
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
    vol = np.diff(_volume_at(t, v, bounds))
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
    with ξ = tanα / √(Hm0 / L0), L0 = g Tm10² / (2π) the deep-water wavelength of the
    spectral period Tm-1,0 (for regular waves use T).  (a, b, c, d) = (0.023, 2.7, 0.09, 1.5)
    for coefficients='mean' and (0.026, 2.5, 0.1035, 1.35) for 'design' (design/assessment).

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
    Hm0 = np.asarray(Hm0, dtype=float)
    Rc = np.asarray(Rc, dtype=float)
    if np.any(Hm0 <= 0) or np.any(np.asarray(Tm10) <= 0) or np.any(np.asarray(cot_alpha) <= 0):
        raise ValueError("Hm0, Tm10 and cot_alpha must be > 0")
    if np.any(Rc < 0):
        raise ValueError("Rc must be >= 0 (this form is for a positive freeboard)")
    tan_a = 1.0 / np.asarray(cot_alpha, dtype=float)
    L0 = g * np.asarray(Tm10, dtype=float) ** 2 / (2.0 * np.pi)
    xi = tan_a / np.sqrt(Hm0 / L0)
    breaking = a / np.sqrt(tan_a) * gamma_b * xi * np.exp(
        -((b * Rc / (xi * Hm0 * gamma_b * gamma_f * gamma_beta * gamma_v)) ** 1.3)
    )
    cap = c * np.exp(-((d * Rc / (Hm0 * gamma_f * gamma_beta)) ** 1.3))
    q = np.sqrt(g * Hm0**3) * np.minimum(breaking, cap)
    return float(q) if np.ndim(q) == 0 else q
