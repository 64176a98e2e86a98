"""Wave absorption: the damping zone (``sponge`` term) and active absorption at the piston (AWAS).

The sponge's rate is -k(x) v with k(x) = k_max s^p inside the zone and exactly nothing outside; the
AWAS correction law is U_c = -sqrt(g/h)(eta_m - eta_t); the piston's near field (the target) satisfies
the paddle's boundary condition; with AWAS on and no reflected wave the piston stays close to its
uncorrected motion; a piston with AWAS absent or disabled runs bit for bit as before.
validation/absorption.py measures the absorption itself (docs/records/validation.md, "Wave absorption")."""
from __future__ import annotations

import math

import numpy as np
import pytest

from sphframe.analysis import linear
from sphframe.experiment.config import ExperimentError, make_experiment
from sphframe.core.particles import FLUID
from sphframe.run.simulation import Simulation
from sphframe_plugins.awas import (ETA_M, ETA_T, STATE, U_CORR, X_CORR, Absorber, AwasConfig,
                                   absorbing_piston_kinematics, awas_gain, awas_velocity)
from sphframe_plugins.terms import sponge_coefficient
from sphframe_plugins.wavemakers import _ramp

DEPTH, PERIOD, HEIGHT, DX, FLAT = 0.2, 1.0, 0.04, 0.025, 3.0
SPONGE = {"type": "sponge", "x_start": 1.5, "length": 1.0, "strength": 10.0, "power": 2.0}


def flume(awas=None, terms=(), end=0.3, name="abs", **extra):
    wm = {"type": "piston", "x": 0.0, "period": PERIOD, "height": HEIGHT, "ramp_periods": 1}
    if awas is not None:
        wm["awas"] = awas
    fields = dict(time={"end": end, "output_interval": end}, output={"snapshots": False})
    fields.update(extra)
    return make_experiment(
        name=name, dx=DX, scene=[{"type": "flume", "still_water_level": DEPTH, "behind_paddle": 0.1,
                                  "segments": [{"type": "flat", "length": FLAT}]}],
        wavemakers=[wm], terms=list(terms), **fields)


# ---- the sponge ------------------------------------------------------------------------------------
def test_sponge_coefficient_formula():
    x = np.array([1.0, 1.5, 1.75, 2.0, 2.5, 3.0])
    k = sponge_coefficient(x, 1.5, 1.0, 10.0, 2.0)
    assert k == pytest.approx([0.0, 0.0, 10 * 0.25**2, 10 * 0.5**2, 10.0, 10.0], abs=0, rel=1e-15)
    cubic = sponge_coefficient(x, 1.5, 1.0, 10.0, 3.0)
    assert cubic[2] == pytest.approx(10 * 0.25**3, rel=1e-15)
    left = sponge_coefficient(x, 1.5, 1.0, 10.0, 2.0, direction=-1)
    assert left == pytest.approx([10 * 0.5**2, 0.0, 0.0, 0.0, 0.0, 0.0], rel=1e-15)


def _rates_with_velocity(sim):
    """The acceleration of every particle at a prescribed smooth velocity field (m/s^2)."""
    s = sim.state
    s.vel[0] = 0.1 * np.sin(2.0 * s.pos[0]) * (s.kind == FLUID)
    s.vel[1] = 0.05 * np.cos(3.0 * s.pos[0]) * (s.kind == FLUID)
    sim.compute_rates()
    return sim.rates.acc.copy(), s.pos.copy(), s.vel.copy(), s.kind.copy()


@pytest.fixture(scope="module")
def plain_rates():
    return _rates_with_velocity(Simulation(flume()))


def test_sponge_rate_is_minus_k_v_inside_and_nothing_outside(plain_rates):
    acc0, pos, vel, kind = plain_rates
    acc1, pos1, _, _ = _rates_with_velocity(Simulation(flume(terms=[SPONGE])))
    assert np.array_equal(pos, pos1)
    fluid = kind == FLUID
    k = sponge_coefficient(pos[0], SPONGE["x_start"], SPONGE["length"], SPONGE["strength"])
    inside = fluid & (k > 0)
    outside = fluid & (k == 0)
    assert inside.sum() > 100 and outside.sum() > 100
    assert np.array_equal(acc1[:, outside], acc0[:, outside])  # exactly nothing outside the zone
    expected = -k[inside] * vel[:, inside]
    got = acc1[:, inside] - acc0[:, inside]
    scale = np.abs(acc0[:, inside]).max()
    assert np.abs(got - expected).max() <= 1e-12 * scale
    assert np.abs(expected).max() > 0.1  # the test sees the term


def test_sponge_config_is_validated():
    with pytest.raises(ExperimentError, match="length"):
        Simulation(flume(terms=[{**SPONGE, "length": -1.0}]))


# ---- AWAS: the law, the target, the kinematics -----------------------------------------------------
def test_awas_law_absorbs_a_long_reflected_wave():
    """A long wave eta_r going to -x carries u = -sqrt(g/h) eta_r: the correction moves the piston with it."""
    g, h = 9.81, 0.4
    t = np.linspace(0.0, 10.0, 2001)
    eta_t = 0.04 * np.cos(5.0 * t)  # what the paddle generates
    eta_r = 0.013 * np.cos(5.0 * t + 0.7)  # a reflected wave arriving at the gauge
    uc = awas_velocity(eta_t + eta_r, eta_t, h, g)
    assert np.abs(uc - (-math.sqrt(g / h) * eta_r)).max() < 1e-15
    assert np.all(awas_velocity(eta_t, eta_t, h, g) == 0.0)  # nothing to absorb: no correction


def test_design_gain_is_the_piston_velocity_per_elevation_of_a_progressive_wave():
    """G = omega / m1: a piston of amplitude A makes a wave a = m1 A, its velocity amplitude is omega A =
    (omega / m1) a.  It tends to the shallow-water gain sqrt(g/h) for long waves and lies below it at kh ~ 1."""
    from sphframe.analysis import linear

    g, h = 9.81, 0.4
    # deep water: a piston makes H/S -> 2, so G -> omega / 2 (kh = 8 here)
    deep = 2 * math.pi / math.sqrt(g * 20.0)  # k = 20 1/m
    assert awas_gain("design", h, deep, g) == pytest.approx(math.pi / deep, rel=1e-5)
    for period, kh_expected in ((1.2685, 1.2), (40.0, None)):
        k = float(linear.wavenumber(period, h, g))
        G = awas_gain("design", h, period, g)
        if kh_expected:
            assert k * h == pytest.approx(kh_expected, rel=1e-3)
            print(f"kh = {k * h:.3f}: design gain {G:.4f} 1/s, shallow-water {math.sqrt(g / h):.4f} 1/s "
                  f"(ratio {G / math.sqrt(g / h):.4f})")
            assert G < 0.9 * math.sqrt(g / h)
        else:
            assert G == pytest.approx(math.sqrt(g / h), rel=2e-3)  # kh = 0.05: the long-wave limit
    assert awas_gain("shallow_water", h, 1.0, g) == math.sqrt(g / h)
    assert awas_velocity(0.01, 0.0, h, g, gain=2.0) == pytest.approx(-0.02)


class _Clock:
    time = 0.0


def _synthetic_absorber(config, eta_measured, depth, period):
    """An Absorber whose gauge reads ``eta_measured(t)`` (m) and whose target is 0.04 cos wt (m)."""
    ab = Absorber.__new__(Absorber)
    w = 2 * math.pi / period
    ab.x_face, ab.depth, ab.g, ab.t0, ab.start, ab.offset, ab._d0 = 0.0, depth, 9.81, 0.0, period, 0.05, 0.4
    ab.gain = awas_gain(config.gain, depth, period)
    ab.tau = config.drift_periods * period if config.drift_periods is not None else math.inf
    ab.tau_mean = config.mean_periods * period if config.mean_periods is not None else None
    ab.target = lambda t: 0.04 * math.cos(w * t)
    ab.thickness = lambda sim, x: ab._d0 + eta_measured(sim.time)
    ab.kinematics = absorbing_piston_kinematics(_njit_signal(lambda t: (0.0, 0.0)), _ramp(0.0), 0.0)
    return ab


@pytest.mark.parametrize("mean_periods", [2.0, None])
def test_awas_update_on_a_synthetic_signal(mean_periods):
    """The per-step update: a reflected wave r cos(wt + phi) on top of the target and a mean set-down b
    at the gauge.  After the running mean has settled U_c is the law's -sqrt(g/h) r cos(wt + phi) (to
    the filters' phase lead) and X_c stays bounded; without the running mean, b drives the piston off."""
    depth, period, r, b = 0.4, 1.27, 0.01, -0.002
    w, gain = 2 * math.pi / period, math.sqrt(9.81 / depth)
    eta_m = lambda t: 0.04 * math.cos(w * t) + b + r * math.cos(w * t + 0.7)
    ab = _synthetic_absorber(AwasConfig(mean_periods=mean_periods), eta_m, depth, period)
    clock, state = _Clock(), np.zeros(len(STATE))
    rows = []
    for n in range(int(20 * period / 1e-3)):
        clock.time = n * 1e-3
        ab.update(clock, state)
        rows.append((clock.time, state[X_CORR], state[U_CORR]))
    t, xc, uc = np.array(rows).T
    assert np.all(uc[t < period] == 0.0)  # not before the start
    late = t > 10 * period
    law = -gain * r * np.cos(w * t[late] + 0.7)
    if mean_periods is None:
        assert abs(xc[-1]) > 0.1  # the set-down, integrated: the piston walks off
        return
    assert np.abs(uc[late] - law).max() < 0.12 * gain * r  # the running mean's 4.5 degree lead
    assert np.abs(xc).max() < 3 * gain * r / w


def test_piston_near_field_satisfies_the_paddle_condition():
    """Progressive + evanescent modes of piston_near_field give a uniform horizontal velocity on the face
    (to the series' truncation), and the progressive part is Biesel's H/S."""
    g, h, T = 9.81, 0.4, 1.27
    w = 2 * math.pi / T
    k, TT, E0 = linear.piston_near_field(w, h, 0.0, g)
    assert TT == pytest.approx(linear.piston_transfer(k * h), rel=1e-14)
    kn = linear.evanescent_wavenumbers(w, h, 4000, g)
    q = kn * h
    assert np.all(np.abs(w**2 + g * kn * np.tan(q)) < 1e-9 * (w**2 + g * kn))  # roots to rounding
    En = 4 * np.sin(q) ** 2 / (np.sin(2 * q) + 2 * q)
    assert E0 == pytest.approx(En.sum(), rel=1e-12)
    for z in (-0.35, -0.2, -0.05):
        u = g / w**2 * (TT * k * np.cosh(k * (z + h)) / np.cosh(k * h) - np.sum(En * kn * np.cos(kn * (z + h)) / np.cos(q)))
        assert u == pytest.approx(1.0, abs=1e-7)  # u / (A w cos wt)
    # the near field dies out as exp(-k_1 x): below 10 % of E(0) a depth from the face, 1 % at two
    assert linear.piston_near_field(w, h, h, g)[2] < 0.1 * E0
    assert linear.piston_near_field(w, h, 2 * h, g)[2] < 0.01 * E0


def test_irregular_target_is_the_sum_of_the_components_near_fields():
    """irregular_piston's AWAS target on its grid equals the direct sum over the components of
    A_n [T_n cos(w_n t + phi_n - k_n x) + E_n(x) sin(w_n t + phi_n)]."""
    from sphframe.core.context import BuildContext
    from sphframe_plugins.wavemakers import IrregularPiston, compile_signal, spectral_target

    wm = IrregularPiston(IrregularPiston.Config(spectrum="jonswap", hm0=0.05, tp=1.5, seed=3, n_components=40,
                                                awas={}))
    ctx = BuildContext(dim=2, dx=0.02, h=0.03, rho0=1000.0, c0=20.0, gamma=7.0, gravity=(0.0, -9.81, 0.0),
                       still_water_level=0.4, depth=0.4, support=0.06)
    sig, depth = wm.paddle_signal(ctx)
    x = 0.07
    eta = compile_signal(spectral_target(sig, depth, 9.81, x))
    c = sig.components
    w = 2 * math.pi * c.frequencies
    k, T, E = linear.piston_near_field(w, depth, x, 9.81)
    A = c.amplitudes / T
    for t in (0.0, 1.234, 17.5, 50.0):
        direct = np.sum(A * (T * np.cos(w * t + c.phases - k * x) + E * np.sin(w * t + c.phases)))
        assert eta(t)[0] == pytest.approx(direct, abs=1e-6 * c.amplitudes.sum())
    X = compile_signal(sig)  # the same phases as the paddle's displacement
    assert X(1.234)[0] == pytest.approx(np.sum(A * np.sin(w * 1.234 + c.phases)), abs=1e-6 * A.sum())


def test_absorbing_kinematics_add_the_state():
    @_njit_signal
    def signal(t):
        return 0.03 * math.sin(5.0 * t), 0.15 * math.cos(5.0 * t)

    kin = absorbing_piston_kinematics(signal, _ramp(0.0), 0.5)
    state = np.array([2.0, 0.004, -0.01, 0.0, 0.0])
    x, y, z, u, v, w, nx, ny, nz = kin(2.3, 1.0, 0.2, 0.0, state)
    assert x == pytest.approx(1.0 + 0.03 * math.sin(5.0 * 1.8) + 0.004 - 0.01 * 0.3, rel=1e-14)
    assert u == pytest.approx(0.15 * math.cos(5.0 * 1.8) - 0.01, rel=1e-14)
    assert (y, v, nx, ny) == (0.2, 0.0, 1.0, 0.0)


def _njit_signal(f):
    from numba import njit

    return njit(inline="always")(f)


def test_awas_config_is_validated():
    with pytest.raises(ExperimentError, match="second_order"):
        make_experiment(name="x", dx=DX, scene=[{"type": "flume", "still_water_level": DEPTH,
                                                 "segments": [{"type": "flat", "length": FLAT}]}],
                        wavemakers=[{"type": "piston", "period": 1.0, "height": 0.01, "second_order": True,
                                     "awas": {}}])
    with pytest.raises(ExperimentError, match="gauge_offset"):
        flume(awas={"gauge_offset": -0.1})


# ---- runs ------------------------------------------------------------------------------------------
def test_awas_without_reflection_stays_near_the_uncorrected_motion():
    """No wave comes back within the run (the front reaches the end wall at 2.5 T, its reflection the paddle
    after 5 T): after the ramp the correction is only the mismatch of the generated wave with the linear
    target, a part of the stroke."""
    end = 2.5 * PERIOD
    sim = Simulation(flume(awas={"enabled": True}, end=end))
    rec = []
    sim.on_step = lambda: rec.append((sim.time, *sim._paddle_state[0][[X_CORR, U_CORR, ETA_M, ETA_T]]))
    sim.run(write=False)
    t, xc, uc, eta_m, eta_t = np.array(rec).T
    amp = sim.wavemakers[0].design(sim.ctx).amplitude
    on = t >= PERIOD
    assert np.all(xc[t < PERIOD - 1e-9] == 0.0)  # AWAS starts after the one-period ramp
    assert np.abs(uc[on]).max() > 0.0  # it is on
    late = t >= 1.5 * PERIOD
    rms = np.sqrt(np.mean((eta_m[late] - eta_t[late]) ** 2))
    print(f"AWAS without reflection: max |X_c| / A = {np.abs(xc).max() / amp:.3f}, rms(eta_m - eta_t) after "
          f"1.5 T / (H/2) = {rms / (HEIGHT / 2):.3f}")
    # measured 0.53 A and 0.24 (H/2) at this coarse H/dx = 1.6 (docs/records/validation.md, "Wave absorption"); with
    # the correction's sign flipped max |X_c| reaches 1.31 A within the run and the test fails
    assert np.abs(xc).max() < amp
    assert rms < 0.35 * HEIGHT / 2  # the gauge in front of the face sees the target wave


def _final_state(exp):
    sim = Simulation(exp)
    sim.run(write=False)
    s = sim.state
    inv = np.argsort(s.pid)
    return s.pos[:, inv], s.vel[:, inv], s.rho[inv]


def test_runs_without_awas_are_bit_identical():
    a = _final_state(flume(end=0.1))
    b = _final_state(flume(awas={"enabled": False, "start_time": 0.0}, end=0.1))  # would act from t = 0
    for x, y in zip(a, b):
        assert np.array_equal(x, y)


class _Crash(Exception):
    pass


def test_a_resumed_awas_run_is_bit_for_bit(tmp_path):
    """The AWAS state is in the checkpoint: a run cut after its checkpoint and resumed ends where the run
    without a cut ends (AWAS acting from t = 0, so the state matters)."""
    def exp(out):
        return flume(awas={"start_time": 0.0}, time={"end": 0.12, "output_interval": 0.04},
                     output={"path": str(out), "snapshots": True}, checkpoint={"interval": 0.05})

    ref = Simulation(exp(tmp_path / "ref.h5"))
    ref.run()

    class CutAt(Simulation):
        def on_step(self):
            if self.time >= 0.07:
                raise _Crash

    with pytest.raises(_Crash):
        CutAt(exp(tmp_path / "cut.h5")).run()
    sim = Simulation(exp(tmp_path / "cut.h5"))
    assert sim.run(resume=True).status == "completed"
    assert np.abs(ref._paddle_state[0][X_CORR]) > 0.0
    assert np.array_equal(sim._paddle_state, ref._paddle_state)
    a, b = np.argsort(ref.state.pid), np.argsort(sim.state.pid)
    assert np.array_equal(ref.state.pos[:, a], sim.state.pos[:, b])
    assert np.array_equal(ref.state.vel[:, a], sim.state.vel[:, b])
