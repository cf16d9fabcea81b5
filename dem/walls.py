"""Walls: infinite planes and triangle meshes that particles contact through a
non-bonded law (for instance :class:`~dem.contacts.HertzMindlin`).

A wall translates rigidly with a prescribed velocity (constant, or a function
of time), carries a material index, and after every step holds the total
force and moment (about its reference point) that the particles exert on it,
its largest particle overlap and its number of contacts. ``record=True``
keeps that history (step, time, displacement, force) for plotting.

A mesh wall is two-sided: a sphere contacts a triangle from either side, the
normal running from the closest point to the sphere centre. A contact on an
edge or vertex shared by several triangles is counted once (see
:func:`dem.contacts.geometry.owns_contact`).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from .errors import InputError
from .validation import check_range, check_shape


def _frozen(a) -> np.ndarray:
    """A read-only copy of ``a``: a wall's reference geometry is the wall's own (the
    caller's array is not aliased) and fixed (it moves by ``offset``; an in-place edit
    would not reach the contact stage's copies, so it raises instead)."""
    a = np.array(a, copy=True)
    a.setflags(write=False)
    return a


class Wall:
    """Common state of a rigid wall (do not instantiate: use a subclass)."""

    kind = "wall"

    def __init__(self, *, velocity=(0.0, 0.0, 0.0), velocity_function: Callable | None = None,
                 material: int = 0, name: str | None = None, record: bool = False):
        self.velocity0 = _frozen(np.asarray(check_range("wall velocity", velocity),
                                            float).reshape(3))
        self.velocity_function = velocity_function
        if int(material) < 0:
            raise InputError(f"wall material = {material} is outside the allowed range [0, inf)")
        self.material = int(material)
        self.name = name or self.kind
        self.record = bool(record)
        self.offset = np.zeros(3)  # displacement since creation (m)
        self.force = np.zeros(3)  # force the particles exert on the wall (N)
        self.torque = np.zeros(3)  # moment of that force about the reference point (N m)
        self.max_overlap = 0.0  # largest particle overlap with the wall (m)
        self.n_contacts = 0
        self.history: list[tuple] = []

    def velocity_at(self, time: float) -> np.ndarray:
        """Wall velocity (m/s) at ``time`` (s)."""
        if self.velocity_function is None:
            return self.velocity0
        v = np.asarray(self.velocity_function(time), float).reshape(3)
        if not np.all(np.isfinite(v)):
            raise InputError(f"velocity_function of wall {self.name!r} returned {v} at t={time}")
        return v

    @property
    def reference_point(self) -> np.ndarray:
        raise NotImplementedError

    def _record(self, step: int, time: float) -> None:
        if self.record:
            self.history.append((step, time, *self.offset, *self.force, self.max_overlap))

    def history_array(self) -> np.ndarray:
        """Recorded rows ``[step, time, dx, dy, dz, Fx, Fy, Fz, max_overlap]``."""
        return np.array(self.history, float).reshape(-1, 9)


class PlaneWall(Wall):
    """Infinite plane through ``point`` with unit ``normal`` pointing to the particle side.

    One-sided (a half-space): a sphere of radius r at signed distance d from the
    plane overlaps it by ``r - d`` when ``d < r``.
    """

    kind = "plane"

    def __init__(self, point, normal, **kw):
        super().__init__(**kw)
        self.point0 = _frozen(check_shape("plane point", point, (3,)).astype(float))
        if not np.all(np.isfinite(self.point0)):
            raise InputError(f"plane point = {self.point0.tolist()} must be finite")
        nrm = check_shape("plane normal", normal, (3,)).astype(float)
        ln = float(np.linalg.norm(nrm))
        if not ln > 0 or not np.isfinite(ln):
            raise InputError(f"plane normal = {nrm} must be a non-zero finite vector")
        self.normal = _frozen(nrm / ln)

    @property
    def point(self) -> np.ndarray:
        """A point of the plane now (m)."""
        return self.point0 + self.offset

    @property
    def reference_point(self) -> np.ndarray:
        return self.point


#: a box's corners (in units of its extents, about its centre) and its triangles, wound
#: outwards, in the order of ``trimesh.creation.box`` (tests/test_walls.py compares them)
_BOX_CORNERS = np.array([[-0.5, -0.5, -0.5], [-0.5, -0.5, 0.5], [-0.5, 0.5, -0.5],
                         [-0.5, 0.5, 0.5], [0.5, -0.5, -0.5], [0.5, -0.5, 0.5],
                         [0.5, 0.5, -0.5], [0.5, 0.5, 0.5]])
_BOX_FACES = np.array([[1, 3, 0], [4, 1, 0], [0, 3, 2], [2, 4, 0], [1, 7, 3], [5, 1, 4],
                       [5, 7, 1], [3, 7, 2], [6, 4, 2], [2, 7, 6], [6, 5, 4], [7, 5, 6]],
                      dtype=np.int64)


class MeshWall(Wall):
    """Rigid triangle mesh: a ``trimesh.Trimesh`` or ``(vertices, faces)``.

    Build one from a file a user has (a mould, a loading plate) with
    :meth:`from_file`, or a :meth:`box` or :meth:`cylinder` (trimesh's primitives).
    """

    kind = "mesh"

    def __init__(self, mesh, **kw):
        super().__init__(**kw)
        if isinstance(mesh, tuple | list) and len(mesh) == 2:
            verts, faces = mesh
        else:
            verts, faces = getattr(mesh, "vertices", None), getattr(mesh, "faces", None)
            if verts is None:
                raise InputError("mesh must be a trimesh.Trimesh or a (vertices, faces) pair")
        self.vertices0 = _frozen(np.ascontiguousarray(check_shape("mesh vertices", verts,
                                                                  (-1, 3)), dtype=float))
        if not np.all(np.isfinite(self.vertices0)):
            raise InputError("mesh vertices must be finite; vertex "
                             f"{int(np.flatnonzero(~np.isfinite(self.vertices0).all(1))[0])} "
                             "is not")
        faces = np.asarray(faces)
        if faces.ndim != 2 or faces.shape[1] != 3 or faces.shape[0] == 0:
            raise InputError(f"mesh faces must have shape Nx3 with N >= 1; got {faces.shape}")
        if faces.min() < 0 or faces.max() >= len(self.vertices0):
            raise InputError(f"mesh faces index vertices outside [0, {len(self.vertices0) - 1}]")
        self.faces = _frozen(np.ascontiguousarray(faces, dtype=np.int64))
        a, b, c = (self.vertices0[self.faces[:, k]] for k in range(3))
        area = 0.5 * np.linalg.norm(np.cross(b - a, c - a), axis=1)
        if np.any(area <= 0):
            raise InputError(f"mesh face {int(np.flatnonzero(area <= 0)[0])} is degenerate "
                             "(zero area)")
        self.centroid0 = _frozen(self.vertices0.mean(axis=0))

    @property
    def vertices(self) -> np.ndarray:
        """Vertex positions now (m)."""
        return self.vertices0 + self.offset

    @property
    def reference_point(self) -> np.ndarray:
        return self.centroid0 + self.offset

    @property
    def n_faces(self) -> int:
        return int(self.faces.shape[0])

    @classmethod
    def from_file(cls, path, scale: float = 1.0, **kw) -> MeshWall:
        """Load any mesh format trimesh reads (STL, OBJ, PLY...), scaled by ``scale``."""
        import trimesh

        mesh = trimesh.load(path, force="mesh")
        mesh.apply_scale(float(check_range("scale", scale, 0.0, None, low_inclusive=False)))
        return cls(mesh, **kw)

    @classmethod
    def box(cls, extents, center=(0.0, 0.0, 0.0), **kw) -> MeshWall:
        """Closed box of the given ``extents`` (m) centred at ``center``: the vertices
        and triangles of ``trimesh.creation.box``, built without importing trimesh."""
        ext = check_shape("box extents", extents, (3,))
        check_range("box extents", ext, 0.0, None, low_inclusive=False)
        c = check_shape("box center", center, (3,))
        check_range("box center", c)
        return cls((_BOX_CORNERS * ext + c, _BOX_FACES.copy()), **kw)

    @classmethod
    def cylinder(cls, radius: float, height: float, center=(0.0, 0.0, 0.0),
                 sections: int = 64, capped: bool = True, **kw) -> MeshWall:
        """Cylinder along z (a mould); ``capped=False`` drops the end caps (a tube)."""
        import trimesh

        check_range("cylinder radius", radius, 0.0, None, low_inclusive=False)
        check_range("cylinder height", height, 0.0, None, low_inclusive=False)
        if int(sections) < 3:
            raise InputError(f"sections = {sections} is outside the allowed range [3, inf)")
        mesh = trimesh.creation.cylinder(radius=radius, height=height, sections=int(sections))
        mesh.apply_translation(np.asarray(center, float))
        if not capped:
            nz = mesh.face_normals[:, 2]
            mesh.update_faces(np.abs(nz) < 0.5)
            mesh.remove_unreferenced_vertices()
        return cls(mesh, **kw)


def mesh_topology(faces: np.ndarray, n_vertices: int):
    """Global edge ids per face and the triangles sharing each edge and each vertex.

    Returns ``face_edges (nf, 3)`` (edge k joins local vertices k and k+1),
    ``edge_ptr, edge_tris`` and ``vert_ptr, vert_tris`` (CSR lists).
    """
    nf = faces.shape[0]
    e = np.stack([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]], axis=1).reshape(-1, 2)
    e = np.sort(e, axis=1)
    _, inv = np.unique(e[:, 0] * n_vertices + e[:, 1], return_inverse=True)
    face_edges = inv.reshape(nf, 3).astype(np.int64)
    tri_of = np.repeat(np.arange(nf), 3)

    def csr(keys, n):
        order = np.argsort(keys, kind="stable")
        ptr = np.zeros(n + 1, np.int64)
        np.cumsum(np.bincount(keys, minlength=n), out=ptr[1:])
        return ptr, tri_of[order].astype(np.int64)

    edge_ptr, edge_tris = csr(face_edges.ravel(), int(inv.max()) + 1)
    vert_ptr, vert_tris = csr(faces.ravel().astype(np.int64), n_vertices)
    return face_edges, edge_ptr, edge_tris, vert_ptr, vert_tris
