"""A fused time loop for small bonded structures: every stage of a step in one numba call.

A structure of a few particles (the verification cases, a calibration beam) costs far less
in arithmetic than in Python: each stage of :class:`~dem.pipeline.Pipeline` is a Python
call and a numba dispatch, about 10 us a step in all. When a scene's pipeline is only
``reset loads -> one TBBM bond group -> point loads (ramps) -> gravity``, unbreakable
bonds, serial sizes, :func:`fused_runner` returns a runner that does whole chunks of steps
in one compiled loop, with the very same kernels in the same order, so the results are
bit for bit those of the stage loop. Anything else (contacts, user stages, breakable
bonds, time functions, parallel sizes) keeps the stage loop. Operations and recorders
still run on their schedule: the loop returns to Python at each step one of them is due.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from .contacts.timoshenko import PARALLEL_THRESHOLD, TimoshenkoBond, _corot_serial, _incr_serial
from .gather import gather_serial
from .integrator import leapfrog_serial
from .loads import add_gravity
from .pipeline import BondForces, Gravity, PointLoads, ResetLoads

#: below this many steps between Python calls fusing is not worth a dispatch
MIN_CHUNK = 4


@nb.njit(cache=True)
def _fused_loop(nsteps, step0, k0, dt, iota, corot, pos, vel, omega, quat, force, torque,
                inv_m, inv_i, radius, fixed, prescribed, mass, bi, bj, L0, kb, geom, strength,
                tau_factor, qea, qeb, bowing, qframe, fresh, intact, modes, break_step, floc,
                out, flag, nflag, keep_floc, live, ptr, ent, lid, lf, lm, lramp, g, has_g,
                static, tol2, confirm, min_steps, settle, below):
    """Run up to ``nsteps`` steps; returns ``(taken, vmax2, bad, below, done)``: steps
    taken, the last squared top speed, 1 if a value went non-finite, the static
    counter, and 1 if the static criterion was met."""
    vmax2 = 0.0
    for s in range(nsteps):
        step = step0 + s
        t = step * dt
        force[:, :] = 0.0
        torque[:, :] = 0.0
        if corot:
            _corot_serial(bi, bj, pos, quat, L0, kb, geom, strength, tau_factor, qea, qeb,
                          bowing, intact, modes, break_step, step, floc, out, flag, nflag,
                          keep_floc, live)
        else:
            _incr_serial(bi, bj, pos, omega, dt, L0, kb, geom, strength, tau_factor, qframe,
                         fresh, intact, modes, break_step, step, floc, out)
        gather_serial(ptr, ent, out, force, torque)
        for r in range(lid.shape[0]):
            fac = min(1.0, t / lramp[r]) if lramp[r] > 0.0 else 1.0
            p = lid[r]
            for c in range(3):
                force[p, c] += fac * lf[r, c]
                torque[p, c] += fac * lm[r, c]
        if has_g:
            add_gravity(mass, g, force)
        vmax2, bad = leapfrog_serial(pos, vel, omega, quat, force, torque, inv_m, inv_i,
                                     radius, fixed, prescribed, dt, iota)
        if bad:
            return s + 1, vmax2, 1, below, 0
        if static:
            if vmax2 < tol2 and k0 + s + 1 >= min_steps and (step + 1) * dt >= settle:
                below += 1
                if below >= confirm:
                    return s + 1, vmax2, 0, below, 1
            else:
                below = 0
    return nsteps, vmax2, 0, below, 0


class FusedRunner:
    """Runs chunks of steps of one simulation through :func:`_fused_loop`."""

    def __init__(self, sim, stage: BondForces, loads: list, gravity):
        self.sim = sim
        self.stage = stage
        self.law = stage.law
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
        return _fused_loop(
            nsteps, sim.step_count, k0, sim.dt, sim.damping, law.formulation == "corotational",
            st.pos, st.vel, st.omega, st.quat, st.force, st.torque, self.inv_m, self.inv_i,
            st.radius, st.fixed, st.prescribed, st.mass, law.i, law.j, law.L0, law.k,
            law.geom, law.strength, law.tau_factor, law.qea, law.qeb, law.bowing,
            law.qframe, law.fresh, law.intact, law.mode, law.break_step, law.floc, law.out,
            law._flag, law._nflag, law.store_local_forces, law.live, self.stage.ptr, self.stage.ent,
            self.lid, self.lf, self.lm, self.lramp, self.g, self.has_g, static is not None, tol2,
            int(confirm), int(min_steps), float(settle), int(below))


def fused_runner(sim, stages) -> FusedRunner | None:
    """A :class:`FusedRunner` if the pipeline ``stages`` can run fused, else ``None``."""
    from .simulation import PARALLEL_PARTICLES

    st = sim.state
    if st.n >= PARALLEL_PARTICLES or len(stages) < 2:
        return None
    if type(stages[0]) is not ResetLoads or type(stages[1]) is not BondForces:
        return None
    stage = stages[1]
    law = stage.law
    if (type(law) is not TimoshenkoBond or law.n_bonds >= PARALLEL_THRESHOLD or stage.parallel
            or not np.all(np.isinf(law.strength))):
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
    return FusedRunner(sim, stage, loads, gravity)


def steps_to_next_operation(ops, step: int, limit: int) -> int:
    """Steps from ``step`` until one of ``ops`` (``(every, func)``) is due, at most
    ``limit``."""
    n = limit
    for every, _ in ops:
        n = min(n, every - step % every)
    return max(1, n)


__all__ = ["FusedRunner", "fused_runner", "steps_to_next_operation", "MIN_CHUNK", "math"]
