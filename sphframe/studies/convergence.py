"""Grid Convergence Index: discretisation uncertainty from three (or more) resolutions.

The procedure of Celik, Ghia, Roache, Freitas, Coleman & Raad (2008), "Procedure for estimation
and reporting of uncertainty due to discretization in CFD applications", J. Fluids Eng. 130,
078001 -- the procedure ASME V&V 20 uses.  Pure Python + numpy; no simulation is run here.

Notation (Celik et al. 2008, eqs. 1-6).  Levels are sorted by representative cell size,
h1 < h2 < h3 (1 = finest); for SPH, h is the particle spacing dx (or, for meshes, (V/N)^(1/dim)).
phi_k is the value of the metric at level k, in the metric's own unit.

* refinement ratios        r21 = h2/h1,  r32 = h3/h2 (unequal ratios allowed; Celik: r > 1.3)
* differences              eps21 = phi2 - phi1,  eps32 = phi3 - phi2,  s = sign(eps32/eps21)
* apparent order p         p = |ln|eps32/eps21| + q(p)| / ln r21,
                           q(p) = ln((r21^p - s)/(r32^p - s))       (eqs. 3a-3c; q = 0 if r21 = r32)
* Richardson extrapolation phi_ext21 = (r21^p phi1 - phi2)/(r21^p - 1)     [unit of phi]
* relative errors          e_a21 = |(phi1 - phi2)/phi1|,  e_ext21 = |(phi_ext21 - phi1)/phi_ext21|
* fine-grid GCI            GCI_fine21 = fs e_a21/(r21^p - 1)  (relative, dimensionless; fs = 1.25)
* band                     GCI_fine21 |phi1| = fs |eps21|/(r21^p - 1)    [unit of phi]
* coarse pair              GCI32 = fs e_a32/(r32^p - 1),  e_a32 = |(phi2 - phi3)/phi2|
* asymptotic-range check   GCI32/(r21^p GCI21) ~ 1 (Roache's check).  Caution: with p fitted from
                           these same three levels it equals |phi1/phi2| identically (eq. 3), so
                           it is ~1 whenever e_a21 is small and is no independent test; whether p
                           settles over successive triples (``convergence_table``) is one.

Classification by the convergence ratio R = eps21/eps32:

* ``monotone``: R > 0 and an order p > 0 fits the three values.  With equal ratios this is exactly
  0 < R < 1; with unequal ratios a positive root exists iff 1/R > ln r32/ln r21 (the left-hand
  side of eq. 3 grows strictly with p from that value), so R alone is not the test there.
* ``oscillatory``: R < 0.
* ``divergent``: R > 0 but no positive order fits (R >= 1 for equal ratios).
* ``converged``: phi1 = phi2 = phi3 (to round-off, |eps| <= 1e-12 max|phi|): uncertainty 0.
* ``indeterminate``: exactly one of eps21, eps32 is zero: the apparent order is undefined.

For every kind but ``monotone`` and ``converged`` no Richardson value is reported (p = phi_ext =
NaN) and the band is HALF THE RANGE of the three values, (max - min)/2, around phi1 -- the
oscillatory-convergence uncertainty U = (S_U - S_L)/2 of Stern et al. (2001), J. Fluids Eng. 123,
793.
"""
from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

KINDS = ("monotone", "oscillatory", "divergent", "converged", "indeterminate")
_ZERO = 1e-12     # |eps| <= _ZERO * max|phi| counts as no change (round-off)
_TOL_P = 1e-10    # tolerance on the apparent order
_MAX_ITER = 500


@dataclass
class GCIResult:
    """GCI of three levels.  h and phi are sorted fine -> coarse; ``order`` maps them back to the
    caller's positions (h[k] was input number order[k]).  Relative quantities (e_a21, e_ext21,
    gci_fine, gci_coarse) are fractions (0.022 = 2.2 %); phi_ext and band are in phi's unit.
    NaN marks a quantity that does not apply (see ``note``)."""

    h: tuple
    phi: tuple
    r21: float
    r32: float
    p: float
    phi_ext: float
    e_a21: float
    e_ext21: float
    gci_fine: float
    band: float
    gci_coarse: float
    asymptotic_ratio: float
    kind: str
    note: str
    R: float = math.nan
    fs: float = 1.25
    order: tuple = ()

    def to_dict(self) -> dict:
        """JSON-friendly: tuples -> lists, NaN/inf -> None."""
        return _jsonable(asdict(self))


@dataclass
class ConvergenceTable:
    """GCI of the three finest levels (``finest``) and of every consecutive triple, fine -> coarse
    (``triples[0]`` is ``finest``), so a user sees whether p settles."""

    h: tuple
    phi: tuple
    finest: GCIResult
    triples: list = field(default_factory=list)

    def to_dict(self) -> dict:
        return {"h": list(self.h), "phi": _jsonable(list(self.phi)),
                "finest": self.finest.to_dict(), "triples": [t.to_dict() for t in self.triples]}


@dataclass
class Recommendation:
    """The coarsest adequate level.  ``index``: position in the caller's input; ``rank``: 0 =
    finest.  ``deviation`` = |value - reference|/|reference| (fraction); walls in seconds;
    ``saving_fraction`` = 1 - wall/finest_wall, ``saving_s`` = finest_wall - wall,
    ``speedup`` = finest_wall/wall."""

    index: int
    rank: int
    h: float
    value: float
    reference: float
    deviation: float
    wall: float
    finest_wall: float
    saving_fraction: float
    saving_s: float
    speedup: float
    note: str

    def to_dict(self) -> dict:
        return _jsonable(asdict(self))


def _jsonable(obj):
    if isinstance(obj, dict):
        return {k: _jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_jsonable(v) for v in obj]
    if isinstance(obj, (float, np.floating)):
        return float(obj) if math.isfinite(obj) else None
    if isinstance(obj, np.integer):
        return int(obj)
    return obj


# ----------------------------------------------------------------------------- input checks

def _levels(h, phi, exactly=None, name="phi"):
    """Validate and sort by h.  Returns (h sorted, phi sorted, original indices)."""
    h = np.asarray(h, dtype=float).ravel()
    phi = np.asarray(phi, dtype=float).ravel()
    if h.size != phi.size:
        raise ValueError(f"h has {h.size} levels but {name} has {phi.size}")
    if exactly is not None and h.size != exactly:
        more = " (use convergence_table for more)" if h.size > exactly else ""
        raise ValueError(f"the GCI needs exactly {exactly} levels, got {h.size}{more}")
    if h.size < 3:
        raise ValueError(f"a convergence study needs at least 3 levels, got {h.size}")
    bad = [i for i in range(h.size) if not (math.isfinite(h[i]) and h[i] > 0)]
    if bad:
        raise ValueError(f"cell sizes must be positive and finite: h = {h[bad].tolist()} "
                         f"(levels {bad})")
    bad = [i for i in range(phi.size) if not math.isfinite(phi[i])]
    if bad:
        where = ", ".join(f"level {i} (h = {h[i]:g}): {phi[i]}" for i in bad)
        raise ValueError(f"{name} is not finite at {where}; the run at that resolution failed "
                         f"or blew up -- rerun it or leave that level out")
    order = np.argsort(h, kind="stable")
    hs = h[order]
    same = np.nonzero(np.diff(hs) <= 1e-9 * hs[1:])[0]
    if same.size:
        i = same[0]
        raise ValueError(f"repeated cell size h = {hs[i]:g} (levels {order[i]} and "
                         f"{order[i + 1]}): each level needs a distinct resolution")
    return hs, phi[order], order


# ----------------------------------------------------------------------------- apparent order

def _residual(p, r21, r32, ratio):
    """ln of r21^p (r32^p - 1)/(r21^p - 1) minus ln(eps32/eps21): strictly increasing in p > 0."""
    a, b = math.log(r21), math.log(r32)
    return p * a + math.log(math.expm1(p * b) / math.expm1(p * a)) - math.log(ratio)


def _fixed_point(r21, r32, ratio):
    """Celik's iteration p = |ln ratio + q(p)|/ln r21, q = ln((r21^p - 1)/(r32^p - 1)) (s = +1),
    from the q = 0 guess.  Returns p, or None if it does not converge to a root."""
    a = math.log(r21)
    p = math.log(ratio) / a
    p = p if p > 0 else 1.0
    for _ in range(_MAX_ITER):
        try:
            q = math.log(math.expm1(p * a) / math.expm1(p * math.log(r32)))
        except (ValueError, ZeroDivisionError, OverflowError):
            return None
        new = abs(math.log(ratio) + q) / a
        if abs(new - p) <= _TOL_P * max(1.0, p):
            ok = new > 0 and abs(_residual(new, r21, r32, ratio)) < 1e-8
            return new if ok else None
        p = new
    return None


def _bisect(r21, r32, ratio):
    """The root of _residual on p > 0 by bracketing and bisection (the residual is monotone)."""
    lo, hi = 0.0, 1.0
    while _residual(hi, r21, r32, ratio) < 0:
        lo, hi = hi, 2 * hi
        if hi > 1e4:
            return None
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if _residual(mid, r21, r32, ratio) < 0:
            lo = mid
        else:
            hi = mid
        if hi - lo <= 0.01 * _TOL_P * max(1.0, hi):
            break
    return 0.5 * (lo + hi)


def apparent_order(r21, r32, ratio):
    """Apparent order p > 0 for a same-sign sequence, ratio = eps32/eps21 > 0; None if no
    positive order fits.  Equal ratios: p = ln(ratio)/ln r21 (closed form, q = 0); otherwise
    Celik's fixed-point iteration, with bisection as the fallback when it does not converge."""
    if abs(r21 - r32) <= 1e-12 * r21:
        return math.log(ratio) / math.log(r21) if ratio > 1 else None
    if ratio <= math.log(r32) / math.log(r21):
        return None
    p = _fixed_point(r21, r32, ratio)
    return p if p is not None else _bisect(r21, r32, ratio)


# ----------------------------------------------------------------------------- GCI

def gci_three_levels(h, phi, fs: float = 1.25) -> GCIResult:
    """GCI of three levels (any order; sorted by h here).  h: representative cell sizes (any
    length unit, only ratios matter); phi: the metric at each level (any unit); fs: safety factor
    (1.25 for three levels).  Formulas and the classification: see the module docstring."""
    if not (math.isfinite(fs) and fs > 0):
        raise ValueError(f"the safety factor fs must be positive, got {fs}")
    hs, ph, order = _levels(h, phi, exactly=3)
    (h1, h2, h3), (f1, f2, f3) = hs.tolist(), ph.tolist()
    r21, r32 = h2 / h1, h3 / h2
    eps21, eps32 = f2 - f1, f3 - f2
    zero = _ZERO * max(abs(f1), abs(f2), abs(f3))
    z21, z32 = abs(eps21) <= zero, abs(eps32) <= zero
    base = dict(h=tuple(hs.tolist()), phi=tuple(ph.tolist()), r21=r21, r32=r32, fs=fs,
                order=tuple(int(i) for i in order), e_a21=_rel(eps21, f1))
    if z21 and z32:
        return GCIResult(p=math.nan, phi_ext=f1, e_ext21=0.0, gci_fine=0.0, band=0.0,
                         gci_coarse=0.0, asymptotic_ratio=math.nan, kind="converged", R=math.nan,
                         note="the three values are identical (to round-off): no discretisation "
                              "uncertainty is detectable at these resolutions", **base)
    if z21 or z32:
        pair = "phi1 == phi2" if z21 else "phi2 == phi3"
        return _range_result(base, "indeterminate", math.nan,
                             f"{pair} (to round-off) while the other pair differs: the apparent "
                             "order is undefined and no Richardson value is reported")
    R = eps21 / eps32
    if R < 0:
        return _range_result(base, "oscillatory", R,
                             f"oscillatory convergence (R = eps21/eps32 = {R:.3g} < 0): "
                             "Richardson extrapolation does not apply")
    p = apparent_order(r21, r32, 1.0 / R)
    if p is None:
        return _range_result(base, "divergent", R,
                             f"divergent (R = eps21/eps32 = {R:.3g}): the differences do not "
                             "shrink toward the fine level, no positive order fits")
    return _richardson(base, p, R)


def _rel(diff, ref):
    return abs(diff / ref) if ref != 0 else math.nan


def _range_result(base, kind, R, why):
    f = base["phi"]
    band = 0.5 * (max(f) - min(f))
    note = (f"{why}; the band is half the range of the three values, {band:.4g}, around phi1 "
            "(Stern et al. 2001)")
    return GCIResult(p=math.nan, phi_ext=math.nan, e_ext21=math.nan, gci_fine=_rel(band, f[0]),
                     band=band, gci_coarse=math.nan, asymptotic_ratio=math.nan, kind=kind, R=R,
                     note=_ratio_note(base, note), **base)


def _richardson(base, p, R):
    f1, f2, f3 = base["phi"]
    r21, r32, fs = base["r21"], base["r32"], base["fs"]
    d21, d32 = math.expm1(p * math.log(r21)), math.expm1(p * math.log(r32))   # r^p - 1
    phi_ext = f1 + (f1 - f2) / d21            # = (r21^p phi1 - phi2)/(r21^p - 1)
    band = fs * abs(f1 - f2) / d21
    gci_fine = _rel(band, f1)
    gci_coarse = fs * _rel(f2 - f3, f2) / d32
    ratio = gci_coarse / ((d21 + 1) * gci_fine) if gci_fine > 0 else math.nan
    note = (f"monotone convergence (R = eps21/eps32 = {R:.3g}), apparent order p = {p:.3g}; "
            f"GCI32/(r21^p GCI21) = {ratio:.4g} (= |phi1/phi2| when p is fitted from these three "
            "levels; see convergence_table for whether p settles)")
    if f1 == 0:
        note += "; phi1 = 0, so relative errors are undefined (use the absolute band)"
    return GCIResult(p=p, phi_ext=phi_ext, e_ext21=_rel(phi_ext - f1, phi_ext), gci_fine=gci_fine,
                     band=band, gci_coarse=gci_coarse, asymptotic_ratio=ratio, kind="monotone",
                     R=R, note=_ratio_note(base, note), **base)


def _ratio_note(base, note):
    small = [f"{k} = {base[k]:.3g}" for k in ("r21", "r32") if base[k] < 1.3]
    if small:
        note += f"; refinement ratio {', '.join(small)} is below the 1.3 Celik et al. recommend"
    return note


def convergence_table(h, phi, fs: float = 1.25) -> ConvergenceTable:
    """GCI for N >= 3 levels (any order): the three finest, plus every consecutive triple
    fine -> coarse (levels 1-2-3, 2-3-4, ...)."""
    hs, ph, _ = _levels(h, phi)
    triples = [gci_three_levels(hs[i:i + 3], ph[i:i + 3], fs) for i in range(hs.size - 2)]
    return ConvergenceTable(h=tuple(hs.tolist()), phi=tuple(ph.tolist()), finest=triples[0],
                            triples=triples)


# ----------------------------------------------------------------------------- advice

def recommend_level(h, phi, wall, result, tolerance: float) -> Recommendation:
    """The coarsest level whose value lies within ``tolerance`` (relative, 0.05 = 5 %) of the
    reference, and its wall-time saving against the finest level.  h, phi, wall (seconds): one
    entry per level, any order, may include levels coarser than the GCI triple; ``result``: the
    GCIResult (or ConvergenceTable) of the finest levels.

    Reference: phi_ext for a ``monotone`` result, phi1 for ``converged``.  For ``oscillatory``,
    ``divergent`` and ``indeterminate`` results the sequence is not in the asymptotic range and
    nothing says a coarser level is adequate: the finest is recommended and the note says why.
    If no level (not even the finest) is within tolerance, the finest is returned with a note."""
    result = getattr(result, "finest", result)
    hs, ph, order = _levels(h, phi)
    ws = np.asarray(wall, dtype=float).ravel()
    if ws.size != hs.size or not np.all(np.isfinite(ws) & (ws > 0)):
        raise ValueError(f"wall needs one positive finite time (s) per level, got {wall!r}")
    ws = ws[order]
    if not (math.isclose(hs[0], result.h[0]) and math.isclose(ph[0], result.phi[0])):
        raise ValueError("result does not belong to these levels: its finest level is "
                         f"h = {result.h[0]:g}, phi = {result.phi[0]:g}")
    if not (math.isfinite(tolerance) and tolerance > 0):
        raise ValueError(f"tolerance must be a positive fraction, got {tolerance}")
    if result.kind not in ("monotone", "converged"):
        return _recommend(0, hs, ph, ws, order, ph[0], f"{result.kind} sequence: not in the "
                          "asymptotic range, so no coarser level is recommended; the finest it is")
    ref = result.phi_ext
    dev = np.abs(ph - ref) / abs(ref) if ref != 0 else np.abs(ph - ref)
    ok = np.nonzero(dev <= tolerance)[0]
    if ok.size == 0:
        return _recommend(0, hs, ph, ws, order, ref, f"no level is within {tolerance:.3g} of the "
                          f"extrapolated value {ref:.6g}; even the finest deviates by "
                          f"{dev[0]:.3g}: refine further")
    k = int(ok.max())
    what = "phi_ext" if result.kind == "monotone" else "phi1"
    return _recommend(k, hs, ph, ws, order, ref, f"h = {hs[k]:g} is the coarsest level within "
                      f"{tolerance:.3g} of {what} = {ref:.6g}")


def _recommend(k, hs, ph, ws, order, ref, note):
    dev = abs(ph[k] - ref) / abs(ref) if ref != 0 else abs(ph[k] - ref)
    return Recommendation(index=int(order[k]), rank=k, h=float(hs[k]), value=float(ph[k]),
                          reference=float(ref), deviation=float(dev), wall=float(ws[k]),
                          finest_wall=float(ws[0]), saving_fraction=float(1 - ws[k] / ws[0]),
                          saving_s=float(ws[0] - ws[k]), speedup=float(ws[0] / ws[k]), note=note)


# ----------------------------------------------------------------------------- chart

def convergence_chart(path, h, phi, wall, result, metric_name: str, unit: str = ""):
    """PNG with two panels: left, the metric against h (log x) with phi_ext as a horizontal line
    and the band around phi1 shaded (the GCI band for a monotone sequence, the half-range band
    otherwise); right, wall time (s) per level (log-log).  Returns the path."""
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError as exc:
        raise RuntimeError("the convergence chart needs matplotlib: pip install sphframe[plot]") \
            from exc
    result = getattr(result, "finest", result)
    hs, ph, order = _levels(h, phi)
    ws = np.asarray(wall, dtype=float).ravel()[order]
    fig, (ax, axw) = plt.subplots(1, 2, figsize=(10, 4.2))
    _metric_panel(ax, hs, ph, result, metric_name, unit)
    axw.loglog(hs, ws, "s-", color="C2")
    _h_ticks(axw, hs)
    axw.set_ylabel("wall time (s)")
    axw.set_title("cost per level", fontsize=10)
    axw.grid(alpha=0.3, which="both")
    p = f"p = {result.p:.2f}" if math.isfinite(result.p) else "p undefined"
    fig.suptitle(f"{metric_name}: {result.kind} convergence, {p}", fontsize=11)
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    plt.close(fig)
    return Path(path)


def _metric_panel(ax, hs, ph, result, metric_name, unit):
    u = f" ({unit})" if unit else ""
    f1 = result.phi[0]
    label = (f"GCI band (fs = {result.fs:g}): {f1:.4g} +- {result.band:.2g}"
             if result.kind == "monotone" else
             f"{result.kind}: half the range of the 3 finest, {f1:.4g} +- {result.band:.2g}")
    ax.axhspan(f1 - result.band, f1 + result.band, color="C1", alpha=0.25, label=label)
    if result.kind == "monotone":
        ax.axhline(result.phi_ext, color="k", ls="--", lw=1,
                   label=f"Richardson extrapolation {result.phi_ext:.5g}")
    ax.plot(hs, ph, "o-", color="C0", label=metric_name)
    ax.set_xscale("log")
    _h_ticks(ax, hs)
    ax.set_ylabel(f"{metric_name}{u}")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8)


def _h_ticks(ax, hs):
    """One labelled tick per level (log axes otherwise crowd their minor labels)."""
    ax.set_xticks(hs, [f"{x:g}" for x in hs])
    ax.minorticks_off()
    ax.set_xlabel("particle spacing dx (m)")
