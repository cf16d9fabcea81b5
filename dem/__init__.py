"""dem: bonded-particle DEM with the Edinburgh Bonded Particle Model (EBPM).

Quick start::

    import numpy as np
    import dem

    pos = np.column_stack([np.linspace(0, 4, 9), np.zeros(9), np.zeros(9)])
    sim = dem.Simulation(dem.ParticleState(pos, radius=0.1, density=7850), damping=0.2)
    sim.add_bonds(np.arange(8), np.arange(1, 9), dem.TimoshenkoBond(E=200e9, nu=0.3))
    sim.fix(0, "all")
    sim.add_load(8, force=(0, 1e5, 0))
    print(sim.solve_static().displacement[-1])
"""

from .contacts import BondedLaw, TimoshenkoBond
from .errors import DemError, InputError, InstabilityError, NotStaticError, SingularStructureError
from .pipeline import Stage
from .simulation import Simulation
from .state import ParticleState

__version__ = "0.1.0"

__all__ = [
    "BondedLaw",
    "DemError",
    "InputError",
    "InstabilityError",
    "NotStaticError",
    "ParticleState",
    "Simulation",
    "SingularStructureError",
    "Stage",
    "TimoshenkoBond",
]
