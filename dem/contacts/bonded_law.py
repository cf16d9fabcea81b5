"""The bonded-law interface: a group of bonds sharing one force law.

A law holds its per-bond arrays (structure of arrays) and one or more numba
kernels. Each step the engine calls :meth:`BondedLaw.compute`, which writes the
restoring forces and moments on both ends of every bond into ``out``; the engine
then gathers them onto the particles race-free. A new law subclasses
:class:`BondedLaw`, allocates what it needs in :meth:`setup` and fills ``out``
with its own ``@numba.njit`` kernel: no edit of the package is needed. A law may
instead add its loads onto the particles itself (:meth:`BondedLaw.accumulate`, where
:attr:`BondedLaw.adds_loads_directly`), as the co-rotational TBBM does at parallel sizes;
it then fills ``out`` only when asked (:meth:`BondedLaw.end_loads`).
"""

from __future__ import annotations

from abc import ABC, abstractmethod

import numpy as np

from ..validation import check_indices

#: Failure modes recorded per bond (``mode`` array). 0 means intact.
BOND_MODES = {0: "intact", 1: "compression", 2: "tension", 3: "shear", 4: "other"}


class BondedLaw(ABC):
    """Abstract bonded contact law for a group of bonds between particles ``i`` and ``j``.

    Attributes set by :meth:`bind` (all length ``n_bonds``):

    - ``i``, ``j``: particle indices of ends A (alpha) and B (beta);
    - ``intact``: bool, False once broken (for good);
    - ``mode``: int8 failure mode, see :data:`BOND_MODES`;
    - ``break_step``, ``break_time``: when it broke (-1 / nan while intact).

    ``out`` rows written by :meth:`compute` are
    ``[F_A (3), M_A (3), F_B (3), M_B (3)]`` in the global frame, in N and N m:
    what the bond applies to each particle.
    """

    #: short registry name, e.g. ``"timoshenko"``
    name: str = "bond"

    #: set by a consumer that reads the rows of ``out`` every step (the energy balance):
    #: the engine then always calls :meth:`compute` and gathers, never :meth:`accumulate`
    keep_end_loads: bool = False

    #: True where the engine may call :meth:`accumulate` instead of :meth:`compute` plus
    #: the gather (a law that can add its loads onto the particles race-free itself)
    adds_loads_directly: bool = False

    def bind(self, state, i, j, **per_bond) -> None:
        """Attach the law to bonds ``i``-``j`` of ``state`` and allocate its arrays."""
        self.i = check_indices("bond end i", i, state.n)
        self.j = check_indices("bond end j", j, state.n)
        if self.i.shape != self.j.shape:
            raise ValueError("bond end arrays i and j must have the same length")
        if np.any(self.i == self.j):
            k = int(np.flatnonzero(self.i == self.j)[0])
            raise ValueError(f"bond {k} joins particle {self.i[k]} to itself")
        nb = self.i.size
        self.intact = np.ones(nb, bool)
        self.mode = np.zeros(nb, np.int8)
        self.break_step = np.full(nb, -1, np.int64)
        self.break_time = np.full(nb, np.nan)
        self.out = np.zeros((nb, 12))
        self.setup(state, **per_bond)

    @property
    def n_bonds(self) -> int:
        return int(self.i.size)

    @abstractmethod
    def setup(self, state, **per_bond) -> None:
        """Allocate per-bond arrays (geometry, stiffness, strengths, history)."""

    @abstractmethod
    def compute(self, state, dt: float, step: int, time: float) -> int:
        """Fill ``self.out`` for the current configuration; return bonds broken this step.

        A bond that breaks must be marked in ``intact``/``mode``/``break_step``/
        ``break_time`` and contribute no force from then on.
        """

    # Optional capabilities -------------------------------------------------
    def accumulate(self, state, dt: float, step: int, time: float) -> int:
        """Add the end loads of the current configuration straight onto ``state.force``
        and ``state.torque`` (no rows of ``out``); return bonds broken this step. Only
        called where :attr:`adds_loads_directly` is True."""
        raise NotImplementedError(f"{type(self).__name__} fills out rows; it does not "
                                  "accumulate")

    def end_loads(self) -> np.ndarray:
        """Global end loads on the particles (n_bonds, 12), the layout of ``out``. A law
        that accumulates computes them when asked; the default returns ``out``."""
        return self.out

    def stiffness_triplets(self, state):
        """Global stiffness entries ``(rows, cols, values)`` over dofs ``6 p + k``.

        Needed by the linear static solver; laws that cannot linearise raise.
        """
        raise NotImplementedError(f"{type(self).__name__} has no linear stiffness")

    def critical_time_step(self, state) -> float:
        """Largest stable step this law alone allows (s); ``inf`` if unknown.

        It must bound the assembled structure, not one spring: a particle with
        several bonds vibrates faster (a Gershgorin row sum over its bonds is a
        safe bound). Laws with :meth:`stiffness_triplets` also get the engine's
        Gershgorin bound of the whole structure.
        """
        return np.inf

    def broken_at(self, step: int) -> np.ndarray:
        """Indices of the bonds that broke in ``step``."""
        return np.flatnonzero(self.break_step == step)

    def compact(self, keep: np.ndarray) -> None:  # noqa: B027 (optional hook)
        """Only the bonds ``keep`` (sorted indices) are intact: a law may stop computing
        the others, whose ``out`` rows are no longer gathered. Called by the pipeline when
        it rebuilds its gather index after bonds broke; the default computes every bond."""

    def set_from_static(self, state, u: np.ndarray) -> None:  # noqa: B027 (optional hook)
        """Set any force history from a static displacement ``u`` (n, 6)."""

    def local_forces(self) -> np.ndarray:
        """End forces in each bond's local frame (n_bonds, 12), if the law keeps them."""
        raise NotImplementedError

    def broken_summary(self) -> dict:
        """Count of broken bonds by mode name."""
        counts = np.bincount(self.mode, minlength=len(BOND_MODES))
        return {BOND_MODES[k]: int(counts[k]) for k in range(1, len(BOND_MODES))}
