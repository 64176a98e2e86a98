"""Figures of a run's analysis (``sphframe analyse RUN --plot``): PNG files, matplotlib's Agg backend.

:func:`plot_analysis` writes, for the :class:`~sphframe.analysis.run.RunAnalysis` of a run file:

* ``<stem>_overtopping_<probe>.png`` per overtopping section: the cumulative overtopped volume with the
  wave windows shaded (waves n1..n2 darker) and the first event marked; beside it the per-wave volumes
  of every whole wave in the record (waves n1..n2 in colour, their mean and the configuration's
  reference mean where the experiment names one), or, for an irregular sea, the exceedance of the
  per-wave volumes against EurOtop's Weibull distribution (and the cumulative volume against EurOtop's
  mean q with its 5-95 % band);
* ``<stem>_gauges.png``: each gauge's record (its waves' arrival marked) and the spectra of the gauges
  (Welch, from the waves' arrival), the target spectrum of an irregular wavemaker beside them;
* ``<stem>_reflection.png``: the Mansard-Funke incident and reflected spectra (with the target);
* ``<stem>_front.png``: a dam break's surge front Z = x/L against T = t sqrt(2g/L), with Koshizuka &
  Oka's and Martin & Moyce's data;
* ``<stem>_energy.png``: the fluid's kinetic energy and the change of its potential and total energy
  from the start (J/m in 2D).

The panels are functions of a matplotlib ``Axes`` (``cumulative_panel``, ``per_wave_panel``,
``exceedance_panel``, ``reflection_panel``, ``front_panel``, ...) so that the validation scripts draw the
same pictures.  matplotlib (the ``plot`` extra: ``pip install sphframe[plot]``) is imported only here.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from sphframe.analysis.front import FRONT_REFERENCES
from sphframe.analysis.reference import reference_data

__all__ = ["PlotError", "pyplot", "plot_analysis", "cumulative_panel", "per_wave_panel", "exceedance_panel",
           "gauge_panel", "spectra_panel", "reflection_panel", "front_panel", "energy_panel", "target_of"]


class PlotError(ValueError):
    """The figures cannot be written; the message says why."""


def pyplot():
    """matplotlib.pyplot on the Agg backend; a missing matplotlib is a PlotError naming the fix."""
    try:
        import matplotlib
    except ImportError:
        raise PlotError("--plot needs matplotlib: pip install sphframe[plot]") from None
    matplotlib.use("Agg", force=True)
    import matplotlib.pyplot as plt

    return plt


def _save(fig, out: Path, dpi) -> Path:
    try:
        out.parent.mkdir(parents=True, exist_ok=True)
        fig.savefig(out, dpi=dpi)
    except OSError as exc:
        raise PlotError(f"cannot write {out}: {exc.strerror or exc}") from None
    finally:
        import matplotlib.pyplot as plt

        plt.close(fig)
    return out


# ---- overtopping --------------------------------------------------------------------------------
MAX_SHADED = 60  # the most wave windows shaded one by one in the cumulative volume


def cumulative_panel(ax, t, volume, wave_times=None, n1=None, n2=None, t_first=None, threshold=None,
                     eurotop=None, title=None):
    """The cumulative overtopped volume (l/m) over t (s); every other wave window shaded (up to
    MAX_SHADED waves; waves n1..n2 in blue, numbered), the first event and its threshold marked; ``eurotop`` = (q, (q5, q95), t0, t1)
    draws EurOtop's mean q (m^3/s/m) and band as volumes from t0."""
    ax.plot(t, np.asarray(volume) * 1e3, "k-", lw=1.0, label="overtopped volume")
    if wave_times is not None:
        w = np.asarray(wave_times)
        every = w.size <= MAX_SHADED + 1  # a long irregular record: the windows would be a grey blur
        for j, (a, b) in enumerate(zip(w[:-1], w[1:]), start=1):
            used = n1 is not None and n1 <= j <= n2
            if used or (every and j % 2):
                ax.axvspan(a, b, color="tab:blue" if used else "0.85", alpha=0.25 if used else 0.5, lw=0)
            if used:
                ax.text(0.5 * (a + b), 0.98, str(j), transform=ax.get_xaxis_transform(), ha="center", va="top",
                        fontsize=7, color="tab:blue")
    if t_first is not None:
        ax.axvline(t_first, color="tab:red", lw=0.8, ls=":", label=f"first event, t = {t_first:.3g} s")
    if threshold is not None:
        ax.axhline(threshold * 1e3, color="tab:red", lw=0.6, ls="--", label=f"threshold {threshold * 1e3:.3g} l/m")
    if eurotop is not None:
        q, band, t0, t1 = eurotop
        ax.plot([t0, t1], [0, q * (t1 - t0) * 1e3], "r--", label="EurOtop mean q")
        if band is not None:
            lo, hi = band
            ax.fill_between([t0, t1], [0, lo * (t1 - t0) * 1e3], [0, hi * (t1 - t0) * 1e3], color="r", alpha=0.15,
                            label="EurOtop 5-95 %")
    ax.set(xlabel="t (s)", ylabel="overtopped volume (l/m)")
    if title:
        ax.set_title(title, fontsize=9)
    ax.legend(fontsize=7, loc="upper left")
    ax.grid(alpha=0.3)


def per_wave_panel(ax, wave_times, volumes, n1, n2, reference_volume=None, reference_label=None):
    """Bars of the volume (l/m) of every wave (1-based), waves n1..n2 in colour with their mean;
    ``reference_volume`` (m^3/m per wave) drawn as a line."""
    v = np.asarray(volumes) * 1e3
    j = np.arange(1, v.size + 1)
    used = (j >= n1) & (j <= n2)
    ax.bar(j[~used], v[~used], color="0.75", label="other waves")
    ax.bar(j[used], v[used], color="tab:blue", label=f"waves {n1}..{n2}")
    if used.any():
        ax.hlines(v[used].mean(), n1 - 0.4, n2 + 0.4, colors="tab:blue", linestyles="--",
                  label=f"mean {v[used].mean():.3g} l/m")
    if reference_volume is not None:
        ax.hlines(reference_volume * 1e3, n1 - 0.4, n2 + 0.4, colors="k", linestyles="-",
                  label=reference_label or "reference")
    ax.set(xlabel="wave", ylabel="volume per wave (l/m)")
    ax.set_xticks(j)
    ax.legend(fontsize=7, loc="best")
    ax.grid(alpha=0.3, axis="y")


def exceedance_panel(ax, io):
    """The per-wave volumes of an irregular sea (``IrregularOvertoppingAnalysis``) by probability of
    exceedance, against EurOtop's Weibull distribution."""
    st, ev = io.stats, io.eurotop_volumes
    v = st.exceedance
    if v.size:
        p = np.arange(1, v.size + 1) / (v.size + 1)
        ax.semilogy(p, v * 1e3, "ko", ms=4, label=f"run (N_ow = {st.n_overtopping} of {st.n_waves})")
    title = f"Pov = {st.pov:.2f}, Vmax = {st.vmax * 1e3:.3g} l/m"
    if ev is not None and ev.a > 0:
        pp = np.linspace(0.005, 0.995, 200)
        ax.semilogy(pp, ev.a * (-np.log(pp)) ** (1 / ev.b) * 1e3, "r-", label=f"EurOtop Weibull (b = {ev.b:.2f})")
        title += f" (EurOtop {ev.pov:.2f}, {ev.vmax * 1e3:.3g})"
    ax.set(xlabel="probability of exceedance (-)", ylabel="volume per wave (l/m)")
    ax.set_title(title, fontsize=9)
    if ax.get_legend_handles_labels()[0]:
        ax.legend(fontsize=7)
    ax.grid(alpha=0.3, which="both")


def _overtopping_figure(plt, r, ov, io, pr):
    t, v = pr.t, pr.column("cumulative_volume")
    fig, ax = plt.subplots(1, 2, figsize=(13, 4.2), layout="constrained")
    irregular = io is not None and io.stats is not None
    if irregular:
        st = io.stats
        euro = ((io.eurotop_mean, io.eurotop_band, st.wave_times[0], st.wave_times[-1])
                if io.eurotop_mean is not None else None)
        cumulative_panel(ax[0], t, v, st.wave_times, None, None, ov.t_first, None, euro,
                         f"{pr.name}: q = {st.q * 1e3:.3g} l/s/m over {st.n_waves} waves ({io.boundaries})")
        exceedance_panel(ax[1], io)
        return fig
    title = f"{pr.name}: total {ov.total_volume * 1e3:.3g} l/m"
    if ov.stats is not None:
        title += f"; waves {r.n1}..{r.n2}: Q = {ov.Q * 1e3:.3g} l/s/m, mu = {ov.stats.mu:.3g}"
    cumulative_panel(ax[0], t, v, ov.wave_times, r.n1, r.n2, ov.t_first, ov.threshold, None, title)
    if ov.wave_times is None:
        ax[1].text(0.5, 0.5, "no wave windows:\n" + "\n".join(ov.notes[:2]), ha="center", va="center",
                   transform=ax[1].transAxes, fontsize=8, wrap=True)
        ax[1].set_axis_off()
        return fig
    from sphframe.analysis.overtopping import _volumes_between

    w = ov.wave_times
    vols = _volumes_between(t, v, w)
    ref_v = ref_label = None
    if ov.reference is not None and ov.stats is not None and ov.stats.mu:
        scale = ov.stats.Q / ov.stats.mu  # H sqrt(gH)
        ref_v = ov.reference["mu"] * scale * float(np.mean(ov.stats.durations))
        ref_label = f"reference mu {ov.reference['mu']:.3g}: {ov.reference.get('source', '')}"
    per_wave_panel(ax[1], w, vols, r.n1, r.n2, ref_v, ref_label)
    ax[1].set_title(f"per-wave volumes ({ov.boundaries})", fontsize=9)
    return fig


# ---- gauges and spectra -------------------------------------------------------------------------
def target_of(experiment: dict):
    """(S(f), label) of the first irregular wavemaker's target spectrum, or None."""
    from sphframe.analysis.spectra import target_spectrum

    for wm in experiment.get("wavemakers") or []:
        if isinstance(wm, dict) and wm.get("spectrum") and wm.get("hm0") and wm.get("tp"):
            try:
                S = target_spectrum(wm["spectrum"], float(wm["hm0"]), float(wm["tp"]), float(wm.get("gamma", 3.3)))
            except ValueError:
                return None
            return S, f"target {wm['spectrum']} (Hm0 {wm['hm0']:g} m, Tp {wm['tp']:g} s)", float(wm["tp"])
    return None


def gauge_panel(ax, t, eta, label, arrival=None):
    """A gauge's elevation (m) over t (s), its waves' arrival marked."""
    ax.plot(t, eta, "k-", lw=0.8)
    if arrival is not None:
        ax.axvline(arrival, color="tab:blue", lw=0.8, ls=":")
    ax.set_ylabel(f"{label} (m)", fontsize=8)
    ax.grid(alpha=0.3)


def spectra_panel(ax, spectra, target=None):
    """Spectra [(label, f, S)] (m^2/Hz) of the gauges, and a ``target_of`` target."""
    fmax = 0.0
    for label, f, S in spectra:
        ax.plot(f, S, lw=1.0, label=label)
        if S.size and S.max() > 0:
            fmax = max(fmax, float(f[S >= 1e-3 * S.max()].max()))
    if target is not None:
        S_t, label, tp = target
        f = np.linspace(0.0, max(fmax, 3.0 / tp), 400)
        ax.plot(f, S_t(f), "r--", lw=1.0, label=label)
    if fmax > 0:
        ax.set_xlim(0.0, fmax * 1.05)
    ax.set(xlabel="f (Hz)", ylabel="S (m²/Hz)")
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3)


def _gauges_figure(plt, r, records, experiment):
    from sphframe.analysis.run import _arrival
    from sphframe.analysis.spectra import wave_spectrum

    n = len(records)
    fig = plt.figure(figsize=(13, 1.6 * n + 1.2), layout="constrained")
    grid = fig.add_gridspec(n, 2, width_ratios=(2.2, 1.0))
    spectra, first = [], None
    for k, (key, (_, col, t, eta)) in enumerate(records.items()):
        ax = fig.add_subplot(grid[k, 0], sharex=first)
        first = first or ax
        t0 = _arrival(t, eta)
        gauge_panel(ax, t, eta, col, t0)
        if k < n - 1:
            ax.tick_params(labelbottom=False)
        sel = t >= t0
        try:
            est = wave_spectrum(t[sel], eta[sel])
            spectra.append((col, est.f, est.S))
        except (ValueError, ImportError):
            pass  # too short a record after the waves' arrival for a spectrum
    ax.set_xlabel("t (s)")
    ax = fig.add_subplot(grid[:, 1])
    spectra_panel(ax, spectra, target_of(experiment))
    ax.set_title("spectra from the waves' arrival (Welch)", fontsize=9)
    return fig


def reflection_panel(ax, rf, target=None):
    """The incident and reflected spectra of a ``ReflectionAnalysis`` (Mansard-Funke), with a target."""
    mf = rf.spectra
    ax.plot(mf.f, mf.S_incident, "k-", label=f"incident (Hm0 {rf.hm0_incident:.3g} m)")
    ax.plot(mf.f, mf.S_reflected, "b-", label=f"reflected (Kr {rf.kr:.2f})")
    xmax = 3.0 / mf.tp if mf.tp and np.isfinite(mf.tp) else None
    if target is not None:
        S_t, label, tp = target
        ax.plot(mf.f, S_t(mf.f), "r--", label=label)
        xmax = 3.0 / tp
    if xmax:
        ax.set_xlim(0.0, xmax)
    where = ", ".join(f"{x:g}" for x in rf.positions)
    ax.set(xlabel="f (Hz)", ylabel="S (m²/Hz)")
    ax.set_title(f"sea at the gauges x = {where} m (Mansard-Funke)", fontsize=9)
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3)


# ---- dam break ----------------------------------------------------------------------------------
def front_panel(ax, curves, references=True):
    """Dam-break fronts [(label, T, Z)] with Koshizuka & Oka's and Martin & Moyce's data."""
    for label, T, Z in curves:
        ax.plot(T, Z, lw=1.5, label=label)
    if references:
        for (label, fname, keep), mk in zip(FRONT_REFERENCES, ("ks", "ko", "k^")):
            ref = reference_data(fname)
            sel = np.ones(ref["T"].size, bool) if keep is None else np.isclose(ref[keep[0]], keep[1])
            ax.plot(ref["T"][sel], ref["Z"][sel], mk, ms=5, mfc="k" if keep is None else "none", label=label)
    ax.set_xlim(0, 3.3)
    ax.set_ylim(0.8, 4.2)
    ax.set(xlabel="T = t sqrt(2g/L)", ylabel="Z = x_front / L")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)


def energy_panel(ax, e):
    """The kinetic energy and the change of the potential and total energy from the start (J/m in 2D)."""
    ep, total = e.potential - e.potential[0], e.kinetic + e.potential - (e.kinetic[0] + e.potential[0])
    ax.plot(e.t, e.kinetic, "tab:red", lw=1.0, label="kinetic")
    ax.plot(e.t, ep, "tab:blue", lw=1.0, label="potential - at the start")
    ax.plot(e.t, total, "k-", lw=1.2, label="total - at the start")
    ax.axhline(0.0, color="0.5", lw=0.5)
    ax.set(xlabel="t (s)", ylabel=f"energy ({e.unit})")
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3)


# ---- all figures of a run -----------------------------------------------------------------------
def plot_analysis(result, out_dir=None, dpi: int = 110) -> list[Path]:
    """Write the figures of ``result`` (a RunAnalysis) as PNG into ``out_dir`` (default the run file's
    folder), named after the run file; returns their paths (see the module doc)."""
    from sphframe.analysis.run import gauge_records, read_run

    plt = pyplot()
    path = Path(result.path)
    out_dir = Path(out_dir) if out_dir is not None else path.parent
    stem = path.stem
    run = read_run(path)
    written = []
    irregular = {io.probe: io for io in result.irregular_overtopping}
    for ov in result.overtopping:
        fig = _overtopping_figure(plt, result, ov, irregular.get(ov.probe), run.probes[ov.probe])
        written.append(_save(fig, out_dir / f"{stem}_overtopping_{ov.probe}.png", dpi))
    records = gauge_records(run)
    if records:
        written.append(_save(_gauges_figure(plt, result, records, run.experiment), out_dir / f"{stem}_gauges.png",
                             dpi))
    rf = result.reflection
    if rf is not None and rf.spectra is not None:
        fig, ax = plt.subplots(figsize=(7, 4.5), layout="constrained")
        reflection_panel(ax, rf, target_of(run.experiment))
        written.append(_save(fig, out_dir / f"{stem}_reflection.png", dpi))
    for fr in result.fronts:
        if fr.column is None or fr.t.size < 2:
            continue
        fig, ax = plt.subplots(figsize=(6.5, 4.5), layout="constrained")
        front_panel(ax, [(f"{stem} (L/dx = {fr.column.width / float(run.attrs.get('dx', np.nan)):.3g})",
                          fr.T, fr.Z)], references=bool(fr.comparisons))
        written.append(_save(fig, out_dir / f"{stem}_front.png", dpi))
    for e in result.energies:
        fig, ax = plt.subplots(figsize=(7, 3.2), layout="constrained")
        energy_panel(ax, e)
        ax.set_title(f"{e.probe}: kinetic peak {e.peak_kinetic:.3g} {e.unit} at t = {e.peak_time:.3g} s", fontsize=9)
        written.append(_save(fig, out_dir / f"{stem}_{e.probe}.png", dpi))
    return written
