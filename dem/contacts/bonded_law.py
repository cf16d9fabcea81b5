"""The bonded-law interface: a group of bonds sharing one force law, run by the bond engine.

A law provides its parameters, its per-bond state and one compiled kernel; the engine
(:mod:`dem.contacts.bond_loops`, compiled and cached by :mod:`dem.kernel_templates`) owns
what every bonded law shares: the bond geometry, breakage bookkeeping, the loads on both
particles, serial and parallel variants, on-disk caching. A new law subclasses
:class:`BondedLaw`, fills ``self.params`` (and sizes its history) in :meth:`setup` and
returns its kernel from :meth:`kernel`; nothing else in the package changes.

Kernel contract (a ``numba.njit`` function, ``inline="always"`` for speed)::

    f, m, mode, ratio = kernel(p, h, l, l0, ai, aj, du, dth, tha, thb, dt)

``p`` is the bond's parameter row (``params[b]``, floats), ``h`` its history row
(``hist[b]``, floats the kernel may update; zeroed when the bond breaks); ``l``, ``l0`` the
current and initial chord lengths (m); ``ai``, ``aj`` the distances from A's and B's
centres to the contact point (m, ``ai + aj = l``); ``du`` the displacement of B's contact point
relative to A's this step and ``dth`` the relative rotation ``(w_B - w_A) dt`` (m, rad);
``tha``, ``thb`` the end rotations of A and B relative to the co-rotated bond frame (rad,
total; zeros unless :attr:`BondedLaw.needs_end_rotations`); ``dt`` (s). All vectors are
3-tuples in the bond frame, whose first axis runs along the chord from A to B and which
turns with the bond (so history kept in it stays objective). The kernel returns the force
``f`` (N) and the moment ``m`` (N m, about the contact point) that the bond applies to B,
in the bond frame (A gets the opposite force, and the moments that balance), a failure
``mode`` (0 holds, else a key of :data:`BOND_MODES`) and ``ratio``, the bond's largest
stress over strength (its utilisation). The contact point lies on the line of centres at
``r_A / (r_A + r_B)`` of the chord from A.

Declared capabilities (base-class methods a law overrides where it can do better):
:meth:`stiffness_triplets` (the tangent stiffness, for ``solve_static`` and the Gershgorin
step; derived from the kernel numerically by default), :meth:`set_from_static` (the
history of a linear static solution, for ``solve_static(apply=True)``; one virtual step of
the kernel by default), :meth:`elastic_energy` (for ``EnergyBalance``), :meth:`stresses`
with :attr:`stress_measures` (names and units, for fields, recorders and plots) and
:attr:`strength_columns`, :attr:`overlays_contact`. A law
with a hand-written loop overrides :meth:`compute` (and may add its loads straight onto
the particles, :meth:`accumulate`); the bookkeeping contract is then stated there.
"""

from __future__ import annotations

import weakref

import numba as nb
import numpy as np

from ..errors import InputError
from ..validation import check_indices
from . import bond_loops
from .bond_geometry import initial_frames
from .bond_partition import BondParts

#: each accumulating law's split of its bonds into parts (derived from ``live``, so kept
#: outside the law and out of snapshots)
_PARTS: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()

#: each engine law's compiled loops (kept outside the law and out of snapshots)
_LOOPS: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()

#: Failure modes recorded per bond (``mode`` array). 0 means intact.
BOND_MODES = {0: "intact", 1: "compression", 2: "tension", 3: "shear", 4: "other"}
N_MODES = len(BOND_MODES)


@nb.njit(cache=True)
def count_modes(mode: np.ndarray) -> np.ndarray:
    """How many bonds are in each mode of :data:`BOND_MODES` (``N_MODES`` counts)
    given every bond's ``mode``; a mode outside them is not counted. One pass, without
    the integer copy of the modes ``np.bincount`` makes."""
    counts = np.zeros(N_MODES, np.int64)
    for b in range(mode.shape[0]):
        m = mode[b]
        if 0 <= m < N_MODES:
            counts[m] += 1
    return counts


#: relative step of the numerical tangent stiffness (of the bond length for translations,
#: radians for rotations); central differences, so the error is of its square
TANGENT_STEP = 1e-6


class BondedLaw:
    """A group of bonds between particles ``i`` and ``j`` sharing one force law.

    Attributes set by :meth:`bind` (all length ``n_bonds``):

    - ``i``, ``j``: particle indices of ends A (alpha) and B (beta);
    - ``intact``: bool, False once broken (for good);
    - ``mode``: int8 failure mode, see :data:`BOND_MODES`;
    - ``break_step``, ``break_time``: when it broke (-1 / nan while intact);
    - ``utilisation``: the last stress over strength the kernel reported (engine laws);
    - ``L0``, ``qea``, ``qeb``: the initial chord length and the bond frame's offsets from
      both particles' orientations (the engine's geometry);
    - ``params`` (set by :meth:`setup`) and ``hist`` (``n_history`` floats per bond).

    ``out`` rows are ``[F_A (3), M_A (3), F_B (3), M_B (3)]`` in the global frame, in N and
    N m: what the bond applies to each particle.
    """

    #: short registry name, e.g. ``"timoshenko"``
    name: str = "bond"

    #: floats of history per bond (``hist``), zero at creation and when a bond breaks
    n_history: int = 0

    #: False (the default, as the TBBM): while a bond is intact it *is* the contact between
    #: its two particles, which the non-bonded laws then skip; True: the non-bonded contact
    #: acts alongside the bond where the particles overlap (EDEM's legacy bond)
    overlays_contact: bool = False

    #: the kernel reads the end rotations ``tha``, ``thb`` (they cost two rotation vectors
    #: per bond and step; laws that only integrate increments leave this False)
    needs_end_rotations: bool = False

    #: ``(name, unit)`` of each column of :meth:`stresses`
    stress_measures: tuple[tuple[str, str], ...] = ()

    #: the failure mode each column of ``strength`` (Pa) bounds, by :attr:`stress_measures`
    #: name: utilisation is the largest stress over the strength of the same name
    strength_columns: tuple[str, ...] = ()

    #: set by a consumer that reads the rows of ``out`` every step (the energy balance):
    #: the engine then always calls :meth:`compute` and gathers, never :meth:`accumulate`
    keep_end_loads: bool = False

    # ------------------------------------------------------------------ binding
    def bind(self, state, i, j, **per_bond) -> None:
        """Attach the law to bonds ``i``-``j`` of ``state`` and allocate its arrays.

        A law object belongs to one group of bonds of one simulation: binding it again
        raises (make a new law, or ``copy.deepcopy`` an unbound one)."""
        if getattr(self, "_bound", False):
            raise InputError(f"this {type(self).__name__} already holds {self.n_bonds} bonds "
                             "(a law belongs to one group of bonds of one simulation); "
                             "create a new law object for these bonds")
        bi = check_indices("bond end i", i, state.n)
        bj = check_indices("bond end j", j, state.n)
        if bi.shape != bj.shape:
            raise InputError(f"bond end arrays i and j must have the same length; got "
                             f"{bi.size} and {bj.size}")
        if np.any(bi == bj):
            k = int(np.flatnonzero(bi == bj)[0])
            raise InputError(f"bond {k} joins particle {bi[k]} to itself")
        check_no_duplicates(bi, bj, state.n)
        self.i, self.j = bi.copy(), bj.copy()
        nb_ = self.i.size
        self.intact = np.ones(nb_, bool)
        self.mode = np.zeros(nb_, np.int8)
        self.break_step = np.full(nb_, -1, np.int64)
        self.break_time = np.full(nb_, np.nan)
        self.utilisation = np.zeros(nb_)
        self.out = np.zeros((nb_, 12))
        self.L0 = np.linalg.norm(state.pos[self.j] - state.pos[self.i], axis=1)
        if np.any(self.L0 <= 0.0):
            k = int(np.flatnonzero(self.L0 <= 0)[0])
            raise InputError(f"bond {k} has zero length: particles {self.i[k]} and "
                             f"{self.j[k]} coincide")
        self.qframe = np.zeros((nb_, 4))
        self.qea = np.zeros((nb_, 4))
        self.qeb = np.zeros((nb_, 4))
        initial_frames(self.i, self.j, state.pos, state.quat, self.qframe, self.qea, self.qeb)
        self.hist = np.zeros((nb_, int(self.n_history)))
        self.live = np.arange(nb_, dtype=np.int64)
        self.setup(state, **per_bond)
        self._bound = True
        if self.kernel() is not None:
            p = getattr(self, "params", None)
            if not isinstance(p, np.ndarray) or p.ndim != 2 or p.shape[0] != nb_:
                raise TypeError(f"{type(self).__name__}.setup must set self.params to a "
                                f"(n_bonds, n_parameters) float array; got "
                                f"{getattr(p, 'shape', type(p).__name__)}")
            self.params = np.ascontiguousarray(p, dtype=float)

    @property
    def n_bonds(self) -> int:
        return int(self.i.size)

    def setup(self, state, **per_bond) -> None:
        """Allocate the law's per-bond arrays: ``self.params`` (one row of floats per bond,
        read by the kernel), strengths, anything else. The engine's geometry (``L0``,
        frames) and ``hist`` exist already."""
        raise NotImplementedError(f"{type(self).__name__} must define setup()")

    # ------------------------------------------------------------------ lab hooks
    @classmethod
    def from_material(cls, mat, mean_length: float) -> BondedLaw:
        """An unbound law with the parameters of a :class:`~dem.lab.BondedMaterial` (bond
        modulus, Poisson's ratio, radius multiplier, strengths), for a specimen whose bonds
        are ``mean_length`` (m) long on average: what the compression test and
        :func:`dem.lab.compare_bond_models` build."""
        raise NotImplementedError(f"{cls.__name__} cannot be built from a BondedMaterial: "
                                  "define the classmethod from_material(mat, mean_length)")

    @classmethod
    def from_beam(cls, E: float, nu: float, radius: float, length: float) -> BondedLaw:
        """An unbound, unbreakable law standing for a circular elastic beam of modulus ``E``
        (Pa), Poisson's ratio ``nu``, radius ``radius`` (m) between particles ``length``
        (m) apart, by the law's usual calibration: what the structural comparisons of
        bond models (:func:`dem.verification.bond_models.compare_structures`) build."""
        raise NotImplementedError(f"{cls.__name__} defines no from_beam(E, nu, radius, "
                                  "length)")

    def assign_material_strengths(self, mat) -> None:  # noqa: B027 (optional hook)
        """Draw this bound law's strengths from the material (its means, CoVs, seed and
        distribution), as the compression test does after bonding."""

    # ------------------------------------------------------------------ the kernel
    def kernel(self):
        """The law's jitted bond kernel (see the module docstring), or None for a law that
        overrides :meth:`compute` with a loop of its own."""
        return None

    def loops(self) -> dict:
        """``{"bond_loop": (serial, parallel), "fused_loop": ...}``, the engine's loops around
        :meth:`kernel` (once per kernel and process, cached on disk)."""
        from ..kernel_templates import loops_for

        found = _LOOPS.get(self)  # looked up once per law, not every step
        if found is None:
            found = loops_for(bond_loops, ("bond_chunk", "bond_loop", "bond_add", "fused_loop"),
                              {"kernel": self.kernel(), "NPAR": int(self.params.shape[1]),
                               "NHIST": int(self.hist.shape[1])})
            _LOOPS[self] = found
        return found

    def compute(self, state, dt: float, step: int, time: float) -> int:
        """Fill ``self.out`` for the current configuration; return the bonds broken this
        step. The engine's loop around :meth:`kernel`: a bond that breaks is marked in
        ``intact``, ``mode``, ``break_step``, ``break_time`` and contributes nothing from
        then on. A law overriding this must keep that contract."""
        from ..parallel import PARALLEL_BONDS

        if self.kernel() is None:
            raise NotImplementedError(f"{type(self).__name__} defines neither kernel() nor "
                                      "compute()")
        serial, parallel = self.loops()["bond_loop"]
        loop = parallel if self.live.size >= PARALLEL_BONDS else serial
        nbroken = loop(self.live, self.i, self.j, state.pos, state.vel, state.omega,
                       state.quat, state.radius, self.L0, self.qea, self.qeb, self.params,
                       self.hist, dt, self.needs_end_rotations, True, self.intact,
                       self.mode, self.break_step, self.utilisation, step, self.out)
        if nbroken:
            self.break_time[self.break_step == step] = time
        return int(nbroken)

    @property
    def can_break(self) -> bool:
        """Whether any bond may still break (a law without :meth:`strengths` may)."""
        strength = self.strengths()
        return strength is None or bool(np.isfinite(strength[self.intact]).any())

    def fused(self):
        """``(loop, bond)`` for :mod:`dem.fused`: a compiled chunk-of-steps loop and the
        tuple of this law's arrays it takes, or None where the law cannot run fused
        (bonds that may break: their breakage is booked in Python)."""
        if self.kernel() is None or self.can_break:
            return None
        return self.loops()["fused_loop"][0], (
            self.live, self.i, self.j, self.L0, self.qea, self.qeb, self.params, self.hist,
            self.needs_end_rotations, self.intact, self.mode, self.break_step,
            self.utilisation)

    @property
    def adds_loads_directly(self) -> bool:
        """True where the engine calls :meth:`accumulate` instead of :meth:`compute` plus
        the gather: an engine law at a parallel size (``dem.parallel.PARALLEL_BONDS``) when
        no one asks for the rows of ``out`` every step (``keep_end_loads``)."""
        from ..parallel import PARALLEL_BONDS

        return (self.kernel() is not None and self.n_bonds >= PARALLEL_BONDS
                and not self.keep_end_loads)

    def accumulate(self, state, dt: float, step: int, time: float) -> int:
        """Add the end loads of the current configuration straight onto ``state.force``
        and ``state.torque`` (no gather; ``out`` is still written); return bonds broken
        this step. Each thread adds the loads of one part of the bonds onto the particles
        that part owns (:mod:`dem.contacts.bond_partition`): race-free, no atomics."""
        import numba

        if self.kernel() is None:
            raise NotImplementedError(f"{type(self).__name__} fills out rows; it does not "
                                      "accumulate")
        parts = _PARTS.get(self)
        if (parts is None or parts.live is not self.live
                or parts.nparts != numba.get_num_threads()):
            parts = BondParts(self.i, self.j, self.live, state.n, numba.get_num_threads())
            _PARTS[self] = parts
        _, parallel = self.loops()["bond_add"]
        nbroken = parallel(parts.pstart, parts.pbound, parts.plive, self.i, self.j, state.pos,
                           state.vel, state.omega, state.quat, state.radius, self.L0,
                           self.qea, self.qeb, self.params, self.hist, dt,
                           self.needs_end_rotations, True, self.intact, self.mode,
                           self.break_step, self.utilisation, step, self.out, state.force,
                           state.torque, parts.dstart, parts.ndef, parts.dpid, parts.dbuf)
        if nbroken:
            self.break_time[self.break_step == step] = time
        return int(nbroken)

    def end_loads(self) -> np.ndarray:
        """Global end loads on the particles (n_bonds, 12), the layout of ``out``. A law
        that accumulates computes them when asked; the default returns ``out``."""
        return self.out

    def intact_among(self, bonds: np.ndarray | None = None) -> np.ndarray:
        """The intact bonds among ``bonds`` (indices of this law's bonds; all of them when
        None), in the order given."""
        if bonds is None:
            return np.flatnonzero(self.intact)
        bonds = np.asarray(bonds, np.int64)
        return bonds[self.intact[bonds]]

    # ------------------------------------------------------------------ capabilities
    def stiffness_triplets(self, state, bonds: np.ndarray | None = None):
        """Global tangent stiffness entries ``(rows, cols, values)`` over dofs ``6 p + k``
        of the intact bonds (of ``bonds``, indices of this law's bonds, when given: the
        Gershgorin bound assembles a large structure a slice at a time), about the current
        configuration and history.

        The default differentiates the kernel numerically (central differences of the
        loads over each of a bond's 12 dofs, each bond on its own copy of its two
        particles, breakage off); a law with an analytic tangent overrides it."""
        if self.kernel() is None:
            raise NotImplementedError(f"{type(self).__name__} has no tangent stiffness")
        keep = self.intact_among(bonds)
        nk = keep.size
        ke = self._element_stiffness(state, keep)  # (nk, 12, 12): d(load)/d(dof), negated
        dofs = np.empty((nk, 12), np.int64)
        for end, p in ((0, self.i[keep]), (1, self.j[keep])):
            dofs[:, 6 * end:6 * end + 6] = 6 * p[:, None] + np.arange(6)[None, :]
        rows = np.repeat(dofs, 12, axis=1).reshape(-1)
        cols = np.tile(dofs, (1, 12)).reshape(-1)
        return rows, cols, ke.reshape(-1)

    def _element_stiffness(self, state, keep: np.ndarray) -> np.ndarray:
        """``K_e`` per bond of ``keep``, (n, 12, 12), row ``r`` column ``c``: minus the
        derivative of load ``r`` (``out`` layout) with respect to dof ``c`` (displacement
        of A, rotation of A, displacement of B, rotation of B)."""
        from ..quaternion import rotvec_to_quat

        nk = keep.size
        serial, _ = self.loops()["bond_loop"]
        a, b = self.i[keep], self.j[keep]
        pos0 = np.empty((2 * nk, 3))
        pos0[0::2], pos0[1::2] = state.pos[a], state.pos[b]
        quat0 = np.empty((2 * nk, 4))
        quat0[0::2], quat0[1::2] = state.quat[a], state.quat[b]
        radius = np.empty(2 * nk)
        radius[0::2], radius[1::2] = state.radius[a], state.radius[b]
        bi = np.arange(0, 2 * nk, 2, dtype=np.int64)
        bj = bi + 1
        live = np.arange(nk, dtype=np.int64)
        h = TANGENT_STEP * self.L0[keep]
        dt = 1.0  # a virtual step: the perturbation is the step's increment
        ke = np.zeros((nk, 12, 12))
        for c in range(12):
            end, rot, axis = c // 6, (c % 6) // 3, c % 3
            loads = []
            for sign in (1.0, -1.0):
                pos, quat = pos0.copy(), quat0.copy()
                vel, omega = np.zeros((2 * nk, 3)), np.zeros((2 * nk, 3))
                step = sign * (TANGENT_STEP if rot else h)
                if rot:
                    rv = np.zeros((nk, 3))
                    rv[:, axis] = step
                    dq = rotvec_to_quat(rv)
                    q = quat[end::2]
                    quat[end::2] = _qmul_rows(dq, q)
                    omega[end::2, axis] = step / dt
                else:
                    pos[end::2, axis] += step
                    vel[end::2, axis] = step / dt
                out = np.zeros((nk, 12))
                serial(live, bi, bj, pos, vel, omega, quat, radius, self.L0[keep],
                       self.qea[keep], self.qeb[keep], self.params[keep], self.hist[keep].copy(),
                       dt, self.needs_end_rotations, False, np.ones(nk, bool),
                       np.zeros(nk, np.int8), np.full(nk, -1, np.int64), np.zeros(nk), 0, out)
                loads.append(out)
            span = 2.0 * (TANGENT_STEP if rot else h)
            ke[:, :, c] = -(loads[0] - loads[1]) / span[..., None] if not rot else \
                -(loads[0] - loads[1]) / span
        return ke

    def elastic_energy(self, state, mask: np.ndarray | None = None) -> float:
        """Elastic energy (J) stored in the intact bonds (or, where a law can, in the bonds
        of ``mask`` whether intact or not: the energy a breaking bond releases)."""
        raise NotImplementedError(f"{type(self).__name__} reports no elastic energy")

    def stresses(self) -> np.ndarray:
        """Stress measures per bond, (n_bonds, len(stress_measures)), columns named by
        :attr:`stress_measures`."""
        raise NotImplementedError(f"{type(self).__name__} reports no stresses")

    def strengths(self) -> np.ndarray | None:
        """Strength per bond and :attr:`strength_columns` entry (Pa), or None."""
        s = getattr(self, "strength", None)
        return None if s is None or not self.strength_columns else np.asarray(s, float)

    def utilisation_now(self) -> np.ndarray | None:
        """Largest stress over strength per bond over the failure modes (0 unloaded, 1 about
        to break) from :meth:`stresses` and :meth:`strengths`, or None."""
        try:
            s = self.stresses()
        except NotImplementedError:
            return None
        return self.utilisation_of(s)

    def utilisation_of(self, s: np.ndarray) -> np.ndarray | None:
        """:meth:`utilisation_now` from stresses ``s`` that :meth:`stresses` gave (Pa)."""
        strength = self.strengths()
        if strength is None or not np.isfinite(strength).any():
            return None
        names = [m[0] for m in self.stress_measures]
        cols = [(names.index(n), k) for k, n in enumerate(self.strength_columns) if n in names]
        worst = None
        for si, k in cols:  # the largest finite ratio, one failure mode at a time
            with np.errstate(divide="ignore", invalid="ignore"):
                ratio = s[:, si] / strength[:, k]
            ratio[~np.isfinite(ratio)] = 0.0
            worst = ratio if worst is None else np.maximum(worst, ratio, out=worst)
        return worst

    def critical_time_step(self, state) -> float:
        """Largest stable step this law alone allows (s); ``inf`` if unknown.

        It must bound the assembled structure, not one spring. Laws with a tangent
        stiffness (every engine law) also get the engine's Gershgorin bound of the whole
        structure (:func:`dem.timestep.gershgorin_time_step`)."""
        return np.inf

    def break_ratios(self, state, idx: np.ndarray) -> np.ndarray:
        """Stress over strength of the bonds ``idx`` in the step they broke (called in that
        step, before the integrator moves the particles): engine laws keep the kernel's
        ``ratio`` of that step."""
        return self.utilisation[idx].copy()

    def broken_at(self, step: int) -> np.ndarray:
        """Indices of the bonds that broke in ``step``."""
        return np.flatnonzero(self.break_step == step)

    def compact(self, keep: np.ndarray) -> None:
        """Only the bonds ``keep`` (sorted indices) are intact: the engine stops computing
        the others, whose ``out`` rows are no longer gathered. Called by the pipeline when
        it rebuilds its gather index after bonds broke."""
        self.live = np.ascontiguousarray(keep, dtype=np.int64)

    def set_from_static(self, state, u: np.ndarray) -> None:
        """Set any force history from a static displacement ``u`` (n, 6: m, rad), called
        with ``state`` already moved by it.

        An engine law runs its kernel once over ``u`` as one virtual step (``dt = 1`` s,
        velocities ``u``, breakage off, as the numerical tangent does): the history takes
        the linear solution's increments and ``out`` its loads. A law with a loop of its
        own overrides this."""
        if self.kernel() is None:
            return
        serial, _ = self.loops()["bond_loop"]
        u = np.asarray(u, float)
        serial(self.live, self.i, self.j, state.pos, np.ascontiguousarray(u[:, :3]),
               np.ascontiguousarray(u[:, 3:]), state.quat, state.radius, self.L0, self.qea,
               self.qeb, self.params, self.hist, 1.0, self.needs_end_rotations, False,
               self.intact, self.mode, self.break_step, self.utilisation, -1, self.out)

    def local_forces(self) -> np.ndarray:
        """End forces in each bond's local frame (n_bonds, 12), if the law keeps them."""
        raise NotImplementedError(f"{type(self).__name__} keeps no local end forces")

    def broken_summary(self) -> dict:
        """Count of broken bonds by mode name."""
        counts = count_modes(self.mode)
        return {BOND_MODES[k]: int(counts[k]) for k in range(1, len(BOND_MODES))}


def _qmul_rows(p: np.ndarray, q: np.ndarray) -> np.ndarray:
    """Row-wise quaternion product ``p q`` of (n, 4) arrays ``(w, x, y, z)``."""
    pw, px, py, pz = p.T
    qw, qx, qy, qz = q.T
    return np.column_stack([pw * qw - px * qx - py * qy - pz * qz,
                            pw * qx + px * qw + py * qz - pz * qy,
                            pw * qy - px * qz + py * qw + pz * qx,
                            pw * qz + px * qy - py * qx + pz * qw])


def check_no_duplicates(i: np.ndarray, j: np.ndarray, n: int) -> None:
    """Raise :class:`InputError` where two bonds join the same pair (in either order)."""
    if i.size < 2:
        return
    keys = np.minimum(i, j) * n + np.maximum(i, j)
    order = np.argsort(keys, kind="stable")
    same = np.flatnonzero(keys[order][1:] == keys[order][:-1])
    if same.size:
        k0, k1 = int(order[same[0]]), int(order[same[0] + 1])
        raise InputError(f"bonds {k0} and {k1} both join particles {i[k0]} and {j[k0]} "
                         f"({same.size} duplicate pair(s)); give each pair once")
