"""Shared fixtures."""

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
