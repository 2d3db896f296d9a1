"""Stage 2 of the step: the particles' classification, once a step, into :class:`Regions`.

The free surface (div r and the cone scan, :func:`~isphflume.sph.freesurface.free_surface`),
splashes, dry walls, the surface's outward normal, the band within a support of the
surface, the shoreline, and the PPE's surface rows: p = 0 dx/2 beyond a surface particle,
extrapolated from the fluid below (sph.free_surface_pressure = "extrapolated"), or the
paper's p = 0 on the particle.  :func:`classify` is the body of
:meth:`isphflume.model.Flume.classify`, over that flume's particles and settings; the
later stages add to its :class:`Regions`.  Units: SI (m; grad C in 1/m).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .particles import FLUID, WALL
from .sph import surface as sf
from .sph import walls as wl
from .sph.freesurface import free_surface
from .sph.kernel import alpha_d

#: a fluid particle with fewer fluid neighbours than this is a splash: p = 0, no pressure
#: from the fluid (isphflume.splashes: its walls', and no shift)
SPLASH_NEIGHBOURS = 6
#: a wall particle is wet when a fluid neighbour lies no lower than this many dx below it
WET_BELOW = 0.5
#: a surface particle whose interior fluid lies less than this many dx below it keeps p = 0
EXTRAPOLATION_MIN = 0.25


@dataclass
class Regions:
    """One step's classification of the particles (boolean flags per particle).

    surface   p = 0 or an extrapolated surface row: free-surface fluid, splashes, dry walls
    top       free-surface fluid (splashes included)
    splash    fluid with fewer than SPLASH_NEIGHBOURS fluid neighbours
    dry       wall particles with no fluid level with or above them, and their dummies
    near      fluid, not surface, with a surface particle in its support (a truncated one)
    n_x, n_z  the outward unit normal on free-surface fluid (0 elsewhere)
    dirichlet rows of the PPE with p = 0; depth: ell > 0 on the extrapolated rows (m)
    walls     the extrapolated rows whose interior includes the wet walls (the shoreline)
    shore     fluid with the bed (an upward-facing wall) within its support
    edge      the shore's extrapolated surface rows (out of the walls' no-penetration term)
    grad_c    grad C over every neighbour (1/m), for the surface scan and shifting
    lmat      the consistent gradient's correction matrices (fluid, wet walls and their
              dummies), set by the predict stage (its pass over the pairs)
    lap_q     the consistent Laplacian's first-order correction q_i over the same set
              with lmat (1/m; consistent.laplacian_correction), set by the predict stage
              for the solve stage's matrix
    lfluid    the same over the fluid alone (the corrected divergence, and the velocity
              gradient the walls' rows extrapolate with), set by the predict stage
    grad_u    (du/dx, du/dz, dw/dx, dw/dz) of u^n over the fluid with lfluid (1/s), set by
              the predict stage when the walls' rows or the step-end divergence read it
    by_walls  fluid with a wall particle among its neighbours, set by the predict stage:
              the only particles the shift's wall trim and the wall guard can move
    """

    surface: np.ndarray
    top: np.ndarray
    splash: np.ndarray
    dry: np.ndarray
    near: np.ndarray
    n_x: np.ndarray
    n_z: np.ndarray
    has_normal: np.ndarray
    dirichlet: np.ndarray
    depth: np.ndarray
    grad_c: tuple
    lmat: tuple | None = None
    lap_q: tuple | None = None
    lfluid: tuple | None = None
    grad_u: tuple | None = None
    walls: np.ndarray | None = None
    shore: np.ndarray | None = None
    edge: np.ndarray | None = None
    by_walls: np.ndarray | None = None


def classify(flume, nb) -> Regions:
    """Free surface, splashes, dry walls, normals and the near-surface band of
    ``flume``'s particles over the pairs ``nb``, once a step (:class:`Regions`)."""
    pa, ph = flume.particles, flume.physics
    fluid = flume.fluid
    # a wall particle with no fluid level with or above it is dry: p = 0
    wet = wl.wet_walls(nb.ptr, nb.idx, nb.zij, pa.kind, WALL, FLUID, WET_BELOW * ph.dx)
    dry = (pa.kind == WALL) & ~wet
    wet &= pa.kind == WALL
    # div r, grad C (for the surface scan and for shifting) and the fluid neighbours
    # in one pass over the pairs; with sph.free_surface_walls = "wet" a dry wall (the
    # air's side of the wall) fills no support: the particle where the surface meets
    # a wall keeps the div r of a surface corner however close it comes to the wall
    if ph.free_surface_walls == "wet":
        fills = ~dry
        fills[flume.dummy] = ~dry[flume.dummy_wall]  # a dry wall's dummies with it
    else:
        fills = np.ones(pa.n, dtype=bool)
    pa.div_r, gcx, gcz, n_fluid = sf.support_sums(
        nb.ptr, nb.idx, nb.xij, nb.zij, nb.fij, flume.vol, flume.active, fluid, fills
    )
    grad_c = (gcx, gcz)
    on_bed = None
    if ph.shoreline:
        # fluid on a bed (an upward-facing wet wall within its support): scanned
        # whatever its div r (freesurface.free_surface)
        bed = wet & (flume.normal_z > 0.5)
        on_bed = fluid & (sf.fluid_neighbour_count(nb.ptr, nb.idx, bed) > 0)
    surface = free_surface(
        pa.div_r, fluid, ph.free_surface_threshold, nb, flume.vol,
        ph.free_surface_scan, grad_c, ph.free_surface_direct, on_bed, wet,
    )  # fmt: skip
    # a splash is a drop in the air: a particle on a wet wall (the shoreline's wedge,
    # one particle deep) is carried by the wall's pressure, so its wet wall neighbours
    # count with its fluid ones (sph.shoreline; without, the wedge fell freely onto
    # the beach: 1.3 m/s within 1 s at dx = 0.02 on a 0.15 slope)
    carried = sf.fluid_neighbour_count(nb.ptr, nb.idx, fluid | wet) if ph.shoreline else n_fluid
    splash = fluid & (carried < SPLASH_NEIGHBOURS)
    surface |= splash
    surface |= dry
    pa.free_surface = surface
    top = fluid & surface
    dry[flume.dummy] = dry[flume.dummy_wall]
    # the surface's outward normal n = -grad C/|grad C| on free-surface fluid, from the
    # fluid and the wet boundary only: a dry wall above the water line (and its
    # dummies) would tilt n away from the wall at a corner
    gcx, gcz = sf.concentration_gradient_over(
        nb.ptr, nb.idx, nb.xij, nb.zij, nb.fij, flume.vol, top, ~dry
    )
    gnorm = np.hypot(gcx, gcz)
    has_normal = top & (gnorm > 0.0)
    safe = np.where(has_normal, gnorm, 1.0)
    n_x = np.where(has_normal, -gcx / safe, 0.0)
    n_z = np.where(has_normal, -gcz / safe, 0.0)
    # the shoreline: fluid with the bed (an upward-facing wall) within its support
    shore = np.zeros(pa.n, dtype=bool)
    if ph.shoreline:
        bed = (pa.kind == WALL) & (flume.normal_z > 0.5)
        shore = fluid & (sf.fluid_neighbour_count(nb.ptr, nb.idx, bed) > 0)
        # there the kernel sum is cut by the bed and by the water's end, and grad C's
        # normal leans (by up to 0.4 over still water): there the normal is the
        # surface particles' line's
        if (shore & has_normal).any():
            n_x, n_z = sf.surface_line_normal(
                nb.ptr, nb.idx, nb.wij, alpha_d(ph.h), pa.x, pa.z, n_x, n_z, top,
                shore & has_normal,
            )  # fmt: skip
    near = fluid & ~surface & (sf.fluid_neighbour_count(nb.ptr, nb.idx, surface) > 0)
    dirichlet = surface  # rows with a known pressure: 0
    depth = np.zeros(pa.n)
    from_walls = np.zeros(pa.n, dtype=bool)
    if ph.free_surface_pressure == "extrapolated":
        # p = 0 on the surface itself, dx/2 beyond a surface particle's centre along n,
        # not on the centre (the paper's, which puts every pressure rho g dx/2 low):
        # the particle's p is an unknown of the PPE, extrapolated linearly from the
        # interior fluid below it to 0 on the surface (sph.ppe). A splash, or a surface
        # particle with no interior fluid below it, keeps p = 0
        held = top & ~splash
        ell = sf.surface_depth(
            nb.ptr, nb.idx, nb.xij, nb.zij, nb.h, pa.x, pa.z, n_x, n_z, fluid & ~surface,
            held,
        )  # fmt: skip
        extrapolated = held & (ell > EXTRAPOLATION_MIN * ph.dx)
        if ph.shoreline:
            # where no interior fluid lies below (the wedge at the shoreline), the
            # wet walls below carry it: extrapolate from them and the interior fluid
            # (their Neumann rows extrapolate theirs from it), not p = 0 on its centre
            wedge = held & ~extrapolated
            ell_w = sf.surface_depth(
                nb.ptr, nb.idx, nb.xij, nb.zij, nb.h, pa.x, pa.z, n_x, n_z,
                (fluid & ~surface) | wet, wedge,
            )  # fmt: skip
            from_walls = wedge & (ell_w > EXTRAPOLATION_MIN * ph.dx)
            ell = np.where(from_walls, ell_w, ell)
            extrapolated |= from_walls
        depth = np.where(extrapolated, ell, 0.0)
        dirichlet = surface & ~extrapolated
    return Regions(
        surface, top, splash, dry, near, n_x, n_z, has_normal, dirichlet, depth, grad_c,
        walls=from_walls, shore=shore, edge=shore & (depth > 0),
    )  # fmt: skip


__all__ = ["Regions", "classify", "SPLASH_NEIGHBOURS", "WET_BELOW", "EXTRAPOLATION_MIN"]
