"""The fluid's energy and volume budget: is a wave decaying, growing, or being fed?

Per unit width of the 2-D flume (J/m and m^2), for fluid particles of area V = dx^2 and
mass m = rho V:

- kinetic energy   E_k = sum_i m u_i^2 / 2
- potential energy E_p = sum_i m g z_i, reported from the start's value (E_p - E_p(0))
- total            E = E_k + E_p - E_p(0); with the paddle's work W (the work its
                   pressure did on the fluid, :attr:`isphflume.model.Flume.paddle_work`)
                   E - W is what the scheme dissipated (< 0) or created (> 0)
- volume           sum_i V_i with V_i = dx^2 sum_0 / sum_j V_j W_ij on particles with a full
                   kernel support (no free-surface neighbour), sum_0 the kernel sum of a
                   full lattice (:func:`isphflume.sph.kernel.lattice_sum`), and dx^2 on the
                   surface band, where the kernel sum measures the missing air, not density.
                   A projection that compresses the bulk shows here as a volume loss.
"""

from __future__ import annotations

import numpy as np

from ..sph import operators as op
from ..sph import surface as sf
from ..sph.kernel import alpha_d, lattice_sum
from ..sph.neighbours import find_neighbours


def budget(flume) -> dict[str, float]:
    """Kinetic, potential (absolute) and volume of the fluid now: see the module doc."""
    pa, ph = flume.particles, flume.physics
    f = flume.fluid
    mass = ph.density * ph.dx**2
    kinetic = 0.5 * mass * float(np.sum(pa.u[f] ** 2 + pa.w[f] ** 2))
    potential = mass * ph.gravity * float(np.sum(pa.z[f]))
    volume = float(f.sum()) * ph.dx**2
    surface = pa.free_surface
    if flume.steps > 0 and f.any():  # at t = 0 the fluid is the lattice: n dx^2
        nb = find_neighbours(pa.x, pa.z, flume.active, ph.h)
        csum = op.kernel_sum(
            nb.ptr, nb.idx, nb.xij, nb.zij, nb.h, flume.vol, flume.active, alpha_d(ph.h)
        )
        full = f & ~surface & (sf.fluid_neighbour_count(nb.ptr, nb.idx, surface) == 0)
        rest = lattice_sum(ph.h / ph.dx)
        ratio = np.where(full, rest / np.where(full, csum, 1.0), 1.0)
        volume = float(np.sum(ratio[f])) * ph.dx**2
    return {"kinetic": kinetic, "potential": potential, "volume": volume}


def budget_summary(samples: dict[str, list]) -> dict[str, object]:
    """The budget's history from a run's samples, for ``summary.json``.

    Times (s); kinetic, potential (from its first value), total E and the paddle's work
    W (J/m); the scheme's balance E - W (J/m: < 0 dissipated, > 0 created) and the volume
    (m^2) with its change from the first sample in percent.
    """
    t = np.asarray(samples.get("t", []), dtype=float)
    if t.size == 0 or len(samples.get("kinetic", [])) != t.size:
        return {}
    ek = np.asarray(samples["kinetic"], dtype=float)
    ep = np.asarray(samples["potential"], dtype=float)
    ep = ep - ep[0]
    work = np.asarray(samples["paddle_work"], dtype=float)
    vol = np.asarray(samples["volume"], dtype=float)
    total = ek + ep
    return {
        "t": t.tolist(),
        "kinetic": ek.tolist(),
        "potential": ep.tolist(),
        "total": total.tolist(),
        "paddle_work": work.tolist(),
        "balance": (total - work).tolist(),
        "volume": vol.tolist(),
        "volume_change_percent": float(100.0 * (vol[-1] / vol[0] - 1.0)),
        "final_balance_over_work": float((total[-1] - work[-1]) / work[-1])
        if abs(work[-1]) > 0
        else None,
        # a flume whose energy was there at the start (a wave placed in it): E's change
        # over the kinetic energy it started with (E counts the potential from its start)
        "final_change_over_initial_kinetic": float((total[-1] - total[0]) / total[0])
        if abs(total[0]) > 0
        else None,
        # E_p at the first sample (J/m, from z = 0): the scale below which an energy
        # change is round-off (diagnostics.health)
        "potential_start": float(samples["potential"][0]),
    }


__all__ = ["budget", "budget_summary"]
