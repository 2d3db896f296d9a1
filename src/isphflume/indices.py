"""Index arrays (a CSR matrix's indptr and indices, the pairs' ptr and idx) as numba's
loops read them fastest: unsigned.

Over a signed index numba adds a negative-index wraparound to every ``x[j]`` and
``idx[k]`` (a compare and a select), and a loop ``for k in range(ptr[i], ptr[i + 1])``
over signed bounds makes ``k`` signed.  Measured on this 2-core machine, one thread
(``python benchmarks/index_types.py``): on the paper's PPE matrix (dx = 0.008, 32 602
rows, 649 282 entries) one V-cycle took 1.451 ms with uint32 indptr and indices against
2.578 with int64 and 2.904 with int32, a matvec 0.264 ms against 0.512 and 0.625; the
paper's case's first 0.5 s stepped 76 ms a step with its pairs' ptr and idx uint32 as
well, against 89.  The same bits: only the indexing changes, not the arithmetic.
"""

from __future__ import annotations

import numpy as np

#: the largest index an uint32 array holds
UINT32_MAX = int(np.iinfo(np.uint32).max)


def unsigned(index: np.ndarray) -> np.ndarray:
    """A nonnegative index array as uint32: a view of an int32 one (no copy; the caller
    guarantees it holds no negative value), a copy of a wider one (checked); int64
    (signed, slower, still right) where a value passes 2^32 - 1."""
    if index.dtype == np.uint32:
        return index
    if index.dtype == np.int32:
        return index.view(np.uint32)
    if index.size and int(index.min()) < 0:
        raise ValueError("an index array with a negative value cannot be unsigned")
    if index.size == 0 or int(index.max()) <= UINT32_MAX:
        return index.astype(np.uint32)
    return index.astype(np.int64, copy=False)


__all__ = ["UINT32_MAX", "unsigned"]
