"""Several of a step's pair sums in one pass over the pairs (the same numbers, fewer passes).

A pass over the pair arrays (28 bytes a pair, sph.neighbours) costs about as much as
streaming them from memory once: beyond some 10^4 particles they leave the caches, and
a sum that reads one neighbour's values costs little beside the pass.  The predict and
source stages make up to nine such passes a step (two correction matrices, four
corrected gradients, the viscous acceleration, the particle-scale viscosity's
Laplacian and its correction); here they take two: :func:`predict_sums` and
:func:`corrected_divergence`.  Within particle i's row the sums that need L_i (or q_i)
first take a second (third) loop over i's neighbours, which are in the cache by then.

Every sum is the one of the function it stands for, term by term in the same order, so
the results are the same bits (tests/test_fused.py compares them):

- :func:`.consistent.correction_matrix` (the fluid's, ``lfluid``, and the consistent
  gradient's over ``include``, ``lmat``),
- :func:`.consistent.corrected_gradient` of u and w with ``lfluid`` (grad u^n),
- :func:`.operators.viscous_acceleration` (eq. 18),
- :func:`.consistent.laplacian_correction` with ``lfluid`` and
  :func:`.consistent.viscous_laplacian` (the particle-scale viscosity),
- :func:`.consistent.corrected_gradient` of u* (its x part) and w* (its z part): the
  corrected divergence tr(L grad u*).
"""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
from numba import njit, prange

from .consistent import coefficient


@njit(cache=True, inline="always")
def _inverse(sxx, sxz, szz, det_min, lxx, lxz, lzz, ok, i):
    """consistent.correction_matrix's inversion of M_i, into row i of its outputs."""
    det = sxx * szz - sxz * sxz
    if det < det_min or sxx <= 0.0:
        return
    lxx[i] = szz / det
    lxz[i] = -sxz / det
    lzz[i] = sxx / det
    ok[i] = True


@njit(cache=True, parallel=True)
def _predict_sums(ptr, idx, xij, zij, fij, vol, u, w, link, fluid, skip, include, nu, eta2,
                  det_fluid, det_lmat, want_lfluid, want_grad, want_lmat, want_vlap, want_q,
                  marked, fxx, fxz, fzz, fok, gux, guz, gwx, gwz, mxx, mxz, mzz, mok, ax, az,
                  lu, lw, qx_out, qz_out, near):  # fmt: skip
    n = ptr.size - 1
    for i in prange(n):
        if not fluid[i]:
            continue
        k0 = ptr[i]
        k1 = ptr[i + 1]
        # one loop for every sum that needs nothing of i's but its pairs: M over the
        # fluid and over ``include``, eq. 18's sum, grad u^n's and grad w^n's sums over
        # the fluid (L_i applies after the loop) and b_i of the Laplacian's correction
        axx = 0.0
        axz = 0.0
        azz = 0.0
        bxx = 0.0
        bxz = 0.0
        bzz = 0.0
        sx = 0.0
        sz = 0.0
        sux = 0.0
        suz = 0.0
        swx = 0.0
        swz = 0.0
        bx = 0.0
        bz = 0.0
        qbx = 0.0
        qbz = 0.0
        has = False
        for k in range(k0, k1):
            jj = idx[k]
            has |= marked[jj]
            c0 = 0.0  # eq. 19's c_ij, once a pair for nu_p's and the PPE's corrections
            have_c0 = False
            if fluid[jj]:
                if want_lfluid:
                    c = -vol[jj] * fij[k]
                    axx += c * xij[k] * xij[k]
                    axz += c * xij[k] * zij[k]
                    azz += c * zij[k] * zij[k]
                if want_grad:
                    cu = vol[jj] * (u[jj] - u[i]) * fij[k]
                    sux += cu * xij[k]
                    suz += cu * zij[k]
                    cw = vol[jj] * (w[jj] - w[i]) * fij[k]
                    swx += cw * xij[k]
                    swz += cw * zij[k]
                if want_vlap:
                    r2 = xij[k] * xij[k] + zij[k] * zij[k]
                    c0 = -2.0 * vol[jj] * r2 * fij[k] / (r2 + eta2)
                    have_c0 = True
                    bx -= c0 * xij[k]  # r_ji = -r_ij
                    bz -= c0 * zij[k]
            if want_lmat and include[jj]:
                c = -vol[jj] * fij[k]
                bxx += c * xij[k] * xij[k]
                bxz += c * xij[k] * zij[k]
                bzz += c * zij[k] * zij[k]
                if want_q:
                    if not have_c0:
                        r2 = xij[k] * xij[k] + zij[k] * zij[k]
                        c0 = -2.0 * vol[jj] * r2 * fij[k] / (r2 + eta2)
                    qbx -= c0 * xij[k]
                    qbz -= c0 * zij[k]
            if not skip[jj]:
                j = link[jj]
                dot = (u[i] - u[j]) * xij[k] + (w[i] - w[j]) * zij[k]
                r2 = xij[k] * xij[k] + zij[k] * zij[k]
                c = 8.0 * nu * vol[jj] * dot / (r2 + eta2) * fij[k]
                sx += c * xij[k]
                sz += c * zij[k]
        ax[i] = sx
        az[i] = sz
        near[i] = has
        if want_lfluid:
            _inverse(axx, axz, azz, det_fluid, fxx, fxz, fzz, fok, i)
        if want_lmat:
            _inverse(bxx, bxz, bzz, det_lmat, mxx, mxz, mzz, mok, i)
            if want_q and mok[i]:
                qx_out[i] = mxx[i] * qbx + mxz[i] * qbz
                qz_out[i] = mxz[i] * qbx + mzz[i] * qbz
        if want_grad:
            gux[i] = fxx[i] * sux + fxz[i] * suz
            guz[i] = fxz[i] * sux + fzz[i] * suz
            gwx[i] = fxx[i] * swx + fxz[i] * swz
            gwz[i] = fxz[i] * swx + fzz[i] * swz
        if not want_vlap:
            continue
        qx = 0.0
        qz = 0.0
        if fok[i]:
            qx = fxx[i] * bx + fxz[i] * bz
            qz = fxz[i] * bx + fzz[i] * bz
        # the consistent Laplacian of u and w over the fluid, coefficients kept >= 0
        su = 0.0
        sw = 0.0
        for k in range(k0, k1):
            j = idx[k]
            if not fluid[j]:
                continue
            c = max(coefficient(vol[j], fij[k], xij[k], zij[k], eta2, qx, qz), 0.0)
            su += c * (u[j] - u[i])
            sw += c * (w[j] - w[i])
        lu[i] = su
        lw[i] = sw


def predict_sums(nb, vol, u, w, link, fluid, skip, nu, eta2, det_fluid, include=None,
                 det_lmat=0.0, lfluid=False, grad=False, vlap=False, marked=None,
                 q=False):  # fmt: skip
    """The predict stage's pair sums in one pass, on the ``fluid`` particles (which are
    the mask and, but for eq. 18, the neighbour set):

    lfluid  consistent.correction_matrix over the fluid (det_fluid), with ``lfluid``
            (or ``grad`` or ``vlap``, which need it); else None
    grad_u  (du/dx, du/dz, dw/dx, dw/dz): consistent.corrected_gradient of u and w over
            the fluid with lfluid, with ``grad``; else None
    lmat    consistent.correction_matrix over ``include`` (det_lmat), when given; else None
    visc    (ax, az), operators.viscous_acceleration with nu, eta2 and ``skip``
    lap     (lap u, lap w), consistent.viscous_laplacian with the laplacian_correction
            of lfluid over the fluid, with ``vlap``; else None
    near    fluid particles with a neighbour in ``marked`` (the wall particles: those
            the wall guard and the shift's wall trim can act on), with ``marked``; else
            None
    q       the PPE's consistent Laplacian's correction q_i over ``include`` with lmat
            (consistent.laplacian_correction over the fluid rows; 0 where lmat is not a
            true inverse), with ``q`` and ``include``; else None
    """
    if q and include is None:
        raise ValueError("q is over include: give include")
    n = nb.ptr.size - 1
    want_lfluid = bool(lfluid or grad or vlap)
    want_lmat = include is not None

    def matrix():
        return np.ones(n), np.zeros(n), np.ones(n), np.zeros(n, dtype=np.bool_)

    lf = matrix()
    lm = matrix() if want_lmat else (lf[0][:0], lf[1][:0], lf[2][:0], lf[3][:0])
    gu = tuple(np.zeros(n) for _ in range(4)) if grad else tuple(np.zeros(0) for _ in range(4))
    ax, az = np.zeros(n), np.zeros(n)
    lu, lw = (np.zeros(n), np.zeros(n)) if vlap else (np.zeros(0), np.zeros(0))
    inc = include if want_lmat else fluid
    qx, qz = (np.zeros(n), np.zeros(n)) if q else (np.zeros(0), np.zeros(0))
    near = np.zeros(n, dtype=np.bool_)
    mark = np.zeros(n, dtype=np.bool_) if marked is None else marked
    _predict_sums(nb.ptr, nb.idx, nb.xij, nb.zij, nb.fij, vol, u, w, link, fluid, skip, inc,
                  float(nu), float(eta2), float(det_fluid), float(det_lmat), want_lfluid, grad,
                  want_lmat, vlap, bool(q), mark, *lf, *gu, *lm, ax, az, lu, lw, qx, qz,
                  near)  # fmt: skip
    return SimpleNamespace(
        lfluid=lf if want_lfluid else None,
        grad_u=gu if grad else None,
        lmat=lm if want_lmat else None,
        visc=(ax, az),
        lap=(lu, lw) if vlap else None,
        near=near if marked is not None else None,
        q=(qx, qz) if q else None,
    )


@njit(cache=True, parallel=True)
def corrected_divergence(ptr, idx, xij, zij, fij, vol, u, w, mask, include, lxx, lxz, lzz):
    """tr(L grad u) = (G u)_x + (G w)_z on ``mask`` (0 elsewhere), G the corrected
    gradient (consistent.corrected_gradient) over the neighbours in ``include``: its two
    calls' sums in one pass (1/s)."""
    n = ptr.size - 1
    out = np.zeros(n)
    for i in prange(n):
        if not mask[i]:
            continue
        sux = 0.0
        suz = 0.0
        swx = 0.0
        swz = 0.0
        for k in range(ptr[i], ptr[i + 1]):
            j = idx[k]
            if not include[j]:
                continue
            cu = vol[j] * (u[j] - u[i]) * fij[k]
            sux += cu * xij[k]
            suz += cu * zij[k]
            cw = vol[j] * (w[j] - w[i]) * fij[k]
            swx += cw * xij[k]
            swz += cw * zij[k]
        out[i] = (lxx[i] * sux + lxz[i] * suz) + (lxz[i] * swx + lzz[i] * swz)
    return out


__all__ = ["predict_sums", "corrected_divergence"]
