"""The exact projection's operator, div(grad phi), as pair coefficients built once a step.

The exact projection (:mod:`isphflume.reprojection`) applies the source stage's divergence
to the correct stage's gradient a few times a step, each time on a new phi.  Both are
linear in their argument and their geometry is the step's, so each is a sum over the
pairs with fixed coefficients:

    (grad phi)_i = sum_k g_k phi_j + d_i phi_i        (k over i's pairs, j = idx[k])
    (div v)_i    = sum_k e_k . (v_j - v_i)

with g_k, d_i from :func:`.consistent.fitted_gradient` (the fit's intercept
c = sum_k gamma_k phi_j folded in; d_i = -L_i gC_i where the fit is not taken, 0 where it
is) or :func:`.consistent.corrected_gradient`, and e_k = V_j F_ij L_i r_ij from
:func:`.fused.corrected_divergence`'s sums.  :func:`coefficients` builds them in one pass
over the pair arrays; :func:`divergence_of_gradient` then needs per pair only j and four
numbers, without the stored geometry's three nor the kernel's arithmetic.  The same
operator to round-off (the sums are reassociated), which tests/test_exact_pairs.py checks
against the two kernels it stands for.  Units: SI (g, d 1/m; e 1/m).
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from .consistent import FIT_MIN


@njit(cache=True, parallel=True)
def _coefficients(ptr, idx, xij, zij, fij, vol, fluid, include, lxx, lxz, lzz, ok, fit,
                  fit_min, cut, fxx, fxz, fzz, gx, gz, dx, dz, ex, ez, sx, sz):  # fmt: skip
    n = ptr.size - 1
    for i in prange(n):
        dx[i] = 0.0
        dz[i] = 0.0
        sx[i] = 0.0
        sz[i] = 0.0
        k0 = ptr[i]
        k1 = ptr[i + 1]
        if not fluid[i]:
            for k in range(k0, k1):
                gx[k] = 0.0
                gz[k] = 0.0
                ex[k] = 0.0
                ez[k] = 0.0
            continue
        # the gradient: w0 = -sum w_j and gC = sum V_j grad W over ``include``
        # (i's values in locals: the stores below could alias them for the compiler)
        mxx = lxx[i]
        mxz = lxz[i]
        mzz = lzz[i]
        w0 = 0.0
        cx = 0.0
        cz = 0.0
        for k in range(k0, k1):
            j = idx[k]
            if include[j]:
                vf = vol[j] * fij[k]
                w0 -= vf
                cx += vf * xij[k]
                cz += vf * zij[k]
        lcx = mxx * cx + mxz * cz
        lcz = mxz * cx + mzz * cz
        fitted = False
        inv_schur = 0.0
        if fit[i] and ok[i]:
            schur = w0 - (cx * lcx + cz * lcz)
            fitted = schur > fit_min * w0
            if fitted:
                inv_schur = 1.0 / schur
        keep = not cut[i]  # phi does not act on a splash: its row is 0 (isphflume.splashes)
        axx = fxx[i]
        axz = fxz[i]
        azz = fzz[i]
        tx = 0.0
        tz = 0.0
        for k in range(k0, k1):
            j = idx[k]
            vf = vol[j] * fij[k]
            rx = xij[k]
            rz = zij[k]
            bx = 0.0
            bz = 0.0
            if include[j] and keep:
                bx = vf * (mxx * rx + mxz * rz)
                bz = vf * (mxz * rx + mzz * rz)
                if fitted:
                    # the intercept's weight on phi_j, gamma = (-w_j - L gC . w_j r_ij)/schur
                    gamma = -vf * (1.0 + lcx * rx + lcz * rz) * inv_schur
                    bx -= gamma * lcx
                    bz -= gamma * lcz
            gx[k] = bx
            gz[k] = bz
            # the divergence over the fluid, with the fluid's L
            ax = 0.0
            az = 0.0
            if fluid[j]:
                ax = vf * (axx * rx + axz * rz)
                az = vf * (axz * rx + azz * rz)
            ex[k] = ax
            ez[k] = az
            tx += ax
            tz += az
        if keep and not fitted:
            dx[i] = -lcx
            dz[i] = -lcz
        sx[i] = tx
        sz[i] = tz


@njit(cache=True, parallel=True)
def _gradient(ptr, idx, fluid, gx, gz, dx, dz, take, x, phi, px, pz):  # fmt: skip
    """phi_i = x[take[i]] (0 where take[i] < 0), then grad phi on the fluid."""
    n = ptr.size - 1
    for i in prange(n):
        t = take[i]
        phi[i] = x[t] if t >= 0 else 0.0
    for i in prange(n):
        if not fluid[i]:
            px[i] = 0.0
            pz[i] = 0.0
            continue
        ax = dx[i] * phi[i]
        az = dz[i] * phi[i]
        for k in range(ptr[i], ptr[i + 1]):
            pj = phi[idx[k]]
            ax += gx[k] * pj
            az += gz[k] * pj
        px[i] = ax
        pz[i] = az


@njit(cache=True, inline="always")
def _div(ptr, idx, ex, ez, sx, sz, u, w, i):
    acc = -(sx[i] * u[i] + sz[i] * w[i])
    for k in range(ptr[i], ptr[i + 1]):
        j = idx[k]
        acc += ex[k] * u[j] + ez[k] * w[j]
    return acc


@njit(cache=True, parallel=True)
def _divergence(ptr, idx, fluid, ex, ez, sx, sz, u, w, out):  # fmt: skip
    for i in prange(ptr.size - 1):
        out[i] = _div(ptr, idx, ex, ez, sx, sz, u, w, i) if fluid[i] else 0.0


@njit(cache=True, parallel=True)
def _rows(ptr, idx, ex, ez, sx, sz, px, pz, particle, exact, indptr, indices, data, x, out):  # fmt: skip
    """Row u of the operator: -div(grad phi) at particle[u] where exact[u], else row u of
    the matrix (indptr, indices, data) times x."""
    for u in prange(out.size):
        if exact[u]:
            out[u] = -_div(ptr, idx, ex, ez, sx, sz, px, pz, particle[u])
        else:
            s = 0.0
            for k in range(indptr[u], indptr[u + 1]):
                s += data[k] * x[indices[k]]
            out[u] = s


class ExactPairs:
    """The coefficients of div(grad phi) over one step's pairs (see the module docstring),
    in buffers kept across steps (a fresh 24 MB a step at 40 000 particles costs its page
    faults)."""

    def __init__(self) -> None:
        self.capacity = 0
        self.n = 0
        self._pairs: tuple[np.ndarray, ...] = ()
        self._rows: tuple[np.ndarray, ...] = ()

    def build(self, nb, vol, fluid, include, lmat, fit, cut, lfluid) -> ExactPairs:
        """The coefficients of the consistent gradient over ``include`` with ``lmat``
        (``fitted_gradient``'s (lxx, lxz, lzz, ok) and its ``fit`` mask; rows in ``cut``
        0, a splash's) and of the corrected divergence over the fluid with ``lfluid``'s
        (lxx, lxz, lzz), on the fluid rows.  Returns self."""
        nnz, n = nb.idx.size, nb.ptr.size - 1
        if nnz > self.capacity or not self._pairs:
            self.capacity = int(1.25 * nnz) + 64
            self._pairs = tuple(np.empty(self.capacity) for _ in range(4))
        if n != self.n:
            self.n = n
            self._rows = tuple(np.empty(n) for _ in range(8))
        self.ptr, self.idx, self.fluid = nb.ptr, nb.idx, fluid
        self.gx, self.gz, self.ex, self.ez = (a[:nnz] for a in self._pairs)
        self.dx, self.dz, self.sx, self.sz, self.phi, self.px, self.pz, self.div = self._rows
        lxx, lxz, lzz, ok = lmat
        # FIT_MIN passed, not read as a global: numba's cache would keep an old value
        _coefficients(nb.ptr, nb.idx, nb.xij, nb.zij, nb.fij, vol, fluid, include, lxx, lxz,
                      lzz, ok, fit, FIT_MIN, cut, *lfluid[:3], self.gx, self.gz, self.dx, self.dz,
                      self.ex, self.ez, self.sx, self.sz)  # fmt: skip
        return self

    def divergence(self, u: np.ndarray, w: np.ndarray) -> np.ndarray:
        """The corrected divergence of (u, w) on the fluid (0 elsewhere; u's units per
        metre), a new array."""
        out = np.empty(self.n)
        _divergence(self.ptr, self.idx, self.fluid, self.ex, self.ez, self.sx, self.sz, u, w, out)  # fmt: skip
        return out

    def gradient(self, x: np.ndarray, take: np.ndarray):
        """grad phi on the fluid (Pa/m; 0 elsewhere), phi_i = x[take[i]] (0 where
        take[i] < 0): this object's buffers (phi, its x and z parts), overwritten by the
        next call."""
        _gradient(self.ptr, self.idx, self.fluid, self.gx, self.gz, self.dx, self.dz, take, x,
                  self.phi, self.px, self.pz)  # fmt: skip
        return self.phi, self.px, self.pz

    def divergence_of_gradient(self, phi: np.ndarray):
        """(div(grad phi) on the fluid (Pa/m^2), grad phi's x and z parts on the fluid
        (Pa/m)) for phi over all particles (Pa).  The three arrays are this object's
        buffers, overwritten by the next call: copy what is kept."""
        _, px, pz = self.gradient(phi, np.arange(self.n))
        _divergence(self.ptr, self.idx, self.fluid, self.ex, self.ez, self.sx, self.sz, px, pz,
                    self.div)  # fmt: skip
        return self.div, px, pz

    def operator_rows(self, x, take, particle, exact, matrix, out) -> None:
        """``out`` = the exact projection's rows for the unknowns x (Pa): -div(grad phi)
        (phi_i = x[take[i]], 0 where take[i] < 0) at particle[u] for the unknowns u in
        ``exact``, the CSR ``matrix``'s row u times x on the others.  grad phi is left in
        (self.px, self.pz)."""
        self.gradient(x, take)
        _rows(self.ptr, self.idx, self.ex, self.ez, self.sx, self.sz, self.px, self.pz,
              particle, exact, matrix.indptr, matrix.indices, matrix.data, x, out)  # fmt: skip


__all__ = ["ExactPairs"]
