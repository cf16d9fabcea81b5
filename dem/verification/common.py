"""Shared set-up for the verification cases: bonded structures with TBBM bonds."""

from __future__ import annotations

import numpy as np

from ..contacts.timoshenko import TimoshenkoBond
from ..simulation import Simulation
from ..state import ParticleState

FORMULATIONS = ("corotational", "incremental")
SHEAR_FACTOR = 10.0 / 9.0


def section(rb: float) -> tuple[float, float, float]:
    """Area, second moment and polar moment of a circular section of radius ``rb`` (m)."""
    return np.pi * rb**2, np.pi * rb**4 / 4.0, np.pi * rb**4 / 2.0


def structure_simulation(positions, particle_radius, density=7850.0, damping=0.2,
                         dt=None) -> Simulation:
    """A simulation of unbreakable bonded particles (no contacts, no gravity)."""
    st = ParticleState(np.asarray(positions, float), radius=particle_radius, density=density)
    return Simulation(st, damping=damping, dt=dt)


def add_beam_bonds(sim: Simulation, i, j, E, nu, rb, formulation="corotational",
                   **kwargs) -> TimoshenkoBond:
    """Unbreakable TBBM bonds with explicit radius ``rb`` (m) and ``f_s = 10/9``."""
    law = TimoshenkoBond(E=E, nu=nu, radius=rb, shear_factor=SHEAR_FACTOR,
                         formulation=formulation, breakable=False, **kwargs)
    return sim.add_bonds(i, j, law)


def settle(sim: Simulation, tol: float = 1e-9, max_steps: int = 5_000_000) -> int:
    """Run to rest: the thesis' criterion, fastest particle below ``tol`` (m/s)."""
    return sim.run_until_static(tol, max_steps=max_steps)
