"""A fused time loop for small bonded structures: every stage of a step in one numba call.

A structure of a few particles (the verification cases, a calibration beam) costs far less
in arithmetic than in Python: each stage of :class:`~dem.pipeline.Pipeline` is a Python
call and a numba dispatch, about 10 us a step in all. When a scene's pipeline is only
``reset loads -> one bond group -> point loads (ramps) -> gravity``, unbreakable bonds,
serial sizes, :func:`fused_runner` returns a runner that does whole chunks of steps in one
compiled loop (the law's :meth:`~dem.BondedLaw.fused`: the engine's ``fused_loop`` around
its kernel, or a law's own), with the very same kernels in the same order, so the results
are bit for bit those of the stage loop. Anything else (contacts, user stages, breakable
bonds, time functions, parallel sizes) keeps the stage loop. Operations and recorders
still run on their schedule: the loop returns to Python at each step one of them is due.
"""

from __future__ import annotations

import numpy as np

from .parallel import PARALLEL_BONDS, PARALLEL_PARTICLES
from .pipeline import BondForces, Gravity, PointLoads, ResetLoads

#: below this many steps between Python calls fusing is not worth a dispatch
MIN_CHUNK = 4


class FusedRunner:
    """Runs chunks of steps of one simulation through :func:`_fused_loop`."""

    def __init__(self, sim, stage: BondForces, loads: list, gravity, fused):
        self.sim = sim
        self.stage = stage
        self.law = stage.law
        self.fused = fused
        st = sim.state
        if loads:
            self.lid = np.concatenate([ld.ids for ld in loads])
            self.lf = np.ascontiguousarray(np.concatenate([ld.force for ld in loads]))
            self.lm = np.ascontiguousarray(np.concatenate([ld.moment for ld in loads]))
            self.lramp = np.concatenate([np.full(ld.ids.size, ld.ramp_time) for ld in loads])
        else:
            self.lid = np.zeros(0, np.int64)
            self.lf = np.zeros((0, 3))
            self.lm = np.zeros((0, 3))
            self.lramp = np.zeros(0)
        self.g = np.zeros(3) if gravity is None else np.asarray(gravity.g, float)
        self.has_g = gravity is not None
        self.inv_m = np.where(st.mass > 0, 1.0 / st.mass, 0.0)
        self.inv_i = np.where(st.inertia > 0, 1.0 / st.inertia, 0.0)

    def run(self, nsteps: int, k0: int, static, below: int):
        """``nsteps`` steps from the simulation's current step; see :func:`_fused_loop`."""
        sim, st, law = self.sim, self.sim.state, self.law
        if static is None:
            tol2, confirm, min_steps, settle = 0.0, 0, 0, 0.0
        else:
            tol2, confirm, min_steps, settle = static[0] ** 2, static[1], static[2], static[3]
        loop, bond = self.fused
        return loop(
            nsteps, sim.step_count, k0, sim.dt, sim.damping, st.pos, st.vel, st.omega, st.quat,
            st.force, st.torque, self.inv_m, self.inv_i, st.radius, st.fixed, st.prescribed,
            st.mass, bond, law.end_loads(), self.stage.ptr, self.stage.ent, self.lid, self.lf,
            self.lm, self.lramp, self.g, self.has_g, static is not None, tol2, int(confirm),
            int(min_steps), float(settle), int(below))


def fused_runner(sim, stages) -> FusedRunner | None:
    """A :class:`FusedRunner` if the pipeline ``stages`` can run fused, else ``None``."""
    st = sim.state
    if st.n >= PARALLEL_PARTICLES or len(stages) < 2:
        return None
    if type(stages[0]) is not ResetLoads or type(stages[1]) is not BondForces:
        return None
    stage = stages[1]
    law = stage.law
    if law.n_bonds >= PARALLEL_BONDS or stage.parallel:
        return None
    fused = law.fused()
    if fused is None:
        return None
    loads, gravity = [], None
    for s in stages[2:]:
        if type(s) is PointLoads and loads == [] and gravity is None:
            loads = s.loads
            if any(ld.time_function is not None for ld in loads):
                return None
        elif type(s) is Gravity and gravity is None:
            gravity = s
        else:
            return None
    return FusedRunner(sim, stage, loads, gravity, fused)


def steps_to_next_operation(ops, step: int, limit: int) -> int:
    """Steps from ``step`` until one of ``ops`` (``(every, func)``) is due, at most
    ``limit``."""
    n = limit
    for every, _ in ops:
        n = min(n, every - step % every)
    return max(1, n)


__all__ = ["FusedRunner", "fused_runner", "steps_to_next_operation", "MIN_CHUNK"]
