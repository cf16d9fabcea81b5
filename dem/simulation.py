"""The simulation: a particle state, bond groups, loads and an assembled pipeline."""

from __future__ import annotations

import math
import time
import warnings
from collections.abc import Callable

import numpy as np

from .breakage import BreakageLog, particle_damage
from .errors import InputError, InstabilityError, NotStaticError
from .fused import MIN_CHUNK, fused_runner, steps_to_next_operation
from .integrator import (
    kinetic_energy_sum,
    leapfrog_parallel,
    leapfrog_serial,
    nonfinite_particles,
)
from .loads import PointLoad
from .parallel import PARALLEL_INTEGRATION
from .pipeline import BondForces, Gravity, Pipeline, PointLoads, ResetLoads, Stage
from .quaternion import rotvec_to_quat
from .state import ParticleState, deep_overlaps
from .static import StaticResult, solve_linear_static
from .timestep import TimeStepEstimate, estimate_time_step
from .validation import check_range


class Simulation:
    """A bonded-particle DEM simulation.

    Parameters
    ----------
    particles
        The :class:`~dem.state.ParticleState` (positions, radii, densities...).
    dt
        Time step (s). ``None`` picks ``dt_safety`` times the critical step,
        estimated from the scene when the first run starts.
    damping
        Global non-viscous damping coefficient ``iota`` in [0, 1).
    gravity
        Gravitational acceleration vector (m/s^2), or ``None``.
    dt_safety
        Fraction of the critical step used when ``dt`` is ``None`` (0, 1].
    allow_unstable_dt
        Accept a ``dt`` above the estimated critical step.
    stability_guard
        With contact laws, stop with :class:`~dem.errors.InstabilityError` (recorders
        flushed) as soon as the fastest particle moves more than this fraction of the
        smallest radius in one step (default 0.5, as in scene files; see
        :class:`dem.io.StabilityGuard`): particles flung apart by a deep overlap or a
        too large dt. ``None`` turns it off.
    """

    def __init__(self, particles: ParticleState, *, dt: float | None = None,
                 damping: float = 0.0, gravity=None, dt_safety: float = 0.8,
                 allow_unstable_dt: bool = False, stability_guard: float | None = 0.5):
        if particles.n == 0:
            raise InputError("the scene has no particles (empty specimen)")
        self.state = particles
        self.damping = float(check_range("damping (iota)", damping, 0.0, 1.0,
                                         high_inclusive=False))
        self.gravity = None if gravity is None else np.asarray(
            check_range("gravity", gravity), float).reshape(3)
        self.dt_safety = float(check_range("dt_safety", dt_safety, 0.0, 1.0,
                                           low_inclusive=False))
        self._dt = None if dt is None else float(check_range("dt", dt, 0.0, None,
                                                             low_inclusive=False))
        self.allow_unstable_dt = allow_unstable_dt
        self.stability_guard = None if stability_guard is None else float(check_range(
            "stability_guard", stability_guard, 0.0, None, low_inclusive=False))
        self.bond_laws: list = []
        self.contact_laws: list = []
        #: reference overlaps of pairs that overlapped when bonded (create_bonds): the
        #: non-bonded laws see ``delta - delta_0`` on these pairs (spec section 5)
        self.overlap_ref_i = np.zeros(0, np.int64)
        self.overlap_ref_j = np.zeros(0, np.int64)
        self.overlap_ref = np.zeros(0)
        self.loads: list[PointLoad] = []
        self.extra_stages: list[tuple[int, Stage]] = []
        self.operations: list[tuple[int, Callable]] = []
        self.recorders: list = []  # dem.io recorders: begun at each run start, kept on abort
        self.breakage = BreakageLog()  # every broken bond: step, time, mode, location
        self.step_count = 0
        self.time = 0.0
        self._time_origin = (0, 0.0)  # (step, time) where the present dt took over
        #: (start step, steps in a row below tol) of a run_until_static in progress
        self.static_progress: tuple[int, int] | None = None
        self.max_speed = 0.0
        #: counts the times code outside the time step got control (each run's start,
        #: after each operation): stages that keep bounds on how far particles moved
        #: measure again when it changes. A user stage that moves particles itself (not
        #: through forces) must add 1 to it.
        self.state_epoch = 0
        #: time each stage (and the integrator, the operations) while True: wall seconds
        #: summed per name in ``stage_times`` (see :meth:`profile`); no fused loop then
        self.profile_stages = False
        self.stage_times: dict[str, float] = {}
        self.profiled_steps = 0
        self._pipeline: Pipeline | None = None
        #: run small bonded structures through one compiled loop (same results, bit for bit)
        self.fuse_small_structures = True
        self._dt_estimate: TimeStepEstimate | None = None

    # ------------------------------------------------------------------ building
    def add_bonds(self, i, j, law, **per_bond):
        """Bond particles ``i[k]``-``j[k]`` with ``law`` (a :class:`~dem.contacts.BondedLaw`).

        Bonds are kept in the order given. Sorted by their lower then upper end (the
        order :func:`dem.bond_pairs` returns), neighbouring bonds touch neighbouring
        particles' data, which a shuffled list loses (the kernel section of
        ``benchmarks/run.py`` times both)."""
        law.bind(self.state, i, j, **per_bond)
        self.bond_laws.append(law)
        self._invalidate()
        return law

    def set_reference_overlaps(self, i, j, delta0) -> None:
        """Give pairs ``i[k]``-``j[k]`` the reference overlap ``delta0[k]`` (m, >= 0).

        The non-bonded contact laws then act on those pairs through the overlap
        ``r_i + r_j - d - delta0`` (touching only while it is positive), so a pair
        bonded while overlapping starts stress free and, once its bond breaks, does
        not push with its packing overlap. A pair already in the table takes the new
        value; ``delta0 = 0`` restores the plain overlap.
        """
        n = self.state.n
        i = np.asarray(i, np.int64).ravel()
        j = np.asarray(j, np.int64).ravel()
        d0 = np.broadcast_to(np.asarray(delta0, float), i.shape).astype(float)
        if i.shape != j.shape:
            raise InputError(f"i and j must have the same length; got {i.size} and {j.size}")
        if i.size and (min(i.min(), j.min()) < 0 or max(i.max(), j.max()) >= n):
            raise InputError(f"reference-overlap particle ids must lie in [0, {n - 1}]")
        if np.any(~np.isfinite(d0)) or np.any(d0 < 0):
            raise InputError("reference overlaps must be finite and >= 0")
        lo = np.concatenate([self.overlap_ref_i, np.minimum(i, j)])
        hi = np.concatenate([self.overlap_ref_j, np.maximum(i, j)])
        val = np.concatenate([self.overlap_ref, d0])
        keys = lo * n + hi
        # keep the last value given for each pair, sorted by (i, j)
        _, first_rev = np.unique(keys[::-1], return_index=True)
        keep = keys.size - 1 - first_rev
        keep = keep[val[keep] > 0.0]
        self.overlap_ref_i, self.overlap_ref_j, self.overlap_ref = lo[keep], hi[keep], val[keep]
        self._invalidate()

    def add_contact_law(self, law):
        """Register a non-bonded contact law (it brings its own detection stage)."""
        self.contact_laws.append(law)
        self._invalidate()
        return law

    def add_load(self, ids, force=(0.0, 0.0, 0.0), moment=(0.0, 0.0, 0.0), *,
                 ramp_time: float = 0.0, time_function=None) -> PointLoad:
        """Point force (N) and moment (N m) on each particle of ``ids``."""
        ld = PointLoad(ids, force, moment, ramp_time, time_function)
        ld.validate(self.state.n)
        self.loads.append(ld)
        self._invalidate()
        return ld

    def fix(self, ids, dofs="all", velocity=None) -> None:
        """Fix dofs (``"all"``, ``"translations"``, ``"rotations"`` or names like ``"x rz"``)."""
        self.state.fix(ids, dofs, velocity)
        self._invalidate()

    def prescribe(self, ids, dofs, velocity) -> None:
        """Drive dofs of particles ``ids`` at a constant ``velocity`` 6-vector (m/s, rad/s)."""
        self.state.fix(ids, dofs, velocity)
        self._invalidate()

    def add_stage(self, stage: Stage, position: int = -1) -> None:
        """Insert a user stage (``position`` counts among force stages; -1 = last)."""
        self.extra_stages.append((position, stage))
        self._invalidate()

    def add_operation(self, func: Callable[[Simulation], None], every: int = 1) -> None:
        """Call ``func(sim)`` after every ``every``-th step (recorders, monitors)."""
        if every < 1:
            raise InputError(f"every = {every} is outside the allowed range [1, inf)")
        self.operations.append((int(every), func))

    def add_recorder(self, recorder):
        """Attach a :class:`dem.io.Recorder`: it writes a first frame when the next run
        starts, then on its own schedule, and is flushed if the run goes unstable."""
        if recorder not in self.recorders:
            self.recorders.append(recorder)
            recorder.attach(self)
        return recorder

    def abort_recorders(self, error: Exception) -> None:
        """Let every recorder keep what it has recorded before ``error`` is raised."""
        for rec in self.recorders:
            rec.abort(self, error)

    def _invalidate(self) -> None:
        self._pipeline = None
        self._dt_estimate = None

    # ------------------------------------------------------------------ pipeline
    @property
    def pipeline(self) -> Pipeline:
        """The stages this scene runs, assembled from what it contains."""
        if self._pipeline is None:
            stages: list[Stage] = [ResetLoads()]
            stages += [BondForces(law) for law in self.bond_laws]
            for law in self.contact_laws:
                stages += law.stages(self)
            if self.loads:
                stages.append(PointLoads(self.loads))
            if self.gravity is not None and np.any(self.gravity != 0):
                stages.append(Gravity(self.gravity))
            for pos, st in self.extra_stages:
                stages.insert(len(stages) if pos < 0 else pos, st)
            self._pipeline = Pipeline(stages)
            self.state.validate()
            if self.contact_laws:
                self._warn_deep_overlaps()
            for st in stages:
                st.setup(self)
        return self._pipeline

    def _warn_deep_overlaps(self) -> None:
        """Warn, naming them, about unbonded pairs that overlap by more than half the
        smaller radius (or coincide): a contact law pushes them apart violently."""
        n = self.state.n
        keys = [np.minimum(law.i, law.j) * n + np.maximum(law.i, law.j)
                for law in self.bond_laws]
        keys.append(self.overlap_ref_i * n + self.overlap_ref_j)
        pairs, ratio = deep_overlaps(self.state.pos, self.state.radius, 0.5,
                                     np.concatenate(keys))
        if pairs.size:
            shown = ", ".join(f"{i}-{j} ({100 * r:.0f} %)" for (i, j), r in
                              zip(pairs[:5].tolist(), ratio[:5]))
            more = f" and {len(pairs) - 5} more" if len(pairs) > 5 else ""
            warnings.warn(
                f"{len(pairs)} unbonded particle pairs overlap by more than half the smaller "
                f"radius or coincide: {shown}{more} (overlap over the smaller radius). The "
                "contact law will push them apart violently: move them apart, bond them, or "
                "give the pairs a reference overlap (set_reference_overlaps).", stacklevel=4)

    def describe(self) -> list[str]:
        """Names of the stages run each step, ending with the integrator."""
        names = self.pipeline.describe()
        integ = "leapfrog integrator" + (f" + non-viscous damping {self.damping:g}"
                                         if self.damping > 0 else "")
        return names + [integ]

    # ------------------------------------------------------------------ time step
    def time_step_estimate(self) -> TimeStepEstimate:
        """Critical step of the scene with every limit (cached until the scene changes)."""
        if self._dt_estimate is None:
            self._dt_estimate = estimate_time_step(self)
        return self._dt_estimate

    @property
    def dt(self) -> float:
        if self._dt is None:
            est = self.time_step_estimate()
            if not np.isfinite(est.critical):
                raise InputError("no time step given and none can be estimated: pass dt")
            self._dt = self.dt_safety * est.critical
        return self._dt

    @dt.setter
    def dt(self, value: float) -> None:
        self._dt = float(check_range("dt", value, 0.0, None, low_inclusive=False))
        self._time_origin = (self.step_count, self.time)  # time goes on from here
        self._dt_checked = False

    def _check_dt(self) -> None:
        if getattr(self, "_dt_checked", False) or self.allow_unstable_dt:
            return
        est = self.time_step_estimate()
        if self.dt > est.critical:
            raise InputError(
                f"dt = {self.dt:.3e} s is above the critical step: {est}. "
                "Use dt <= the critical step, or pass allow_unstable_dt=True to insist.")
        self._dt_checked = True

    # ------------------------------------------------------------------ stepping
    def step(self) -> None:
        """Advance one time step."""
        self.run(1)

    def run(self, steps: int | None = None, *, until: float | None = None) -> Simulation:
        """Run ``steps`` steps (a whole number >= 0), or until simulated time ``until`` (s,
        not before the present time)."""
        if (steps is None) == (until is None):
            raise InputError("run() needs exactly one of steps or until")
        if steps is not None:
            check_range("steps", steps, 0, None)
            if int(steps) != steps:
                raise InputError(f"steps = {steps} must be a whole number of steps")
        else:
            check_range("until (s)", until)
            if until < self.time:
                raise InputError(f"until = {until:g} s is before the simulation's time "
                                 f"t = {self.time:g} s: give until >= t, or steps")
        pipe = self.pipeline
        self._check_dt()
        if until is not None:
            steps = max(0, int(math.ceil((until - self.time) / self.dt - 1e-9)))
        self._advance(pipe, int(steps), None)
        return self

    def run_until_static(self, tol: float = 1e-9, *, max_steps: int = 10_000_000,
                         confirm: int = 10, min_steps: int = 10) -> int:
        """Step until the fastest particle (``max(|v|, |w| r)``) stays below ``tol`` (m/s)
        for ``confirm`` consecutive steps, after the loads have settled.

        Returns the steps taken; raises :class:`NotStaticError` at ``max_steps``. A call
        after one that was interrupted (an exception in an operation, or a restored
        snapshot of a run in progress) continues that run: its steps and its count of
        steps below ``tol``.
        """
        check_range("tol", tol, 0.0, None, low_inclusive=False)
        pipe = self.pipeline
        self._check_dt()
        settle = max([ld.settled_by() for ld in self.loads], default=0.0)
        if not np.isfinite(settle):
            raise InputError("run_until_static needs loads that settle (no time_function)")
        # a static run interrupted (or restored from a snapshot taken during one) goes on
        # counting from its start, so it stops where the uninterrupted run would have
        start, below = self.static_progress or (self.step_count, 0)
        done = self.step_count - start
        self.static_progress = (start, below)
        taken = done + self._advance(pipe, max(max_steps - done, 0),
                                     (tol, confirm, min_steps, settle), done, below)
        self.static_progress = None
        if taken >= max_steps:
            floor = self.speed_resolution()
            hint = (f" The tolerance is near the speed resolution of double precision here "
                    f"({floor:.1e} m/s = eps |x|max / dt): use tol >= {10 * floor:.0e}."
                    if tol < 10 * floor else "")
            raise NotStaticError(
                f"not static after {max_steps} steps (t = {self.time:.4e} s): fastest particle "
                f"moves at {self.max_speed:.3e} m/s, tolerance {tol:.1e} m/s. Raise max_steps, "
                f"add global damping (damping=0.1..0.7) or loosen tol.{hint}")
        return self.step_count - start

    def speed_resolution(self) -> float:
        """Smallest speed a step can still resolve: ``eps max|x| / dt`` (m/s)."""
        return float(np.finfo(float).eps * np.max(np.abs(self.state.pos)) / self.dt)

    def _integrator(self):
        """The integrator variant a run of this scene uses (parallel from
        :data:`~dem.parallel.PARALLEL_INTEGRATION` particles) and the inverse masses and
        inertias it takes."""
        st = self.state
        inv_m = np.where(st.mass > 0, 1.0 / st.mass, 0.0)
        inv_i = np.where(st.inertia > 0, 1.0 / st.inertia, 0.0)
        return (leapfrog_parallel if st.n >= PARALLEL_INTEGRATION else leapfrog_serial,
                inv_m, inv_i)

    def compile_integrator(self) -> None:
        """Compile (or load from numba's cache) the integrator variant a run of this scene
        uses, by a step of zero length on copies of the state: nothing moves (what a
        warm-up of the kernels calls)."""
        integrate, inv_m, inv_i = self._integrator()
        st = self.state
        integrate(st.pos.copy(), st.vel.copy(), st.omega.copy(), st.quat.copy(),
                  st.force.copy(), st.torque.copy(), inv_m, inv_i, st.radius, st.fixed,
                  st.prescribed, 0.0, self.damping)

    def _advance(self, pipe: Pipeline, steps: int, static, k0: int = 0,
                 below: int = 0) -> int:
        st = self.state
        dt = self.dt
        integrate, inv_m, inv_i = self._integrator()
        vlim = self._guard_limit()
        stages = pipe.stages
        ops = self.operations
        self.state_epoch += 1
        for rec in self.recorders:
            rec.begin(self)
        timed = self.profile_stages
        if timed:
            prof = self.stage_times
            names = [s.name for s in stages] + ["integrator", "operations"]
            for name in names:
                prof.setdefault(name, 0.0)
            clock = time.perf_counter
        if not timed and self.fuse_small_structures and self._uniform_time() and all(
                every >= MIN_CHUNK for every, _ in ops):
            fused = fused_runner(self, stages)
            if fused is not None:
                return self._advance_fused(fused, steps, static, k0, below)
        if static is not None:
            tol2 = static[0] ** 2
        for k in range(steps):
            if timed:
                for s, name in zip(stages, names):
                    t0 = clock()
                    s.apply(self)
                    prof[name] += clock() - t0
                t0 = clock()
            else:
                for s in stages:
                    s.apply(self)
            vmax2, bad = integrate(st.pos, st.vel, st.omega, st.quat, st.force, st.torque,
                                   inv_m, inv_i, st.radius, st.fixed, st.prescribed, dt,
                                   self.damping)
            if timed:
                t1 = clock()
                prof["integrator"] += t1 - t0
                self.profiled_steps += 1
            self.step_count += 1
            self.time = self._clock() if self._uniform_time() else self.time + dt
            if bad:
                self._raise_unstable()
            self.max_speed = math.sqrt(vmax2)
            if self.max_speed > vlim:
                self._trip_guard()
            if static is not None:  # counted before the operations, which may checkpoint
                slow = vmax2 < tol2 and k0 + k + 1 >= static[2] and self.time >= static[3]
                below = below + 1 if slow else 0
                self.static_progress = (self.static_progress[0], below)
            for every, func in ops:
                if self.step_count % every == 0:
                    func(self)
                    self.state_epoch += 1
            if timed:
                prof["operations"] += clock() - t1
            if static is not None and below >= static[1]:
                return k + 1
        return steps

    def _advance_fused(self, fused, steps: int, static, k0: int = 0, below: int = 0) -> int:
        """:meth:`_advance` through one compiled loop (see :mod:`dem.fused`), returning to
        Python only when an operation is due, the run ends or it goes unstable."""
        k = 0
        ops = self.operations
        while k < steps:
            n = steps_to_next_operation(ops, self.step_count, steps - k)
            taken, vmax2, bad, below, done = fused.run(n, k0 + k, static, below)
            if static is not None:
                self.static_progress = (self.static_progress[0], int(below))
            k += taken
            self.step_count += taken
            self.time = self._clock()
            self.max_speed = math.sqrt(vmax2)
            if bad:
                self._raise_unstable()
            if self.max_speed > self._guard_limit():
                self._trip_guard()
            for every, func in ops:
                if self.step_count % every == 0:
                    func(self)
                    self.state_epoch += 1
            if done:
                return k
        return steps

    def profile(self) -> list[dict]:
        """Where the time of the steps run with ``profile_stages = True`` went: one row
        per stage (in pipeline order), then the integrator and the operations, with wall
        seconds, milliseconds per step and share of the total."""
        total = sum(self.stage_times.values())
        n = max(self.profiled_steps, 1)
        return [{"stage": name, "s": t, "ms_per_step": 1e3 * t / n,
                 "share": t / total if total > 0 else 0.0}
                for name, t in self.stage_times.items()]

    def _uniform_time(self) -> bool:
        return True

    def _clock(self) -> float:
        """Simulated time (s) of the present step: steps since the time step last changed
        times dt, so a changed dt neither rewrites the past nor drifts by rounding."""
        step0, t0 = getattr(self, "_time_origin", (0, 0.0))
        return t0 + (self.step_count - step0) * self.dt

    def _guard_limit(self) -> float:
        """Fastest speed (m/s) the stability guard allows: the fraction of the smallest
        radius per step; no limit without contact laws (free flight cannot blow up, and
        bonds alone that blow up end in non-finite values, which stop the run anyway)."""
        if self.stability_guard is None or not self.contact_laws:
            return math.inf
        return self.stability_guard * float(np.min(self.state.radius)) / self.dt

    def _trip_guard(self) -> None:
        from .io.stability import StabilityGuard

        StabilityGuard(self.stability_guard).trip(self)

    def _raise_unstable(self):
        st = self.state
        ids = nonfinite_particles(st.pos, st.vel, st.omega, st.force, st.torque)
        ids = list(ids)[:10]
        err = InstabilityError(
            f"the run went unstable at step {self.step_count} (t = {self.time:.4e} s): "
            f"non-finite position or velocity of particles {ids}. The time step "
            f"dt = {self.dt:.3e} s is probably too large for the stiffest bond or contact "
            f"(critical {self.time_step_estimate().critical:.3e} s): reduce dt or dt_safety.",
            step=self.step_count, particles=ids)
        self.abort_recorders(err)
        raise err

    def on_bonds_broken(self, law, count: int) -> None:
        """Hook called by the bond stage when bonds break: log them, and let the contact
        laws treat the freed pairs in this same step (breakage hands over to contact)."""
        idx = law.broken_at(self.step_count)
        if idx.size != count:
            raise RuntimeError(
                f"bond law {law.name!r} ({type(law).__name__}) reported {count} bonds broken "
                f"in step {self.step_count} but marked {idx.size} with that break_step: a law "
                "that overrides compute() must mark intact, mode and break_step of each bond "
                "it breaks (see dem.BondedLaw.compute)")
        self.breakage.record(self, law, idx)
        for c in self.contact_laws:
            if hasattr(c, "bonds_broken"):
                c.bonds_broken(self, law, idx)

    def particle_damage(self) -> np.ndarray:
        """Damage ``D_m = 1 - B/B0`` per particle (NaN where a particle never had bonds)."""
        return particle_damage(self)

    # ------------------------------------------------------------------ static
    def solve_static(self, apply: bool = False) -> StaticResult:
        """Linear static solution about the current configuration.

        With ``apply=True`` the displacements and rotations are written into the
        state and the bond forces set from them, so a dynamic run can continue.
        """
        res = solve_linear_static(self)
        if apply:
            st = self.state
            st.pos += res.displacement
            dq = rotvec_to_quat(res.rotation)
            w1, v1 = dq[:, :1], dq[:, 1:]
            w2, v2 = st.quat[:, :1], st.quat[:, 1:]
            st.quat = np.column_stack([w1 * w2 - np.sum(v1 * v2, 1, keepdims=True),
                                       w1 * v2 + w2 * v1 + np.cross(v1, v2)])
            for law in self.bond_laws:
                law.set_from_static(st, res.u)
        return res

    # ------------------------------------------------------------------ results
    @property
    def positions(self) -> np.ndarray:
        return self.state.pos.copy()

    @property
    def displacements(self) -> np.ndarray:
        return self.state.displacement

    @property
    def rotations(self) -> np.ndarray:
        return self.state.rotation

    def bond_forces(self, local: bool = True) -> np.ndarray:
        """End forces of all bonds, (n_bonds, 12), in the local frames (or global restoring
        loads on the particles with ``local=False``)."""
        parts = [law.local_forces() if local else law.end_loads() for law in self.bond_laws]
        return np.concatenate(parts) if parts else np.zeros((0, 12))

    @property
    def bond_intact(self) -> np.ndarray:
        parts = [law.intact for law in self.bond_laws]
        return np.concatenate(parts) if parts else np.zeros(0, bool)

    @property
    def bond_modes(self) -> np.ndarray:
        parts = [law.mode for law in self.bond_laws]
        return np.concatenate(parts) if parts else np.zeros(0, np.int8)

    def kinetic_energy(self) -> float:
        """Translational plus rotational kinetic energy of the particles (J)."""
        st = self.state
        return float(kinetic_energy_sum(st.mass, st.vel, st.inertia, st.omega))
