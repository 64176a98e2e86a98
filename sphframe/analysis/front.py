"""The surge front of a dam break against the experiments, and the energy budget of a run.

* :func:`dam_break_column` finds a dam break in a stored experiment: a ``fluid_block`` standing on the
  floor against the left wall of a ``tank`` (the water column L wide, H high).
* :func:`analyse_front` reads a ``front`` probe (leading-edge position, m) and, for a column H = 2 L
  high (the geometry of both data sets), compares Z = (x_front - x_wall) / L at T = t sqrt(2 g / L)
  with Koshizuka & Oka (1996) and Martin & Moyce (1952, n^2 = 2) at the data's times within the record
  (and data fronts short of the tank's far wall): the relative errors Z / Z_ref - 1, their RMS and
  largest magnitude.
* :func:`energy_summary` reads an ``energy`` probe (kinetic and potential energy of the fluid, J/m in
  2D): the peak kinetic energy, and the change of the total from its first sample as a fraction of the
  potential energy released (the first sample's potential minus the record's lowest).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from sphframe.analysis.reference import reference_data

__all__ = ["FRONT_REFERENCES", "DamBreakColumn", "FrontComparison", "FrontAnalysis", "EnergySummary",
           "dam_break_column", "analyse_front", "energy_summary"]

#: (label, file of validation/data, rows to keep: column -> value or None) of the dam-break front data;
#: Martin & Moyce's file holds two column widths a, kept apart
FRONT_REFERENCES = (
    ("Koshizuka & Oka (1996)", "koshizuka_oka_1996_front.csv", None),
    ("Martin & Moyce (1952), a = 28.6 mm", "martin_moyce_1952_n2_2.csv", ("a_m", 0.028575)),
    ("Martin & Moyce (1952), a = 57.2 mm", "martin_moyce_1952_n2_2.csv", ("a_m", 0.05715)),
)
ASPECT = 2.0  # H / L of the data's columns
ASPECT_TOLERANCE = 0.02  # a column within 2 % of it is compared


@dataclass
class DamBreakColumn:
    """The water column of a dam break: width L (m), height H (m), the wall it stands against (m)."""

    width: float
    height: float
    wall: float
    floor: float
    source: str
    end: float = math.inf  # the tank's far wall (m): the front stops there


@dataclass
class FrontComparison:
    label: str
    T: np.ndarray  # the data's times within the record (-)
    Z_ref: np.ndarray
    Z: np.ndarray  # the run's front at those times (-)
    rms: float  # RMS of Z / Z_ref - 1 (-)
    max_abs: float  # largest |Z / Z_ref - 1| (-)


@dataclass
class FrontAnalysis:
    probe: str
    t: np.ndarray  # s
    position: np.ndarray  # m
    column: DamBreakColumn | None
    comparisons: list[FrontComparison] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)
    g: float = 9.81  # gravity of the time scale (m/s^2)

    @property
    def T(self):
        """t sqrt(2 g / L) (-), or None without a dam-break column."""
        return None if self.column is None else self.t * math.sqrt(2.0 * self.g / self.column.width)

    @property
    def Z(self):
        """(x_front - x_wall) / L (-), or None without a dam-break column."""
        return None if self.column is None else (self.position - self.column.wall) / self.column.width


@dataclass
class EnergySummary:
    probe: str
    unit: str  # J/m in 2D, J in 3D
    t: np.ndarray
    kinetic: np.ndarray
    potential: np.ndarray
    peak_kinetic: float
    peak_time: float
    released: float  # potential energy released: the first sample's potential minus the lowest
    change: float  # total at the end minus the total at the first sample
    driven: bool = False  # a wavemaker or a pump works on the fluid
    notes: list[str] = field(default_factory=list)


def dam_break_column(experiment: dict) -> DamBreakColumn | None:
    """The column of a 2D dam break in the stored experiment: the only ``fluid_block``, standing on the
    floor of a ``tank`` against its left wall; None for any other scene."""
    scene = [it for it in experiment.get("scene") or [] if isinstance(it, dict)]
    tanks = [it for it in scene if it.get("type") == "tank"]
    blocks = [it for it in scene if it.get("type") == "fluid_block"]
    if len(tanks) != 1 or len(blocks) != 1:
        return None
    try:
        (tx0, ty0), (bx0, by0), (bx1, by1) = (tanks[0]["lower"][:2], blocks[0]["lower"][:2],
                                              blocks[0]["upper"][:2])
    except (KeyError, TypeError, ValueError):
        return None
    if len(tanks[0]["lower"]) != 2:
        return None  # 3D: the data are of a 2D (plane) surge
    width, height = float(bx1 - bx0), float(by1 - by0)
    touch = 1e-6 * max(width, height)
    if not (width > 0 and height > 0 and abs(bx0 - tx0) <= touch and abs(by0 - ty0) <= touch):
        return None
    return DamBreakColumn(width, height, float(bx0), float(by0),
                          f"the scene's fluid_block against the tank's left wall at x = {bx0:g} m",
                          float(tanks[0]["upper"][0]))


def analyse_front(name: str, t, position, experiment: dict, g: float = 9.81) -> FrontAnalysis:
    """The front record of probe ``name`` against the dam-break data (see the module doc)."""
    t, x = np.asarray(t, float), np.asarray(position, float)
    ok = np.isfinite(x)
    out = FrontAnalysis(name, t[ok], x[ok], dam_break_column(experiment), g=g)
    col = out.column
    if col is None:
        out.notes.append("not a dam break (one fluid_block on the floor against a tank's left wall): no "
                         "reference data")
        return out
    if out.t.size < 2:
        out.notes.append("fewer than 2 samples of the front")
        return out
    aspect = col.height / col.width
    if abs(aspect / ASPECT - 1.0) > ASPECT_TOLERANCE:
        out.notes.append(f"the column is H/L = {aspect:.3g} high; the data are of H/L = {ASPECT:g}: not compared")
        return out
    T, Z = out.T, out.Z
    for label, fname, keep in FRONT_REFERENCES:
        try:
            ref = reference_data(fname)
        except (FileNotFoundError, ValueError, IndexError) as exc:
            out.notes.append(f"{label}: {exc}")
            continue
        sel = np.ones(ref["T"].size, bool) if keep is None else np.isclose(ref[keep[0]], keep[1])
        # the data's channels were longer: their fronts beyond this tank's far wall are not comparable
        sel &= (ref["T"] >= T[0]) & (ref["T"] <= T[-1]) & (ref["Z"] > 0) & (ref["Z"] < (col.end - col.wall) / col.width)
        if not sel.any():
            out.notes.append(f"{label}: no data time within the record (T <= {T[-1]:.3g})")
            continue
        z = np.interp(ref["T"][sel], T, Z)
        e = z / ref["Z"][sel] - 1.0
        out.comparisons.append(FrontComparison(label, ref["T"][sel], ref["Z"][sel], z,
                                               float(np.sqrt(np.mean(e**2))), float(np.abs(e).max())))
    return out


def energy_summary(name: str, t, kinetic, potential, dim: int = 2, driven: bool = False) -> EnergySummary | None:
    """The energy record of probe ``name`` (see the module doc); None without finite samples.  In a run
    that nothing drives (``driven`` False: no wavemaker, no pump) a rise of the total energy by more
    than 1 % of the potential energy released is noted: the fluid gained energy it was not given."""
    t, ek, ep = (np.asarray(a, float) for a in (t, kinetic, potential))
    ok = np.isfinite(ek) & np.isfinite(ep)
    t, ek, ep = t[ok], ek[ok], ep[ok]
    if t.size == 0:
        return None
    i = int(np.argmax(ek))
    total = ek + ep
    released = float(ep[0] - ep.min())
    out = EnergySummary(name, "J/m" if dim == 2 else "J", t, ek, ep, float(ek[i]), float(t[i]), released,
                        float(total[-1] - total[0]), driven)
    if not driven and released > 0 and total.max() - total[0] > 0.01 * released:
        j = int(np.argmax(total))
        out.notes.append(f"the total energy rose {total[j] - total[0]:.4g} {out.unit} above its start "
                         f"(t = {t[j]:.4g} s): the fluid gained energy it was not given")
    return out
