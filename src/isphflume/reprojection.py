"""Stage 6b of the step, with sph.projection_passes > 1: a further pass of the projection.

The projection is approximate: the divergence of the discrete pressure gradient is not the
PPE's Laplacian, so u^{n+1} keeps part of the divergence the solve was to remove (0.52 of
it, rms over the interior rows, on the placed eps = 0.6 wave at dx = 0.02) and the
particles drift with it for a step.  A pass is one step of defect correction towards the
exact projection div(grad p) = (rho/dt) div u*.  :func:`reproject` is the body of
:meth:`isphflume.model.Flume.reproject`, over that flume's state.  Measured, and why it is
not the default: the README, "Where the temporal error comes from".  Units: SI (phi Pa,
grad phi Pa/m).
"""

from __future__ import annotations

import numpy as np

from . import ppe_source
from .regions import Regions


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


__all__ = ["reproject"]
