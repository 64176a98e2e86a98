"""Particle data as a struct of arrays.

Vector quantities are stored as (dim, N) arrays, so each component is contiguous.  Every array listed
in ``ParticleArrays.PER_PARTICLE`` is permuted together when particles are re-sorted by cell; that
includes ``extra``, the (rows, N) per-particle fields owned by the chosen terms (sphframe.core.terms;
the simulation allocates its rows).
"""
from __future__ import annotations

from dataclasses import dataclass, field, fields

import numpy as np

FLUID = 0  #: a fluid particle
WALL = 1  #: a fixed wall particle
PADDLE = 2  #: a wall particle moved by a wavemaker

LOST = 3  #: a fluid particle taken out of the run (stability.lost_particles: remove)
KIND_NAMES = {FLUID: "fluid", WALL: "wall", PADDLE: "paddle", LOST: "lost"}


@dataclass
class ParticleArrays:
    pos: np.ndarray  # (dim, N) position (m)
    vel: np.ndarray  # (dim, N) velocity (m/s)
    rho: np.ndarray  # (N,) density (kg/m^3)
    mass: np.ndarray  # (N,) mass (kg, or kg/m in 2D)
    kind: np.ndarray  # (N,) int8: FLUID, WALL or PADDLE
    group: np.ndarray  # (N,) int32: wavemaker index + 1 for paddle particles, else 0
    normal: np.ndarray  # (dim, N) wall normal into the fluid (0 for fluid)
    spacing: np.ndarray  # (N,) wall-particle spacing along the wall (m)
    depth: np.ndarray  # (N,) distance of a wall particle behind the wall face (m)
    pos0: np.ndarray  # (dim, N) rest position (used by paddles)
    pid: np.ndarray  # (N,) int64 permanent particle id
    extra: np.ndarray = field(default=None)  # (rows, N) float64: the terms' own fields (0 rows if none)

    PER_PARTICLE = ("pos", "vel", "rho", "mass", "kind", "group", "normal", "spacing", "depth", "pos0", "pid",
                    "extra")

    def __post_init__(self):
        if self.extra is None:
            self.extra = np.zeros((0, self.rho.shape[0]))

    @property
    def dim(self) -> int:
        return self.pos.shape[0]

    @property
    def n(self) -> int:
        return self.rho.shape[0]

    def count(self, kind: int) -> int:
        return int(np.count_nonzero(self.kind == kind))

    @classmethod
    def empty(cls, dim: int, n: int) -> "ParticleArrays":
        return cls(
            pos=np.zeros((dim, n)), vel=np.zeros((dim, n)), rho=np.zeros(n), mass=np.zeros(n),
            kind=np.zeros(n, np.int8), group=np.zeros(n, np.int32), normal=np.zeros((dim, n)),
            spacing=np.zeros(n), depth=np.zeros(n), pos0=np.zeros((dim, n)), pid=np.arange(n, dtype=np.int64),
        )

    @classmethod
    def concatenate(cls, parts: list["ParticleArrays"]) -> "ParticleArrays":
        out = {}
        for f in fields(cls):
            arrays = [getattr(p, f.name) for p in parts]
            out[f.name] = np.ascontiguousarray(np.concatenate(arrays, axis=-1))
        result = cls(**out)
        result.pid = np.arange(result.n, dtype=np.int64)
        return result
