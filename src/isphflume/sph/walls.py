"""The fluid by the walls: which wall particles are wet, and the guards that keep fluid
particles on the fluid side of the wall line.

A wall particle with no fluid level with or above it is dry (:func:`wet_walls`): it
gets p = 0 instead of a Neumann row.  The wall line lies dx/2 inside each wall particle;
a fluid particle's wall is its nearest wall particle among its neighbours, whose unit
normal (into the fluid) gives the line.  :func:`keep_off_walls` puts back a fluid
particle that came nearer than a gap to that line, and :func:`shift_off_walls` trims a
shift of its part that would carry it there (and may hold a particle already there).
Pair geometry as in :mod:`.operators`.  Units: SI (m, m/s).
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange


@njit(cache=True, parallel=True)
def wet_walls(ptr, idx, zij, kind, wall_kind, fluid_kind, below):
    """True for a wall particle with a fluid neighbour level with or above it.

    A fluid neighbour j counts when z_j >= z_i - ``below`` (m): a side-wall particle
    above the local water level has fluid only below it and is dry, so it gets p = 0
    instead of a Neumann row whose hydrostatic extrapolation would be negative (suction).
    """
    n = ptr.size - 1
    out = np.zeros(n, dtype=np.bool_)
    for i in prange(n):
        if kind[i] != wall_kind:
            continue
        for k in range(ptr[i], ptr[i + 1]):
            if kind[idx[k]] == fluid_kind and -zij[k] >= -below:
                out[i] = True
                break
    return out


@njit(cache=True, inline="always")
def _nearest_wall(ptr, idx, x, z, kind, wall_kind, i):
    """The wall particle among i's neighbours nearest to i (-1: none)."""
    best = -1
    best_r2 = 1e300
    for k in range(ptr[i], ptr[i + 1]):
        j = idx[k]
        if kind[j] != wall_kind:
            continue
        r2 = (x[i] - x[j]) ** 2 + (z[i] - z[j]) ** 2
        if r2 < best_r2:
            best_r2 = r2
            best = j
    return best


@njit(cache=True, parallel=True)
def keep_off_walls(ptr, idx, x, z, u, w, nx, nz, kind, wall_kind, fluid, gap, counted=0.0):
    """A safeguard, not physics: a fluid particle nearer than ``gap`` (m) to the wall line
    of its nearest wall particle is put back at ``gap`` along that wall's normal, and its
    velocity into the wall is removed.  Returns how many particles it moved by more than
    ``counted`` (m).

    The wall line lies dx/2 inside each wall particle, so ``gap`` = dx/2 keeps fluid
    particles on the fluid side of the boundary.  Uses the neighbour lists of r^n, so
    it is approximate for particles that moved far in the step (they are rare).
    """
    n = ptr.size - 1
    moved = np.zeros(n, dtype=np.int64)  # only fluid i is written: the walls stay put
    for i in prange(n):
        if not fluid[i]:
            continue
        best = _nearest_wall(ptr, idx, x, z, kind, wall_kind, i)
        if best < 0:
            continue
        d = nx[best] * (x[i] - x[best]) + nz[best] * (z[i] - z[best])
        if d < gap:
            x[i] += (gap - d) * nx[best]
            z[i] += (gap - d) * nz[best]
            vn = u[i] * nx[best] + w[i] * nz[best]
            if vn < 0.0:
                u[i] -= vn * nx[best]
                w[i] -= vn * nz[best]
            if gap - d > counted:
                moved[i] = 1
    return moved.sum()


@njit(cache=True, parallel=True)
def shift_off_walls(ptr, idx, x, z, sx, sz, nx, nz, kind, wall_kind, fluid, gap,
                    hold, cap, hold_min):  # fmt: skip
    """The shift (sx, sz) less its part into the wall for a fluid particle that it would
    carry nearer than ``gap`` (m) to the line of its nearest wall particle (the wall
    guard's line: :func:`keep_off_walls`).

    With ``hold`` (per particle, a fraction; empty: none), a particle already nearer
    than ``gap`` by more than ``hold_min`` (m) to a wall whose normal is a lattice axis
    is moved back towards it along the wall's normal by ``hold`` of its shortfall, at
    most ``cap`` (m), unless its own shift's normal part moves it further.  Returns the
    shift, how many it trimmed and how many it moved back by more than ``hold_min``
    beyond what the trim alone leaves."""
    n = ptr.size - 1
    ox = sx.copy()
    oz = sz.copy()
    trimmed = np.zeros(n, dtype=np.int64)
    held = np.zeros(n, dtype=np.int64)
    holding = hold.size > 0
    for i in prange(n):
        if not fluid[i] or (not holding and sx[i] == 0.0 and sz[i] == 0.0):
            continue
        best = _nearest_wall(ptr, idx, x, z, kind, wall_kind, i)
        if best < 0:
            continue
        sn = sx[i] * nx[best] + sz[i] * nz[best]
        d = nx[best] * (x[i] - x[best]) + nz[best] * (z[i] - z[best])
        # the hold's lattice exists only along a wall that runs along it (a vertical
        # wall, a level bed): on a beach the lattice's rows cut the bed line anywhere
        aligned = abs(nx[best]) > 1.0 - 1e-9 or abs(nz[best]) > 1.0 - 1e-9
        if holding and aligned and gap - d > hold_min:
            back = min(hold[i] * (gap - d), cap)
            if sn < back:
                ox[i] = sx[i] + (back - sn) * nx[best]
                oz[i] = sz[i] + (back - sn) * nz[best]
                if back - max(sn, 0.0) > hold_min:  # beyond what the trim leaves
                    held[i] = 1
            continue
        if sn >= 0.0:
            continue
        if d + sn < gap:
            ox[i] = sx[i] - sn * nx[best]
            oz[i] = sz[i] - sn * nz[best]
            trimmed[i] = 1
    return ox, oz, trimmed.sum(), held.sum()
