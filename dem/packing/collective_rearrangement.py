"""Collective rearrangement packing after Labra and Onate (2009), as the thesis used it.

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
   radii uniform in 1.28-3.02 mm: at thesis size (100 x 200 mm) 20,623 particles,
   mean radius 2.142 mm against 2.15 imposed, porosity 0.371 (thesis: 20,561, 2.14,
   0.37); on 50 x 100 mm over four seeds a mean radius of 2.136-2.158 mm and
   Kolmogorov-Smirnov p-values 0.23-0.87 against the imposed distribution. Starting
   at 0.3 the later stages' losses win: mean 2.18-2.20 mm, p below 0.002, 5 % fewer
   particles.
4. Once every overlap is under the limit, the limit is lowered by
   ``limit_factor``, step by step, to ``target_overlap`` (2 % of the radius in the
   thesis). The result has no pair overlap above ``target_overlap`` times the
   smaller radius and no wall overlap above it times the particle's radius.

Each iteration runs numba kernels over padded Verlet rows
(:mod:`dem.packing.rearrangement_kernels`): every particle sums its own overlaps, in
ascending order of the partner, so the kernels run in parallel without races and give
the serial result bit for bit, on any number of threads. The rows are rebuilt only when
the two largest distances travelled since the last build add up to the skin (no pair
can have come closer than that), which keeps every overlapping pair in them. The wall
terms are a vectorised query on the particles near the wall. No Python loop over
particles; the result depends only on the seed.
"""

from __future__ import annotations

import numpy as np

from ..errors import InputError
from ..validation import check_range
from .base import Packer
from .distributions import SizeDistribution, Uniform, describe, fill_volume
from .moulds import MeshMould, Mould
from .neighbours import bin_by_cell
from .rearrangement_kernels import NeighbourRows, kernels

#: Verlet skin of the neighbour rows at the start, and its bounds, in units of the
#: smallest radius; and the row builds' intervals (iterations) outside which it changes
SKIN, SKIN_RANGE, SKIN_INTERVALS = 0.5, (0.25, 2.0), (8, 64)
#: bumped whenever the same parameters and seed give another packing, so that packings
#: cached under the parameters (dem.lab.specimens) are made anew: 2 sums each particle's
#: overlaps in ascending order of the partner (the neighbour rows)
REVISION = 2


class CollectiveRearrangement(Packer):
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

    name = "collective_rearrangement"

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
        return {"revision": REVISION, "distribution": describe(self.distribution),
                "initial_porosity": self.initial_porosity,
                "target_overlap": self.target_overlap, "initial_limit": self.initial_limit,
                "limit_factor": self.limit_factor, "relaxation": self.relaxation,
                "stall_window": self.stall_window, "stall_tolerance": self.stall_tolerance,
                "max_iterations": self.max_iterations}

    # ------------------------------------------------------------------ algorithm
    def _pack(self, mould: Mould, rng: np.random.Generator):
        radius = fill_volume(self.distribution, rng, (1.0 - self.initial_porosity) * mould.volume)
        pos = np.ascontiguousarray(mould.sample(radius.size, rng))
        n_inserted = radius.size
        if isinstance(mould, MeshMould):
            mould.set_band(2.0 * float(radius.max()))
        pos, radius = _spatial_order(pos, radius)  # neighbours near in memory
        skin = SKIN * float(radius.min())
        skin_lo, skin_hi = (f * float(radius.min()) for f in SKIN_RANGE)
        kern = kernels(radius.size)
        rows = NeighbourRows(skin)

        def rebuild():
            """Rows of ``pos``; the particles within reach of the wall, and each one's
            entry among them (-1: none)."""
            rows.skin = skin
            rows.build(pos, radius, kern)
            dw, _ = mould.near_wall_distance(pos)
            near = np.flatnonzero(dw < radius + skin)
            wall_of = np.full(radius.size, -1, np.int64)
            wall_of[near] = np.arange(near.size)
            return near, wall_of

        near, wall_of = rebuild()
        built_at = 0  # iteration of the last row build
        no_wall = (np.zeros(0), np.zeros((0, 3)))
        moved = np.empty_like(pos)
        rel = np.empty(radius.size)
        crowd = np.empty(radius.size)
        travel = np.empty(radius.size)
        limit = self.initial_limit
        it = 0
        stages = 0
        removal_rounds = 0
        rebuilds = 1
        history: list[float] = []
        stage_iterations: list[int] = []
        it_stage = 0
        w = self.stall_window
        while True:
            # ---- relax until every overlap is under the limit, or the relaxation stalls
            energy = np.full(w + 1, np.inf)
            k = 0
            while True:
                dw, normal = mould.near_wall_distance(pos[near]) if near.size else no_wall
                worst, e, reach = kern.relax(pos, radius, rows.nbr, rows.count,
                                             self.relaxation, wall_of, dw, normal,
                                             rows.reference, 0.5, moved, rel, crowd, travel)
                stop = limit if it < self.max_iterations else np.inf
                if worst <= stop:
                    break
                pos, moved = moved, pos  # the iteration's positions, kept
                it += 1
                it_stage += 1
                if reach > skin:  # a pair may have come into reach
                    skin = _adapted_skin(skin, it - built_at, skin_lo, skin_hi)
                    near, wall_of = rebuild()
                    built_at = it
                    rebuilds += 1
                energy[k % (w + 1)] = e
                k += 1
                if k > w and e > (1.0 - self.stall_tolerance) * energy[k % (w + 1)]:
                    break
            if worst > limit:
                # ---- remove the most crowded particles that stay above the limit
                cut = limit if it < self.max_iterations else self.target_overlap
                gone = np.empty(radius.size, np.bool_)
                kern.removal(pos, radius, rows.nbr, rows.count, rel, crowd, cut, gone)
                keep = ~gone
                pos = np.ascontiguousarray(pos[keep])
                radius = np.ascontiguousarray(radius[keep])
                moved = np.empty_like(pos)
                rel = np.empty(radius.size)
                crowd = np.empty(radius.size)
                travel = np.empty(radius.size)
                if radius.size == 0:
                    break
                kern = kernels(radius.size)
                near, wall_of = rebuild()
                built_at = it
                rebuilds += 1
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
                "stage_iterations": stage_iterations, "list_builds": rebuilds}
        return pos, radius, info


def _adapted_skin(skin: float, interval: int, lo: float, hi: float) -> float:
    """The skin (m) for the next rows, from the iterations the last ones lasted: wider
    when they lasted under ``SKIN_INTERVALS[0]`` (the particles move fast: a build each
    iteration or two costs more than longer rows), narrower over ``SKIN_INTERVALS[1]``
    (shorter rows make each iteration cheaper). Any skin gives the same packing: the rows
    hold every pair within reach, and only overlapping pairs count."""
    if interval < SKIN_INTERVALS[0]:
        return min(1.5 * skin, hi)
    if interval > SKIN_INTERVALS[1]:
        return max(skin / 1.25, lo)
    return skin


def _spatial_order(pos: np.ndarray, radius: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Reorder particles cell by cell (memory locality for the later DEM run)."""
    h = 2.0 * float(radius.max())
    lo = pos.min(axis=0) - 1e-12
    dims = np.maximum(np.ceil((pos.max(axis=0) - lo) / h).astype(np.int64), 1)
    _, order, _ = bin_by_cell(pos, lo, h, dims)
    return np.ascontiguousarray(pos[order]), np.ascontiguousarray(radius[order])
