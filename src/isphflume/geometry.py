"""Particles on a dx lattice: fluid blocks, walls with their dummy layers (section 4).

Every particle sits at a lattice cell centre, (i + 1/2) dx, so the walls of a tank of
inner length L lie exactly at x = 0 and x = L and the bed at z = 0: the first row of wall
particles is dx/2 outside the fluid region and each fluid particle represents the cell
dx x dx around it.  Behind the wall row come ``layers`` rows of dummy particles; each is
linked to the wall particle nearest to it along the wall normal (at a corner, to the
corner wall particle), whose pressure and velocity it takes.
"""

from __future__ import annotations

import numpy as np

from .particles import DUMMY, FLUID, WALL, Particles


def _cells(length: float, dx: float, what: str) -> int:
    n = int(round(length / dx))
    if n < 1 or abs(n * dx - length) > 1e-6 * max(length, dx):
        raise ValueError(f"{what} = {length} m is not a whole number of dx = {dx} m")
    return n


def fluid_block(x0: float, x1: float, z0: float, z1: float, dx: float) -> tuple[np.ndarray, ...]:
    """Cell centres of the rectangle [x0, x1] x [z0, z1] (m); it must hold whole cells."""
    nx = int(round((x1 - x0) / dx))
    nz = int(round((z1 - z0) / dx))
    xs = x0 + (np.arange(nx) + 0.5) * dx
    zs = z0 + (np.arange(nz) + 0.5) * dx
    xx, zz = np.meshgrid(xs, zs)
    return xx.ravel(), zz.ravel()


def tank_walls(
    length: float, height: float, dx: float, layers: int = 3
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Left, right and bottom walls of an open tank with inner box [0, length] x [0, height].

    Returns (x, z, kind, link_local, i, j): positions, WALL/DUMMY kinds, the index (into
    these arrays) of each particle's wall particle, and the lattice indices i, j of each
    particle (cell centre ((i + 1/2) dx, (j + 1/2) dx)).
    """
    nl = _cells(length, dx, "tank length")
    nh = _cells(height, dx, "wall height")
    ii, jj = np.meshgrid(np.arange(-layers - 1, nl + layers + 1), np.arange(-layers - 1, nh))
    ii, jj = ii.ravel(), jj.ravel()
    solid = (ii < 0) | (ii >= nl) | (jj < 0)
    ii, jj = ii[solid], jj[solid]
    wall = (((ii == -1) | (ii == nl)) & (jj >= -1)) | ((jj == -1) & (ii >= -1) & (ii <= nl))
    kind = np.where(wall, WALL, DUMMY).astype(np.int8)
    # each dummy is linked to the wall particle at its index clamped onto the wall ring
    ci = np.clip(ii, -1, nl)
    cj = np.clip(jj, -1, nh - 1)
    lookup = {(a, b): k for k, (a, b) in enumerate(zip(ii.tolist(), jj.tolist(), strict=True))}
    link = np.array(
        [lookup[(a, b)] for a, b in zip(ci.tolist(), cj.tolist(), strict=True)], dtype=np.int64
    )
    assert np.all(kind[link] == WALL)
    x = (ii + 0.5) * dx
    z = (jj + 0.5) * dx
    return x, z, kind, link, ii, jj


def assemble_particles(
    fluid_x: np.ndarray,
    fluid_z: np.ndarray,
    wall_x: np.ndarray,
    wall_z: np.ndarray,
    wall_kind: np.ndarray,
    wall_link: np.ndarray,
    moving: np.ndarray | None = None,
) -> Particles:
    """Fluid first, then walls and dummies (so fluid indices are 0..n_fluid-1)."""
    nf = fluid_x.size
    nw = wall_x.size
    kind = np.concatenate([np.full(nf, FLUID, dtype=np.int8), wall_kind])
    link = np.concatenate([np.arange(nf), wall_link + nf])
    if moving is None:
        moving = np.zeros(nw, dtype=bool)
    moving = np.concatenate([np.zeros(nf, dtype=bool), moving])
    n = nf + nw
    return Particles(
        x=np.concatenate([fluid_x, wall_x]),
        z=np.concatenate([fluid_z, wall_z]),
        u=np.zeros(n),
        w=np.zeros(n),
        p=np.zeros(n),
        kind=kind,
        link=link,
        moving=moving,
    )


def hydrostatic_tank(length: float, height: float, depth: float, dx: float, layers: int = 3):
    """Still water of ``depth`` in a tank ``length`` x ``height`` (m)."""
    _cells(depth, dx, "water depth")
    fx, fz = fluid_block(0.0, length, 0.0, depth, dx)
    wx, wz, wk, wl, _, _ = tank_walls(length, height, dx, layers)
    return assemble_particles(fx, fz, wx, wz, wk, wl)


def dambreak_tank(
    length: float,
    height: float,
    column_width: float,
    column_height: float,
    downstream_depth: float,
    dx: float,
    layers: int = 3,
):
    """A column column_width x column_height against the left wall, and optionally a wet
    bed of ``downstream_depth`` (m) over the rest of the tank."""
    _cells(column_width, dx, "dambreak.column_width")
    _cells(column_height, dx, "dambreak.column_height")
    fx, fz = fluid_block(0.0, column_width, 0.0, column_height, dx)
    if downstream_depth > 0:
        nd = int(round(downstream_depth / dx))
        bx, bz = fluid_block(column_width, length, 0.0, nd * dx, dx)
        fx, fz = np.concatenate([fx, bx]), np.concatenate([fz, bz])
    wx, wz, wk, wl, _, _ = tank_walls(length, height, dx, layers)
    return assemble_particles(fx, fz, wx, wz, wk, wl)


def solitary_flume(
    depth: float, length: float, height: float, dx: float, layers: int = 3
) -> Particles:
    """The paper's channel (section 6, fig. 4): still water of ``depth`` over a flat bed,
    ``length`` long, walls ``height`` tall (m).  The left wall above the bed (its wall
    column and the dummies behind it) is the piston paddle: those particles are flagged
    ``moving``; the bed, its dummies and the far wall are fixed."""
    _cells(depth, dx, "flume.depth")
    nl = int(round(length / dx))
    nh = int(round(height / dx))
    fx, fz = fluid_block(0.0, nl * dx, 0.0, depth, dx)
    wx, wz, wk, wl, ii, jj = tank_walls(nl * dx, nh * dx, dx, layers)
    moving = (ii <= -1) & (jj >= 0)
    return assemble_particles(fx, fz, wx, wz, wk, wl, moving)
