"""Stop a run the moment it goes unstable, naming the step, the particles and a remedy.

The integrator already stops on NaN or infinity. :class:`StabilityGuard` stops
earlier, when the fastest particle moves more than a fraction of its radius in
one step: in a bonded or contact model that only happens when the time step is
too large or a load is absurd, and the kinetic energy is about to explode.
"""

from __future__ import annotations

import math

import numpy as np

from ..errors import InstabilityError
from ..validation import check_range


class StabilityGuard:
    """Raise :class:`~dem.errors.InstabilityError` when ``max(|v|, |w| r) dt`` exceeds
    ``fraction`` times the smallest particle radius, or the kinetic energy is not finite.

    Attach with ``guard.attach(sim)`` (checked after every ``every``-th step; the check
    reads one number, so ``every=1`` costs next to nothing). Recorders are flushed
    before the error is raised.
    """

    def __init__(self, fraction: float = 0.5, every: int = 1):
        self.fraction = float(check_range("fraction", fraction, 0.0, None,
                                          low_inclusive=False))
        self.every = int(check_range("every", every, 1.0, None))
        self._dt = None
        self._vlim = math.inf

    def attach(self, sim) -> StabilityGuard:
        sim.add_operation(self.check, every=self.every)
        return self

    def check(self, sim) -> None:
        """Raise if the step just taken was unstable."""
        dt = sim.dt
        if dt != self._dt:
            self._dt = dt
            self._vlim = self.fraction * float(np.min(sim.state.radius)) / dt
        if sim.max_speed > self._vlim or not math.isfinite(sim.max_speed):
            self.trip(sim)

    def trip(self, sim) -> None:
        st = sim.state
        with np.errstate(all="ignore"):
            v = np.maximum(np.linalg.norm(st.vel, axis=1),
                           np.linalg.norm(st.omega, axis=1) * st.radius)
            ratio = np.nan_to_num(v * sim.dt / st.radius, nan=np.inf)
            ke = sim.kinetic_energy()
        worst = np.argsort(-ratio, kind="stable")
        ids = [int(p) for p in worst[:10] if ratio[p] > self.fraction] or [int(worst[0])]
        crit = sim.time_step_estimate().critical
        err = InstabilityError(
            f"the run went unstable at step {sim.step_count} (t = {sim.time:.4e} s): "
            f"particles {ids} moved up to {ratio[ids[0]]:.3g} of their radius in one step "
            f"(speed {v[ids[0]]:.3e} m/s, limit {self.fraction:g}); kinetic energy "
            f"{ke:.3e} J. Reduce dt = {sim.dt:.3e} s (critical {crit:.3e} s) or dt_safety, "
            "add damping, or check the loads and prescribed velocities on these particles.",
            step=sim.step_count, particles=ids)
        sim.abort_recorders(err)
        raise err
