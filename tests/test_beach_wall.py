"""The 1:20 beach with a vertical wall (examples/beach_wall.yaml): regular waves T = 1.5 s, H = 0.1 m
shoal from 0.6 m to 0.3 m of water.  The wave height at the gauges x = 0.8 / 3 / 5 / 7 m is compared
with linear shoaling, Ks = sqrt(cg0 / cg), from the height measured at 0.8 m; only incident waves are
counted (each gauge's window ends when the wall's reflection comes back; validation/beach_wall.py).

The acceptance (H within 10 % of linear shoaling at every gauge, holding within 10 % from 0.8 to 7 m)
is met by the default preset, `recommended_h15` (docs/records/validation.md, "Beach and wall: the
default physics"): 1.00 / 0.95 / 0.94 / 0.91 of linear at dx = 0.025 m (opt-in, 11-20 min), where the
former default `recommended` kept 0.83 and the paper's physics 0.42 at 7 m.  At dx = 0.05 m (opt-in,
2-4 min) the defaults must keep more than 0.8 of linear at every gauge.
The default suite runs the linear reference and a short run of the paddle's wave with the defaults.
"""
from __future__ import annotations

import importlib.util
from pathlib import Path

import pytest

from sphframe.api import run_experiment

ROOT = Path(__file__).resolve().parents[1]
EXAMPLE = ROOT / "examples" / "beach_wall.yaml"

_spec = importlib.util.spec_from_file_location("beach_wall_analysis", ROOT / "validation" / "beach_wall.py")
beach_wall = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(beach_wall)

# The physics under test: the example's, the default preset (no --set line of physics).
DEFAULTS: list[str] = []


def _heights(tmp_path, dx, physics, end=None):
    out = tmp_path / "beach_wall.h5"
    overrides = [f"dx={dx}", f"output.path={out}", "output.snapshots=false", *physics]
    if end is not None:
        overrides.append(f"time.end={end}")
    run_experiment(EXAMPLE, overrides)
    _, _, rows = beach_wall.gauge_heights(out)
    for r in rows:  # shown by pytest -rA: the record's numbers
        print(f"dx = {dx} m, x = {r['x']:g} m: H = {r['H']:.4f} m = {r['ratio']:.3f} x linear ({r['n_waves']} waves)")
    return rows


def _acceptance(rows):
    """H within 10 % of linear shoaling at every gauge, and H at 7 m holding within 10 % of H at 0.8 m."""
    msg = "; ".join(f"x = {r['x']:g} m: H = {r['H']:.4f} m ({r['n_waves']} waves), linear {r['H_linear']:.4f} m"
                    for r in rows)
    assert all(r["n_waves"] >= 1 for r in rows), msg
    assert all(abs(r["ratio"] - 1.0) <= 0.10 for r in rows), msg
    assert rows[-1]["H"] >= 0.9 * rows[0]["H"], msg


def test_linear_reference_of_the_example():
    """The numbers in the example's header: depths, Ks and when the wall's reflection comes back."""
    from sphframe.experiment.files import read_file

    ref = beach_wall.linear_reference(read_file(EXAMPLE), [0.8, 3.0, 5.0, 7.0])
    assert ref["x_wall"] == pytest.approx(10.0) and ref["tau_wall"] == pytest.approx(7.57, abs=0.01)
    assert [r["depth"] for r in ref["gauges"]] == pytest.approx([0.6, 0.5, 0.4, 0.3])
    assert [r["Ks"] for r in ref["gauges"]] == pytest.approx([1.000, 1.001, 1.011, 1.037], abs=6e-4)
    back = [2 * ref["tau_wall"] - r["tau"] for r in ref["gauges"]]
    assert back == pytest.approx([14.57, 13.0, 11.56, 10.07], abs=0.02)
    # the shallowest gauge still sees one whole incident wave before the reflection
    t0, t1 = beach_wall.window(ref, ref["gauges"][-1], 10.5)
    assert t1 - t0 > ref["period"]




def test_the_paddle_makes_the_wave_at_dx_005(tmp_path):
    """The short check of the default suite: the case runs with the defaults at dx = 0.05 m to 6.2 s,
    and the first gauge sees the paddle's target height (measured 0.095 m over the full run)."""
    from sphframe.experiment.config import load_experiment
    from sphframe.experiment.presets import DEFAULT_PRESET

    assert load_experiment(EXAMPLE).preset == DEFAULT_PRESET
    rows = _heights(tmp_path, 0.05, DEFAULTS, end=6.2)
    first = rows[0]
    assert first["n_waves"] >= 2, first
    assert first["H"] == pytest.approx(0.1, rel=0.1), first


@pytest.mark.validation
def test_the_defaults_keep_the_wave_up_the_beach_at_dx_005(tmp_path):
    """dx = 0.05 m (H/dx = 2; 2,300 particles, 2-4 min on one thread): every gauge keeps more than 0.8 of
    linear shoaling (the 7 m gauge averages one wave).  The former default, `recommended`, gave 1.00 /
    0.91 / 0.81 / 0.73 and the paper's physics 1.00 / 0.70 / 0.51 / 0.35: both fail."""
    rows = _heights(tmp_path, 0.05, DEFAULTS)
    msg = "; ".join(f"x = {r['x']:g} m: H = {r['H']:.4f} m = {r['ratio']:.3f} x linear ({r['n_waves']} waves)"
                    for r in rows)
    assert all(r["n_waves"] >= 1 for r in rows), msg
    assert rows[0]["H"] == pytest.approx(0.1, rel=0.1), msg  # the paddle makes the target height
    assert all(r["ratio"] > 0.8 for r in rows), msg


@pytest.mark.validation
def test_acceptance_at_dx_0025(tmp_path):
    """The acceptance at dx = 0.025 m (H/dx = 4; 8,000 particles, 11-20 min on one thread), the defaults
    (`recommended_h15`): every gauge within 10 % of linear shoaling, H at 7 m holding within 10 % of H at
    0.8 m (measured 1.00 / 0.95 / 0.94 / 0.91 of linear, H at 7 m 0.94 H at 0.8 m, where linear theory
    has 1.04).  The former default, `recommended`, keeps 0.83 at 7 m and fails it."""
    _acceptance(_heights(tmp_path, 0.025, DEFAULTS))
