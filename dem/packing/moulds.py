"""Moulds: the closed regions that packers fill (cylinder, box, any closed triangle mesh).

Every mould answers the same questions, vectorised over points:

- :meth:`Mould.wall_distance` -- signed distance to the wall (m, positive inside)
  and the unit inward normal of the nearest wall point;
- :meth:`Mould.contains` and :meth:`Mould.sample` (uniform points inside);
- :attr:`Mould.volume` (m^3) and :attr:`Mould.bounds` (m).

The cylinder and the box use exact analytic distances (microseconds per thousand
points). :class:`MeshMould` accepts any closed (watertight) ``trimesh.Trimesh``;
its distance kernel bins the triangles on a grid once and signs the distance with
angle-weighted pseudo-normals (Baerentzen and Aanaes, 2005), so a query costs a few
point-triangle tests. That kernel answers exactly for points within ``band`` (m) of
the wall; farther points only learn that they are at least ``band`` away.
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod

import numba as nb
import numpy as np

from ..errors import InputError
from ..registry import lookup, register
from ..validation import check_positive, check_range, check_shape


class Mould(ABC):
    """A closed region of space (SI units: m)."""

    #: registry name used in saved specimens
    kind: str = "mould"

    @property
    @abstractmethod
    def volume(self) -> float:
        """Enclosed volume (m^3)."""

    @property
    @abstractmethod
    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """Axis-aligned bounding box ``(lo, hi)`` (m)."""

    @abstractmethod
    def wall_distance(self, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Signed distance to the wall (m, > 0 inside) and unit inward normals, (n,), (n, 3)."""

    @abstractmethod
    def to_dict(self) -> dict:
        """Description from which :func:`mould_from_dict` rebuilds the mould."""

    def near_wall_distance(self, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Like :meth:`wall_distance` for points known to be inside; may answer only
        "at least this far" for points deep inside (the mesh mould does)."""
        return self.wall_distance(points)

    def contains(self, points: np.ndarray) -> np.ndarray:
        """True for points strictly inside."""
        return self.wall_distance(np.atleast_2d(points))[0] > 0.0

    def sample(self, n: int, rng: np.random.Generator) -> np.ndarray:
        """``n`` points uniformly distributed inside (rejection from the bounding box)."""
        lo, hi = self.bounds
        frac = self.volume / float(np.prod(hi - lo))
        out = np.empty((0, 3))
        while out.shape[0] < n:
            m = int(1.2 * (n - out.shape[0]) / frac) + 16
            p = lo + (hi - lo) * rng.random((m, 3))
            out = np.vstack([out, p[self.contains(p)]])
        return out[:n]

    def describe(self) -> str:
        """One-line human description."""
        lo, hi = self.bounds
        size = " x ".join(f"{1e3 * s:.4g}" for s in hi - lo)
        return f"{self.kind} mould, bounding box {size} mm, volume {self.volume:.6g} m^3"


# --------------------------------------------------------------------------- box
class BoxMould(Mould):
    """Axis-aligned box from ``lo`` to ``hi`` (m)."""

    kind = "box"

    def __init__(self, lo, hi):
        self.lo = check_shape("box lo", lo, (3,)).copy()
        self.hi = check_shape("box hi", hi, (3,)).copy()
        check_range("box hi", self.hi)
        check_range("box lo", self.lo)
        if np.any(self.hi <= self.lo):
            k = int(np.flatnonzero(self.hi <= self.lo)[0])
            raise InputError(f"box hi[{k}] = {self.hi[k]:g} must exceed lo[{k}] = "
                             f"{self.lo[k]:g} (an empty mould)")

    @classmethod
    def from_size(cls, size, centre=(0.0, 0.0, 0.0)) -> BoxMould:
        """Box of edge lengths ``size`` (m) about ``centre``."""
        size = check_positive("box size", np.broadcast_to(np.asarray(size, float), (3,)))
        c = check_shape("box centre", centre, (3,))
        return cls(c - size / 2, c + size / 2)

    @property
    def volume(self) -> float:
        return float(np.prod(self.hi - self.lo))

    @property
    def bounds(self):
        return self.lo.copy(), self.hi.copy()

    def wall_distance(self, points):
        p = np.atleast_2d(np.asarray(points, float))
        below, above = p - self.lo, self.hi - p  # (n, 3) distances to the six faces
        face = np.concatenate([below, above], axis=1)
        k = np.argmin(face, axis=1)
        d_in = face[np.arange(p.shape[0]), k]
        normal = np.zeros_like(p)
        normal[np.arange(p.shape[0]), k % 3] = np.where(k < 3, 1.0, -1.0)
        # outside: Euclidean distance to the box, normal pointing back in
        v = p - np.clip(p, self.lo, self.hi)  # from the nearest box point to p
        d_out = np.linalg.norm(v, axis=1)
        out = d_out > 0.0
        if out.any():
            normal[out] = -v[out] / d_out[out, None]
        return np.where(out, -d_out, d_in), normal

    def sample(self, n, rng):
        return self.lo + (self.hi - self.lo) * rng.random((int(n), 3))

    def to_dict(self):
        return {"kind": self.kind, "lo": self.lo.tolist(), "hi": self.hi.tolist()}


# --------------------------------------------------------------------------- cylinder
@nb.njit(cache=True)
def _cylinder_distance(points, base, R, H, dist, normal):
    """Exact signed distance (> 0 inside) to an upright cylinder and the inward normal."""
    for q in range(points.shape[0]):
        x = points[q, 0] - base[0]
        y = points[q, 1] - base[1]
        z = points[q, 2] - base[2]
        rho = math.sqrt(x * x + y * y)
        if rho > 0.0:
            ex, ey = x / rho, y / rho
        else:
            ex, ey = 1.0, 0.0  # any radial direction on the axis
        dr = R - rho  # > 0 inside the curved wall
        if z <= H - z:
            dz, ez = z, 1.0  # nearer the bottom: inward is +z
        else:
            dz, ez = H - z, -1.0
        if dr >= 0.0 and dz >= 0.0:
            if dr <= dz:
                dist[q] = dr
                normal[q, 0], normal[q, 1], normal[q, 2] = -ex, -ey, 0.0
            else:
                dist[q] = dz
                normal[q, 0], normal[q, 1], normal[q, 2] = 0.0, 0.0, ez
        else:  # outside: distance to the rectangle in the (rho, z) half-plane
            xr = max(-dr, 0.0)
            xz = max(-dz, 0.0)
            d = math.sqrt(xr * xr + xz * xz)
            dist[q] = -d
            normal[q, 0] = -xr * ex / d
            normal[q, 1] = -xr * ey / d
            normal[q, 2] = xz * ez / d


class CylinderMould(Mould):
    """Upright circular cylinder: ``diameter`` and ``height`` (m), axis along z,
    base centred at ``base`` (default the origin, so it spans ``0 <= z <= height``)."""

    kind = "cylinder"

    def __init__(self, diameter: float, height: float, base=(0.0, 0.0, 0.0)):
        self.diameter = float(check_positive("cylinder diameter", diameter))
        self.height = float(check_positive("cylinder height", height))
        self.base = check_shape("cylinder base", base, (3,)).copy()
        check_range("cylinder base", self.base)

    @property
    def radius(self) -> float:
        return 0.5 * self.diameter

    @property
    def volume(self) -> float:
        return math.pi * self.radius**2 * self.height

    @property
    def bounds(self):
        r = self.radius
        lo = self.base + np.array([-r, -r, 0.0])
        return lo, self.base + np.array([r, r, self.height])

    def wall_distance(self, points):
        p = np.ascontiguousarray(np.atleast_2d(np.asarray(points, float)))
        dist = np.empty(p.shape[0])
        normal = np.empty_like(p)
        _cylinder_distance(p, self.base, self.radius, self.height, dist, normal)
        return dist, normal

    def sample(self, n, rng):
        n = int(n)
        rho = self.radius * np.sqrt(rng.random(n))
        th = 2.0 * math.pi * rng.random(n)
        z = self.height * rng.random(n)
        return self.base + np.column_stack([rho * np.cos(th), rho * np.sin(th), z])

    def to_dict(self):
        return {"kind": self.kind, "diameter": self.diameter, "height": self.height,
                "base": self.base.tolist()}

    def describe(self) -> str:
        return (f"cylinder mould {1e3 * self.diameter:.4g} mm x {1e3 * self.height:.4g} mm, "
                f"volume {self.volume:.6g} m^3")


# --------------------------------------------------------------------------- mesh
@nb.njit(cache=True, inline="always")
def _closest_on_triangle(p, a, b, c):
    """Closest point on triangle abc to p (Ericson, Real-Time Collision Detection 5.1.5).

    Returns the point and the feature: 0 face, 1/2/3 vertex a/b/c, 4/5/6 edge ab/bc/ca.
    """
    ab = b - a
    ac = c - a
    ap = p - a
    d1 = ab @ ap
    d2 = ac @ ap
    if d1 <= 0.0 and d2 <= 0.0:
        return a, 1
    bp = p - b
    d3 = ab @ bp
    d4 = ac @ bp
    if d3 >= 0.0 and d4 <= d3:
        return b, 2
    vc = d1 * d4 - d3 * d2
    if vc <= 0.0 and d1 >= 0.0 and d3 <= 0.0:
        v = d1 / (d1 - d3)
        return a + v * ab, 4
    cp = p - c
    d5 = ab @ cp
    d6 = ac @ cp
    if d6 >= 0.0 and d5 <= d6:
        return c, 3
    vb = d5 * d2 - d1 * d6
    if vb <= 0.0 and d2 >= 0.0 and d6 <= 0.0:
        w = d2 / (d2 - d6)
        return a + w * ac, 6
    va = d3 * d6 - d5 * d4
    if va <= 0.0 and (d4 - d3) >= 0.0 and (d5 - d6) >= 0.0:
        w = (d4 - d3) / ((d4 - d3) + (d5 - d6))
        return b + w * (c - b), 5
    denom = 1.0 / (va + vb + vc)
    v = vb * denom
    w = vc * denom
    return a + ab * v + ac * w, 0


@nb.njit(cache=True)
def _mesh_distance(points, tri, fnorm, enorm, vnorm, fedge, fvert, lo, h, dims, start, items,
                   band, dist, normal):
    """Signed distance (> 0 inside) and inward normal of each point, from the triangle bins.

    Points with no triangle within ``band`` get ``dist = band`` (at least that far inside,
    or outside: the caller knows which) and a zero normal.
    """
    n = points.shape[0]
    for q in range(n):
        p = points[q]
        cx = int(math.floor((p[0] - lo[0]) / h))
        cy = int(math.floor((p[1] - lo[1]) / h))
        cz = int(math.floor((p[2] - lo[2]) / h))
        best = np.inf
        sgn_n = np.zeros(3)
        cp = np.zeros(3)
        if 0 <= cx < dims[0] and 0 <= cy < dims[1] and 0 <= cz < dims[2]:
            cell = (cx * dims[1] + cy) * dims[2] + cz
            for k in range(start[cell], start[cell + 1]):
                t = items[k]
                x, feat = _closest_on_triangle(p, tri[t, 0], tri[t, 1], tri[t, 2])
                dd = p - x
                d2 = dd @ dd
                if d2 < best:
                    best = d2
                    cp[:] = x
                    if feat == 0:
                        sgn_n[:] = fnorm[t]
                    elif feat <= 3:
                        sgn_n[:] = vnorm[fvert[t, feat - 1]]
                    else:
                        sgn_n[:] = enorm[fedge[t, feat - 4]]
        if best == np.inf or math.sqrt(best) > band:
            dist[q] = band
            normal[q, 0] = 0.0
            normal[q, 1] = 0.0
            normal[q, 2] = 0.0
            continue
        d = math.sqrt(best)
        dv = p - cp
        if d > 0.0:
            u = dv / d
            if (dv @ sgn_n) > 0.0:  # pseudo-normals point outwards: p is outside
                dist[q] = -d
                normal[q] = -u
            else:
                dist[q] = d
                normal[q] = u
        else:  # on the wall
            dist[q] = 0.0
            normal[q] = -sgn_n / math.sqrt(sgn_n @ sgn_n)


class MeshMould(Mould):
    """Any closed, consistently oriented triangle mesh (``trimesh.Trimesh``), in metres.

    ``band`` (m) is the distance within which :meth:`wall_distance` is exact (default:
    5 % of the largest bounding-box edge); packers raise it to their largest radius.
    """

    kind = "mesh"

    def __init__(self, mesh, band: float | None = None):
        import trimesh

        if not isinstance(mesh, trimesh.Trimesh):
            raise InputError(f"mesh must be a trimesh.Trimesh; got {type(mesh).__name__}")
        if len(mesh.faces) == 0:
            raise InputError("mesh has no faces (an empty mould)")
        if not mesh.is_watertight:
            raise InputError("mesh is not closed (watertight): a mould must enclose a volume")
        mesh = mesh.copy()
        if mesh.volume < 0:
            mesh.invert()
        if not mesh.volume > 0:
            raise InputError(f"mesh volume = {mesh.volume:g} m^3 must be > 0 (an empty mould)")
        self.mesh = mesh
        ext = float(np.max(mesh.bounds[1] - mesh.bounds[0]))
        self._band = 0.0
        self.set_band(0.05 * ext if band is None else band)

    # -- geometry tables ---------------------------------------------------------------
    def set_band(self, band: float) -> None:
        """Rebuild the triangle bins so distances are exact within ``band`` (m)."""
        band = float(check_positive("mesh band", band))
        if band <= self._band:
            return
        m = self.mesh
        tri = np.ascontiguousarray(m.triangles, dtype=float)
        fn = np.ascontiguousarray(m.face_normals, dtype=float)
        # edge pseudo-normal: sum of the two adjacent face normals
        fedge = np.ascontiguousarray(m.faces_unique_edges, dtype=np.int64)
        en = np.zeros((len(m.edges_unique), 3))
        for k in range(3):
            np.add.at(en, fedge[:, k], fn)
        # vertex pseudo-normal: angle-weighted sum of incident face normals
        vn = np.zeros((len(m.vertices), 3))
        ang = m.face_angles
        for k in range(3):
            np.add.at(vn, m.faces[:, k], fn * ang[:, k, None])
        # trimesh's faces_unique_edges order is (v0 v1), (v1 v2), (v2 v0)
        lo = m.bounds[0] - band
        hi = m.bounds[1] + band
        h = max(band, float(np.max(hi - lo)) / 128.0)
        dims = np.maximum(np.ceil((hi - lo) / h).astype(np.int64), 1)
        tlo = np.floor((tri.min(axis=1) - band - lo) / h).astype(np.int64)
        thi = np.floor((tri.max(axis=1) + band - lo) / h).astype(np.int64)
        tlo = np.clip(tlo, 0, dims - 1)
        thi = np.clip(thi, 0, dims - 1)
        cells, owners = [], []
        for t in range(len(tri)):  # once per mould, not per step
            gx, gy, gz = np.meshgrid(*[np.arange(tlo[t, k], thi[t, k] + 1) for k in range(3)],
                                     indexing="ij")
            c = ((gx * dims[1] + gy) * dims[2] + gz).ravel()
            cells.append(c)
            owners.append(np.full(c.size, t, np.int64))
        cells = np.concatenate(cells)
        owners = np.concatenate(owners)
        order = np.argsort(cells, kind="stable")
        start = np.zeros(int(np.prod(dims)) + 1, np.int64)
        np.cumsum(np.bincount(cells, minlength=int(np.prod(dims))), out=start[1:])
        self._tables = (tri, fn, en, vn, fedge, np.ascontiguousarray(m.faces, dtype=np.int64),
                        lo, h, dims, start, np.ascontiguousarray(owners[order]))
        self._band = band

    @property
    def band(self) -> float:
        return self._band

    @property
    def volume(self) -> float:
        return float(self.mesh.volume)

    @property
    def bounds(self):
        return self.mesh.bounds[0].copy(), self.mesh.bounds[1].copy()

    def near_wall_distance(self, points):
        """Exact within :attr:`band` of the wall; ``+band`` and a zero normal elsewhere
        (points known to be inside: no ray test)."""
        p = np.ascontiguousarray(np.atleast_2d(np.asarray(points, float)))
        dist = np.empty(p.shape[0])
        normal = np.empty_like(p)
        _mesh_distance(p, *self._tables, self._band, dist, normal)
        return dist, normal

    def wall_distance(self, points):
        """Exact within :attr:`band` of the wall; elsewhere ``+band`` inside and ``-band``
        outside, with a zero normal."""
        p = np.ascontiguousarray(np.atleast_2d(np.asarray(points, float)))
        dist, normal = self.near_wall_distance(p)
        far = normal[:, 0] == 0.0
        far &= normal[:, 1] == 0.0
        far &= normal[:, 2] == 0.0
        if far.any():
            inside = self.mesh.contains(p[far])
            dist[far] = np.where(inside, self._band, -self._band)
        return dist, normal

    def contains(self, points):
        return self.mesh.contains(np.atleast_2d(np.asarray(points, float)))

    def to_dict(self):
        return {"kind": self.kind, "vertices": np.asarray(self.mesh.vertices).tolist(),
                "faces": np.asarray(self.mesh.faces).tolist(), "band": self._band}


def _mesh_from_dict(desc: dict) -> Mould:
    import trimesh

    mesh = trimesh.Trimesh(np.asarray(desc["vertices"], float),
                           np.asarray(desc["faces"], np.int64), process=False)
    return MeshMould(mesh, band=desc.get("band"))


register("mould", "box", lambda desc: BoxMould(desc["lo"], desc["hi"]))
register("mould", "cylinder",
         lambda desc: CylinderMould(desc["diameter"], desc["height"], desc["base"]))
register("mould", "mesh", _mesh_from_dict)


def mould_from_dict(desc: dict) -> Mould:
    """Rebuild a mould from :meth:`Mould.to_dict`: the registered mould factory named by
    its ``kind`` (:mod:`dem.registry`; a user's mould registers ``register("mould", name,
    factory)``)."""
    return lookup("mould", desc.get("kind"), "mould kind")(desc)
