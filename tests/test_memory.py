"""isphflume.memory: freed memory kept in the process, and the switch that leaves it off."""

from __future__ import annotations

import os
import subprocess
import sys

import pytest


def _glibc() -> bool:
    try:
        return os.confstr("CS_GNU_LIBC_VERSION") is not None
    except (ValueError, OSError):  # musl and others have no such name
        return False


LINUX_GLIBC = sys.platform.startswith("linux") and _glibc()

# in a fresh interpreter: whether the import set the thresholds, then the page faults of
# touching a 16 MB array allocated and freed ten times (memory new to the process each
# time, unless freed memory is kept)
PROBE = """
import resource, sys
import numpy as np
import isphflume.memory as m
kept = m.keep_freed_memory()
a = np.ones(2_000_000); del a
f0 = resource.getrusage(resource.RUSAGE_SELF).ru_minflt
for _ in range(10):
    a = np.ones(2_000_000)
    del a
print(int(kept), resource.getrusage(resource.RUSAGE_SELF).ru_minflt - f0)
"""


def _probe(value: str | None) -> tuple[bool, int]:
    env = dict(os.environ)
    env.pop("ISPHFLUME_KEEP_FREED_MEMORY", None)
    if value is not None:
        env["ISPHFLUME_KEEP_FREED_MEMORY"] = value
    out = subprocess.run(
        [sys.executable, "-c", PROBE], env=env, capture_output=True, text=True, check=True
    ).stdout.split()
    return bool(int(out[0])), int(out[1])


@pytest.mark.skipif(not LINUX_GLIBC, reason="glibc's mallopt")
def test_freed_memory_is_reused_not_faulted_again():
    kept, faults = _probe(None)
    assert kept
    # allocated ten times from kept memory, 16 MB faults (almost) never
    assert faults < 10
    off, faults_off = _probe("0")
    assert not off
    # without it each allocation is a fresh mapping that faults again: at least 8 faults
    # each, were every fault a 2 MB huge page (measured here: 329 in all)
    assert faults_off >= 80
