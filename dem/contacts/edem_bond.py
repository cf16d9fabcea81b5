"""Legacy EDEM "Hertz-Mindlin with bonding" bond (spec section 10), for comparison.

Finite-size glue between two spheres after Potyondy and Cundall (2004). Bond
area ``A = pi R_b^2`` and polar moment ``J = pi R_b^4 / 2``; stiffnesses per
unit area ``k_n``, ``k_t`` (N/m^3), the same whatever the bond length. Each
step, from the relative velocity of the contact point (rotations included)
and the relative angular velocity, split into normal and tangential parts::

    dF_n = -v_n k_n A dt      dF_t = -v_t k_t A dt
    dM_n = -w_n k_t J dt      dM_t = -w_t k_n (J/2) dt

added to the stored force and moment after these are re-projected onto the
current axis (normal parts kept as signed magnitudes along it, tangential
parts with their axial component removed). The stored loads act on particle
B (j); A (i) gets the opposite, and the tangential force also turns both
particles about the contact point, which lies on the line of centres at
``r_i / (r_i + r_j)`` of the way from i.

Breakage (tension positive): ``sigma = -F_n/A + 2 |M_t| R_b / J > sigma_max``
or ``tau = |F_t|/A + |M_n| R_b / J > tau_max``, where ``F_n < 0`` is tension.
``tensile_sign="absolute"`` uses ``|F_n|`` as some open ports do, which counts
compression toward tensile failure. A bond that breaks in the tensile
criterion is recorded as tension (mode 2), in the shear one as shear (3).

``apply_moment=False`` reproduces the version the thesis used: the bond
moment is accumulated (and enters breakage) but is never applied to the
particles. Unlike the TBBM, the bond does not replace the contact: when the
bonded particles overlap, Hertz-Mindlin forces add to the bond forces.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from ..errors import InputError
from ..jit import serial_and_parallel
from ..validation import check_positive, check_range
from .bonded_law import BondedLaw
from .strengths import draw_strengths

TENSILE_SIGNS = {"tension-positive": 0, "absolute": 1}


def _edem_impl(bi, bj, pos, vel, omega, radius, dt, area, polar, rb, kn, kt, smax, tmax,
               apply_moment, abs_sign, fn, ft, mn, mt, intact, modes, break_step, step, out):
    nbroken = 0
    for b in nb.prange(bi.shape[0]):
        if not intact[b]:
            continue
        i = bi[b]
        j = bj[b]
        dx = pos[j, 0] - pos[i, 0]
        dy = pos[j, 1] - pos[i, 1]
        dz = pos[j, 2] - pos[i, 2]
        L = math.sqrt(dx * dx + dy * dy + dz * dz)
        n0, n1, n2 = dx / L, dy / L, dz / L
        ai = L * radius[i] / (radius[i] + radius[j])
        aj = L - ai
        # contact-point velocity of j relative to i
        wi0, wi1, wi2 = omega[i, 0], omega[i, 1], omega[i, 2]
        wj0, wj1, wj2 = omega[j, 0], omega[j, 1], omega[j, 2]
        vci0 = vel[i, 0] + ai * (wi1 * n2 - wi2 * n1)
        vci1 = vel[i, 1] + ai * (wi2 * n0 - wi0 * n2)
        vci2 = vel[i, 2] + ai * (wi0 * n1 - wi1 * n0)
        vcj0 = vel[j, 0] - aj * (wj1 * n2 - wj2 * n1)
        vcj1 = vel[j, 1] - aj * (wj2 * n0 - wj0 * n2)
        vcj2 = vel[j, 2] - aj * (wj0 * n1 - wj1 * n0)
        v0, v1, v2 = vcj0 - vci0, vcj1 - vci1, vcj2 - vci2
        vn = v0 * n0 + v1 * n1 + v2 * n2
        w0, w1, w2 = wj0 - wi0, wj1 - wi1, wj2 - wi2
        wn = w0 * n0 + w1 * n1 + w2 * n2
        A = area[b]
        J = polar[b]
        # re-project the stored tangential parts onto the current plane
        f0, f1, f2 = ft[b, 0], ft[b, 1], ft[b, 2]
        fa = f0 * n0 + f1 * n1 + f2 * n2
        f0, f1, f2 = f0 - fa * n0, f1 - fa * n1, f2 - fa * n2
        m0, m1, m2 = mt[b, 0], mt[b, 1], mt[b, 2]
        ma = m0 * n0 + m1 * n1 + m2 * n2
        m0, m1, m2 = m0 - ma * n0, m1 - ma * n1, m2 - ma * n2
        # increments
        fn[b] -= vn * kn[b] * A * dt
        f0 -= (v0 - vn * n0) * kt[b] * A * dt
        f1 -= (v1 - vn * n1) * kt[b] * A * dt
        f2 -= (v2 - vn * n2) * kt[b] * A * dt
        mn[b] -= wn * kt[b] * J * dt
        m0 -= (w0 - wn * n0) * kn[b] * 0.5 * J * dt
        m1 -= (w1 - wn * n1) * kn[b] * 0.5 * J * dt
        m2 -= (w2 - wn * n2) * kn[b] * 0.5 * J * dt
        ft[b, 0], ft[b, 1], ft[b, 2] = f0, f1, f2
        mt[b, 0], mt[b, 1], mt[b, 2] = m0, m1, m2
        # breakage
        axial = abs(fn[b]) if abs_sign else -fn[b]
        mtm = math.sqrt(m0 * m0 + m1 * m1 + m2 * m2)
        sig = axial / A + 2.0 * mtm * rb[b] / J
        tau = math.sqrt(f0 * f0 + f1 * f1 + f2 * f2) / A + abs(mn[b]) * rb[b] / J
        mode = 0
        if sig > smax[b]:
            mode = 2
        if tau > tmax[b] and (mode == 0 or tau / tmax[b] > sig / smax[b]):
            mode = 3
        if mode:
            intact[b] = False
            modes[b] = mode
            break_step[b] = step
            for k in range(12):
                out[b, k] = 0.0
            nbroken += 1
            continue
        # loads: F on j, -F on i; tangential force about the contact point; bond moment
        F0 = fn[b] * n0 + f0
        F1 = fn[b] * n1 + f1
        F2 = fn[b] * n2 + f2
        M0 = mn[b] * n0 + m0
        M1 = mn[b] * n1 + m1
        M2 = mn[b] * n2 + m2
        if not apply_moment:
            M0, M1, M2 = 0.0, 0.0, 0.0
        # torque on j: (-aj n) x F ; on i: (ai n) x (-F) -- the same vector
        t0 = -aj * (n1 * F2 - n2 * F1)
        t1 = -aj * (n2 * F0 - n0 * F2)
        t2 = -aj * (n0 * F1 - n1 * F0)
        s = ai / aj if aj > 0.0 else 0.0
        out[b, 0], out[b, 1], out[b, 2] = -F0, -F1, -F2
        out[b, 3], out[b, 4], out[b, 5] = s * t0 - M0, s * t1 - M1, s * t2 - M2
        out[b, 6], out[b, 7], out[b, 8] = F0, F1, F2
        out[b, 9], out[b, 10], out[b, 11] = t0 + M0, t1 + M1, t2 + M2
    return nbroken


_edem_serial, _edem_parallel = serial_and_parallel(_edem_impl)


class EdemBond(BondedLaw):
    """EDEM "Hertz-Mindlin with bonding" bond (legacy; see module docstring).

    Parameters (SI units; scalars or one value per bond)
    ----------
    normal_stiffness, shear_stiffness
        ``k_n``, ``k_t`` per unit area (N/m^3, > 0).
    radius
        Fixed bond radius ``R_b`` (m), as in the version the thesis used; or
    radius_scale
        ``R_b = radius_scale * min(r_A, r_B)`` (EDEM "Bonding V2").
    normal_strength, shear_strength
        ``sigma_max``, ``tau_max`` (Pa); ``inf`` = unbreakable.
    apply_moment
        False reproduces the criticised version: bond moment not applied.
    tensile_sign
        ``"tension-positive"`` (default, ``-F_n``) or ``"absolute"`` (``|F_n|``).
    """

    name = "edem_bond"
    overlays_contact = True  # Hertz-Mindlin adds to the bond where particles overlap
    stress_measures = (("tension", "Pa"), ("shear", "Pa"))
    strength_columns = ("tension", "shear")

    def strengths(self) -> np.ndarray:
        """``sigma_max``, ``tau_max`` per bond (Pa), (n, 2)."""
        return np.column_stack([self.smax, self.tmax])

    def __init__(self, normal_stiffness, shear_stiffness, *, radius=None, radius_scale=None,
                 normal_strength=np.inf, shear_strength=np.inf, apply_moment: bool = True,
                 tensile_sign: str = "tension-positive"):
        self.kn_in = check_positive("normal_stiffness (k_n, N/m^3)", normal_stiffness)
        self.kt_in = check_positive("shear_stiffness (k_t, N/m^3)", shear_stiffness)
        if (radius is None) == (radius_scale is None):
            raise InputError("EdemBond needs exactly one of radius (m) or radius_scale")
        self.radius = None if radius is None else check_positive("bond radius R_b", radius)
        self.radius_scale = None if radius_scale is None else check_positive(
            "radius_scale", radius_scale)
        self.smax_in = check_range("normal_strength (sigma_max)", normal_strength, 0.0, None,
                                   low_inclusive=False, allow_inf=True)
        self.tmax_in = check_range("shear_strength (tau_max)", shear_strength, 0.0, None,
                                   low_inclusive=False, allow_inf=True)
        if tensile_sign not in TENSILE_SIGNS:
            raise InputError(f"tensile_sign = {tensile_sign!r} is not one of "
                             f"{tuple(TENSILE_SIGNS)}")
        self.tensile_sign = tensile_sign
        self.apply_moment = bool(apply_moment)

    @classmethod
    def from_modulus(cls, E: float, nu: float, length: float, **kw) -> EdemBond:
        """Stiffness from a Young's modulus for bonds of one ``length`` (m):
        ``k_n = E / L``, ``k_t = k_n / (2 (1 + nu))`` (the usual calibration)."""
        check_positive("E", E)
        check_range("nu", nu, -1.0, 0.5, low_inclusive=False, high_inclusive=False)
        kn = E / check_positive("length", length)
        return cls(kn, kn / (2.0 * (1.0 + nu)), **kw)

    @classmethod
    def from_material(cls, mat, mean_length: float) -> EdemBond:
        """The usual mapping of a modulus onto stiffness per unit area: ``k_n = E_b / L``
        over the specimen's ``mean_length`` (m) of bond, ``k_t = k_n / (2 (1 + nu_b))``,
        ``R_b = lam min(r_A, r_B)``."""
        return cls.from_modulus(mat.E_b, mat.nu_b, mean_length, radius_scale=mat.lam)

    @classmethod
    def from_beam(cls, E: float, nu: float, radius: float, length: float) -> EdemBond:
        """``k_n = E / L``, ``k_t = G / L`` with the beam's radius (the usual calibration)."""
        return cls.from_modulus(E, nu, length, radius=radius)

    def assign_material_strengths(self, mat) -> None:
        """``sigma_max``, ``tau_max`` per bond: the TBBM's tensile and shear strengths drawn
        as for the TBBM (same seed, CoVs and distribution), so both models see the same
        scatter. It has no compressive failure."""
        s = draw_strengths(self.n_bonds, (mat.S_C, mat.S_T, mat.S_S),
                           (mat.cov_C, mat.cov_T, mat.cov_S), int(mat.seed), mat.strengths)
        self.smax[:] = np.maximum(s[:, 1], 1e-3)  # a zero would divide in the failure test
        self.tmax[:] = np.maximum(s[:, 2], 1e-3)

    def setup(self, state) -> None:
        nb_ = self.n_bonds
        full = lambda v: np.ascontiguousarray(np.broadcast_to(v, (nb_,)), dtype=float)  # noqa: E731
        if self.radius is not None:
            self.rb = full(self.radius)
        else:
            self.rb = full(self.radius_scale) * np.minimum(state.radius[self.i],
                                                           state.radius[self.j])
        self.area = np.pi * self.rb**2
        self.polar = np.pi * self.rb**4 / 2.0
        self.kn = full(self.kn_in)
        self.kt = full(self.kt_in)
        self.smax = full(self.smax_in)
        self.tmax = full(self.tmax_in)
        self.fn = np.zeros(nb_)
        self.ft = np.zeros((nb_, 3))
        self.mn = np.zeros(nb_)
        self.mt = np.zeros((nb_, 3))
        self.L0 = np.linalg.norm(state.pos[self.j] - state.pos[self.i], axis=1)
        if np.any(self.L0 <= 0):
            raise InputError("an EDEM bond joins two coincident particles")

    def compute(self, state, dt: float, step: int, time: float) -> int:
        kern = _edem_parallel if self.n_bonds >= 4096 else _edem_serial
        nbroken = kern(self.i, self.j, state.pos, state.vel, state.omega, state.radius, dt,
                       self.area, self.polar, self.rb, self.kn, self.kt, self.smax, self.tmax,
                       self.apply_moment, TENSILE_SIGNS[self.tensile_sign] == 1, self.fn,
                       self.ft, self.mn, self.mt, self.intact, self.mode, self.break_step,
                       step, self.out)
        if nbroken:
            self.break_time[self.break_step == step] = time
        return nbroken

    def stresses(self) -> np.ndarray:
        """Normal (tension positive) and shear stress per bond (Pa), (n_bonds, 2)."""
        axial = np.abs(self.fn) if self.tensile_sign == "absolute" else -self.fn
        sig = axial / self.area + 2 * np.linalg.norm(self.mt, axis=1) * self.rb / self.polar
        tau = (np.linalg.norm(self.ft, axis=1) / self.area
               + np.abs(self.mn) * self.rb / self.polar)
        return np.column_stack([sig, tau])

    def critical_time_steps(self, state) -> dict:
        """Axial ``2 sqrt(m / (c k A))`` and rotational ``2 sqrt(I / (c' K_rot))`` limits (s).

        ``c = 2 B`` and ``c' = 4 B``, with ``B`` the most bonds either end has, bound
        the largest eigenvalue Gershgorin-style (row sums of a particle with ``B``
        springs; rotations also couple to translations through the lever arms).
        For a lone free bond ``c = 2`` is exact.
        """
        live = self.intact
        if not live.any():
            return {}
        count = (np.bincount(self.i[live], minlength=state.n)
                 + np.bincount(self.j[live], minlength=state.n))
        i, j = self.i[live], self.j[live]
        nb_max = np.maximum(count[i], count[j])
        m = np.minimum(state.mass[i], state.mass[j])
        inertia = np.minimum(state.inertia[i], state.inertia[j])
        A, J = self.area[live], self.polar[live]
        kax = np.maximum(self.kn[live], self.kt[live]) * A
        lever = self.L0[live] * np.maximum(state.radius[i], state.radius[j]) / (
            state.radius[i] + state.radius[j])
        krot = self.kt[live] * A * lever**2 + (self.kn[live] * J / 2 if self.apply_moment
                                               else 0.0) + self.kt[live] * J * self.apply_moment
        return {"axial": float(np.min(2 * np.sqrt(m / (2 * nb_max * kax)))),
                "rotational": float(np.min(2 * np.sqrt(inertia / (4 * nb_max * krot))))}

    def critical_time_step(self, state) -> float:
        lim = self.critical_time_steps(state)
        return min(lim.values()) if lim else np.inf
