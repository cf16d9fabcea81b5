"""Solid fraction against the distance from a cylinder's walls: the layers a mould leaves.

A mould orders the spheres next to it: the first layer lies flat against the wall, and
the solid fraction oscillates over a few diameters before it settles at the bulk's. The
profile is measured by Monte Carlo, uniform points in shells at a given distance from
the curved wall (away from the ends) or from the end faces (away from the curved wall),
counted when inside a sphere; each bin's standard error is ``sqrt(phi (1 - phi) / N)``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from ..validation import check_range
from .base import Packing
from .moulds import CylinderMould
from .statistics import covered


@dataclass(frozen=True)
class WallProfile:
    """Solid fraction (0-1) per bin of distance from a cylinder's walls (m)."""

    edges: np.ndarray  # bin edges, distance from the wall (m)
    lateral: np.ndarray  # from the curved wall, farther than edges[-1] from the ends
    ends: np.ndarray  # from the two end faces, farther than edges[-1] from the curved wall
    bulk: float  # farther than edges[-1] from every wall
    error: float  # the largest standard error of a bin (fraction)
    r_mean: float  # the packing's mean particle radius (m)
    radius: float  # the cylinder's radius (m)

    def to_dict(self) -> dict:
        """The profile as JSON-ready numbers; :meth:`from_dict` reads it back exactly."""
        return {"edges_m": self.edges.tolist(), "lateral": self.lateral.tolist(),
                "ends": self.ends.tolist(), "bulk": self.bulk, "error": self.error,
                "r_mean_m": self.r_mean, "radius_m": self.radius}

    @classmethod
    def from_dict(cls, d: dict) -> WallProfile:
        """The profile :meth:`to_dict` wrote."""
        return cls(np.array(d["edges_m"], float), np.array(d["lateral"], float),
                   np.array(d["ends"], float), float(d["bulk"]), float(d["error"]),
                   float(d["r_mean_m"]), float(d["radius_m"]))

    @property
    def distance(self) -> np.ndarray:
        """Bin centres (m)."""
        return 0.5 * (self.edges[1:] + self.edges[:-1])

    def layer(self, depth: float, which: str = "lateral") -> float:
        """Mean solid fraction within ``depth`` (m, at most the profile's) of the wall
        (``"lateral"`` or ``"ends"``): the profile, constant over each bin, integrated over
        the volume (each bin's ring of the side wall, or slab at the ends)."""
        if which not in ("lateral", "ends"):
            raise InputError(f"which = {which!r} is not one of ('lateral', 'ends')")
        check_range("depth", depth, 0.0, float(self.edges[-1]), low_inclusive=False)
        a = self.edges[:-1]
        b = np.maximum(np.minimum(self.edges[1:], depth), a)
        if which == "lateral":  # a ring's volume goes as (R - a)^2 - (R - b)^2
            w = (self.radius - a) ** 2 - (self.radius - b) ** 2
        else:
            w = b - a
        return float(np.sum(getattr(self, which) * w) / w.sum())


def wall_profile(packing: Packing, depth: float | None = None, bins: int = 24, *,
                 samples_per_bin: int = 100_000, seed: int = 0) -> WallProfile:
    """The solid fraction of ``packing`` (in a :class:`CylinderMould`) against the
    distance from its walls, in ``bins`` bins out to ``depth`` (m; default four mean
    particle diameters, at most half the radius), and in the core beyond."""
    mould = packing.mould
    if not isinstance(mould, CylinderMould):
        raise InputError(f"wall_profile needs a CylinderMould; got {type(mould).__name__}")
    r_mean = float(np.mean(packing.radii))
    R, H = mould.radius, mould.height
    depth = min(8.0 * r_mean, 0.5 * R, 0.25 * H) if depth is None else float(depth)
    check_range("depth", depth, 0.0, 0.9 * min(R, 0.5 * H), low_inclusive=False)
    bins = int(check_range("bins", bins, 1, 10_000))
    n = int(check_range("samples_per_bin", samples_per_bin, 100, None))
    rng = np.random.default_rng(seed)
    edges = np.linspace(0.0, depth, bins + 1)
    pos, rad = packing.positions, packing.radii
    base = mould.base

    def fraction(rho_lo: float, rho_hi: float, z_lo: float, z_hi: float) -> float:
        rho = np.sqrt(rng.uniform(rho_lo**2, rho_hi**2, n))  # uniform in the shell's volume
        th = rng.uniform(0.0, 2.0 * math.pi, n)
        z = rng.uniform(z_lo, z_hi, n)
        pts = base + np.column_stack([rho * np.cos(th), rho * np.sin(th), z])
        return float(covered(pts, pos, rad).mean())

    lateral = np.array([fraction(R - b, R - a, depth, H - depth)
                        for a, b in zip(edges[:-1], edges[1:])])
    ends = np.empty(bins)
    for k, (a, b) in enumerate(zip(edges[:-1], edges[1:])):  # both faces, half each
        lo = fraction(0.0, R - depth, a, b)
        hi = fraction(0.0, R - depth, H - b, H - a)
        ends[k] = 0.5 * (lo + hi)
    bulk = fraction(0.0, R - depth, depth, H - depth)
    phis = np.concatenate([lateral, ends, [bulk]])
    error = float(np.max(np.sqrt(phis * (1.0 - phis) / n)))
    return WallProfile(edges, lateral, ends, bulk, error, r_mean, R)
