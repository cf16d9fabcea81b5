"""Numba cell-list broad phase (sort-based uniform grid).

Particles are binned into cubic cells no smaller than the largest possible
pair cut-off ``2 r_max + skin`` and sorted by cell; each particle then tests
the 27 surrounding cells. Counting and filling are two parallel passes over
particles (each writes only its own rows), so the build is race-free.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from ...cell_order import order_by_cell
from ...jit import serial_and_parallel
from .base import Detector


@nb.njit(cache=True)
def bin_particles(pos, lo, cell, dims):
    """Cell coordinates (n, 3), particle order sorted by cell, and cell start offsets."""
    n = pos.shape[0]
    coords = np.empty((n, 3), np.int64)
    lin = np.empty(n, np.int64)
    for p in range(n):
        for k in range(3):
            c = int(math.floor((pos[p, k] - lo[k]) / cell))
            if c < 0:
                c = 0
            elif c >= dims[k]:
                c = dims[k] - 1
            coords[p, k] = c
        lin[p] = (coords[p, 0] * dims[1] + coords[p, 1]) * dims[2] + coords[p, 2]
    order, start = order_by_cell(lin, dims[0] * dims[1] * dims[2])
    return coords, order, start


def _pair_pass(pos, radius, skin, coords, order, start, dims, offsets, pairs, fill):
    n = pos.shape[0]
    for p in nb.prange(n):
        cnt = 0
        base = offsets[p] if fill else 0
        cx, cy, cz = coords[p, 0], coords[p, 1], coords[p, 2]
        for ix in range(max(cx - 1, 0), min(cx + 2, dims[0])):
            for iy in range(max(cy - 1, 0), min(cy + 2, dims[1])):
                for iz in range(max(cz - 1, 0), min(cz + 2, dims[2])):
                    c = (ix * dims[1] + iy) * dims[2] + iz
                    for s in range(start[c], start[c + 1]):
                        q = order[s]
                        if q <= p:
                            continue
                        dx = pos[q, 0] - pos[p, 0]
                        dy = pos[q, 1] - pos[p, 1]
                        dz = pos[q, 2] - pos[p, 2]
                        cut = radius[p] + radius[q] + skin
                        if dx * dx + dy * dy + dz * dz < cut * cut:
                            if fill:
                                pairs[base + cnt, 0] = p
                                pairs[base + cnt, 1] = q
                            cnt += 1
        if fill:  # insertion sort of this particle's partners
            for a in range(base + 1, base + cnt):
                v = pairs[a, 1]
                b = a - 1
                while b >= base and pairs[b, 1] > v:
                    pairs[b + 1, 1] = pairs[b, 1]
                    b -= 1
                pairs[b + 1, 1] = v
        else:
            offsets[p] = cnt


_pass_serial, _pass_parallel = serial_and_parallel(_pair_pass)


def grid_for(pos: np.ndarray, cutoff: float, max_cells: int):
    """Lower corner, cell size (>= ``cutoff``) and dims of a grid of at most ``max_cells``."""
    lo = pos.min(axis=0) if pos.size else np.zeros(3)
    hi = pos.max(axis=0) if pos.size else np.zeros(3)
    span = np.maximum(hi - lo, 0.0)
    cell = max(cutoff, 1e-300)
    while True:
        dims = np.maximum(np.floor(span / cell).astype(np.int64) + 1, 1)
        if int(np.prod(dims)) <= max_cells:
            return lo.astype(float), float(cell), dims.astype(np.int64)
        cell *= 1.5


class CellListDetector(Detector):
    """Sort-based uniform-grid broad phase in numba; ``parallel`` above ``parallel_above``
    particles."""

    name = "cell list"

    def __init__(self, skin: float | None = None, parallel_above: int = 20000):
        super().__init__(skin)
        self.parallel_above = int(parallel_above)

    def build(self, pos, radius, skin):
        n = pos.shape[0]
        if n < 2:
            return np.zeros((0, 2), np.int64)
        cutoff = 2.0 * float(radius.max()) + skin
        lo, cell, dims = grid_for(pos, cutoff, max(64, 2 * n))
        coords, order, start = bin_particles(pos, lo, cell, dims)
        kern = _pass_parallel if n >= self.parallel_above else _pass_serial
        counts = np.zeros(n, np.int64)
        dummy = np.zeros((0, 2), np.int64)
        kern(pos, radius, skin, coords, order, start, dims, counts, dummy, False)
        offsets = np.zeros(n, np.int64)
        np.cumsum(counts[:-1], out=offsets[1:])
        pairs = np.empty((int(counts.sum()), 2), np.int64)
        kern(pos, radius, skin, coords, order, start, dims, offsets, pairs, True)
        return pairs
