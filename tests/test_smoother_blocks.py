"""The Gauss-Seidel smoother's blocks (sph.multigrid): tiles of the water
(:func:`~isphflume.sph.multigrid.tile_blocks`, solver.smoother_blocks = "tiles") against
the sweeps they stand for, and the PPE solve's use of them."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse as sp
from test_krylov import poisson, vcycle

from isphflume.sph import krylov, multigrid


def test_tile_shape_follows_the_region():
    assert multigrid.tile_shape(10.0, 0.4) == (16, 1)  # a flume: strips along it
    assert multigrid.tile_shape(1.0, 1.0) == (4, 4)
    # a column twice as high as wide: tiles twice as wide as high (2 x 8) or the other way
    # (4 x 4) are as near square, and either is taken
    assert multigrid.tile_shape(1.0, 2.0) in ((2, 8), (4, 4))
    assert multigrid.tile_shape(0.0, 1.0) == (1, 16)  # one column of particles


@pytest.mark.parametrize("width, height", [(12.0, 0.5), (1.0, 2.0), (3.0, 3.0)])
def test_tile_blocks_cut_the_water_into_ordered_tiles_of_equal_size(width, height):
    rng = np.random.default_rng(11)
    x, z = rng.uniform(0.0, width, 6000), rng.uniform(0.0, height, 6000)
    rows, start, block = multigrid.tile_blocks(x, z)
    assert sorted(rows.tolist()) == list(range(x.size))  # every row once
    sizes = np.diff(start)
    assert sizes.sum() == x.size
    # bins are never split: each tile within a few bins' worth of n / BLOCKS
    assert np.all(np.abs(sizes / (x.size / multigrid.BLOCKS) - 1.0) < 0.15)
    cols, per = multigrid.tile_shape(np.ptp(x), np.ptp(z))  # (what tile_blocks reads)
    for c in range(multigrid.BLOCKS):
        mine = rows[start[c] : start[c + 1]].astype(np.int64)
        assert np.all(np.diff(mine) > 0)  # in increasing order
        assert np.all(block[mine] == c)
        col, row = divmod(c, per)
        if row + 1 < per:  # the tile above in the same column starts where this ends
            above = rows[start[c + 1] : start[c + 2]].astype(np.int64)
            assert z[mine].max() <= z[above].min()
        if col + 1 < cols:  # and the next column lies beyond this one in x
            nxt = np.flatnonzero(block // per == col + 1)
            assert x[mine].max() <= x[nxt].min()


def test_one_block_is_the_sequential_gauss_seidel_sweep():
    a = poisson(6, convection=0.3)
    m = krylov.CSR.of(a)
    rng = np.random.default_rng(12)
    b, x = rng.standard_normal(36), rng.standard_normal(36)
    one = multigrid.tile_blocks(np.zeros(36), np.zeros(36))  # one point: one block
    assert np.diff(one.start).max() == 36
    d = a.toarray()
    for forward in (True, False):
        ref = x.copy()
        for i in range(36) if forward else range(35, -1, -1):
            ref[i] = (b[i] - d[i] @ ref + d[i, i] * ref[i]) / d[i, i]
        got = x.copy()
        multigrid.gauss_seidel(
            m.indptr, m.indices, m.data, m.diagonal_inverse(), got, b, forward, one
        )
        np.testing.assert_allclose(got, ref, rtol=1e-12, atol=1e-12)


def test_tiles_of_a_long_lattice_make_a_better_smoother_than_index_ranges():
    # a flume-like lattice numbered row by row (x fastest, 320 x 8): index ranges of
    # n / BLOCKS rows cut every row above from the one below, tiles (strips) do not
    nx, nz = 320, 8
    tx = sp.diags([-1.0, 2.0, -1.0], [-1, 0, 1], shape=(nx, nx))
    tz = sp.diags([-1.0, 2.0, -1.0], [-1, 0, 1], shape=(nz, nz))
    a = (sp.kron(sp.identity(nz), tx) + sp.kron(tz, sp.identity(nx))).tocsr()
    m = krylov.CSR.of(a)
    x_of_row = np.tile(np.arange(nx, dtype=float), nz)
    z_of_row = np.repeat(np.arange(nz, dtype=float), nx)
    b = np.random.default_rng(13).standard_normal(a.shape[0])
    its = {}
    for name, blocks in (("rows", None), ("tiles", multigrid.tile_blocks(x_of_row, z_of_row))):
        pre = vcycle(a)
        pre.fine(m, m.diagonal_inverse(), blocks)
        x, its[name], ok = krylov.bicgstab(m, b, np.zeros_like(b), pre, 1e-8, 200)
        assert ok
        assert np.linalg.norm(a @ x - b) <= 1e-8 * np.linalg.norm(b) * 1.01
    assert its["tiles"] < its["rows"]


def test_the_zero_start_tile_sweep_is_the_forward_tile_sweep_from_zero():
    a = poisson(25, convection=0.3)
    m = krylov.CSR.of(a)
    b = np.random.default_rng(6).standard_normal(a.shape[0])
    grid = np.meshgrid(np.arange(25.0), np.arange(25.0))
    tiles = multigrid.tile_blocks(grid[0].ravel(), grid[1].ravel())
    dinv = m.diagonal_inverse()
    x = np.zeros_like(b)
    multigrid.gauss_seidel(m.indptr, m.indices, m.data, dinv, x, b, True, tiles)
    y = np.full_like(b, np.nan)  # whatever it holds is overwritten
    multigrid.gauss_seidel_from_zero(m.indptr, m.indices, m.data, dinv, y, b, tiles)
    np.testing.assert_array_equal(x, y)
    # and across blocks the sweep reads the values from before it: block c's rows, with
    # every other block's x held at its old value, are one sequential sweep of them
    x0 = np.random.default_rng(7).standard_normal(b.size)
    got = x0.copy()
    multigrid.gauss_seidel(m.indptr, m.indices, m.data, dinv, got, b, True, tiles)
    d = a.toarray()
    ref = x0.copy()
    for c in range(multigrid.BLOCKS):
        mine = tiles.rows[tiles.start[c] : tiles.start[c + 1]].astype(np.int64)
        xc = x0.copy()
        for i in mine:
            xc[i] = (b[i] - d[i] @ xc + d[i, i] * xc[i]) / d[i, i]
        ref[mine] = xc[mine]
    np.testing.assert_allclose(got, ref, rtol=1e-12, atol=1e-12)


def test_tile_blocks_refuse_positions_that_are_not_finite_or_not_one_per_row():
    x = np.linspace(0.0, 1.0, 50)
    for bad in (np.nan, np.inf):
        with pytest.raises(ValueError, match="not finite"):
            multigrid.tile_blocks(np.where(x > 0.5, bad, x), x)
    with pytest.raises(ValueError, match="shapes"):
        multigrid.tile_blocks(x, x[:-1])
    # a range below round-off is one bin, not NaN bins
    rows, start, block = multigrid.tile_blocks(np.array([0.0, 5e-324, 0.0]), np.zeros(3))
    assert len(set(block.tolist())) == 1


@pytest.mark.parametrize("blocks", ["tiles", "rows"])
def test_the_solve_smooths_in_tiles_and_leaves_row_blocks_to_the_exact_projection(blocks):
    from isphflume.sph.pressure_solver import PressureSolver

    nx, nz = 120, 10
    tx = sp.diags([-1.0, 2.0, -1.0], [-1, 0, 1], shape=(nx, nx))
    tz = sp.diags([-1.0, 2.0, -1.0], [-1, 0, 1], shape=(nz, nz))
    a = (sp.kron(sp.identity(nz), tx) + sp.kron(tz, sp.identity(nx))).tocsr()
    x, z = np.tile(np.arange(nx, dtype=float), nz), np.repeat(np.arange(nz, dtype=float), nx)
    b = np.random.default_rng(14).standard_normal(a.shape[0])
    seen = []
    solver = PressureSolver(rtol=1e-8, smoother_blocks=blocks)

    class Spy(multigrid.VCycle):  # records the finest level's blocks at each application
        def apply(self, rhs, level=0):
            if level == 0:
                seen.append(self.blocks[0])
            return super().apply(rhs, level)

    solver._amg(a, force=True)
    solver._ml.__class__ = Spy
    p, info = solver.solve(a, b, np.zeros_like(b), positions=(x, z))
    assert info.residual <= 1e-8
    np.testing.assert_allclose(a @ p, b, atol=1e-6 * np.abs(b).max())
    if blocks == "tiles":
        assert seen and all(isinstance(s, multigrid.Blocks) for s in seen)
    else:
        assert seen and all(s is None for s in seen)
    assert solver.last_preconditioner.blocks[0] is None  # what the exact projection applies
    if blocks == "tiles":  # (positions the solve does not read are not checked)
        with pytest.raises(ValueError, match="positions"):
            solver.solve(a, b, np.zeros_like(b), positions=(x[:-1], z[:-1]))
        assert solver._ml.blocks[0] is None
