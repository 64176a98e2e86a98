"""Monaghan's (2000) tensile correction (plugins/terms.py, ``tensile_correction``) and the initial
velocity of fluid primitives (stress scene 3 of docs/stability.md, the rotating square patch).

The term's pair sum equals the formula evaluated in numpy over all pairs; wired into the pair loop
it changes the acceleration by exactly that sum; with eps = 0 a run is bit-identical to the run
without it; a rigid-rotation initial velocity is written into the particles and the file."""
from __future__ import annotations

import math
import re

import numpy as np
import pytest
from numba import njit

from conftest import ROOT
from sphframe.experiment.config import ExperimentError, load_experiment
from sphframe.interfaces import PairArrays
from sphframe.run.output import read_snapshots
from sphframe.core.particles import FLUID
from sphframe.run.simulation import Simulation
from sphframe.core.terms import compose_terms
from sphframe_plugins.terms import TensileCorrection

PATCH = ROOT / "validation" / "stability" / "rotating_patch.yaml"
TINY = ["dx=0.05", "time.end=0.05", "time.output_interval=0.05"]  # L/dx = 20: 400 particles
TERM = "terms=[{type: tensile_correction}]"
OFF = "terms=[{type: tensile_correction, eps_neg: 0.0, eps_pos: 0.0}]"


def _reference(pos, rho, press, mass, h, dx, eps_neg=0.2, eps_pos=0.01, n=4):
    """-sum_b m_b (R_a + R_b) (W_ab / W(dx))^n grad_a W_ab over all fluid pairs within 2h, in numpy
    (cubic spline, 2D), and sum_b |each term| (the scale of the summation's rounding)."""
    sigma = 10.0 / (7.0 * math.pi) / h**2

    def cubic(q):
        return sigma * np.where(q < 1.0, 1.0 - 1.5 * q**2 + 0.75 * q**3, 0.25 * np.clip(2.0 - q, 0, None) ** 3)

    def dcubic(q):  # dW/dr
        return sigma / h * np.where(q < 1.0, -3.0 * q + 2.25 * q**2, -0.75 * np.clip(2.0 - q, 0, None) ** 2)

    R = np.where(press > 0.0, eps_pos * press / rho**2, eps_neg * np.abs(press) / rho**2)
    d = pos[:, :, None] - pos[:, None, :]  # r_a - r_b
    r = np.hypot(d[0], d[1])
    np.fill_diagonal(r, 10.0 * h)  # no self-pair: beyond the support
    q = r / h
    inside = q < 2.0
    f = np.where(inside, cubic(q) / cubic(np.array(dx / h)), 0.0)
    gradf = np.where(inside, dcubic(np.where(inside, q, 1.0)) / np.where(inside, r, 1.0), 0.0)
    c = mass[None, :] * (R[:, None] + R[None, :]) * f**n * gradf
    terms = -c[None] * d
    return terms.sum(axis=2), np.abs(terms).sum(axis=2)


def _chain_sum(chain, gradf, sup2):
    """The composed term chain alone, summed over each fluid particle's Verlet list."""
    pair = chain.pair

    @njit
    def run(pos, vel, rho, mass, kind, vol, press, csound, nbr, nnb, fields, out):
        P = PairArrays(pos, vel, rho, mass, kind, vol, press, csound)
        for i in range(rho.shape[0]):
            st = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
            for kk in range(nnb[i]):
                j = nbr[i, kk]
                rx = pos[0, i] - pos[0, j]
                ry = pos[1, i] - pos[1, j]
                r2 = rx * rx + ry * ry
                if r2 >= sup2:
                    continue
                r = math.sqrt(r2)
                st = pair(st, i, j, kind[j], rx, ry, 0.0, r2, r, gradf(r), vel[0, i] - vel[0, j],
                          vel[1, i] - vel[1, j], 0.0, rho[i], rho[j], mass[j], P, fields)
            out[0, i] = st[1]
            out[1, i] = st[2]
            out[2, i] = st[3]

    return run


def _perturbed(sim, seed=3):
    """Densities 0.5 % either side of rho0 (pressures of both signs) and positions jittered by 0.1 dx."""
    rng = np.random.default_rng(seed)
    s = sim.state
    s.rho[:] = sim.ctx.rho0 * (1.0 + 0.005 * rng.uniform(-1.0, 1.0, s.n))
    s.pos += 0.1 * sim.ctx.dx * rng.uniform(-1.0, 1.0, s.pos.shape)
    sim.invalidate_neighbours()
    sim.compute_rates()


def test_the_term_is_the_formula_evaluated_in_numpy():
    sim = Simulation(load_experiment(PATCH, TINY + [TERM]))
    _perturbed(sim)
    s, r, c = sim.state, sim.rates, sim.ctx
    assert (r.press > 0).any() and (r.press < 0).any()
    w, gradf = sim.kernel.build(c.dim, c.h)
    chain = compose_terms(sim.terms, c, w, gradf)
    out = np.full((3, s.n), np.nan)
    _chain_sum(chain, gradf, (sim.kernel.support * c.h) ** 2)(
        s.pos, s.vel, s.rho, s.mass, s.kind, r.vol, r.press, r.csound, sim._nbr, sim._nnb, s.extra, out)
    ref, scale = _reference(s.pos, s.rho, r.press, s.mass, c.h, c.dx)
    assert np.all(np.abs(out[:2] - ref) <= 1e-14 * scale)
    assert np.all(out[2] == 0.0)
    assert np.abs(ref).max() > 1e-3 * np.abs(r.acc).max()  # not a trivially small test


def test_the_term_adds_its_sum_to_the_acceleration_in_the_pair_loop():
    """The same perturbed state with and without the term: the accelerations differ by the numpy sum
    (to the rounding of the other pair terms, which are summed with it)."""
    acc = {}
    for name, extra in (("with", [TERM]), ("without", [])):
        sim = Simulation(load_experiment(PATCH, TINY + extra))
        _perturbed(sim)
        acc[name] = sim.rates.acc.copy()
    s, r, c = sim.state, sim.rates, sim.ctx
    ref, _ = _reference(s.pos, s.rho, r.press, s.mass, c.h, c.dx)
    diff = acc["with"] - acc["without"]
    assert np.abs(diff - ref).max() <= 1e-11 * np.abs(acc["without"]).max()
    assert np.abs(ref).max() > 1e-3 * np.abs(acc["without"]).max()


def _run(tmp_path, name, overrides):
    path = tmp_path / f"{name}.h5"
    Simulation(load_experiment(PATCH, TINY + overrides + [f"output.path={path}"])).run()
    return list(read_snapshots(path))


def test_eps_zero_is_bit_identical_to_no_term(tmp_path):
    off = _run(tmp_path, "off", [OFF])
    none = _run(tmp_path, "none", [])
    assert len(off) == len(none) == 2
    for (t1, a), (t2, b) in zip(off, none):
        assert t1 == t2
        for key in ("pos", "vel", "rho", "pressure"):
            assert np.array_equal(a[key], b[key]), key
    on = _run(tmp_path, "on", [TERM])
    assert not np.array_equal(on[-1][1]["pos"], none[-1][1]["pos"])  # the default eps does act


def test_a_rigid_rotation_is_the_initial_velocity_and_is_saved(tmp_path):
    sim = Simulation(load_experiment(PATCH, TINY + ["scene.0.velocity.centre=[0.1, -0.2]",
                                                     "scene.0.velocity.omega=2.0"]))
    s = sim.state
    fluid = s.kind == FLUID
    assert np.array_equal(s.vel[0, fluid], -2.0 * (s.pos[1, fluid] + 0.2))
    assert np.array_equal(s.vel[1, fluid], 2.0 * (s.pos[0, fluid] - 0.1))
    (t0, first), *_ = _run(tmp_path, "spin", [])
    assert t0 == 0.0
    x, z = first["pos"]
    assert np.allclose(first["vel"][0], -z) and np.allclose(first["vel"][1], x)
    uniform = Simulation(load_experiment(PATCH, TINY + ["scene.0.velocity={type: uniform, value: [0.5, -1.5]}"]))
    assert np.all(uniform.state.vel[0] == 0.5) and np.all(uniform.state.vel[1] == -1.5)


@pytest.mark.parametrize("override, message", [
    ("scene.0.velocity.centre=[0, 0, 1]", "rigid_rotation is 2D: give centre as [x, z] (m)"),
    ("scene.0.velocity={type: uniform, value: [1, 2, 3]}", "velocity.value [1.0, 2.0, 3.0] has 3 components"),
    ("scene.0.velocity={type: spin}",
     "scene.0.velocity (type fluid_block): unknown type 'spin'; use 'rigid_rotation' or 'uniform'"),
    ("terms=[{type: tensile_correction, reference: 3}]", "terms.0.reference (type tensile_correction)"),
])
def test_bad_velocity_and_term_settings_name_the_field(override, message):
    with pytest.raises(ExperimentError, match=re.escape(message)):
        load_experiment(PATCH, TINY + [override])


def test_a_reference_outside_the_support_is_refused_at_build():
    exp = load_experiment(PATCH, TINY + ["terms=[{type: tensile_correction, reference: 1.9}]",
                                         "kernel={type: wendland_c2}", "h_factor=0.6"])
    with pytest.raises(ExperimentError, match="reference = 1.9 dx lies outside the kernel support"):
        Simulation(exp)



def test_the_correction_keeps_particles_apart_in_a_tiny_rotating_patch(tmp_path):
    """Scene 3 at L/dx = 20 (400 particles) to t = 1 s: without the correction two particles come
    within 0.1 dx (the tensile instability); with it none closer than 0.5 dx (measured: 0.096 and
    0.52 dx, docs/stability.md)."""
    from sphframe.analysis.outcomes import classify

    closest = {}
    for name, extra in (("none", []), ("on", [TERM])):
        path = tmp_path / f"{name}.h5"
        exp = load_experiment(PATCH, ["dx=0.05", "time.end=1.0", "time.output_interval=0.1",
                                      f"output.path={path}", "preset=paper"] + extra)
        Simulation(exp).run()
        closest[name] = classify(path).min_pair
    assert closest["none"] < 0.2
    assert closest["on"] > 0.45
