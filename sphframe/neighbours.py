"""Cell-list neighbour search.

The domain is cut into square (cubic) cells of side >= the kernel support (2h).  ``bin_particles``
counting-sorts particle indices by cell in O(N): ``order[cell_start[c]:cell_start[c+1]]`` are the
particles of cell c.  Cells are numbered x fastest, so the three cells of a row are one contiguous
span of ``order`` -- a 2D neighbour visit is three spans, 3D nine.  Particle memory itself is
re-sorted by cell every few steps (``permute``) so that those spans read nearly contiguous memory.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit, prange


@dataclass
class CellGrid:
    lower: np.ndarray  # (3,) lower corner (m); z = 0 in 2D
    cell: float  # cell side (m)
    shape: np.ndarray  # (3,) int64 cells per axis; 1 for unused axes

    @classmethod
    def cover(cls, lower, upper, cell: float) -> "CellGrid":
        lower = np.asarray(lower, float)
        upper = np.asarray(upper, float)
        dim = len(lower)
        lo = np.zeros(3)
        shape = np.ones(3, np.int64)
        lo[:dim] = lower
        for d in range(dim):
            shape[d] = max(1, int(math.ceil((upper[d] - lower[d]) / cell)))
        return cls(lo, float(cell), shape)

    @property
    def n_cells(self) -> int:
        return int(np.prod(self.shape))


@njit(cache=True)
def bin_particles(pos, lower, inv_cell, shape, cell_of, cell_start, fill, order, outside):
    """Counting sort of particles into cells.  Returns the number of particles outside the grid
    (clamped into the border cells); ``outside[i]`` is 1 for those."""
    dim = pos.shape[0]
    n = pos.shape[1]
    nx, ny, nz = shape[0], shape[1], shape[2]
    cell_start[:] = 0
    n_out = 0
    for i in range(n):
        out = 0
        cx = int(math.floor((pos[0, i] - lower[0]) * inv_cell))
        cy = int(math.floor((pos[1, i] - lower[1]) * inv_cell)) if dim > 1 else 0
        cz = int(math.floor((pos[2, i] - lower[2]) * inv_cell)) if dim > 2 else 0
        if cx < 0 or cx >= nx or cy < 0 or cy >= ny or cz < 0 or cz >= nz:
            out = 1
            n_out += 1
            cx = min(max(cx, 0), nx - 1)
            cy = min(max(cy, 0), ny - 1)
            cz = min(max(cz, 0), nz - 1)
        outside[i] = out
        c = (cz * ny + cy) * nx + cx
        cell_of[i] = c
        cell_start[c + 1] += 1
    for c in range(nx * ny * nz):
        cell_start[c + 1] += cell_start[c]
    for c in range(nx * ny * nz):
        fill[c] = cell_start[c]
    for i in range(n):  # stable scatter
        c = cell_of[i]
        order[fill[c]] = i
        fill[c] += 1
    return n_out


@njit(parallel=True, cache=True)
def _gather_f1(a, order, tmp):
    for i in prange(a.shape[0]):
        tmp[i] = a[order[i]]
    for i in prange(a.shape[0]):
        a[i] = tmp[i]


@njit(parallel=True, cache=True)
def _gather_f2(a, order, tmp):
    for d in range(a.shape[0]):
        for i in prange(a.shape[1]):
            tmp[i] = a[d, order[i]]
        for i in prange(a.shape[1]):
            a[d, i] = tmp[i]


class Permuter:
    """Reorders per-particle arrays in place with preallocated scratch (no allocation per call)."""

    def __init__(self, n: int):
        self.n = n
        self.scratch: dict = {}

    def apply(self, arrays, order):
        for a in arrays:
            tmp = self.scratch.get(a.dtype)
            if tmp is None:
                tmp = self.scratch[a.dtype] = np.empty(self.n, a.dtype)
            if a.ndim == 1:
                _gather_f1(a, order, tmp)
            else:
                _gather_f2(a, order, tmp)
