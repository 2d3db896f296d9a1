"""Cell-linked neighbour search (paper, section 3): square cells of side 2h, 9 cells in 2-D.

The result is a CSR-like structure over *all* particles: the neighbours of particle i
are ``idx[ptr[i]:ptr[i+1]]``, with the pair geometry stored beside them so that every
operator reads it instead of recomputing it:

    idx      : j (uint32; ptr too, where the pair count allows: :mod:`isphflume.indices`)
    xij, zij : r_i - r_j components (m)
    fij      : F(|r_ij|) = (dW/dr)/r (1/m^4), so grad_i W_ij = (xij, zij) * fij

That is 28 bytes a pair.  |r_ij|^2 and W_ij are not stored: an operator that needs them
recomputes them from xij and zij (r^2 = xij^2 + zij^2, as the search computed it, and W
by :func:`~.kernel.w_of_r2`), which gives the same bits as storing them did and costs
less than streaming 16 more bytes a pair through every pass (``rij2`` and ``wij`` are
there as computed properties for tests and diagnostics).

Only particles flagged ``active`` get a list (fluid and wall particles: dummies carry no
equation), but every particle can be a neighbour.  A particle is not its own neighbour.
``brute_force_pairs`` is the O(N^2) reference the tests compare against.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit, prange

from ..indices import UINT32_MAX
from .grouping import group_by
from .kernel import alpha_d, w_of_r2


@dataclass
class Neighbours:
    ptr: np.ndarray  # (n + 1,) uint32 (int64 past 2^32 - 1 pairs)
    idx: np.ndarray  # (nnz,) uint32
    xij: np.ndarray
    zij: np.ndarray
    fij: np.ndarray
    h: float  # the smoothing length of the search, m

    @property
    def nnz(self) -> int:
        return int(self.idx.size)

    @property
    def rij2(self) -> np.ndarray:
        """|r_ij|^2 per pair (m^2), computed (see the module docstring)."""
        return self.xij * self.xij + self.zij * self.zij

    @property
    def wij(self) -> np.ndarray:
        """W_ij per pair (1/m^2), computed (see the module docstring)."""
        return pair_kernel(self.xij, self.zij, self.h)

    def count(self) -> np.ndarray:
        return np.diff(self.ptr)


@njit(cache=True)
def _bin(x, z, cell, xmin, zmin, nx, nz):
    n = x.size
    cid = np.empty(n, dtype=np.int64)
    for i in range(n):
        cx = int((x[i] - xmin) / cell)
        cz = int((z[i] - zmin) / cell)
        cx = min(max(cx, 0), nx - 1)
        cz = min(max(cz, 0), nz - 1)
        cid[i] = cz * nx + cx
    start = np.zeros(nx * nz + 1, dtype=np.uint32)
    order = np.empty(n, dtype=np.uint32)
    group_by(cid, nx * nz, order, start)  # a counting sort by cell
    return cid, start, order


@njit(cache=True, parallel=True)
def _count(x, z, active, cid, start, order, xs, zs, nx, nz, r2max):
    n = x.size
    counts = np.zeros(n, dtype=np.int64)
    for i in prange(n):
        if not active[i]:
            continue
        c = cid[i]
        cx = c % nx
        cz = c // nx
        xi = x[i]
        zi = z[i]
        # i itself lies in its own cell at distance 0 < r2max and is counted below:
        # start from -1 and count without a branch (a loop the compiler vectorises;
        # 2.7 ms instead of 3.7 at 40k particles, the same counts); a non-finite
        # position finds no pair, itself included: 0, as _fill writes
        k = -1
        for dz in range(-1, 2):
            jz = cz + dz
            if jz < 0 or jz >= nz:
                continue
            lo = max(cx - 1, 0)
            hi = min(cx + 1, nx - 1)
            # the three cells of a row are contiguous in cell order
            for s in range(start[jz * nx + lo], start[jz * nx + hi + 1]):
                ddx = xi - xs[s]
                ddz = zi - zs[s]
                k += ddx * ddx + ddz * ddz < r2max
        counts[i] = max(k, 0)
    return counts


@njit(cache=True, parallel=True)
def _fill(x, z, active, cid, start, order, xs, zs, nx, nz, r2max, h, ptr, idx, xij, zij, fij):  # fmt: skip
    n = x.size
    inv_h = 1.0 / h
    a = alpha_d(h) * inv_h * inv_h
    for i in prange(n):
        if not active[i]:
            continue
        c = cid[i]
        cx = c % nx
        cz = c // nx
        k = ptr[i]
        for dz in range(-1, 2):
            jz = cz + dz
            if jz < 0 or jz >= nz:
                continue
            lo = max(cx - 1, 0)
            hi = min(cx + 1, nx - 1)
            for s in range(start[jz * nx + lo], start[jz * nx + hi + 1]):
                ddx = x[i] - xs[s]
                ddz = z[i] - zs[s]
                r2 = ddx * ddx + ddz * ddz
                if r2 < r2max:
                    j = order[s]
                    if j == i:
                        continue
                    # F of eq. 14, with the divisions taken out of the loop
                    # (kernel.f_scalar, which the tests check)
                    q = np.sqrt(r2) * inv_h
                    if q < 1.0:
                        f = a * (-3.0 + 2.25 * q)
                    else:
                        t = 2.0 - q
                        f = -0.75 * a * t * t / q
                    idx[k] = j
                    xij[k] = ddx
                    zij[k] = ddz
                    fij[k] = f
                    k += 1


@njit(cache=True, parallel=True)
def pair_kernel(xij, zij, h):
    """W_ij of every pair (1/m^2) from r_ij (m), as the operators recompute it."""
    out = np.empty(xij.size)
    inv_h = 1.0 / h
    alpha = alpha_d(h)
    for k in prange(xij.size):
        out[k] = w_of_r2(xij[k] * xij[k] + zij[k] * zij[k], inv_h, alpha)
    return out


class NeighbourBuffers:
    """Pair arrays that successive searches fill in turn instead of allocating fresh ones
    (a fresh 6 MB array a step costs its page faults).  A search that uses them
    overwrites the pairs of the previous one: keep one per time-stepping loop."""

    def __init__(self) -> None:
        self.capacity = 0
        self.arrays: tuple[np.ndarray, ...] = ()

    def take(self, nnz: int) -> tuple[np.ndarray, ...]:
        """idx and the three pair arrays, each of length nnz."""
        if nnz > self.capacity:
            self.capacity = int(1.25 * nnz) + 64
            self.arrays = (np.empty(self.capacity, dtype=np.uint32),) + tuple(
                np.empty(self.capacity) for _ in range(3)
            )
        return tuple(a[:nnz] for a in self.arrays)


def find_neighbours(
    x: np.ndarray,
    z: np.ndarray,
    active: np.ndarray,
    h: float,
    buffers: NeighbourBuffers | None = None,
) -> Neighbours:
    """All pairs closer than the support 2h, for the ``active`` particles (cells of side
    2h); the pair arrays are views into ``buffers`` when given."""
    # cells a hair wider than the support, so that round-off in the binning can never
    # put two particles closer than 2h into cells two apart
    cell = 2.0 * h * (1.0 + 1e-9)
    xmin, zmin = float(x.min()), float(z.min())
    nx = max(1, int((x.max() - xmin) / cell) + 1)
    nz = max(1, int((z.max() - zmin) / cell) + 1)
    cid, start, order = _bin(x, z, cell, xmin, zmin, nx, nz)
    xs, zs = x[order], z[order]  # coordinates in cell order: contiguous within a cell row
    r2max = (2.0 * h) ** 2
    counts = _count(x, z, active, cid, start, order, xs, zs, nx, nz, r2max)
    nnz = int(counts.sum())
    ptr = np.zeros(x.size + 1, dtype=np.uint32 if nnz <= UINT32_MAX else np.int64)
    np.cumsum(counts, out=ptr[1:])
    if buffers is None:
        idx = np.empty(nnz, dtype=np.uint32)
        xij, zij, fij = (np.empty(nnz) for _ in range(3))
    else:
        idx, xij, zij, fij = buffers.take(nnz)
    _fill(x, z, active, cid, start, order, xs, zs, nx, nz, r2max, h, ptr, idx, xij, zij, fij)  # fmt: skip
    return Neighbours(ptr, idx, xij, zij, fij, float(h))


def brute_force_pairs(x: np.ndarray, z: np.ndarray, active: np.ndarray, h: float) -> set:
    """Every (i, j), i active, j != i, with |r_i - r_j| < 2h, by checking all pairs."""
    d2 = (x[:, None] - x[None, :]) ** 2 + (z[:, None] - z[None, :]) ** 2
    np.fill_diagonal(d2, np.inf)
    ii, jj = np.nonzero(d2 < (2.0 * h) ** 2)
    keep = active[ii]
    return set(zip(ii[keep].tolist(), jj[keep].tolist(), strict=True))
