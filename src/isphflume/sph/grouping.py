"""Indices grouped by a small integer label, in numba: the counting sort behind the
neighbour search's cell lists (:mod:`.neighbours`) and the smoother's tiles
(:func:`.multigrid.tile_blocks`)."""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True)
def group_by(of, groups, rows, start):
    """The indices 0 .. n - 1 grouped by ``of`` (each in 0 .. groups - 1), in increasing
    order within each group, into ``rows`` (n entries); start[g] the offset of group g
    in rows (``start`` has groups + 1 entries, start[groups] = n)."""
    size = np.zeros(groups, np.int64)
    for i in range(of.size):
        size[of[i]] += 1
    start[0] = 0
    for g in range(groups):
        start[g + 1] = start[g] + size[g]
    fill = start[:groups].copy()
    for i in range(of.size):
        g = of[i]
        rows[fill[g]] = i
        fill[g] += 1


__all__ = ["group_by"]
