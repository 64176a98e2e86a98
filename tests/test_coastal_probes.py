"""Coastal probes (plugins/coastal_probes.py): overtopping counts exact volumes on a hand-moved
particle stream (hovering particles, crossings below the crest level, wall particles, memory
re-sorting); the wall force reproduces hydrostatics on vertical and sloping walls; a real still-water
run checks the probes through the experiment file path (registry, pid re-sorting, sim.pressure())."""
import math
from types import SimpleNamespace

import numpy as np
import pytest

from sphframe.core.particles import FLUID, PADDLE, WALL, ParticleArrays
from sphframe_plugins.coastal_probes import Monitor, Overtopping, WallForce

RHO0, G = 1000.0, 9.81


class FakeSim:
    """The parts of a Simulation the probes use: state, ctx, time, pressure()."""

    def __init__(self, pos, kind, mass, rho=None, dx=0.0125, pressure=None, dim=2):
        n = pos.shape[1]
        s = ParticleArrays.empty(dim, n)
        s.pos[:] = pos
        s.kind[:] = kind
        s.mass[:] = mass
        s.rho[:] = RHO0 if rho is None else rho
        self.state = s
        self.ctx = SimpleNamespace(dim=dim, dx=dx, h=0.92 * math.sqrt(dim) * dx, rho0=RHO0, c0=20.0, g=G)
        self.time = 0.0
        self._pressure = pressure

    def pressure(self):
        return self._pressure(self.state)

    def shuffle(self, rng):
        """Permute every per-particle array, as the simulation's memory re-sorting does."""
        order = rng.permutation(self.state.n)
        for name in self.state.PER_PARTICLE:
            a = getattr(self.state, name)
            setattr(self.state, name, np.ascontiguousarray(a[..., order]))

    def place(self, pid_positions):
        """Set the positions of particles by permanent id: {pid: (x, y)}."""
        where = {int(p): i for i, p in enumerate(self.state.pid)}
        for pid, xy in pid_positions.items():
            self.state.pos[:, where[pid]] = xy


# ---------------------------------------------------------------------------------------------------
# overtopping on a synthetic particle stream
XC, YMIN = 1.0, 0.5


def _stream(rng, direction=1):
    """Particles by group (pids) with start positions; x is mirrored for direction -1."""
    groups = {
        "A": list(range(0, 10)),  # cross landward once, above the crest level
        "B": list(range(10, 15)),  # hover: landward, back, landward, back, landward
        "C": list(range(15, 19)),  # cross landward below y_min: never counted
        # paths that cross the section above y_min (counted) or below it (not counted), starting
        # below or above y_min: the crossing height is interpolated between the two samples
        "D": [19, 28],
        "E": [20, 29],
        "F": list(range(21, 24)),  # wall / paddle particles moved across: ignored
        "L": list(range(24, 28)),  # start landward; go back seaward at frame 4 (net: subtracted)
    }
    n = 30
    pos = np.zeros((2, n))
    pos[0, :] = XC - 0.05
    pos[1, :] = YMIN + 0.1 + 0.01 * np.arange(n)
    pos[1, groups["C"]] = YMIN - 0.2
    pos[:, 19] = (XC - 0.01, YMIN - 0.005)  # -> (XC + 0.01, YMIN + 0.015): crosses at YMIN + 0.005
    pos[:, 28] = (XC - 0.01, YMIN + 0.015)  # -> (XC + 0.01, YMIN - 0.005): crosses at YMIN + 0.005
    pos[:, 20] = (XC - 0.01, YMIN + 0.005)  # -> (XC + 0.01, YMIN - 0.015): crosses at YMIN - 0.005
    pos[:, 29] = (XC - 0.01, YMIN - 0.015)  # -> (XC + 0.01, YMIN + 0.005): crosses at YMIN - 0.005
    pos[0, groups["L"]] = XC + 0.3
    kind = np.full(n, FLUID, np.int8)
    kind[21], kind[22], kind[23] = WALL, WALL, PADDLE
    mass = RHO0 * 0.0125**2 * (1.0 + 0.05 * rng.random(n))  # unequal particle volumes
    return groups, pos, kind, mass


def _frames(groups, pos0):
    """Positions of the moved particles in each frame (pid -> (x, y)), after frame 0 = start."""
    land, sea = XC + 0.02, XC - 0.02
    B = groups["B"]
    y = {p: pos0[1, p] for p in range(pos0.shape[1])}
    frames = [
        {**{p: (land, y[p]) for p in groups["A"]}, **{p: (land, y[p]) for p in B},
         **{p: (land, y[p]) for p in groups["C"]}, 19: (XC + 0.01, YMIN + 0.015),
         28: (XC + 0.01, YMIN - 0.005), 20: (XC + 0.01, YMIN - 0.015), 29: (XC + 0.01, YMIN + 0.005),
         **{p: (land, y[p]) for p in groups["F"]}},
        {p: (sea, y[p]) for p in B},
        {p: (XC + 1e-4, y[p]) for p in B},
        {**{p: (XC, y[p]) for p in B}, **{p: (XC, y[p]) for p in groups["L"]}},  # exactly on: seaward
        {**{p: (land + 0.3, y[p]) for p in B}, **{p: (land, y[p]) for p in groups["A"]}},
    ]
    return frames


def _run_stream(count, direction, seed):
    rng = np.random.default_rng(seed)
    groups, pos, kind, mass = _stream(rng, direction)
    frames = _frames(groups, pos)
    mirror = (lambda x: 2 * XC - x) if direction == -1 else (lambda x: x)
    pos = pos.copy()
    pos[0] = mirror(pos[0])
    sim = FakeSim(pos, kind, mass)
    probe = Overtopping(Overtopping.Config(x=XC, y_min=YMIN, direction=direction, count=count, interval=0.1))
    probe.setup(sim)
    vol = mass / RHO0
    V = {g: vol[ids].sum() for g, ids in groups.items()}
    rows = [probe.sample(sim)]
    for k, frame in enumerate(frames, start=1):
        sim.shuffle(rng)
        sim.time = 0.1 * k
        sim.place({p: (mirror(x), y) for p, (x, y) in frame.items()})
        rows.append(probe.sample(sim))
    return np.array(rows), V, groups


@pytest.mark.parametrize("direction", [1, -1])
def test_overtopping_net_counts_each_particle_once(direction):
    rows, V, groups = _run_stream("net", direction, seed=3)
    nA, nB, nL = len(groups["A"]), len(groups["B"]), len(groups["L"])
    # expected net volume after each frame: A + B + D cross; B goes back, over, back (on the line
    # counts seaward), over again; L (started landward) goes back seaward at frame 4
    expected_v = [0.0,
                  V["A"] + V["B"] + V["D"],
                  V["A"] + V["D"],
                  V["A"] + V["B"] + V["D"],
                  V["A"] + V["D"] - V["L"],
                  V["A"] + V["B"] + V["D"] - V["L"]]
    nD = len(groups["D"])
    expected_n = [0, nA + nB + nD, nA + nD, nA + nB + nD, nA + nD - nL, nA + nB + nD - nL]
    np.testing.assert_allclose(rows[:, 0], expected_v, rtol=0, atol=1e-15)
    np.testing.assert_array_equal(rows[:, 1], expected_n)
    # rate = volume change / time since the previous sample
    np.testing.assert_allclose(rows[1:, 2], np.diff(expected_v) / 0.1, rtol=1e-9, atol=1e-13)
    # seaward crossings above y_min: B twice, L once
    assert rows[-1, 3] == 2 * nB + nL


def test_overtopping_first_mode_never_recounts():
    rows, V, groups = _run_stream("first", 1, seed=5)
    first = V["A"] + V["B"] + V["D"]
    np.testing.assert_allclose(rows[:, 0], [0.0] + [first] * 5, rtol=0, atol=1e-15)
    n = len(groups["A"]) + len(groups["B"]) + len(groups["D"])
    np.testing.assert_array_equal(rows[:, 1], [0] + [n] * 5)


def test_overtopping_without_level_counts_whole_section():
    rng = np.random.default_rng(0)
    groups, pos, kind, mass = _stream(rng)
    sim = FakeSim(pos, kind, mass)
    probe = Overtopping(Overtopping.Config(x=XC))
    probe.setup(sim)
    probe.sample(sim)
    sim.place(_frames(groups, pos)[0])
    v, n, _, _ = probe.sample(sim)
    moved = groups["A"] + groups["B"] + groups["C"] + groups["D"] + groups["E"]  # all fluid that crossed
    assert n == len(moved)
    assert v == pytest.approx(mass[moved].sum() / RHO0, rel=1e-14)


# ---------------------------------------------------------------------------------------------------
# wall force against hydrostatics on synthetic lattices (pressure given exactly)
DX, H_W, W = 0.0125, 0.3, 0.4


def _lattice(x_max, keep=None, jitter=0.0, seed=0):
    xs = (np.arange(int(round(x_max / DX))) + 0.5) * DX
    ys = (np.arange(int(round(H_W / DX))) + 0.5) * DX
    X, Y = np.meshgrid(xs, ys)
    pos = np.vstack([X.ravel(), Y.ravel()])
    if keep is not None:
        pos = pos[:, keep(pos)]
    pos = pos + jitter * DX * np.random.default_rng(seed).uniform(-1, 1, pos.shape)
    n = pos.shape[1]
    return FakeSim(pos, np.zeros(n, np.int8), np.full(n, RHO0 * DX * DX), dx=DX,
                   pressure=lambda s: RHO0 * G * (H_W - s.pos[1]))


def _force(sim, **cfg):
    probe = WallForce(WallForce.Config(**cfg))
    probe.setup(sim)
    return dict(zip(probe.columns(), probe.sample(sim)))


@pytest.mark.parametrize("jitter", [0.0, 0.2])
def test_wall_force_hydrostatic_tank(jitter):
    sim = _lattice(W, jitter=jitter)
    F = RHO0 * G * H_W**2 / 2
    # left wall walked downwards (fluid on the left = +x): the water pushes it towards -x
    left = _force(sim, p0=[0.0, 1.5 * H_W], p1=[0.0, 0.0], moment_about=[0.0, 0.0])
    assert left["force_x"] == pytest.approx(-F, rel=2e-3)
    assert left["force_y"] == 0.0
    assert left["normal_force"] == pytest.approx(F, rel=2e-3)
    assert left["centre_y"] == pytest.approx(H_W / 3, rel=5e-3)
    assert left["centre_x"] == pytest.approx(0.0, abs=1e-12)
    assert left["moment"] == pytest.approx(F * H_W / 3, rel=5e-3)  # (0, H/3) x (-F, 0)
    assert left["max_pressure"] == pytest.approx(RHO0 * G * H_W, rel=0.02)
    assert left["wetted_length"] == pytest.approx(H_W, abs=DX)
    right = _force(sim, p0=[W, 0.0], p1=[W, 1.5 * H_W])
    assert right["force_x"] == pytest.approx(F, rel=2e-3)
    bottom = _force(sim, p0=[0.0, 0.0], p1=[W, 0.0])
    assert bottom["force_y"] == pytest.approx(-RHO0 * G * H_W * W, rel=2e-3)
    assert bottom["centre_x"] == pytest.approx(W / 2, rel=1e-3)
    dry = _force(sim, p0=[0.0, 1.5 * H_W], p1=[0.0, H_W + 3 * DX])
    assert dry["normal_force"] == 0.0 and math.isnan(dry["centre_y"])


def test_wall_force_sloping_face_needs_the_wall_extrapolation():
    """1:2 face from (0.2, 0): the hydrostatic gradient has a component normal to the face, so the
    pressure must be carried from the sampling line (offset h) to the face."""
    t = np.array([2.0, 1.0]) / math.sqrt(5.0)
    n = np.array([-t[1], t[0]])

    def wet(p):
        d = (p[0] - 0.2) * n[0] + p[1] * n[1]
        return (d >= 0.45 * DX) | (p[0] < 0.2 - 0.45 * DX)

    sim = _lattice(1.2, keep=wet, jitter=0.1)
    F = RHO0 * G * H_W**2 / 2 * math.sqrt(5.0)  # rho g H^2 / (2 sin alpha)
    seg = dict(p0=[0.2, 0.0], p1=[0.2 + 2 * 0.45, 0.45])
    r = _force(sim, **seg)
    assert r["normal_force"] == pytest.approx(F, rel=5e-3)
    assert r["force_x"] == pytest.approx(-n[0] * F, rel=5e-3)  # landward push ...
    assert r["force_y"] == pytest.approx(-n[1] * F, rel=5e-3)  # ... and down on the face
    assert r["centre_y"] == pytest.approx(H_W / 3, rel=0.01)
    on_line = _force(sim, **seg, extrapolate=False)
    assert on_line["normal_force"] < 0.95 * F  # the pressure a distance h into the water is lower


def test_wall_force_rejects_3d():
    sim = FakeSim(np.zeros((3, 1)), np.zeros(1, np.int8), np.ones(1), dim=3)
    with pytest.raises(ValueError, match="2D"):
        WallForce(WallForce.Config(p0=[0, 0], p1=[0, 1])).setup(sim)


def test_monitor_on_synthetic_state():
    pos = np.zeros((2, 6))
    kind = np.array([0, 0, 0, 1, 1, 2], np.int8)
    sim = FakeSim(pos, kind, np.array([1.0, 2.0, 3.0, 9.0, 9.0, 9.0]),
                  rho=np.array([990.0, 1000.0, 1010.0, 2000.0, 500.0, 1000.0]))
    sim.state.vel[:, 1] = (3.0, 4.0)
    sim.state.vel[:, 3] = (30.0, 40.0)  # wall: ignored
    m = Monitor()
    m.setup(sim)
    row = dict(zip(m.columns(), m.sample(sim)))
    assert (row["n_fluid"], row["n_wall"], row["n_paddle"]) == (3, 2, 1)
    assert row["fluid_mass"] == 6.0 and row["max_speed"] == 5.0
    assert row["max_speed_over_c0"] == pytest.approx(5.0 / 20.0)
    assert (row["rho_min"], row["rho_max"]) == (990.0, 1010.0)


# ---------------------------------------------------------------------------------------------------
# a real still-water run (same set-up as test_still_water's dynamic tank: the compiled physics is shared)
TANK_W, TANK_H, TANK_DX = 0.4, 0.3, 0.0125
SECTION = 16.5 * TANK_DX  # exactly on the initial lattice column at x = 0.20625 m: it jiggles across


@pytest.fixture(scope="module")
def still_run(tmp_path_factory):
    from sphframe.experiment.config import make_experiment
    from sphframe.run.simulation import Simulation

    out = tmp_path_factory.mktemp("coastal") / "still.h5"
    top = 1.5 * TANK_H
    exp = make_experiment(
        name="still_water", dx=TANK_DX, sound_speed_coefficient=10.0, shepard_every=30,
        scene=[{"type": "tank", "lower": [0, 0], "upper": [TANK_W, top]},
               {"type": "fluid_block", "lower": [0, 0], "upper": [TANK_W, TANK_H]}],
        boundary={"type": "dynamic"}, viscosity={"type": "artificial", "alpha": 0.1},
        probes=[{"type": "wall_force", "name": "left", "p0": [0, top], "p1": [0, 0], "interval": 0.02},
                {"type": "wall_force", "name": "right", "p0": [TANK_W, 0], "p1": [TANK_W, top],
                 "interval": 0.02},
                {"type": "wall_force", "name": "bottom", "p0": [0, 0], "p1": [TANK_W, 0], "interval": 0.02},
                {"type": "monitor", "interval": 0.05},
                {"type": "overtopping", "name": "net", "x": SECTION, "interval": 0.005},
                {"type": "overtopping", "name": "first", "x": SECTION, "count": "first", "interval": 0.005}],
        time={"end": 1.0, "output_interval": 0.5}, output={"path": str(out)})
    sim = Simulation(exp)
    sim.run()
    return sim, out


def _probe(out, name):
    from sphframe.run.output import read_probe

    cols, data = read_probe(out, name)
    return {c: data[:, k] for k, c in enumerate(cols)}


def test_wall_force_real_run_hydrostatic(still_run):
    sim, out = still_run
    F = RHO0 * G * TANK_H**2 / 2
    left, right, bottom = (_probe(out, n) for n in ("left", "right", "bottom"))
    weight = _probe(out, "monitor")["fluid_mass"][0] * G
    # initial state: exactly hydrostatic pressures on the lattice
    assert -left["force_x"][0] == pytest.approx(F, rel=2e-3)
    assert left["centre_y"][0] == pytest.approx(TANK_H / 3, rel=5e-3)
    assert -bottom["force_y"][0] == pytest.approx(RHO0 * G * TANK_H * TANK_W, rel=2e-3)
    # after the start-up transient: hydrostatic within the SPH pressure field's accuracy next to
    # dynamic walls (a few % high, oscillating acoustically), left-right symmetric
    late = left["time"] >= 0.25
    fl, fr, fb = -left["force_x"][late].mean(), right["force_x"][late].mean(), -bottom["force_y"][late].mean()
    assert fl == pytest.approx(F, rel=0.08)
    assert fr == pytest.approx(fl, rel=0.02)
    assert fb == pytest.approx(weight, rel=0.08)
    assert np.all(left["force_y"] == 0.0) and np.all(bottom["force_x"] == 0.0)
    assert left["centre_y"][late].mean() == pytest.approx(TANK_H / 3, rel=0.06)


def test_monitor_real_run(still_run):
    sim, out = still_run
    m = _probe(out, "monitor")
    n_fluid = round(TANK_W / TANK_DX) * round(TANK_H / TANK_DX)
    assert np.all(m["n_fluid"] == n_fluid) and np.all(m["n_paddle"] == 0)
    assert np.all(m["n_wall"] == sim.state.count(WALL))
    np.testing.assert_allclose(m["fluid_mass"], sim.state.mass[sim.state.kind == FLUID].sum(), rtol=1e-12)
    assert m["max_speed"].max() < 0.1 * math.sqrt(G * TANK_H)
    assert RHO0 * 0.99 < m["rho_min"].min() and m["rho_max"].max() < RHO0 * 1.03


def test_overtopping_real_run_net_equals_state_change(still_run):
    """Particles of the column on the section jiggle across it, back and forth, while memory is
    re-sorted: the net count must equal the change of the landward population, by pid."""
    sim, out = still_run
    net, first = (next(p for p in sim.probes if p.name == n) for n in ("net", "first"))
    v_net, n_net, _, back = net.sample(sim)  # one more sample at the final state
    v_first, n_first, _, _ = first.sample(sim)
    s = sim.state
    f = s.kind == FLUID
    now = s.pos[0] > SECTION
    start = s.pos0[0] > SECTION  # pos0: initial (rest) positions, re-sorted with the particles
    gained = f & now & ~start
    lost = f & ~now & start
    assert back > 10, "the test needs particles that cross back and forth"
    assert n_net == gained.sum() - lost.sum()
    assert v_net == pytest.approx((s.mass[gained].sum() - s.mass[lost].sum()) / RHO0, abs=1e-15)
    # first mode: every particle that started seaward and is landward now was counted once
    assert n_first >= gained.sum() and n_first <= (f & ~start).sum()
    series = _probe(out, "first")["cumulative_volume"]
    assert np.all(np.diff(series) >= 0.0)


def test_probes_registered(registry):
    for name in ("overtopping", "wall_force", "monitor"):
        assert name in registry.names("probe")
