"""Metrics: named numbers computed from a finished run file, the columns of a sweep's results table.

Each is a :class:`sphframe.interfaces.Metric` registered like every other plugin, so a third-party
package adds its own the same way.  ``compute(run)`` gets a :class:`sphframe.analysis.run.RunFile`;
a metric the run does not allow raises :class:`MetricUnavailable` with the reason (the sweep records
NaN and the reason, never a crash).  Every metric takes ``name`` (its column) and ``relative_to``
(report |value / relative_to - 1| instead).
"""
from __future__ import annotations

from typing import Literal

import numpy as np
from pydantic import Field, create_model

from sphframe.analysis.reference import reference_data
from sphframe.interfaces import Metric, MetricConfig, MetricUnavailable
from sphframe.registry import hookimpl

def _variant(base, config_base, type_name, doc, unit="-", **attrs):
    """A metric class deriving from ``base``, named ``type_name``, whose Config is ``config_base``
    with ``type`` fixed to the name (for families of metrics that differ in one attribute)."""
    config = create_model(f"{type_name}_config", __base__=config_base,
                          type=(Literal[type_name], type_name))  # type: ignore[valid-type]
    return type(type_name, (base,), {"__doc__": doc, "__module__": __name__, "type_name": type_name,
                                     "Config": config, "unit": unit, **attrs})


def _attr(run, key):
    value = run.attrs.get(key)
    if value is None:
        raise MetricUnavailable(f"the run file has no `{key}` attribute (written by an older sphframe?)")
    return float(value)


def _probe(run, name, kind=None):
    """The probe called ``name``, or the only probe of type ``kind`` when no name is given."""
    if name is not None:
        if name not in run.probes:
            raise MetricUnavailable(f"no probe {name!r} in the run (probes: {sorted(run.probes)})")
        return run.probes[name]
    found = [p for p in run.probes.values() if p.type == kind]
    if len(found) != 1:
        raise MetricUnavailable(f"{len(found)} probes of type {kind!r} in the run: give `probe:`")
    return found[0]


# ---- run bookkeeping -------------------------------------------------------------------------------
class WallTimeConfig(MetricConfig):
    type: Literal["wall_time"] = "wall_time"
    exclude_first_step: bool = Field(True, description="leave out the first step, which holds the one-off "
                                     "compilation of a new plugin combination (its time is the metric "
                                     "compile_time); false: the whole run")


class WallTime(Metric):
    """Wall-clock time of the run without its first step (s): the first step holds the one-off
    compilation of the loop (the metric compile_time), which would otherwise make the first run of a
    plugin combination look slow; ``exclude_first_step: false`` counts the whole run."""

    type_name = "wall_time"
    Config = WallTimeConfig
    unit = "s"

    def compute(self, run):
        wall = _attr(run, "wall_time")
        return wall - _attr(run, "first_step_wall") if self.config.exclude_first_step else wall


class CompileTimeConfig(MetricConfig):
    type: Literal["compile_time"] = "compile_time"


class CompileTime(Metric):
    """Wall-clock time of the run's first step (s): the compilation of its loop (seconds to a minute
    for a new plugin combination, little when numba's cache holds it) and one step."""

    type_name = "compile_time"
    Config = CompileTimeConfig
    unit = "s"

    def compute(self, run):
        return _attr(run, "first_step_wall")


class LostConfig(MetricConfig):
    type: Literal["n_lost"] = "n_lost"


class Lost(Metric):
    """Fluid particles removed during the run (stability.lost_particles: remove) (-)."""

    type_name = "n_lost"
    Config = LostConfig

    def compute(self, run):
        return float(run.lost)


class StepsConfig(MetricConfig):
    type: Literal["steps"] = "steps"


class Steps(Metric):
    """Time steps the run took (-)."""

    type_name = "steps"
    Config = StepsConfig

    def compute(self, run):
        return _attr(run, "steps")


# ---- overtopping (sphframe analyse) --------------------------------------------------------------
class _OvertoppingConfig(MetricConfig):
    probe: str | None = Field(None, description="overtopping probe; default the only one of the run")
    n1: int = Field(2, ge=1, description="first wave of the statistics (1-based) (-)")
    n2: int = Field(6, ge=1, description="last wave of the statistics (inclusive) (-)")
    period: float | None = Field(None, gt=0.0, description="wave period T (s); default from the run")
    height: float | None = Field(None, gt=0.0, description="reference wave height H of mu (m); default "
                                 "from the run")


class _Overtopping(Metric):
    """Base of the overtopping metrics: ``sphframe analyse``'s statistics over waves n1..n2; the
    value is the ``attribute`` of its OvertoppingStatistics."""

    attribute = "mu"

    def compute(self, run):
        return getattr(self.statistics(run).stats, self.attribute)

    def statistics(self, run):
        from sphframe.analysis.run import RunAnalysisError, analyse_run

        c = self.config
        key = ("analyse", c.n1, c.n2, c.period, c.height)
        if key not in run.memo:
            try:
                run.memo[key] = analyse_run(run.path, n1=c.n1, n2=c.n2, period=c.period, height=c.height)
            except RunAnalysisError as exc:
                run.memo[key] = exc
        result = run.memo[key]
        if isinstance(result, Exception):
            raise MetricUnavailable(str(result))
        name = _probe(run, c.probe, "overtopping").name
        ov = next(o for o in result.overtopping if o.probe == name)
        if ov.stats is None:
            raise MetricUnavailable(f"{name}: no per-wave statistics ({'; '.join(ov.notes) or 'no waves'})")
        return ov


Mu = _variant(_Overtopping, _OvertoppingConfig, "mu", "Dimensionless mean overtopping mu = Q / (H sqrt(g H)) "
               "over waves n1..n2 (-).", attribute="mu")
Q = _variant(_Overtopping, _OvertoppingConfig, "q", "Mean overtopping discharge Q over waves n1..n2 (m^3/s per m).",
             unit="m^3/s/m", attribute="Q")
Sigma = _variant(_Overtopping, _OvertoppingConfig, "sigma", "Standard deviation of the per-wave mu_i over waves "
                 "n1..n2 (-).", attribute="sigma")
SigmaOverMu = _variant(_Overtopping, _OvertoppingConfig, "sigma_over_mu", "Coefficient of variation sigma / mu "
                       "of the per-wave overtopping (-).", attribute="cv")


class MeanDischargeConfig(MetricConfig):
    type: Literal["q_window"] = "q_window"
    probe: str | None = Field(None, description="overtopping probe; default the only one of the run")
    t_start: float = Field(ge=0.0, description="start of the window (s): after the first waves have reached "
                           "the structure")
    t_end: float | None = Field(None, gt=0.0, description="end of the window (s); default the record's end")


class MeanDischarge(Metric):
    """Mean overtopping discharge q = [V(t_end) - V(t_start)] / (t_end - t_start) over a time window, from
    the overtopping probe's cumulative volume: the q of an irregular sea, whose waves n1..n2 the regular-wave
    metrics cannot count (m^3/s per m)."""

    type_name = "q_window"
    Config = MeanDischargeConfig
    unit = "m^3/s/m"

    def compute(self, run):
        from sphframe.analysis.overtopping import mean_discharge

        c = self.config
        pr = _probe(run, c.probe, "overtopping")
        t = pr.t
        if t.size < 2:
            raise MetricUnavailable(f"{pr.name}: fewer than 2 samples")
        end = float(t[-1]) if c.t_end is None else c.t_end
        if end > t[-1] + 1e-9 or not end > c.t_start or c.t_start < t[0] - 1e-9:
            raise MetricUnavailable(f"{pr.name}: the window {c.t_start:g}..{end:g} s is not inside the record "
                                    f"({t[0]:g}..{t[-1]:g} s)")
        return mean_discharge(t, pr.column("cumulative_volume"), c.t_start, end)


# ---- probes --------------------------------------------------------------------------------------
class _GaugeColumnConfig(MetricConfig):
    column: str = Field(description="the gauge's column, e.g. eta_x6 (m)")
    probe: str | None = Field(None, description="probe holding the column; default the one that has it")


def _gauge_record(run, c):
    """(probe name, t, eta) of gauge column ``c.column`` (in probe ``c.probe`` or the one that has it),
    its finite samples only."""
    probes = [run.probes[c.probe]] if c.probe in run.probes else [
        p for p in run.probes.values() if c.column in p.columns]
    if not probes or c.column not in probes[0].columns:
        raise MetricUnavailable(f"no gauge column {c.column!r} in the run")
    pr = probes[0]
    eta = pr.column(c.column)
    ok = np.isfinite(eta)
    return pr.name, pr.t[ok], eta[ok]


class GaugeHeightConfig(_GaugeColumnConfig):
    type: Literal["gauge_height"] = "gauge_height"
    n1: int = Field(2, ge=1, description="first wave of the mean (1-based) (-)")
    n2: int = Field(6, ge=1, description="last wave of the mean (inclusive) (-)")


class GaugeHeight(Metric):
    """Mean zero up-crossing wave height at a gauge over waves n1..n2, counted from the wave's
    arrival as ``sphframe analyse`` does (m)."""

    type_name = "gauge_height"
    Config = GaugeHeightConfig
    unit = "m"

    def compute(self, run):
        from sphframe.analysis.run import _analyse_gauge

        c = self.config
        name, t, eta = _gauge_record(run, c)
        try:
            g = _analyse_gauge(name, c.column, t, eta, c.n1, c.n2, None, 1)
        except ValueError as exc:
            raise MetricUnavailable(f"gauge {c.column}: {exc}") from None
        if not np.isfinite(g.mean_height):
            raise MetricUnavailable(f"gauge {c.column}: no complete wave")
        return g.mean_height


class GaugeHarmonicConfig(_GaugeColumnConfig):
    type: Literal["gauge_harmonic"] = "gauge_harmonic"
    period: float | None = Field(None, gt=0.0, description="the wave period fitted (s); default the first "
                                 "wavemaker's period")
    n_periods: int = Field(3, ge=1, description="length of the fitted window in periods (-)")
    t_end: float | None = Field(None, gt=0.0, description="end of the window (s); default the record's end")


class GaugeHarmonic(Metric):
    """Twice the first-harmonic amplitude at a gauge over the last ``n_periods`` wave periods of the
    record (or those ending at ``t_end``), fitted at the period itself (m): a regular wave's steady
    height once its front has passed, where gauge_height's first waves after the arrival are still the
    dispersing front (short waves at far gauges)."""

    type_name = "gauge_harmonic"
    Config = GaugeHarmonicConfig
    unit = "m"

    def compute(self, run):
        from sphframe.analysis.waves import harmonic_amplitudes

        c = self.config
        _, t, eta = _gauge_record(run, c)
        period = c.period
        if period is None:
            makers = run.experiment.get("wavemakers") or [{}]
            period = makers[0].get("period")
            if not period:
                raise MetricUnavailable("the first wavemaker has no period: give `period:` (s)")
        end = c.t_end if c.t_end is not None else float(t[-1])
        start = end - c.n_periods * period
        if start < float(t[0]) or end > float(t[-1]) + 1e-9:
            raise MetricUnavailable(f"gauge {c.column}: the window {start:.4g}-{end:.4g} s is not inside the record "
                                    f"{t[0]:.4g}-{t[-1]:.4g} s")
        # the last sample may sit a hair before the window's end: fit over the samples in [start, end]
        res = harmonic_amplitudes(t, eta, period, 1, t_start=start - 1e-9, n_periods=c.n_periods)
        return 2.0 * float(res.amplitudes[0])


class MaxProbeConfig(MetricConfig):
    type: Literal["max_pressure"] = "max_pressure"
    probe: str = Field(description="probe name")
    column: str = Field("max_pressure", description="the probe's column (Pa for a pressure column)")


class MaxPressure(Metric):
    """Largest value of a probe column over the run, e.g. a wall_force probe's max_pressure (Pa)."""

    type_name = "max_pressure"
    Config = MaxProbeConfig
    unit = "Pa"

    def compute(self, run):
        pr = _probe(run, self.config.probe)
        if self.config.column not in pr.columns:
            raise MetricUnavailable(f"probe {pr.name} has no column {self.config.column!r} "
                                    f"(columns: {pr.columns[1:]})")
        values = pr.column(self.config.column)
        if not np.isfinite(values).any():
            raise MetricUnavailable(f"probe {pr.name}: no finite {self.config.column} sample")
        return float(np.nanmax(values))


class FrontRmsConfig(MetricConfig):
    type: Literal["front_rms"] = "front_rms"
    reference: str = Field("koshizuka_oka_1996_front.csv", description="CSV with columns T = t sqrt(2 g / L) "
                           "and Z = front / L (-): a path or a file of validation/data")
    length: float = Field(0.146, gt=0.0, description="column width L of the dam break (m)")
    probe: str = Field("front", description="the front probe")
    g: float = Field(9.81, gt=0.0, description="gravity for the time scale (m/s^2)")


class FrontRms(Metric):
    """RMS relative error of a dam-break surge front against reference data, at the reference times
    within the record (-)."""

    type_name = "front_rms"
    Config = FrontRmsConfig

    def compute(self, run):
        c = self.config
        pr = _probe(run, c.probe)
        try:
            ref = reference_data(c.reference)
        except (FileNotFoundError, ValueError, IndexError, KeyError) as exc:
            raise MetricUnavailable(f"reference {c.reference!r}: {exc}") from None
        T = pr.t * np.sqrt(2.0 * c.g / c.length)
        inside = ref["T"] <= T[-1] if T.size else np.zeros(0, bool)
        if not inside.any():
            raise MetricUnavailable(f"the record (T <= {T[-1] if T.size else 0:.3g}) holds no reference time")
        z = np.interp(ref["T"][inside], T, pr.data[:, 1] / c.length)
        e = z / ref["Z"][inside] - 1.0
        return float(np.sqrt(np.mean(e**2)))


class HydrostaticConfig(MetricConfig):
    type: Literal["hydrostatic_error"] = "hydrostatic_error"


class HydrostaticError(Metric):
    """L2 relative error of the fluid pressure against rho0 g (surface - y) in the last snapshot,
    over the particles more than one kernel support away from the fluid's edges (-); the surface is
    half a spacing above the highest particle."""

    type_name = "hydrostatic_error"
    Config = HydrostaticConfig

    def compute(self, run):
        from sphframe.run.output import open_run

        with open_run(run.path) as f:
            keys = sorted(f["snapshots"]) if "snapshots" in f else []
            if not keys:
                raise MetricUnavailable("the run wrote no snapshot (output.snapshots: false?)")
            snap = f["snapshots"][keys[-1]]
            pos, p = snap["pos"][...], snap["pressure"][...]
            fluid = f["particles/kind"][...] == 0
        dx, k, rho0 = _attr(run, "dx"), _attr(run, "support"), _attr(run, "rho0")
        g = float(np.linalg.norm(run.experiment.get("gravity", [0.0, -9.81])))
        x, y, p = pos[0, fluid], pos[-1, fluid], p[fluid]
        ok = np.isfinite(x)
        x, y, p = x[ok], y[ok], p[ok]
        surface = y.max() + 0.5 * dx
        inner = (x > x.min() + k) & (x < x.max() - k) & (y > y.min() + k) & (y < surface - k)
        if not inner.any():
            raise MetricUnavailable("no fluid particle lies a kernel support inside the water")
        ref = rho0 * g * (surface - y[inner])
        return float(np.sqrt(np.mean((p[inner] - ref) ** 2) / np.mean(ref**2)))


# ---- stability (sphframe.analysis.outcomes) ----------------------------------------------------------------
class _OutcomeConfig(MetricConfig):
    clump: float = Field(0.5, gt=0.0, description="pairs closer than this many dx are a clump (-)")
    noise: float = Field(1.0e-3, gt=0.0, description="RMS local density scatter over rho0 that is noisy (-)")
    paired: float = Field(0.0, ge=0.0, lt=1.0, description="clumped only when more than this fraction of "
                          "the fluid particles has a neighbour closer than clump dx (-); 0: any pair")


class _Outcome(Metric):
    """Base of the stability metrics: sphframe.analysis.outcomes.classify of the run, shared by them; the
    value is the ``attribute`` of the Classification."""

    attribute = "min_pair"

    def compute(self, run):
        value = getattr(self.classification(run), self.attribute)
        if value != value:
            raise MetricUnavailable("no snapshot with fluid particles (output.snapshots: false?)")
        return value

    def classification(self, run):
        from sphframe.analysis.outcomes import Thresholds, classify

        key = ("outcome", self.config.clump, self.config.noise, self.config.paired)
        if key not in run.memo:
            run.memo[key] = classify(run.path, Thresholds(self.config.clump, self.config.noise, self.config.paired))
        return run.memo[key]


class OutcomeConfig(_OutcomeConfig):
    type: Literal["outcome"] = "outcome"


class Outcome(_Outcome):
    """The run's outcome as its severity: 0 stable, 1 noisy, 2 clumped, 3 lost, 4 penetrated,
    5 blew_up (sphframe.analysis.outcomes; ``classify(path)`` gives every event with its first time) (-)."""

    type_name = "outcome"
    Config = OutcomeConfig

    def compute(self, run):
        from sphframe.analysis.outcomes import SEVERITY

        return float(SEVERITY.index(self.classification(run).outcome))


MinPairDistance = _variant(_Outcome, _OutcomeConfig, "min_pair_distance", "Smallest distance between two fluid "
                           "particles over the snapshots, in units of dx (-).", attribute="min_pair")
DensityNoise = _variant(_Outcome, _OutcomeConfig, "density_noise", "Largest RMS local density scatter (rho_i - "
                        "neighbourhood mean) / rho0 over the snapshots (-).", attribute="max_noise")


METRICS = (WallTime, CompileTime, Lost, Steps, Mu, Q, Sigma, SigmaOverMu, MeanDischarge, GaugeHeight, GaugeHarmonic, MaxPressure, FrontRms,
           HydrostaticError, Outcome, MinPairDistance, DensityNoise)


@hookimpl
def sphframe_register(registry):
    for cls in METRICS:
        registry.register(cls)
