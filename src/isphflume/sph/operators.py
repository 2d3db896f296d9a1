"""SPH operators of the paper (section 3) over the neighbour structure.

Every operator loops over the active particles i and their neighbours j with the pair
geometry of :mod:`.neighbours` (r_ij = r_i - r_j, grad_i W_ij = r_ij F_ij).  The fluid is
incompressible, so rho_j = rho and m_j = rho V_j with V_j = dx^2 for every particle; the
formulas below are the paper's with that substitution.  A dummy neighbour j takes the
velocity and pressure of its wall particle ``link[j]`` (section 4).  Units: SI.

The sums that read a truncated support (the free surface's and the particle shift's)
are in :mod:`.surface`; which walls are wet, and the guards that keep fluid off the
wall line, in :mod:`.walls`.
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from .kernel import alpha_d, w_of_r2


@njit(cache=True, parallel=True)
def divergence_of_position(ptr, xij, zij, fij, vol, active, idx):
    """div r_i = - sum_j V_j r_ij . grad_i W_ij (about 2 inside the fluid in 2-D).

    Lee et al. (2008); the free-surface criterion of :mod:`.freesurface`.
    """
    n = ptr.size - 1
    out = np.zeros(n)
    for i in prange(n):
        if not active[i]:
            continue
        s = 0.0
        for k in range(ptr[i], ptr[i + 1]):
            s -= vol[idx[k]] * (xij[k] * xij[k] + zij[k] * zij[k]) * fij[k]
        out[i] = s
    return out


@njit(cache=True, parallel=True)
def kernel_sum(ptr, idx, xij, zij, h, vol, active, w0):
    """sum_j V_j W_ij including the particle itself (W(0) = w0): ~1 inside the fluid.
    W_ij from r_ij (m) and h (m), :func:`~.kernel.w_of_r2`."""
    n = ptr.size - 1
    out = np.zeros(n)
    inv_h = 1.0 / h
    alpha = alpha_d(h)
    for i in prange(n):
        if not active[i]:
            continue
        s = vol[i] * w0
        for k in range(ptr[i], ptr[i + 1]):
            w = w_of_r2(xij[k] * xij[k] + zij[k] * zij[k], inv_h, alpha)
            s += vol[idx[k]] * w
        out[i] = s
    return out


@njit(cache=True, parallel=True)
def divergence(ptr, idx, xij, zij, fij, vol, u, w, link, active):
    """div u_i = -(1/rho_i) sum_j m_j u_ij . grad_i W_ij (eq. 16), with m_j/rho = V_j."""
    n = ptr.size - 1
    out = np.zeros(n)
    for i in prange(n):
        if not active[i]:
            continue
        s = 0.0
        for k in range(ptr[i], ptr[i + 1]):
            j = link[idx[k]]
            s -= vol[idx[k]] * ((u[i] - u[j]) * xij[k] + (w[i] - w[j]) * zij[k]) * fij[k]
        out[i] = s
    return out


@njit(cache=True, parallel=True)
def projection_source(ptr, idx, xij, zij, fij, vol, us, ws, fluid):
    """div u* on fluid particles over fluid neighbours, the source of the PPE (eqs. 8, 16).

    Walls do not enter here: the flow through a wall enters the PPE through the walls'
    Neumann rows (:mod:`.ppe`), dp/dn = rho/dt (u* - u_wall) . n, as in the continuous
    projection; counting it here too would count it twice.  1/s.
    """
    n = ptr.size - 1
    out = np.zeros(n)
    for i in prange(n):
        if not fluid[i]:
            continue
        s = 0.0
        for k in range(ptr[i], ptr[i + 1]):
            j = idx[k]
            if fluid[j]:
                s -= vol[j] * ((us[i] - us[j]) * xij[k] + (ws[i] - ws[j]) * zij[k]) * fij[k]
        out[i] = s
    return out


@njit(cache=True, parallel=True)
def pressure_gradient_gauged(
    ptr, idx, xij, zij, fij, vol, p, pd, symmetric, fluid, p_ref, floor, floor_ref
):
    """:func:`pressure_gradient` of the pressure above a per-particle reference: for
    particle i every pressure in its sum, its own and its neighbours', is taken less
    p_ref[i] (eq. 15 is not blind to a constant), and a neighbour j with ``floor[j]``
    (a wall: it cannot pull) counts as at least floor_ref[i].  With p_ref = floor_ref = 0
    this is :func:`pressure_gradient` with pd clipped at 0 on ``floor``."""
    n = ptr.size - 1
    gx = np.zeros(n)
    gz = np.zeros(n)
    for i in prange(n):
        if not fluid[i]:
            continue
        pi = p[i] - p_ref[i]
        sx = 0.0
        sz = 0.0
        for k in range(ptr[i], ptr[i + 1]):
            j = idx[k]
            q = pd[j] - p_ref[i]
            if floor[j] and pd[j] < floor_ref[i]:
                q = floor_ref[i] - p_ref[i]
            if symmetric:
                c = vol[j] * (pi + q) * fij[k]
            else:
                c = vol[j] * (q - pi) * fij[k]
            sx += c * xij[k]
            sz += c * zij[k]
        gx[i] = sx
        gz[i] = sz
    return gx, gz


def pressure_gradient(ptr, idx, xij, zij, fij, vol, p, pd, symmetric, fluid):
    """grad p_i on fluid particles, Pa/m.

    symmetric: rho_i sum_j m_j (p_i/rho_i^2 + p_j/rho_j^2) grad_i W_ij (eq. 15)
               = sum_j V_j (p_i + p_j) grad_i W_ij for a constant density;
    otherwise: sum_j V_j (p_j - p_i) grad_i W_ij (exact for a linear field in the
               interior, no zeroth-order error at the free surface).
    ``pd[j]`` is the pressure a neighbour j carries (a dummy's is its wall's, see model).
    """
    n = ptr.size - 1
    return pressure_gradient_gauged(
        ptr,
        idx,
        xij,
        zij,
        fij,
        vol,
        p,
        pd,
        symmetric,
        fluid,
        np.zeros(n),
        np.zeros(n, np.bool_),
        np.zeros(n),
    )


@njit(cache=True, parallel=True)
def viscous_acceleration(ptr, idx, xij, zij, fij, vol, u, w, link, nu, eta2, fluid, skip):
    """nu lap u_i = sum_j m_j 16 nu/(rho_i + rho_j) (u_ij . r_ij)/(r_ij^2 + eta^2) grad_i W_ij.

    Eq. 18 (Cleary & Monaghan 1999) with rho_i = rho_j: the coefficient is 8 nu V_j.
    Neighbours with ``skip[j]`` (wall and dummy particles for a free-slip wall) are left out.
    """
    n = ptr.size - 1
    ax = np.zeros(n)
    az = np.zeros(n)
    for i in prange(n):
        if not fluid[i]:
            continue
        sx = 0.0
        sz = 0.0
        for k in range(ptr[i], ptr[i + 1]):
            jj = idx[k]
            if skip[jj]:
                continue
            j = link[jj]
            dot = (u[i] - u[j]) * xij[k] + (w[i] - w[j]) * zij[k]
            r2 = xij[k] * xij[k] + zij[k] * zij[k]
            c = 8.0 * nu * vol[jj] * dot / (r2 + eta2) * fij[k]
            sx += c * xij[k]
            sz += c * zij[k]
        ax[i] = sx
        az[i] = sz
    return ax, az


@njit(cache=True, parallel=True)
def laplacian(ptr, idx, xij, zij, fij, vol, p, link, eta2, active):
    """lap p_i = sum_j m_j (rho_i + rho_j)/(rho_i rho_j) r_ij.grad_i W_ij/(r_ij^2+eta^2) p_ij.

    Eq. 19 (Morris et al. 1997); with a constant density the coefficient is 2 V_j.
    The PPE matrix of :mod:`.ppe` is this operator, row by row.
    """
    n = ptr.size - 1
    out = np.zeros(n)
    for i in prange(n):
        if not active[i]:
            continue
        s = 0.0
        for k in range(ptr[i], ptr[i + 1]):
            j = link[idx[k]]
            r2 = xij[k] * xij[k] + zij[k] * zij[k]
            s += 2.0 * vol[idx[k]] * r2 * fij[k] / (r2 + eta2) * (p[i] - p[j])
        out[i] = s
    return out


@njit(cache=True, parallel=True)
def velocity_gradient(ptr, idx, xij, zij, fij, vol, u, w, active):
    """grad u_i and grad w_i in the difference form of :func:`gradient_difference`, in
    one pass (1/s): (du/dx, du/dz, dw/dx, dw/dz)."""
    n = ptr.size - 1
    ux = np.zeros(n)
    uz = np.zeros(n)
    wx = np.zeros(n)
    wz = np.zeros(n)
    for i in prange(n):
        if not active[i]:
            continue
        sux = 0.0
        suz = 0.0
        swx = 0.0
        swz = 0.0
        for k in range(ptr[i], ptr[i + 1]):
            j = idx[k]
            cu = vol[j] * (u[j] - u[i]) * fij[k]
            cw = vol[j] * (w[j] - w[i]) * fij[k]
            sux += cu * xij[k]
            suz += cu * zij[k]
            swx += cw * xij[k]
            swz += cw * zij[k]
        ux[i] = sux
        uz[i] = suz
        wx[i] = swx
        wz[i] = swz
    return ux, uz, wx, wz


def gradient_difference(ptr, idx, xij, zij, fij, vol, a, active):
    """grad a_i = sum_j V_j (a_j - a_i) grad_i W_ij (a consistent SPH gradient): the first
    half of :func:`velocity_gradient`."""
    gx, gz, _, _ = velocity_gradient(ptr, idx, xij, zij, fij, vol, a, a, active)
    return gx, gz
