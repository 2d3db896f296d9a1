"""Stage 3 of the step: the prediction u* = u^n + dt (nu lap u^n + g) on fluid (eqs. 6,
18), and the fluid's own correction matrix and velocity gradient the later stages read.

:func:`predict` is the body of :meth:`isphflume.model.Flume.predict` (which keeps u^n
for the walls' rows and the move) and :func:`fluid_velocity_gradient` of the method of
that name, over that flume's state.  Units: SI (m/s; accelerations m/s^2; grad u 1/s).
"""

from __future__ import annotations

from .particles import WALL
from .regions import Regions
from .sph import consistent as cs
from .sph import fused

#: the fluid-only correction matrix (of the corrected divergence and the walls' velocity
#: gradient) is used where det M over the fluid is at least this; below, L = I (the
#: difference form).  A lattice's fluid support has det M 1 inside, 0.34 where a wall or
#: the surface cuts it, 0.14 in a corner of both; a film one or two particles thick on a
#: beach 0 to 0.11, where L's normal part is a noise amplifier: at the shoreline of the
#: runup case it made div u* 10^4 times its size and the run stopped at 6.68 s
FLUID_DET_MIN = 0.2


def predict(flume, nb, reg: Regions, dt: float):
    """u* = u^n + dt (nu lap u^n + g) on fluid (eqs. 6, 18); walls take their
    prescribed velocity at t^{n+1}.  Returns u*, w* and the viscous acceleration.

    The fluid's viscosity acts through eq. 18 over every pair.  The particle-scale
    viscosity nu_p (sph.particle_viscosity) acts between fluid particles only,
    through the consistent Laplacian (:func:`~.sph.consistent.viscous_laplacian`):
    it damps particle-scale disturbances as eq. 18 does and leaves a linear flow
    alone, so it is no bed friction and no drag on a smooth wave; with
    sph.particle_viscosity_walls (the eq15 preset) it is part of eq. 18's nu."""
    pa, ph = flume.particles, flume.physics
    f = flume.fluid
    fluid_nu = ph.nu_particle > 0 and not ph.particle_viscosity_walls
    end = ph.divergence_free_at == "end"
    want_lfluid = (ph.wall_flow == "wall" or (flume.consistent and ph.divergence == "corrected")
                   or fluid_nu or end)  # fmt: skip
    nu = ph.nu if ph.particle_viscosity_walls else ph.viscosity
    # in one pass over the pairs (sph.fused, the same bits): the fluid's own
    # correction matrix (for nu_p here, the corrected divergence, the walls' velocity
    # gradient and the step-end divergence below); grad u^n over the fluid
    # (corrected: exact for a linear field), at the midpoint, for the walls' rows and
    # the step-end divergence (1/s); eq. 18's viscous acceleration; nu_p's consistent
    # Laplacian; the consistent gradient's correction matrices for the source
    # stage (fluid, wet walls and their dummies), and with them the PPE's Laplacian's
    # correction q_i for the solve stage
    sums = fused.predict_sums(
        nb, flume.vol, pa.u, pa.w, pa.link, f, flume.skip_viscous, nu, ph.eta2,
        FLUID_DET_MIN, include=~reg.dry if flume.consistent else None, det_lmat=cs.DET_MIN,
        lfluid=want_lfluid, grad=ph.wall_flow == "wall" or end, vlap=fluid_nu,
        marked=pa.kind == WALL, q=flume.consistent,
    )  # fmt: skip
    reg.by_walls = sums.near
    if want_lfluid:
        reg.lfluid = sums.lfluid
    if sums.grad_u is not None:
        reg.grad_u = sums.grad_u
    if sums.lmat is not None:
        reg.lmat = sums.lmat
    if sums.q is not None:
        reg.lap_q = sums.q
    ax, az = sums.visc
    if fluid_nu:
        lu, lw = sums.lap
        ax += ph.nu_particle * lu
        az += ph.nu_particle * lw
    us = pa.u + dt * ax
    ws = pa.w + dt * (az - ph.gravity)
    wall = ~flume.fluid
    us[wall] = 0.0
    if flume.paddle is not None:
        us[pa.moving] = flume._paddle_at.velocity(flume.paddle, flume.time + dt)
    ws[wall] = 0.0
    return us, ws, (ax, az)


def fluid_velocity_gradient(flume, nb, lfluid, u, w):
    """(du/dx, du/dz, dw/dx, dw/dz) over the fluid neighbours, kernel-gradient
    corrected with the fluid's own matrices ``lfluid`` (exact for a linear field), 1/s."""
    f = flume.fluid
    gux, guz = cs.corrected_gradient(
        nb.ptr, nb.idx, nb.xij, nb.zij, nb.fij, flume.vol, u, u, f, f, *lfluid
    )
    gwx, gwz = cs.corrected_gradient(
        nb.ptr, nb.idx, nb.xij, nb.zij, nb.fij, flume.vol, w, w, f, f, *lfluid
    )
    return gux, guz, gwx, gwz


__all__ = ["FLUID_DET_MIN", "predict", "fluid_velocity_gradient"]
