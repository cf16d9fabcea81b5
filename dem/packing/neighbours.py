"""Neighbour search for packers: a cell list and a CSR Verlet list, as numba kernels.

``neighbour_list(pos, radius, skin)`` returns, for every particle ``i``, the
particles ``j != i`` with ``|x_i - x_j| < r_i + r_j + skin`` as a CSR pair
``(ptr, nbr)``: both directions are stored, so a per-particle loop over
``nbr[ptr[i]:ptr[i + 1]]`` needs no atomics and runs in parallel race-free.
Cost O(n): particles are binned into cubic cells of edge ``2 r_max + skin`` and
each pair is tested once (half stencil) on cell-sorted copies of the arrays.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from ..cell_order import order_by_cell


@nb.njit(cache=True)
def bin_by_cell(pos, lo, h, dims):
    """Cell of each particle, the particles sorted by cell (stable counting sort) and the
    start of each cell in that order."""
    n = pos.shape[0]
    cell = np.empty(n, np.int64)
    for i in range(n):
        cx = min(max(int(math.floor((pos[i, 0] - lo[0]) / h)), 0), dims[0] - 1)
        cy = min(max(int(math.floor((pos[i, 1] - lo[1]) / h)), 0), dims[1] - 1)
        cz = min(max(int(math.floor((pos[i, 2] - lo[2]) / h)), 0), dims[2] - 1)
        cell[i] = (cx * dims[1] + cy) * dims[2] + cz
    order, start = order_by_cell(cell, dims[0] * dims[1] * dims[2])
    return cell, order, start


@nb.njit(cache=True)
def _pairs(pos, radius, skin, order, start, dims, pa, pb):
    """Pairs closer than ``r_a + r_b + skin``, each tested once (half stencil over the
    cells, on cell-sorted copies). Writes up to ``pa.size`` of them into ``pa``/``pb``
    (original indices) and returns how many there are in all."""
    n = pos.shape[0]
    sp = np.empty((n, 3))
    sr = np.empty(n)
    for s in range(n):
        for k in range(3):
            sp[s, k] = pos[order[s], k]
        sr[s] = radius[order[s]]
    cap = pa.size
    m = 0
    nx, ny, nz = dims[0], dims[1], dims[2]
    for cx in range(nx):
        for cy in range(ny):
            for cz in range(nz):
                c = (cx * ny + cy) * nz + cz
                if start[c] == start[c + 1]:
                    continue
                # the cell itself and 13 of its 26 neighbours: offset codes
                # (ox * 3 + oy) * 3 + oz = 0..13, in that order (one loop, where three
                # nested ones over -1..1 were unrolled by the compiler into 27 copies of
                # the pair loop: seconds of compiling)
                for code in range(14):
                    k = code + 13  # (ox + 1) * 9 + (oy + 1) * 3 + (oz + 1)
                    ax = cx + k // 9 - 1
                    ay = cy + k // 3 % 3 - 1
                    az = cz + k % 3 - 1
                    if ax < 0 or ay < 0 or az < 0 or ax >= nx or ay >= ny or az >= nz:
                        continue
                    c2 = (ax * ny + ay) * nz + az
                    for s in range(start[c], start[c + 1]):
                        b0 = s + 1 if code == 0 else start[c2]
                        x0 = sp[s, 0]
                        y0 = sp[s, 1]
                        z0 = sp[s, 2]
                        r0 = sr[s] + skin
                        for t in range(b0, start[c2 + 1]):
                            dx = x0 - sp[t, 0]
                            dy = y0 - sp[t, 1]
                            dz = z0 - sp[t, 2]
                            cut = r0 + sr[t]
                            if dx * dx + dy * dy + dz * dz < cut * cut:
                                if m < cap:
                                    pa[m] = order[s]
                                    pb[m] = order[t]
                                m += 1
    return m


@nb.njit(cache=True)
def _to_csr(pa, pb, n):
    """Symmetric CSR from unordered pairs; each row sorted by the scan order."""
    counts = np.zeros(n + 1, np.int64)
    for k in range(pa.size):
        counts[pa[k] + 1] += 1
        counts[pb[k] + 1] += 1
    for i in range(n):
        counts[i + 1] += counts[i]
    ptr = counts.copy()
    fill = counts[:n].copy()
    nbr = np.empty(2 * pa.size, np.int64)
    for k in range(pa.size):
        a, b = pa[k], pb[k]
        nbr[fill[a]] = b
        fill[a] += 1
        nbr[fill[b]] = a
        fill[b] += 1
    return ptr, nbr


def neighbour_list(pos: np.ndarray, radius: np.ndarray, skin: float = 0.0
                   ) -> tuple[np.ndarray, np.ndarray]:
    """CSR neighbour list ``(ptr, nbr)``: pairs closer than ``r_i + r_j + skin`` (m)."""
    pa, pb = pair_list(pos, radius, skin)
    return _to_csr(pa, pb, np.asarray(pos).shape[0])


def pair_list(pos: np.ndarray, radius: np.ndarray, skin: float = 0.0
              ) -> tuple[np.ndarray, np.ndarray]:
    """Each pair closer than ``r_i + r_j + skin`` (m) once, in cell scan order."""
    pos = np.ascontiguousarray(pos, dtype=float)
    radius = np.ascontiguousarray(radius, dtype=float)
    if pos.shape[0] == 0:
        return np.zeros(0, np.int64), np.zeros(0, np.int64)
    h = 2.0 * float(radius.max()) + float(skin)
    lo = pos.min(axis=0) - 1e-12
    span = pos.max(axis=0) - lo
    dims = np.maximum(np.ceil(span / h).astype(np.int64), 1)
    # keep the grid modest for very sparse sets: the cost is O(cells) as well
    while int(np.prod(dims)) > 8 * pos.shape[0] + 64:
        h *= 1.5
        dims = np.maximum(np.ceil(span / h).astype(np.int64), 1)
    _, order, start = bin_by_cell(pos, lo, h, dims)
    cap = 8 * pos.shape[0] + 16
    while True:
        pa = np.empty(cap, np.int64)
        pb = np.empty(cap, np.int64)
        m = _pairs(pos, radius, float(skin), order, start, dims, pa, pb)
        if m <= cap:
            return pa[:m], pb[:m]
        cap = m


def pairs_from_csr(ptr: np.ndarray, nbr: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Unique pairs ``i < j`` of a symmetric CSR list, sorted by ``(i, j)``."""
    i = np.repeat(np.arange(ptr.size - 1, dtype=np.int64), np.diff(ptr))
    keep = i < nbr
    i, j = i[keep], nbr[keep]
    order = np.lexsort((j, i))
    return i[order], j[order]
