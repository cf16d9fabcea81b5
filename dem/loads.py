"""External loads: point forces and moments on particles, and gravity."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numba as nb
import numpy as np

from .validation import check_indices, check_range


@dataclass
class PointLoad:
    """Force (N) and moment (N m) on each of the particles ``ids``, in the global frame.

    ``ramp_time`` (s) > 0 grows the load linearly from zero to full over that
    time; ``time_function`` (a callable of time returning a factor) overrides
    the ramp for any other history.
    """

    ids: np.ndarray
    force: np.ndarray = (0.0, 0.0, 0.0)
    moment: np.ndarray = (0.0, 0.0, 0.0)
    ramp_time: float = 0.0
    time_function: Callable[[float], float] | None = None

    def __post_init__(self):
        self.ids = np.atleast_1d(np.asarray(self.ids, dtype=np.int64))
        m = self.ids.size
        self.force = np.ascontiguousarray(np.broadcast_to(np.asarray(self.force, float), (m, 3)))
        self.moment = np.ascontiguousarray(np.broadcast_to(np.asarray(self.moment, float), (m, 3)))
        check_range("force", self.force)
        check_range("moment", self.moment)
        self.ramp_time = float(check_range("ramp_time", self.ramp_time, 0.0))

    def factor(self, time: float) -> float:
        """Fraction of the full load applied at ``time`` (s)."""
        if self.time_function is not None:
            return float(self.time_function(time))
        if self.ramp_time > 0.0:
            return min(1.0, time / self.ramp_time)
        return 1.0

    def validate(self, n: int) -> None:
        check_indices("load ids", self.ids, n)

    def settled_by(self) -> float:
        """Time (s) from which the load no longer changes (``inf`` for a time function)."""
        return np.inf if self.time_function is not None else self.ramp_time


@nb.njit(cache=True)
def add_point_loads(ids, f, m, factor, force, torque):
    for r in range(ids.shape[0]):
        p = ids[r]
        for k in range(3):
            force[p, k] += factor * f[r, k]
            torque[p, k] += factor * m[r, k]


@nb.njit(cache=True)
def add_gravity(mass, g, force):
    for p in range(mass.shape[0]):
        for k in range(3):
            force[p, k] += mass[p] * g[k]
