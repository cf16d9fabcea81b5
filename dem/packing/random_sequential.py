"""Random sequential addition (RSA): spheres placed one by one at random, never overlapping.

Radii are drawn from the size distribution until their volumes reach
``solid_fraction`` of the mould, then placed largest first (it packs denser);
each gets up to ``attempts`` random centres at least its radius inside the wall
and keeps the first that overlaps no sphere already placed. Spheres that find no
room are dropped. RSA jams near a solid fraction of 0.38 (equal spheres), so it
gives loose, overlap-free specimens quickly -- for tests, not for concrete.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from ..errors import InputError
from ..validation import check_range
from .base import Packer
from .distributions import SizeDistribution, Uniform, describe, fill_volume
from .moulds import MeshMould, Mould


@nb.njit(cache=True)
def _rsa(k0, cand, dwall, radius, lo, h, dims, head, nxt, pos, placed):
    """Place particles ``k0 + b`` at the first of their candidates ``cand[b]`` that is
    inside by the radius and clear of the particles placed before (grid ``head``/``nxt``)."""
    nb_, m = dwall.shape
    for b in range(nb_):
        k = k0 + b
        rk = radius[k]
        for a in range(m):
            if dwall[b, a] < rk:
                continue
            c = np.empty(3, np.int64)
            for d in range(3):
                c[d] = min(max(int(math.floor((cand[b, a, d] - lo[d]) / h)), 0), dims[d] - 1)
            clear = True
            for ax in range(max(c[0] - 1, 0), min(c[0] + 2, dims[0])):
                for ay in range(max(c[1] - 1, 0), min(c[1] + 2, dims[1])):
                    for az in range(max(c[2] - 1, 0), min(c[2] + 2, dims[2])):
                        j = head[(ax * dims[1] + ay) * dims[2] + az]
                        while j >= 0:
                            dx = cand[b, a, 0] - pos[j, 0]
                            dy = cand[b, a, 1] - pos[j, 1]
                            dz = cand[b, a, 2] - pos[j, 2]
                            cut = rk + radius[j]
                            if dx * dx + dy * dy + dz * dz < cut * cut:
                                clear = False
                                break
                            j = nxt[j]
                        if not clear:
                            break
                    if not clear:
                        break
                if not clear:
                    break
            if clear:
                pos[k] = cand[b, a]
                placed[k] = True
                cell = (c[0] * dims[1] + c[1]) * dims[2] + c[2]
                nxt[k] = head[cell]
                head[cell] = k
                break


class RandomSequentialPacker(Packer):
    """Overlap-free random packing by sequential addition.

    Parameters (lengths in m): ``r_min``/``r_max`` of a uniform distribution or any
    ``distribution``; ``solid_fraction`` of sphere volume to attempt, in (0, 0.6];
    ``attempts`` random centres tried per sphere (>= 1).
    """

    name = "random_sequential"

    def __init__(self, r_min: float | None = None, r_max: float | None = None, *,
                 distribution: SizeDistribution | None = None, solid_fraction: float = 0.35,
                 attempts: int = 200):
        if distribution is None:
            if r_min is None or r_max is None:
                raise InputError("give r_min and r_max (m), or a size distribution")
            distribution = Uniform(r_min, r_max)
        self.distribution = distribution
        self.solid_fraction = float(check_range("solid_fraction", solid_fraction, 0.0, 0.6,
                                                low_inclusive=False))
        self.attempts = int(check_range("attempts", attempts, 1, None))

    def parameters(self) -> dict:
        return {"distribution": describe(self.distribution),
                "solid_fraction": self.solid_fraction, "attempts": self.attempts}

    def _pack(self, mould: Mould, rng: np.random.Generator):
        radius = np.sort(fill_volume(self.distribution, rng,
                                     self.solid_fraction * mould.volume))[::-1].copy()
        n, m = radius.size, self.attempts
        if isinstance(mould, MeshMould):
            mould.set_band(2.0 * float(radius.max()))
        lo, hi = mould.bounds
        h = 2.0 * float(radius.max())
        dims = np.maximum(np.ceil((hi - lo) / h).astype(np.int64), 1)
        head = np.full(int(np.prod(dims)), -1, np.int64)
        nxt = np.full(n, -1, np.int64)
        pos = np.zeros((n, 3))
        placed = np.zeros(n, bool)
        block = max(1, 200_000 // m)  # candidates made per block, to bound memory
        for k0 in range(0, n, block):
            nb_ = min(block, n - k0)
            cand = np.ascontiguousarray(mould.sample(nb_ * m, rng).reshape(nb_, m, 3))
            dwall = np.ascontiguousarray(
                mould.wall_distance(cand.reshape(-1, 3))[0].reshape(nb_, m))
            _rsa(k0, cand, dwall, radius, lo.astype(float), h, dims, head, nxt, pos, placed)
        return (np.ascontiguousarray(pos[placed]), np.ascontiguousarray(radius[placed]),
                {"drawn": int(n), "dropped": int(n - placed.sum())})
