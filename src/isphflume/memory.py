"""Keep the memory a step frees in the process, for the next step to reuse.

A step allocates and frees arrays of the pair count's size (the PPE's matrix, 26 MB at
160 000 particles) and of the particle count's (temporaries of 1.3 MB).  glibc's
allocator gives large freed blocks back to the kernel (``munmap``, or trimming the top
of the heap), so the next step's arrays are memory new to the process, and every page
of it faults on first touch.  On this project's 2-core virtual machine that costs
tens to hundreds of microseconds a fault (measured, two numba threads: a 160 000-particle
tank's PPE assembly pass took 83-144 ms in the steps where it faulted 256-1502 times,
33-39 ms where it did not, and the same pass called again on its touched buffers
32-39 ms).

:func:`keep_freed_memory` tells glibc (``mallopt``) to serve blocks up to 32 MB from
its heap and to trim the heap only beyond 2 GB free at its top: freed memory stays in
the process and is reused, and a steady run stops faulting (1 fault a step instead of
1350 on that tank).  The numbers are the same bits: only where memory comes from
changes.  The process's resident set stays at its peak until it exits, which is what a
run's peak is anyway.  It acts once, at ``import isphflume``, on Linux with glibc, and
it acts on the whole process (a notebook that imports isphflume keeps its freed memory
too); ``ISPHFLUME_KEEP_FREED_MEMORY=0`` in the environment leaves the allocator as it was.
"""

from __future__ import annotations

import ctypes
import os
import sys

#: glibc's mallopt parameters (malloc.h)
M_TRIM_THRESHOLD = -1
M_MMAP_THRESHOLD = -3
#: blocks up to this size come from the heap (glibc's largest mmap threshold on 64-bit)
MMAP_THRESHOLD = 32 * 1024 * 1024
#: the heap's top is given back only when this much of it is free (bytes)
TRIM_THRESHOLD = 2**31 - 1

ENVIRONMENT = "ISPHFLUME_KEEP_FREED_MEMORY"

_kept: bool | None = None


def keep_freed_memory() -> bool:
    """Set glibc's thresholds (see the module docstring) once; True where they are set,
    False where the environment says ``0``, the platform is not Linux, or the C library
    has no ``mallopt`` or refuses the values."""
    global _kept
    if _kept is not None:
        return _kept
    _kept = False
    if os.environ.get(ENVIRONMENT, "1").strip() == "0" or not sys.platform.startswith("linux"):
        return False
    try:
        # the process's own symbols (the C library it runs on), without find_library's
        # ldconfig subprocess at every import
        mallopt = ctypes.CDLL(None).mallopt
    except (OSError, AttributeError):
        return False
    mallopt.argtypes = (ctypes.c_int, ctypes.c_int)
    mallopt.restype = ctypes.c_int
    # mallopt returns 1 on success, 0 on a refused value
    _kept = mallopt(M_MMAP_THRESHOLD, MMAP_THRESHOLD) == 1
    _kept = mallopt(M_TRIM_THRESHOLD, TRIM_THRESHOLD) == 1 and _kept
    return _kept


__all__ = ["ENVIRONMENT", "keep_freed_memory"]
