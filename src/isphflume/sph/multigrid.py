"""The PPE's preconditioners, applied in numba: one V-cycle over an algebraic-multigrid
hierarchy, or Jacobi.

pyamg builds the hierarchy (smoothed aggregation: the aggregates, the smoothed
prolongators P, R = P^T and the Galerkin coarse matrices R A P); this module only
*applies* it (pyamg's own cycle runs one level at a time in Python).

The V-cycle: on each level one forward Gauss-Seidel sweep before the coarse correction
and one backward sweep after it (so for a symmetric A the cycle is a symmetric
preconditioner and CG may use it); the coarsest level is solved with its dense
pseudo-inverse.  The Gauss-Seidel sweeps run in a fixed number (BLOCKS) of row blocks
(Gauss-Seidel inside a block, the last iterate across blocks), so they run in parallel
and give the same bits whatever the number of numba threads: contiguous ranges of the
rows, or on the finest level tiles of the water (:func:`tile_blocks`, the PPE solve's
option solver.smoother_blocks = "tiles"), inside which most of a row's neighbours
lie.  The sparse kernels are :mod:`.krylov`'s, looked up there at call time.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numba import njit, prange

from . import krylov
from .grouping import group_by
from .krylov import BLOCKS, CSR, MATRIX_PARALLEL


class Blocks(NamedTuple):
    """The row blocks of a Gauss-Seidel sweep: block c is the rows
    ``rows[start[c]:start[c + 1]]``, in increasing order; ``block[i]`` is row i's block."""

    rows: np.ndarray  # uint32, every row once, grouped by block
    start: np.ndarray  # int64, BLOCKS + 1 offsets into rows
    block: np.ndarray  # uint8, the block of each row


#: bins per part of each cut of :func:`tile_blocks` (the columns, then the tiles of a
#: column), from which the parts are made up: a bin is never split
TILE_BINS = 64


def tile_shape(width: float, height: float) -> tuple[int, int]:
    """(columns, rows) of BLOCKS tiles, both powers of two, for a region width x height
    (m): the tiles as near square as the counts allow (16 x 1 for a flume 25 times as
    long as it is deep, 4 x 4 for a square)."""

    def off(cols: int) -> float:  # the aspect of one tile, nearest 1 in log
        rows = BLOCKS // cols
        return abs(np.log(max(width, 1e-300) * rows / (max(height, 1e-300) * cols)))

    cols = min((2**k for k in range(int(np.log2(BLOCKS)) + 1)), key=off)
    return cols, BLOCKS // cols


@njit(cache=True)
def _cut(key, members, parts, first, out):
    """Cut ``members`` (row indices) by ``key`` into ``parts`` ranges of about equal
    counts, numbered first, first + 1, ...: out[row] for each member (the keys finite)."""
    m = members.size
    if m == 0:
        return
    bins = TILE_BINS * parts
    lo = key[members[0]]
    hi = lo
    for t in range(m):
        v = key[members[t]]
        lo = min(lo, v)
        hi = max(hi, v)
    scale = bins / (hi - lo) if hi > lo else 0.0
    if not np.isfinite(scale):  # a range below round-off: one bin
        scale = 0.0
    count = np.zeros(bins, np.int64)
    for t in range(m):
        count[min(int((key[members[t]] - lo) * scale), bins - 1)] += 1
    # a bin goes to the part its middle member falls in, by rank
    part = np.empty(bins, np.int64)
    before = 0
    for b in range(bins):
        part[b] = min((2 * before + count[b]) * parts // (2 * m), parts - 1)
        before += count[b]
    for t in range(m):
        i = members[t]
        out[i] = first + part[min(int((key[i] - lo) * scale), bins - 1)]


@njit(cache=True)
def _tiles(x, z, cols, rows_per, rows, start, block):
    n = x.size
    column = np.empty(n, np.int64)
    _cut(x, np.arange(n), cols, 0, column)
    by_column = np.empty(n, np.int64)
    column_start = np.empty(cols + 1, np.int64)
    group_by(column, cols, by_column, column_start)
    tile = np.empty(n, np.int64)
    for c in range(cols):
        members = by_column[column_start[c] : column_start[c + 1]]
        _cut(z, members, rows_per, c * rows_per, tile)
    for i in range(n):
        block[i] = tile[i]
    group_by(tile, BLOCKS, rows, start)


def tile_blocks(x: np.ndarray, z: np.ndarray) -> Blocks:
    """BLOCKS blocks of rows by where their particles are (``x``, ``z``, m, one per
    row): columns of about equal counts in x, each cut in z into tiles of about equal
    counts (:func:`tile_shape` of the particles' extent), so that a block is a compact
    piece of the water and most of a row's neighbours are in its own block, where the
    sweep reads their newest values (in index-range blocks of the paper's case, rows of
    the particle lattice, 61 % of the entries were in another block).  Raises
    ValueError for positions that are not finite or not one per row."""
    x = np.ascontiguousarray(x, dtype=np.float64)
    z = np.ascontiguousarray(z, dtype=np.float64)
    if x.shape != z.shape or x.ndim != 1:
        raise ValueError(f"tile_blocks: x and z of shapes {x.shape} and {z.shape}")
    n = x.size
    rows, start, block = (
        np.empty(n, np.uint32),
        np.zeros(BLOCKS + 1, np.int64),
        np.empty(n, np.uint8),
    )
    if n:
        width, height = _extent(x, z)
        if not (np.isfinite(width) and np.isfinite(height)):
            raise ValueError("tile_blocks: positions that are not finite")
        cols, rows_per = tile_shape(width, height)
        _tiles(x, z, cols, rows_per, rows, start, block)
    return Blocks(rows, start, block)


@njit(cache=True)
def _extent(x, z):
    """(max - min) of x and of z, in one pass; NaN where a value is not finite."""
    x0 = x1 = x[0]
    z0 = z1 = z[0]
    bad = False
    for i in range(x.size):
        bad |= not (np.isfinite(x[i]) and np.isfinite(z[i]))
        x0 = min(x0, x[i])
        x1 = max(x1, x[i])
        z0 = min(z0, z[i])
        z1 = max(z1, z[i])
    if bad:
        return np.nan, np.nan
    return x1 - x0, z1 - z0


@njit(cache=True, inline="always")
def _sweep_block(indptr, indices, data, diag_inv, x, x_old, b, c, forward):
    n = indptr.size - 1
    lo = c * n // BLOCKS
    hi = (c + 1) * n // BLOCKS
    for step in range(hi - lo):
        i = lo + step if forward else hi - 1 - step
        s = b[i]
        for k in range(indptr[i], indptr[i + 1]):
            j = indices[k]
            if j == i:
                continue
            if lo <= j < hi:
                s -= data[k] * x[j]
            else:
                s -= data[k] * x_old[j]
        x[i] = s * diag_inv[i]


@njit(cache=True, inline="always")
def _tile_block(indptr, indices, data, diag_inv, x, x_old, b, rows, start, block, c, forward):
    lo = start[c]
    hi = start[c + 1]
    for step in range(hi - lo):
        i = rows[lo + step] if forward else rows[hi - 1 - step]
        s = b[i]
        for k in range(indptr[i], indptr[i + 1]):
            j = indices[k]
            if j == i:
                continue
            if block[j] == c:
                s -= data[k] * x[j]
            else:
                s -= data[k] * x_old[j]
        x[i] = s * diag_inv[i]


@njit(cache=True, parallel=True)
def _sweep_threads(indptr, indices, data, diag_inv, x, b, forward):
    x_old = x.copy()
    for c in prange(BLOCKS):
        _sweep_block(indptr, indices, data, diag_inv, x, x_old, b, c, forward)


@njit(cache=True)
def _sweep_serial(indptr, indices, data, diag_inv, x, b, forward):
    x_old = x.copy()
    for c in range(BLOCKS):
        _sweep_block(indptr, indices, data, diag_inv, x, x_old, b, c, forward)


@njit(cache=True, parallel=True)
def _tile_sweep_threads(indptr, indices, data, diag_inv, x, b, rows, start, block, forward):
    x_old = x.copy()
    for c in prange(BLOCKS):
        _tile_block(indptr, indices, data, diag_inv, x, x_old, b, rows, start, block, c, forward)


@njit(cache=True)
def _tile_sweep_serial(indptr, indices, data, diag_inv, x, b, rows, start, block, forward):
    x_old = x.copy()
    for c in range(BLOCKS):
        _tile_block(indptr, indices, data, diag_inv, x, x_old, b, rows, start, block, c, forward)


def gauss_seidel(indptr, indices, data, diag_inv, x, b, forward, blocks: Blocks | None = None):
    """One Gauss-Seidel sweep on A x = b, in place, in BLOCKS row blocks: BLOCKS
    contiguous ranges of the rows, or ``blocks`` (:func:`tile_blocks`).  Inside a block
    rows are relaxed in order (forward or backward) with the newest values of that
    block, across blocks with the values from before the sweep."""
    parallel = indptr.size - 1 >= MATRIX_PARALLEL
    if blocks is None:
        sweep = _sweep_threads if parallel else _sweep_serial
        sweep(indptr, indices, data, diag_inv, x, b, forward)
    else:
        sweep = _tile_sweep_threads if parallel else _tile_sweep_serial
        sweep(indptr, indices, data, diag_inv, x, b, *blocks, forward)


@njit(cache=True, inline="always")
def _sweep_block_from_zero(indptr, indices, data, diag_inv, x, b, c):
    n = indptr.size - 1
    lo = c * n // BLOCKS
    hi = (c + 1) * n // BLOCKS
    for i in range(lo, hi):
        s = b[i]
        for k in range(indptr[i], indptr[i + 1]):
            j = indices[k]
            if lo <= j < i:
                s -= data[k] * x[j]
        x[i] = s * diag_inv[i]


@njit(cache=True, inline="always")
def _tile_block_from_zero(indptr, indices, data, diag_inv, x, b, rows, start, block, c):
    for t in range(start[c], start[c + 1]):
        i = rows[t]
        s = b[i]
        for k in range(indptr[i], indptr[i + 1]):
            j = indices[k]
            if j < i and block[j] == c:  # relaxed before i in this sweep
                s -= data[k] * x[j]
        x[i] = s * diag_inv[i]


@njit(cache=True, parallel=True)
def _sweep_from_zero_threads(indptr, indices, data, diag_inv, x, b):
    for c in prange(BLOCKS):
        _sweep_block_from_zero(indptr, indices, data, diag_inv, x, b, c)


@njit(cache=True)
def _sweep_from_zero_serial(indptr, indices, data, diag_inv, x, b):
    for c in range(BLOCKS):
        _sweep_block_from_zero(indptr, indices, data, diag_inv, x, b, c)


@njit(cache=True, parallel=True)
def _tile_from_zero_threads(indptr, indices, data, diag_inv, x, b, rows, start, block):
    for c in prange(BLOCKS):
        _tile_block_from_zero(indptr, indices, data, diag_inv, x, b, rows, start, block, c)


@njit(cache=True)
def _tile_from_zero_serial(indptr, indices, data, diag_inv, x, b, rows, start, block):
    for c in range(BLOCKS):
        _tile_block_from_zero(indptr, indices, data, diag_inv, x, b, rows, start, block, c)


def gauss_seidel_from_zero(indptr, indices, data, diag_inv, x, b, blocks: Blocks | None = None):
    """:func:`gauss_seidel` forward from x = 0 (the first sweep of a V-cycle level):
    the same result without reading the zeros of the other blocks."""
    parallel = indptr.size - 1 >= MATRIX_PARALLEL
    if blocks is None:
        sweep = _sweep_from_zero_threads if parallel else _sweep_from_zero_serial
        sweep(indptr, indices, data, diag_inv, x, b)
    else:
        sweep = _tile_from_zero_threads if parallel else _tile_from_zero_serial
        sweep(indptr, indices, data, diag_inv, x, b, *blocks)


class VCycle:
    """One V-cycle of a pyamg hierarchy (``levels`` with A, P, R) as a preconditioner;
    the finest level's matrix is replaced by the one being solved on each call (with a
    single level, at most 200 unknowns, the cycle is the dense solve of the matrix it was
    built from)."""

    def __init__(self, levels, sweeps: int = 1) -> None:
        # pre- and post-smoothing each make 2 sweeps - 1 alternating Gauss-Seidel sweeps
        self.sweeps = sweeps
        self.A = [CSR.of(lv.A) for lv in levels]
        self.P = [CSR.of(lv.P) for lv in levels[:-1]]
        self.R = [CSR.of(lv.R) for lv in levels[:-1]]
        self.dinv = [a.diagonal_inverse() for a in self.A]
        self.blocks: list[Blocks | None] = [None] * len(self.A)  # None: index ranges
        self.coarse_inv = np.linalg.pinv(levels[-1].A.toarray())
        self.size = self.A[0].shape[0]

    def fine(self, a: CSR, dinv: np.ndarray, blocks: Blocks | None = None) -> None:
        """Smooth the finest level with this matrix (the hierarchy below stays), in
        ``blocks`` (:func:`tile_blocks`; None: BLOCKS contiguous ranges of the rows)."""
        self.A[0], self.dinv[0], self.blocks[0] = a, dinv, blocks

    def apply(self, b: np.ndarray, level: int = 0) -> np.ndarray:
        """x ~ A^-1 b by one V-cycle from ``level`` down."""
        if level == len(self.A) - 1:
            return self.coarse_inv @ b
        a, dinv, blocks = self.A[level], self.dinv[level], self.blocks[level]
        x = np.empty_like(b)
        gauss_seidel_from_zero(a.indptr, a.indices, a.data, dinv, x, b, blocks)
        for s in range(1, 2 * self.sweeps - 1):
            gauss_seidel(a.indptr, a.indices, a.data, dinv, x, b, s % 2 == 0, blocks)
        r = np.empty_like(b)
        krylov.residual(a.indptr, a.indices, a.data, x, b, r)
        xc = self.apply(self.R[level].matvec(r), level + 1)
        x += self.P[level].matvec(xc)
        for s in range(2 * self.sweeps - 1):
            gauss_seidel(a.indptr, a.indices, a.data, dinv, x, b, s % 2 == 1, blocks)
        return x


@njit(cache=True)
def _scale(d, x, out):
    """out = d x, elementwise."""
    for i in range(x.size):
        out[i] = d[i] * x[i]


class Jacobi:
    """x = D^-1 b."""

    def __init__(self, dinv: np.ndarray) -> None:
        self.dinv = dinv

    def apply(self, b: np.ndarray) -> np.ndarray:
        out = np.empty_like(b)
        _scale(self.dinv, b, out)
        return out


__all__ = [
    "Blocks",
    "Jacobi",
    "VCycle",
    "gauss_seidel",
    "gauss_seidel_from_zero",
    "tile_blocks",
    "tile_shape",
]
