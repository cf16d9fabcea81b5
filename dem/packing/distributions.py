"""Particle size distributions: radii drawn from a seeded generator (m).

A distribution is any callable ``(rng, n) -> radii`` returning ``n`` positive radii
(m); the classes here add a description that is saved with the specimen.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from ..errors import InputError
from ..validation import check_positive, check_range

SizeDistribution = Callable[[np.random.Generator, int], np.ndarray]


class Uniform:
    """Radii uniform in ``[r_min, r_max]`` (m) by number (the thesis' choice)."""

    def __init__(self, r_min: float, r_max: float):
        self.r_min = float(check_positive("r_min", r_min))
        self.r_max = float(check_positive("r_max", r_max))
        if self.r_min > self.r_max:
            raise InputError(f"r_min = {self.r_min:g} m must not exceed r_max = "
                             f"{self.r_max:g} m")

    def __call__(self, rng: np.random.Generator, n: int) -> np.ndarray:
        return self.r_min + (self.r_max - self.r_min) * rng.random(int(n))

    def describe(self) -> dict:
        return {"kind": "uniform", "r_min": self.r_min, "r_max": self.r_max}


class Monodisperse:
    """Every radius equal to ``r`` (m)."""

    def __init__(self, r: float):
        self.r = float(check_positive("radius", r))

    def __call__(self, rng: np.random.Generator, n: int) -> np.ndarray:
        return np.full(int(n), self.r)

    def describe(self) -> dict:
        return {"kind": "monodisperse", "r": self.r}


class Discrete:
    """Radii ``values`` (m) drawn with probabilities proportional to ``weights`` (by number)."""

    def __init__(self, values, weights=None):
        self.values = check_positive("radius values", np.atleast_1d(values))
        w = np.ones(self.values.size) if weights is None else np.atleast_1d(weights)
        w = check_range("radius weights", w, 0.0, None)
        if w.shape != self.values.shape or w.sum() <= 0:
            raise InputError("radius weights must match the values and not all be zero")
        self.weights = w / w.sum()

    def __call__(self, rng: np.random.Generator, n: int) -> np.ndarray:
        return rng.choice(self.values, size=int(n), p=self.weights)

    def describe(self) -> dict:
        return {"kind": "discrete", "values": self.values.tolist(),
                "weights": self.weights.tolist()}


def describe(dist: SizeDistribution) -> dict:
    """JSON-serialisable description of any distribution."""
    if hasattr(dist, "describe"):
        return dist.describe()
    return {"kind": "callable", "name": getattr(dist, "__name__", type(dist).__name__)}


def draw(dist: SizeDistribution, rng: np.random.Generator, n: int) -> np.ndarray:
    """Draw ``n`` radii and check them (finite, positive)."""
    r = np.asarray(dist(rng, int(n)), dtype=float)
    if r.shape != (int(n),):
        raise InputError(f"the size distribution returned shape {r.shape}; expected ({n},)")
    return check_positive("radius (from the size distribution)", r)


def fill_volume(dist: SizeDistribution, rng: np.random.Generator, volume: float,
                max_particles: int = 50_000_000) -> np.ndarray:
    """Radii drawn until their sphere volumes add up to ``volume`` (m^3)."""
    check_positive("solid volume to insert", volume)
    probe = draw(dist, rng, 256)
    mean_v = float(np.mean(4.0 / 3.0 * np.pi * probe**3))
    radii = [probe]
    total = float(np.sum(4.0 / 3.0 * np.pi * probe**3))
    count = probe.size
    while total < volume:
        m = int(1.05 * (volume - total) / mean_v) + 64
        if count + m > max_particles:
            raise InputError(f"filling {volume:g} m^3 needs more than {max_particles} "
                             "particles: check the units of the radii (m) and of the mould")
        r = draw(dist, rng, m)
        radii.append(r)
        total += float(np.sum(4.0 / 3.0 * np.pi * r**3))
        count += m
    r = np.concatenate(radii)
    cum = np.cumsum(4.0 / 3.0 * np.pi * r**3)
    k = int(np.searchsorted(cum, volume)) + 1
    return r[:k]
