"""A linear standing wave in a closed tank (no paddle) keeps its amplitude with the wave-propagation
settings documented in docs/records/validation.md (Wendland C2 kernel, h = 1.1 sqrt(2) dx, dynamic walls,
delta-SPH), at h/dx = 10.  The measure is the projection of the velocity field on the wave's mode,
so it does not depend on how a gauge reads a surface only half a particle spacing high."""
import math

import numpy as np

from sphframe.experiment.config import make_experiment
from sphframe.run.simulation import Simulation

H, KH, A = 0.4, 1.2, 0.02
K = KH / H
L = 2 * math.pi / K
OMEGA = math.sqrt(9.81 * K * math.tanh(KH))
T = 2 * math.pi / OMEGA


def _mode(s):
    f = s.kind == 0
    x, z = s.pos[0, f], s.pos[1, f] - H
    return f, (np.cosh(K * (z + H)) / np.sinh(KH) * np.sin(K * x),
               -np.sinh(K * (z + H)) / np.sinh(KH) * np.cos(K * x))


def _modal_amplitude(s):
    f, (mx, mz) = _mode(s)
    m = s.mass[f]
    return np.sum(m * (s.vel[0, f] * mx + s.vel[1, f] * mz)) / np.sum(m * (mx * mx + mz * mz)) / (A * OMEGA)


def test_standing_wave_keeps_its_amplitude():
    exp = make_experiment(
        name="standing_wave", dx=H / 10, kernel={"type": "wendland_c2"}, h_factor=1.1,
        boundary={"type": "dynamic"}, density_diffusion=0.1, viscosity={"type": "artificial", "alpha": 0.01},
        scene=[{"type": "tank", "lower": [0, 0], "upper": [L, 2 * H]},
               {"type": "fluid_block", "lower": [0, 0], "upper": [L, H]}],
        time={"end": 2.0}, relaxation={"duration": 2.0}, output={"snapshots": False})
    sim = Simulation(exp)
    sim.run(write=False)  # settle at rest
    sim.exp.relaxation.duration = 0.0
    f, (mx, mz) = _mode(sim.state)
    sim.state.vel[0, f] = A * OMEGA * mx
    sim.state.vel[1, f] = A * OMEGA * mz
    t0, amps, times = sim.time, [], []
    for n in range(1, 2 * 24 + 1):  # two periods, 24 samples each
        sim.exp.time.end = t0 + n * T / 24
        sim.run(write=False)
        amps.append(_modal_amplitude(sim.state))
        times.append(sim.time - t0)
    amps, times = np.array(amps), np.array(times)
    second = np.abs(amps[times > T]).max()
    # the wave oscillates at the linear-theory period (to 5 %: the settled depth is a little less) ...
    crossings = times[1:][np.sign(amps[1:]) != np.sign(amps[:-1])]
    assert len(crossings) >= 3
    half = np.diff(crossings).mean()
    assert abs(half / (T / 2) - 1) < 0.05, f"half period {half:.3f} s vs {T / 2:.3f} s"
    # ... and keeps > 80 % of its amplitude into the second period (measured 0.88; the paper's
    # quadratic kernel with repulsive walls keeps 0.70 and has lost half by the third period)
    assert second > 0.8, f"modal amplitude in the second period {second:.3f}"
