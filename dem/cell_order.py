"""Particles sorted by the cell of a uniform grid they fall in: a counting sort."""

from __future__ import annotations

import numba as nb
import numpy as np


@nb.njit(cache=True)
def order_by_cell(cell, ncell):
    """``(order, start)`` for particles in cells ``cell`` (linear indices below
    ``ncell``): the particles sorted by cell, each cell's in ascending index (the order
    of a stable argsort, in O(n) and without compiling numba's mergesort), and the
    offset of each cell's first one in that order (``start[ncell]`` is the count)."""
    n = cell.shape[0]
    start = np.zeros(ncell + 1, np.int64)
    for p in range(n):
        start[cell[p] + 1] += 1
    for c in range(ncell):
        start[c + 1] += start[c]
    fill = start[:ncell].copy()
    order = np.empty(n, np.int64)
    for p in range(n):
        order[fill[cell[p]]] = p
        fill[cell[p]] += 1
    return order, start
