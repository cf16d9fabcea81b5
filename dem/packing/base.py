"""The packer interface and its result.

A :class:`Packer` fills a :class:`~dem.packing.moulds.Mould` with spheres::

    packing = CollectiveRearrangement(r_min=1.28e-3, r_max=3.02e-3).pack(mould, seed=1)
    print(packing.report.summary())
    packing.save("specimen.npz")            # see dem.packing.specimen
    state = packing.to_state(density=2700.0)

Every packer returns a :class:`Packing`: positions (m), radii (m), the mould, the
seed, the packer's name and parameters, and a
:class:`~dem.packing.statistics.PackingReport` (porosity, coordination, dispersion
factor, overlaps, fabric).
"""

from __future__ import annotations

import time
from abc import ABC, abstractmethod
from dataclasses import dataclass, field

import numpy as np

from ..errors import InputError
from .moulds import Mould
from .statistics import PackingReport, analyse


@dataclass
class Packing:
    """A packed specimen: sphere centres (m), radii (m), mould and report."""

    positions: np.ndarray
    radii: np.ndarray
    mould: Mould
    report: PackingReport
    seed: int | None = None
    packer: str = ""
    parameters: dict = field(default_factory=dict)

    @property
    def n(self) -> int:
        return int(self.radii.size)

    def to_state(self, density: float = 2700.0, **kw):
        """A :class:`~dem.ParticleState` of these spheres (``density`` in kg/m^3)."""
        from ..state import ParticleState

        return ParticleState(self.positions.copy(), self.radii.copy(), density, **kw)

    def save(self, path) -> None:
        """Write the specimen to ``path`` (npz); see :func:`dem.packing.specimen.save`."""
        from .specimen import save

        save(self, path)

    @classmethod
    def load(cls, path) -> Packing:
        """Read a specimen written by :meth:`save`."""
        from .specimen import load

        return load(path)


class Packer(ABC):
    """Abstract packer: ``pack(mould, seed)`` returns a :class:`Packing`."""

    #: registry name stored with the specimen
    name: str = "packer"

    @abstractmethod
    def parameters(self) -> dict:
        """The packer's parameters, JSON-serialisable (saved with the specimen)."""

    @abstractmethod
    def _pack(self, mould: Mould, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray,
                                                                        dict]:
        """Positions (n, 3), radii (n,) and packer diagnostics (iterations, removed...)."""

    def pack(self, mould: Mould, seed: int | None = 0, *, etas=(1.1, 1.2),
             porosity_method: str = "analytic") -> Packing:
        """Fill ``mould``; the same ``seed`` gives the same packing bit for bit.

        ``etas`` are the contact radius multipliers at which the report counts
        neighbours (bonds per particle).
        """
        if not isinstance(mould, Mould):
            raise InputError(f"mould must be a dem.packing Mould; got {type(mould).__name__}")
        t0 = time.perf_counter()
        pos, rad, info = self._pack(mould, np.random.default_rng(seed))
        elapsed = time.perf_counter() - t0
        if rad.size == 0:
            raise InputError(f"{self.name} placed no particle in the mould: it is too small "
                             "for the particle sizes (an empty specimen)")
        meta = {"name": self.name, "time_s": elapsed, **info, "parameters": self.parameters()}
        report = analyse(pos, rad, mould, etas=etas, porosity_method=porosity_method,
                         packer=meta)
        return Packing(np.ascontiguousarray(pos), np.ascontiguousarray(rad), mould, report,
                       seed, self.name, self.parameters())
