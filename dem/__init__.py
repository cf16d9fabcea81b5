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

import os

# numba's OpenMP threads spin while they wait; on a busy machine (two jobs on two cores)
# that made a parallel step 4x slower than a serial one. Passive waiting costs nothing
# when the cores are free. Set OMP_WAIT_POLICY yourself to override.
os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")

from .contacts import BondedLaw, TimoshenkoBond  # noqa: E402
from .errors import DemError, InputError, InstabilityError, NotStaticError, SingularStructureError  # noqa: E402
from .pipeline import Stage  # noqa: E402
from .simulation import Simulation  # noqa: E402
from .state import ParticleState  # noqa: E402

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
