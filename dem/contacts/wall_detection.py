"""Broad phase for walls: candidate (particle, primitive) pairs within the skin.

Primitives are numbered planes first, then triangles of every mesh wall. A
plane is tested against every particle; triangles are found through a
uniform grid of particles (each triangle visits the cells its inflated box
covers), counted then filled in two passes.
"""

from __future__ import annotations

import numba as nb
import numpy as np

from ..jit import serial_and_parallel
from .detection.cell_list import bin_particles, grid_for
from .geometry import closest_on_tri


def _tri_pass(pos, radius, skin, rmax, verts, faces, lo, cell, dims, order, start,
              offsets, out_p, out_t, fill):
    nt = faces.shape[0]
    for t in nb.prange(nt):
        cnt = 0
        base = offsets[t] if fill else 0
        bmin = np.empty(3, np.int64)
        bmax = np.empty(3, np.int64)
        for k in range(3):
            a = min(verts[faces[t, 0], k], verts[faces[t, 1], k], verts[faces[t, 2], k])
            b = max(verts[faces[t, 0], k], verts[faces[t, 1], k], verts[faces[t, 2], k])
            bmin[k] = max(int(np.floor((a - rmax - skin - lo[k]) / cell)), 0)
            bmax[k] = min(int(np.floor((b + rmax + skin - lo[k]) / cell)), dims[k] - 1)
        for ix in range(bmin[0], bmax[0] + 1):
            for iy in range(bmin[1], bmax[1] + 1):
                for iz in range(bmin[2], bmax[2] + 1):
                    c = (ix * dims[1] + iy) * dims[2] + iz
                    for s in range(start[c], start[c + 1]):
                        p = order[s]
                        x = (pos[p, 0], pos[p, 1], pos[p, 2])
                        q, _ = closest_on_tri(x, verts, faces, t)
                        dx, dy, dz = q[0] - x[0], q[1] - x[1], q[2] - x[2]
                        cut = radius[p] + skin
                        if dx * dx + dy * dy + dz * dz < cut * cut:
                            if fill:
                                out_p[base + cnt] = p
                                out_t[base + cnt] = t
                            cnt += 1
        if not fill:
            offsets[t] = cnt


_tri_serial, _tri_parallel = serial_and_parallel(_tri_pass)


def triangle_candidates(pos, radius, skin, verts, faces, parallel=False):
    """Particles within ``r + skin`` of each triangle: arrays ``(particle, triangle)``."""
    n, nt = pos.shape[0], faces.shape[0]
    if n == 0 or nt == 0:
        return np.zeros(0, np.int64), np.zeros(0, np.int64)
    rmax = float(radius.max())
    # grid over particles only: triangles far from every particle find nothing
    lo, cell, dims = grid_for(pos, 2.0 * rmax + skin, max(64, 2 * n))
    lo = lo - 1e-9 * cell
    _, order, start = bin_particles(pos, lo, cell, dims)
    kern = _tri_parallel if parallel else _tri_serial
    counts = np.zeros(nt, np.int64)
    e = np.zeros(0, np.int64)
    kern(pos, radius, skin, rmax, verts, faces, lo, cell, dims, order, start, counts, e, e,
         False)
    offsets = np.zeros(nt, np.int64)
    np.cumsum(counts[:-1], out=offsets[1:])
    tot = int(counts.sum())
    out_p = np.empty(tot, np.int64)
    out_t = np.empty(tot, np.int64)
    kern(pos, radius, skin, rmax, verts, faces, lo, cell, dims, order, start, offsets, out_p,
         out_t, True)
    return out_p, out_t


def plane_candidates(pos, radius, skin, points, normals):
    """Particles within ``r + skin`` of (or behind) each plane: ``(particle, plane)``."""
    ps, ks = [], []
    for k in range(points.shape[0]):
        d = (pos - points[k]) @ normals[k]
        idx = np.flatnonzero(d < radius + skin)
        ps.append(idx)
        ks.append(np.full(idx.size, k, np.int64))
    if not ps:
        return np.zeros(0, np.int64), np.zeros(0, np.int64)
    return np.concatenate(ps).astype(np.int64), np.concatenate(ks)
