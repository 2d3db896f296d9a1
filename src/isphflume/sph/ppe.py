"""The pressure Poisson equation (eq. 8) assembled as one sparse matrix.

Unknowns are the pressures of every fluid and wall particle ("active" particles), in
particle order, so the matrix keeps its size and ordering from step to step and a
preconditioner built for an earlier step stays a valid (if aging) approximation.

Row i of an interior particle is minus the Laplacian of eq. 19,

    sum_j c_ij (p_i - p_j) = -(rho/dt) div u*_i   (+ density-invariant term),
    c_ij = -2 V_j r_ij . grad_i W_ij / (r_ij^2 + eta^2)  >= 0,

so the matrix is an M-matrix with a positive diagonal.  With the consistent scheme
(:mod:`.consistent`) c_ij loses its first-order error, c_ij - V_j F_ij (q_i . r_ij), over
the fluid and wet-wall neighbours only (a dry wall is no part of a fluid row), and is
kept >= 0 so that the rows stay M-matrix rows.  A dummy neighbour j stands for
its wall particle link[j], so its coefficient goes to that column (section 4); a dummy
linked to i itself cancels.  A free-surface particle gets either

- the Dirichlet row d_i p_i = 0 (d_i its natural diagonal), its column dropped from the
  other rows, which keeps the matrix symmetric where eq. 19 is; or
- the extrapolated row (``depth`` > 0): p = 0 a distance delta beyond it, p extrapolated
  linearly from the Shepard mean p_bar of its interior fluid neighbours, which lies ell
  below it along its normal: (ell + delta) p_i - delta p_bar = 0, scaled to d_ref.  Its
  p stays an unknown of the other rows.  Where no interior fluid lies below it (``walls``:
  the shoreline's wedge, one particle deep on a beach) the mean is over its interior
  fluid and wet wall neighbours, whose pressures the Neumann rows extrapolate from it
  (the velocity of the shoreline's extrapolated rows, ``edge``, is left out of the
  walls' no-penetration term: the two kinds of row fed each other).

Row w of a wall particle is not eq. 19 but the discrete Neumann condition: its pressure
extrapolated from its fluid neighbours f (weights W_wf, Adami et al. 2012),

    sum_f W_wf (p_w - p_f) = rho sum_f W_wf [ (g - a_w) . r_wf + ((u_f - u_w) . n) (n . r_wf) / dt ],

the first term hydrostatic (and the paddle's acceleration), the second removing the
flow into the wall over the step (the projection's dp/dn = rho/dt (u* - u_wall) . n).
With ``velocity_gradient`` (sph.wall_flow = "wall", the default) u_f . n there is f's
normal velocity carried to the wall line, u_f . n - s n . (grad u)_f . n with s its
height above the line: the flow through the wall, not f's own motion along the normal,
which would hold the fluid's first rows still and raise the bed the flow feels.
The row is scaled to the fluid rows' diagonal.  Wall rows, dummy links and the
extrapolated surface rows make the matrix nonsymmetric, hence BiCGSTAB by default
(:mod:`.pressure_solver` solves it).
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
from numba import njit, prange

from ..particles import FLUID as FLUID_KIND
from ..particles import WALL as WALL_KIND
from .consistent import coefficient
from .kernel import alpha_d, w_of_r2


@njit(cache=True, inline="always")
def _interior(j, kind, dirichlet, depth, walls):
    """Whether neighbour j counts in an extrapolated surface row: interior fluid, and with
    ``walls`` (the row's surface particle has no interior fluid below it) wet walls too."""
    if dirichlet[j]:
        return False
    if kind[j] == FLUID_KIND:
        return depth[j] <= 0.0
    return walls and kind[j] == WALL_KIND


@njit(cache=True, parallel=True)
def _row_counts(ptr, idx, link, kind, unknown, dirichlet, depth, walls):
    n = ptr.size - 1
    counts = np.zeros(n, dtype=np.int64)
    for i in prange(n):
        if unknown[i] < 0:
            continue
        c = 1
        if depth[i] > 0.0:  # an extrapolated surface row: the interior fluid neighbours
            for k in range(ptr[i], ptr[i + 1]):
                if _interior(idx[k], kind, dirichlet, depth, walls[i]):
                    c += 1
        elif not dirichlet[i]:
            for k in range(ptr[i], ptr[i + 1]):
                jj = idx[k]
                if kind[i] == WALL_KIND and kind[jj] != FLUID_KIND:
                    continue  # a wall row couples to fluid particles only
                j = link[jj]
                if j != i and not dirichlet[j]:
                    c += 1
        counts[unknown[i]] = c
    return counts


@njit(cache=True, parallel=True)
def _fill(ptr, idx, xij, zij, fij, h, vol, link, kind, unknown, dirichlet, eta2,
          offset, gx, gz, un, wn, nx, nz, inv_dt, rho, d_ref, depth, delta, include, qx, qz,
          gux, guz, gwx, gwz, wall_gap, walls, edge, own_q, lxx, lxz, lzz, ok, rowptr, cols,
          vals, rhs):  # fmt: skip
    n = ptr.size - 1
    inv_h = 1.0 / h
    alpha = alpha_d(h)
    for i in prange(n):
        r = unknown[i]
        if r < 0:
            continue
        start = rowptr[r]
        if depth[i] > 0.0:
            # the surface, delta beyond i along its normal, has p = 0: p extrapolated
            # linearly from i's interior fluid neighbours (their Shepard mean p_bar, a
            # depth ell below i) vanishes there, (ell + delta) p_i - delta p_bar = 0
            wsum = 0.0
            for k in range(ptr[i], ptr[i + 1]):
                if _interior(idx[k], kind, dirichlet, depth, walls[i]):
                    wsum += w_of_r2(xij[k] * xij[k] + zij[k] * zij[k], inv_h, alpha)
            cols[start] = r
            vals[start] = d_ref
            m = start + 1
            a = d_ref * delta[i] / ((depth[i] + delta[i]) * wsum) if wsum > 0.0 else 0.0
            for k in range(ptr[i], ptr[i + 1]):
                j = idx[k]
                if _interior(j, kind, dirichlet, depth, walls[i]):
                    cols[m] = unknown[j]
                    vals[m] = -a * w_of_r2(xij[k] * xij[k] + zij[k] * zij[k], inv_h, alpha)
                    m += 1
            rhs[r] = 0.0
            continue
        diag = 0.0
        shift = 0.0
        m = start + 1  # slot 'start' holds the diagonal
        wall_row = kind[i] == WALL_KIND
        qxi = qx[i]
        qzi = qz[i]
        if own_q:
            # q_i of consistent.laplacian_correction, over this row's pairs (the same bits)
            qxi = 0.0
            qzi = 0.0
            if kind[i] == FLUID_KIND and ok[i]:
                bx = 0.0
                bz = 0.0
                for k in range(ptr[i], ptr[i + 1]):
                    jj = idx[k]
                    if not include[jj]:
                        continue
                    r2 = xij[k] * xij[k] + zij[k] * zij[k]
                    c = -2.0 * vol[jj] * r2 * fij[k] / (r2 + eta2)
                    bx -= c * xij[k]  # r_ji = -r_ij
                    bz -= c * zij[k]
                qxi = lxx[i] * bx + lxz[i] * bz
                qzi = lxz[i] * bx + lzz[i] * bz
        for k in range(ptr[i], ptr[i + 1]):
            jj = idx[k]
            if wall_row:
                if kind[jj] != FLUID_KIND:
                    continue
                # Neumann row: p_w - p_f = grad p . (r_w - r_f) with
                # grad p = rho (g - a_w) + rho/dt ((u_f - u_w) . n) n   (no penetration)
                c = w_of_r2(xij[k] * xij[k] + zij[k] * zij[k], inv_h, alpha)
                vn = (un[jj] - un[i]) * nx[i] + (wn[jj] - wn[i]) * nz[i]
                if edge[jj]:
                    # a shoreline surface particle, whose pressure is extrapolated (from
                    # this wall, or from fluid whose pressure this wall's row shapes):
                    # its motion is left out of the no-penetration term (the loop grew a
                    # still beach's edge to 7.4e-3 m/s in 3 s at dx = 0.02 on a 0.15
                    # slope with shifting off; 2.5e-5 m/s without it)
                    vn = 0.0
                rn = nx[i] * xij[k] + nz[i] * zij[k]
                # the normal flow through the wall line itself: f's normal velocity
                # carried down its normal gradient over the height s of f above the line
                # (0 with no velocity gradient given: f's own normal velocity)
                s = -rn - wall_gap
                if s > 0.0 and not edge[jj]:
                    dvn = nx[i] * nx[i] * gux[jj] + nx[i] * nz[i] * (guz[jj] + gwx[jj])
                    dvn += nz[i] * nz[i] * gwz[jj]
                    vn -= s * dvn
                shift += c * rho * (gx[i] * xij[k] + gz[i] * zij[k] + inv_dt * vn * rn)
            else:
                if not include[jj]:
                    continue  # a dry wall: no part of this fluid row's support
                # eq. 19, minus: c_ij = -2 V_j r_ij . grad W_ij / (r_ij^2 + eta^2), less
                # the consistent Laplacian's first-order correction (sph.consistent)
                c = coefficient(vol[jj], fij[k], xij[k], zij[k], eta2, qxi, qzi)
                if c < 0.0:
                    c = 0.0  # keep the row an M-matrix row (see sph.consistent)
                shift += c * offset[jj]  # a dummy's known excess over its wall's pressure
            j = link[jj]
            if j == i:
                continue
            diag += c
            if dirichlet[i] or dirichlet[j]:
                continue
            # several dummies (and the wall particle itself) may fold into one wall
            # column: merge duplicates (a fluid column is never repeated)
            col = unknown[j]
            found = False
            if kind[j] == WALL_KIND:
                for s in range(start + 1, m):
                    if cols[s] == col:
                        vals[s] -= c
                        found = True
                        break
            if not found:
                cols[m] = col
                vals[m] = -c
                m += 1
        scale = 1.0
        if wall_row and diag > 0.0:
            scale = d_ref / diag  # bring the wall row to the fluid rows' scale
        cols[start] = r
        vals[start] = diag * scale if diag > 0.0 else d_ref
        for s in range(start + 1, m):
            vals[s] *= scale
        for s in range(m, rowptr[r + 1]):  # slots freed by merged duplicates
            cols[s] = r
            vals[s] = 0.0
        if dirichlet[i]:
            rhs[r] = 0.0
        elif wall_row:
            rhs[r] = scale * shift
        else:
            rhs[r] = scale * (rhs[r] + shift)


def assemble(
    nb, vol, link, kind, unknown, dirichlet, eta2, source, offset, accel, rho, h,
    velocity=None, normal=None, dt=np.inf, depth=None, delta=0.0, include=None, q=None,
    velocity_gradient=None, wall_gap=0.0, walls=None, edge=None, lmat=None,
):  # fmt: skip
    """The PPE matrix A and right-hand side b over the unknowns ``unknown[i] >= 0``.

    source : per particle, the right-hand side of a fluid row before wall terms,
             -(rho/dt) div u* (Pa/m^2)
    offset : per particle, what a dummy's pressure exceeds its wall's by (Pa); 0 elsewhere
    accel  : (g - a_w) per particle as (ax, az), m/s^2, for the Neumann rows of walls
    velocity, normal : (u, w) at t^n and the walls' unit normals (into the fluid); with
             them a wall row also removes the flow into the wall over dt (s)
    depth, delta : per particle, ell > 0 marks a free-surface particle whose row is not
             Dirichlet but p = 0 extrapolated to the surface delta (m, a number or one
             per particle) beyond it from its
             interior fluid neighbours, whose Shepard mean lies ell (m) below it
             (:func:`~isphflume.sph.surface.surface_depth`); 0 elsewhere
    velocity_gradient, wall_gap : (du/dx, du/dz, dw/dx, dw/dz) per particle at t^n (1/s)
             and how far (m) the wall particles sit behind the wall line: with them a
             wall row removes the flow through the wall line, each fluid neighbour's
             normal velocity extrapolated along the normal to the line, not the
             neighbour's own normal velocity (which would hold the fluid's first rows
             still in the normal direction)
    walls : per particle, True where an extrapolated row extrapolates from the wet walls
             as well as the interior fluid (a surface particle with no interior fluid
             below it: the shoreline's wedge); None: from the interior fluid alone
    edge   : per particle, True for fluid whose velocity the walls' no-penetration term
             leaves out (the shoreline's extrapolated surface rows); None: none
    include, q : the consistent scheme (:mod:`.consistent`): which neighbours enter a
             fluid row (all when None) and each row's first-order correction q_i (1/m;
             eq. 19's plain rows when None)
    lmat   : instead of q, the consistent gradient's (lxx, lxz, lzz, ok)
             (:func:`~.consistent.correction_matrix`): each fluid row then computes its
             q_i (:func:`~.consistent.laplacian_correction`'s, the same bits) in the pass
             that assembles it, instead of a pass of its own

    Row r's first slot holds its diagonal (> 0); its other slots in column r, left by
    merged duplicates, hold 0 (see :func:`assembled_diagonal_inverse`).
    """
    n = nb.ptr.size - 1
    if depth is None:
        depth = np.zeros(n)
    delta = np.broadcast_to(np.asarray(delta, dtype=float), (n,)).copy()
    if np.any(dirichlet & (depth > 0.0)):
        raise ValueError("a particle cannot have both a Dirichlet and an extrapolated row")
    if include is None:
        include = np.ones(n, dtype=np.bool_)
    if q is not None and lmat is not None:
        raise ValueError("give q or lmat, not both")
    own_q = lmat is not None
    if q is None:
        q = (np.zeros(n), np.zeros(n))
    if walls is None:
        walls = np.zeros(n, dtype=np.bool_)
    if edge is None:
        edge = np.zeros(n, dtype=np.bool_)
    if lmat is None:
        lmat = (q[0], q[0], q[0], np.zeros(n, dtype=np.bool_))
    if velocity is None:
        velocity = (np.zeros(n), np.zeros(n))
    if velocity_gradient is None:
        velocity_gradient = (np.zeros(n),) * 4
    if normal is None:
        normal = (np.zeros(n), np.zeros(n))
    n_unknown = int(unknown.max()) + 1
    counts = _row_counts(nb.ptr, nb.idx, link, kind, unknown, dirichlet, depth, walls)
    counts = counts[:n_unknown]
    # scipy's own int32 indices (so that scipy and pyamg take the matrix without a copy),
    # which the solve reads as uint32 (:func:`isphflume.indices.unsigned`); int64 for more entries
    index = np.int32 if counts.sum() <= np.iinfo(np.int32).max else np.int64
    rowptr = np.zeros(n_unknown + 1, dtype=index)
    np.cumsum(counts, out=rowptr[1:])
    nnz = int(rowptr[-1])
    cols = np.empty(nnz, dtype=index)
    vals = np.empty(nnz)
    active = unknown >= 0
    rhs = np.ascontiguousarray(source[active], dtype=np.float64)
    d_ref = 40.0 / (7.0 * h * h)  # sum_j c_ij of a full support: 4 pi alpha_D h^2 / h^2
    _fill(nb.ptr, nb.idx, nb.xij, nb.zij, nb.fij, nb.h, vol, link, kind, unknown,
          dirichlet, eta2, offset, accel[0], accel[1], velocity[0], velocity[1], normal[0], normal[1],
          1.0 / dt, rho, d_ref, depth, delta, include, q[0], q[1], *velocity_gradient, wall_gap,
          walls, edge, own_q, *lmat, rowptr, cols, vals, rhs)  # fmt: skip
    a = sp.csr_matrix((n_unknown, n_unknown))
    a.data, a.indices, a.indptr = vals, cols, rowptr
    a.has_sorted_indices = False
    a.has_canonical_format = False
    return a, rhs


def assembled_diagonal_inverse(a: sp.csr_matrix) -> np.ndarray:
    """1 / diagonal of a matrix from :func:`assemble`, read from each row's first slot:
    what :func:`.krylov.diagonal_inverse` computes (the sum of the row's entries in
    its own column, here that slot plus zeros: the same bits) without its pass over
    every entry (1.7 ms a step at 40k particles)."""
    d = a.data[a.indptr[:-1]]
    out = np.zeros(d.size)
    np.divide(1.0, d, out=out, where=d != 0.0)
    return out
