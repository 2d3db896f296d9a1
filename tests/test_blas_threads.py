"""A run's numbers must not depend on how many threads BLAS uses: isphflume pins
OpenBLAS (and MKL) to one thread unless the environment says otherwise, before numpy
is imported (a direct run and a sweep's run of the same case, whose dask worker has one
BLAS thread, parted from t = 0.25 s at eps = 0.6, h = 0.3 m, dx = 0.01 before it did)."""

from __future__ import annotations

import os
import subprocess
import sys

import pytest

PROBE = "import isphflume, os; import numpy; print(os.environ['OPENBLAS_NUM_THREADS'])"


@pytest.mark.parametrize("given, expected", [(None, "1"), ("3", "3")])
def test_blas_runs_on_one_thread_unless_told(given, expected):
    env = {
        k: v for k, v in os.environ.items() if k not in ("OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")
    }
    if given is not None:
        env["OPENBLAS_NUM_THREADS"] = given
    out = subprocess.run([sys.executable, "-c", PROBE], env=env, capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == expected
