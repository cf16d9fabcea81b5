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

# How long numba's OpenMP threads spin before they sleep between parallel loops. A step
# is several short parallel loops with Python in between: sleeping at once (passive)
# made every loop wait for a thread to wake, 9.8-11.2 ms per step of the thesis-size
# compression test on two idle cores against 5.8-6.5 ms with a short spin; spinning for
# ever (active) made the step slower than passive on a busy machine. A short spin
# (GOMP_SPINCOUNT 30000) was the fastest of the three with the cores idle and with two
# other busy processes. It must be set before numba starts its threads; set
# OMP_WAIT_POLICY or GOMP_SPINCOUNT yourself to override.
if "OMP_WAIT_POLICY" not in os.environ:
    os.environ.setdefault("GOMP_SPINCOUNT", "30000")

from .vector_width import prefer_wide_vectors  # noqa: E402

prefer_wide_vectors()  # before numba compiles anything: see dem.vector_width

from .contacts import BondedLaw, ParallelBond, TimoshenkoBond  # noqa: E402
from .errors import DemError, InputError, InstabilityError, NotStaticError, SingularStructureError  # noqa: E402
from .pipeline import Stage  # noqa: E402
from .registry import register  # noqa: E402
from .simulation import Simulation  # noqa: E402
from .state import ParticleState  # noqa: E402

__version__ = "0.1.0"

__all__ = [
    "BondedLaw",
    "DemError",
    "InputError",
    "InstabilityError",
    "NotStaticError",
    "ParallelBond",
    "ParticleState",
    "Simulation",
    "SingularStructureError",
    "Stage",
    "TimoshenkoBond",
    "register",
]
