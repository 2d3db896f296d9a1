"""The PPE's solve: a Krylov method, preconditioned and warm-started, from step to step.

:class:`PressureSolver` solves A p = b, the matrix and right-hand side of
:func:`.ppe.assemble`, by CG, BiCGSTAB (the default: the matrix is nonsymmetric) or
restarted GMRES (:mod:`.krylov`), preconditioned by Jacobi or by one V-cycle of an AMG
hierarchy (:mod:`.multigrid`).  The matrix keeps its size and ordering from step to
step, so the hierarchy is kept until it has aged, and each solve starts from the last
pressure.  :meth:`PressureSolver.state` is what a checkpoint keeps of it.
"""

from __future__ import annotations

import time as _time
from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp

from . import krylov, multigrid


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

#: the largest asymmetry |A - A^T|_F / |A|_F with which method = "cg" solves: CG needs a
#: symmetric matrix, and the assembly's round-off is far below this
CG_ASYMMETRY = 1e-10


def asymmetry(a: sp.spmatrix) -> float:
    """|A - A^T|_F / |A|_F (0 for a symmetric matrix, and for A = 0)."""
    a = sp.csr_matrix(a, copy=True)
    a.sum_duplicates()  # an entry split over slots counts once (a copy: the solve's stays)
    size = float(np.sqrt(np.sum(a.data * a.data)))
    if size == 0.0:
        return 0.0
    d = (a - a.T).tocsr()
    return float(np.sqrt(np.sum(d.data * d.data))) / size


@dataclass
class PressureSolver:
    """Krylov solve of the PPE, preconditioned and warm-started (:mod:`.krylov`,
    :mod:`.multigrid`).

    method: "cg" (symmetric matrices only: a solve whose matrix has an
    :func:`asymmetry` above CG_ASYMMETRY raises :class:`PPESolveError`), "bicgstab" or
    "gmres" (restarted, right preconditioned: one V-cycle an iteration to BiCGSTAB's
    two); preconditioner: "jacobi" or "amg" (one V-cycle of a pyamg smoothed-aggregation
    hierarchy, applied in numba).  The hierarchy is kept from step to step, its finest
    level smoothing with each new matrix (when it has coarser levels), and rebuilt when
    it has aged: when a solve needs more than ``rebuild_iterations`` iterations and more
    than 1.5 times as many as the first solve after the last build.  The limit counts BiCGSTAB's (and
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

    smoother_blocks: "rows" (BLOCKS contiguous ranges of the unknowns) or "tiles" (the
    finest level's sweeps in :func:`.multigrid.tile_blocks` of the positions that
    :meth:`solve` is given); either way the preconditioner left for the exact projection
    (:attr:`last_preconditioner`) sweeps in rows.
    """

    method: str = "bicgstab"
    preconditioner: str = "amg"
    rtol: float = 1e-4
    maxiter: int = 500
    rebuild_iterations: int = 4
    first_guess: str = "last"
    smoother_blocks: str = "rows"
    _x0_before: object = field(default=None, repr=False)  # the x0 of the solve before
    _ml: object = field(default=None, repr=False)
    _ml_matrix: object = field(default=None, repr=False)  # what _ml was built from
    _fresh: int = field(default=-1, repr=False)  # iterations of the first solve after a build
    _fresh_left: int = field(default=0, repr=False)  # gmres: solves left to lower _fresh
    builds: int = 0
    # |b| of the last solve (Pa/m^2; 0 when it had nothing to solve): rtol times it is
    # the residual that solve may leave (the exact projection's stop)
    last_rhs_norm: float = 0.0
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
        self,
        a: sp.csr_matrix,
        b: np.ndarray,
        x0: np.ndarray,
        dinv: np.ndarray | None = None,
        positions: tuple[np.ndarray, np.ndarray] | None = None,
    ) -> tuple[np.ndarray, SolveInfo]:
        """A x = b from x0; ``dinv``, 1 / diagonal of a, when the caller has it
        (:func:`.ppe.assembled_diagonal_inverse`), else computed here; ``positions``,
        the unknowns' (x, z) (m), from which smoother_blocks = "tiles" cuts the
        V-cycle's finest Gauss-Seidel blocks (:func:`.multigrid.tile_blocks`; without
        them, or with "rows", contiguous ranges of the rows)."""
        t0 = _time.perf_counter()
        if self.method == "cg":  # before anything is used up or built
            skew = asymmetry(a)
            if not skew <= CG_ASYMMETRY:  # (a NaN is refused too)
                raise PPESolveError(
                    f"solver.ppe = cg needs a symmetric PPE matrix; this one is not"
                    f" (|A - A^T| / |A| = {skew:.2g}): use bicgstab or gmres"
                )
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
        self.last_rhs_norm = bnorm
        if bnorm == 0.0:
            self._last_precond = self._last_matrix = None
            return np.zeros_like(b), SolveInfo(0, 0.0, 0.0, False)
        m = krylov.CSR.of(a)
        if dinv is None:
            dinv = m.diagonal_inverse()
        rebuilt = False
        total = 0  # iterations over every attempt
        blocks = None
        if self.preconditioner == "amg":
            rebuilt = self._amg(a, force=False)
            tiles = positions is not None and self.smoother_blocks == "tiles"
            if tiles and len(self._ml.A) > 1:  # (one level: the dense solve, no sweep)
                if len(positions[0]) != a.shape[0]:
                    raise ValueError(
                        f"{len(positions[0])} positions for a PPE of {a.shape[0]} unknowns"
                    )
                blocks = multigrid.tile_blocks(*positions)
        if self.method == "cg":
            krylov_solve = krylov.cg
        elif self.method == "gmres":
            krylov_solve = krylov.gmres
        else:
            krylov_solve = krylov.bicgstab
        precond = None
        try:
            for _attempt in range(2):
                if self.preconditioner == "amg":
                    precond = self._ml
                    precond.fine(m, dinv, blocks)  # smooth with this step's matrix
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
        finally:
            if blocks is not None:
                # what the exact projection and a further pass apply smooths in the
                # rows' contiguous blocks, as before the tiles: their iterations are
                # fixed, so the smoother is part of their answer (and a tile cycle costs
                # more, measured); so does the hierarchy, should the solve raise
                self._ml.fine(m, dinv)
                if precond is not None:  # the old hierarchy, when an aged one was rebuilt
                    precond.fine(m, dinv)
        self._last_precond, self._last_matrix = precond, m
        if not converged:
            raise PPESolveError(
                f"PPE solve ({self.method}, {self.preconditioner}) did not converge:"
                f" {total} iterations, relative residual {res:.3g} > {self.rtol:g}"
            )
        return x, SolveInfo(total, res, _time.perf_counter() - t0, rebuilt)
