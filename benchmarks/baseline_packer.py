"""The collective rearrangement packer as it was before the parallel rows (kept for the
side-by-side comparison of ``benchmarks/run.py packing``: timings and statistics on the
same seeds). Unchanged but for its imports and its name.

Collective rearrangement packing after Labra and Onate (2009), as the thesis used it.

1. Insertion: radii are drawn from the size distribution and placed at random
   (uniformly, overlaps allowed) in the mould until the sphere volumes add up to
   ``1 - initial_porosity`` of the mould volume (porosity about 20 %, counted
   with overlaps).
2. Rearrangement, one iteration: every particle moves along the sum of its
   overlap vectors -- for a pair overlap ``delta = r_i + r_j - |x_i - x_j|`` particle
   ``i`` takes the share ``r_j^3 / (r_i^3 + r_j^3)`` of ``delta`` (the heavier one moves
   less), scaled by ``relaxation`` -- and the full wall overlap away from the wall.
3. Removal: the relative overlap of a particle is its largest pair overlap over the
   smaller radius of the pair (or its wall overlap over its radius). When the
   iterations of a stage can no longer bring every particle under the current
   ``limit`` (the largest overlap stays above it, or stops falling), the particles
   above it that are the most crowded among their overlapping neighbours are
   removed. Crowding is the sum of ``delta / (r_i + r_j)`` over a particle's
   overlaps: the same term for both partners of a pair. No single round is
   size-neutral: the first stage's rounds take mostly large spheres, the later
   stages' mostly small ones caged between large neighbours. The two biases cancel
   when the schedule starts at ``initial_limit = 0.1`` (the default), measured on
   radii uniform in 1.28-3.02 mm: at thesis size (100 x 200 mm) 20,598 particles,
   mean radius 2.143 mm against 2.15 imposed, porosity 0.371 (thesis: 20,561, 2.14,
   0.37); on 50 x 100 mm over four seeds a mean radius of 2.136-2.158 mm and
   Kolmogorov-Smirnov p-values 0.23-0.89 against the imposed distribution. Starting
   at 0.3 the later stages' losses win: mean 2.18-2.20 mm, p below 0.002, 5 % fewer
   particles.
4. Once every overlap is under the limit, the limit is lowered by
   ``limit_factor``, step by step, to ``target_overlap`` (2 % of the radius in the
   thesis). The result has no pair overlap above ``target_overlap`` times the
   smaller radius and no wall overlap above it times the particle's radius.

Each iteration is two serial numba kernels over a Verlet pair list (cell list,
rebuilt when a particle has moved half the skin) and one vectorised wall query on
the particles near the wall: no Python loop over particles. The kernels are serial
on purpose: an iteration is a few milliseconds of work for 20,000 particles, where
thread start-up and contention on shared cores would cost more than they save. The
result depends only on the seed.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from dem.errors import InputError
from dem.packing.base import Packer
from dem.packing.distributions import SizeDistribution, Uniform, describe, fill_volume
from dem.packing.moulds import MeshMould, Mould
from dem.packing.neighbours import bin_by_cell, pair_list
from dem.validation import check_range


@nb.njit(cache=True)
def _relax(pos, radius, pa, pb, relaxation, disp, rel, crowd):
    """Overlap-driven displacement of every particle (m) and its overlap measures,
    accumulated over the Verlet pairs ``pa``-``pb`` (serial, so race-free)."""
    disp[:] = 0.0
    rel[:] = 0.0
    crowd[:] = 0.0
    for k in range(pa.size):
        i = pa[k]
        j = pb[k]
        ex = pos[i, 0] - pos[j, 0]
        ey = pos[i, 1] - pos[j, 1]
        ez = pos[i, 2] - pos[j, 2]
        ri = radius[i]
        rj = radius[j]
        d2 = ex * ex + ey * ey + ez * ez
        cut = ri + rj
        if d2 >= cut * cut:
            continue
        d = math.sqrt(d2)
        delta = cut - d
        if d < 1e-12 * cut:  # coincident centres: split along a fixed axis
            ex = 1.0
            ey = 0.0
            ez = 0.0
            d = 1.0
        vi = ri * ri * ri
        vj = rj * rj * rj
        f = relaxation * delta / ((vi + vj) * d)
        si = f * vj  # the heavier particle moves less
        sj = f * vi
        disp[i, 0] += si * ex
        disp[i, 1] += si * ey
        disp[i, 2] += si * ez
        disp[j, 0] -= sj * ex
        disp[j, 1] -= sj * ey
        disp[j, 2] -= sj * ez
        r = delta / min(ri, rj)
        if r > rel[i]:
            rel[i] = r
        if r > rel[j]:
            rel[j] = r
        c = delta / cut
        crowd[i] += c
        crowd[j] += c


@nb.njit(cache=True)
def _move(pos, disp, radius, rel, moved, max_step, limit):
    """Largest relative overlap and the summed squared overlap; when the largest is above
    ``limit``, apply the displacements (each capped at ``max_step`` radii). Returns
    ``(worst, energy, largest move since the last list build (m))``."""
    n = pos.shape[0]
    worst = 0.0
    energy = 0.0
    for i in range(n):
        energy += rel[i] * rel[i]
        if rel[i] > worst:
            worst = rel[i]
    far = 0.0
    if worst <= limit:
        return worst, energy, far
    for i in range(n):
        s = math.sqrt(disp[i, 0] ** 2 + disp[i, 1] ** 2 + disp[i, 2] ** 2)
        cap = max_step * radius[i]
        f = 1.0 if s <= cap else cap / s
        for k in range(3):
            pos[i, k] += f * disp[i, k]
        moved[i] += f * s
        if moved[i] > far:
            far = moved[i]
    return worst, energy, far


@nb.njit(cache=True)
def _removal(pos, radius, pa, pb, rel, crowd, limit):
    """Particles to remove: above ``limit`` and the most crowded among their overlapping
    neighbours that are above it too (ties to the larger index), so no two partners of
    one overlap go in the same round."""
    out = rel > limit
    for k in range(pa.size):
        i = pa[k]
        j = pb[k]
        if rel[i] <= limit or rel[j] <= limit:
            continue
        ex = pos[i, 0] - pos[j, 0]
        ey = pos[i, 1] - pos[j, 1]
        ez = pos[i, 2] - pos[j, 2]
        cut = radius[i] + radius[j]
        if ex * ex + ey * ey + ez * ez >= cut * cut:
            continue
        if crowd[j] > crowd[i] or (crowd[j] == crowd[i] and j > i):
            out[i] = False
        else:
            out[j] = False
    return out


class BaselineCollectiveRearrangement(Packer):
    """Dense random packing by collective rearrangement (Labra and Onate, 2009).

    Parameters (lengths in m):

    r_min, r_max
        Bounds of the default uniform size distribution (thesis: 1.28e-3, 3.02e-3).
    distribution
        Any callable ``(rng, n) -> radii``, instead of ``r_min``/``r_max``.
    initial_porosity
        Porosity at insertion, counted with overlaps (0.2 in the thesis), in (0, 1).
    target_overlap
        Final largest overlap as a fraction of the (smaller) radius, in (0, 0.5]; 0.02.
    initial_limit
        First overlap limit of the removal schedule, >= target_overlap; by default 0.1
        (or target_overlap when larger), where the size biases of the early and late
        removals cancel (see the module notes).
    limit_factor
        Factor by which the limit is lowered each stage, in (0, 1).
    relaxation
        Fraction of its overlap share a particle moves per iteration, in (0, 1].
    stall_window, stall_tolerance
        A stage gives up relaxing (and removes) when the summed squared overlap fell by
        less than ``stall_tolerance`` (relative) over ``stall_window`` iterations.
    max_iterations
        Hard cap on iterations, after which the particles still above the target go.
    """

    name = "collective_rearrangement_baseline"

    def __init__(self, r_min: float | None = None, r_max: float | None = None, *,
                 distribution: SizeDistribution | None = None, initial_porosity: float = 0.2,
                 target_overlap: float = 0.02, initial_limit: float | None = None,
                 limit_factor: float = 0.7, relaxation: float = 0.8, stall_window: int = 50,
                 stall_tolerance: float = 0.005, max_iterations: int = 50_000):
        if distribution is None:
            if r_min is None or r_max is None:
                raise InputError("give r_min and r_max (m), or a size distribution")
            distribution = Uniform(r_min, r_max)
        elif not callable(distribution):
            raise InputError("distribution must be a callable (rng, n) -> radii")
        self.distribution = distribution
        self.initial_porosity = float(check_range("initial_porosity", initial_porosity, 0.0, 1.0,
                                                  low_inclusive=False, high_inclusive=False))
        self.target_overlap = float(check_range("target_overlap", target_overlap, 0.0, 0.5,
                                                low_inclusive=False))
        if initial_limit is None:
            initial_limit = max(0.1, self.target_overlap)
        self.initial_limit = float(check_range("initial_limit", initial_limit,
                                               self.target_overlap, 2.0))
        self.limit_factor = float(check_range("limit_factor", limit_factor, 0.0, 1.0,
                                              low_inclusive=False, high_inclusive=False))
        self.relaxation = float(check_range("relaxation", relaxation, 0.0, 1.0,
                                            low_inclusive=False))
        self.stall_window = int(check_range("stall_window", stall_window, 2, None))
        self.stall_tolerance = float(check_range("stall_tolerance", stall_tolerance, 0.0, 1.0))
        self.max_iterations = int(check_range("max_iterations", max_iterations, 1, None))

    def parameters(self) -> dict:
        return {"distribution": describe(self.distribution),
                "initial_porosity": self.initial_porosity,
                "target_overlap": self.target_overlap, "initial_limit": self.initial_limit,
                "limit_factor": self.limit_factor, "relaxation": self.relaxation,
                "stall_window": self.stall_window, "stall_tolerance": self.stall_tolerance,
                "max_iterations": self.max_iterations}

    # ------------------------------------------------------------------ algorithm
    @staticmethod
    def _lists(mould: Mould, pos, radius, skin):
        """Verlet pairs and the particles that may touch the wall before the next rebuild."""
        pa, pb = pair_list(pos, radius, skin)
        dw, _ = mould.near_wall_distance(pos)
        near = np.flatnonzero(dw < radius + skin)
        return pa, pb, near

    def _pack(self, mould: Mould, rng: np.random.Generator):
        radius = fill_volume(self.distribution, rng, (1.0 - self.initial_porosity) * mould.volume)
        pos = np.ascontiguousarray(mould.sample(radius.size, rng))
        n_inserted = radius.size
        if isinstance(mould, MeshMould):
            mould.set_band(2.0 * float(radius.max()))
        skin = 0.5 * float(radius.min())
        disp = np.empty_like(pos)
        rel = np.empty(radius.size)
        crowd = np.empty(radius.size)
        pa, pb, near = self._lists(mould, pos, radius, skin)
        moved = np.zeros(radius.size)
        limit = self.initial_limit
        it = 0
        stages = 0
        removal_rounds = 0
        history: list[float] = []
        stage_iterations: list[int] = []
        it_stage = 0
        w = self.stall_window
        while True:
            # ---- relax until every overlap is under the limit, or the relaxation stalls
            energy = np.full(w + 1, np.inf)
            k = 0
            while True:
                _relax(pos, radius, pa, pb, self.relaxation, disp, rel, crowd)
                if near.size:
                    dw, normal = mould.near_wall_distance(pos[near])
                    wall = radius[near] - dw
                    hit = wall > 0.0
                    if hit.any():
                        ids = near[hit]
                        disp[ids] += wall[hit, None] * normal[hit]
                        wrel = wall[hit] / radius[ids]
                        rel[ids] = np.maximum(rel[ids], wrel)
                        crowd[ids] += 0.5 * wrel
                stop = limit if it < self.max_iterations else np.inf
                worst, e, far = _move(pos, disp, radius, rel, moved, 0.5, stop)
                if worst <= stop:
                    break
                it += 1
                it_stage += 1
                if far > 0.5 * skin:
                    pa, pb, near = self._lists(mould, pos, radius, skin)
                    moved[:] = 0.0
                energy[k % (w + 1)] = e
                k += 1
                if k > w and e > (1.0 - self.stall_tolerance) * energy[k % (w + 1)]:
                    break
            if worst > limit:
                # ---- remove the most crowded particles that stay above the limit
                cut = limit if it < self.max_iterations else self.target_overlap
                gone = _removal(pos, radius, pa, pb, rel, crowd, cut)
                keep = ~gone
                pos = np.ascontiguousarray(pos[keep])
                radius = np.ascontiguousarray(radius[keep])
                disp = np.empty_like(pos)
                rel = np.empty(radius.size)
                crowd = np.empty(radius.size)
                moved = np.zeros(radius.size)
                if radius.size == 0:
                    break
                pa, pb, near = self._lists(mould, pos, radius, skin)
                removal_rounds += 1
                continue
            history.append(limit)
            stage_iterations.append(it_stage)
            it_stage = 0
            stages += 1
            if limit <= self.target_overlap:
                break
            limit = max(self.target_overlap, limit * self.limit_factor)
        if radius.size:
            pos, radius = _spatial_order(pos, radius)
        info = {"iterations": it, "inserted": int(n_inserted),
                "removed": int(n_inserted - radius.size), "stages": stages,
                "removal_rounds": removal_rounds, "limits": history,
                "stage_iterations": stage_iterations}
        return pos, radius, info


def _spatial_order(pos: np.ndarray, radius: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Reorder particles cell by cell (memory locality for the later DEM run)."""
    h = 2.0 * float(radius.max())
    lo = pos.min(axis=0) - 1e-12
    dims = np.maximum(np.ceil((pos.max(axis=0) - lo) / h).astype(np.int64), 1)
    _, order, _ = bin_by_cell(pos, lo, h, dims)
    return np.ascontiguousarray(pos[order]), np.ascontiguousarray(radius[order])
