"""The time-step pipeline: an ordered list of stages, assembled from what a scene uses.

Each stage does one thing per step (reset loads, bond forces, contacts,
external loads, integration...). :class:`~dem.simulation.Simulation` builds
the list from the scene, so a structure with no contacts runs no contact
search and a run without damping or gravity runs neither.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from typing import TYPE_CHECKING

import numpy as np

from .gather import build_csr, gather
from .loads import add_gravity, add_point_loads
from .parallel import PARALLEL_BONDS

if TYPE_CHECKING:  # pragma: no cover
    from .simulation import Simulation


class Stage(ABC):
    """One operation of the time step. ``setup`` runs once before the first step of a run."""

    name: str = "stage"

    def setup(self, sim: Simulation) -> None:  # noqa: B027 (optional hook)
        """Prepare (allocate, index) before stepping."""

    @abstractmethod
    def apply(self, sim: Simulation) -> None:
        """Do this stage's work for the current step."""

    def __repr__(self) -> str:
        return f"<{type(self).__name__} {self.name}>"


class ResetLoads(Stage):
    name = "reset loads"

    def apply(self, sim):
        sim.state.force.fill(0.0)
        sim.state.torque.fill(0.0)


class BondForces(Stage):
    """Evaluate one bonded law and gather its end loads onto the particles, or let the
    law add them itself where it can (:attr:`BondedLaw.adds_loads_directly`, checked
    every step: the energy balance turns it off).

    The gather index lists intact bonds only: once the bonds broken since it was built
    reach ``COMPACT_FRACTION`` of those it lists (and at least ``COMPACT_MIN``), it is
    rebuilt over the intact ones and the law is told (:meth:`BondedLaw.compact`), so a
    crushed specimen stops paying for its broken bonds. Dropping a broken bond's zero
    rows from a sum changes no bit of it."""

    COMPACT_FRACTION = 1.0 / 32.0
    COMPACT_MIN = 256

    def __init__(self, law):
        self.law = law
        self.name = f"bonds: {law.name} ({law.n_bonds})"

    def setup(self, sim):
        self.parallel = self.law.n_bonds >= PARALLEL_BONDS
        self.n_particles = sim.state.n
        self.n_compactions = 0
        self._index()

    def _index(self) -> None:
        """Gather index over the intact bonds; tell the law which they are."""
        law = self.law
        keep = np.flatnonzero(law.intact)
        self.ptr, self.ent = build_csr(law.i[keep], law.j[keep], self.n_particles, keep)
        law.compact(keep)
        self.listed = keep.size
        self.broken_since = 0

    def apply(self, sim):
        law = self.law
        st = sim.state
        direct = law.adds_loads_directly
        if direct:
            nbroken = law.accumulate(st, sim.dt, sim.step_count, sim.time)
        else:
            nbroken = law.compute(st, sim.dt, sim.step_count, sim.time)
        if nbroken:
            sim.on_bonds_broken(law, nbroken)
            self.broken_since += nbroken
            if self.broken_since >= max(self.COMPACT_MIN, self.COMPACT_FRACTION * self.listed):
                self._index()
                self.n_compactions += 1
        if not direct:
            gather(self.ptr, self.ent, law.out, st.force, st.torque, self.parallel)


class PointLoads(Stage):
    name = "point loads"

    def __init__(self, loads):
        self.loads = list(loads)

    def apply(self, sim):
        st = sim.state
        t = sim.time
        for ld in self.loads:
            add_point_loads(ld.ids, ld.force, ld.moment, ld.factor(t), st.force, st.torque)


class Gravity(Stage):
    name = "gravity"

    def __init__(self, g):
        self.g = np.asarray(g, float)

    def apply(self, sim):
        add_gravity(sim.state.mass, self.g, sim.state.force)


class Pipeline:
    """An ordered list of stages plus the integrator that closes each step."""

    def __init__(self, stages: list[Stage]):
        self.stages = stages

    def describe(self) -> list[str]:
        """Names of the stages in the order they run."""
        return [s.name for s in self.stages]

    def __iter__(self):
        return iter(self.stages)
