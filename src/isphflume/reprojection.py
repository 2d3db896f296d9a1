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

:func:`exact_projection` goes the rest of the way: it solves div(grad phi) = div u^{n+1} - s
itself, with the source stage's divergence of the correct stage's gradient as its
operator, by a fixed number of GMRES iterations preconditioned by the same V-cycle (a pass
is about one of them).  Measured: the README, "The exact projection".
"""

from __future__ import annotations

import numpy as np

from . import ppe_source
from .regions import Regions
from .sph import krylov


def reproject(flume, nb, reg: Regions, dt: float):
    """Project what divergence u^{n+1} still has, once more, in place.

    The right-hand side is -(rho/dt) (div u^{n+1} - s) (:func:`.ppe_source.divergence_source`,
    the source stage's operator) on the fluid rows the PPE asks a divergence of, 0 on the
    wall, surface and Dirichlet rows (homogeneous: the walls' flow and the surface's
    pressure were the first pass's); the step's matrix, solved approximately by one
    application of the solve's preconditioner (one V-cycle), gives phi.  Then
    u^{n+1} -= dt/rho grad phi with the correct stage's gradient, p += phi, and phi's work
    on the paddle is booked.  Returns grad phi (Pa/m)."""
    pa, ph, f = flume.particles, flume.physics, flume.fluid
    source = ppe_source.divergence_source(flume, nb, reg, pa.u, pa.w, dt)
    rows = f & ~reg.dirichlet & (reg.depth <= 0.0)
    phi = np.zeros(pa.n)
    phi[flume.active] = flume.solver.precondition(np.where(rows, source, 0.0)[flume.active])
    phi[reg.dirichlet] = 0.0
    phi[flume.dummy] = phi[flume.dummy_wall]
    gx, gz = flume.pressure_gradient(nb, reg, phi, phi)
    flume._book_paddle_work(phi, dt)
    pa.u[f] -= dt / ph.density * gx[f]
    pa.w[f] -= dt / ph.density * gz[f]
    pa.p = pa.p + phi
    return gx, gz


class _ExactOperator:
    """phi -> the exact projection's rows, over the PPE's unknowns (the active particles):
    -div(grad phi) on the rows the PPE asks a divergence of (the source stage's
    divergence of the correct stage's gradient: minus the Laplacian the PPE's matrix
    stands for, as that matrix's rows are), and the step's matrix's own rows on the
    others (the walls' Neumann rows and the surface's extrapolated ones, homogeneous)."""

    def __init__(self, flume, nb, reg: Regions, rows: np.ndarray) -> None:
        self.flume, self.nb, self.reg = flume, nb, reg
        self.rows = rows[flume.active]
        self.matrix = flume.solver._last_matrix
        self.gradients = []  # grad phi of each phi matvec saw, in order (Pa/m)

    def phi(self, phi_active: np.ndarray) -> np.ndarray:
        """phi over all particles: 0 on the Dirichlet rows, a dummy's its wall's."""
        fl = self.flume
        phi = np.zeros(fl.particles.n)
        phi[fl.active] = phi_active
        phi[self.reg.dirichlet] = 0.0
        phi[fl.dummy] = phi[fl.dummy_wall]
        return phi

    def matvec(self, x: np.ndarray, out: np.ndarray) -> np.ndarray:
        fl = self.flume
        phi = self.phi(x)
        gx, gz = fl.pressure_gradient(self.nb, self.reg, phi, phi)
        self.gradients.append((gx, gz))
        div = ppe_source.velocity_divergence(fl, self.nb, self.reg, gx, gz)[fl.active]
        self.matrix.matvec(x, out)
        out[self.rows] = -div[self.rows]
        return out


def exact_rows(flume, reg: Regions) -> np.ndarray:
    """The rows the exact projection asks div(grad phi) = div u - s of: the fluid rows the
    PPE asks a divergence of, less the contact lines' (within a support of the surface
    and of a wall: ``near & by_walls``).  There the divergence (over the fluid alone)
    and the gradient (over the fluid, the walls and their dummies) read different
    truncated supports, and the exact rows made energy: on the eps = 0.6 wave at dx = 0.02
    (the exact wave's paddle, 10 s) +16.2 % of the paddle's work with 117 box clamps, and
    at dx = 0.01 a contact-line particle at the stopped paddle thrown out of the flume;
    without them -0.3 % and 7.  Those rows keep the step's matrix, homogeneous."""
    corner = reg.near & flume._by_walls(reg)
    return flume.fluid & ~reg.dirichlet & (reg.depth <= 0.0) & ~corner


def exact_projection(flume, nb, reg: Regions, dt: float, iterations: int):
    """Make u^{n+1} divergence-free with the divergence of the discrete gradient itself,
    in place: phi from ``iterations`` GMRES iterations (:func:`.krylov.gmres`, from 0,
    right-preconditioned by the step's V-cycle) on :class:`_ExactOperator` phi = b, b the
    further pass's right-hand side (-(rho/dt) (div u^{n+1} - s) on :func:`exact_rows`, 0
    on the others).  Then u^{n+1} -= dt/rho grad phi, p += phi, and phi's work on the
    paddle is booked; the next solve starts from p less phi.  A fixed number of
    iterations, not a tolerance: div(grad) on a particle set is nearly singular at the
    particle scale, and iterating to convergence adds gradients the divergence does not
    see (at dx = 0.02 the placed eps = 0.6 wave blew up with 16).  Returns grad phi
    (Pa/m)."""
    pa, ph, f = flume.particles, flume.physics, flume.fluid
    zero = np.zeros(pa.n), np.zeros(pa.n)
    if flume.solver._last_precond is None:  # the step's solve had nothing to solve
        return zero
    rows = exact_rows(flume, reg)
    source = ppe_source.divergence_source(flume, nb, reg, pa.u, pa.w, dt)
    b = np.where(rows, source, 0.0)[flume.active]
    if not b.any():
        return zero
    a = _ExactOperator(flume, nb, reg, rows)
    y = []
    phi_active, _, _ = krylov.gmres(
        a, b, np.zeros_like(b), flume.solver._last_precond, 0.0, iterations,
        restart=iterations, coefficients=y,
    )  # fmt: skip
    phi = a.phi(phi_active)
    # grad phi = sum_i y_i grad z_i, the gradient being linear: from the iterations' own
    # gradients (equal to the gradient of phi to round-off), not one more pass
    (y,) = y
    gx, gz = np.zeros(pa.n), np.zeros(pa.n)
    for yi, (hx, hz) in zip(y, a.gradients, strict=False):  # (len(y) <= the products)
        gx += yi * hx
        gz += yi * hz
    flume._book_paddle_work(phi, dt)
    pa.u[f] -= dt / ph.density * gx[f]
    pa.w[f] -= dt / ph.density * gz[f]
    pa.p = pa.p + phi
    # the next solve starts from its own answer, p less phi (PressureSolver.x0_offset)
    flume.solver.x0_offset = phi[flume.active]
    return gx, gz


__all__ = ["exact_projection", "exact_rows", "reproject"]
