"""Inward unit normal of a wall triangle."""

import math

import numba as nb

from dem.quaternion import cross


@nb.njit(cache=True, inline="always")
def inward_normal(verts, faces, t):
    """Minus the unit face normal (right-hand rule): into a closed outward-wound mesh."""
    a, b, c = faces[t, 0], faces[t, 1], faces[t, 2]
    u = (verts[b, 0] - verts[a, 0], verts[b, 1] - verts[a, 1], verts[b, 2] - verts[a, 2])
    v = (verts[c, 0] - verts[a, 0], verts[c, 1] - verts[a, 1], verts[c, 2] - verts[a, 2])
    w = cross(u, v)
    ln = math.sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2])
    return (-w[0] / ln, -w[1] / ln, -w[2] / ln)
