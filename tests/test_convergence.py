"""Grid Convergence Index (Celik et al. 2008): exact manufactured sequences, Celik's own worked
example, the non-asymptotic kinds, input checks, the level advice and the chart."""
from __future__ import annotations

import json
import math

import pytest

from sphframe.studies.convergence import (convergence_chart, convergence_table, gci_three_levels,
                                  recommend_level)


def power_law(h, phi_ext, c, p):
    return [phi_ext + c * x ** p for x in h]


def test_equal_ratios_recover_order_and_limit():
    h = [1.0, 2.0, 4.0]
    r = gci_three_levels(h, power_law(h, 1.0, 0.3, 2))
    assert r.kind == "monotone"
    assert r.r21 == r.r32 == 2.0
    assert r.p == pytest.approx(2.0, abs=1e-8)
    assert r.phi_ext == pytest.approx(1.0, abs=1e-10)
    # band = fs |phi1 - phi2|/(r^p - 1) = 1.25 * 0.9/3; relative to phi1 = 1.3
    assert r.band == pytest.approx(0.375, abs=1e-12)
    assert r.gci_fine == pytest.approx(0.375 / 1.3, rel=1e-12)


def test_unequal_ratios_recover_order_and_limit():
    h = [1.0, 1.5, 2.7]
    r = gci_three_levels(h, power_law(h, 2.0, -0.5, 1.5))
    assert (r.r21, r.r32) == pytest.approx((1.5, 1.8))
    assert r.kind == "monotone"
    assert r.p == pytest.approx(1.5, abs=1e-6)
    assert r.phi_ext == pytest.approx(2.0, abs=1e-8)


def test_fixed_point_failure_falls_back_to_bisection():
    # r32 > r21^2: Celik's iteration is not a contraction here (it does not converge), the
    # bracketing fallback must still find the order.
    from sphframe.studies.convergence import _fixed_point

    h = [1.0, 1.1, 3.3]
    phi = power_law(h, 2.0, -0.5, 1.5)
    assert _fixed_point(1.1, 3.0, (phi[2] - phi[1]) / (phi[1] - phi[0])) is None
    r = gci_three_levels(h, phi)
    assert r.p == pytest.approx(1.5, abs=1e-6)
    assert r.phi_ext == pytest.approx(2.0, abs=1e-8)


def test_celik_2008_table_1():
    # Celik et al. (2008), Table 1, first column (reattachment length): N = 18000, 8000, 4500
    # cells in 2D, so h ~ N^(-1/2): r21 = 1.5, r32 = 1.333.  Derived by hand from eqs. 3-6 (and
    # here): p = 1.53397, phi_ext21 = 6.16850, e_a21 = 1.5009 %, e_ext21 = 1.7102 %,
    # GCI_fine21 = 2.1750 % -- they agree with Celik's printed p = 1.53, phi_ext21 = 6.1685,
    # e_a21 = 1.5 %, e_ext21 = 1.7 %, GCI_fine21 = 2.2 % to the printed precision.
    h = [n ** -0.5 for n in (18000, 8000, 4500)]
    r = gci_three_levels(h, [6.063, 5.972, 5.863])
    assert r.kind == "monotone"
    assert (r.r21, r.r32) == pytest.approx((1.5, 4 / 3))
    assert round(r.p, 2) == 1.53
    assert round(r.phi_ext, 4) == 6.1685
    assert round(100 * r.e_a21, 1) == 1.5
    assert round(100 * r.e_ext21, 1) == 1.7
    assert round(100 * r.gci_fine, 1) == 2.2
    # tighter: the hand-derived values
    assert r.p == pytest.approx(1.533969, abs=1e-6)
    assert r.phi_ext == pytest.approx(6.168496, abs=1e-6)
    assert r.gci_fine == pytest.approx(0.0217499, abs=1e-7)
    assert r.band == pytest.approx(r.gci_fine * 6.063, rel=1e-12)
    # with p fitted from these levels the Roache ratio is |phi1/phi2| identically
    assert r.asymptotic_ratio == pytest.approx(6.063 / 5.972, rel=1e-9)
    assert r.gci_coarse == pytest.approx(1.25 * (0.109 / 5.972) / ((4 / 3) ** r.p - 1), rel=1e-9)


def test_oscillatory_reports_half_range_not_richardson():
    r = gci_three_levels([1.0, 2.0, 4.0], [1.0, 1.2, 0.9])
    assert r.kind == "oscillatory"
    assert math.isnan(r.p) and math.isnan(r.phi_ext)
    assert r.band == pytest.approx(0.15, abs=1e-12)        # (1.2 - 0.9)/2
    assert r.gci_fine == pytest.approx(0.15, abs=1e-12)    # relative to phi1 = 1
    assert "oscillatory" in r.note and "half the range" in r.note
    d = r.to_dict()
    assert d["p"] is None and d["phi_ext"] is None
    json.dumps(d)


def test_divergent():
    # differences grow toward the fine level: 0.2 (coarse pair) then 0.5 (fine pair)
    r = gci_three_levels([1.0, 2.0, 4.0], [1.0, 1.5, 1.7])
    assert r.kind == "divergent"
    assert math.isnan(r.phi_ext)
    assert r.band == pytest.approx(0.35, abs=1e-12)
    assert "divergent" in r.note


def test_identical_values_are_converged():
    r = gci_three_levels([0.1, 0.2, 0.4], [3.0, 3.0, 3.0])
    assert r.kind == "converged"
    assert r.band == 0.0 and r.gci_fine == 0.0


def test_one_zero_difference_is_reported():
    r = gci_three_levels([0.1, 0.2, 0.4], [3.0, 3.0, 3.3])
    assert r.kind == "indeterminate"
    assert math.isnan(r.p)
    assert "phi1 == phi2" in r.note


def test_input_order_does_not_matter():
    h = [1.0, 1.5, 2.7]
    phi = power_law(h, 2.0, -0.5, 1.5)
    a = gci_three_levels(h, phi)
    b = gci_three_levels([h[2], h[0], h[1]], [phi[2], phi[0], phi[1]])
    assert b.h == a.h and b.phi == a.phi
    assert b.p == a.p and b.phi_ext == a.phi_ext and b.band == a.band
    assert b.order == (1, 2, 0)


@pytest.mark.parametrize("h, phi, match", [
    ([1.0, 2.0], [1.0, 2.0], "exactly 3 levels, got 2"),
    ([1.0, 2.0, 4.0, 8.0], [1.0, 2.0, 3.0, 4.0], "exactly 3 levels, got 4"),
    ([1.0, 2.0, 4.0], [1.0, 2.0], "h has 3 levels but phi has 2"),
    ([1.0, 0.0, 4.0], [1.0, 2.0, 3.0], "positive and finite"),
    ([1.0, -2.0, 4.0], [1.0, 2.0, 3.0], "positive and finite"),
    ([1.0, 2.0, 1.0], [1.0, 2.0, 3.0], "repeated cell size h = 1"),
    ([1.0, 2.0, 4.0], [1.0, float("nan"), 3.0], r"not finite at level 1 \(h = 2\)"),
])
def test_bad_input(h, phi, match):
    with pytest.raises(ValueError, match=match):
        gci_three_levels(h, phi)


def test_convergence_table_triples():
    h = [0.05, 0.1, 0.2, 0.4, 0.8]
    t = convergence_table(h[::-1], power_law(h, 1.0, 0.3, 2)[::-1])
    assert t.h == tuple(h)
    assert len(t.triples) == 3 and t.triples[0] is t.finest
    assert [tr.h[0] for tr in t.triples] == [0.05, 0.1, 0.2]
    assert all(tr.p == pytest.approx(2.0, abs=1e-8) for tr in t.triples)
    json.dumps(t.to_dict())
    with pytest.raises(ValueError, match="at least 3 levels"):
        convergence_table([1.0, 2.0], [1.0, 2.0])


H4 = [0.05, 0.1, 0.2, 0.4]
PHI4 = power_law(H4, 1.0, 0.3, 2)      # 1.00075, 1.003, 1.012, 1.048
WALL4 = [800.0, 100.0, 12.0, 2.0]


def test_recommend_coarsest_adequate_level():
    t = convergence_table(H4, PHI4)
    rec = recommend_level(H4, PHI4, WALL4, t, tolerance=0.02)
    assert rec.h == 0.2 and rec.index == 2 and rec.rank == 2
    assert rec.deviation == pytest.approx(0.012, abs=1e-9)     # h = 0.4 would be 0.048
    assert rec.wall == 12.0 and rec.finest_wall == 800.0
    assert rec.saving_s == pytest.approx(788.0)
    assert rec.saving_fraction == pytest.approx(0.985)
    assert rec.speedup == pytest.approx(800 / 12)
    assert recommend_level(H4, PHI4, WALL4, t, tolerance=0.05).h == 0.4


def test_recommend_finest_when_nothing_is_within_tolerance():
    t = convergence_table(H4, PHI4)
    rec = recommend_level(H4, PHI4, WALL4, t, tolerance=5e-4)   # finest deviates by 7.5e-4
    assert rec.rank == 0 and rec.h == 0.05 and rec.saving_s == 0.0
    assert rec.deviation == pytest.approx(7.5e-4, abs=1e-9)
    assert "no level is within" in rec.note and "refine" in rec.note


def test_recommend_refuses_coarser_level_outside_asymptotic_range():
    h, phi = [1.0, 2.0, 4.0], [1.0, 1.2, 0.9]
    rec = recommend_level(h, phi, [30.0, 5.0, 1.0], gci_three_levels(h, phi), tolerance=0.5)
    assert rec.rank == 0 and "oscillatory" in rec.note


def test_recommend_rejects_a_foreign_result():
    other = gci_three_levels([1.0, 2.0, 4.0], [1.0, 1.2, 0.9])
    with pytest.raises(ValueError, match="does not belong"):
        recommend_level(H4, PHI4, WALL4, other, tolerance=0.02)


@pytest.mark.parametrize("phi", [PHI4, [1.0, 1.2, 0.9, 1.1]])
def test_chart_writes_png(tmp_path, phi):
    pytest.importorskip("matplotlib")
    t = convergence_table(H4, phi)
    path = convergence_chart(tmp_path / "gci.png", H4, phi, WALL4, t, "overtopping q", "l/s/m")
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert path.stat().st_size > 10_000
