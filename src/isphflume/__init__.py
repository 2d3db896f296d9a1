"""isphflume: a numerical wave flume on Incompressible SPH (Farhadi 2016).

The Python API (:mod:`isphflume.api`), loaded on first use so that ``import isphflume``
and the command line stay quick::

    import isphflume as isf

    run = isf.run("solitary", set={"time.end": 3.0})   # -> isf.Run
    run.gauges                                         # xarray.Dataset, eta(gauge, time)
    isf.load("runs/solitary")                          # a run folder -> isf.Run
    isf.theory.solitary(depth=0.2, epsilon=0.3)        # the target wave and its paddle
    isf.sweep("solitary", vary={"wave.epsilon": [0.2, 0.3]})
"""

from __future__ import annotations

import os as _os
from typing import TYPE_CHECKING, Any

# pyamg's set-up and the coarsest level's dense solve call BLAS, and OpenBLAS's own
# threads (by default one per core) sum in another order than one thread does: a run's
# numbers depended on the BLAS thread count, so a sweep's run (dask pins its workers'
# BLAS to one thread) and a direct run of the same case parted from t = 0.25 s (eps =
# 0.6, h = 0.3 m, dx = 0.01). One BLAS thread unless the environment says otherwise
# (numba's threads are NUMBA_NUM_THREADS); effective where numpy is imported after this
for _var in ("OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    _os.environ.setdefault(_var, "1")

# freed memory stays in the process for the next step (isphflume.memory: a page fault on
# memory new to the process cost a 160 000-particle step 8 % on two threads)
from isphflume.memory import keep_freed_memory as _keep_freed_memory  # noqa: E402

_keep_freed_memory()

__version__ = "0.1.0"

__all__ = [
    "Case",
    "CaseError",
    "Run",
    "RunFailed",
    "Sweep",
    "__version__",
    "load",
    "make_case",
    "run",
    "sweep",
    "theory",
]

_API = ("Run", "RunFailed", "Sweep", "load", "make_case", "run")

if TYPE_CHECKING:
    from isphflume import sweep, theory
    from isphflume.api import Run, RunFailed, Sweep, load, make_case, run
    from isphflume.config import Case, CaseError


def __getattr__(name: str) -> Any:
    if name in _API:
        from isphflume import api

        return getattr(api, name)
    if name in ("Case", "CaseError"):
        from isphflume import config

        return getattr(config, name)
    if name in ("theory", "sweep"):  # modules that are also callable (isphflume._callable)
        import importlib

        return importlib.import_module(f"isphflume.{name}")
    raise AttributeError(f"module 'isphflume' has no attribute '{name}'")
