"""What a splash feels and how it moves (sph.splash).

A splash is a fluid particle with fewer than :data:`~isphflume.regions.SPLASH_NEIGHBOURS`
fluid neighbours: a drop, or the tip of a jet.  Its pressure gradient over those
neighbours is left out (:meth:`isphflume.model.Flume.pressure_gradient`): their
pressures, read across a support the drop mostly lacks, shot drops out of the dam-break
tank.  With nothing else, a jet running along a bed has no pressure under it at all,
and gravity takes it into the bed, where only the box clamp stops it (the dry dam break
at dx = 0.02 m on the consistent step, the splashes unshifted but feeling no pressure:
436 box clamps in 0.6 s).

With sph.splash = "walls" (the consistent scheme's default):

- a splash feels its wet wall and dummy neighbours' pressure: the consistent gradient
  (kernel-gradient corrected, :func:`.sph.consistent.corrected_gradient`) over those
  neighbours alone, with its own p (0: a splash is a surface particle).  The walls'
  pressure is the Neumann rows' extrapolation of the fluid's (:mod:`.sph.ppe`), which
  for a film resting on a bed is rho g times its height above the wall particles:
  the corrected gradient of that linear field is exact on a one-sided support, so the
  film is held in hydrostatic balance on the bed instead of falling into it.  Where
  the walls' correction matrix is no true inverse (too few wall neighbours, or in a
  line), the splash keeps no pressure, as before;
- a splash is not shifted (:func:`isphflume.shifting.apply_shift`): a drop of fewer than six
  fluid neighbours has no concentration field whose disorder the Fickian shift could
  smooth, and the velocity the shift carries with it, u + dr . grad u over the drop's
  few neighbours, fed back on the dam break's tip (with the walls' pressure but the
  shift kept, the dry dam break at dx = 0.01 m ran a particle at 32.7 m/s).

"free" is the last stops' rule (the paper and eq15 presets): no pressure, shifted.  The
exact projection's phi does not act on a splash under either rule (its row of
:mod:`.sph.exact_pairs` is 0); a further projection pass (sph.projection_passes > 1,
the approximate projection) takes phi's gradient through the same walls.  The shift's
wall hold (corrections.shift_wall_hold) still counts a hold on a splash whose shift is
then left out.  Units: SI (Pa/m).
"""

from __future__ import annotations

import numpy as np

from .particles import FLUID
from .regions import Regions
from .sph import consistent as cs


def wall_gradient(flume, nb, reg: Regions, p: np.ndarray, pd: np.ndarray):
    """(gx, gz, ok): the consistent gradient of p over each splash's wet wall and dummy
    neighbours (``pd``: the pressure a neighbour carries), Pa/m, and where it is taken
    (a splash whose correction matrix over those neighbours is a true inverse)."""
    walls = (flume.particles.kind != FLUID) & ~reg.dry
    pairs = (nb.ptr, nb.idx, nb.xij, nb.zij, nb.fij, flume.vol)
    lmat = cs.correction_matrix(*pairs, reg.splash, walls, cs.DET_MIN)
    gx, gz = cs.corrected_gradient(*pairs, p, pd, reg.splash, walls, *lmat)
    return gx, gz, reg.splash & lmat[3]


def unshifted(flume, reg: Regions, sx: np.ndarray, sz: np.ndarray):
    """The shift (m) with the splashes' left out under sph.splash = "walls"."""
    if flume.physics.splash != "walls" or not reg.splash.any():
        return sx, sz
    return np.where(reg.splash, 0.0, sx), np.where(reg.splash, 0.0, sz)


__all__ = ["unshifted", "wall_gradient"]
