"""SPH operators of the paper (section 3) over the neighbour structure.

Every operator loops over the active particles i and their neighbours j with the pair
geometry of :mod:`.neighbours` (r_ij = r_i - r_j, grad_i W_ij = r_ij F_ij).  The fluid is
incompressible, so rho_j = rho and m_j = rho V_j with V_j = dx^2 for every particle; the
formulas below are the paper's with that substitution.  A dummy neighbour j takes the
velocity and pressure of its wall particle ``link[j]`` (section 4).  Units: SI.

Which walls are wet, and the guards that keep fluid off the wall line, are in
:mod:`.walls`.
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
def support_sums(ptr, idx, xij, zij, fij, vol, active, fluid, include):
    """The classification's three sums, in one pass over the pairs:
    :func:`divergence_of_position` on ``active`` and :func:`concentration_gradient` on
    ``fluid`` (1/m), both over the neighbours j with ``include[j]``, and
    :func:`fluid_neighbour_count` (every particle); with ``include`` everywhere true,
    the same bits as those three.  Returns (div_r, gcx, gcz, n_fluid)."""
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
