"""Stage 5 of the step: the PPE assembled as one sparse matrix and solved, warm-started
from the last pressure.  :func:`solve` is the body of
:meth:`isphflume.model.Flume.solve`, over that flume's state; :func:`wall_flow` and
:func:`surface_offset` are what the matrix's wall rows and surface rows read
(``Flume._wall_flow``, ``Flume.surface_offset``).  Units: SI (Pa, m, s).
"""

from __future__ import annotations

import numpy as np

from .geometry import stretched_half_layer
from .regions import Regions
from .sph.ppe import assemble, assembled_diagonal_inverse


def solve(flume, nb, reg: Regions, source, accel, offset, dt: float, clock):
    """The PPE (eq. 19, or the consistent Laplacian) as one sparse matrix, warm-started
    from the last pressure.  Returns p, the pressure each particle carries as a
    neighbour (a dummy's is its wall's plus its offset) and the solve's record."""
    pa, ph = flume.particles, flume.physics
    include = lmat = q = None
    if flume.consistent:
        # one neighbour set for the gradient and the Laplacian: fluid, wet walls and
        # their dummies (a dry wall's p = 0 is no extrapolation of the fluid's); the
        # Laplacian's correction q_i (cs.laplacian_correction), from the predict
        # stage's pass, or else from reg.lmat in the assembly's pass (the same bits)
        include = ~reg.dry
        q = reg.lap_q
        lmat = reg.lmat if q is None else None
    grad, gap = flume._wall_flow(nb, reg)
    a, rhs = assemble(
        nb, flume.vol, pa.link, pa.kind, flume.unknown, reg.dirichlet, ph.eta2, source,
        offset, accel, ph.density, ph.h, (flume._u_n, flume._w_n),
        (flume.normal_x, flume.normal_z), dt, reg.depth, flume.surface_offset(), include,
        q=q, velocity_gradient=grad, wall_gap=gap, lmat=lmat, walls=reg.walls, edge=reg.edge,
    )  # fmt: skip
    clock.lap("ppe_assembly")
    p_act, info = flume.solver.solve(
        a,
        rhs,
        pa.p[flume.active],
        dinv=assembled_diagonal_inverse(a),
        positions=_positions(flume),
    )
    clock.lap("ppe_solve")
    p = flume.everywhere(reg, p_act)
    pa.p = p
    return p, p + offset, info


def _positions(flume):
    """The unknowns' (x, z) for a solve that smooths in tiles, else None (not gathered)."""
    if flume.solver.smoother_blocks != "tiles":
        return None
    pa = flume.particles
    return pa.x[flume.active], pa.z[flume.active]


def wall_flow(flume, nb, reg: Regions):
    """What the walls' Neumann rows stop (sph.wall_flow): with "wall", the flow
    through the wall line, each fluid neighbour's normal velocity at t^n carried to
    the line along its velocity gradient (corrected over the fluid: exact for a
    linear field) over its height above the line, the wall particles sitting dx/2
    behind it; returns that gradient (1/s) and dx/2 (m).  With "neighbour": (None,
    0), each neighbour's own normal velocity."""
    if reg.grad_u is None or flume.physics.wall_flow != "wall":
        return None, 0.0
    return reg.grad_u, 0.5 * flume.physics.dx


def surface_offset(flume):
    """How far beyond a free-surface particle the surface (p = 0) lies, m: dx/2, or
    (sph.surface_offset = "stretched") half its layer as its column stretches
    (:func:`~isphflume.geometry.stretched_half_layer`, the bed under each x
    from the upward-facing walls), kept within dx/4 .. dx."""
    ph, pa = flume.physics, flume.particles
    if ph.surface_offset != "stretched" or flume._bed_x.size == 0:
        return 0.5 * ph.dx
    bed = np.interp(pa.x, flume._bed_x, flume._bed_z)
    rest = np.maximum(flume._level - bed, ph.dx)  # the still-water depth there, m
    half = np.clip(stretched_half_layer(pa.z - bed, rest, ph.dx), 0.25 * ph.dx, ph.dx)
    if ph.shoreline:
        # a column of fewer than two particles at rest (the shoreline, and the beach
        # above it that a run-up wets) has no stretch to measure: dx/2 there (the
        # stretch of a rest depth below dx, taken as dx, put a still shoreline's p = 0
        # dx/4 above its particles, not dx/2)
        half = np.where(flume._level - bed < 2.0 * ph.dx, 0.5 * ph.dx, half)
    return half


__all__ = ["solve", "surface_offset", "wall_flow"]
