"""Stage 6b of the step: a further pass of the projection (sph.projection_passes > 1), or
the exact projection (sph.projection = "exact").

The projection is approximate: the divergence of the discrete pressure gradient is not the
PPE's Laplacian, so u^{n+1} keeps part of the divergence the solve was to remove (0.52 of
it, rms over the interior rows, on the placed eps = 0.6 wave at dx = 0.02) and the
particles drift with it for a step.  A pass is one step of defect correction towards the
exact projection div(grad p) = (rho/dt) div u*.  :func:`reproject` is the body of
:meth:`isphflume.model.Flume.reproject`, over that flume's state.  Measured, and why it is
not the default: the README, "Where the temporal error comes from".  Units: SI (phi Pa,
grad phi Pa/m).

:func:`exact_projection` goes further: it takes (dt/rho) div(grad phi) = div u^{n+1} -
s itself, with the source stage's divergence of the correct stage's gradient as its
operator, by a fixed number of GMRES iterations preconditioned by the same V-cycle (a pass
is about one of them); with sph.projection_stop = "tolerance" fewer or none once what is
left is within the step's PPE solve's own tolerance.  Measured: the README, "The exact projection".
"""

from __future__ import annotations

import numpy as np

from . import ppe_source, shifting
from .regions import Regions
from .settings_sph import exact_projection_lacks
from .sph import krylov


def check(physics) -> None:
    """Refuse sph.projection = "exact" (``physics.projection``) where it cannot run
    (:func:`isphflume.settings_sph.exact_projection_lacks`, the case file's rule)."""
    if physics.projection_stop not in ("tolerance", "iterations"):
        raise ValueError(f"projection_stop {physics.projection_stop!r}: tolerance or iterations")
    if exact_projection_lacks(physics):
        raise ValueError(
            "the exact projection needs the consistent gradient, the corrected"
            " divergence, no density term and one projection pass"
            " (Physics(projection='approximate'))"
        )


def _take(flume, phi: np.ndarray, gx: np.ndarray, gz: np.ndarray, dt: float) -> None:
    """u^{n+1} -= dt/rho grad phi on the fluid, p += phi, and phi's work on the paddle."""
    pa, f = flume.particles, flume.fluid
    flume._book_paddle_work(phi, dt)
    pa.u[f] -= dt / flume.physics.density * gx[f]
    pa.w[f] -= dt / flume.physics.density * gz[f]
    pa.p = pa.p + phi


def reproject(flume, nb, reg: Regions, dt: float):
    """Project what divergence u^{n+1} still has, once more, in place.

    The right-hand side is -(rho/dt) (div u^{n+1} - s) (:func:`.ppe_source.divergence_source`,
    the source stage's operator) on the fluid rows the PPE asks a divergence of, 0 on the
    wall, surface and Dirichlet rows (homogeneous: the walls' flow and the surface's
    pressure were the first pass's); the step's matrix, solved approximately by one
    application of the solve's preconditioner (one V-cycle), gives phi.  Then
    u^{n+1} -= dt/rho grad phi with the correct stage's gradient, p += phi, and phi's work
    on the paddle is booked.  Returns grad phi (Pa/m)."""
    pa = flume.particles
    source = ppe_source.divergence_source(flume, nb, reg, pa.u, pa.w, dt)
    rows = flume.fluid & ~reg.dirichlet & (reg.depth <= 0.0)
    phi = flume.everywhere(
        reg, flume.solver.precondition(np.where(rows, source, 0.0)[flume.active])
    )
    gx, gz = flume.pressure_gradient(nb, reg, phi, phi)
    _take(flume, phi, gx, gz, dt)
    return gx, gz


class _ExactOperator:
    """phi (Pa, on the PPE's unknowns, the active particles) -> the exact projection's rows
    (Pa/m^2): -div(grad phi) on :func:`exact_rows` (the source stage's divergence of the
    correct stage's gradient, as the pair coefficients of :mod:`.sph.exact_pairs`; minus
    the Laplacian, as the PPE's matrix's rows are), and the step's matrix's own rows on
    the others (the walls' Neumann rows, the surface's extrapolated ones, the Dirichlet
    rows and the contact lines' rows, homogeneous).  Keeps grad phi of each phi it is
    applied to, in order (Pa/m)."""

    def __init__(self, flume, reg: Regions, pairs, rows: np.ndarray) -> None:
        self.flume, self.reg, self.pairs = flume, reg, pairs
        self.rows = rows[flume.active]
        self.particle = np.flatnonzero(flume.active)  # unknown -> particle
        self.take = flume.taken_from(reg)  # particle -> the unknown whose phi it takes
        self.matrix = flume.solver.last_matrix
        self.gradients = []

    def phi(self, phi_active: np.ndarray) -> np.ndarray:
        """phi over all particles: 0 on the Dirichlet rows, a dummy's its wall's."""
        return self.flume.everywhere(self.reg, phi_active)

    def matvec(self, x: np.ndarray, out: np.ndarray) -> np.ndarray:
        pairs = self.pairs
        pairs.operator_rows(x, self.take, self.particle, self.rows, self.matrix, out)
        self.gradients.append((pairs.px.copy(), pairs.pz.copy()))
        return out


def exact_pairs(flume, nb, reg: Regions):
    """The pair coefficients (:class:`.sph.exact_pairs.ExactPairs`, in ``flume``'s buffers)
    of :meth:`~isphflume.model.Flume.pressure_gradient` (the consistent gradient over the
    fluid, the wet walls and their dummies, with ``lmat``; fitted off the surface with
    sph.gradient_intercept = "fitted"; 0 on a splash, on which phi does not act, where the
    step's pressure acts through the walls under sph.splash = "walls") and of
    :func:`.ppe_source.velocity_divergence` (corrected, over the fluid, with ``lfluid``).
    tests/test_exact_pairs.py holds them to those two functions."""
    f = flume.fluid
    fitted = flume.physics.gradient_intercept == "fitted"
    fit = f & ~reg.surface if fitted else np.zeros_like(f)
    return flume.exact_pairs.build(
        nb, flume.vol, f, ~reg.dry, reg.lmat, fit, reg.splash, reg.lfluid
    )


def exact_rows(flume, reg: Regions) -> np.ndarray:
    """The rows the exact projection asks (dt/rho) div(grad phi) = div u - s of: the fluid
    rows the PPE asks a divergence of, less the contact lines' (within a support of the
    surface and of a wall: ``near & by_walls``).  There the divergence (over the fluid
    alone) and the gradient (over the fluid, the walls and their dummies) read different
    truncated supports, and the exact rows made energy: on the eps = 0.6 wave at dx = 0.02
    (the exact wave's paddle, 10 s) +16.2 % of the paddle's work with 117 box clamps, and
    at dx = 0.01 a contact-line particle at the stopped paddle thrown out of the flume;
    without them -0.3 % and 7.  Those rows keep the step's matrix, homogeneous."""
    corner = reg.near & shifting.by_walls(flume, reg)
    return flume.fluid & ~reg.dirichlet & (reg.depth <= 0.0) & ~corner


def exact_projection(flume, nb, reg: Regions, dt: float, iterations: int):
    """Reduce the divergence u^{n+1} keeps with the divergence of the discrete gradient
    itself, in place: phi from at most ``iterations`` GMRES iterations (with
    sph.projection_stop = "tolerance", an option, fewer or none once the residual is
    within the step's PPE solve's own bound, solver.rtol |b|; :func:`.krylov.gmres`, from
    0, right-preconditioned by the step's V-cycle) on :class:`_ExactOperator` phi = b, b
    the further pass's right-hand side (-(rho/dt) (div u^{n+1} - s) on :func:`exact_rows`,
    0 on the others).  Then u^{n+1} -= dt/rho grad phi, p += phi, phi's work on the paddle
    is booked, and the next solve starts from p less phi.  At most a fixed number of
    iterations, never to convergence: div(grad) on a particle set is nearly singular at
    the particle scale, and iterating to convergence adds gradients the divergence does
    not see (at dx = 0.02 the placed eps = 0.6 wave blew up with 16; 4 iterations leave
    about half the residual, median 0.47 on the coarse CI flume).  Returns grad phi
    (Pa/m) and the iterations taken."""
    pa = flume.particles
    zero = np.zeros(pa.n), np.zeros(pa.n), 0
    precond = flume.solver.last_preconditioner
    if precond is None:  # the step's solve had nothing to solve
        return zero
    rows = exact_rows(flume, reg)
    rtol = 0.0
    by_tolerance = flume.physics.projection_stop == "tolerance"
    if by_tolerance:
        # the divergence left, by the source stage's own sums (the pairs' below to
        # round-off), before the pairs are built: a still step ends here.  What the PPE's
        # solve may leave on its rows, rtol |b_PPE| (Pa/m^2, these rows' scale), is no
        # divergence that solve was asked to remove
        source = ppe_source.divergence_source(flume, nb, reg, pa.u, pa.w, dt)
        b = np.where(rows, source, 0.0)[flume.active]
        bnorm = float(np.sqrt(krylov.dot(b, b)))
        tol = flume.solver.rtol * flume.solver.last_rhs_norm
        if bnorm <= tol:
            return zero
        rtol = tol / bnorm
    pairs = exact_pairs(flume, nb, reg)
    if not by_tolerance:
        # the source stage's divergence of u^{n+1} (to round-off: the pairs' sums)
        source = ppe_source.divergence_source(flume, nb, reg, pa.u, pa.w, dt, pairs.divergence)
        b = np.where(rows, source, 0.0)[flume.active]
        if not b.any():
            return zero
    a = _ExactOperator(flume, reg, pairs, rows)
    cycles = []  # GMRES's coefficients: phi = sum_i y_i z_i over the vectors a saw
    phi_active, taken, _ = krylov.gmres(
        a, b, np.zeros_like(b), precond, rtol, iterations, restart=iterations, coefficients=cycles
    )
    if not cycles:  # |b| below round-off
        return zero
    phi = a.phi(phi_active)
    # grad phi = sum_i y_i grad z_i, the gradient being linear: from the iterations' own
    # gradients (equal to the gradient of phi to round-off), not one more pass
    gx, gz = np.zeros(pa.n), np.zeros(pa.n)
    for yi, (hx, hz) in zip(cycles[0], a.gradients, strict=False):  # (len(y) <= products)
        gx += yi * hx
        gz += yi * hz
    _take(flume, phi, gx, gz, dt)
    # the next solve starts from its own answer, p less phi (PressureSolver.x0_offset)
    flume.solver.x0_offset = phi[flume.active]
    return gx, gz, taken


__all__ = ["check", "exact_pairs", "exact_projection", "exact_rows", "reproject"]
