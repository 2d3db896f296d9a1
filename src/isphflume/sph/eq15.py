"""Eq. 15's pressure gradient with the treatments of the eq15 preset (sph.scheme = eq15,
and the gradient of the paper's preset): the consistent step does without them
(:mod:`.consistent`)."""

from __future__ import annotations

import numpy as np

from . import operators as op
from . import surface as sf


def eq15_gradient(ph, nb, vol, fluid, z, reg, p, pd):
    """grad p by eq. 15 (or its difference form) with the treatments the paper's form
    needs (sph.gradient = symmetric | difference), Pa/m:

    - each particle's sum measured from its surface's pressure (the Shepard average over
      its surface neighbours), so that moving p = 0 from the surface particles to the
      surface moves where p is zero, not the force;
    - the own-pressure term (eq. 15's repulsion, 2 p_i grad C_i) capped at
      sph.repulsion_cap rho g dx: uncapped, a deep particle's hydrostatic pressure made the
      square lattice shear along its diagonals out of a still tank's bottom corners;
    - a wall never pulls: it counts as at least its surface's pressure;
    - sph.surface_pressure_gradient = mirrored: on free-surface particles the normal part
      doubled (the missing half support mirrored with p antisymmetric about the surface);
    - sph.hydrostatic_correction: on fluid with a full support, the lattice error on the
      hydrostatic part of p replaced by its exact gradient.

    ``ph`` is the flume's :class:`~isphflume.physics.Physics`, ``reg`` its step's
    :class:`~isphflume.regions.Regions`; p and pd as in :func:`.operators.pressure_gradient`.
    """
    rho = ph.density
    p_ref = np.zeros(p.size)
    if ph.free_surface_pressure == "extrapolated":
        p_ref, _, has = sf.shepard_average(
            nb.ptr, nb.idx, nb.xij, nb.zij, nb.h, p, p, reg.top, fluid
        )
        p_ref[~has] = 0.0
    floor_ref = p_ref.copy()
    if ph.repulsion_cap > 0:
        cap = ph.repulsion_cap * rho * ph.gravity * ph.dx
        p_ref = np.where(fluid, np.maximum(p_ref, p - cap), p_ref)

    def gradient(symmetric: bool, mask):
        return op.pressure_gradient_gauged(
            nb.ptr, nb.idx, nb.xij, nb.zij, nb.fij, vol, p, pd, symmetric, mask,
            p_ref, ~fluid, floor_ref,
        )  # fmt: skip

    gx, gz = gradient(ph.gradient == "symmetric", fluid)
    if ph.surface_pressure_gradient == "mirrored":
        top = reg.top
        if ph.free_surface_pressure != "particle":
            # p_i is not 0 there: the difference form, which no constant shifts
            hx, hz = gradient(False, top)
            gx, gz = np.where(top, hx, gx), np.where(top, hz, gz)
        g_n = gx * reg.n_x + gz * reg.n_z
        gx = gx + g_n * reg.n_x
        gz = gz + g_n * reg.n_z
    if ph.hydrostatic_correction:
        # eq. 15's difference form of z is -M e_z, so that of rho g (z0 - z) is rho g M
        deep = fluid & ~reg.surface & ~reg.near
        zx, zz = op.gradient_difference(nb.ptr, nb.idx, nb.xij, nb.zij, nb.fij, vol, z, deep)
        gx = np.where(deep, gx + rho * ph.gravity * zx, gx)
        gz = np.where(deep, gz - rho * ph.gravity * (1.0 - zz), gz)
    return gx, gz


__all__ = ["eq15_gradient"]
