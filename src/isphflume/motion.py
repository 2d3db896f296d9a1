"""Stages 0 and 7 of the step: the particles' motion.  :func:`drift` is the leapfrog's
first half (the fluid by dt/2 u^n, the paddle to t + dt/2); :func:`move` is the rest:
the position update with u^{n+1}, the Fickian shift, the paddle's prescribed position
and the wall guard when on, each counted in ``Flume.corrections``.  They are the bodies
of :meth:`isphflume.model.Flume.move` and ``Flume._drift``, over that flume's state.
Units: SI (m, s).
"""

from __future__ import annotations

from . import guards, shifting
from .regions import Regions


def move(flume, nb, reg: Regions, dt: float) -> None:
    """r^{n+1} = r^{n+1/2} + dt/2 u^{n+1} (leapfrog; or r^n + dt (u^n + u^{n+1})/2, or
    eq. 10), the Fickian shift, the paddle's prescribed position, and the wall guard
    when on (all counted).

    Why the leapfrog: with the forces taken at r^n, the trapezoid update amplifies a
    mode x'' = -w^2 x by |lambda|^2 = 1 + (w dt)^2/2 a step (a still surface's shortest
    waves grew from round-off to 0.39 m/s in 20 s); the leapfrog and eq. 10 are
    symplectic (|lambda| = 1), the leapfrog to second order."""
    pa, ph, f = flume.particles, flume.physics, flume.fluid
    if ph.position_update == "leapfrog":
        pa.x[f] += 0.5 * dt * pa.u[f]  # from the midpoint, with u^n+1
        pa.z[f] += 0.5 * dt * pa.w[f]
    elif ph.position_update == "trapezoid":
        pa.x[f] += 0.5 * dt * (flume._u_n[f] + pa.u[f])
        pa.z[f] += 0.5 * dt * (flume._w_n[f] + pa.w[f])
    else:  # eq. 10
        pa.x[f] += dt * pa.u[f]
        pa.z[f] += dt * pa.w[f]
    if ph.shifting > 0:
        flume.corrections["shifting"] += shifting.apply_shift(flume, nb, reg, dt)
    if flume.paddle is not None and pa.moving.any():
        pa.x[pa.moving] = flume._x0_moving + flume._paddle_at.position(
            flume.paddle, flume.time + dt
        )
    if ph.wall_guard:
        # safeguard: no fluid particle beyond a wall line (dx/2 from its wall particle)
        flume.corrections["wall_putback"] += guards.keep_off_walls(flume, nb, reg)
        # last resort: no fluid particle within dx/4 of the box's sides and bed
        # (measured: at eps = 0.4 a corner particle slipped under the paddle, between
        # its lowest particle and the bed, at t = 1.41 s)
        flume.corrections["box_clamp"] += flume._keep_in_box(dt)


def drift(flume, dt: float, t: float) -> None:
    """Move the fluid by dt u (the first half of a leapfrog step) and the paddle to its
    position at t (s)."""
    pa, f = flume.particles, flume.fluid
    pa.x[f] += dt * pa.u[f]
    pa.z[f] += dt * pa.w[f]
    if flume.paddle is not None and pa.moving.any():
        pa.x[pa.moving] = flume._x0_moving + flume._paddle_at.position(flume.paddle, t)


__all__ = ["drift", "move"]
