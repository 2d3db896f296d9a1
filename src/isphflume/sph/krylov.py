"""Preconditioned Krylov solves of the PPE in numba: BiCGSTAB, restarted GMRES and CG,
and the sparse kernels they and the multigrid preconditioner share (matvec, residual,
dot products over a :class:`CSR` matrix's arrays).

scipy's Krylov loops run one vector operation at a time in Python, with BLAS dot products
whose worker threads, on a 2-core machine, fight numba's for the cores; here every vector
operation is a numba loop.  The preconditioners (one V-cycle over an algebraic-multigrid
hierarchy, or Jacobi) are :mod:`.multigrid`'s.  Every reduction (dot products, norms) sums
fixed chunks in a fixed order: a solve gives the same bits whatever the number of numba
threads.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
from numba import njit, prange

from ..indices import unsigned

BLOCKS = 16  # chunks of a reduction, and row blocks of a Gauss-Seidel sweep (.multigrid)
#: a matrix with fewer rows is applied on one thread, a vector shorter than VECTOR_PARALLEL
#: reduced on one: below these a parallel region costs more than it saves (with
#: OMP_WAIT_POLICY=passive a region wakes sleeping threads, tens of microseconds).  The
#: serial and parallel kernels compute the same rows and chunks in the same order: the
#: same bits.
MATRIX_PARALLEL = 4096
VECTOR_PARALLEL = 131072


@njit(cache=True, inline="always")
def _row_times(indptr, indices, data, x, i):
    s = 0.0
    for k in range(indptr[i], indptr[i + 1]):
        s += data[k] * x[indices[k]]
    return s


@njit(cache=True, inline="always")
def _row_residual(indptr, indices, data, x, b, i):
    s = b[i]
    for k in range(indptr[i], indptr[i + 1]):
        s -= data[k] * x[indices[k]]
    return s


@njit(cache=True, parallel=True)
def _matvec_threads(indptr, indices, data, x, out):
    for i in prange(indptr.size - 1):
        out[i] = _row_times(indptr, indices, data, x, i)


@njit(cache=True)
def _matvec_serial(indptr, indices, data, x, out):
    for i in range(indptr.size - 1):
        out[i] = _row_times(indptr, indices, data, x, i)


def matvec(indptr, indices, data, x, out):
    """out = A x for a CSR matrix."""
    if indptr.size - 1 >= MATRIX_PARALLEL:
        _matvec_threads(indptr, indices, data, x, out)
    else:
        _matvec_serial(indptr, indices, data, x, out)


@njit(cache=True, parallel=True)
def _residual_threads(indptr, indices, data, x, b, out):
    for i in prange(indptr.size - 1):
        out[i] = _row_residual(indptr, indices, data, x, b, i)


@njit(cache=True)
def _residual_serial(indptr, indices, data, x, b, out):
    for i in range(indptr.size - 1):
        out[i] = _row_residual(indptr, indices, data, x, b, i)


def residual(indptr, indices, data, x, b, out):
    """out = b - A x."""
    if indptr.size - 1 >= MATRIX_PARALLEL:
        _residual_threads(indptr, indices, data, x, b, out)
    else:
        _residual_serial(indptr, indices, data, x, b, out)


@njit(cache=True, inline="always")
def _chunk_dot(a, b, c):
    n = a.size
    s = 0.0
    for i in range(c * n // BLOCKS, (c + 1) * n // BLOCKS):
        s += a[i] * b[i]
    return s


@njit(cache=True, parallel=True)
def _dot_threads(a, b):
    part = np.zeros(BLOCKS)
    for c in prange(BLOCKS):
        part[c] = _chunk_dot(a, b, c)
    total = 0.0
    for c in range(BLOCKS):
        total += part[c]
    return total


@njit(cache=True)
def _dot_serial(a, b):
    total = 0.0
    for c in range(BLOCKS):
        total += _chunk_dot(a, b, c)
    return total


def dot(a, b):
    """sum a_i b_i, summed in BLOCKS fixed chunks (the same bits on any thread count)."""
    if a.size >= VECTOR_PARALLEL:
        return _dot_threads(a, b)
    return _dot_serial(a, b)


@njit(cache=True)
def _axpby(a, x, b, y, out):
    """out = a x + b y."""
    for i in range(x.size):
        out[i] = a * x[i] + b * y[i]


@njit(cache=True)
def _scaled(a, x, out):
    """out = a x."""
    for i in range(x.size):
        out[i] = a * x[i]


@njit(cache=True, parallel=True)
def diagonal_inverse(indptr, indices, data):
    """1 / (sum of row i's entries in column i), 0 where that sum is 0."""
    n = indptr.size - 1
    out = np.zeros(n)
    for i in prange(n):
        d = 0.0
        for k in range(indptr[i], indptr[i + 1]):
            if indices[k] == i:
                d += data[k]
        if d != 0.0:
            out[i] = 1.0 / d
    return out


@dataclass
class CSR:
    """A CSR matrix's arrays (duplicates and unsorted rows allowed)."""

    indptr: np.ndarray
    indices: np.ndarray
    data: np.ndarray
    shape: tuple[int, int]

    @classmethod
    def of(cls, m) -> CSR:
        """The arrays of a scipy CSR matrix, its indices unsigned (:func:`unsigned`)."""
        m = m if sp.isspmatrix_csr(m) else sp.csr_matrix(m)
        return cls(
            unsigned(m.indptr), unsigned(m.indices), m.data.astype(np.float64, copy=False), m.shape
        )

    def diagonal_inverse(self) -> np.ndarray:
        return diagonal_inverse(self.indptr, self.indices, self.data)

    def matvec(self, x: np.ndarray, out: np.ndarray | None = None) -> np.ndarray:
        if out is None:
            out = np.empty(self.shape[0])
        matvec(self.indptr, self.indices, self.data, x, out)
        return out


def _start(a: CSR, b: np.ndarray, x0: np.ndarray, rtol: float):
    """The first iterate (a copy of x0, or 0 when b = 0), its residual and the absolute
    tolerance."""
    b = np.asarray(b, dtype=np.float64)
    x = x0.astype(np.float64, copy=True)
    if not b.any():
        x[:] = 0.0  # the solution of A x = 0 (any tolerance relative to |b| = 0 fails)
    r = np.empty_like(b)
    if isinstance(a, CSR):
        residual(a.indptr, a.indices, a.data, x, b, r)
    elif not x.any():  # an operator with matvec alone, from 0: r = b, no product
        r[:] = b
    else:
        raise ValueError("an operator with matvec alone starts from x0 = 0")
    return x, r, rtol * np.sqrt(dot(b, b))


def bicgstab(a: CSR, b: np.ndarray, x0: np.ndarray, m, rtol: float, maxiter: int):
    """Preconditioned BiCGSTAB (van der Vorst 1992) for A x = b from x0.

    Stops when |b - A x| <= rtol |b|.  Returns (x, iterations, converged).
    """
    x, r, tol = _start(a, b, x0, rtol)
    if np.sqrt(dot(r, r)) <= tol:
        return x, 0, True
    r_hat = r.copy()
    p = np.zeros_like(b)
    v = np.zeros_like(b)
    t = np.empty_like(b)
    rho = alpha = omega = 1.0
    for it in range(1, maxiter + 1):
        rho_new = dot(r_hat, r)
        if rho_new == 0.0 or omega == 0.0:
            return x, it, False  # breakdown
        beta = (rho_new / rho) * (alpha / omega)
        _axpby(1.0, p, -omega, v, p)
        _axpby(1.0, r, beta, p, p)  # p = r + beta (p - omega v)
        p_hat = m.apply(p)
        a.matvec(p_hat, v)
        rv = dot(r_hat, v)
        if rv == 0.0:
            return x, it, False  # breakdown
        alpha = rho_new / rv
        _axpby(1.0, r, -alpha, v, r)  # s, kept in r
        if np.sqrt(dot(r, r)) <= tol:
            _axpby(1.0, x, alpha, p_hat, x)
            return x, it, True
        s_hat = m.apply(r)
        a.matvec(s_hat, t)
        tt = dot(t, t)
        omega = dot(t, r) / tt if tt > 0.0 else 0.0
        _axpby(1.0, x, alpha, p_hat, x)
        _axpby(1.0, x, omega, s_hat, x)
        _axpby(1.0, r, -omega, t, r)
        rho = rho_new
        if np.sqrt(dot(r, r)) <= tol:
            return x, it, True
    return x, maxiter, False


def gmres(
    a: CSR,
    b: np.ndarray,
    x0: np.ndarray,
    m,
    rtol: float,
    maxiter: int,
    restart=30,
    coefficients: list | None = None,
):
    """Right-preconditioned restarted GMRES (Saad & Schultz 1986) for A x = b from x0.

    ``a`` is a :class:`CSR`, or any operator with ``matvec(x, out)`` when x0 = 0 and
    ``restart`` is at least ``maxiter`` (a restart recomputes the residual from the CSR
    arrays; from 0 the first product is the first Krylov vector's).  With a
    ``coefficients`` list, each cycle's y is appended to it: x = x0 + sum_i y_i M^-1 v_i
    over the cycle's Krylov vectors, in the order ``a`` saw them (so a caller can build
    any linear function of x from its values on those vectors).

    x = x0 + Z y with z_j = M^-1 v_j (the z_j are kept, as in flexible GMRES, so that the
    update needs no further application of M): the residual the Givens rotations track is
    the true, unpreconditioned one, |b - A x| = |beta e1 - H y| (up to round-off), and it
    is minimised over the Krylov space.  Arnoldi by modified Gram-Schmidt; every
    ``restart`` steps x is updated and the true residual b - A x recomputed (a solve that
    ends inside a cycle trusts the rotations' estimate, as :func:`bicgstab` trusts its
    recursive residual).  One iteration is one application of M and one product with A
    (BiCGSTAB's iteration is two of each).

    Stops when |b - A x| <= rtol |b|.  Returns (x, iterations, converged), iterations the
    applications of M; a singular least-squares problem (the Krylov space invariant but
    the solution outside it) is reported as not converged, not raised.
    """
    if not isinstance(a, CSR) and restart < maxiter:
        raise ValueError("an operator with matvec alone cannot restart: restart >= maxiter")
    x, r, tol = _start(a, b, x0, rtol)
    beta = np.sqrt(dot(r, r))
    if beta <= tol:
        return x, 0, True
    steps = max(1, min(int(restart), int(maxiter)))
    n = b.size
    v = [np.empty(n) for _ in range(steps + 1)]
    z = [None] * steps
    h = np.zeros((steps + 1, steps))
    cs = np.zeros(steps)
    sn = np.zeros(steps)
    g = np.zeros(steps + 1)
    w = np.empty(n)
    it = 0
    while True:
        _scaled(1.0 / beta, r, v[0])
        g[:] = 0.0
        g[0] = beta
        k = 0  # columns of this cycle's least-squares problem
        stop = False  # the cycle ends the solve (converged, invariant space or breakdown)
        singular = False
        while k < steps and it < maxiter:
            zk = m.apply(v[k])
            it += 1
            a.matvec(zk, w)
            for i in range(k + 1):  # modified Gram-Schmidt
                hik = dot(w, v[i])
                h[i, k] = hik
                _axpby(1.0, w, -hik, v[i], w)
            hk1 = float(np.sqrt(dot(w, w)))
            h[k + 1, k] = hk1
            for i in range(k):  # the earlier rotations on the new column
                t = cs[i] * h[i, k] + sn[i] * h[i + 1, k]
                h[i + 1, k] = -sn[i] * h[i, k] + cs[i] * h[i + 1, k]
                h[i, k] = t
            d = float(np.hypot(h[k, k], hk1))
            if d == 0.0:  # H singular: this column adds nothing, the space is invariant
                singular = stop = True
                break
            cs[k], sn[k] = h[k, k] / d, hk1 / d
            h[k, k], h[k + 1, k] = d, 0.0
            g[k + 1] = -sn[k] * g[k]
            g[k] = cs[k] * g[k]
            z[k] = zk
            k += 1
            if abs(g[k]) <= tol or hk1 == 0.0:  # converged, or an invariant space
                stop = True
                break
            _scaled(1.0 / hk1, w, v[k])
        y = np.zeros(k)
        for i in range(k - 1, -1, -1):  # back-substitution, H upper triangular now
            y[i] = (g[i] - h[i, i + 1 : k] @ y[i + 1 :]) / h[i, i]
        for i in range(k):
            _axpby(1.0, x, y[i], z[i], x)
        if coefficients is not None:
            coefficients.append(y)
        if singular:
            return x, it, False
        if stop and abs(g[k]) <= tol:
            return x, it, True
        if it >= maxiter:
            return x, it, False
        residual(a.indptr, a.indices, a.data, x, b, r)  # restart from the true residual
        beta = np.sqrt(dot(r, r))
        if beta <= tol:
            return x, it, True


def cg(a: CSR, b: np.ndarray, x0: np.ndarray, m, rtol: float, maxiter: int):
    """Preconditioned conjugate gradients (symmetric A and M).  As :func:`bicgstab`."""
    x, r, tol = _start(a, b, x0, rtol)
    if np.sqrt(dot(r, r)) <= tol:
        return x, 0, True
    z = m.apply(r)
    p = z.copy()
    q = np.empty_like(b)
    rz = dot(r, z)
    for it in range(1, maxiter + 1):
        a.matvec(p, q)
        pq = dot(p, q)
        if pq == 0.0:
            return x, it, False
        alpha = rz / pq
        _axpby(1.0, x, alpha, p, x)
        _axpby(1.0, r, -alpha, q, r)
        if np.sqrt(dot(r, r)) <= tol:
            return x, it, True
        z = m.apply(r)
        rz_new = dot(r, z)
        if rz == 0.0:
            return x, it, False  # breakdown (an indefinite preconditioner)
        _axpby(1.0, z, rz_new / rz, p, p)
        rz = rz_new
    return x, maxiter, False


__all__ = [
    "CSR",
    "bicgstab",
    "gmres",
    "cg",
    "matvec",
    "residual",
    "dot",
]
