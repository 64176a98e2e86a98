"""Cell-list neighbour search.

The domain is cut into square (cubic) cells of side >= the Verlet list's radius, the kernel support
2h times (1 + skin), so that a 3x3(x3) stencil holds every pair the list needs.  ``bin_particles``
counting-sorts particle indices by cell in O(N): ``order[cell_start[c]:cell_start[c+1]]`` are the
particles of cell c; ``build_neighbour_list`` turns that into each particle's list.

Cells are numbered in vertical strips ("tiles") ``tile`` cells wide: x fastest inside a strip, then
y, then z, then the next strip.  The three cells of a row of the 3x3(x3) stencil are therefore one
contiguous span of ``order`` (two where the row crosses a strip edge), and the rows above and below
lie only ``tile`` cells away -- so after particle memory is re-sorted by cell (every few steps,
``Permuter``) a particle's neighbours sit close together in memory whatever the domain's length.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit, prange

from sphframe.core.particles import FLUID

TILE = 8  # strip width in cells
REACH = 1  # cells of side (list radius)/REACH; the stencil spans REACH cells each way (2 was measured slower)


@dataclass
class CellGrid:
    lower: np.ndarray  # (3,) lower corner (m); z = 0 in 2D
    cell: float  # cell side (m)
    shape: np.ndarray  # (4,) int64: cells along x, y, z (1 for unused axes) and the strip width

    @classmethod
    def cover(cls, lower, upper, cell: float, tile: int | None = None) -> "CellGrid":
        """Cells of side ``cell`` (pass the Verlet list radius / REACH for build_neighbour_list)."""
        lower = np.asarray(lower, float)
        upper = np.asarray(upper, float)
        dim = len(lower)
        lo = np.zeros(3)
        shape = np.ones(4, np.int64)
        lo[:dim] = lower
        for d in range(dim):
            shape[d] = max(1, int(math.ceil((upper[d] - lower[d]) / cell)))
        shape[3] = max(2 * REACH + 1, min(int(tile or TILE), int(shape[0])))
        return cls(lo, float(cell), shape)

    @property
    def n_cells(self) -> int:
        """Cell ids in use (the last strip is padded to the full width)."""
        nx, ny, nz, tx = (int(v) for v in self.shape)
        return -(-nx // tx) * tx * ny * nz


@njit(inline="always")
def cell_id(cx, cy, cz, shape):
    ny = shape[1]
    nz = shape[2]
    tx = shape[3]
    return (((cx // tx) * nz + cz) * ny + cy) * tx + cx % tx


@njit(inline="always")
def cell_coords(c, shape):
    ny = shape[1]
    nz = shape[2]
    tx = shape[3]
    lx = c % tx
    rest = c // tx
    cy = rest % ny
    rest = rest // ny
    cz = rest % nz
    return (rest // nz) * tx + lx, cy, cz


@njit(inline="always")
def row_spans(cell_start, shape, c, oy, oz, reach):
    """Index ranges (a0, a1, b0, b1) in ``order`` of the cells x-reach..x+reach of the row at offset
    (oy, oz) from cell c; the second range is empty unless the row crosses a strip edge (strips are
    at least 2 reach + 1 cells wide, so a row touches two strips at most)."""
    cx, cy, cz = cell_coords(c, shape)
    cy += oy
    cz += oz
    if cy < 0 or cy >= shape[1] or cz < 0 or cz >= shape[2]:
        return 0, 0, 0, 0
    tx = shape[3]
    x0 = cx - reach if cx >= reach else 0
    x1 = cx + reach if cx + reach < shape[0] else shape[0] - 1
    if x0 // tx == x1 // tx:
        return cell_start[cell_id(x0, cy, cz, shape)], cell_start[cell_id(x1, cy, cz, shape) + 1], 0, 0
    edge = (x0 // tx) * tx + tx - 1
    return (cell_start[cell_id(x0, cy, cz, shape)], cell_start[cell_id(edge, cy, cz, shape) + 1],
            cell_start[cell_id(edge + 1, cy, cz, shape)], cell_start[cell_id(x1, cy, cz, shape) + 1])


@njit(cache=True)
def bin_particles(pos, lower, inv_cell, shape, cell_of, cell_start, fill, order, outside):
    """Counting sort of particles into cells.  Returns the number of particles outside the grid
    (clamped into the border cells); ``outside[i]`` is 1 for those."""
    dim = pos.shape[0]
    n = pos.shape[1]
    nx, ny, nz = shape[0], shape[1], shape[2]
    ncell = cell_start.shape[0] - 1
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
        c = cell_id(cx, cy, cz, shape)
        cell_of[i] = c
        cell_start[c + 1] += 1
    for c in range(ncell):
        cell_start[c + 1] += cell_start[c]
    for c in range(ncell):
        fill[c] = cell_start[c]
    for i in range(n):  # stable scatter
        c = cell_of[i]
        order[fill[c]] = i
        fill[c] += 1
    return n_out


@njit(parallel=True, cache=True)
def neighbour_counts(pos, order, cell_of, cell_start, shape, radius, reach, out):
    """Number of other particles within ``radius`` of each particle (uses the cell list; for tests
    and diagnostics -- build_neighbour_list walks the same ``row_spans``)."""
    dim = pos.shape[0]
    r2max = radius * radius
    zlo, zhi = (-reach, reach + 1) if dim == 3 else (0, 1)
    for i in prange(pos.shape[1]):
        cnt = 0
        for oz in range(zlo, zhi):
            for oy in range(-reach, reach + 1):
                a0, a1, b0, b1 = row_spans(cell_start, shape, cell_of[i], oy, oz, reach)
                for part in range(2):
                    for k in range(a0 if part == 0 else b0, a1 if part == 0 else b1):
                        j = order[k]
                        if j == i:
                            continue
                        r2 = 0.0
                        for d in range(dim):
                            r2 += (pos[d, i] - pos[d, j]) ** 2
                        if r2 < r2max:
                            cnt += 1
        out[i] = cnt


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


@njit(parallel=True, cache=True)
def build_neighbour_list(pos, kind, order, cell_of, cell_start, shape, radius, wall_rows, nbr, nnb):
    """Verlet list from the cell list: ``nbr[i, :nnb[i]]`` are the particles within ``radius`` of i
    (support + skin), in cell-stencil order.  Wall-wall pairs are left out (they interact in no
    model); wall particles get rows only when ``wall_rows`` (walls that obey continuity).  Each
    thread writes its own rows.  Returns the longest row's true length: a value above
    ``nbr.shape[1]`` means rows were cut and the list must be rebuilt wider."""
    dim = pos.shape[0]
    r2max = radius * radius
    width = nbr.shape[1]
    reach = REACH
    zlo, zhi = (-reach, reach + 1) if dim == 3 else (0, 1)
    longest = 0
    for i in prange(pos.shape[1]):
        cnt = 0
        fluid_i = kind[i] == FLUID
        if fluid_i or wall_rows:
            xi = pos[0, i]
            yi = pos[1, i]
            zi = pos[2, i] if dim == 3 else 0.0
            c = cell_of[i]
            for oz in range(zlo, zhi):
                for oy in range(-reach, reach + 1):
                    a0, a1, b0, b1 = row_spans(cell_start, shape, c, oy, oz, reach)
                    for kk in range(a0, a1 + b1 - b0):  # the second span continues the first
                        k = kk if kk < a1 else kk - a1 + b0
                        j = order[k]
                        if j == i or (not fluid_i and kind[j] != FLUID):
                            continue
                        rx = xi - pos[0, j]
                        ry = yi - pos[1, j]
                        r2 = rx * rx + ry * ry
                        if dim == 3:
                            rz = zi - pos[2, j]
                            r2 += rz * rz
                        if r2 < r2max:
                            if cnt < width:
                                nbr[i, cnt] = j
                            cnt += 1
        nnb[i] = cnt if cnt < width else width
        longest = max(longest, cnt)
    return longest


@njit(parallel=True, cache=True)
def max_displacement2(pos, ref):
    """Largest squared distance (m^2) of any particle from its position when the list was built."""
    dim = pos.shape[0]
    worst = 0.0
    for i in prange(pos.shape[1]):
        d2 = 0.0
        for d in range(dim):
            e = pos[d, i] - ref[d, i]
            d2 += e * e
        worst = max(worst, d2)
    return worst
