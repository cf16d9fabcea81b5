"""Packing statistics: porosity, coordination, dispersion factor, size and orientation.

Porosity ``n = 1 - V_s / V_mould`` with the solid volume ``V_s`` of the union of
the spheres inside the mould, by one of two methods:

``"analytic"`` (default)
    ``V_s = sum(4/3 pi r^3) - sum(lens volumes of overlapping pairs)
    - sum(caps beyond the wall)``. Pair lenses are exact; triple overlaps are
    neglected (with overlaps of a few per cent of a radius they are nil); the cap
    beyond the wall is that of the tangent plane at the nearest wall point, exact
    for flat walls, and for a curved wall of radius R off by O(r/R) of the cap.
``"monte_carlo"``
    Uniform points in the mould, counted when inside any sphere (exact test
    over a cell list). Its standard error ``sqrt(phi (1 - phi) / N)`` is returned.

Coordination number at a contact radius multiplier eta: the mean number of
partners with ``|x_i - x_j| <= eta (r_i + r_j)``, i.e. ``2 n_pairs / n``; at
eta = 1 these are touching or overlapping pairs, at the bonding eta it is the
thesis' "bonds per particle" (9.58 at eta 1.2 and 8.23 at eta 1.1 on the
reference specimen).

Dispersion factor ``df = (r_max - r_min) / r_mean`` (thesis Eq. 4.12, after
Andre et al., 2012): it gives 0.81 for each of the thesis' three specimens
(1.28-3.02 mm, mean 2.14; 1.61-3.80, 2.70; 1.15-2.71, 1.92), as Table 4.2 states.

Isotropy: the fabric tensor ``F = <n n>`` over contact normals has eigenvalues
1/3, 1/3, 1/3 for an isotropic network; ``anisotropy = lambda_max - lambda_min``.
Orientation histograms are the thesis' Figure 4.11: the angle of each contact
normal projected on the XY, XZ and YZ planes, folded to [0, 180) degrees.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field

import numba as nb
import numpy as np

from ..bonding import bond_pairs
from ..errors import InputError
from ..validation import check_positive, check_range, check_shape
from .moulds import Mould
from .neighbours import bin_by_cell, neighbour_list, pairs_from_csr

PLANES = {"XY": (0, 1), "XZ": (0, 2), "YZ": (1, 2)}


# --------------------------------------------------------------------------- volumes
def lens_volume(r1, r2, d) -> np.ndarray:
    """Volume (m^3) common to two spheres of radii ``r1``, ``r2`` (m) at centre distance ``d``."""
    r1, r2, d = np.broadcast_arrays(np.asarray(r1, float), np.asarray(r2, float),
                                    np.asarray(d, float))
    out = np.zeros(r1.shape)
    rs = np.minimum(r1, r2)
    inside = d <= np.abs(r1 - r2)
    out[inside] = 4.0 / 3.0 * np.pi * rs[inside] ** 3
    part = (~inside) & (d < r1 + r2)
    a, b, s = r1[part], r2[part], d[part]
    out[part] = (np.pi * (a + b - s) ** 2
                 * (s * s + 2 * s * b - 3 * b * b + 2 * s * a + 6 * a * b - 3 * a * a)
                 / (12.0 * s))
    return out


def cap_volume(r, h) -> np.ndarray:
    """Volume (m^3) of the cap of height ``h`` (m, clipped to [0, 2r]) of a sphere of radius r."""
    r = np.asarray(r, float)
    h = np.clip(np.asarray(h, float), 0.0, 2.0 * r)
    return np.pi * h * h * (3.0 * r - h) / 3.0


@nb.njit(cache=True, parallel=True)
def _covered(points, pos, radius, lo, h, dims, cell_start, order):
    n = points.shape[0]
    hit = np.zeros(n, np.bool_)
    for q in nb.prange(n):
        c = np.empty(3, np.int64)
        for k in range(3):
            c[k] = min(max(int(math.floor((points[q, k] - lo[k]) / h)), 0), dims[k] - 1)
        found = False
        for ax in range(max(c[0] - 1, 0), min(c[0] + 2, dims[0])):
            for ay in range(max(c[1] - 1, 0), min(c[1] + 2, dims[1])):
                for az in range(max(c[2] - 1, 0), min(c[2] + 2, dims[2])):
                    cc = (ax * dims[1] + ay) * dims[2] + az
                    for s in range(cell_start[cc], cell_start[cc + 1]):
                        j = order[s]
                        dx = points[q, 0] - pos[j, 0]
                        dy = points[q, 1] - pos[j, 1]
                        dz = points[q, 2] - pos[j, 2]
                        if dx * dx + dy * dy + dz * dz <= radius[j] * radius[j]:
                            found = True
                            break
                    if found:
                        break
                if found:
                    break
            if found:
                break
        hit[q] = found
    return hit


def covered(points, pos, radius) -> np.ndarray:
    """For each point (m, (n, 3)): whether it lies inside any of the spheres ``pos``,
    ``radius`` (exact test over a cell list)."""
    pts = np.ascontiguousarray(check_shape("points", np.atleast_2d(np.asarray(points, float)),
                                           (-1, 3)))
    pos = np.ascontiguousarray(check_shape("pos", pos, (-1, 3)))
    radius = np.ascontiguousarray(check_shape("radius", radius, (pos.shape[0],)))
    if pts.shape[0] == 0 or radius.size == 0:
        return np.zeros(pts.shape[0], bool)
    h = 2.0 * float(radius.max())
    lo = np.minimum(pos.min(axis=0), pts.min(axis=0)) - 1e-12
    hi = np.maximum(pos.max(axis=0), pts.max(axis=0))
    dims = np.maximum(np.ceil((hi - lo) / h).astype(np.int64), 1)
    _, order, start = bin_by_cell(pos, lo, h, dims)
    return _covered(pts, pos, radius, lo, h, dims, start, order)


def solid_volume(pos, radius, mould: Mould, method: str = "analytic", *,
                 n_samples: int = 1_000_000, seed: int = 0) -> tuple[float, float]:
    """Solid volume (m^3) of the spheres' union inside the mould and its uncertainty (m^3).

    The uncertainty is the Monte Carlo standard error, or 0 for ``"analytic"`` (whose
    neglected triple overlaps are not estimated).
    """
    pos = np.ascontiguousarray(pos, float)
    radius = np.ascontiguousarray(radius, float)
    if method == "analytic":
        total = float(np.sum(4.0 / 3.0 * np.pi * radius**3))
        ptr, nbr = neighbour_list(pos, radius, 0.0)
        i, j = pairs_from_csr(ptr, nbr)
        if i.size:
            d = np.linalg.norm(pos[i] - pos[j], axis=1)
            total -= float(lens_volume(radius[i], radius[j], d).sum())
        dw, _ = mould.wall_distance(pos)
        total -= float(cap_volume(radius, radius - dw).sum())
        return total, 0.0
    if method == "monte_carlo":
        n_samples = int(check_range("n_samples", n_samples, 1, None))
        rng = np.random.default_rng(seed)
        phi = float(covered(mould.sample(n_samples, rng), pos, radius).mean())
        se = math.sqrt(max(phi * (1.0 - phi), 0.0) / n_samples)
        return phi * mould.volume, se * mould.volume
    raise InputError(f"method = {method!r} is not one of ('analytic', 'monte_carlo')")


def porosity(pos, radius, mould: Mould, method: str = "analytic", **kw) -> tuple[float, float]:
    """Porosity ``1 - V_s / V_mould`` and its standard error (see the module docstring)."""
    vs, err = solid_volume(pos, radius, mould, method, **kw)
    return 1.0 - vs / mould.volume, err / mould.volume


# --------------------------------------------------------------------------- fabric
def dispersion_factor(radius) -> float:
    """``(r_max - r_min) / r_mean`` (thesis Eq. 4.12)."""
    r = check_positive("radius", radius)
    return float((r.max() - r.min()) / r.mean())


def coordination(pos, radius, eta: float = 1.0) -> tuple[float, np.ndarray]:
    """Mean coordination number at contact radius multiplier ``eta`` and the per-particle counts."""
    i, j = bond_pairs(pos, radius, eta)
    counts = np.bincount(np.concatenate([i, j]), minlength=len(radius))
    return float(counts.mean()) if counts.size else 0.0, counts


def contact_normals(pos, i, j) -> np.ndarray:
    """Unit branch vectors ``(x_j - x_i) / |x_j - x_i|`` of pairs ``(i, j)``, (m, 3)."""
    v = np.asarray(pos)[j] - np.asarray(pos)[i]
    return v / np.linalg.norm(v, axis=1)[:, None]


def fabric_tensor(normals) -> tuple[np.ndarray, np.ndarray]:
    """Fabric tensor ``<n n>`` (3, 3) and its eigenvalues in ascending order (sum 1)."""
    n = np.asarray(normals, float)
    if n.shape[0] == 0:
        raise InputError("no contacts: the fabric tensor is undefined")
    F = n.T @ n / n.shape[0]
    return F, np.linalg.eigvalsh(F)


def orientation_histograms(normals, bins: int = 36) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """Per plane ``XY``/``XZ``/``YZ``: bin edges (degrees, [0, 180)) and counts of the
    projected contact-normal angles (undirected, so folded onto half a turn)."""
    n = np.asarray(normals, float)
    edges = np.linspace(0.0, 180.0, int(bins) + 1)
    out = {}
    for name, (a, b) in PLANES.items():
        ang = np.degrees(np.arctan2(n[:, b], n[:, a])) % 180.0
        out[name] = (edges, np.histogram(ang, bins=edges)[0])
    return out


def size_distribution(radius, bins: int = 20) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Bin edges (m), counts and the cumulative fraction by number at the upper edges."""
    r = np.asarray(radius, float)
    counts, edges = np.histogram(r, bins=int(bins))
    return edges, counts, np.cumsum(counts) / max(r.size, 1)


def overlaps(pos, radius, mould: Mould | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Per particle: the largest pair overlap relative to the smaller radius of the pair,
    and the wall overlap relative to its own radius (both 0 where none)."""
    pos = np.ascontiguousarray(pos, float)
    radius = np.ascontiguousarray(radius, float)
    n = radius.size
    pair = np.zeros(n)
    ptr, nbr = neighbour_list(pos, radius, 0.0)
    i, j = pairs_from_csr(ptr, nbr)
    if i.size:
        d = np.linalg.norm(pos[i] - pos[j], axis=1)
        rel = (radius[i] + radius[j] - d) / np.minimum(radius[i], radius[j])
        np.maximum.at(pair, i, rel)
        np.maximum.at(pair, j, rel)
    wall = np.zeros(n)
    if mould is not None and n:
        dw, _ = mould.wall_distance(pos)
        wall = np.maximum((radius - dw) / radius, 0.0)
    return np.maximum(pair, 0.0), wall


# --------------------------------------------------------------------------- report
@dataclass
class PackingReport:
    """What a packer reports about its specimen (lengths in m, volumes in m^3)."""

    n_particles: int
    mould_volume: float
    solid_volume: float
    porosity: float
    porosity_method: str
    porosity_error: float
    r_min: float
    r_mean: float
    r_max: float
    r_std: float
    dispersion_factor: float
    coordination: float  # eta = 1: touching or overlapping neighbours
    coordination_eta: dict = field(default_factory=dict)  # eta -> mean neighbours
    max_overlap: float = 0.0  # largest pair overlap / smaller radius
    mean_contact_overlap: float = 0.0  # mean over overlapping pairs, / smaller radius
    max_wall_overlap: float = 0.0  # largest wall overlap / own radius
    fabric_eigenvalues: tuple = (1 / 3, 1 / 3, 1 / 3)
    anisotropy: float = 0.0
    packer: dict = field(default_factory=dict)  # packer name, parameters, timing

    def as_dict(self) -> dict:
        d = asdict(self)
        d["coordination_eta"] = {f"{k:g}": v for k, v in self.coordination_eta.items()}
        d["fabric_eigenvalues"] = list(self.fabric_eigenvalues)
        return d

    @classmethod
    def from_dict(cls, d: dict) -> PackingReport:
        d = dict(d)
        d["coordination_eta"] = {float(k): v for k, v in d.get("coordination_eta", {}).items()}
        d["fabric_eigenvalues"] = tuple(d.get("fabric_eigenvalues", (1 / 3,) * 3))
        return cls(**d)

    def summary(self) -> str:
        lines = [
            f"particles               {self.n_particles}",
            f"radius (mm)             min {1e3 * self.r_min:.3f}  mean {1e3 * self.r_mean:.3f}"
            f"  max {1e3 * self.r_max:.3f}  std {1e3 * self.r_std:.3f}",
            f"dispersion factor       {self.dispersion_factor:.3f}",
            f"porosity                {self.porosity:.4f} ({self.porosity_method}"
            + (f", +- {self.porosity_error:.4f}" if self.porosity_error else "") + ")",
            f"coordination (eta 1)    {self.coordination:.3f}",
        ]
        for eta, z in sorted(self.coordination_eta.items()):
            lines.append(f"bonds/particle eta {eta:<4g} {z:.3f}")
        lines += [
            f"max overlap / r         pair {self.max_overlap:.4f}  wall "
            f"{self.max_wall_overlap:.4f}  (mean contact {self.mean_contact_overlap:.4f})",
            "fabric eigenvalues      " + "  ".join(f"{v:.4f}" for v in self.fabric_eigenvalues)
            + f"  (anisotropy {self.anisotropy:.4f})",
        ]
        for k in ("name", "time_s", "iterations", "removed"):
            if k in self.packer:
                v = self.packer[k]
                lines.append(f"packer {k:<17}{v:.2f}" if isinstance(v, float)
                             else f"packer {k:<17}{v}")
        return "\n".join(lines)


def analyse(pos, radius, mould: Mould, *, etas=(1.1, 1.2), porosity_method: str = "analytic",
            packer: dict | None = None, **porosity_kw) -> PackingReport:
    """Full :class:`PackingReport` of a packing in ``mould``."""
    pos = np.ascontiguousarray(pos, float)
    radius = np.ascontiguousarray(radius, float)
    if radius.size == 0:
        raise InputError("the packing has no particles (empty specimen)")
    vs, err = solid_volume(pos, radius, mould, porosity_method, **porosity_kw)
    z1, _ = coordination(pos, radius, 1.0)
    zeta = {float(e): coordination(pos, radius, e)[0] for e in etas}
    pair, wall = overlaps(pos, radius, mould)
    i, j = bond_pairs(pos, radius, 1.0)
    if i.size:
        d = np.linalg.norm(pos[i] - pos[j], axis=1)
        rel = (radius[i] + radius[j] - d) / np.minimum(radius[i], radius[j])
        mean_ov = float(rel.mean())
    else:
        mean_ov = 0.0
    # isotropy from the bonding-range network when there is one (it is the bond fabric)
    ie, je = bond_pairs(pos, radius, max(etas) if etas else 1.0)
    if ie.size:
        _, ev = fabric_tensor(contact_normals(pos, ie, je))
    else:
        ev = np.full(3, np.nan)
    return PackingReport(
        n_particles=int(radius.size), mould_volume=float(mould.volume), solid_volume=vs,
        porosity=1.0 - vs / mould.volume, porosity_method=porosity_method,
        porosity_error=err / mould.volume, r_min=float(radius.min()),
        r_mean=float(radius.mean()), r_max=float(radius.max()), r_std=float(radius.std()),
        dispersion_factor=dispersion_factor(radius), coordination=z1, coordination_eta=zeta,
        max_overlap=float(pair.max()), mean_contact_overlap=mean_ov,
        max_wall_overlap=float(wall.max()), fabric_eigenvalues=tuple(float(v) for v in ev),
        anisotropy=float(ev[-1] - ev[0]), packer=dict(packer or {}))
