"""Sums that read where a particle's support is cut short: the free surface's and the
particle shift's.

grad C_i = sum_j V_j grad_i W_ij is zero inside a uniform support and points into the
fluid where the support is truncated: -grad C/|grad C| is the outward normal that
:mod:`.freesurface` scans along, and -D grad C the Fickian shift
(:func:`shifting_displacement`).  The classification takes grad C, div r
(:func:`.operators.divergence_of_position`) and the fluid neighbour counts (splashes,
the band within a support of the surface, the shoreline) in one pass
(:func:`support_sums`); then the normal of the line through the surface particles
(:func:`surface_line_normal`), and the depth ell below a surface particle of the
Shepard mean of the fluid beneath it (:func:`surface_depth`), from which the PPE's
extrapolated surface rows (:mod:`.ppe`) put p = 0 on the surface.  Pair geometry as in
:mod:`.operators`.  Units: SI.
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from .kernel import alpha_d, w_of_r2


@njit(cache=True, parallel=True)
def support_sums(ptr, idx, xij, zij, fij, vol, active, fluid, include):
    """The classification's three sums, in one pass over the pairs:
    :func:`.operators.divergence_of_position` on ``active`` and
    :func:`concentration_gradient` on ``fluid`` (1/m), both over the neighbours j with
    ``include[j]``, and :func:`fluid_neighbour_count` (every particle); with ``include``
    everywhere true, the same bits as those three.  Returns (div_r, gcx, gcz, n_fluid)."""
    n = ptr.size - 1
    div_r = np.zeros(n)
    gx = np.zeros(n)
    gz = np.zeros(n)
    count = np.zeros(n, dtype=np.int64)
    for i in prange(n):
        s = 0.0
        cx = 0.0
        cz = 0.0
        c = 0
        for k in range(ptr[i], ptr[i + 1]):
            j = idx[k]
            if fluid[j]:
                c += 1
            if not include[j]:
                continue
            s -= vol[j] * (xij[k] * xij[k] + zij[k] * zij[k]) * fij[k]
            v = vol[j] * fij[k]
            cx += v * xij[k]
            cz += v * zij[k]
        if active[i]:
            div_r[i] = s
        if fluid[i]:
            gx[i] = cx
            gz[i] = cz
        count[i] = c
    return div_r, gx, gz, count


@njit(cache=True, parallel=True)
def concentration_gradient_over(ptr, idx, xij, zij, fij, vol, mask, include):
    """grad C_i = sum_j V_j grad_i W_ij over the neighbours j with ``include[j]``, on
    ``mask`` (1/m)."""
    n = ptr.size - 1
    gx = np.zeros(n)
    gz = np.zeros(n)
    for i in prange(n):
        if not mask[i]:
            continue
        cx = 0.0
        cz = 0.0
        for k in range(ptr[i], ptr[i + 1]):
            j = idx[k]
            if include[j]:
                c = vol[j] * fij[k]
                cx += c * xij[k]
                cz += c * zij[k]
        gx[i] = cx
        gz[i] = cz
    return gx, gz


def concentration_gradient(ptr, idx, xij, zij, fij, vol, mask):
    """grad C_i = sum_j V_j grad_i W_ij on ``mask`` (1/m): zero inside a uniform
    support, pointing into the fluid where the support is truncated."""
    include = np.ones(ptr.size - 1, dtype=np.bool_)
    return concentration_gradient_over(ptr, idx, xij, zij, fij, vol, mask, include)


@njit(cache=True, parallel=True)
def shifting_displacement(gcx, gcz, fluid, surface_band, coeff, cap):
    """Fickian particle shift dr_i = -D_i grad C_i (grad C from :func:`concentration_gradient`).

    ``coeff`` is D_i per particle (m^2): Lind et al.'s (2012) A h^2, or Skillen et al.'s
    (2013) A h |u_i| dt (sph.shifting_form); |dr| is capped at ``cap``.
    Particles of ``surface_band`` are not shifted.  (Lind et al. keep the part of the
    shift tangential to the surface there; with the normal taken as -grad C/|grad C|, as
    here, that part is zero, so this says plainly what such a projection did.)
    """
    n = gcx.size
    sx = np.zeros(n)
    sz = np.zeros(n)
    for i in prange(n):
        if not fluid[i] or surface_band[i]:
            continue
        dx = -coeff[i] * gcx[i]
        dz = -coeff[i] * gcz[i]
        m = np.sqrt(dx * dx + dz * dz)
        if m > cap:
            dx *= cap / m
            dz *= cap / m
        sx[i] = dx
        sz[i] = dz
    return sx, sz


@njit(cache=True, parallel=True)
def fluid_neighbour_count(ptr, idx, fluid):
    """How many fluid neighbours each particle has (0 for inactive particles)."""
    n = ptr.size - 1
    out = np.zeros(n, dtype=np.int64)
    for i in prange(n):
        c = 0
        for k in range(ptr[i], ptr[i + 1]):
            if fluid[idx[k]]:
                c += 1
        out[i] = c
    return out


@njit(cache=True, parallel=True)
def shepard_average(ptr, idx, xij, zij, h, ax, az, source, target):
    """(sum_j W_ij a_j / sum_j W_ij) over neighbours j in ``source``, for i in ``target``
    (W_ij from r_ij and h, m: :func:`~.kernel.w_of_r2`).

    Returns the averaged components and, per particle, whether it had any source
    neighbour (where it had none the components are 0).
    """
    n = ptr.size - 1
    inv_h = 1.0 / h
    alpha = alpha_d(h)
    ox = np.zeros(n)
    oz = np.zeros(n)
    ok = np.zeros(n, dtype=np.bool_)
    for i in prange(n):
        if not target[i]:
            continue
        s = 0.0
        sx = 0.0
        sz = 0.0
        for k in range(ptr[i], ptr[i + 1]):
            j = idx[k]
            if source[j]:
                wk = w_of_r2(xij[k] * xij[k] + zij[k] * zij[k], inv_h, alpha)
                s += wk
                sx += wk * ax[j]
                sz += wk * az[j]
        if s > 0.0:
            ox[i] = sx / s
            oz[i] = sz / s
            ok[i] = True
    return ox, oz, ok


def surface_depth(ptr, idx, xij, zij, h, x, z, nx, nz, source, target):
    """How far below i, along its outward normal n, the Shepard mean of its neighbours in
    ``source`` lies: ell_i = n_i . (r_i - sum_j W_ij r_j / sum_j W_ij) (m), for i in
    ``target``; 0 where i has no such neighbour."""
    mx, mz, ok = shepard_average(ptr, idx, xij, zij, h, x, z, source, target)
    return np.where(ok, nx * (x - mx) + nz * (z - mz), 0.0)


@njit(cache=True, parallel=True)
def surface_line_normal(ptr, idx, wij, w_self, x, z, nx, nz, surface, target):
    """The normal of the line through a free-surface particle's surface neighbours, for i
    in ``target``: the eigenvector of least spread of the W-weighted scatter of i (weight
    ``w_self``, W(0)) and its neighbours in ``surface`` about their mean, turned to the side of (nx, nz) (the
    concentration gradient's normal).  Where i has fewer than two such neighbours the
    given normal is kept.  A still surface's particles lie on a level line, so its normal
    is vertical however the kernel support is cut (at a shoreline the concentration
    gradient's normal leans by up to 0.4 at rest)."""
    n = ptr.size - 1
    ox = nx.copy()
    oz = nz.copy()
    for i in prange(n):
        if not target[i]:
            continue
        s = 0.0
        mx = 0.0
        mz = 0.0
        count = 0
        for k in range(ptr[i], ptr[i + 1]):
            j = idx[k]
            if surface[j] and j != i:
                s += wij[k]
                mx += wij[k] * x[j]
                mz += wij[k] * z[j]
                count += 1
        if count < 2:
            continue
        w0 = w_self
        s += w0
        mx = (mx + w0 * x[i]) / s
        mz = (mz + w0 * z[i]) / s
        cxx = w0 * (x[i] - mx) ** 2
        cxz = w0 * (x[i] - mx) * (z[i] - mz)
        czz = w0 * (z[i] - mz) ** 2
        for k in range(ptr[i], ptr[i + 1]):
            j = idx[k]
            if surface[j] and j != i:
                ddx = x[j] - mx
                ddz = z[j] - mz
                cxx += wij[k] * ddx * ddx
                cxz += wij[k] * ddx * ddz
                czz += wij[k] * ddz * ddz
        # the smaller eigenvalue's eigenvector of [[cxx, cxz], [cxz, czz]]
        half = 0.5 * (cxx - czz)
        root = np.sqrt(half * half + cxz * cxz)
        lam = 0.5 * (cxx + czz) - root
        ax = cxz
        az = lam - cxx
        if ax * ax + az * az < 1e-30 * (cxx + czz) ** 2:
            ax = lam - czz
            az = cxz
        norm = np.sqrt(ax * ax + az * az)
        if norm == 0.0:
            continue
        ax /= norm
        az /= norm
        if ax * nx[i] + az * nz[i] < 0.0:
            ax = -ax
            az = -az
        ox[i] = ax
        oz[i] = az
    return ox, oz
