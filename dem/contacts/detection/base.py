"""The broad-phase interface: a Verlet list of particle pairs that may touch.

A detector lists every pair ``i < j`` with ``|x_i - x_j| < r_i + r_j + skin``,
sorted by ``(i, j)``. The list stays valid while no particle has moved more
than half the skin since it was built (two particles approach by at most
twice the largest displacement), so :meth:`Detector.update` rebuilds only
then. Subclasses implement :meth:`Detector.build`.
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod

import numba as nb
import numpy as np

from ...errors import InputError
from ...jit import serial_and_parallel
from ...parallel import PARALLEL_SCAN
from ...validation import check_range


def _max_displacement2(pos, ref):
    m = 0.0
    bad = 0
    for p in nb.prange(pos.shape[0]):
        dx = pos[p, 0] - ref[p, 0]
        dy = pos[p, 1] - ref[p, 1]
        dz = pos[p, 2] - ref[p, 2]
        d2 = dx * dx + dy * dy + dz * dz
        if d2 == d2:
            m = max(m, d2)
        else:
            bad += 1
    return np.inf if bad else m


_max_d2_serial, _max_d2_parallel = serial_and_parallel(_max_displacement2)


def max_displacement2(pos: np.ndarray, ref: np.ndarray) -> float:
    """Largest squared displacement (m^2) of any particle from ``ref``; inf on NaN."""
    return (_max_d2_parallel if pos.shape[0] >= PARALLEL_SCAN else _max_d2_serial)(pos, ref)


def brute_force_pairs(pos: np.ndarray, radius: np.ndarray, skin: float = 0.0) -> np.ndarray:
    """Reference O(n^2) answer: pairs ``(i, j)``, i < j, closer than ``r_i + r_j + skin``."""
    pos = np.asarray(pos, float)
    d2 = np.sum((pos[:, None, :] - pos[None, :, :]) ** 2, axis=-1)
    cut = radius[:, None] + radius[None, :] + skin
    i, j = np.nonzero(np.triu(d2 < cut * cut, k=1))
    return np.column_stack([i, j]).astype(np.int64)


class Detector(ABC):
    """Broad phase with a Verlet skin (m). ``skin=None`` picks 0.3 x the median radius."""

    name = "detector"

    def __init__(self, skin: float | None = None):
        self.skin = None if skin is None else float(check_range("skin", skin, 0.0, None))
        self.pairs = np.zeros((0, 2), np.int64)
        self.n_builds = 0
        self._ref: np.ndarray | None = None

    def resolve_skin(self, radius: np.ndarray) -> float:
        if self.skin is None:
            self.skin = 0.3 * float(np.median(radius)) if radius.size else 0.0
        return self.skin

    def needs_rebuild(self, pos: np.ndarray, extra: float = 0.0) -> bool:
        """True when some particle moved more than ``skin/2 - extra`` since the last build.

        ``extra`` (m) is displacement spent elsewhere (walls moving toward particles).
        """
        if self._ref is None:
            return True
        half = 0.5 * self.skin - extra
        return half <= 0.0 or not self.displacement(pos) <= half

    def displacement(self, pos: np.ndarray) -> float:
        """Largest displacement (m) of any particle since the last build; inf before the
        first build or on a non-finite position."""
        if self._ref is None or self._ref.shape != pos.shape:
            return math.inf
        return math.sqrt(max_displacement2(pos, self._ref))

    def update(self, pos: np.ndarray, radius: np.ndarray, force: bool = False,
               extra: float = 0.0) -> bool:
        """Rebuild the pair list if needed; return True if it was rebuilt."""
        self.resolve_skin(radius)
        if not (force or self.needs_rebuild(pos, extra)):
            return False
        if not np.all(np.isfinite(pos)):
            bad = int(np.argwhere(~np.isfinite(pos))[0, 0])
            raise InputError(f"position of particle {bad} is not finite: {pos[bad]}")
        self.pairs = self.build(pos, radius, self.skin)
        self._ref = pos.copy()
        self.n_builds += 1
        return True

    @abstractmethod
    def build(self, pos: np.ndarray, radius: np.ndarray, skin: float) -> np.ndarray:
        """All pairs ``i < j`` closer than ``r_i + r_j + skin``, (m, 2) int64 sorted by (i, j)."""
