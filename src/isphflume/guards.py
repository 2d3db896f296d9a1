"""The wall guard (sph.wall_guard), a safeguard after the move: the put-back of fluid
that has crossed a wall line (dx/2 in front of its wall particles), and the box clamp, the last resort; each counted in
:attr:`isphflume.model.Flume.corrections` ("wall_putback", "box_clamp").

:func:`keep_off_walls` is a block of :meth:`~isphflume.model.Flume.move` and
:func:`keep_in_box` the body of ``Flume._keep_in_box``, over that flume's state.
Units: SI (m, m/s, s).
"""

from __future__ import annotations

import numpy as np

from .particles import WALL
from .regions import Regions
from .shifting import SHIFT_COUNTED
from .sph import walls as wl


def keep_off_walls(flume, nb, reg: Regions) -> int:
    """The wall guard's put-back: no fluid particle beyond a wall line, dx/2 from its wall
    particle (sph.walls.keep_off_walls); returns how many it moved more than
    SHIFT_COUNTED dx."""
    pa, ph = flume.particles, flume.physics
    # over the fluid with a wall neighbour: the others have no wall to keep off
    return wl.keep_off_walls(
        nb.ptr, nb.idx, pa.x, pa.z, pa.u, pa.w, flume.normal_x, flume.normal_z,
        pa.kind, WALL, flume._by_walls(reg), 0.5 * ph.dx, SHIFT_COUNTED * ph.dx,
    )  # fmt: skip


def keep_in_box(flume, dt: float) -> int:
    """Put fluid particles nearer than dx/4 to the box's left (the paddle's face, when
    there is a paddle), right or bottom side back at dx/4, without velocity into it."""
    pa, f = flume.particles, flume.fluid
    x_lo, x_hi, z_lo = flume.box
    v_lo = 0.0
    if flume.paddle is not None:
        x_lo += flume._paddle_at.position(flume.paddle, flume.time + dt)
        v_lo = flume._paddle_at.velocity(flume.paddle, flume.time + dt)
    gap = 0.25 * flume.physics.dx
    left = f & (pa.x < x_lo + gap)
    right = f & (pa.x > x_hi - gap)
    bed = f & (pa.z < z_lo + gap)
    pa.x[left] = x_lo + gap
    pa.u[left] = np.maximum(pa.u[left], v_lo)
    pa.x[right] = x_hi - gap
    pa.u[right] = np.minimum(pa.u[right], 0.0)
    pa.z[bed] = z_lo + gap
    pa.w[bed] = np.maximum(pa.w[bed], 0.0)
    return int(left.sum() + right.sum() + bed.sum())


__all__ = ["keep_off_walls", "keep_in_box"]
