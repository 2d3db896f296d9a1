"""The consistent operator pair: a gradient and a Laplacian exact for linear fields on
any support, the truncated ones under the free surface and at wall corners included.

Eq. 15's gradient and eq. 19's Laplacian are exact for a linear field only where the
kernel support is full and symmetric.  Under the free surface, in the corner between
the surface and a wall, and next to a dry wall (which is left out of the support: its
pressure is no extrapolation of the fluid's), neither is: a hydrostatic pressure is
then not a solution of the discrete PPE, and its discrete gradient does not balance
gravity.  Still water is no discrete equilibrium, and a long tank's surface roughens
from those places.

Over one neighbour set S_i (fluid, wet walls and their dummies):

- the gradient with kernel-gradient correction (Bonet & Lok 1999; Khayyer & Gotoh's
  KGC), G_i p = L_i sum_{j in S_i} V_j (p_j - p_i) grad_i W_ij, with
  L_i = M_i^-1, M_i = sum_j V_j r_ji (x) grad_i W_ij; exact for a linear p;
- the Laplacian of eq. 19 with its first-order error removed (after Schwaiger 2008 and
  Fatehi & Manzari 2011):
  lap_i p = sum_j c_ij (p_j - p_i) - b_i . G_i p, b_i = sum_j c_ij r_ji,
  c_ij = -2 V_j r_ij . grad_i W_ij / (r_ij^2 + eta^2) (eq. 19's coefficient, >= 0);
  zero for a linear p on any support.  Since G_i p reads only i's own neighbours, the
  row keeps eq. 19's stencil: its coefficients are c_ij - V_j F_ij (q_i . r_ij),
  q_i = L_i^T b_i (see :func:`laplacian_correction` and :mod:`.ppe`, which keeps them
  >= 0: an M-matrix row).

With both (and a surface condition and wall rows exact for a linear field, as the
extrapolated surface rows and the walls' Neumann rows are), the hydrostatic pressure is
the discrete PPE's solution and its discrete gradient is exactly rho g: a still tank is
a discrete equilibrium whatever its particle arrangement near the walls and surface.

Units: SI; L is dimensionless, q = L^T b in 1/m (b = sum_j c_ij r_ji, c_ij in 1/m^2).
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

#: a moment matrix with det(M) below this (a full support has det ~ 1, a flat free
#: surface ~ 0.5, the corner between a surface and a wall ~ 0.25) is too degenerate to
#: invert: a splash of a few particles.  Such a particle keeps L = I.
DET_MIN = 0.05


@njit(cache=True, parallel=True)
def correction_matrix(ptr, idx, xij, zij, fij, vol, mask, include, det_min):
    """L_i = M_i^-1 over the neighbours j with ``include[j]``, for i in ``mask``.

    M_i = sum_j V_j r_ji (x) grad_i W_ij = -sum_j V_j F_ij r_ij (x) r_ij (symmetric).
    Returned as (lxx, lxz, lzz, ok) (L is symmetric): the identity, and ok False,
    outside ``mask`` and where det M_i < det_min.
    """
    n = ptr.size - 1
    lxx = np.ones(n)
    lxz = np.zeros(n)
    lzz = np.ones(n)
    ok = np.zeros(n, dtype=np.bool_)
    for i in prange(n):
        if not mask[i]:
            continue
        sxx = 0.0
        sxz = 0.0
        szz = 0.0
        for k in range(ptr[i], ptr[i + 1]):
            j = idx[k]
            if not include[j]:
                continue
            c = -vol[j] * fij[k]
            sxx += c * xij[k] * xij[k]
            sxz += c * xij[k] * zij[k]
            szz += c * zij[k] * zij[k]
        det = sxx * szz - sxz * sxz
        if det < det_min or sxx <= 0.0:
            continue
        lxx[i] = szz / det
        lxz[i] = -sxz / det
        lzz[i] = sxx / det
        ok[i] = True
    return lxx, lxz, lzz, ok


@njit(cache=True, parallel=True)
def corrected_gradient(ptr, idx, xij, zij, fij, vol, a, ad, mask, include, lxx, lxz, lzz, ok):
    """G_i a = L_i sum_{j: include[j]} V_j (ad_j - a_i) grad_i W_ij on ``mask``.

    ``ad[j]`` is the value neighbour j carries (a dummy's pressure is its wall's plus
    its hydrostatic offset); ``a[i]`` the particle's own; (lxx, lxz, lzz, ok) from
    :func:`correction_matrix` (where ok is False, L is the identity already).  Units of
    a per metre.
    """
    n = ptr.size - 1
    gx = np.zeros(n)
    gz = np.zeros(n)
    for i in prange(n):
        if not mask[i]:
            continue
        sx = 0.0
        sz = 0.0
        for k in range(ptr[i], ptr[i + 1]):
            j = idx[k]
            if not include[j]:
                continue
            c = vol[j] * (ad[j] - a[i]) * fij[k]
            sx += c * xij[k]
            sz += c * zij[k]
        gx[i] = lxx[i] * sx + lxz[i] * sz
        gz[i] = lxz[i] * sx + lzz[i] * sz
    return gx, gz


#: the fitted gradient's Schur complement W0 - gC . L gC (see :func:`fitted_gradient`)
#: below this fraction of W0: the neighbours lie nearly on a line through the particle,
#: and no plane through them is determined; the particle keeps its own p_i
FIT_MIN = 1e-3


@njit(cache=True, parallel=True)
def fitted_gradient(ptr, idx, xij, zij, fij, vol, a, ad, mask, include, lxx, lxz, lzz, ok, fit):
    """The slope of the linear least-squares fit of the neighbours' ``ad`` around r_i,
    for i in ``mask`` (units of a per metre), with weights w_j = -V_j F_ij >= 0
    (grad_i W_ij = F_ij r_ij).

    Fitting a_j ~ c + g . r_ji over the included j, the normal equations are
    W0 c + gC . g = P0 and gC c + M g = S, with W0 = sum w_j, gC = sum V_j grad_i W_ij,
    M_i of :func:`correction_matrix`, P0 = sum w_j a_j and S = sum V_j a_j grad_i W_ij;
    so c = (P0 - gC . L S) / (W0 - gC . L gC) and g = L (S - c gC).  That is
    :func:`corrected_gradient` with the particle's own value a_i replaced by c, the fit's
    value at r_i: exact for a linear field as it is (the fit is then the field), but a
    particle's own pressure no longer enters its own gradient.  On a support the free
    surface truncates, gC (which points into the fluid) is not 0 and the corrected
    gradient reads a peak of p_i as the slope -(p_i - p_j) L gC: the peak pushes its
    particle into its neighbours, which compresses its support and raises the peak the
    next step (the particle-scale instability of the near-surface band).  On a full,
    symmetric support gC = 0 and the two agree.

    Only on particles in ``fit``: elsewhere, where L is no inverse (``ok`` False) and
    where the fit is not determined (FIT_MIN), c = a_i, the corrected gradient.  A
    free-surface particle's p_i is its boundary condition's (0, or extrapolated to 0 at
    the surface beyond it), not the PPE's: its own p_i is what holds it to the surface.
    Fitted through its neighbours, whose pressures do not depend on where it is, the
    gradient on a surface particle balanced gravity at any height, and a shoreline's
    surface particle rose 8 % faster each step from rest (measured, runup case)."""
    n = ptr.size - 1
    gx = np.zeros(n)
    gz = np.zeros(n)
    for i in prange(n):
        if not mask[i]:
            continue
        w0 = 0.0
        p0 = 0.0
        cx = 0.0
        cz = 0.0
        sx = 0.0
        sz = 0.0
        for k in range(ptr[i], ptr[i + 1]):
            j = idx[k]
            if not include[j]:
                continue
            vf = vol[j] * fij[k]
            w0 -= vf
            p0 -= vf * ad[j]
            cx += vf * xij[k]
            cz += vf * zij[k]
            sx += vf * ad[j] * xij[k]
            sz += vf * ad[j] * zij[k]
        c = a[i]
        if fit[i] and ok[i]:
            lcx = lxx[i] * cx + lxz[i] * cz
            lcz = lxz[i] * cx + lzz[i] * cz
            schur = w0 - (cx * lcx + cz * lcz)
            if schur > FIT_MIN * w0:
                c = (p0 - (lcx * sx + lcz * sz)) / schur
        sx -= c * cx
        sz -= c * cz
        gx[i] = lxx[i] * sx + lxz[i] * sz
        gz[i] = lxz[i] * sx + lzz[i] * sz
    return gx, gz


@njit(cache=True, inline="always")
def coefficient(vol_j, fij, xij, zij, eta2, qx, qz):
    """The consistent Laplacian's coefficient of (p_j - p_i) in row i (1/m^2): eq. 19's
    c_ij = -2 V_j r_ij . grad_i W_ij / (r_ij^2 + eta^2), less V_j F_ij (q_i . r_ij)."""
    r2 = xij * xij + zij * zij
    c = -2.0 * vol_j * r2 * fij / (r2 + eta2)
    c -= vol_j * fij * (qx * xij + qz * zij)
    return c


@njit(cache=True, parallel=True)
def laplacian_correction(ptr, idx, xij, zij, fij, vol, eta2, mask, include, lxx, lxz, lzz, ok):
    """q_i = L_i^T b_i, b_i = sum_{j: include[j]} c_ij r_ji, for i in ``mask`` where L_i
    is a true inverse (``ok``); 0 elsewhere, where the row stays eq. 19's (1/m).

    With it the consistent Laplacian's coefficient of (p_i - p_j) in row i is
    c_ij - V_j F_ij (q_i . r_ij): zero lap for a linear field on any support.  b_i (and
    q_i) vanish on a full, symmetric support, where the row is eq. 19's.
    """
    n = ptr.size - 1
    qx = np.zeros(n)
    qz = np.zeros(n)
    for i in prange(n):
        if not (mask[i] and ok[i]):
            continue
        bx = 0.0
        bz = 0.0
        for k in range(ptr[i], ptr[i + 1]):
            j = idx[k]
            if not include[j]:
                continue
            r2 = xij[k] * xij[k] + zij[k] * zij[k]
            c = -2.0 * vol[j] * r2 * fij[k] / (r2 + eta2)
            bx -= c * xij[k]  # r_ji = -r_ij
            bz -= c * zij[k]
        qx[i] = lxx[i] * bx + lxz[i] * bz
        qz[i] = lxz[i] * bx + lzz[i] * bz
    return qx, qz


def consistent_laplacian(ptr, idx, xij, zij, fij, vol, p, pd, eta2, mask, include, q):
    """lap_i p = sum_j (c_ij - V_j F_ij q_i . r_ij)(pd_j - p_i) over included j (Pa/m^2):
    what a PPE row of the consistent scheme applies (for tests; the PPE assembles it)."""
    return _consistent_laplacian(
        ptr, idx, xij, zij, fij, vol, p, pd, eta2, mask, include, q[0], q[1]
    )


@njit(cache=True, parallel=True)
def _consistent_laplacian(ptr, idx, xij, zij, fij, vol, p, pd, eta2, mask, include, qx, qz):
    n = ptr.size - 1
    out = np.zeros(n)
    for i in prange(n):
        if not mask[i]:
            continue
        s = 0.0
        for k in range(ptr[i], ptr[i + 1]):
            j = idx[k]
            if not include[j]:
                continue
            c = coefficient(vol[j], fij[k], xij[k], zij[k], eta2, qx[i], qz[i])
            s += c * (pd[j] - p[i])
        out[i] = s
    return out


@njit(cache=True, parallel=True)
def viscous_laplacian(ptr, idx, xij, zij, fij, vol, u, w, eta2, mask, qx, qz):
    """(lap u_i, lap w_i) over the neighbours in ``mask`` (1/(m s)), for i in ``mask``:
    the consistent Laplacian (zero for a linear velocity on any support) with its
    coefficients kept >= 0, as in the PPE's rows, so that nu dt lap u damps (an M-matrix
    row: no new extremum of u).  (qx, qz) from :func:`laplacian_correction` over the
    same set.  A smooth flow's lap u is its true one, small; a particle-scale
    disturbance's is eq. 19's."""
    n = ptr.size - 1
    lu = np.zeros(n)
    lw = np.zeros(n)
    for i in prange(n):
        if not mask[i]:
            continue
        su = 0.0
        sw = 0.0
        for k in range(ptr[i], ptr[i + 1]):
            j = idx[k]
            if not mask[j]:
                continue
            c = max(coefficient(vol[j], fij[k], xij[k], zij[k], eta2, qx[i], qz[i]), 0.0)
            su += c * (u[j] - u[i])
            sw += c * (w[j] - w[i])
        lu[i] = su
        lw[i] = sw
    return lu, lw


__all__ = [
    "DET_MIN",
    "coefficient",
    "viscous_laplacian",
    "consistent_laplacian",
    "correction_matrix",
    "corrected_gradient",
    "fitted_gradient",
    "FIT_MIN",
    "laplacian_correction",
]
