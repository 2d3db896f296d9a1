"""Shared fixtures."""

# isphflume first: it pins BLAS to one thread before numpy is loaded (numba loads numpy),
# so that the tests' runs give the numbers `isphflume run` gives.  Imported after numba,
# OpenBLAS started with a thread per core, and pyamg's set-up and the coarsest level's
# dense solve summed in another order: the coarse absorber case's wall reflection read
# 0.862 here against 0.960 from the command line (dx = 0.04, 14 s).
import isphflume  # noqa: F401  # isort: skip
import numba
import pytest


@pytest.fixture(scope="module")
def one_numba_thread():
    """numba at one thread for a module: its 2-thread kernels were measured ~70x slower
    per step on a loaded 2-core machine (0.19 s vs 0.0027 s at 500 particles)."""
    before = numba.get_num_threads()
    numba.set_num_threads(1)
    yield
    numba.set_num_threads(before)
