"""The cell list finds exactly the pairs a brute-force search finds, strip edges included."""
import numpy as np
import pytest

from sphframe.core.neighbours import CellGrid, Permuter, bin_particles, neighbour_counts


@pytest.mark.parametrize("dim,tile,reach", [(2, 3, 1), (2, 8, 1), (2, 1000, 1), (3, 4, 1), (2, 5, 2),
                                             (2, 8, 2), (3, 6, 2)])
def test_cell_list_matches_brute_force(dim, tile, reach):
    rng = np.random.default_rng(1)
    n = 1500 if dim == 2 else 1200
    lower, upper = np.zeros(dim), np.array([3.0, 1.0, 0.7][:dim])
    pos = np.ascontiguousarray((rng.random((n, dim)) * (upper - lower) + lower).T)
    radius = 0.11
    grid = CellGrid.cover(lower, upper, radius / reach, tile=tile)
    cell_of = np.zeros(n, np.int64)
    start = np.zeros(grid.n_cells + 1, np.int64)
    fill = np.zeros(grid.n_cells, np.int64)
    order = np.zeros(n, np.int64)
    outside = np.zeros(n, np.int8)
    assert bin_particles(pos, grid.lower, 1 / grid.cell, grid.shape, cell_of, start, fill, order, outside) == 0
    assert sorted(order) == list(range(n))
    got = np.zeros(n, np.int64)
    neighbour_counts(pos, order, cell_of, start, grid.shape, radius, reach, got)
    d2 = ((pos[:, :, None] - pos[:, None, :]) ** 2).sum(axis=0)
    expect = (d2 < radius**2).sum(axis=1) - 1
    assert np.array_equal(got, expect)
    # after permuting memory into cell order, cells are contiguous runs of particles
    Permuter(n).apply([pos], order)
    bin_particles(pos, grid.lower, 1 / grid.cell, grid.shape, cell_of, start, fill, order, outside)
    assert np.array_equal(order, np.arange(n))
    assert np.all(np.diff(cell_of) >= 0)


def test_particles_outside_are_counted_and_clamped():
    pos = np.array([[0.5, -1.0, 5.0], [0.5, 0.5, 0.5]])
    grid = CellGrid.cover([0, 0], [1, 1], 0.25)
    n = 3
    args = (np.zeros(n, np.int64), np.zeros(grid.n_cells + 1, np.int64), np.zeros(grid.n_cells, np.int64),
            np.zeros(n, np.int64), np.zeros(n, np.int8))
    assert bin_particles(pos, grid.lower, 4.0, grid.shape, *args) == 2
    assert list(args[4]) == [0, 1, 1]


def test_convex_corners_do_not_flag_crossings():
    """At the crest's back edge (a convex corner) water flowing over the top is not 'behind' the wall."""
    from sphframe_plugins.boundaries import Repulsive

    pts = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, -1.0]])  # crest top, then a drop (fluid above/left)
    pos, nor, spacing, depth = Repulsive().discretise(pts, 0.1)
    corner = np.argmin(np.hypot(pos[:, 0] - 1.0, pos[:, 1]))
    assert depth[corner] == -np.inf and np.isfinite(np.delete(depth, corner)).all()
    tank = np.array([[0.0, 1.0], [0.0, 0.0], [1.0, 0.0], [1.0, 1.0]])  # concave corners keep the check
    _, _, _, d = Repulsive().discretise(tank, 0.1)
    assert np.isfinite(d).all()


@pytest.mark.parametrize("dim,wall_rows", [(2, False), (2, True), (3, False), (3, True)])
def test_verlet_list_matches_brute_force(dim, wall_rows):
    """build_neighbour_list in 2D and 3D: the pairs within the radius, wall-wall pairs left out, wall
    rows only when asked for; a row too narrow reports its true length."""
    from sphframe.core.neighbours import build_neighbour_list

    rng = np.random.default_rng(3)
    n = 1200
    lower, upper = np.zeros(dim), np.array([2.0, 1.0, 0.7][:dim])
    pos = np.ascontiguousarray((rng.random((n, dim)) * (upper - lower) + lower).T)
    kind = (rng.random(n) < 0.3).astype(np.int8)  # 30 % wall particles
    radius = 0.12
    grid = CellGrid.cover(lower, upper, radius, tile=4)
    cell_of, order = np.zeros(n, np.int64), np.zeros(n, np.int64)
    start = np.zeros(grid.n_cells + 1, np.int64)
    bin_particles(pos, grid.lower, 1 / grid.cell, grid.shape, cell_of, start, np.zeros(grid.n_cells, np.int64),
                  order, np.zeros(n, np.int8))
    d2 = ((pos[:, :, None] - pos[:, None, :]) ** 2).sum(axis=0)
    near = d2 < radius**2
    np.fill_diagonal(near, False)
    wall = kind != 0
    near[np.ix_(wall, wall)] = False
    if not wall_rows:
        near[wall, :] = False
    longest = int(near.sum(axis=1).max())
    nbr, nnb = np.zeros((n, longest), np.uint32), np.zeros(n, np.int32)
    assert build_neighbour_list(pos, kind, order, cell_of, start, grid.shape, radius, wall_rows, nbr, nnb) == longest
    for i in range(n):
        assert set(nbr[i, :nnb[i]].tolist()) == set(np.flatnonzero(near[i]).tolist())
    narrow, nnb2 = np.zeros((n, longest - 2), np.uint32), np.zeros(n, np.int32)
    assert build_neighbour_list(pos, kind, order, cell_of, start, grid.shape, radius, wall_rows, narrow, nnb2) == longest
    assert nnb2.max() == longest - 2
