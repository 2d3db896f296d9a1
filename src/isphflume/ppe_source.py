"""Stage 4 of the step: the PPE's right-hand side.

-(rho/dt) (div u* - s) (eqs. 8, 16; div u* kernel-gradient corrected by default, s the
step-end divergence that makes u^{n+1} divergence-free at the step's end), the
density-invariant relaxation when on, the walls' (g - a_wall) of their Neumann rows and
the dummies' hydrostatic offsets.  :func:`source` is the body of
:meth:`isphflume.model.Flume.source` and :func:`step_end_divergence` of the method of
that name, over that flume's state; :func:`divergence_source`, the fluid rows' part,
is also what a further projection pass removes (:mod:`.reprojection`).  Units: SI (source Pa/m^2, s 1/s, accelerations
m/s^2, offsets Pa).
"""

from __future__ import annotations

import numpy as np

from .regions import Regions
from .sph import consistent as cs
from .sph import fused
from .sph import operators as op
from .sph.kernel import alpha_d


def source(flume, nb, reg: Regions, us, ws, dt: float):
    """The PPE's right-hand side -(rho/dt) (div u* - s) (eqs. 8, 16; s the step-end
    divergence, :func:`step_end_divergence`), the density-invariant term when on, the
    walls' (g - a_wall) and the dummies' hydrostatic offsets."""
    pa, ph = flume.particles, flume.physics
    rho = ph.density
    if flume.consistent and reg.lmat is None:
        # the consistent gradient's correction matrices, over its neighbour set
        # (fluid, wet walls and their dummies: a dry wall's p = 0 is no extrapolation
        # of the fluid's), for the source here and the solve and gradient below
        # (the predict stage's pass computes them)
        reg.lmat = cs.correction_matrix(
            nb.ptr, nb.idx, nb.xij, nb.zij, nb.fij, flume.vol, flume.fluid, ~reg.dry,
            cs.DET_MIN,
        )  # fmt: skip
    source = divergence_source(flume, nb, reg, us, ws, dt)
    if ph.density_correction > 0:
        # density-invariant term after Asai et al. (2012), lap p += gamma (rho0 - rho*)/dt^2
        # with rho* = rho sum_j V_j W_ij; written as relaxation over tau = sqrt(h/g), i.e.
        # gamma = density_correction * dt / tau, so its strength per unit time does not
        # depend on dt (Asai's form grows as 1/dt^2 when a step is shortened)
        csum = op.kernel_sum(
            nb.ptr, nb.idx, nb.xij, nb.zij, nb.h, flume.vol, flume.active, alpha_d(ph.h)
        )
        tau = np.sqrt(ph.h / max(ph.gravity, 1e-12))
        relax = ph.density_correction * rho * (flume._rest_sum - csum) / (dt * tau)
        if flume.consistent:
            # the kernel sum measures density only on a full support: not on the
            # surface nor within a support of it, where it is low for want of air
            relax = np.where(flume.fluid & ~reg.surface & ~reg.near, relax, 0.0)
        source -= relax
    # wall rows are Neumann rows: dp/dn from (g - a_wall), a_wall the paddle's
    accel_x = np.zeros(pa.n)
    accel_z = np.full(pa.n, -ph.gravity)
    if flume.paddle is not None:
        a_wall = (
            flume._paddle_at.velocity(flume.paddle, flume.time + dt)
            - flume._paddle_at.velocity(flume.paddle, flume.time)
        ) / dt
        accel_x[pa.moving] = -a_wall
    offset = np.zeros(pa.n)
    if ph.dummy_pressure == "hydrostatic":
        # p_dummy = p_wall + rho (g - a_wall) . (r_dummy - r_wall)
        d, w_ = flume.dummy, flume.dummy_wall
        offset[d] = rho * (accel_x[d] * (pa.x[d] - pa.x[w_]) + accel_z[d] * (pa.z[d] - pa.z[w_]))
    return source, (accel_x, accel_z), offset


def divergence_source(flume, nb, reg: Regions, u, w, dt: float, divergence=None):
    """-(rho/dt) (div u - s) on the fluid (Pa/m^2; 0 elsewhere), s the step-end
    divergence when sph.divergence_free_at = "end": the fluid rows' right-hand side
    before the density-invariant term and the walls' and dummies' terms, for u* (the
    source stage) or for u^{n+1} (what a further pass of the projection removes,
    :meth:`~isphflume.model.Flume.reproject`).  ``divergence(u, w)``, when given, stands
    for :func:`velocity_divergence` (the exact projection's pair sums)."""
    ph = flume.physics
    div = velocity_divergence(flume, nb, reg, u, w) if divergence is None else divergence(u, w)
    source = -(ph.density / dt) * div
    # (the matrix is minus the Laplacian)
    if ph.divergence_free_at == "end":
        # div u^{n+1} = s here, so that it is 0 at the step's end
        source += (ph.density / dt) * flume.step_end_divergence(reg, dt)
    return source


def velocity_divergence(flume, nb, reg: Regions, u, w):
    """div u on the fluid (u's units per metre: 1/s for a velocity; 0 elsewhere), over the
    fluid neighbours: the source's operator, and the exact projection's divergence
    (:mod:`.reprojection`)."""
    f = flume.fluid
    if flume.consistent and flume.physics.divergence == "corrected":
        # div u = tr(L grad u), the kernel-gradient-corrected difference form over
        # the fluid neighbours (L from the fluid alone: the walls' flow enters
        # through their Neumann rows): exact for a linear u on any support, 0 for
        # a uniform one (still water's dt g)
        # (both corrected gradients' sums in one pass: sph.fused, the same bits)
        return fused.corrected_divergence(
            nb.ptr, nb.idx, nb.xij, nb.zij, nb.fij, flume.vol, u, w, f, f, *reg.lfluid[:3]
        )
    return op.projection_source(nb.ptr, nb.idx, nb.xij, nb.zij, nb.fij, flume.vol, u, w, f)


def step_end_divergence(flume, reg: Regions, dt: float):
    """The divergence s (1/s) to give u^{n+1} where the PPE is solved so that it is
    divergence-free at the step's end (sph.divergence_free_at = "end").

    A drift r += d u over a velocity field with gradient A changes a particle's area
    by det(I + d A) = 1 + d tr A + d^2 det A, and a u divergence-free where it was
    projected has, a drift d later, the divergence -d tr(A A) = 2 d det A (2-D,
    tr A = 0).  Over the leapfrog's two half drifts a step so changes the area by
    dt^2 det A (over eq. 10's single drift the same): an irrotational strain, with
    det A = -(u_x^2 + u_z^2) < 0, is compressed by dt det A a second.  With
    s = -dt det A (A = grad u^n at the midpoint) the step's area changes by O(dt^3)
    (for the leapfrog and eq. 10; the trapezoid update drifts with both fields over
    the whole step, and this s cancels half of its error only).  s is 0 where the
    fluid's correction matrix is degenerate (a film, a splash: there grad u is not
    measured)."""
    gux, guz, gwx, gwz = reg.grad_u
    ok = reg.lfluid[3]
    return np.where(flume.fluid & ok, -dt * (gux * gwz - guz * gwx), 0.0)


__all__ = ["divergence_source", "source", "step_end_divergence", "velocity_divergence"]
