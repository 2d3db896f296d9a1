"""The pressure Poisson equation (eq. 8) as one sparse matrix, and its solvers.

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
extrapolated surface rows make the matrix nonsymmetric, hence BiCGSTAB by default.
"""

from __future__ import annotations

import time as _time
from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp
from numba import njit, prange

from ..particles import FLUID as FLUID_KIND
from ..particles import WALL as WALL_KIND
from . import krylov, multigrid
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
             (:func:`~isphflume.sph.operators.surface_depth`); 0 elsewhere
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
    rowptr = np.zeros(n_unknown + 1, dtype=np.int64)
    np.cumsum(counts, out=rowptr[1:])
    nnz = int(rowptr[-1])
    cols = np.empty(nnz, dtype=np.int64)
    vals = np.empty(nnz)
    active = unknown >= 0
    rhs = np.ascontiguousarray(source[active], dtype=np.float64)
    d_ref = 40.0 / (7.0 * h * h)  # sum_j c_ij of a full support: 4 pi alpha_D h^2 / h^2
    _fill(nb.ptr, nb.idx, nb.xij, nb.zij, nb.fij, nb.h, vol, link, kind, unknown,
          dirichlet, eta2, offset, accel[0], accel[1], velocity[0], velocity[1], normal[0], normal[1],
          1.0 / dt, rho, d_ref, depth, delta, include, q[0], q[1], *velocity_gradient, wall_gap,
          walls, edge, own_q, *lmat, rowptr, cols, vals, rhs)  # fmt: skip
    a = sp.csr_matrix((n_unknown, n_unknown))
    # int64 indices kept as they are (scipy's constructor would copy them to int32, and
    # the numba solver's loops run faster over int64)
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


class PPESolveError(RuntimeError):
    """The PPE did not converge within its iteration limit."""


@dataclass
class SolveInfo:
    iterations: int
    residual: float  # relative: |b - A x| / |b|
    seconds: float
    rebuilt: bool


#: gmres: the solves after a build whose least iteration count is the fresh one
GMRES_FRESH_SOLVES = 3


@dataclass
class PressureSolver:
    """Krylov solve of the PPE, preconditioned and warm-started (:mod:`.krylov`,
    :mod:`.multigrid`).

    method: "cg" (symmetric matrices), "bicgstab" or "gmres" (restarted, right
    preconditioned: one V-cycle an iteration to BiCGSTAB's two); preconditioner:
    "jacobi" or "amg" (one V-cycle of a pyamg smoothed-aggregation hierarchy, applied in
    numba).  The hierarchy is kept from step to step, its finest level smoothing with
    each new matrix (when it has coarser levels), and rebuilt when it has aged: when a
    solve needs more than ``rebuild_iterations`` iterations and more than 1.5 times as
    many as the first solve after the last build.  The limit counts BiCGSTAB's (and
    CG's) iterations; a GMRES iteration is one application of the preconditioner to
    their two, so for gmres the limit is 2 ``rebuild_iterations`` applications (the same
    number of V-cycles).  For gmres the first solve's count is also the least over the
    first ``GMRES_FRESH_SOLVES`` solves after a build: a run's first two solves start
    cold (10 V-cycles each on the paper's case at dx = 0.008, the next 4 and 3), and 1.5
    times that kept the first hierarchy 243 steps where bicgstab rebuilt it at step 150
    (GMRES's count grows more slowly as a hierarchy ages).  ``maxiter`` counts each
    method's own iterations.

    first_guess: "last" starts each solve from the x0 it is given (the last pressure);
    "extrapolated" from 2 x0 - x0', x0' the x0 of the solve before (the pressure
    extrapolated linearly from the last two, for steps of equal dt), which changes the
    answer only within rtol.
    """

    method: str = "bicgstab"
    preconditioner: str = "amg"
    rtol: float = 1e-4
    maxiter: int = 500
    rebuild_iterations: int = 4
    first_guess: str = "last"
    _x0_before: object = field(default=None, repr=False)  # the x0 of the solve before
    _ml: object = field(default=None, repr=False)
    _ml_matrix: object = field(default=None, repr=False)  # what _ml was built from
    _fresh: int = field(default=-1, repr=False)  # iterations of the first solve after a build
    _fresh_left: int = field(default=0, repr=False)  # gmres: solves left to lower _fresh
    builds: int = 0
    # the preconditioner the last solve applied, set up for that solve's matrix; None
    # when that solve had nothing to solve (b = 0)
    _last_precond: object = field(default=None, repr=False)
    # that solve's matrix (a krylov.CSR), for a further projection's operator
    _last_matrix: object = field(default=None, repr=False)
    # what the last pressure holds beyond the last solve's answer (the exact projection's
    # phi, Pa): taken off the next solve's first guess, so that it starts from its own
    # last answer (measured: 1.70 BiCGSTAB iterations a step instead of 2.63 on the
    # coarse solitary case's first 1.5 s)
    x0_offset: np.ndarray | None = field(default=None, repr=False)

    @property
    def last_matrix(self):
        """The last solve's matrix (a :class:`.krylov.CSR`); None when it had b = 0."""
        return self._last_matrix

    @property
    def last_preconditioner(self):
        """The preconditioner the last solve applied (``apply(b)``), set up for its
        matrix; None when it had b = 0."""
        return self._last_precond

    def precondition(self, b: np.ndarray) -> np.ndarray:
        """x ~ A^-1 b, A the last solve's matrix, by one application of that solve's
        preconditioner: one V-cycle whose finest level smooths with A (a hierarchy of a
        single level, at most 200 unknowns, is the dense inverse of the matrix it was
        built from), or Jacobi's D^-1.  Zeros when the last solve had b = 0 (no
        preconditioner was set up for its matrix)."""
        b = np.ascontiguousarray(b, dtype=np.float64)
        if self._last_precond is None:
            return np.zeros_like(b)
        return self._last_precond.apply(b)

    def state(self) -> dict:
        """What a checkpoint needs to resume the same solves: the build count, the
        matrix the AMG hierarchy was built from (the hierarchy is rebuilt from it, with
        the same seed, on :meth:`restore`), the iterations it first took, the x0 of the
        solve before (first_guess = "extrapolated") and x0_offset."""
        return {
            "builds": self.builds,
            "matrix": self._ml_matrix,
            "fresh": self._fresh,
            "fresh_left": self._fresh_left,
            "x0_before": self._x0_before,
            "x0_offset": self.x0_offset,
        }

    def restore(self, state: dict) -> None:
        """Undo :meth:`state`: rebuild the same hierarchy from the saved matrix."""
        if state.get("matrix") is not None and self.preconditioner == "amg":
            self._amg(state["matrix"], force=True)
        self.builds = int(state["builds"])
        self._fresh = int(state.get("fresh", -1))
        self._fresh_left = int(state.get("fresh_left", 0))
        before = state.get("x0_before")
        self._x0_before = None if before is None else np.array(before, dtype=np.float64)
        offset = state.get("x0_offset")
        self.x0_offset = None if offset is None else np.array(offset, dtype=np.float64)

    def _aged(self, iterations: int) -> bool:
        # gmres iterations are V-cycles, bicgstab's two V-cycles each: compare V-cycles
        scale = 2 if self.method == "gmres" else 1
        limit = max(scale * self.rebuild_iterations, 1.5 * self._fresh)
        return iterations > limit

    def _amg(self, a: sp.csr_matrix, force: bool):
        if force or self._ml is None or self._ml.size != a.shape[0]:
            import pyamg

            a = a.copy()
            a.sum_duplicates()
            a.sort_indices()
            # pyamg estimates spectral radii from random start vectors (numpy's global
            # generator): seed it here so that a run is repeatable, and restore it after
            state = np.random.get_state()
            np.random.seed(20160303)
            try:
                ml = pyamg.smoothed_aggregation_solver(a, max_coarse=200, keep=False)
            finally:
                np.random.set_state(state)
            self._ml = multigrid.VCycle(ml.levels)  # pyamg builds, numba applies
            self._ml_matrix = a
            self._fresh = -1
            self._fresh_left = GMRES_FRESH_SOLVES - 1 if self.method == "gmres" else 0
            self.builds += 1
            return True
        return False

    def solve(
        self, a: sp.csr_matrix, b: np.ndarray, x0: np.ndarray, dinv: np.ndarray | None = None
    ) -> tuple[np.ndarray, SolveInfo]:
        """A x = b from x0; ``dinv``, 1 / diagonal of a, when the caller has it
        (:func:`assembled_diagonal_inverse`), else computed here."""
        t0 = _time.perf_counter()
        x0 = np.asarray(x0, dtype=np.float64)
        offset, self.x0_offset = self.x0_offset, None
        if offset is not None and offset.size == x0.size:
            x0 = x0 - offset
        if self.first_guess == "extrapolated":
            before, self._x0_before = self._x0_before, x0.copy()
            if before is not None and before.size == x0.size:
                x0 = 2.0 * x0 - before
        b = np.ascontiguousarray(b, dtype=np.float64)
        bnorm = float(np.sqrt(krylov.dot(b, b)))
        if bnorm == 0.0:
            self._last_precond = self._last_matrix = None
            return np.zeros_like(b), SolveInfo(0, 0.0, 0.0, False)
        m = krylov.CSR.of(a)
        if dinv is None:
            dinv = m.diagonal_inverse()
        rebuilt = False
        total = 0  # iterations over every attempt
        if self.preconditioner == "amg":
            rebuilt = self._amg(a, force=False)
        if self.method == "cg":
            krylov_solve = krylov.cg
        elif self.method == "gmres":
            krylov_solve = krylov.gmres
        else:
            krylov_solve = krylov.bicgstab
        for _attempt in range(2):
            if self.preconditioner == "amg":
                precond = self._ml
                precond.fine(m, dinv)  # smooth with this step's matrix
            else:
                precond = multigrid.Jacobi(dinv)
            x, iterations, converged = krylov_solve(m, b, x0, precond, self.rtol, self.maxiter)
            r = np.empty_like(b)
            krylov.residual(m.indptr, m.indices, m.data, x, b, r)
            res = float(np.sqrt(krylov.dot(r, r))) / bnorm
            total += iterations
            converged = converged and np.isfinite(res)
            if self.preconditioner != "amg":
                break
            if self._fresh < 0 and converged:
                self._fresh = iterations
            elif self._fresh_left > 0 and converged:  # gmres only
                self._fresh = min(self._fresh, iterations)
                self._fresh_left -= 1
            if rebuilt or (converged and not self._aged(iterations)):
                break
            # an aged hierarchy: rebuild it for this matrix and solve again if it failed
            rebuilt = self._amg(a, force=True)
            if converged:
                break
        self._last_precond, self._last_matrix = precond, m
        if not converged:
            raise PPESolveError(
                f"PPE solve ({self.method}, {self.preconditioner}) did not converge:"
                f" {total} iterations, relative residual {res:.3g} > {self.rtol:g}"
            )
        return x, SolveInfo(total, res, _time.perf_counter() - t0, rebuilt)
