"""Kernels of collective rearrangement: padded neighbour rows, relaxation, move, removal.

Every kernel works per particle on its own row of neighbours (both directions of a
pair are stored), so a ``prange`` over particles writes only that particle's
entries: race-free without atomics. A row lists its neighbours in ascending order,
so each particle's sums run in a fixed order and the result does not depend on the
number of threads. Each kernel has a serial and a parallel variant
(:func:`dem.jit.serial_and_parallel`); :func:`kernels` picks them for a particle count,
with :func:`rows_halved` (each pair tested once) building the rows on one thread.
"""

from __future__ import annotations

import math
from types import SimpleNamespace

import numba as nb
import numpy as np
from numba import prange

from ..jit import serial_and_parallel
from .neighbours import bin_by_cell

#: particle count from which the parallel variants run (below it thread start-up dominates)
PARALLEL_FROM = 4000


@nb.njit(cache=True)
def worst_and_energy(rel):
    """Largest relative overlap and the sum of their squares (serial: a fixed order)."""
    worst = 0.0
    energy = 0.0
    for i in range(rel.size):
        energy += rel[i] * rel[i]
        if rel[i] > worst:
            worst = rel[i]
    return worst, energy


@nb.njit(cache=True)
def largest_two_sum(travel):
    """Sum of the two largest entries of ``travel`` (squared distances, m^2), as a
    distance (m): how much closer any pair can have come since the rows were built."""
    a = 0.0
    b = 0.0
    for i in range(travel.size):
        t = travel[i]
        if t > a:
            b = a
            a = t
        elif t > b:
            b = t
    return math.sqrt(a) + math.sqrt(b)


def _rows_impl(pos, radius, skin, cell, order, start, dims, nbr, count):
    """Neighbours ``j != i`` with ``|x_i - x_j| < r_i + r_j + skin`` into row ``i`` of
    ``nbr`` (up to its width), ascending, and their number into ``count``; returns the
    largest count. The 27 cells around a particle's are read as 9 columns along z, each
    a contiguous range of the cell order."""
    n = pos.shape[0]
    width = nbr.shape[1]
    nx, ny, nz = dims[0], dims[1], dims[2]
    for i in prange(n):
        c = cell[i]
        cx = c // (ny * nz)
        cy = (c // nz) % ny
        cz = c % nz
        z0 = max(cz - 1, 0)
        z1 = min(cz + 1, nz - 1)
        xi = pos[i, 0]
        yi = pos[i, 1]
        zi = pos[i, 2]
        ri = radius[i] + skin
        m = 0
        for ax in range(max(cx - 1, 0), min(cx + 2, nx)):
            for ay in range(max(cy - 1, 0), min(cy + 2, ny)):
                col = (ax * ny + ay) * nz
                for t in range(start[col + z0], start[col + z1 + 1]):
                    j = order[t]
                    if j == i:
                        continue
                    dx = xi - pos[j, 0]
                    dy = yi - pos[j, 1]
                    dz = zi - pos[j, 2]
                    cut = ri + radius[j]
                    if dx * dx + dy * dy + dz * dz < cut * cut:
                        if m < width:  # insertion: the row stays ascending
                            q = m
                            while q > 0 and nbr[i, q - 1] > j:
                                nbr[i, q] = nbr[i, q - 1]
                                q -= 1
                            nbr[i, q] = j
                        m += 1
        count[i] = m
    most = 0
    for i in range(n):
        most = max(most, count[i])
    return most


def _relax_impl(pos, radius, nbr, count, relaxation, wall_of, dist, normal, reference,
                max_step, moved, rel, crowd, travel):
    """One iteration of every particle, from its row: its overlap-driven displacement,
    plus the full wall overlap for a particle near the wall (``wall_of[i]``: its entry in
    the signed distances ``dist`` and inward ``normal`` of the wall query, or -1), capped
    at ``max_step`` radii and added to its position into ``moved``; its largest relative
    overlap (pair overlap over the smaller radius, wall overlap over its radius) into
    ``rel``; its crowding (``delta / (r_i + r_j)`` summed, half the relative wall
    overlap) into ``crowd``; its squared distance from ``reference`` (its position at the
    last row build) into ``travel``. ``pos`` is not written: the iteration is kept only
    when its largest overlap is still above the limit. Returns the largest relative
    overlap, the sum of their squares (:func:`worst_and_energy`) and
    :func:`largest_two_sum` of ``travel`` (m)."""
    n = pos.shape[0]
    for i in prange(n):
        xi = pos[i, 0]
        yi = pos[i, 1]
        zi = pos[i, 2]
        ri = radius[i]
        vi = ri * ri * ri
        sx = 0.0
        sy = 0.0
        sz = 0.0
        worst = 0.0
        crowding = 0.0
        for k in range(count[i]):
            j = nbr[i, k]
            ex = xi - pos[j, 0]
            ey = yi - pos[j, 1]
            ez = zi - pos[j, 2]
            rj = radius[j]
            d2 = ex * ex + ey * ey + ez * ez
            cut = ri + rj
            # branch-free: a pair that does not overlap has delta = 0 and adds nothing
            # (a select, not a jump: rows mix both kinds, and a mispredicted jump costs
            # more than the arithmetic)
            d = math.sqrt(d2)
            delta = cut - d if d2 < cut * cut else 0.0
            if d < 1e-12 * cut:  # coincident centres: split along a fixed axis
                ex = 1.0 if i < j else -1.0
                ey = 0.0
                ez = 0.0
                d = 1.0
            vj = rj * rj * rj
            s = relaxation * delta / ((vi + vj) * d) * vj  # the heavier particle moves less
            sx += s * ex
            sy += s * ey
            sz += s * ez
            worst = max(worst, delta / min(ri, rj))
            crowding += delta / cut
        q = wall_of[i]
        if q >= 0:
            wall = ri - dist[q]
            if wall > 0.0:
                sx += wall * normal[q, 0]
                sy += wall * normal[q, 1]
                sz += wall * normal[q, 2]
                w = wall / ri
                if w > worst:
                    worst = w
                crowding += 0.5 * w
        rel[i] = worst
        crowd[i] = crowding
        step = math.sqrt(sx ** 2 + sy ** 2 + sz ** 2)
        cap = max_step * ri
        f = 1.0 if step <= cap else cap / step
        x = xi + f * sx
        y = yi + f * sy
        z = zi + f * sz
        moved[i, 0] = x
        moved[i, 1] = y
        moved[i, 2] = z
        ex = x - reference[i, 0]
        ey = y - reference[i, 1]
        ez = z - reference[i, 2]
        travel[i] = ex * ex + ey * ey + ez * ez
    worst, energy = worst_and_energy(rel)
    return worst, energy, largest_two_sum(travel)


def _removal_impl(pos, radius, nbr, count, rel, crowd, limit, out):
    """``out[i]``: particle ``i`` is above ``limit`` and the most crowded among its
    overlapping neighbours above it too (ties to the larger index)."""
    n = pos.shape[0]
    for i in prange(n):
        if rel[i] <= limit:
            out[i] = False
            continue
        first = True
        for k in range(count[i]):
            j = nbr[i, k]
            if rel[j] <= limit:
                continue
            ex = pos[i, 0] - pos[j, 0]
            ey = pos[i, 1] - pos[j, 1]
            ez = pos[i, 2] - pos[j, 2]
            cut = radius[i] + radius[j]
            if ex * ex + ey * ey + ez * ez >= cut * cut:
                continue
            if crowd[j] > crowd[i] or (crowd[j] == crowd[i] and j > i):
                first = False
                break
        out[i] = first


@nb.njit(cache=True)
def rows_halved(pos, radius, skin, cell, order, start, dims, nbr, count):
    """:func:`_rows_impl` for one thread: each pair tested once and entered in both rows;
    the same ascending rows. A particle meets the rest of its own cell and the cell above
    it (one range of the cell order), then four whole columns along z: the 13 cells of
    the half stencil."""
    n = pos.shape[0]
    width = nbr.shape[1]
    count[:] = 0
    nx, ny, nz = dims[0], dims[1], dims[2]
    for s in range(n):
        i = order[s]
        c = cell[i]
        cx = c // (ny * nz)
        cy = (c // nz) % ny
        cz = c % nz
        z0 = max(cz - 1, 0)
        z1 = min(cz + 1, nz - 1)
        ri = radius[i] + skin
        for col in range(5):  # (0, 0) from the next particle on, then (0, 1), (1, -1..1)
            if col == 0:
                ax, ay = cx, cy
            elif col == 1:
                ax, ay = cx, cy + 1
            else:
                ax, ay = cx + 1, cy + col - 3
            if ax >= nx or ay < 0 or ay >= ny:
                continue
            base = (ax * ny + ay) * nz
            t0 = s + 1 if col == 0 else start[base + z0]
            for t in range(t0, start[base + z1 + 1]):
                j = order[t]
                dx = pos[i, 0] - pos[j, 0]
                dy = pos[i, 1] - pos[j, 1]
                dz = pos[i, 2] - pos[j, 2]
                cut = ri + radius[j]
                if dx * dx + dy * dy + dz * dz < cut * cut:
                    for a, b in ((i, j), (j, i)):
                        m = count[a]
                        if m < width:
                            q = m
                            while q > 0 and nbr[a, q - 1] > b:
                                nbr[a, q] = nbr[a, q - 1]
                                q -= 1
                            nbr[a, q] = b
                        count[a] = m + 1
    most = 0
    for i in range(n):
        most = max(most, count[i])
    return most


_VARIANTS = {name: serial_and_parallel(impl) for name, impl in
             (("rows", _rows_impl), ("relax", _relax_impl), ("removal", _removal_impl))}


def kernels(n: int, threads: int | None = None) -> SimpleNamespace:
    """The kernels for ``n`` particles: parallel from :data:`PARALLEL_FROM` particles
    when numba has more than one thread, serial otherwise."""
    threads = nb.get_num_threads() if threads is None else threads
    k = 1 if n >= PARALLEL_FROM and threads > 1 else 0
    chosen = {name: pair[k] for name, pair in _VARIANTS.items()}
    if k == 0:
        chosen["rows"] = rows_halved
    return SimpleNamespace(**chosen)


class NeighbourRows:
    """Verlet rows of every particle: neighbours within ``r_i + r_j + skin`` (m), in a
    padded ``(n, width)`` array, and the positions at the build. The width grows to the
    longest row, and shrinks when the rows have become much shorter (the packing's rows
    start long, in the overlapping insertion)."""

    def __init__(self, skin: float):
        self.skin = float(skin)
        self.nbr = np.zeros((0, 32), np.int32)
        self.count = np.zeros(0, np.int32)
        self.reference = np.zeros((0, 3))

    def build(self, pos: np.ndarray, radius: np.ndarray, kern: SimpleNamespace) -> None:
        """Rows of ``pos`` (m) with ``kern.rows``, widened until every row fits."""
        n = pos.shape[0]
        h = 2.0 * float(radius.max()) + self.skin
        lo = pos.min(axis=0) - 1e-12
        dims = np.maximum(np.ceil((pos.max(axis=0) - lo) / h).astype(np.int64), 1)
        cell, order, start = bin_by_cell(pos, lo, h, dims)
        width = self.nbr.shape[1]
        if self.nbr.shape[0] != n:
            self.nbr = np.empty((n, width), np.int32)
            self.count = np.empty(n, np.int32)
        while True:
            most = kern.rows(pos, radius, self.skin, cell, order, start, dims, self.nbr,
                             self.count)
            if most <= width:
                break
            width = int(most) + 8
            self.nbr = np.empty((n, width), np.int32)
        if most + 8 <= 0.75 * width:  # narrower rows: less memory read per iteration
            self.nbr = np.ascontiguousarray(self.nbr[:, :most + 8])
        self.reference = pos.copy()
