"""Equation terms (the ``term`` plugin family): the built-in density diffusion and XSPH are terms and
equal, bit for bit, the formulas the pair loop used to hard-code; a third-party term (the demo
package's body force) changes a run exactly as the same force added by hand; term-owned fields are
allocated, permuted with the particles, written to snapshots; contract violations name the term."""
from __future__ import annotations

import math
from typing import Literal

import numpy as np
import pytest
from numba import njit

from conftest import ROOT
from sphframe.experiment.config import ExperimentError, load_experiment, make_experiment
from sphframe.errors import PluginBuildError
from sphframe.interfaces import FieldSpec, PluginConfig, PrePass, Term, TermFunctions
from sphframe.run.output import read_snapshots
from sphframe.core.particles import FLUID
from sphframe.registry import build_registry
from sphframe.run.model import Model
from sphframe.run.simulation import Simulation

DAM = ROOT / "examples" / "dam_break_2d.yaml"
TINY = ["dx=0.0073", "time.end=0.02"]


# ---- the old hard-coded formulas, as independent references ---------------------------------------
def _old_formulas(gradf, w, sup2, fluid_like, ddt_c, hyd, eta2, eps):
    """The continuity sum with delta-SPH diffusion and the XSPH correction exactly as the pair loop
    wrote them before they became terms (2D), pair by pair in Verlet-list order."""

    @njit
    def old(pos, vel, rho, mass, kind, vol, nbr, nnb, drho, xsph):
        for i in range(rho.shape[0]):
            is_fluid = kind[i] == FLUID
            dr = 0.0
            sx = 0.0
            sy = 0.0
            if is_fluid or fluid_like:
                for kk in range(nnb[i]):
                    j = nbr[i, kk]
                    kj = kind[j]
                    if not is_fluid and kj != FLUID:
                        continue
                    rx = pos[0, i] - pos[0, j]
                    ry = pos[1, i] - pos[1, j]
                    rz = 0.0
                    r2 = rx * rx + ry * ry + rz * rz
                    if r2 >= sup2:
                        continue
                    vx = vel[0, i] - vel[0, j]
                    vy = vel[1, i] - vel[1, j]
                    vz = 0.0
                    if kj != FLUID and not fluid_like:
                        continue  # the wall force: no continuity
                    r = math.sqrt(r2)
                    F = gradf(r)
                    gx = F * rx
                    gy = F * ry
                    gz = 0.0
                    dr += mass[j] * (vx * gx + vy * gy + vz * gz)
                    if is_fluid and kj == FLUID:
                        dr += ddt_c * vol[j] * (rho[i] - rho[j] + hyd * ry) * F * r2 / (r2 + eta2)
                        fw = mass[j] * w(r) / (0.5 * (rho[i] + rho[j]))
                        sx -= fw * vx
                        sy -= fw * vy
            drho[i] = dr if (is_fluid or fluid_like) else 0.0
            xsph[0, i] = eps * sx if is_fluid else 0.0
            xsph[1, i] = eps * sy if is_fluid else 0.0

    return old


@pytest.mark.parametrize("overrides", [["boundary.type=dynamic", "viscosity.type=artificial"], []],
                         ids=["dynamic+artificial", "repulsive+sps"])
def test_builtin_terms_equal_the_old_hard_coded_formulas_bitwise(overrides):
    delta, eps = 0.1, 0.5
    exp = load_experiment(DAM, TINY + overrides + [f"density_diffusion={delta}", f"xsph_epsilon={eps}"])
    sim = Simulation(exp)
    assert [t.type_name for t in sim.terms] == ["density_diffusion", "xsph"]
    for _ in range(5):  # some motion, so that every term is non-zero
        sim.time += sim.integrator.step(sim)
    sim.compute_rates()
    c = sim.ctx
    w, gradf = sim.kernel.build(c.dim, c.h)
    old = _old_formulas(gradf, w, (sim.kernel.support * c.h) ** 2, sim.boundary.fluid_like,
                        2.0 * delta * c.h * c.c0, c.rho0 * c.g / c.c0**2, c.eta2, eps)
    s, r = sim.state, sim.rates
    drho, xsph = np.full_like(r.drho, np.nan), np.full_like(r.xsph, np.nan)
    old(s.pos, s.vel, s.rho, s.mass, s.kind, r.vol, sim._nbr, sim._nnb, drho, xsph)
    fluid = s.kind == FLUID
    assert np.array_equal(r.drho, drho)
    assert np.array_equal(r.xsph[:, fluid], xsph[:, fluid])
    assert np.abs(xsph).max() > 0 and np.abs(drho).max() > 0
    assert sim.use_xsph


def test_shorthands_and_the_terms_list_are_one_mechanism():
    short = load_experiment(DAM, TINY + ["density_diffusion=0.1", "xsph_epsilon=0.5"])
    listed = load_experiment(DAM, TINY + ["terms=[{type: density_diffusion, delta: 0.1}, {type: xsph, epsilon: 0.5}]"])
    a, b = Simulation(short), Simulation(listed)
    assert [t.config for t in a.terms] == [t.config for t in b.terms]
    assert a.physics is b.physics  # the same compiled loops
    with pytest.raises(ExperimentError, match="density_diffusion = 0.1 and terms.0"):
        load_experiment(DAM, TINY + ["density_diffusion=0.1", "terms=[{type: density_diffusion}]"])


def test_no_term_leaves_the_position_correction_out():
    sim = Simulation(load_experiment(DAM, TINY + ["preset=paper"]))  # the paper's physics has no term
    assert sim.terms == [] and not sim.use_xsph and not sim.physics.position
    assert sim.state.extra.shape == (0, sim.state.n)


# ---- a third-party term ----------------------------------------------------------------------------
class _HandForce(Model):
    """The same uniform force written by hand: added to the fluid's acceleration after the rates
    (a Model subclass: the integrator calls the model's compute_rates)."""

    force = (0.0, 0.0)

    def compute_rates(self):
        super().compute_rates()
        fluid = self.state.kind == FLUID
        self.rates.acc[:, fluid] += np.asarray(self.force)[:, None]


def _final_snapshot(sim, path):
    sim.run()
    *_, (t, last) = read_snapshots(path)
    return t, last


def test_demo_body_force_term_equals_the_force_added_by_hand_bitwise(tmp_path, registry):
    assert registry.plugins["term"]["body_force"].source.startswith("sphframe-demo-plugin")
    force = (0.75, -0.5)
    runs = {}
    for name, overrides, cls in (
            ("term", [f"terms=[{{type: body_force, acceleration: [{force[0]}, {force[1]}]}}]"], Model),
            ("hand", [], _HandForce), ("none", [], Model)):
        path = tmp_path / f"{name}.h5"
        exp = load_experiment(DAM, TINY + overrides + [f"output.path={path}"])
        sim = Simulation(cls(exp))
        if cls is _HandForce:
            sim.force = force
        runs[name] = _final_snapshot(sim, path)
    (t1, a), (t2, b), (_, c) = runs["term"], runs["hand"], runs["none"]
    assert t1 == t2
    for key in ("pos", "vel", "rho", "pressure"):
        assert np.array_equal(a[key], b[key]), key
    fluid = a["kind"] == FLUID
    assert not np.array_equal(a["vel"], c["vel"])  # the force acts ...
    dv = (a["vel"][0, fluid] - c["vel"][0, fluid]).mean()
    assert 0.3 * force[0] * t1 < dv < 1.5 * force[0] * t1  # ... about a t on the horizontal velocity


def test_a_bad_body_force_is_reported_with_the_plugin_and_its_distribution():
    exp = load_experiment(DAM, TINY + ["terms=[{type: body_force, acceleration: [1, 2, 3]}]"])
    with pytest.raises(PluginBuildError, match=r"term plugin 'body_force' from sphframe-demo-plugin .*: build "
                       r"failed: ValueError: acceleration has 3 components; the run is 2D"):
        Simulation(exp)


# ---- term-owned fields -----------------------------------------------------------------------------
class _ProbeFieldsConfig(PluginConfig):
    type: Literal["test_fields"] = "test_fields"


class _ProbeFields(Term):
    """Owns ``tag`` (carried unchanged), ``dsum`` (pre-pass: sum_j m_j W_ij and the number of fluid
    neighbours), ``smooth`` (finish: the private sum of dsum_j V_j W_ij from the continuity pair
    function), and ``scratch`` (not saved); adds nothing to the rates."""

    type_name = "test_fields"
    Config = _ProbeFieldsConfig
    rates = ("continuity",)

    def fields(self, dim):
        return (FieldSpec("tag", initial=-1.0), FieldSpec("dsum", 2), FieldSpec("smooth"),
                FieldSpec("scratch", save=False, initial=7.0))

    def build(self, ctx, env):
        w = env.w
        DS, SM = env.rows["dsum"], env.rows["smooth"]

        @njit(inline="always")
        def pre_pair(acc, i, j, rx, ry, rz, r2, r, F, vx, vy, vz, rho_i, rho_j, m_j, P, fields):
            return acc[0] + P.mass[j] * w(r), acc[1] + 1.0

        @njit(inline="always")
        def pre_store(i, acc, P, fields):
            fields[DS, i] = acc[0]
            fields[DS + 1, i] = acc[1]

        @njit(inline="always")
        def continuity(i, j, rx, ry, rz, r2, r, F, vx, vy, vz, rho_i, rho_j, m_j, P, fields):
            return fields[DS, j] * P.vol[j] * w(r)

        @njit(inline="always")
        def finish(i, drho, ax, ay, az, ux, uy, uz, P, fields):
            fields[SM, i] = drho
            return 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0

        return TermFunctions(continuity=continuity, finish=finish,
                             prepass=PrePass(init=(0.0, 0.0), pair=pre_pair, store=pre_store))


def test_term_fields_are_allocated_permuted_saved_and_read_back(tmp_path):
    reg = build_registry()
    reg.register(_ProbeFields)
    path = tmp_path / "fields.h5"
    exp = make_experiment(registry=reg, name="fields", dx=0.02, terms=[{"type": "test_fields"}],
                          boundary={"type": "dynamic"}, viscosity={"type": "artificial"}, resort_every=1,
                          scene=[{"type": "tank", "lower": [0, 0], "upper": [0.3, 0.3]},
                                 {"type": "fluid_block", "lower": [0, 0], "upper": [0.16, 0.2]}],
                          time={"end": 0.03, "output_interval": 0.01}, output={"path": str(path)})
    sim = Simulation(exp, registry=reg)
    s = sim.state
    assert [(f.name, f.row, f.components) for f in sim.physics.fields] == [
        ("tag", 0, 1), ("dsum", 1, 2), ("smooth", 3, 1), ("scratch", 4, 1)]
    assert s.extra.shape == (5, s.n)
    assert np.all(sim.field("tag") == -1.0) and np.all(sim.field("scratch") == 7.0)
    sim.field("tag")[:] = s.pid * 2.0 + 1.0  # a value that follows the particle
    before = s.pid.copy()
    sim.sort_memory()
    assert not np.array_equal(s.pid, before)  # memory was permuted ...
    assert np.array_equal(sim.field("tag"), s.pid * 2.0 + 1.0)  # ... and the field with it
    result = sim.run()
    assert result.status == "completed" and result.steps > 10
    assert np.array_equal(sim.field("tag"), s.pid * 2.0 + 1.0)
    # the pre-pass and the finish of the last evaluation, against a brute-force computation
    sim.compute_rates()
    w, _ = sim.kernel.build(2, sim.ctx.h)
    fluid = np.flatnonzero(s.kind == FLUID)
    R = sim.ctx.support
    dsum = np.zeros((2, s.n))
    for i in fluid:
        d = np.hypot(*(s.pos[:, fluid] - s.pos[:, i:i + 1]))
        near = fluid[(d < R) & (fluid != i)]
        dsum[0, i] = sum(s.mass[j] * w(float(np.hypot(*(s.pos[:, i] - s.pos[:, j])))) for j in near)
        dsum[1, i] = len(near)
    np.testing.assert_allclose(sim.field("dsum")[:, fluid], dsum[:, fluid], rtol=1e-12)
    vol = s.mass / s.rho
    smooth = np.zeros(s.n)
    for i in fluid:
        d = np.hypot(*(s.pos[:, fluid] - s.pos[:, i:i + 1]))
        for j in fluid[(d < R) & (fluid != i)]:
            smooth[i] += dsum[0, j] * vol[j] * w(float(np.hypot(*(s.pos[:, i] - s.pos[:, j]))))
    np.testing.assert_allclose(sim.field("smooth")[fluid], smooth[fluid], rtol=1e-12)
    assert np.abs(smooth).max() > 0
    # snapshots: saved fields by particle id, the unsaved one left out
    snaps = list(read_snapshots(path))
    assert len(snaps) >= 3
    for _, data in snaps:
        assert np.array_equal(data["tag"], np.arange(s.n) * 2.0 + 1.0)
        assert data["dsum"].shape == (2, s.n) and data["smooth"].shape == (s.n,)
        assert "scratch" not in data
    assert np.abs(snaps[-1][1]["dsum"][0]).max() > 0


# ---- contract violations name the term ------------------------------------------------------------
class _BadConfig(PluginConfig):
    type: Literal["test_bad_term"] = "test_bad_term"


class _Bad(Term):
    type_name = "test_bad_term"
    Config = _BadConfig
    rates = ("momentum",)

    def build(self, ctx, env):
        @njit(inline="always")
        def continuity(i, j, rx, ry, rz, r2, r, F, vx, vy, vz, rho_i, rho_j, m_j, P, fields):
            return 0.0

        return TermFunctions(continuity=continuity)


def test_a_term_giving_an_undeclared_rate_is_refused_by_name():
    reg = build_registry()
    reg.register(_Bad)
    exp = make_experiment(registry=reg, name="bad", dx=0.02, terms=[{"type": "test_bad_term"}],
                          scene=[{"type": "tank", "lower": [0, 0], "upper": [0.3, 0.3]},
                                 {"type": "fluid_block", "lower": [0, 0], "upper": [0.16, 0.2]}],
                          time={"end": 0.01})
    with pytest.raises(PluginBuildError, match=r"term plugin 'test_bad_term' from user code.*build failed: "
                       r"ValueError: build\(\) gives a continuity pair function but rates"):
        Simulation(exp, registry=reg)


class _WallPairsConfig(PluginConfig):
    type: Literal["test_wall_pairs"] = "test_wall_pairs"


class _WallPairs(Term):
    """pairs = "all": counts, per fluid particle, the wall and paddle neighbours within the support
    in the main pass (``main``, through a private continuity sum and the finish) and in the pre-pass
    (``pre``)."""

    type_name = "test_wall_pairs"
    Config = _WallPairsConfig
    rates = ("continuity",)
    pairs = "all"

    def fields(self, dim):
        return (FieldSpec("main"), FieldSpec("pre"))

    def build(self, ctx, env):
        MAIN, PRE = env.rows["main"], env.rows["pre"]

        @njit(inline="always")
        def continuity(i, j, rx, ry, rz, r2, r, F, vx, vy, vz, rho_i, rho_j, m_j, P, fields):
            return 1.0 if P.kind[j] != FLUID else 0.0

        @njit(inline="always")
        def finish(i, drho, ax, ay, az, ux, uy, uz, P, fields):
            fields[MAIN, i] = drho
            return 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0

        @njit(inline="always")
        def pre_pair(acc, i, j, rx, ry, rz, r2, r, F, vx, vy, vz, rho_i, rho_j, m_j, P, fields):
            return (acc[0] + (1.0 if P.kind[j] != FLUID else 0.0),)

        @njit(inline="always")
        def pre_store(i, acc, P, fields):
            fields[PRE, i] = acc[0]

        return TermFunctions(continuity=continuity, finish=finish,
                             prepass=PrePass(init=(0.0,), pair=pre_pair, store=pre_store))


@pytest.mark.parametrize("boundary", ["repulsive", "dynamic"])
def test_a_term_on_all_pairs_sees_the_wall_particles(boundary):
    reg = build_registry()
    reg.register(_WallPairs)
    exp = make_experiment(registry=reg, name="walls", dx=0.02, terms=[{"type": "test_wall_pairs"}],
                          boundary={"type": boundary}, viscosity={"type": "artificial"},
                          scene=[{"type": "tank", "lower": [0, 0], "upper": [0.3, 0.3]},
                                 {"type": "fluid_block", "lower": [0, 0], "upper": [0.16, 0.2]}],
                          time={"end": 0.01}, output={"snapshots": False})
    sim = Simulation(exp, registry=reg)
    sim.compute_rates()
    s = sim.state
    fluid, walls = np.flatnonzero(s.kind == FLUID), np.flatnonzero(s.kind != FLUID)
    R = sim.ctx.support
    count = np.zeros(s.n)
    for i in fluid:
        count[i] = np.count_nonzero(np.hypot(*(s.pos[:, walls] - s.pos[:, i:i + 1])) < R)
    assert count.max() > 0
    assert np.array_equal(sim.field("main")[fluid], count[fluid])
    assert np.array_equal(sim.field("pre")[fluid], count[fluid])
