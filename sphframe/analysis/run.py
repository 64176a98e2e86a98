"""Analysis of a run's HDF5 file: waves at the gauges, overtopping discharge against EurOtop.

``analyse_run(path, ...)`` reads the probes of one run (see :mod:`sphframe.run.output` for the layout):

* **Gauges** — every probe column whose name starts with ``eta`` (e.g. ``eta_x9.5``: surface
  elevation in m above the still-water level, the gauge's x in the name): zero up-crossing wave
  heights H_i and periods T_i (:func:`~sphframe.analysis.waves.zero_crossing`) and the amplitudes of
  the fundamental frequency 1/T and its harmonics (:func:`~sphframe.analysis.waves.harmonic_amplitudes`).
  The means are taken over waves n1..n2 of the gauge (1-based, counted from its first complete
  zero up-crossing wave at least 10 % of H high: the still-water noise before the waves arrive is
  not counted) when the record holds that many, otherwise over all its complete waves;
  the harmonics over the same waves, a whole number of periods T starting at the up-crossing that
  begins the first wave used.
* **Overtopping** — every probe of type ``overtopping`` (a ``cumulative_volume`` column, m³/m):
  wave boundaries are, unless given explicitly (``wave_times``), multiples of the period starting
  from the first overtopping event,

      t_j = t_first + (j - lead) T,  j = 0, 1, 2, ...    (wave j + 1 lasts from t_j to t_j+1)

  where t_first, the first overtopping event, is the time from which the cumulative volume stays
  above ``threshold`` (default five particle volumes, 5 dx² per metre in 2D: see
  FIRST_EVENT_PARTICLES; linear interpolation between samples) to the end of the record, so that
  spray or water that crosses and comes back is not an event, and ``lead`` (in periods, default
  0.25) starts each wave a little before its overtopping tongue arrives, so that a tongue arriving a
  little early is not split between two waves.  The mean discharge Q, μ = Q/(H√(gH)), the per-wave
  σ and σ/μ between waves n1 and n2 come from
  :func:`~sphframe.analysis.overtopping.per_wave_statistics`, over whole waves of the record only:
  waves n1..n2 that the record does not hold whole are refused (RunAnalysisError: lower n2 or run
  longer), as is "no overtopping" on a run that did not complete.  A net volume within round-off of
  zero is 0.  Beside them, the EurOtop (2018) smooth-slope mean and design values (an indicative
  band: the formula is for irregular waves), and the probe's ``reference`` (the published μ of the
  configuration, e.g. the paper's) with the ratio μ / reference.

* **Front and energy** — a ``front`` probe of a dam break (one fluid_block against a tank's left
  wall) against Koshizuka & Oka's and Martin & Moyce's fronts; an ``energy`` probe's peak kinetic
  energy and the change of the total (:mod:`sphframe.analysis.front`).  Figures of all of these:
  :func:`sphframe.analysis.plots.plot_analysis` (``sphframe analyse RUN --plot``).

* **Incident and reflected sea** (``reflection_gauges``, three gauge columns seaward of the toe):
  Mansard & Funke's separation (:func:`~sphframe.analysis.spectra.reflection_mansard_funke`) gives Kr
  and the incident spectrum, whose Hm0 and Tm-1,0 are EurOtop's inputs in place of the toe gauge's
  total (incident + reflected) ones; the depth at the gauges is the flume scene's unless given.

Inputs that the file does not carry are options: H (the reference wave height of μ), T, Hm0, cot α
(seaward slope) and Rc (crest freeboard).  Without options they are looked for in the file: T and H
in the wavemaker configuration of the stored experiment (attrs ``experiment``, keys period/height)
or in ``/meta/<key>`` attributes; cot α and Rc in ``/meta`` attributes (``cot_alpha``, ``Rc`` or
``crest_freeboard``) or a JSON attribute ``meta`` of the file; Rc else from the overtopping probe's
``y_min`` (taken as the crest level) minus the still-water level; both, failing these, from a
``flume`` scene item of the stored experiment (the bed at the probe's x and the rising bed segment in
front of it).  T falls back to the first gauge's mean zero-crossing period,
H to its mean height, Hm0 to H (regular waves).  The report says where each value came from.
"""
from __future__ import annotations

import json
import math
import re
import warnings
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from sphframe.analysis.front import EnergySummary, FrontAnalysis, analyse_front, energy_summary
from sphframe.analysis.linear import G
from sphframe.analysis.overtopping import (EurotopVolumes, IrregularOvertopping, OvertoppingStatistics, eurotop_overtopping_volumes,
                          eurotop_smooth_slope, eurotop_smooth_slope_band, irregular_overtopping, mean_discharge,
                          per_wave_statistics, quiet_lag, wave_boundaries)
from sphframe.analysis.spectra import SpectralParameters, reflection_mansard_funke, spectral_parameters, wave_spectrum
from sphframe.analysis.waves import HarmonicResult, ZeroCrossingResult, harmonic_amplitudes, zero_crossing

__all__ = ["RunAnalysisError", "GaugeAnalysis", "OvertoppingAnalysis", "WallForceSummary", "GaugeSpectrum",
           "IrregularOvertoppingAnalysis", "ReflectionAnalysis", "RunAnalysis", "analyse_run", "read_run"]


class RunAnalysisError(ValueError):
    """The run file or the analysis options do not allow the analysis; the message says why."""


# --------------------------------------------------------------------------------------------------
@dataclass
class ProbeRecord:
    name: str
    type: str
    columns: list[str]
    units: list[str]
    config: dict
    data: np.ndarray  # (n_samples, 1 + n_columns): time first

    @property
    def t(self):
        return self.data[:, 0]

    def column(self, name):
        return self.data[:, self.columns.index(name)]


@dataclass
class RunFile:
    path: Path
    attrs: dict
    experiment: dict
    meta: dict  # /meta/<key> -> attrs
    probes: dict[str, ProbeRecord]
    lost: int = 0  # fluid particles removed during the run (the `lost` table)
    lost_volume: float = 0.0  # their volume m / rho0 (m^3/m in 2D, m^3 in 3D)
    memo: dict = field(default_factory=dict, repr=False)  # shared by the metrics of one file


def _decode(v):
    if isinstance(v, bytes):
        return v.decode()
    if isinstance(v, np.ndarray) and v.ndim == 0:
        return v.item()
    if isinstance(v, np.generic):
        return v.item()
    return v


def read_run(path) -> RunFile:
    """Read the attributes, experiment, meta data and every probe of a run file."""
    from sphframe.run.output import reading

    path = Path(path)
    with reading(path, RunAnalysisError) as f:
        attrs = {k: _decode(v) for k, v in f.attrs.items()}
        try:
            experiment = json.loads(attrs.get("experiment") or "{}")
        except json.JSONDecodeError:
            experiment = {}
        meta = {}
        if "meta" in f:
            for key, g in f["meta"].items():
                meta[key] = {k: _decode(v) for k, v in g.attrs.items()}
        if isinstance(attrs.get("meta"), str):
            try:
                extra = json.loads(attrs["meta"])
                if isinstance(extra, dict):
                    meta["file"] = extra
            except json.JSONDecodeError:
                pass
        probes = {}
        if "probes" in f:
            for name, ds in f["probes"].items():
                cols = json.loads(_decode(ds.attrs.get("columns", "[]")))
                units = json.loads(_decode(ds.attrs.get("units", "[]"))) if "units" in ds.attrs else []
                try:
                    cfg = json.loads(_decode(ds.attrs.get("config", "{}")))
                except json.JSONDecodeError:
                    cfg = {}
                probes[name] = ProbeRecord(name, str(_decode(ds.attrs.get("type", ""))), cols, units,
                                           cfg, ds[...])
        lost, lost_volume = 0, 0.0
        if "lost" in f and f["lost"].shape[0] and "particles" in f:
            pids = f["lost"][:, 2].astype(np.int64)
            pid, mass = f["particles/pid"][...], f["particles/mass"][...]
            by_pid = dict(zip(pid.tolist(), mass.tolist()))
            lost = int(pids.size)
            lost_volume = sum(by_pid.get(int(p), 0.0) for p in pids) / float(attrs.get("rho0", 1000.0))
    return RunFile(path, attrs, experiment, meta, probes, lost, lost_volume)


# --------------------------------------------------------------------------------------------------
@dataclass
class GaugeAnalysis:
    """Zero-crossing and harmonic analysis of one elevation record (m, s)."""

    probe: str
    column: str
    x: float | None  # gauge position parsed from the column name (m)
    waves: ZeroCrossingResult
    used: tuple[int, int]  # waves (1-based, inclusive) of the means and harmonics
    mean_height: float
    mean_period: float
    harmonics: HarmonicResult | None
    harmonic_period: float | None
    note: str = ""


@dataclass
class OvertoppingAnalysis:
    """Mean and per-wave overtopping of one overtopping probe (m³/m, m³/s per m)."""

    probe: str
    total_volume: float
    t_first: float | None
    wave_times: np.ndarray | None
    boundaries: str  # how the wave boundaries were obtained
    stats: OvertoppingStatistics | None
    Q: float
    mu: float | None
    window: tuple[float, float] | None
    eurotop_mean: float | None
    eurotop_design: float | None
    eurotop_inputs: dict = field(default_factory=dict)
    notes: list[str] = field(default_factory=list)
    threshold: float | None = None  # the volume (m^3/m) that marks the first event
    threshold_how: str = ""  # how it was chosen
    reference: dict | None = None  # the probe's published mu (sigma, waves, source) and "ratio" = mu / it


@dataclass
class WallForceSummary:
    probe: str
    peak_normal_force: float  # N/m
    peak_time: float  # s
    peak_moment: float  # N m/m (largest |M|, with its sign)
    mean_normal_force: float  # N/m over the record


@dataclass
class GaugeSpectrum:
    """Spectral parameters of one gauge (irregular waves): Welch spectrum from the waves' arrival."""

    probe: str
    column: str
    x: float | None
    t_start: float  # start of the analysed window (s): the first zero up-crossing of a wave >= 10 % of the highest
    t_end: float
    params: SpectralParameters | None
    segment_duration: float | None  # Welch segment (s); resolution 1/segment
    note: str = ""


@dataclass
class IrregularOvertoppingAnalysis:
    """Wave-by-wave overtopping of an irregular sea at one overtopping probe, beside EurOtop (2018)."""

    probe: str
    toe: str | None  # the gauge whose zero down-crossings bound the waves ("probe/column")
    boundaries: str  # how the wave boundaries were obtained
    lag: float | None  # shift of the toe gauge's down-crossings (s)
    stats: IrregularOvertopping | None
    inputs: dict = field(default_factory=dict)  # Hm0, Tm10, cot_alpha, Rc: (value, source)
    eurotop_mean: float | None = None  # q (m^3/s per m), eqs. 5.10-5.11
    eurotop_design: float | None = None  # eqs. 5.12-5.13
    eurotop_band: tuple | None = None  # (q5, q95) of the mean formula
    eurotop_volumes: EurotopVolumes | None = None  # Pov, Weibull a, b, Vmax for the measured number of waves
    notes: list[str] = field(default_factory=list)


@dataclass
class ReflectionAnalysis:
    """Incident and reflected sea from three gauges (Mansard & Funke 1980, ``reflection_mansard_funke``)."""

    gauges: tuple  # the three "probe/column" names, seaward first
    positions: tuple  # their x (m)
    depth: float  # still-water depth at the gauges (m)
    depth_source: str
    t_start: float  # the analysed window (s): from the waves' arrival at the first gauge
    t_end: float
    kr: float | None = None  # sqrt(m0_R / m0_I) over the band
    hm0_incident: float | None = None  # m
    hm0_reflected: float | None = None  # m
    incident: SpectralParameters | None = None  # Tp, Tm-1,0, ... of the incident spectrum
    band: tuple | None = None  # (f_min, f_max) of the moments (Hz)
    notes: list[str] = field(default_factory=list)
    spectra: object = field(default=None, repr=False)  # the MansardFunkeResult (S_I, S_R over f), for figures


@dataclass
class RunAnalysis:
    path: str
    status: str
    time: float
    n1: int
    n2: int
    inputs: dict  # name -> (value, source)
    gauges: list[GaugeAnalysis]
    overtopping: list[OvertoppingAnalysis]
    wall_forces: list[WallForceSummary]
    notes: list[str]
    irregular: bool = False  # irregular-wave analysis done (irregular wavemaker, or --hm0/--tm given)
    spectra: list[GaugeSpectrum] = field(default_factory=list)
    irregular_overtopping: list[IrregularOvertoppingAnalysis] = field(default_factory=list)
    reflection: ReflectionAnalysis | None = None
    fronts: list[FrontAnalysis] = field(default_factory=list)  # front probes (the dam break's surge)
    energies: list[EnergySummary] = field(default_factory=list)  # energy probes

    def to_dict(self) -> dict:
        """A JSON-serialisable view of the results."""
        def conv(o):
            if isinstance(o, np.ndarray):
                return o.tolist()
            if isinstance(o, (np.floating, np.integer)):
                return o.item()
            if isinstance(o, dict):
                return {str(k): conv(v) for k, v in o.items()}
            if isinstance(o, (list, tuple)):
                return [conv(v) for v in o]
            if isinstance(o, float) and not math.isfinite(o):
                return None
            return o

        d = asdict(self)
        if d.get("reflection"):
            d["reflection"].pop("spectra", None)  # the spectra themselves: for the figures only
        for g, src in zip(d["gauges"], self.gauges):
            g["waves"] = {"heights": src.waves.heights, "periods": src.waves.periods,
                          "crossing_times": src.waves.crossing_times}
            if src.harmonics is not None:
                h = src.harmonics
                g["harmonics"] = {"frequencies": h.frequencies, "amplitudes": h.amplitudes,
                                  "phases": h.phases, "mean": h.mean, "t_start": h.t_start,
                                  "t_end": h.t_end, "n_periods": h.n_periods}
        return conv(d)

    def report(self) -> str:
        return _report(self)

    def __str__(self):
        return self.report()


# --------------------------------------------------------------------------------------------------
_PERIOD_KEYS = ("period", "wave_period", "T")
_HEIGHT_KEYS = ("height", "wave_height", "target_height", "H")
_COT_KEYS = ("cot_alpha", "cotalpha", "slope_cot")
_RC_KEYS = ("Rc", "rc", "crest_freeboard", "freeboard")


def _find_key(sources, keys):
    """First positive number under one of ``keys`` in the (label, dict) sources."""
    for label, d in sources:
        if not isinstance(d, dict):
            continue
        for k in keys:
            v = d.get(k)
            if isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v):
                return float(v), f"{label}.{k}"
    return None, None


def _wave_sources(run: RunFile):
    out = []
    for k, wm in enumerate(run.experiment.get("wavemakers") or []):
        out.append((f"experiment wavemakers.{k}", wm))
    for key in sorted(run.meta):
        out.append((f"/meta/{key}", run.meta[key]))
    return out


_X_RE = re.compile(r"eta[_\-]?x?[_=]?(-?\d+(?:\.\d*)?(?:[eE][-+]?\d+)?)")


def _gauge_x(column):
    m = _X_RE.match(column)
    return float(m.group(1)) if m else None


def _flume_profile(experiment: dict):
    """The bed profile [[x, y], ...] (m) of the first ``flume`` scene item of the stored experiment, or None."""
    items = [it for it in (experiment.get("scene") or []) if isinstance(it, dict) and it.get("type") == "flume"]
    if not items:
        return None
    try:
        from sphframe.experiment.flume import Flume

        return Flume.model_validate(items[0]).profile
    except Exception:  # an experiment of another version: no bed from the scene
        return None


def _structure_from_scene(experiment: dict, x_section: float):
    """(cot alpha, crest level, label) of the seaward face in front of the section x (m), from a
    ``flume`` scene item of the stored experiment: the bed height at x and the last rising, non-flat
    bed segment ending at or before x.  cot alpha is None for a vertical face.  None if no flume."""
    prof = _flume_profile(experiment)
    if prof is None:
        return None
    xs, ys = prof[:, 0], prof[:, 1]
    if not xs[0] <= x_section <= xs[-1]:
        return None
    i = int(np.searchsorted(xs, x_section, side="right"))  # segment (i-1, i) contains x, or x is a vertex
    i = min(max(i, 1), len(xs) - 1)
    crest = float(np.interp(x_section, xs, ys))
    if x_section == xs[i - 1]:
        i -= 1  # the section is on a vertex: the face is the segment arriving at it
    for k in range(i, 0, -1):
        dxk, dyk = xs[k] - xs[k - 1], ys[k] - ys[k - 1]
        if dyk > 1e-9 * max(1.0, abs(dxk)):
            return (float(dxk / dyk) if dxk > 0 else None), crest, f"flume bed segment ending at x = {xs[k]:.4g} m"
    return None


#: the first overtopping event is the cumulative volume passing this many particle volumes (dx^2 per
#: metre in 2D, dx^3 in 3D) for good: fewer particles than this cannot carry an SPH density of their own
#: (a kernel support holds 20-30 neighbours), so a handful thrown over the crest is spray, not a tongue.
#: On the Saville runs at dx 0.05-0.1 m it moves the first event by 0.01-0.2 s (< 5 % of T) from the
#: half-particle threshold of before; a single particle crossing and coming back no longer counts.
FIRST_EVENT_PARTICLES = 5


def _first_event(t, v, thr):
    """(time, excursions): the time (s) from which the cumulative volume v stays above ``thr`` to the
    end of the record (the last upward crossing of thr, linearly interpolated), or None if the record
    ends at or below thr; ``excursions`` counts the earlier passes above thr that came back (water
    that crossed the section and returned: not the first event)."""
    above = v > thr
    rises = int(np.count_nonzero(above[1:] & ~above[:-1])) + int(bool(above[0]))
    low = np.flatnonzero(~above)
    if low.size == 0:
        return float(t[0]), 0
    i = int(low[-1])
    if i == v.size - 1:
        return None, rises
    v0, v1 = v[i], v[i + 1]
    return float(t[i] + (t[i + 1] - t[i]) * (thr - v0) / (v1 - v0)), rises - 1


ARRIVAL_FRACTION = 0.1  # a gauge's waves are counted from the first one this fraction of H high


def _arrived(waves: ZeroCrossingResult, H_ref: float | None):
    """The waves from the first one at least ARRIVAL_FRACTION H_ref high (H_ref: the target height,
    else the highest wave of the record): zero crossings of the still-water noise before the waves
    reach a gauge are not waves.  Returns (waves, number dropped)."""
    if waves.n_waves == 0:
        return waves, 0
    ref = H_ref if H_ref is not None and H_ref > 0 else float(waves.heights.max())
    big = np.flatnonzero(waves.heights >= ARRIVAL_FRACTION * ref)
    k = int(big[0]) if big.size else waves.n_waves
    if k == 0:
        return waves, 0
    return ZeroCrossingResult(waves.heights[k:], waves.periods[k:], waves.crossing_times[k:]), k


def gauge_records(run: RunFile, notes: list | None = None) -> dict:
    """"probe/column" -> (probe, column, t, eta) of the finite samples of every gauge column (a probe
    column whose name starts with ``eta``); a column with fewer than 3 is left out, with a note."""
    out = {}
    for name, pr in sorted(run.probes.items()):
        for k, col in enumerate(pr.columns):
            if k == 0 or not col.startswith("eta"):
                continue
            t, eta = pr.t, pr.data[:, k]
            ok = np.isfinite(eta)
            if ok.sum() < 3:
                if notes is not None:
                    notes.append(f"gauge {name}/{col}: fewer than 3 finite samples, skipped")
                continue
            out[f"{name}/{col}"] = (name, col, t[ok], eta[ok])
    return out


def _analyse_gauge(probe, column, t, eta, n1, n2, period, n_harmonics, H_ref=None):
    waves, dropped = _arrived(zero_crossing(t, eta, "up"), H_ref)
    n = waves.n_waves
    note = (f"{dropped} zero-crossing wave(s) < {ARRIVAL_FRACTION:g} H before the waves arrived not "
            f"counted") if dropped else ""
    if n == 0:
        return GaugeAnalysis(probe, column, _gauge_x(column), waves, (0, 0), float("nan"), float("nan"),
                             None, None, "no complete wave (fewer than two zero up-crossings)")
    if n >= n2:
        a, b = n1, n2
    else:
        a, b = 1, n
        note = (note + "; " if note else "") + f"only {n} complete waves (< n2 = {n2}): means over waves 1..{n}"
    H = float(np.mean(waves.heights[a - 1:b]))
    T = float(np.mean(waves.periods[a - 1:b]))
    Th = period or T
    harm = None
    t0 = float(waves.crossing_times[a - 1])
    available = int(np.floor((t[-1] - t0) / Th * (1 + 1e-9)))
    n_per = min(b - a + 1, available)
    if n_per >= 1:
        try:
            harm = harmonic_amplitudes(t, eta, Th, n_harmonics=n_harmonics, t_start=t0, n_periods=n_per)
        except ValueError as exc:
            note = (note + "; " if note else "") + f"no harmonic analysis: {exc}"
    return GaugeAnalysis(probe, column, _gauge_x(column), waves, (a, b), H, T, harm, Th if harm else None,
                         note)


def _check_options(n1, n2, period, height, hm0, cot_alpha, rc, lead, tm, wave_lag, reflection_gauges,
                   reflection_depth):
    """Refuse options out of their range, each in one line naming it."""
    if not 1 <= n1 <= n2:
        raise RunAnalysisError(f"waves: need 1 <= n1 <= n2, got n1 = {n1}, n2 = {n2}")
    for label, v in (("period", period), ("height", height), ("hm0", hm0), ("cot_alpha", cot_alpha)):
        if v is not None and not v > 0:
            raise RunAnalysisError(f"{label} must be > 0, got {v}")
    if rc is not None and rc < 0:
        raise RunAnalysisError(f"rc (crest freeboard) must be >= 0 m for EurOtop, got {rc}")
    if not 0.0 <= lead < 1.0:
        raise RunAnalysisError(f"lead must be in [0, 1) periods, got {lead}")
    for label, v in (("tm", tm),):
        if v is not None and not v > 0:
            raise RunAnalysisError(f"{label} must be > 0, got {v}")
    if wave_lag is not None and not (math.isfinite(wave_lag) and wave_lag >= 0):
        raise RunAnalysisError(f"wave_lag must be >= 0 s, got {wave_lag}")
    if reflection_gauges is not None and len(reflection_gauges) != 3:
        raise RunAnalysisError(f"reflection_gauges: give three gauge columns (seaward first), got "
                               f"{len(reflection_gauges)}: {', '.join(map(str, reflection_gauges))}")
    if reflection_depth is not None and not (math.isfinite(reflection_depth) and reflection_depth > 0):
        raise RunAnalysisError(f"reflection_depth must be > 0 m, got {reflection_depth}")


def analyse_run(path, n1: int = 2, n2: int = 6, period: float | None = None, height: float | None = None,
                wave_times=None, hm0: float | None = None, cot_alpha: float | None = None,
                rc: float | None = None, lead: float = 0.25, threshold: float | None = None,
                n_harmonics: int = 4, g: float = G, verbose: bool = False, tm: float | None = None,
                toe_gauge: str | None = None, wave_lag: float | None = None,
                irregular: bool | None = None, reflection_gauges=None,
                reflection_depth: float | None = None) -> RunAnalysis:
    """Analyse the gauges, overtopping and wall-force probes of a run file (see the module doc).

    Parameters
    ----------
    path : the run's HDF5 file.
    n1, n2 : first and last wave (1-based, inclusive) of the statistics (the paper: 2 and 6).
    period : wave period T (s); height : reference wave height H (m) of μ = Q/(H√(gH)).
    wave_times : explicit wave boundaries (s), N + 1 increasing times for N waves, instead of
        t_first + (j - lead) T.
    hm0, cot_alpha, rc : EurOtop inputs: spectral height at the toe Hm0 (m, default H), cotangent
        of the seaward slope (-), crest freeboard Rc (m).
    lead : how far (in periods, -) the first wave starts before the first overtopping event.
    threshold : cumulative volume (m³/m) that marks the first overtopping event (the record stays above
        it from then on); default FIRST_EVENT_PARTICLES dx^dim.  Given, it is also the volume above
        which a wave of an irregular sea counts as overtopping (default there dx^dim / 2).
    n_harmonics : number of harmonics of the gauge analysis (fundamental included).
    verbose : print the report.
    tm : EurOtop's spectral period Tm-1,0 at the toe (s); default the toe gauge's.
    toe_gauge : the gauge column ("eta_x9.5" or "probe/eta_x9.5") whose zero down-crossings bound the
        waves of the irregular overtopping statistics and whose spectrum gives Hm0 and Tm-1,0;
        default the gauge nearest to the overtopping section on its seaward side.
    wave_lag : shift (s) of the toe gauge's down-crossings; default the quiet lag (the shift in
        [0, mean period) that puts the boundaries where least water crosses).
    irregular : force (True) or skip (False) the irregular-wave analysis; default: done when the run's
        wavemaker is irregular or ``hm0``/``tm``/``reflection_gauges`` is given.
    reflection_gauges : three gauge columns ("eta_x3.4" or "probe/eta_x3.4"), x from the names, for the
        Mansard-Funke separation of the incident and reflected sea (Kr; the incident Hm0 and Tm-1,0 are
        EurOtop's inputs unless ``hm0``/``tm`` are given).
    reflection_depth : still-water depth at those gauges (m); default the flume scene's at their middle.
    """
    n1, n2 = int(n1), int(n2)
    _check_options(n1, n2, period, height, hm0, cot_alpha, rc, lead, tm, wave_lag, reflection_gauges,
                   reflection_depth)
    run = read_run(path)
    notes = []
    inputs = {}
    status = str(run.attrs.get("status", "unknown"))
    if status != "completed":
        notes.append(f"run status is {status!r}: the record may be incomplete")

    sources = _wave_sources(run)
    T, T_src = (float(period), "option") if period is not None else _find_key(sources, _PERIOD_KEYS)
    H, H_src = (float(height), "option") if height is not None else _find_key(sources, _HEIGHT_KEYS)

    # ---- gauges ----------------------------------------------------------------------------------
    gauges = []
    records = gauge_records(run, notes)
    for name, col, t, eta in records.values():
        try:
            gauges.append(_analyse_gauge(name, col, t, eta, n1, n2, T, n_harmonics, H))
        except ValueError as exc:
            notes.append(f"gauge {name}/{col}: {exc}")
    first_gauge = next((gg for gg in gauges if gg.waves.n_waves > 0), None)
    if T is None and first_gauge is not None:
        T, T_src = first_gauge.mean_period, f"mean zero-crossing period of {first_gauge.probe}/{first_gauge.column}"
    if H is None and first_gauge is not None:
        H, H_src = first_gauge.mean_height, f"mean zero-crossing height of {first_gauge.probe}/{first_gauge.column}"
    inputs["T"] = (T, T_src)
    inputs["H"] = (H, H_src)

    # ---- irregular waves: spectra at the gauges ------------------------------------------------------
    wm_irregular = _irregular_wavemaker(run.experiment)
    do_irregular = irregular if irregular is not None else (wm_irregular is not None or hm0 is not None
                                                            or tm is not None or reflection_gauges is not None)
    spectra = []
    if do_irregular:
        if toe_gauge is not None and _find_record(records, toe_gauge) is None:
            raise RunAnalysisError(f"toe gauge {toe_gauge!r} is not a gauge column of the file (gauges: "
                                   f"{', '.join(records) or 'none'})")
        for key, (name, col, t, eta) in records.items():
            spectra.append(_gauge_spectrum(name, col, t, eta))
    reflection = None
    if reflection_gauges is not None:
        reflection = _reflection(records, reflection_gauges, reflection_depth, run, g)

    # ---- overtopping -----------------------------------------------------------------------------
    meta_sources = [(f"/meta/{k}", v) for k, v in sorted(run.meta.items())]
    cot, cot_src = (float(cot_alpha), "option") if cot_alpha is not None else _find_key(meta_sources, _COT_KEYS)
    Hm0, Hm0_src = (float(hm0), "option") if hm0 is not None else (H, "H (regular waves)" if H else None)
    dx = float(run.attrs.get("dx", float("nan")))
    dim = int(run.attrs.get("dim", 2))
    swl = run.attrs.get("still_water_level")
    overtopping = []
    wt_user = None
    if wave_times is not None:
        wt_user = np.asarray(wave_times, float)
        if wt_user.ndim != 1 or wt_user.size < 2 or np.any(np.diff(wt_user) <= 0):
            raise RunAnalysisError("wave_times must be >= 2 strictly increasing times (s)")
    irregular_ov = []
    for name, pr in sorted(run.probes.items()):
        if pr.type != "overtopping" and "cumulative_volume" not in pr.columns:
            continue
        toe = irr_H = irr_T = None
        Hm0_r, Hm0_r_src, euro_T = Hm0, Hm0_src, None  # the regular section's EurOtop inputs
        if do_irregular:
            toe = _toe_record(records, spectra, pr, toe_gauge)
            spec = next((sp for sp in spectra if toe is not None and f"{sp.probe}/{sp.column}" == toe), None)
            hs, hs_src, ts, ts_src = _toe_waves(hm0, tm, spec, wm_irregular, reflection)
            irr_H, irr_T = (hs, hs_src), (ts, ts_src)
            if wm_irregular is not None or tm is not None:  # the regular section's EurOtop uses them too
                Hm0_r, Hm0_r_src = hs, hs_src
                euro_T = irr_T if ts is not None else None
        ov = _analyse_overtopping(pr, n1, n2, T, H, wt_user, lead, threshold, dx, dim, g, Hm0_r, Hm0_r_src, cot,
                                  cot_src, rc, swl, meta_sources, run.experiment, euro_T=euro_T, status=status,
                                  gauges=gauges)
        overtopping.append(ov)
        if do_irregular:
            irregular_ov.append(_analyse_irregular_overtopping(
                pr, records, toe, wave_lag, ov.t_first, threshold, dx, dim, g, irr_H, irr_T, cot, cot_src, rc,
                swl, meta_sources, run.experiment, wm_irregular))
    if cot is not None:
        inputs["cot_alpha"] = (cot, cot_src)
    if Hm0 is not None:
        inputs["Hm0"] = (Hm0, Hm0_src)
    if tm is not None:
        inputs["Tm10"] = (float(tm), "option")

    # ---- wall forces, fronts, energy ---------------------------------------------------------------
    walls = _wall_forces(run)
    fronts, energies = _fronts_and_energies(run, dim, g)
    if not gauges and not overtopping and not walls and not fronts and not energies:
        notes.append("no gauge (eta* columns), overtopping, wall_force, front or energy probe in the file")
    if run.lost:
        notes.append(_lost_note(run, dim, overtopping))
    result = RunAnalysis(str(run.path), status, float(run.attrs.get("time", float("nan"))), n1, n2, inputs,
                         gauges, overtopping, walls, notes, bool(do_irregular), spectra, irregular_ov, reflection,
                         fronts, energies)
    if verbose:
        print(result.report())
    return result


def _first_threshold(threshold, dx, dim):
    """The volume (m^3/m in 2D) that marks the first overtopping event, and how it was chosen."""
    if threshold is not None:
        return float(threshold), "given"
    if not (math.isfinite(dx) and dx > 0):
        raise RunAnalysisError("the run file has no particle spacing (attribute dx) to size the first "
                               "overtopping event: give --threshold (m^3/m)")
    return FIRST_EVENT_PARTICLES * dx**dim, f"{FIRST_EVENT_PARTICLES} particle volumes, {FIRST_EVENT_PARTICLES} dx^{dim}"


def _record_end(t, status):
    """'the record ends at t = 16 s' and, for a run that did not complete, its status."""
    return f"the record ends at t = {t[-1]:.4g} s" + (f" (run status {status})" if status != "completed" else "")


def _regular_wave_times(pr, t, t_first, T, lead, n1, n2, wt_user, status, notes):
    """(wave_times, how) of the regular statistics: the given times, or t_first + (j - lead) T over the
    whole waves the record holds; (None, '') without a period or without overtopping.  Refuses waves
    n1..n2 that the record does not hold whole."""
    if wt_user is not None:
        n_waves = wt_user.size - 1
        if n2 > n_waves:
            raise RunAnalysisError(f"overtopping probe {pr.name}: --wave-times give {n_waves} waves, fewer than "
                                   f"n2 = {n2}: lower --n2 or give more times")
        a, b = float(wt_user[n1 - 1]), float(wt_user[n2])
        if a < t[0] or b > t[-1]:
            raise RunAnalysisError(f"overtopping probe {pr.name}: waves {n1}..{n2} span t = {a:.4g}..{b:.4g} s, "
                                   f"outside the record {t[0]:.4g}..{t[-1]:.4g} s: check --wave-times or --n1/--n2")
        return wt_user, "given wave times"
    if t_first is None or not T:
        return None, ""
    t0 = t_first - lead * T
    if t0 < t[0]:
        notes.append(f"the first wave would start at t = {t0:.4g} s, before the record: started at {t[0]:.4g} s")
        t0 = float(t[0])
    n_avail = int(np.floor((t[-1] - t0) / T * (1 + 1e-9)))
    how = f"t_first + (j - {lead:g}) T, T = {T:.4g} s"
    if n_avail < n2:
        held = f"{n_avail} whole waves" if n_avail else "no whole wave"
        raise RunAnalysisError(
            f"overtopping probe {pr.name}: the record holds {held} of T = {T:.4g} s after the first overtopping "
            f"(t = {t_first:.4g} s; {_record_end(t, status)}), fewer than n2 = {n2}: lower --n2 or run longer")
    return t0 + T * np.arange(n_avail + 1), how


def _wall_forces(run: RunFile) -> list[WallForceSummary]:
    """The peak and mean normal force and the largest moment of each wall_force probe."""
    walls = []
    for name, pr in sorted(run.probes.items()):
        if pr.type != "wall_force" or pr.data.shape[0] == 0:
            continue
        fn = pr.column("normal_force")
        m = pr.column("moment")
        i = int(np.nanargmax(fn))
        j = int(np.nanargmax(np.abs(m)))
        walls.append(WallForceSummary(name, float(fn[i]), float(pr.t[i]), float(m[j]), float(np.nanmean(fn))))
    return walls


def _lost_note(run: RunFile, dim: int, overtopping) -> str:
    """The volume of the fluid particles removed during the run, beside the overtopped volume."""
    unit = "m^3/m" if dim == 2 else "m^3"
    line = (f"{run.lost} fluid particles were removed during the run (stability.lost_particles: "
            f"remove; the `lost` table): {run.lost_volume:.4g} {unit} of water")
    if overtopping:
        line += f", against {overtopping[0].total_volume:.4g} {unit} overtopped at {overtopping[0].probe}"
    return line


def _fronts_and_energies(run: RunFile, dim: int, g: float):
    """The front probes (against the dam-break data where the scene is a dam break) and the energy
    probes of the run."""
    fronts, energies = [], []
    driven = bool(run.experiment.get("wavemakers")) or any(
        isinstance(it, dict) and it.get("pump") for it in run.experiment.get("scene") or [])
    for name, pr in sorted(run.probes.items()):
        if pr.data.shape[0] == 0:
            continue
        if pr.type == "front" and "position" in pr.columns:
            fronts.append(analyse_front(name, pr.t, pr.column("position"), run.experiment, g=g))
        elif pr.type == "energy" and {"kinetic", "potential"} <= set(pr.columns):
            e = energy_summary(name, pr.t, pr.column("kinetic"), pr.column("potential"), dim, driven)
            if e is not None:
                energies.append(e)
    return fronts, energies


def _analyse_overtopping(pr, n1, n2, T, H, wt_user, lead, threshold, dx, dim, g, Hm0, Hm0_src, cot,
                         cot_src, rc, swl, meta_sources, experiment, euro_T=None, status="completed", gauges=()):
    t = pr.t
    v = pr.column("cumulative_volume")
    notes = []
    if t.size < 2:
        raise RunAnalysisError(f"overtopping probe {pr.name}: fewer than 2 samples in the file")
    total = _zero_round_off(float(v[-1]), v)
    thr, thr_how = _first_threshold(threshold, dx, dim)
    t_first, excursions = _first_event(t, v, thr)
    if excursions:
        notes.append(f"{excursions} earlier pass(es) of the cumulative volume above {thr:.3g} m^3/m came back "
                     f"below it (water that crossed the section and returned): not the first event")
    wave_times, how = _regular_wave_times(pr, t, t_first, T, lead, n1, n2, wt_user, status, notes)
    stats = window = mu = None
    if t_first is None and wt_user is None:
        counted = _waves_at_structure(pr, gauges, n2, t, status)
        notes.append(f"no overtopping in the whole record (t = {t[0]:.4g}..{t[-1]:.4g} s; {counted}): the "
                     f"cumulative volume never stays above {thr:.3g} m^3/m ({thr_how})")
        Q = 0.0
        mu = 0.0 if H else None
    elif wave_times is None:
        notes.append("no wave period known (give --period): Q over the record from the first event to its end, "
                     "not over whole waves")
        Q = mean_discharge(t, v, t_first, float(t[-1])) if t[-1] > t_first else 0.0
        window = (t_first, float(t[-1]))
    else:
        window = (float(wave_times[n1 - 1]), float(wave_times[n2]))
        Q = _zero_round_off(mean_discharge(t, v, *window), v / (window[1] - window[0]))
        _resolution_note(Q * (window[1] - window[0]), dx, dim, n1, n2, notes)
        if H:
            stats = per_wave_statistics(t, v, wave_times, n1, n2, H, g=g)
            mu = stats.mu
        else:
            notes.append("no wave height known (give --height): mu, sigma not computed")
    ov = OvertoppingAnalysis(pr.name, total, t_first, wave_times, how, stats, float(Q), mu, window, None, None,
                             notes=notes, threshold=thr, threshold_how=thr_how,
                             reference=_reference_of(pr, n1, n2, stats, notes))
    _eurotop_regular(ov, pr, Hm0, Hm0_src, T, cot, cot_src, rc, swl, meta_sources, experiment, euro_T, g)
    return ov


def _waves_at_structure(pr, gauges, n2, t, status):
    """How a record without overtopping is known to span waves 1..n2 at the structure: the gauge nearest
    to the section on its seaward side (else the last gauge) recorded n2 whole waves after their arrival.
    Refuses a record that does not show it: no overtopping then says nothing of waves 1..n2."""
    x_sec, direction = pr.config.get("x"), float(pr.config.get("direction", 1) or 1)
    seaward = [gg for gg in gauges if gg.x is not None and x_sec is not None and direction * (x_sec - gg.x) > 0]
    gauge = (min(seaward, key=lambda gg: direction * (x_sec - gg.x)) if seaward else gauges[-1] if gauges
             else None)
    end = _record_end(t, status)
    if gauge is None:
        raise RunAnalysisError(f"overtopping probe {pr.name}: no overtopping before {end.replace('the record ends at ', '')}"
                               f", and no gauge counts the waves that reached the structure: whether waves 1..{n2} "
                               f"overtop is unknown: add a gauge in front of the structure, or run longer")
    name = f"{gauge.probe}/{gauge.column}"
    if gauge.waves.n_waves < n2:
        held = f"only {gauge.waves.n_waves}" if gauge.waves.n_waves else "no"
        fix = "resume it or run longer" if status != "completed" else "run longer (time.end)"
        raise RunAnalysisError(f"overtopping probe {pr.name}: no overtopping before {end.replace('the record ends at ', '')}"
                               f", but the gauge {name} in front of it recorded {held} whole wave(s), fewer than "
                               f"n2 = {n2}: whether waves 1..{n2} overtop is unknown: {fix}")
    return f"{gauge.waves.n_waves} whole waves at the gauge {name}"


#: a window's overtopped volume below this many particle volumes is said to be coarsely resolved
FEW_PARTICLES = 50


def _resolution_note(volume, dx, dim, n1, n2, notes):
    """A note when waves n1..n2 carried only a few particle volumes: Q then moves by 1/K of itself for
    one particle more or less (K the number of particle volumes)."""
    if not (math.isfinite(dx) and dx > 0) or volume <= 0:
        return
    k = volume / dx**dim
    if k < FEW_PARTICLES:
        notes.append(f"waves {n1}..{n2} carried {k:.3g} particle volumes in all: one particle more or less moves Q "
                     f"by {100 / k:.2g} % (a finer dx resolves it)")


def _zero_round_off(x, v):
    """x, or 0 where it is round-off of the record v (within 1e-9 of its largest magnitude)."""
    scale = float(np.max(np.abs(v))) if np.size(v) else 0.0
    return 0.0 if abs(x) <= 1e-9 * scale else x


def _reference_of(pr, n1, n2, stats, notes):
    """The probe's ``reference`` (the published mu of the configuration) as a dict, with the ratio of
    the run's mu to it; notes when its waves differ from n1..n2."""
    ref = pr.config.get("reference")
    if not isinstance(ref, dict) or not ref.get("mu"):
        return None
    out = dict(ref)
    waves = ref.get("waves")
    if waves and tuple(waves) != (n1, n2):
        notes.append(f"the reference is over waves {waves[0]}..{waves[1]}, these statistics over waves {n1}..{n2}")
    if stats is not None and stats.mu is not None:
        out["ratio"] = stats.mu / float(ref["mu"])
    return out


def _eurotop_regular(ov, pr, Hm0, Hm0_src, T, cot, cot_src, rc, swl, meta_sources, experiment, euro_T, g):
    """EurOtop's smooth-slope mean and design q beside a regular-wave section (indicative)."""
    notes = ov.notes
    cot, cot_src, Rc, Rc_src = _structure_inputs(pr, cot, cot_src, rc, swl, meta_sources, experiment, notes)
    Te, Te_src = euro_T if euro_T is not None else (T, "T")
    missing = [n for n, val in (("Hm0 (--hm0 or --height)", Hm0), ("T (--period)", Te),
                                ("cot alpha (--cot-alpha)", cot), ("Rc (--rc)", Rc)) if val is None]
    if missing:
        notes.append("EurOtop band not computed: missing " + ", ".join(missing))
    elif Rc < 0:
        notes.append(f"EurOtop band not computed: Rc = {Rc:.4g} m < 0")
    else:
        ov.eurotop_mean = eurotop_smooth_slope(Hm0, Te, cot, Rc, coefficients="mean", g=g)
        ov.eurotop_design = eurotop_smooth_slope(Hm0, Te, cot, Rc, coefficients="design", g=g)
        ov.eurotop_inputs = {"Hm0": (Hm0, Hm0_src), "Tm10": (Te, Te_src), "cot_alpha": (cot, cot_src),
                             "Rc": (Rc, Rc_src)}


# --------------------------------------------------------------------------------------------------
# irregular waves
# --------------------------------------------------------------------------------------------------
def _irregular_wavemaker(experiment: dict):
    """The first irregular wavemaker of the stored experiment (its config dict), or None."""
    for wm in experiment.get("wavemakers") or []:
        if isinstance(wm, dict) and (str(wm.get("type", "")).startswith("irregular")
                                     or wm.get("spectrum") or wm.get("signal_file")):
            return wm
    return None


def _find_record(records, name):
    """The key of ``records`` named "probe/column" or "column" (the first such column)."""
    if name in records:
        return name
    return next((k for k in records if k.split("/", 1)[1] == name), None)


def _arrival(t, eta):
    """Start (s) of the waves at a gauge: the first zero up-crossing of a wave at least ARRIVAL_FRACTION of
    the highest (the still water before the waves arrive is left out of the spectrum)."""
    waves, _ = _arrived(zero_crossing(t, eta, "up"), None)
    return float(waves.crossing_times[0]) if waves.n_waves else float(t[0])


def _gauge_spectrum(name, col, t, eta):
    t0 = _arrival(t, eta)
    sel = t >= t0
    note = ""
    params = seg = None
    try:
        spec = wave_spectrum(t[sel], eta[sel])
        params = spectral_parameters(spec)
        seg = spec.segment_duration
    except (ValueError, ImportError) as exc:
        note = f"no spectrum: {exc}"
    return GaugeSpectrum(name, col, _gauge_x(col), t0, float(t[-1]), params, seg, note)


def _toe_record(records, spectra, pr, toe_gauge):
    """The toe gauge of an overtopping probe: the option, else the gauge nearest to the section on its
    seaward side (x parsed from the column name), else the first gauge; None without gauges."""
    if toe_gauge is not None:
        return _find_record(records, toe_gauge)
    x_sec = pr.config.get("x")
    direction = float(pr.config.get("direction", 1) or 1)
    best, best_d = None, math.inf
    for sp in spectra:
        if sp.x is None or x_sec is None or sp.params is None:
            continue
        d = direction * (float(x_sec) - sp.x)
        if 0 < d < best_d:
            best, best_d = f"{sp.probe}/{sp.column}", d
    if best is None and records:
        best = next(iter(records))
    return best


def _reflection(records, names, depth, run, g) -> ReflectionAnalysis:
    """Mansard-Funke separation at three gauge columns of the file (x parsed from their names), from the
    waves' arrival at the first; gauges of different probes are interpolated onto the first one's times."""
    keys = []
    for name in names:
        key = _find_record(records, str(name).strip())
        if key is None:
            raise RunAnalysisError(f"reflection_gauges: {name!r} is not a gauge column of the file (gauges: "
                                   f"{', '.join(records) or 'none'})")
        keys.append(key)
    xs = [_gauge_x(records[k][1]) for k in keys]
    if any(x is None for x in xs):
        raise RunAnalysisError(f"reflection_gauges: no x in the column names {', '.join(keys)} (need eta_x<x>)")
    order = np.argsort(xs)
    keys, xs = [keys[i] for i in order], [float(xs[i]) for i in order]
    if not xs[0] < xs[1] < xs[2]:
        raise RunAnalysisError(f"reflection_gauges: three different positions needed, got x = {xs} m")
    if depth is not None:
        h, h_src = float(depth), "option"
    else:
        prof, swl = _flume_profile(run.experiment), run.attrs.get("still_water_level")
        if prof is None or swl is None:
            raise RunAnalysisError("reflection_gauges: no flume scene in the file to give the depth at the gauges: "
                                   "give it (--reflection-depth, m)")
        x_mid = xs[1]
        h = float(swl) - float(np.interp(x_mid, prof[:, 0], prof[:, 1]))
        h_src = f"flume: still-water level {float(swl):g} m - bed at x = {x_mid:g} m"
        if not h > 0:
            raise RunAnalysisError(f"reflection_gauges: the bed at x = {x_mid:g} m is above the still-water level: "
                                   f"put the gauges in the water")
    t = records[keys[0]][2]
    t0 = max(_arrival(t, records[keys[0]][3]), max(records[k][2][0] for k in keys))
    t1 = min(records[k][2][-1] for k in keys)
    sel = (t >= t0) & (t <= t1)
    out = ReflectionAnalysis(tuple(keys), tuple(xs), h, h_src, float(t0), float(t1))
    etas = [np.interp(t[sel], records[k][2], records[k][3]) for k in keys]
    try:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always", RuntimeWarning)
            mf = reflection_mansard_funke(t[sel], *etas, xs, h, g=g)
    except (ValueError, ImportError) as exc:
        out.notes.append(f"no separation: {exc}")
        return out
    out.notes.extend(str(w.message) for w in caught)
    out.kr, out.hm0_incident, out.hm0_reflected, out.band = mf.kr, mf.hm0_incident, mf.hm0_reflected, mf.band
    out.spectra = mf
    try:
        out.incident = mf.incident
    except ValueError as exc:
        out.notes.append(f"incident spectrum: {exc}")
    return out


def _toe_waves(hm0, tm, spec, wm, reflection=None):
    """(Hm0, source, Tm-1,0, source) for EurOtop: options, else the incident sea of the Mansard-Funke
    triple, else the toe gauge's spectrum, else the irregular wavemaker's target (Tm-1,0 = Tp / 1.1,
    EurOtop's ratio for single-peaked spectra)."""
    H, H_src = (float(hm0), "option") if hm0 is not None else (None, None)
    T, T_src = (float(tm), "option") if tm is not None else (None, None)
    if reflection is not None and reflection.incident is not None:
        where = ", ".join(reflection.gauges)
        if H is None:
            H, H_src = reflection.hm0_incident, f"incident Hm0 of the Mansard-Funke triple {where}"
        if T is None:
            T, T_src = reflection.incident.tm10, f"incident Tm-1,0 of the Mansard-Funke triple {where}"
    if spec is not None and spec.params is not None:
        if H is None:
            H, H_src = spec.params.hm0, f"spectral Hm0 of {spec.probe}/{spec.column}"
        if T is None:
            T, T_src = spec.params.tm10, f"Tm-1,0 of {spec.probe}/{spec.column}"
    if wm is not None:
        if H is None and wm.get("hm0"):
            H, H_src = float(wm["hm0"]), "wavemaker target hm0"
        if T is None and wm.get("tp"):
            T, T_src = float(wm["tp"]) / 1.1, "wavemaker tp / 1.1"
    return H, H_src, T, T_src


def _analyse_irregular_overtopping(pr, records, toe, wave_lag, t_first, threshold, dx, dim, g, Hm0, Tm10, cot,
                                   cot_src, rc, swl, meta_sources, experiment, wm):
    t, v = pr.t, pr.column("cumulative_volume")
    notes = []
    thr = threshold if threshold is not None else (0.5 * dx**dim if math.isfinite(dx) else 0.0)
    out = IrregularOvertoppingAnalysis(pr.name, toe, "", None, None, notes=notes)
    if t.size < 2:
        notes.append("fewer than 2 samples")
        return out
    # wave boundaries: the toe gauge's zero down-crossings (after the waves' arrival), shifted by the lag
    bounds = None
    if toe is not None:
        _, _, tg, eg = records[toe]
        t0 = _arrival(tg, eg)
        sel = tg >= t0
        try:
            down = wave_boundaries(tg[sel], eg[sel], kind="down")
        except ValueError as exc:
            down = np.array([])
            notes.append(f"toe gauge {toe}: {exc}")
        if down.size >= 2:
            tm_mean = float(np.mean(np.diff(down)))
            lag = float(wave_lag) if wave_lag is not None else quiet_lag(t, v, down, tm_mean)
            b = down + lag
            b = b[(b >= t[0]) & (b <= t[-1])]
            if b.size >= 2:
                bounds = b
                out.lag = lag
                out.boundaries = (f"zero down-crossings of {toe} + {lag:.3g} s"
                                  + (" (the quiet lag)" if wave_lag is None else ""))
        if bounds is None:
            notes.append(f"toe gauge {toe}: fewer than 2 wave boundaries inside the overtopping record")
    if bounds is None:
        Tm = Tm10[0] / 1.1 if Tm10[0] else None
        if Tm is None or t_first is None:
            notes.append("no wave boundaries: no toe gauge, and no Tm-1,0 (--tm) or no overtopping")
            return out
        t0 = max(float(t[0]), t_first - 0.25 * Tm)
        n = int(np.floor((t[-1] - t0) / Tm))
        if n < 1:
            notes.append("the record after the first overtopping is shorter than one wave")
            return out
        bounds = t0 + Tm * np.arange(n + 1)
        out.boundaries = f"incoming wave count: t_first - Tm/4 + j Tm, Tm = Tm-1,0 / 1.1 = {Tm:.4g} s"
    out.stats = st = irregular_overtopping(t, v, bounds, thr)
    # EurOtop beside it
    cot, cot_src, Rc, Rc_src = _structure_inputs(pr, cot, cot_src, rc, swl, meta_sources, experiment, notes)
    out.inputs = {"Hm0": Hm0, "Tm10": Tm10, "cot_alpha": (cot, cot_src), "Rc": (Rc, Rc_src)}
    missing = [n for n, val in (("Hm0 (--hm0)", Hm0[0]), ("Tm-1,0 (--tm)", Tm10[0]), ("cot alpha (--cot-alpha)", cot),
                                ("Rc (--rc)", Rc)) if val is None]
    if missing:
        notes.append("EurOtop not computed: missing " + ", ".join(missing))
    elif Rc < 0:
        notes.append(f"EurOtop not computed: Rc = {Rc:.4g} m < 0")
    else:
        H, T = Hm0[0], Tm10[0]
        out.eurotop_mean = eurotop_smooth_slope(H, T, cot, Rc, coefficients="mean", g=g)
        out.eurotop_design = eurotop_smooth_slope(H, T, cot, Rc, coefficients="design", g=g)
        out.eurotop_band = eurotop_smooth_slope_band(H, T, cot, Rc, g=g)
        out.eurotop_volumes = eurotop_overtopping_volumes(out.eurotop_mean, H, T, cot, Rc, st.n_waves,
                                                          mean_period=st.mean_period, g=g)
    if Hm0[1] and Hm0[1].startswith("spectral"):
        notes.append("Hm0 at the toe is the gauge's total (incident + reflected) spectral height; EurOtop wants "
                     "the incident one (give three gauges seaward of the toe: --reflection-gauges A,B,C)")
    return out


def _structure_inputs(pr, cot, cot_src, rc, swl, meta_sources, experiment, notes):
    """(cot alpha, its source, Rc, its source) of the structure in front of an overtopping probe: options,
    then /meta, then the probe's y_min (Rc), then the flume scene (see the module doc)."""
    Rc, Rc_src = (float(rc), "option") if rc is not None else _find_key(meta_sources, _RC_KEYS)
    if Rc is None:
        y_min = pr.config.get("y_min")
        if y_min is not None and swl is not None:
            Rc, Rc_src = float(y_min) - float(swl), f"probe y_min {y_min:g} m - still-water level {float(swl):g} m"
    x_sec = pr.config.get("x")
    face = _structure_from_scene(experiment, float(x_sec)) if x_sec is not None else None
    if face is not None:
        face_cot, crest, label = face
        if Rc is None and swl is not None:
            Rc, Rc_src = crest - float(swl), f"{label}: bed {crest:.4g} m - still-water level {float(swl):g} m"
        if cot is None:
            if face_cot is None:
                notes.append(f"the face in front of x = {x_sec:g} m is vertical ({label}): the smooth-slope "
                             f"EurOtop formula does not apply")
            else:
                cot, cot_src = face_cot, label
    return cot, cot_src, Rc, Rc_src


# --------------------------------------------------------------------------------------------------
def _f(v, fmt=".4g"):
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "--"
    return format(v, fmt)


def _vol(x):
    """A volume or discharge for the report: 0 printed as 0."""
    return "0" if x == 0 else f"{x:.4g}"


def _report_overtopping(r: RunAnalysis, ov: OvertoppingAnalysis) -> list[str]:
    out = ["", f"overtopping {ov.probe}: total volume {_vol(ov.total_volume)} m^3/m"
           + (f", first event at t = {ov.t_first:.4g} s (the volume stays above {ov.threshold:.3g} m^3/m, "
              f"{ov.threshold_how})" if ov.t_first is not None else "")]
    if ov.window is not None:
        if ov.wave_times is not None:
            out.append(f"  waves {r.n1}..{r.n2}: t = {ov.window[0]:.4g}..{ov.window[1]:.4g} s ({ov.boundaries})")
        else:
            out.append(f"  t = {ov.window[0]:.4g}..{ov.window[1]:.4g} s: the first event to the record's end")
    out.append(f"  Q = {_vol(ov.Q)} m^3/s/m = {_vol(ov.Q * 1e3)} l/s/m")
    if ov.stats is not None:
        st = ov.stats
        out.append(f"  mu = Q/(H sqrt(gH)) = {_vol(st.mu)}, sigma = {st.sigma:.4g}, sigma/mu = "
                   + (f"{st.cv * 100:.3g} %" if math.isfinite(st.cv) else "--"))
        out.append("  per wave V_i = [" + ", ".join(_vol(x) for x in st.volumes) + "] m^3/m, mu_i = ["
                   + ", ".join(_vol(x) for x in st.mu_i) + "]")
    ref = ov.reference
    if ref is not None:
        line = f"  reference mu = {ref['mu']:.4g}"
        if ref.get("sigma") is not None:
            line += f", sigma = {ref['sigma']:.4g}"
        if ref.get("waves"):
            line += f" (waves {ref['waves'][0]}..{ref['waves'][1]})"
        line += f": {ref.get('source', 'the experiment')}"
        if ref.get("ratio") is not None:
            line += f"; mu / reference = {ref['ratio']:.3g}"
        out.append(line)
    if ov.eurotop_mean is not None:
        ins = ", ".join(f"{k} = {v[0]:.4g}" for k, v in ov.eurotop_inputs.items())
        out.append(f"  EurOtop 2018 smooth slope (indicative; irregular-wave formula): mean "
                   f"{ov.eurotop_mean * 1e3:.4g} l/s/m, design {ov.eurotop_design * 1e3:.4g} l/s/m ({ins})")
        if ov.Q > 0 and ov.eurotop_mean > 0:
            out.append(f"  simulated / EurOtop mean = {ov.Q / ov.eurotop_mean:.3g}")
    for n in ov.notes:
        out.append(f"  note: {n}")
    return out


def _report(r: RunAnalysis) -> str:
    out = [f"run {r.path}: status {r.status}, t = {_f(r.time)} s; waves n1..n2 = {r.n1}..{r.n2}"]
    for key, (val, src) in r.inputs.items():
        unit = {"T": "s", "H": "m", "Hm0": "m", "Tm10": "s", "cot_alpha": ""}.get(key, "")
        out.append(f"  {key} = {_f(val)} {unit}".rstrip() + (f"  ({src})" if src else "  (unknown)"))
    if r.gauges:
        out.append("")
        out.append("gauges (zero up-crossing; harmonic amplitudes a1..an in m)")
        for gg in r.gauges:
            head = f"  {gg.probe}/{gg.column}"
            if gg.waves.n_waves == 0:
                out.append(f"{head}: {gg.note}")
                continue
            line = (f"{head}: {gg.waves.n_waves} waves; waves {gg.used[0]}..{gg.used[1]}: "
                    f"H = {gg.mean_height:.4g} m, T = {gg.mean_period:.4g} s")
            if gg.harmonics is not None:
                amps = ", ".join(f"{a:.4g}" for a in gg.harmonics.amplitudes)
                line += f"; a = [{amps}] over {gg.harmonics.n_periods} x {gg.harmonic_period:.4g} s"
            out.append(line)
            out.append("      H_i = [" + ", ".join(f"{h:.3g}" for h in gg.waves.heights) + "] m")
            out.append("      T_i = [" + ", ".join(f"{p:.3g}" for p in gg.waves.periods) + "] s")
            if gg.note:
                out.append(f"      note: {gg.note}")
    for ov in r.overtopping:
        out.extend(_report_overtopping(r, ov))
    if r.spectra:
        out.append("")
        segs = sorted({sp.segment_duration for sp in r.spectra if sp.segment_duration})
        seg = (f"Hann-windowed segments of {', '.join(f'{x:.4g}' for x in segs)} s, resolution "
               f"{', '.join(f'{1 / x:.3g}' for x in segs)} Hz") if segs else "no segments"
        out.append(f"spectra (Welch, {seg}; from each gauge's first wave >= {ARRIVAL_FRACTION:g} of its highest)")
        for sp in r.spectra:
            head = f"  {sp.probe}/{sp.column}"
            p = sp.params
            if p is None:
                out.append(f"{head}: {sp.note}")
                continue
            out.append(f"{head}: Hm0 = {p.hm0:.4g} m, Tp = {p.tp:.4g} s, Tm-1,0 = {p.tm10:.4g} s, Tm01 = "
                       f"{p.tm01:.4g} s, Tm02 = {p.tm02:.4g} s  (t = {sp.t_start:.4g}..{sp.t_end:.4g} s)")
    rf = r.reflection
    if rf is not None:
        out.append("")
        where = ", ".join(f"{k} (x = {x:g} m)" for k, x in zip(rf.gauges, rf.positions))
        out.append(f"incident / reflected (Mansard-Funke, h = {rf.depth:.4g} m from {rf.depth_source}; t = "
                   f"{rf.t_start:.4g}..{rf.t_end:.4g} s): {where}")
        if rf.kr is not None:
            line = (f"  Kr = {rf.kr:.3g}, Hm0 incident = {rf.hm0_incident:.4g} m, reflected = {rf.hm0_reflected:.4g} m"
                    f" (band {rf.band[0]:.3g}..{rf.band[1]:.3g} Hz)")
            if rf.incident is not None:
                line += f"; incident Tp = {rf.incident.tp:.4g} s, Tm-1,0 = {rf.incident.tm10:.4g} s"
            out.append(line)
        for n in rf.notes:
            out.append(f"  note: {n}")
    for io in r.irregular_overtopping:
        out.append("")
        st = io.stats
        if st is None:
            out.append(f"irregular overtopping {io.probe}: not computed")
        else:
            out.append(f"irregular overtopping {io.probe}: {st.n_waves} waves, t = {st.wave_times[0]:.4g}.."
                       f"{st.wave_times[-1]:.4g} s ({io.boundaries}); a wave overtops above {st.threshold:.3g} m^3/m")
            out.append(f"  simulated: q = {st.q * 1e3:.4g} l/s/m, N_ow = {st.n_overtopping}, Pov = {st.pov:.3g}, "
                       f"Vmax = {st.vmax * 1e3:.4g} l/m" + (f", mean V = {st.mean_volume * 1e3:.4g} l/m"
                                                             if st.n_overtopping else ""))
            if st.n_overtopping:
                out.append("  largest V_i = [" + ", ".join(f"{x * 1e3:.4g}" for x in st.exceedance[:10]) + "] l/m")
        if io.eurotop_mean is not None:
            ins = ", ".join(f"{k} = {v[0]:.4g}" + (f" ({v[1]})" if v[1] else "") for k, v in io.inputs.items())
            lo, hi = io.eurotop_band
            out.append(f"  EurOtop 2018 smooth slope ({ins}):")
            ev = io.eurotop_volumes
            line = (f"    q mean {io.eurotop_mean * 1e3:.4g} l/s/m (5-95 %: {lo * 1e3:.4g}..{hi * 1e3:.4g}), design "
                    f"{io.eurotop_design * 1e3:.4g} l/s/m; Ru2% = {ev.ru2:.4g} m, Pov = {ev.pov:.3g}, "
                    f"Vmax = {ev.vmax * 1e3:.4g} l/m (Weibull a = {ev.a * 1e3:.4g} l/m, b = {ev.b:.3g}, "
                    f"N_w = {ev.n_waves:.0f})")
            out.append(line)
            if st is not None:
                ratios = []
                for label, sim, eu in (("q", st.q, io.eurotop_mean), ("Pov", st.pov, ev.pov),
                                       ("Vmax", st.vmax, ev.vmax)):
                    if eu and math.isfinite(eu) and eu > 0:
                        ratios.append(f"{label} {sim / eu:.3g}")
                if ratios:
                    out.append("  simulated / EurOtop mean: " + ", ".join(ratios))
        for n in io.notes:
            out.append(f"  note: {n}")
    if r.wall_forces:
        out.append("")
        for w in r.wall_forces:
            out.append(f"wall force {w.probe}: peak {w.peak_normal_force:.4g} N/m at t = {w.peak_time:.4g} s, "
                       f"mean {w.mean_normal_force:.4g} N/m, largest moment {w.peak_moment:.4g} N m/m")
    for fr in r.fronts:
        out.extend(_report_front(fr))
    for e in r.energies:
        out.append("")
        out.append(f"energy {e.probe} ({e.unit}, t = {e.t[0]:.4g}..{e.t[-1]:.4g} s): kinetic peak {e.peak_kinetic:.4g} "
                   f"at t = {e.peak_time:.4g} s, {e.kinetic[-1]:.4g} at the end; potential released "
                   f"{e.released:.4g}; total at the end - at the start = {e.change:.4g}"
                   + (" (the wavemakers' and pumps' work included)" if e.driven else
                      f" ({e.change / e.released * 100:.3g} % of the potential released)" if e.released > 0 else ""))
        for n in e.notes:
            out.append(f"  note: {n}")
    for n in r.notes:
        out.append(f"note: {n}")
    return "\n".join(out)


def _report_front(fr: FrontAnalysis) -> list[str]:
    out = [""]
    if fr.t.size == 0:
        return out + [f"front {fr.probe}: no finite sample"]
    col = fr.column
    head = f"front {fr.probe}: x = {fr.position[0]:.4g} m at t = {fr.t[0]:.4g} s, {fr.position[-1]:.4g} m at t = {fr.t[-1]:.4g} s"
    if col is not None:
        head += (f"; dam break L = {col.width:.4g} m, H = {col.height:.4g} m ({col.source}): Z = (x - x_wall)/L = "
                 f"{fr.Z[-1]:.4g} at T = t sqrt(2g/L) = {fr.T[-1]:.4g}")
    out.append(head)
    for c in fr.comparisons:
        out.append(f"  against {c.label}: Z / Z_ref - 1 RMS {c.rms * 100:.3g} %, largest {c.max_abs * 100:.3g} % "
                   f"({c.T.size} data times, T = {c.T[0]:.3g}..{c.T[-1]:.3g})")
    for n in fr.notes:
        out.append(f"  note: {n}")
    return out
