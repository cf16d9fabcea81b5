"""Timoshenko Beam Bonded-contact Model (TBBM), spec sections 1-4.

A 12-dof Timoshenko beam between particle centres, defined by six stiffness
scalars per bond computed once at creation. Two formulations:

``"corotational"`` (default)
    Total formulation: the deformation is measured from the current against
    the initial configuration through a co-rotated frame (chord axis, mean
    end rotation). Valid for large rotations, no drift, frame-invariant.
``"incremental"``
    The thesis' scheme: each step the end displacement and rotation
    increments are turned into the bond's local frame and ``dF = K du`` is
    added to the stored local forces. The local frame is carried from step to
    step by the smallest rotation mapping the old axis onto the new one plus
    the mean axial spin, so it never jumps (the thesis' "cross with global Z"
    rule does, near vertical bonds). The axial force is taken from the total
    length change, which is exact and does not drift.
"""

from __future__ import annotations

import weakref

import numba as nb
import numpy as np

from ..parallel import PARALLEL_BONDS
from ..validation import check_positive, check_range
from .bond_geometry import mean_frames
from .bond_partition import BondParts
from .bonded_law import BondedLaw
from .strengths import draw_strengths
from .tbbm_kernels import (
    CHUNK,
    assemble_triplets,
    broken_now,
    corot_add,
    corot_break_ratios,
    corot_energy,
    corot_loads_now,
    corot_parallel,
    corot_serial,
    incr_parallel,
    incr_serial,
    local_stresses,
    tbbm_fused_loop,
    tbbm_kernel,
)

FORMULATIONS = ("corotational", "incremental")
SHEAR_STRESS = {"uniform": 1.0, "peak": 4.0 / 3.0}


# --------------------------------------------------------------------------- geometry
def section_properties(rb: np.ndarray):
    """Area, second moment (both axes) and polar moment of circular sections."""
    area = np.pi * rb**2
    inertia = np.pi * rb**4 / 4.0
    polar = np.pi * rb**4 / 2.0
    return area, inertia, polar


def stiffness_scalars(E, nu, rb, L, shear_factor):
    """The six TBBM stiffness scalars ``[k_ax, k_to, k1, k2, k3, k4]`` per bond, (n, 6).

    Units: N/m for ``k_ax``, ``k1``; N for ``k2``; N m/rad for ``k_to``, ``k3``, ``k4``.
    """
    area, inertia, polar = section_properties(rb)
    G = E / (2.0 * (1.0 + nu))
    phi = 12.0 * E * inertia * shear_factor / (G * area * L**2)
    k = np.empty((np.size(L), 6))
    k[:, 0] = E * area / L
    k[:, 1] = G * polar / L
    k[:, 2] = 12.0 * E * inertia / ((1.0 + phi) * L**3)
    k[:, 3] = 6.0 * E * inertia / ((1.0 + phi) * L**2)
    k[:, 4] = (4.0 + phi) * E * inertia / ((1.0 + phi) * L)
    k[:, 5] = (2.0 - phi) * E * inertia / ((1.0 + phi) * L)
    return k, phi





#: the state each law without stored local forces last computed on (kept outside the law so
#: that snapshots, which walk a law's attributes, see only its arrays)
_LAST_STATE: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()

#: each accumulating law's split of its bonds into parts (derived from ``live``, so kept
#: outside the law and out of snapshots, like ``_LAST_STATE``)
_PARTS: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


# --------------------------------------------------------------------------- the law
class TimoshenkoBond(BondedLaw):
    """TBBM bond law (spec sections 1-4).

    Parameters (SI units; scalars or one value per bond):

    E, nu
        Bond Young's modulus (Pa, > 0) and Poisson's ratio (-1 < nu <= 0.5; the beam's
        shear modulus ``E / (2 (1 + nu))`` is finite at 0.5, which thesis Table 5.3 ran).
    radius_multiplier
        ``lambda`` in ``r_b = lambda min(r_A, r_B)`` (> 0), used unless
        ``radius`` (m) gives the bond radius explicitly.
    shear_factor
        Shear form factor ``f_s`` (> 0), 10/9 in the thesis.
    strength
        Mean compressive, tensile and shear strengths ``(S_C, S_T, S_S)`` (Pa);
        ``inf`` (default) makes the bond unbreakable in that mode.
    cov
        Coefficients of variation ``(cov_C, cov_T, cov_S)`` (>= 0).
    strength_distribution
        ``"truncated"`` (default, thesis Section 5.2.6) or ``"capped"`` (clipped);
        see :mod:`dem.contacts.strengths`.
    seed
        Seed of the strength draw.
    formulation
        ``"corotational"`` or ``"incremental"`` (see module docstring).
    shear_stress
        ``"uniform"`` (V/A, the thesis) or ``"peak"`` (4/3 V/A).
    breakable
        False makes every bond unbreakable whatever the strengths.
    bowing
        Co-rotational only: measure the axial strain along the deflected (cubic)
        shape rather than the chord, so the axial force acts on the bowed beam
        (the beam-column effect). It changes nothing to first order, and makes
        even a single bond follow the elastica to second order in the rotations.
    store_local_forces
        Co-rotational only: True writes the local end forces ``floc`` every step; the
        default (None, False for the co-rotational formulation) skips that write (96 bytes
        per bond and step, 8 % of the kernel's time in cache and more where the bonds come
        from memory), and :meth:`local_forces` and :meth:`stresses` compute them from the
        current configuration when asked (a total formulation has no force history). Read
        them through :meth:`local_forces`, not ``floc``. The incremental formulation always
        stores them (its history).

    At ``PARALLEL_BONDS`` bonds or more the co-rotational law adds its loads onto the
    particles itself (:meth:`accumulate`) and ``out`` is filled when read
    (:meth:`end_loads`); see ``docs/performance.md``.
    """

    name = "timoshenko"
    needs_end_rotations = True
    stress_measures = (("tension", "Pa"), ("compression", "Pa"), ("shear", "Pa"))
    strength_columns = ("compression", "tension", "shear")

    def __init__(self, E, nu, *, radius_multiplier=1.0, radius=None, shear_factor=10.0 / 9.0,
                 strength=(np.inf, np.inf, np.inf), cov=(0.0, 0.0, 0.0), seed: int | None = 0,
                 formulation: str = "corotational", shear_stress: str = "uniform",
                 breakable: bool = True, bowing: bool = True,
                 store_local_forces: bool | None = None,
                 strength_distribution: str = "truncated"):
        self.E = check_positive("E (bond Young's modulus)", E)
        self.nu = check_range("nu (bond Poisson's ratio)", nu, -1.0, 0.5,
                              low_inclusive=False, high_inclusive=True)
        self.radius_multiplier = check_positive("radius_multiplier (lambda)", radius_multiplier)
        self.radius = None if radius is None else check_positive("bond radius", radius)
        self.shear_factor = float(check_positive("shear_factor", shear_factor))
        if formulation not in FORMULATIONS:
            raise ValueError(f"formulation = {formulation!r} is not one of {FORMULATIONS}")
        if shear_stress not in SHEAR_STRESS:
            raise ValueError(f"shear_stress = {shear_stress!r} is not one of {tuple(SHEAR_STRESS)}")
        self.formulation = formulation
        self.tau_factor = SHEAR_STRESS[shear_stress]
        self.strength_mean = tuple(float(s) for s in strength)
        self.cov = tuple(float(c) for c in cov)
        self.seed = seed
        self.breakable = breakable
        self.bowing = bool(bowing)
        self.store_local_forces = bool(store_local_forces) or formulation == "incremental"
        # (None and False alike: only the incremental formulation needs them stored)
        self.strength_distribution = strength_distribution
        draw_strengths(1, self.strength_mean, self.cov, seed, strength_distribution)  # validate

    # ------------------------------------------------------------------ setup
    def setup(self, state) -> None:
        nb_ = self.n_bonds
        i, j = self.i, self.j
        if self.radius is not None:
            rb = np.broadcast_to(self.radius, (nb_,)).astype(float)
        else:
            rmin = np.minimum(state.radius[i], state.radius[j])
            rb = np.broadcast_to(self.radius_multiplier, (nb_,)) * rmin
        self.rb = np.ascontiguousarray(rb, dtype=float)
        E = np.broadcast_to(self.E, (nb_,)).astype(float)
        nu = np.broadcast_to(self.nu, (nb_,)).astype(float)
        self.k, self.phi = stiffness_scalars(E, nu, self.rb, self.L0, self.shear_factor)
        area, inertia, polar = section_properties(self.rb)
        self.geom = np.ascontiguousarray(np.column_stack([area, inertia, polar, self.rb]))
        if self.breakable:
            self.strength = draw_strengths(nb_, self.strength_mean, self.cov, self.seed,
                                           self.strength_distribution)
        else:
            self.strength = np.full((nb_, 3), np.inf)
        self.floc = np.zeros((nb_, 12))
        self.fresh = np.ones(nb_, bool)
        # co-rotational: the bonds the fast pass left to the general one, per work item
        self._flag = np.zeros(nb_, np.int64)
        self._nflag = np.zeros((nb_ + CHUNK - 1) // CHUNK, np.int64)
        _LAST_STATE[self] = state  # local_forces() on demand, also after a fused run
        self._broken = (-1, np.zeros(0, np.int64))  # (step, bonds broken) of the last compute
        self._out_stale = False  # True while ``out`` waits to be filled on demand

    # ------------------------------------------------------------------ lab hooks
    @classmethod
    def from_material(cls, mat, mean_length: float = 0.0) -> TimoshenkoBond:
        """The TBBM of ``mat`` (E_b, nu_b, lambda, strengths and CoVs, seed, formulation)."""
        return cls(mat.E_b, mat.nu_b, radius_multiplier=mat.lam,
                   strength=(mat.S_C, mat.S_T, mat.S_S), cov=(mat.cov_C, mat.cov_T, mat.cov_S),
                   seed=int(mat.seed), formulation=mat.formulation,
                   store_local_forces=mat.formulation == "incremental")

    @classmethod
    def from_beam(cls, E: float, nu: float, radius: float, length: float) -> TimoshenkoBond:
        """The beam itself: ``E``, ``nu``, bond radius ``radius``, shear factor 10/9."""
        return cls(E=E, nu=nu, radius=radius, shear_factor=10.0 / 9.0, breakable=False)

    def assign_material_strengths(self, mat) -> None:
        """The material's strength draw (its distribution), zero strengths raised to 1 mPa
        (a zero would divide in the failure test; such a bond breaks at its first load)."""
        self.strength[:] = draw_strengths(self.n_bonds, (mat.S_C, mat.S_T, mat.S_S),
                                          (mat.cov_C, mat.cov_T, mat.cov_S), int(mat.seed),
                                          mat.strengths)
        np.maximum(self.strength, 1e-3, out=self.strength)

    # ------------------------------------------------------------------ engine interface
    def kernel(self):
        """The TBBM in the engine's kernel contract (co-rotational physics). The step itself
        runs the hand-tuned loops of :mod:`dem.contacts.tbbm_kernels` (a declared override
        of :meth:`compute` and :meth:`accumulate`, which give the same loads); the engine's
        loop around this kernel serves the numerical tangent and the checks of both."""
        return tbbm_kernel

    @property
    def params(self) -> np.ndarray:
        """Kernel parameter rows ``(k_ax, k_to, k3, k4, A, I, J, r_b, S_C, S_T, S_S,
        tau_factor, bowing)`` per bond, built on demand (the step's own loops read ``k``,
        ``geom`` and ``strength``)."""
        nb_ = self.n_bonds
        return np.ascontiguousarray(np.column_stack([
            self.k[:, [0, 1, 4, 5]], self.geom, self.strength, np.full(nb_, self.tau_factor),
            np.full(nb_, float(self.bowing))]))

    def fused(self):
        """The TBBM's own fused loop (:func:`dem.contacts.tbbm_kernels.tbbm_fused_loop`) over
        unbreakable bonds, or None."""
        if self.can_break:
            return None
        return tbbm_fused_loop, (
            self.formulation == "corotational", self.i, self.j, self.L0, self.k, self.geom,
            self.strength, self.tau_factor, self.qea, self.qeb, self.bowing, self.qframe,
            self.fresh, self.intact, self.mode, self.break_step, self.floc, self._flag,
            self._nflag, self.store_local_forces, self.live)

    @params.setter
    def params(self, value) -> None:  # the rows derive from k, geom and strength
        pass

    # ------------------------------------------------------------------ step
    def compute(self, state, dt: float, step: int, time: float) -> int:
        if not self.store_local_forces and _LAST_STATE.get(self) is not state:
            _LAST_STATE[self] = state  # for local_forces() on demand
        self._out_stale = False
        par = self.n_bonds >= PARALLEL_BONDS
        if self.formulation == "corotational":
            kern = corot_parallel if par else corot_serial
            nbroken = kern(self.i, self.j, state.pos, state.quat, self.L0, self.k, self.geom,
                           self.strength, self.tau_factor, self.qea, self.qeb, self.bowing,
                           self.intact,
                           self.mode, self.break_step, step, self.floc, self._rows,
                           self._flag, self._nflag, self.store_local_forces, self.live)
        else:
            kern = incr_parallel if par else incr_serial
            nbroken = kern(self.i, self.j, state.pos, state.omega, dt, self.L0,
                           self.k, self.geom, self.strength, self.tau_factor, self.qframe,
                           self.fresh, self.intact, self.mode, self.break_step, step,
                           self.floc, self._rows, self.live)
        if nbroken:  # co-rotational: among the flagged bonds, not a scan of them all
            if self.formulation == "corotational":
                nchunk = (self.live.size + CHUNK - 1) // CHUNK
                idx = broken_now(self._flag, CHUNK * np.arange(nchunk), self._nflag[:nchunk],
                                  self.break_step, step, nbroken)
            else:
                idx = super().broken_at(step)
            self.break_time[idx] = time
            self._broken = (step, idx)
        return nbroken

    @property
    def adds_loads_directly(self) -> bool:
        """True where :meth:`accumulate` serves the step: the co-rotational formulation, a
        parallel size (``PARALLEL_BONDS`` bonds or more) and no one asking for the rows
        of ``out`` every step (``keep_end_loads``)."""
        return (self.formulation == "corotational" and self.n_bonds >= PARALLEL_BONDS
                and not self.keep_end_loads)

    def accumulate(self, state, dt: float, step: int, time: float) -> int:
        """Add this step's end loads straight onto ``state.force`` and ``state.torque``
        (co-rotational formulation): the same loads as :meth:`compute` plus a gather, the
        sum taken in another order, without the rows of ``out`` (96 bytes per bond and
        step written, read back and gathered). ``out`` is then filled on demand
        (:meth:`end_loads`). Returns the bonds broken this step."""
        if _LAST_STATE.get(self) is not state:
            _LAST_STATE[self] = state  # for local_forces() and end_loads() on demand
        self._out_stale = True
        parts = _PARTS.get(self)
        if parts is None or parts.live is not self.live or parts.nparts != nb.get_num_threads():
            parts = BondParts(self.i, self.j, self.live, state.n, nb.get_num_threads())
            _PARTS[self] = parts
        nbroken = corot_add(parts.pstart, parts.pbound, parts.plive, self.i, self.j, state.pos,
                             state.quat, self.L0, self.k, self.geom, self.strength,
                             self.tau_factor, self.qea, self.qeb, self.bowing, self.intact,
                             self.mode, self.break_step, step, self.floc, self._rows,
                             self._flag, parts.nflag, self.store_local_forces, state.force,
                             state.torque, parts.dstart, parts.ndef, parts.dpid, parts.dbuf)
        if nbroken:
            idx = broken_now(self._flag, parts.pstart, parts.nflag, self.break_step, step,
                              nbroken)
            self.break_time[idx] = time
            self._broken = (step, idx)
        return nbroken

    def broken_at(self, step: int) -> np.ndarray:
        if self._broken[0] == step:
            return self._broken[1]
        return super().broken_at(step)

    # ------------------------------------------------------------------ queries
    def local_forces(self) -> np.ndarray:
        """End forces in the local frames, (n_bonds, 12): F_a, M_a, F_b, M_b (N, N m).

        With ``store_local_forces=False`` (co-rotational) they are computed now, from the
        current configuration, into ``floc``."""
        st = _LAST_STATE.get(self)
        if not self.store_local_forces and st is not None:
            corot_loads_now(self.i, self.j, st.pos, st.quat, self.L0, self.k, self.geom,
                             self.strength, self.tau_factor, self.qea, self.qeb, self.bowing,
                             self.intact, self.floc, False)
        return self.floc

    def end_loads(self) -> np.ndarray:
        """Global restoring loads on both ends, (n_bonds, 12): F_A, M_A, F_B, M_B (N, N m).

        The rows the last :meth:`compute` wrote (the configuration at the start of its
        step). Where the last step added its loads straight onto the particles
        (:meth:`accumulate`) there are no such rows: they are computed on the first call
        after the step, from the configuration the step left. ``out`` is the same."""
        st = _LAST_STATE.get(self)
        if self._out_stale and st is not None:
            corot_loads_now(self.i, self.j, st.pos, st.quat, self.L0, self.k, self.geom,
                             self.strength, self.tau_factor, self.qea, self.qeb, self.bowing,
                             self.intact, self._rows, True)
            self._out_stale = False
        return self._rows

    @property
    def out(self) -> np.ndarray:
        """The rows of end loads, ``[F_A, M_A, F_B, M_B]`` per bond (see :meth:`end_loads`,
        which fills them where the step did not)."""
        return self.end_loads()

    @out.setter
    def out(self, rows: np.ndarray) -> None:
        self.__dict__["out"] = rows  # under its own name: snapshots keep ``out``

    @property
    def _rows(self) -> np.ndarray:
        """``out`` as it stands, for the kernels (no filling on demand)."""
        return self.__dict__["out"]

    def stresses(self) -> np.ndarray:
        """Peak tensile, peak compressive and shear stress per bond (Pa), (n_bonds, 3): the
        failure test's own stresses (:func:`~dem.contacts.tbbm_kernels.bond_stresses`) of
        :meth:`local_forces`, zero where broken."""
        return self._stresses_of(self.local_forces(), self.geom)

    def _stresses_of(self, f: np.ndarray, geom: np.ndarray) -> np.ndarray:
        """:func:`~dem.contacts.tbbm_kernels.bond_stresses` of the local end loads ``f``
        (n, 12) of bonds with sections ``geom`` (n, 4)."""
        out = np.empty((f.shape[0], 3))
        local_stresses(np.ascontiguousarray(f, dtype=float),
                       np.ascontiguousarray(geom, dtype=float), self.tau_factor, out)
        return out

    def break_ratios(self, state, idx: np.ndarray) -> np.ndarray:
        """Stress over strength of the bonds ``idx`` in their breaking step, from the
        configuration of that step (co-rotational; the incremental formulation has zeroed
        the forces it integrated, so NaN)."""
        if self.formulation != "corotational" or idx.size == 0:
            return np.full(idx.size, np.nan)
        out = np.empty(idx.size)
        corot_break_ratios(np.ascontiguousarray(idx, dtype=np.int64), self.i, self.j,
                           state.pos, state.quat, self.L0, self.k, self.geom, self.strength,
                           self.tau_factor, self.qea, self.qeb, self.bowing, out)
        return out

    def stiffness_triplets(self, state, bonds: np.ndarray | None = None):
        from ..quaternion import quat_to_matrix

        keep = self.intact_among(bonds)
        rmat = quat_to_matrix(self.qframe[keep] if self.formulation == "incremental"
                              else _frames_now(self, state, keep))
        rows = np.empty(144 * keep.size, np.int64)
        cols = np.empty_like(rows)
        vals = np.empty(144 * keep.size)
        assemble_triplets(self.i[keep], self.j[keep], np.ascontiguousarray(self.k[keep]),
                            np.ascontiguousarray(rmat), rows, cols, vals)
        return rows, cols, vals

    def set_from_static(self, state, u: np.ndarray) -> None:
        """Store the end forces of the linear solution ``u`` (n, 6) in the local frames."""
        from ..quaternion import quat_to_matrix

        r = quat_to_matrix(self.qframe)  # local -> global
        ue = np.concatenate([u[self.i], u[self.j]], axis=1).reshape(-1, 4, 3)
        ul = np.einsum("bji,bkj->bki", r, ue).reshape(-1, 12)  # R^T u per block
        k = self.k
        d = ul[:, 0:3] - ul[:, 6:9]
        ta, tb = ul[:, 3:6], ul[:, 9:12]
        f = np.zeros_like(ul)
        f[:, 0] = k[:, 0] * d[:, 0]
        f[:, 1] = k[:, 2] * d[:, 1] + k[:, 3] * (ta[:, 2] + tb[:, 2])
        f[:, 2] = k[:, 2] * d[:, 2] - k[:, 3] * (ta[:, 1] + tb[:, 1])
        f[:, 3] = k[:, 1] * (ta[:, 0] - tb[:, 0])
        f[:, 4] = -k[:, 3] * d[:, 2] + k[:, 4] * ta[:, 1] + k[:, 5] * tb[:, 1]
        f[:, 5] = k[:, 3] * d[:, 1] + k[:, 4] * ta[:, 2] + k[:, 5] * tb[:, 2]
        f[:, 6:9] = -f[:, 0:3]
        f[:, 9] = -f[:, 3]
        f[:, 10] = -k[:, 3] * d[:, 2] + k[:, 5] * ta[:, 1] + k[:, 4] * tb[:, 1]
        f[:, 11] = k[:, 3] * d[:, 1] + k[:, 5] * ta[:, 2] + k[:, 4] * tb[:, 2]
        f[~self.intact] = 0.0
        self.floc[:] = f

    def elastic_energy(self, state, mask: np.ndarray | None = None) -> float:
        """Elastic energy (J) of the intact bonds (or of those of ``mask``).

        Co-rotational: from the deformations, axial ``k_ax e^2/2``, torsion
        ``k_to (th_ax - th_bx)^2/2`` and per bending plane ``(k3 (th_a^2 + th_b^2) +
        2 k4 th_a th_b)/2`` (the forces are its gradient), for any bonds, intact or not.
        Incremental: from the local end forces, with end A clamped, the end-B loads of
        each plane against the 2x2 stiffness of end B (intact bonds only)."""
        if self.formulation == "corotational":
            return float(corot_energy(self.i, self.j, state.pos, state.quat, self.L0, self.k,
                                      self.qea, self.qeb, self.bowing,
                                      self.intact if mask is None else mask))
        if mask is not None:
            raise NotImplementedError("released energy needs the co-rotational formulation")
        f = self.local_forces()[self.intact]
        k = self.k[self.intact]
        kax, kto, k1, k2, k3 = k[:, 0], k[:, 1], k[:, 2], k[:, 3], k[:, 4]
        det = k1 * k3 - k2 * k2
        # plane x-y: (F_by, M_bz) against [[k1, -k2], [-k2, k3]]; x-z: (F_bz, M_by),
        # [[k1, k2], [k2, k3]]; quadratic forms of the inverses
        fy, mz, fz, my = f[:, 7], f[:, 11], f[:, 8], f[:, 10]
        bend = (k3 * fy * fy + 2 * k2 * fy * mz + k1 * mz * mz
                + k3 * fz * fz - 2 * k2 * fz * my + k1 * my * my) / det
        return float(0.5 * np.sum(f[:, 6] ** 2 / kax + f[:, 9] ** 2 / kto + bend))

    def critical_time_steps(self, state) -> dict:
        """The two limits of :meth:`critical_time_step` by name: ``axial`` (the largest
        translational stiffness against the smaller mass) and ``rotational``."""
        live = self.intact
        if not live.any():
            return {}
        m = np.minimum(state.mass[self.i], state.mass[self.j])[live]
        inertia = np.minimum(state.inertia[self.i], state.inertia[self.j])[live]
        kt = np.maximum(self.k[:, 0], self.k[:, 2])[live]
        kr = np.maximum(self.k[:, 1], self.k[:, 4])[live]
        return {"axial": float(np.min(2 * np.sqrt(m / kt))),
                "rotational": float(np.min(2 * np.sqrt(inertia / kr)))}

    def critical_time_step(self, state) -> float:
        """Spec section 8 per bond: ``2 sqrt(m_min / K_max)``, and the rotational analogue."""
        m = np.minimum(state.mass[self.i], state.mass[self.j])
        inertia = np.minimum(state.inertia[self.i], state.inertia[self.j])
        kt = np.maximum(self.k[:, 0], self.k[:, 2])
        kr = np.maximum(self.k[:, 1], self.k[:, 4])
        live = self.intact
        if not live.any():
            return np.inf
        return float(min(np.min(2 * np.sqrt(m[live] / kt[live])),
                         np.min(2 * np.sqrt(inertia[live] / kr[live]))))


def _frames_now(law: TimoshenkoBond, state, bonds: np.ndarray) -> np.ndarray:
    """Current frames of the ``bonds`` of a co-rotational law for linearisation (initial
    frame, rotated with the mean end rotation); at the reference configuration this is the
    initial frame."""
    q = np.empty((bonds.size, 4))
    mean_frames(law.i[bonds], law.j[bonds], state.pos, state.quat,
                np.ascontiguousarray(law.qea[bonds]), np.ascontiguousarray(law.qeb[bonds]), q)
    return q


