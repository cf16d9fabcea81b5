"""Benchmark scenes: bonded specimens of a chosen size, built without a packer.

A jittered face-centred cubic lattice of equal spheres in a cylinder (height twice the
diameter, like the reference specimen), bonded to every neighbour within a cutoff, gives
about the reference cylinder's ratio of bonds to particles (4.8). Particle order can be
the lattice order (good locality), shuffled (what a random packer hands over), or
Morton-sorted.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.spatial import cKDTree

import dem

RADIUS = 1.0e-3  # m
DENSITY = 2500.0  # kg/m^3
E_BOND = 30.0e9  # Pa
NU_BOND = 0.2


def fcc_cylinder(n_target: int, *, jitter: float = 0.02, seed: int = 0,
                 order: str = "lattice", bond_order: str = "sorted"
                 ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """About ``n_target`` sphere centres (m) in a cylinder of height 2 D, and bond pairs.

    ``order`` is ``"lattice"``, ``"shuffled"`` or ``"morton"``; ``bond_order`` is
    ``"sorted"`` (by lower then upper end, as :func:`dem.bond_pairs` hands them over) or
    ``"shuffled"``. Returns ``(pos, i, j)``.
    """
    spacing = 2.0 * RADIUS
    # fcc solid fraction 0.74: n = 0.74 V / (4/3 pi r^3), V = pi R^2 4 R
    vol = n_target * (4.0 / 3.0) * math.pi * RADIUS**3 / 0.7405
    rc = (vol / (4.0 * math.pi)) ** (1.0 / 3.0)
    a = spacing * math.sqrt(2.0)
    m = int(math.ceil(rc / a)) + 1
    g = np.arange(-m, m + 1)
    base = np.array([[0, 0, 0], [0.5, 0.5, 0], [0.5, 0, 0.5], [0, 0.5, 0.5]])
    mz = int(math.ceil(2 * rc / a)) + 1
    cells = np.stack(np.meshgrid(g, g, np.arange(-mz, mz + 1), indexing="ij"), -1).reshape(-1, 3)
    pts = ((cells[:, None, :] + base[None]) * a).reshape(-1, 3)
    keep = ((pts[:, 0] ** 2 + pts[:, 1] ** 2 <= (rc - RADIUS) ** 2)
            & (np.abs(pts[:, 2]) <= 2 * rc - RADIUS))
    pts = pts[keep]
    rng = np.random.default_rng(seed)
    pts = pts + jitter * spacing * rng.standard_normal(pts.shape)
    if order == "shuffled":
        pts = pts[rng.permutation(len(pts))]
    elif order == "morton":
        pts = pts[dem.morton_order(pts)] if hasattr(dem, "morton_order") else pts
    pairs = cKDTree(pts).query_pairs(spacing * (1.0 + 4 * jitter), output_type="ndarray")
    i, j = pairs.min(axis=1), pairs.max(axis=1)
    order = np.lexsort((j, i)) if bond_order == "sorted" else rng.permutation(i.size)
    return pts, i[order].astype(np.int64), j[order].astype(np.int64)


def bonded_specimen(n_target: int, *, formulation: str = "corotational", order: str = "lattice",
                    perturb: float = 1e-4, seed: int = 0, damping: float = 0.0,
                    bond_order: str = "sorted"):
    """A :class:`dem.Simulation` of an fcc cylinder, TBBM-bonded, with its bonds slightly
    deformed (random end rotations and displacements of relative size ``perturb``) so the
    kernels take their general (non-zero angle) paths. Returns ``(sim, law)``."""
    pos, i, j = fcc_cylinder(n_target, seed=seed, order=order, bond_order=bond_order)
    st = dem.ParticleState(pos, radius=RADIUS, density=DENSITY)
    sim = dem.Simulation(st, damping=damping)
    law = sim.add_bonds(i, j, dem.TimoshenkoBond(E=E_BOND, nu=NU_BOND, radius_multiplier=0.5,
                                                  formulation=formulation, breakable=False))
    rng = np.random.default_rng(seed + 1)
    st.pos += perturb * RADIUS * rng.standard_normal(st.pos.shape)
    st.quat[:] = dem.quaternion.rotvec_to_quat(perturb * rng.standard_normal((st.n, 3)))
    st.omega[:] = perturb * rng.standard_normal((st.n, 3))
    return sim, law
