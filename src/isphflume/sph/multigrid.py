"""The PPE's preconditioners, applied in numba: one V-cycle over an algebraic-multigrid
hierarchy, or Jacobi.

pyamg builds the hierarchy (smoothed aggregation: the aggregates, the smoothed
prolongators P, R = P^T and the Galerkin coarse matrices R A P); this module only
*applies* it (pyamg's own cycle runs one level at a time in Python).

The V-cycle: on each level one forward Gauss-Seidel sweep before the coarse correction
and one backward sweep after it (so for a symmetric A the cycle is a symmetric
preconditioner and CG may use it); the coarsest level is solved with its dense
pseudo-inverse.  The Gauss-Seidel sweeps run in a fixed number of contiguous row blocks
(Gauss-Seidel inside a block, the last iterate across blocks), so they run in parallel
and give the same bits whatever the number of numba threads.  The sparse kernels are
:mod:`.krylov`'s, looked up there at call time.
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from . import krylov
from .krylov import BLOCKS, CSR, MATRIX_PARALLEL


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


def gauss_seidel(indptr, indices, data, diag_inv, x, b, forward):
    """One Gauss-Seidel sweep on A x = b, in place, in BLOCKS row blocks: inside a block
    rows are relaxed in order (forward or backward) with the newest values of that
    block, across blocks with the values from before the sweep."""
    if indptr.size - 1 >= MATRIX_PARALLEL:
        _sweep_threads(indptr, indices, data, diag_inv, x, b, forward)
    else:
        _sweep_serial(indptr, indices, data, diag_inv, x, b, forward)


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


@njit(cache=True, parallel=True)
def _sweep_from_zero_threads(indptr, indices, data, diag_inv, x, b):
    for c in prange(BLOCKS):
        _sweep_block_from_zero(indptr, indices, data, diag_inv, x, b, c)


@njit(cache=True)
def _sweep_from_zero_serial(indptr, indices, data, diag_inv, x, b):
    for c in range(BLOCKS):
        _sweep_block_from_zero(indptr, indices, data, diag_inv, x, b, c)


def gauss_seidel_from_zero(indptr, indices, data, diag_inv, x, b):
    """:func:`gauss_seidel` forward from x = 0 (the first sweep of a V-cycle level):
    the same result without reading the zeros of the other blocks."""
    if indptr.size - 1 >= MATRIX_PARALLEL:
        _sweep_from_zero_threads(indptr, indices, data, diag_inv, x, b)
    else:
        _sweep_from_zero_serial(indptr, indices, data, diag_inv, x, b)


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
        self.coarse_inv = np.linalg.pinv(levels[-1].A.toarray())
        self.size = self.A[0].shape[0]

    def fine(self, a: CSR, dinv: np.ndarray) -> None:
        """Smooth the finest level with this matrix (the hierarchy below stays)."""
        self.A[0], self.dinv[0] = a, dinv

    def apply(self, b: np.ndarray, level: int = 0) -> np.ndarray:
        """x ~ A^-1 b by one V-cycle from ``level`` down."""
        if level == len(self.A) - 1:
            return self.coarse_inv @ b
        a, dinv = self.A[level], self.dinv[level]
        x = np.empty_like(b)
        gauss_seidel_from_zero(a.indptr, a.indices, a.data, dinv, x, b)
        for s in range(1, 2 * self.sweeps - 1):
            gauss_seidel(a.indptr, a.indices, a.data, dinv, x, b, s % 2 == 0)
        r = np.empty_like(b)
        krylov.residual(a.indptr, a.indices, a.data, x, b, r)
        xc = self.apply(self.R[level].matvec(r), level + 1)
        x += self.P[level].matvec(xc)
        for s in range(2 * self.sweeps - 1):
            gauss_seidel(a.indptr, a.indices, a.data, dinv, x, b, s % 2 == 1)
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


__all__ = ["VCycle", "Jacobi", "gauss_seidel", "gauss_seidel_from_zero"]
