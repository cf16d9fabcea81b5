"""Contact geometry kernels: closest point of a sphere centre to a plane or a triangle.

``closest_point_triangle`` returns the point and the Voronoi region it lies in
(Ericson, Real-Time Collision Detection, 5.1.5): 0 the face, 1-3 the edges
``ab``, ``bc``, ``ca``, 4-6 the vertices ``a``, ``b``, ``c``. The region decides
which triangle owns a contact on a shared edge or vertex (see ``dem.walls``).
A point within a relative ``SNAP`` (barycentric) of an edge or vertex is put in
that region, so two triangles sharing the edge agree on points on the seam
(a sphere exactly above the diagonal of a square face gets one contact).
"""

from __future__ import annotations

import numba as nb

_JIT = dict(cache=True, inline="always")

SNAP = 1e-9
#: local vertex pair of each edge region 1-3, and the vertex of regions 4-6
EDGE_VERTS = ((0, 1), (1, 2), (2, 0))


@nb.njit(**_JIT)
def _comb(a, ab, ac, v, w):
    return (a[0] + v * ab[0] + w * ac[0], a[1] + v * ab[1] + w * ac[1],
            a[2] + v * ab[2] + w * ac[2])


@nb.njit(**_JIT)
def _snap_edge(t, edge, v0, v1):
    """Region of a point at parameter ``t`` along an edge from vertex v0 to v1."""
    if t < SNAP:
        return v0
    if t > 1.0 - SNAP:
        return v1
    return edge


@nb.njit(**_JIT)
def closest_point_triangle(p, a, b, c):
    """Closest point of triangle ``abc`` to ``p`` and its region code (see module doc)."""
    ab = (b[0] - a[0], b[1] - a[1], b[2] - a[2])
    ac = (c[0] - a[0], c[1] - a[1], c[2] - a[2])
    ap = (p[0] - a[0], p[1] - a[1], p[2] - a[2])
    d1 = ab[0] * ap[0] + ab[1] * ap[1] + ab[2] * ap[2]
    d2 = ac[0] * ap[0] + ac[1] * ap[1] + ac[2] * ap[2]
    if d1 <= 0.0 and d2 <= 0.0:
        return a, 4
    bp = (p[0] - b[0], p[1] - b[1], p[2] - b[2])
    d3 = ab[0] * bp[0] + ab[1] * bp[1] + ab[2] * bp[2]
    d4 = ac[0] * bp[0] + ac[1] * bp[1] + ac[2] * bp[2]
    if d3 >= 0.0 and d4 <= d3:
        return b, 5
    vc = d1 * d4 - d3 * d2
    if vc <= 0.0 and d1 >= 0.0 and d3 <= 0.0:
        v = d1 / (d1 - d3)
        return _comb(a, ab, ac, v, 0.0), _snap_edge(v, 1, 4, 5)
    cp = (p[0] - c[0], p[1] - c[1], p[2] - c[2])
    d5 = ab[0] * cp[0] + ab[1] * cp[1] + ab[2] * cp[2]
    d6 = ac[0] * cp[0] + ac[1] * cp[1] + ac[2] * cp[2]
    if d6 >= 0.0 and d5 <= d6:
        return c, 6
    vb = d5 * d2 - d1 * d6
    if vb <= 0.0 and d2 >= 0.0 and d6 <= 0.0:
        w = d2 / (d2 - d6)
        return _comb(a, ab, ac, 0.0, w), _snap_edge(w, 3, 4, 6)
    va = d3 * d6 - d5 * d4
    if va <= 0.0 and (d4 - d3) >= 0.0 and (d5 - d6) >= 0.0:
        w = (d4 - d3) / ((d4 - d3) + (d5 - d6))
        return (b[0] + w * (c[0] - b[0]), b[1] + w * (c[1] - b[1]),
                b[2] + w * (c[2] - b[2])), _snap_edge(w, 2, 5, 6)
    denom = 1.0 / (va + vb + vc)
    v = vb * denom
    w = vc * denom
    u = 1.0 - v - w
    region = 0
    if min(u, v, w) < SNAP:  # on a seam: the edge opposite the smallest coordinate
        if u <= v and u <= w:
            region = _snap_edge(v / (v + w), 2, 5, 6)  # edge bc
        elif v <= w:
            region = _snap_edge(w / (u + w), 3, 4, 6)  # edge ca, measured from a
        else:
            region = _snap_edge(v / (u + v), 1, 4, 5)  # edge ab
    return _comb(a, ab, ac, v, w), region


@nb.njit(**_JIT)
def tri_vertices(verts, faces, t):
    """The three vertices of triangle ``t`` as tuples."""
    i0, i1, i2 = faces[t, 0], faces[t, 1], faces[t, 2]
    return ((verts[i0, 0], verts[i0, 1], verts[i0, 2]),
            (verts[i1, 0], verts[i1, 1], verts[i1, 2]),
            (verts[i2, 0], verts[i2, 1], verts[i2, 2]))


# a plain call, not inlined: compiled once, it serves the wall loops, the ownership test
# and the wall detection (inlined into each, it cost each about a second of compiling)
@nb.njit(cache=True)
def closest_on_tri(p, verts, faces, t):
    """Closest point of triangle ``t`` of the mesh to ``p`` and its region code."""
    a, b, c = tri_vertices(verts, faces, t)
    return closest_point_triangle(p, a, b, c)


@nb.njit(**_JIT)
def feature_id(faces, face_edges, t, region):
    """Global feature of a region: (kind, id) with kind 0 face, 1 edge, 2 vertex."""
    if region == 0:
        return 0, t
    if region <= 3:
        return 1, face_edges[t, region - 1]
    return 2, faces[t, region - 4]


@nb.njit(cache=True)
def owns_contact(p, verts, faces, face_edges, edge_ptr, edge_tris, vert_ptr, vert_tris,
                 t, region):
    """True if triangle ``t`` owns the contact whose closest point lies in ``region``.

    A face contact is always owned. An edge (vertex) contact is owned only if
    every other triangle sharing that edge (vertex) has its own closest point on
    the same feature, and ``t`` has the lowest index among them; otherwise a
    neighbour is closer or owns it. A sphere touching a convex edge, a corner or
    the seam of two coplanar triangles thus gets exactly one contact.
    """
    if region == 0:
        return True
    kind, fid = feature_id(faces, face_edges, t, region)
    if kind == 1:
        lo, hi, lst = edge_ptr[fid], edge_ptr[fid + 1], edge_tris
    else:
        lo, hi, lst = vert_ptr[fid], vert_ptr[fid + 1], vert_tris
    for s in range(lo, hi):
        u = lst[s]
        if u == t:
            continue
        _, ru = closest_on_tri(p, verts, faces, u)
        k2, f2 = feature_id(faces, face_edges, u, ru)
        if k2 != kind or f2 != fid:
            return False
        if u < t:
            return False
    return True
