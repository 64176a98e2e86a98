"""A probe written in user code: the centre of mass of the water, recorded through the Python API.

    python examples/custom_probe.py            # runs the dam break for 0.1 s and prints the track

Subclass :class:`sphframe.Probe`, give it a config model (inheriting :class:`sphframe.ProbeConfig`
gives it ``name`` and ``interval``), and pass an instance to :class:`sphframe.Simulation`
(docs/plugins.md says what ``sim`` offers).  ``sample`` runs every ``interval`` seconds of simulated time, not
every step, so plain numpy is fine here; put heavy per-particle work in an ``@njit`` function.
"""
from __future__ import annotations

from pathlib import Path
from typing import Literal

import numpy as np

import sphframe


class CentreOfMassConfig(sphframe.ProbeConfig):  # name (default the type) and interval (s)
    type: Literal["centre_of_mass"] = "centre_of_mass"


class CentreOfMass(sphframe.Probe):
    """Centre of mass of the fluid (m)."""

    type_name = "centre_of_mass"
    Config = CentreOfMassConfig

    def columns(self):
        return ["x", "y"]

    def units(self):
        return ["m", "m"]

    def setup(self, sim):
        self._fluid_mass = float(sim.state.mass[sim.state.kind == 0].sum())

    def sample(self, sim):
        s = sim.state
        fluid = s.kind == 0
        m = s.mass[fluid]
        return tuple(float((s.pos[d, fluid] * m).sum() / self._fluid_mass) for d in range(2))


def main(end=0.1, dx=0.0073, output="custom_probe.h5"):
    here = Path(__file__).parent
    exp = sphframe.load_experiment(here / "dam_break_2d.yaml",
                                   [f"dx={dx}", f"time.end={end}", f"output.path={output}"])
    sim = sphframe.Simulation(exp, probes=[CentreOfMass()])
    sim.run()
    from sphframe.run.output import read_probe

    columns, data = read_probe(sim.output_path(), "centre_of_mass")
    return columns, data


if __name__ == "__main__":
    cols, data = main()
    for row in data[::2]:
        print("  ".join(f"{c}={v:.4f}" for c, v in zip(cols, row)))
