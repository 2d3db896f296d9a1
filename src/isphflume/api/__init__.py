"""The Python API: run a case, open a run folder, read what the flume measured.

Everything here is re-exported by the package, so a notebook needs one import::

    import isphflume as isf

    run = isf.run("solitary", out="runs/sol", set={"time.end": 3.0})
    run.summary["measured"]["celerity"]          # m/s
    run.gauges.eta.sel(gauge=4.0).plot()          # eta(t) at the gauge x = 4 m (xarray)
    run.gauges.eta_theory.sel(gauge=4.0).plot()   # the target wave there
    run.surface(3.0)                              # eta(x) at the snapshot nearest t = 3 s
    run.particles(3.0)                            # x, z, u, w, p, ... of every particle
    again = isf.load("runs/sol")                  # the same run, from its folder
    wave = isf.theory.solitary(depth=0.2, epsilon=0.3)   # C, stroke, eta(x, t), ...

A :class:`Run` reads its folder's files (``case.toml``, ``summary.json``, ``gauges.csv``,
``particles.pvd`` and its ``.vtu`` snapshots, ``figures/``); it holds no solver state, so
:func:`load` gives the same object for a run made by the command line, a sweep or
:func:`run`.  Units are SI throughout: m, s, m/s, Pa, kg/m^3; energies per unit width
(J/m); eta is the free-surface elevation above still water (m).
"""

from __future__ import annotations

# one idea a module: a case and its overrides, the target wave, a run, a sweep
from .cases import make_case
from .runs import Run, RunFailed, RunFolderMissing, load, run
from .sweeps import Sweep, sweep
from .theory import SolitaryTheory, solitary_theory

# in the order docs/api.md shows them (its members_order: __all__): the order they had
# when the API was one module
__all__ = [
    "RunFailed",
    "RunFolderMissing",
    "make_case",
    "SolitaryTheory",
    "solitary_theory",
    "Run",
    "load",
    "run",
    "Sweep",
    "sweep",
]
