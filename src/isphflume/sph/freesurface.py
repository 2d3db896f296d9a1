"""Free-surface detection: the paper leaves it open; we use div r plus a scan.

1. Candidates (Lee et al. 2008; Lind et al. 2012): the divergence of position,
   div r_i = - sum_j V_j r_ij . grad_i W_ij, is about 2 inside the fluid in 2-D and falls
   towards 1 at a free surface.  A fluid particle with div r < ``threshold`` is a
   candidate.  Walls and dummies count as filling the support, so a particle against a
   wall is not a candidate merely for missing fluid on the wall side.
2. Scan (a simplified form of Marrone et al. 2010): a candidate is a free-surface
   particle only if the cone of half-angle 45 degrees around its outward normal
   n_i = -grad C_i / |grad C_i| (grad C_i = sum_j V_j grad_i W_ij) holds no fluid
   particle within the support.  This catches the particle in the corner between the
   surface and a wall (its div r is near 1.5, since the wall fills half of what the air
   leaves empty) and keeps a disordered interior particle with a low div r interior.
3. Direct (Marrone et al. 2010 flag their lowest values without a scan too): div r below
   ``direct`` (1.5 by default: half-way to the 1 of a flat surface) is free surface
   whatever the cone holds.  On a rough surface the cone of a particle just under a
   crest holds that crest: measured, such particles (div r 1.2-1.7) were kept interior,
   formed a pocket with no Dirichlet particle, and its pressure flipped sign and grew
   step by step until dt collapsed.

Free-surface particles get the Dirichlet condition p = 0 in the PPE.  With ``scan``
off, the rule is the plain div r < threshold.  ``tests/test_hydrostatic.py`` proves the
criterion on the still-water tank: exactly the top layer of fluid is flagged.
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from .surface import concentration_gradient

COS_CONE = np.sqrt(0.5)  # cos 45 degrees


@njit(cache=True, parallel=True)
def _scan(ptr, idx, xij, zij, gcx, gcz, blocks, candidate, cos_cone):
    n = ptr.size - 1
    out = np.zeros(n, dtype=np.bool_)
    for i in prange(n):
        if not candidate[i]:
            continue
        cx = gcx[i]
        cz = gcz[i]
        g = np.sqrt(cx * cx + cz * cz)
        if g == 0.0:
            continue  # a full, symmetric support: interior
        nx = -cx / g
        nz = -cz / g
        free = True
        for k in range(ptr[i], ptr[i + 1]):
            if not blocks[idx[k]]:
                continue
            # r_j - r_i = -r_ij: inside the cone when its projection on n is large
            proj = -(xij[k] * nx + zij[k] * nz)
            if proj > cos_cone * np.sqrt(xij[k] * xij[k] + zij[k] * zij[k]):
                free = False
                break
        out[i] = free
    return out


def free_surface(
    div_r: np.ndarray,
    fluid: np.ndarray,
    threshold: float = 1.75,
    nb=None,
    vol: np.ndarray | None = None,
    scan: bool = True,
    grad_c: tuple[np.ndarray, np.ndarray] | None = None,
    direct: float = 0.0,
    shore: np.ndarray | None = None,
    wet: np.ndarray | None = None,
) -> np.ndarray:
    """Boolean flags of free-surface fluid particles (see the module docstring).

    ``direct``: a fluid particle with div r below it is free surface whatever the scan
    says (0: the scan alone decides among the candidates).

    ``grad_c``: grad C from :func:`.surface.concentration_gradient`, if the caller has
    it already (the step computes it once for this and for shifting).

    ``shore`` (with ``wet``, the wet walls; sph.shoreline): fluid particles on a bed,
    candidates whatever their div r, scanned with the wet walls blocking the cone as the
    fluid does.  On a bed the wall fills half the support, and the tip of a run-up tongue
    (fluid behind it, the bed below, air ahead and above) has the div r of an interior
    particle: measured 1.83 in the run-up case, where, interior, its row had no p = 0
    within reach and a stretching tongue's suction (-5 kPa) pulled it to 1.5 m/s.  The
    cone around its normal, up and ahead, holds neither fluid nor wall; the cone of a
    particle on the bed under deeper water holds the one or the other whichever way
    its normal points.
    """
    candidate = (div_r < threshold) & fluid
    if not scan:
        return candidate
    if grad_c is None:
        grad_c = concentration_gradient(nb.ptr, nb.idx, nb.xij, nb.zij, nb.fij, vol, candidate)
    out = _scan(nb.ptr, nb.idx, nb.xij, nb.zij, grad_c[0], grad_c[1], fluid, candidate, COS_CONE)
    if shore is not None:
        beds = shore & ~candidate
        out |= _scan(
            nb.ptr, nb.idx, nb.xij, nb.zij, grad_c[0], grad_c[1], fluid | wet, beds, COS_CONE
        )
    return out | ((div_r < direct) & fluid)
