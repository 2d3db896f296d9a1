"""The Fickian shift (sph.shifting; Lind et al. 2012): the particles' disorder
smoothed away each step, along the surface within a support of it, and trimmed of its
part towards a wall; counted in :attr:`isphflume.model.Flume.corrections` ("shifting").

Each function is the body of the :class:`~isphflume.model.Flume` method of its name
(``shift``, ``_off_walls``, ``_by_walls``), or a block of
:meth:`~isphflume.model.Flume.move` (:func:`apply_shift`), over that flume's state; they
call each other through the flume's methods, which ``benchmarks/step_cost.py --kernels``
times by name.  Units: SI (m, m/s).
"""

from __future__ import annotations

import numpy as np

from . import splashes
from .particles import WALL
from .regions import Regions
from .sph import operators as op
from .sph import surface as sf
from .sph import walls as wl

#: fluid with div r below this is in the shifting's surface band (besides the surface
#: particles and the fluid within a support of them)
SHIFT_BAND_DIV_R = 1.7
#: the Fickian shift is capped at this many dx a step
SHIFT_CAP = 0.1
#: no shift carries a fluid particle nearer than this many dx to a wall particle (along
#: the wall's normal): the lattice's own spacing, dx/2 beyond the wall line.  Without
#: it the surface shift pushed the particle where the surface meets the paddle into
#: the paddle every step (the box clamp put it back: 363 clamps in 5 s at dx = 0.02),
#: and the still water the wave leaves behind the paddle broke up (0.25 m/s by 3.5 s)
SHIFT_WALL_GAP = 1.0
#: a shift or a wall put-back counts as a correction (summary.json) when it moves a
#: particle more than this many dx (round-off shifts a lattice by ~1e-14 dx; a particle
#: the lattice left on a beach's bed line was put back by 1e-8 to 1e-6 dx a step)
SHIFT_COUNTED = 1e-3


def apply_shift(flume, nb, reg: Regions, dt: float) -> int:
    """Shift the fluid by :meth:`~isphflume.model.Flume.shift` over a step of dt (s), its
    velocity carried with it (m, m/s); returns how many particles it moved more than
    SHIFT_COUNTED dx."""
    pa, ph, f = flume.particles, flume.physics, flume.fluid
    sx, sz = splashes.unshifted(flume, reg, *flume.shift(nb, reg, dt))
    # carry the velocity with the shift: u(r + dr) = u + dr . grad u
    gux, guz, gwx, gwz = op.velocity_gradient(
        nb.ptr, nb.idx, nb.xij, nb.zij, nb.fij, flume.vol, pa.u, pa.w, f
    )
    pa.u[f] += sx[f] * gux[f] + sz[f] * guz[f]
    pa.w[f] += sx[f] * gwx[f] + sz[f] * gwz[f]
    pa.x[f] += sx[f]
    pa.z[f] += sz[f]
    moved = np.hypot(sx, sz) > SHIFT_COUNTED * ph.dx
    return int(np.count_nonzero(moved))


def diffusion(flume, dt: float) -> np.ndarray:
    """The shift's coefficient D per particle, m^2 (sph.shifting_form):

    - "step" (the default): D = A h^2 a step (Lind et al. 2012; A = 0.5): the shift
      over a unit of time grows as 1/dt;
    - "speed": D = A h |u_i| dt (Skillen et al. 2013, the form DualSPHysics uses; A = 2,
      their range 1-6), so that the shift over a unit of time, A h |u| grad C, does not
      depend on the time step, and fluid at rest is not shifted.
    """
    pa, ph = flume.particles, flume.physics
    if ph.shifting_form == "step":
        return np.full(pa.n, ph.shifting * ph.h**2)
    return ph.shifting * ph.h * dt * np.hypot(pa.u, pa.w)


def shift(flume, nb, reg: Regions, dt: float):
    """The Fickian shift dr = -D grad C (Lind et al. 2012), D from :func:`diffusion`
    (a step of dt, s), capped at 0.1 dx, m.

    Beyond a kernel support of the free surface, the whole shift; within it none, or
    (sph.surface_shift) its part along the surface, the normal smoothed over the
    support's surface particles and grad C taken over the support the pressure sees
    (a dry wall above the water would push a corner's particles off the wall); and
    (the consistent scheme) nowhere towards a wall particle nearer than
    SHIFT_WALL_GAP dx (:func:`off_walls`)."""
    pa, ph = flume.particles, flume.physics
    coeff, cap = diffusion(flume, dt), SHIFT_CAP * ph.dx
    band = reg.surface | (pa.div_r < SHIFT_BAND_DIV_R) | reg.near
    sx, sz = sf.shifting_displacement(reg.grad_c[0], reg.grad_c[1], flume.fluid, band, coeff, cap)
    if not flume.consistent:
        return sx, sz  # the paper's and eq. 15's presets: the last stops' shift
    # the wall hold acts within the band only: beyond it grad C sees a full support,
    # the wall particles and dummies standing for the lattice, and the shift holds the
    # first row itself
    hold = np.where(band, coeff, 0.0) if ph.shift_wall_hold else None
    if not ph.surface_shift:
        return flume._off_walls(nb, sx, sz, reg, hold)
    band &= flume.fluid
    mx, mz, _ = sf.shepard_average(
        nb.ptr, nb.idx, nb.xij, nb.zij, nb.h, reg.n_x, reg.n_z, reg.has_normal, band
    )
    mx = mx + reg.n_x  # a surface particle's own normal counts as well
    mz = mz + reg.n_z
    norm = np.hypot(mx, mz)
    ok = band & (norm > 0)
    norm = np.where(ok, norm, 1.0)
    mx, mz = mx / norm, mz / norm
    bcx, bcz = sf.concentration_gradient_over(
        nb.ptr, nb.idx, nb.xij, nb.zij, nb.fij, flume.vol, band, ~reg.dry
    )
    dcn = bcx * mx + bcz * mz
    tx = -coeff * (bcx - dcn * mx)
    tz = -coeff * (bcz - dcn * mz)
    size = np.hypot(tx, tz)
    scale = np.where(size > cap, cap / np.maximum(size, 1e-300), 1.0)
    sx, sz = np.where(ok, tx * scale, sx), np.where(ok, tz * scale, sz)
    if ph.shoreline:
        # no shift at the shoreline (free-surface fluid with the bed in its support):
        # the fluid missing beyond the water's edge is no disorder, and shifting into
        # it carried a still beach's edge up the slope
        edge = band & reg.shore
        sx = np.where(edge, 0.0, sx)
        sz = np.where(edge, 0.0, sz)
    return flume._off_walls(nb, sx, sz, reg, hold)


def by_walls(flume, reg: Regions | None):
    """The fluid with a wall particle among its neighbours (reg.by_walls), or, not
    known, all the fluid: the wall guard and the shift's wall trim skip the others,
    which have no wall to act on (the same result, without their pair loops)."""
    if reg is None or reg.by_walls is None:
        return flume.fluid
    return reg.by_walls


def off_walls(flume, nb, sx, sz, reg: Regions | None = None, coeff=None):
    """The shift less its part towards the nearest wall particle for a particle it
    would carry nearer than SHIFT_WALL_GAP dx to it: the fluid missing beyond a wall
    line is no disorder (a dry wall above the water is left out of grad C, and the
    surface's tangent at a wall's contact line points into the wall).

    With sph.shift_wall_hold and a D per particle (``coeff``, m^2; :func:`shift` gives
    the shift's own within the surface band, 0 beyond it), a particle the flow has
    carried nearer than that (more than SHIFT_COUNTED dx) to a wall that runs along the
    lattice (a vertical wall, a level bed; not a beach) is moved back towards it by the
    Fickian shift a full lattice would give it, D k / dx^2 of its shortfall (k:
    :func:`~isphflume.sph.kernel.lattice_stiffness`; 0.36 with the default D = 0.5 h^2),
    at most SHIFT_CAP dx a step.  Beyond the band the wall particles and their dummies
    stand for that lattice and the shift does this itself; within it, at a contact
    line, grad C reads the air above the corner instead.  Counted (moves above
    SHIFT_COUNTED dx) as ``corrections["shift_wall_hold"]``."""
    pa, ph = flume.particles, flume.physics
    hold = np.zeros(0)
    if coeff is not None and ph.shift_wall_hold:
        hold = coeff * (flume._lattice_stiffness / ph.dx**2)
    sx, sz, _, held = wl.shift_off_walls(
        nb.ptr, nb.idx, pa.x, pa.z, sx, sz, flume.normal_x, flume.normal_z, pa.kind,
        WALL, flume._by_walls(reg), SHIFT_WALL_GAP * ph.dx, hold, SHIFT_CAP * ph.dx,
        SHIFT_COUNTED * ph.dx,
    )  # fmt: skip
    if hold.size:
        count = flume.corrections.get("shift_wall_hold", 0)  # a checkpoint may lack it
        flume.corrections["shift_wall_hold"] = count + int(held)
    return sx, sz


__all__ = [
    "SHIFT_BAND_DIV_R",
    "SHIFT_CAP",
    "SHIFT_WALL_GAP",
    "SHIFT_COUNTED",
    "apply_shift",
    "shift",
    "by_walls",
    "off_walls",
]
