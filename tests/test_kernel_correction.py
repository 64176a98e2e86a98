"""The kernel gradient correction term (plugins/terms.py, KernelCorrection): its stored matrix
inverts M_a on a disordered particle set (computed independently here), is left out at the free
surface, the force it adds is -m_b (p_a/rho_a^2 + p_b/rho_b^2) (L_ab - I) grad W as computed here,
and over fluid pairs it conserves momentum."""
import numpy as np
import pytest

from sphframe.experiment.config import make_experiment
from sphframe.core.particles import FLUID
from sphframe.run.simulation import Simulation

DX = 0.02


def _sim(terms, boundary="dynamic"):
    exp = make_experiment(name="kgc", dx=DX, terms=terms, boundary={"type": boundary},
                          kernel={"type": "wendland_c2"}, h_factor=1.1, viscosity={"type": "artificial"},
                          scene=[{"type": "tank", "lower": [0, 0], "upper": [0.5, 0.4]},
                                 {"type": "fluid_block", "lower": [0, 0], "upper": [0.5, 0.3]}],
                          time={"end": 0.01}, output={"snapshots": False})
    return Simulation(exp)


def _disorder(sims, seed=3):
    """The same random displacement (up to 0.2 dx) of every fluid particle in each simulation."""
    rng = np.random.default_rng(seed)
    s0 = sims[0].state
    fluid = np.flatnonzero(s0.kind == FLUID)
    d = rng.uniform(-0.2 * DX, 0.2 * DX, size=(2, fluid.size))
    pos0 = s0.pos.copy()
    for sim in sims:
        assert np.array_equal(sim.state.pos, pos0)
        sim.state.pos[:, fluid] += d
        sim.compute_rates()
    return fluid


def _grad(sim, i, others):
    """r = r_i - r_j, V_j and grad_i W_ij = F r for the neighbours j of i among ``others``."""
    s = sim.state
    _, gradf = sim.kernel.build(2, sim.ctx.h)
    r = s.pos[:, i:i + 1] - s.pos[:, others]
    d = np.hypot(*r)
    near = (d < sim.ctx.support) & (others != i)
    r, j = r[:, near], others[near]
    F = np.array([gradf(float(x)) for x in d[near]])
    return r, j, F, s.mass[j] / s.rho[j]


@pytest.fixture(scope="module")
def pair():
    """Two identical disordered tanks, with and without the correction."""
    sims = [_sim([{"type": "kernel_correction"}]), _sim([])]
    return sims, _disorder(sims)


def test_the_stored_matrix_inverts_M_and_the_surface_is_left_alone(pair):
    (sim, _), fluid = pair
    s = sim.state
    C = sim.field("kernel_correction")
    assert C.shape == (3, s.n)
    everyone = np.arange(s.n)
    interior = fluid[(s.pos[1, fluid] < 0.22) & (s.pos[0, fluid] > 0.1) & (s.pos[0, fluid] < 0.4)]
    worst = 0.0
    for i in interior[::7]:
        r, _, F, V = _grad(sim, i, everyone)
        M = -(V * F * r) @ r.T  # sum V (r_j - r_i) (x) grad_i W
        L = np.array([[1 + C[0, i], C[1, i]], [C[1, i], 1 + C[2, i]]])
        np.testing.assert_allclose(L @ M, np.eye(2), atol=1e-10)
        worst = max(worst, np.abs(L - np.eye(2)).max())
    assert worst > 1e-3  # the disorder made M differ from I: the check above is not trivial
    middle = (s.pos[0, fluid] > 0.1) & (s.pos[0, fluid] < 0.4)  # away from the side walls
    top = fluid[middle & (s.pos[1, fluid] > 0.3 - DX)]  # the top layer (at 0.29 m +- 0.2 dx)
    assert top.size > 10 and np.all(C[:, top] == 0.0)
    assert np.all(C[:, s.kind != FLUID] == 0.0)


def test_the_added_force_is_the_corrected_minus_the_plain_pressure_term(pair):
    (sim, plain), fluid = pair
    s = sim.state
    C = sim.field("kernel_correction")
    p_rho2 = sim.rates.press / s.rho**2
    everyone = np.arange(s.n)
    added = sim.rates.acc - plain.rates.acc
    assert np.abs(added[:, fluid]).max() > 1e-3
    for i in fluid[::11]:
        r, j, F, _ = _grad(sim, i, everyone)
        a = 0.5 * (C[:, [i]] + C[:, j])  # (L_ab - I), symmetric: (00, 01, 11)
        d = np.vstack([a[0] * r[0] + a[1] * r[1], a[1] * r[0] + a[2] * r[1]]) * F
        expect = -(s.mass[j] * (p_rho2[i] + p_rho2[j]) * d).sum(axis=1)
        np.testing.assert_allclose(added[:, i], expect, rtol=1e-8, atol=1e-9 * np.abs(sim.rates.acc).max())


def test_over_fluid_pairs_it_conserves_momentum():
    sims = [_sim([{"type": "kernel_correction", "walls": False}], "repulsive"), _sim([], "repulsive")]
    fluid = _disorder(sims, seed=5)
    sim, plain = sims
    s = sim.state
    added = (sim.rates.acc - plain.rates.acc)[:, fluid] * s.mass[fluid]
    scale = np.abs(added).sum()
    assert scale > 0
    assert np.abs(added.sum(axis=1)).max() < 1e-10 * scale


def test_the_symmetric_inverses_match_numpy():
    from sphframe_plugins.terms import sym2_inverse, sym3_inverse

    rng = np.random.default_rng(11)
    for _ in range(20):
        a = rng.normal(size=(3, 3))
        m = a @ a.T + 0.1 * np.eye(3)  # symmetric positive definite, as M_a is
        det, l00, l01, l11, l02, l12, l22 = sym3_inverse(m[0, 0], m[0, 1], m[1, 1], m[0, 2], m[1, 2], m[2, 2])
        L = np.array([[l00, l01, l02], [l01, l11, l12], [l02, l12, l22]])
        np.testing.assert_allclose(L, np.linalg.inv(m), rtol=1e-9, atol=1e-12)
        assert det == pytest.approx(np.linalg.det(m), rel=1e-10)
        det2, k00, k01, k11 = sym2_inverse(m[0, 0], m[0, 1], m[1, 1])
        np.testing.assert_allclose([[k00, k01], [k01, k11]], np.linalg.inv(m[:2, :2]), rtol=1e-9, atol=1e-12)
        assert det2 == pytest.approx(np.linalg.det(m[:2, :2]), rel=1e-10)
