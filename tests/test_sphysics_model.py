"""SPHysics' own model (the `sphysics` preset): its Monaghan wall force, computed by hand from SPHysics
2D v2.2's monaghanBC, and its fluid lattice (dx from every wall, the top layer on the surface)."""
import math

import numpy as np
import pytest

from conftest import ROOT
from sphframe.experiment.config import load_experiment
from sphframe.core.context import BuildContext
from sphframe.experiment.scene import fluid_particles, wall_polylines
from sphframe_plugins.boundaries import Repulsive, RepulsiveConfig

G, DEPTH, SWL = 9.81, 3.0, 3.0
C0 = 16.0 * math.sqrt(G * DEPTH)  # the Saville example's c0: beta = 1.6
H = 0.92 * math.sqrt(2.0) * 0.05
CTX = BuildContext(dim=2, dx=0.05, h=H, rho0=1000.0, c0=C0, gamma=7.0, gravity=(0.0, -G, 0.0),
                   still_water_level=SWL, depth=DEPTH, support=2.0 * H)


def force(psi, xi=0.0, wall_z=1.5, un=0.0, c_a=C0, wall_speed=0.0, spacing=0.05):
    """Force on a fluid particle psi above a horizontal bed particle at height wall_z."""
    wf = Repulsive(RepulsiveConfig(form="sphysics", spacing_factor=1.0)).build(CTX)
    fx, fy, fz = wf(xi, psi, 0.0, 0.0, 1.0, 0.0, spacing, 0.0, un, 0.0, wall_z + psi, 0.0, c_a, wall_speed, 0.0, 0.0)
    assert fx == 0.0 and fz == 0.0
    return fy


def by_hand(psi, xi=0.0, wall_z=1.5, un=0.0, c_a=C0, wall_speed=0.0, spacing=0.05):
    beta = C0 / (10.0 * math.sqrt(G * DEPTH))
    A = 0.01 * c_a**2 / beta**2 / H
    if un > 0:
        A -= c_a * un / beta / H
    e = abs(1.0 - wall_z / DEPTH)
    dyn = wall_speed**2 / (2 * G * DEPTH)
    eps_z = 1.0 if e > 0.98 else (0.02 + dyn if wall_z + psi > DEPTH else 0.02 + e + dyn)
    eps_u = min(40 * abs(un) / C0, 1.0) if un < 0 else 0.0
    q = psi / (2 * H)
    return A * (eps_z + eps_u) * (1 - q) / math.sqrt(q) * 0.5 * (1 + math.cos(math.pi * abs(xi) / spacing))


@pytest.mark.parametrize("case", [
    dict(psi=H), dict(psi=0.3 * H, xi=0.02), dict(psi=H, un=-0.5), dict(psi=H, un=-5.0),
    dict(psi=H, un=0.3), dict(psi=H, c_a=1.1 * C0), dict(psi=H, wall_z=0.01), dict(psi=H, wall_z=3.1),
    dict(psi=H, wall_speed=1.2), dict(psi=H, wall_z=2.9, wall_speed=1.2)])
def test_wall_force_is_sphysics_monaghanbc(case):
    assert force(**case) == pytest.approx(by_hand(**case), rel=1e-12)


def test_wall_force_does_not_grow_with_the_sound_speed_and_vanishes_out_of_reach():
    # beta = c0 / (10 sqrt(g h_SWL)): at rest (c_a = c0) A = 0.01 (10 sqrt(g h_SWL))^2 / h = g h_SWL / h
    assert force(H) == pytest.approx(G * DEPTH / H * (0.02 + 0.5) * 0.5 / math.sqrt(0.5), rel=1e-12)
    assert force(2.0 * H) == 0.0 and force(-0.1 * H) == 0.0 and force(H, xi=0.05) == 0.0


def test_sphysics_lattice_keeps_dx_from_walls_and_puts_the_top_layer_on_the_surface():
    exp = load_experiment(ROOT / "examples" / "dam_break_2d.yaml", ["dx=0.0073", "fluid_layout=sphysics"])
    pos, surf = fluid_particles(exp, wall_polylines(exp), exp.dx)
    assert pos[0].min() == pytest.approx(0.0073) and pos[1].min() == pytest.approx(0.0073)
    assert pos[1].max() == pytest.approx(0.292) and np.all(surf == 0.292)
    centred, _ = fluid_particles(load_experiment(ROOT / "examples" / "dam_break_2d.yaml", ["dx=0.0073"]),
                                 wall_polylines(exp), exp.dx)
    assert centred[1].max() == pytest.approx(0.292 - 0.00365) and pos.shape == centred.shape
    flume = load_experiment(ROOT / "examples" / "saville_1to3.yaml", ["dx=0.1", "fluid_layout=sphysics"])
    p, _ = fluid_particles(flume, wall_polylines(flume), flume.dx)
    assert p[1].max() == pytest.approx(3.0)  # the still-water level
    assert p[1].min() == pytest.approx(0.1) and p[0].min() >= 0.1 - 1e-9  # dx above the bed, dx off the paddle
