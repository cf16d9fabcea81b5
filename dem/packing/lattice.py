"""Regular-lattice packer: equal spheres on a simple cubic, fcc or hcp lattice in a mould.

Touching neighbours sit ``spacing`` apart (default ``2 r``): 6 of them in simple
cubic (solid fraction pi/6 = 0.524 in the bulk), 12 in fcc and hcp (pi/sqrt(18) =
0.740). Only spheres wholly inside the mould are kept. Quick to make and exactly
known, for tests.
"""

from __future__ import annotations

import math

import numpy as np

from ..errors import InputError
from ..validation import check_positive, check_shape
from .base import Packer
from .moulds import MeshMould, Mould

KINDS = ("sc", "fcc", "hcp")


def lattice_points(kind: str, spacing: float, lo, hi, origin) -> np.ndarray:
    """Lattice sites of ``kind`` with nearest-neighbour distance ``spacing`` (m) covering the
    box ``[lo, hi]``, one site at ``origin``."""
    lo, hi, origin = (np.asarray(v, float) for v in (lo, hi, origin))
    if kind == "sc":
        cell = np.eye(3) * spacing
        basis = np.zeros((1, 3))
    elif kind == "fcc":
        a = spacing * math.sqrt(2.0)
        cell = np.eye(3) * a
        basis = np.array([[0, 0, 0], [0.5, 0.5, 0], [0.5, 0, 0.5], [0, 0.5, 0.5]]) * a
    elif kind == "hcp":
        c = spacing * math.sqrt(8.0 / 3.0)
        cell = np.array([[spacing, 0, 0], [0.5 * spacing, 0.5 * math.sqrt(3) * spacing, 0],
                         [0, 0, c]])
        basis = np.array([[0, 0, 0], [0.5 * spacing, spacing / (2 * math.sqrt(3)), 0.5 * c]])
    else:
        raise InputError(f"lattice kind = {kind!r} is not one of {KINDS}")
    inv = np.linalg.inv(cell.T)
    corners = np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1])
                        for z in (lo[2], hi[2])]) - origin
    frac = corners @ inv.T
    kmin = np.floor(frac.min(axis=0)).astype(int) - 1
    kmax = np.ceil(frac.max(axis=0)).astype(int) + 1
    g = np.stack(np.meshgrid(*[np.arange(kmin[d], kmax[d] + 1) for d in range(3)],
                             indexing="ij"), axis=-1).reshape(-1, 3)
    pts = (g @ cell)[:, None, :] + basis[None, :, :]
    pts = pts.reshape(-1, 3) + origin
    inside = np.all((pts >= lo) & (pts <= hi), axis=1)
    return pts[inside]


class LatticePacker(Packer):
    """Equal spheres of ``radius`` (m) on a ``kind`` lattice (``"sc"``, ``"fcc"``, ``"hcp"``).

    ``spacing`` (m, default ``2 radius``) is the nearest-neighbour distance; ``origin``
    (m) a lattice site (default the mould's bounding-box centre). The seed is unused.
    """

    name = "lattice"

    def __init__(self, radius: float, kind: str = "fcc", spacing: float | None = None,
                 origin=None):
        self.radius = float(check_positive("radius", radius))
        if kind not in KINDS:
            raise InputError(f"lattice kind = {kind!r} is not one of {KINDS}")
        self.kind = kind
        self.spacing = float(check_positive("spacing", 2.0 * self.radius if spacing is None
                                            else spacing))
        self.origin = None if origin is None else check_shape("origin", origin, (3,))

    def parameters(self) -> dict:
        return {"radius": self.radius, "kind": self.kind, "spacing": self.spacing,
                "origin": None if self.origin is None else self.origin.tolist()}

    def _pack(self, mould: Mould, rng: np.random.Generator):
        lo, hi = mould.bounds
        if isinstance(mould, MeshMould):
            mould.set_band(2.0 * self.radius)
        origin = 0.5 * (lo + hi) if self.origin is None else self.origin
        pts = lattice_points(self.kind, self.spacing, lo, hi, origin)
        if pts.shape[0]:
            dw, _ = mould.wall_distance(pts)
            pts = pts[dw >= self.radius * (1.0 - 1e-9)]
        return (np.ascontiguousarray(pts), np.full(pts.shape[0], self.radius),
                {"sites": int(pts.shape[0])})
