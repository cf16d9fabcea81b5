"""Potyondy-Cundall linear parallel bond (PFC's "linear parallel bond"), on the bond engine.

A cylinder of cement of radius ``R = lambda min(r_A, r_B)`` (or given) glued at the contact
point, with area ``A = pi R^2``, second moment ``I = pi R^4 / 4`` and polar moment
``J = pi R^4 / 2`` and stiffnesses per unit area ``k_n``, ``k_s`` (Pa/m). In the bond frame
(first axis along the chord, turning with the bond):

- normal force ``F_n = k_n A (l - l_0)`` (tension positive, total, so it does not drift);
- shear force ``F_s += -k_s A du_s`` (``du_s`` the shear part of the contact point's
  relative displacement this step), twisting moment ``M_t += -k_s J dth_n`` and bending
  moment ``M_b += -k_n I dth_s``, kept per bond in the rotating bond frame.

Failure (Potyondy and Cundall 2004), with the moment contribution factor ``beta``::

    sigma = F_n / A + beta |M_b| R / I  >  sigma_c   (tension, mode 2)
    tau   = |F_s| / A + beta |M_t| R / J  >  tau_c   (shear, mode 3)

the larger ratio naming the mode. While intact the bond is the contact between its
particles (non-bonded contact skips the pair).
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from ..validation import check_positive, check_range
from .bonded_law import BondedLaw
from .strengths import draw_strengths


@nb.njit(cache=True, inline="always")
def parallel_bond_kernel(p, h, l, l0, ai, aj, du, dth, tha, thb, dt):
    """Kernel of the linear parallel bond (contract: :mod:`dem.contacts.bonded_law`);
    ``p = (k_n, k_s, A, I, J, R, sigma_c, tau_c, beta)``, ``h = (F_sy, F_sz, M_t, M_by,
    M_bz, F_n)`` the shear force and moments on B in the bond frame and the normal force
    (N, N m)."""
    kn, ks, A, I, J, R = p[0], p[1], p[2], p[3], p[4], p[5]
    fn = kn * A * (l - l0)
    h[5] = fn
    h[0] -= ks * A * du[1]
    h[1] -= ks * A * du[2]
    h[2] -= ks * J * dth[0]
    h[3] -= kn * I * dth[1]
    h[4] -= kn * I * dth[2]
    beta = p[8]
    sigma = fn / A + beta * math.sqrt(h[3] * h[3] + h[4] * h[4]) * R / I
    tau = math.sqrt(h[0] * h[0] + h[1] * h[1]) / A + beta * abs(h[2]) * R / J
    rt = sigma / p[6]
    rs = tau / p[7]
    mode = 0
    if rt > 1.0:
        mode = 2
    if rs > 1.0 and rs > rt:
        mode = 3
    return (-fn, h[0], h[1]), (h[2], h[3], h[4]), mode, max(rt, rs)


class ParallelBond(BondedLaw):
    """Potyondy-Cundall linear parallel bond (see the module docstring).

    Parameters (SI units)
    ----------
    normal_stiffness, shear_stiffness
        ``k_n``, ``k_s`` per unit area (Pa/m, > 0).
    radius_multiplier
        ``lambda`` in ``R = lambda min(r_A, r_B)`` (> 0), unless ``radius`` (m) is given.
    tensile_strength, shear_strength
        ``sigma_c``, ``tau_c`` (Pa, > 0; ``inf`` = unbreakable), mean values.
    cov, seed
        Coefficients of variation of the two strengths (truncated normal draw per bond,
        as the TBBM's) and the draw's seed.
    moment_factor
        ``beta`` in [0, 1]: how much of the bond moments enters the failure stresses.
    """

    name = "parallel_bond"
    n_history = 6
    stress_measures = (("tension", "Pa"), ("shear", "Pa"))
    strength_columns = ("tension", "shear")

    def __init__(self, normal_stiffness, shear_stiffness, *, radius_multiplier: float = 1.0,
                 radius: float | None = None, tensile_strength: float = np.inf,
                 shear_strength: float = np.inf, cov=(0.0, 0.0), seed: int | None = 0,
                 moment_factor: float = 1.0):
        self.kn_in = float(check_positive("normal_stiffness (k_n, Pa/m)", normal_stiffness))
        self.ks_in = float(check_positive("shear_stiffness (k_s, Pa/m)", shear_stiffness))
        self.radius_multiplier = float(check_positive("radius_multiplier (lambda)",
                                                      radius_multiplier))
        self.radius = None if radius is None else float(check_positive("bond radius", radius))
        self.strength_mean = (float(check_range("tensile_strength (sigma_c, Pa)",
                                                tensile_strength, 0.0, None,
                                                low_inclusive=False, allow_inf=True)),
                              float(check_range("shear_strength (tau_c, Pa)", shear_strength,
                                                0.0, None, low_inclusive=False,
                                                allow_inf=True)))
        self.cov = tuple(float(c) for c in cov)
        if len(self.cov) != 2:
            raise ValueError("cov must give two coefficients (tensile, shear)")
        self.seed = seed
        self.moment_factor = float(check_range("moment_factor (beta)", moment_factor, 0.0, 1.0))
        draw_strengths(1, (1.0,) + self.strength_mean, (0.0,) + self.cov, seed)  # validate

    def kernel(self):
        return parallel_bond_kernel

    @classmethod
    def from_modulus(cls, E: float, k_ratio: float, length: float, **kw) -> ParallelBond:
        """Stiffnesses from a bond modulus for bonds of one ``length`` (m), as PFC calibrates
        them: ``k_n = E / L``, ``k_s = k_n / k_ratio``."""
        kn = check_positive("E", E) / check_positive("length", length)
        return cls(kn, kn / check_positive("k_ratio", k_ratio), **kw)

    @classmethod
    def from_material(cls, mat, mean_length: float) -> ParallelBond:
        """PFC's usual calibration from a bond modulus: ``k_n = E_b / L`` over the mean bond
        length ``L`` (m), ``k_s = k_n / (2 (1 + nu_b))``, ``R = lam min(r_A, r_B)``;
        strengths ``sigma_c = S_T`` and ``tau_c = S_S`` drawn per bond as the TBBM's."""
        kn = mat.E_b / mean_length
        return cls(kn, kn / (2.0 * (1.0 + mat.nu_b)), radius_multiplier=mat.lam,
                   tensile_strength=mat.S_T, shear_strength=mat.S_S,
                   cov=(mat.cov_T, mat.cov_S), seed=int(mat.seed))

    @classmethod
    def from_beam(cls, E: float, nu: float, radius: float, length: float) -> ParallelBond:
        """``k_n = E / L``, ``k_s = G / L`` with the beam's radius (PFC's calibration)."""
        kn = E / length
        return cls(kn, kn / (2.0 * (1.0 + nu)), radius=radius)

    def assign_material_strengths(self, mat) -> None:
        """The TBBM's tensile and shear draw of ``mat`` (its distribution), 1 mPa floor."""
        s = draw_strengths(self.n_bonds, (mat.S_C, mat.S_T, mat.S_S),
                           (mat.cov_C, mat.cov_T, mat.cov_S), int(mat.seed), mat.strengths)
        self.strength[:] = np.maximum(s[:, 1:], 1e-3)
        self.params[:, 6:8] = self.strength

    def setup(self, state) -> None:
        nb_ = self.n_bonds
        if self.radius is not None:
            R = np.full(nb_, self.radius)
        else:
            R = self.radius_multiplier * np.minimum(state.radius[self.i], state.radius[self.j])
        self.R = R
        self.area = np.pi * R**2
        self.inertia = np.pi * R**4 / 4.0
        self.polar = np.pi * R**4 / 2.0
        # the TBBM's draw (compression, tension, shear); compression unused here
        self.strength = draw_strengths(nb_, (1.0,) + self.strength_mean, (0.0,) + self.cov,
                                       self.seed)[:, 1:].copy()
        self.params = np.column_stack([
            np.full(nb_, self.kn_in), np.full(nb_, self.ks_in), self.area, self.inertia,
            self.polar, R, self.strength[:, 0], self.strength[:, 1],
            np.full(nb_, self.moment_factor)])

    def stresses(self) -> np.ndarray:
        """Tensile ``sigma`` and shear ``tau`` failure stresses per bond (Pa), (n, 2), from
        the last step's loads (zero for broken bonds)."""
        h = self.hist
        beta = self.moment_factor
        sigma = h[:, 5] / self.area + beta * np.hypot(h[:, 3], h[:, 4]) * self.R / self.inertia
        tau = np.hypot(h[:, 0], h[:, 1]) / self.area + beta * np.abs(h[:, 2]) * self.R / self.polar
        return np.column_stack([sigma, tau])

    def elastic_energy(self, state, mask: np.ndarray | None = None) -> float:
        """``F_n^2 / (2 k_n A) + |F_s|^2 / (2 k_s A) + M_t^2 / (2 k_s J) + |M_b|^2 /
        (2 k_n I)`` (J) summed over the intact bonds (or those of ``mask``; a broken bond's
        history is zeroed, so it reports none)."""
        sel = self.intact if mask is None else mask
        h = self.hist[sel]
        kn, ks = self.params[sel, 0], self.params[sel, 1]
        A, I, J = self.area[sel], self.inertia[sel], self.polar[sel]
        ext = (np.linalg.norm(state.pos[self.j[sel]] - state.pos[self.i[sel]], axis=1)
               - self.L0[sel])
        return float(np.sum(0.5 * kn * A * ext**2 + (h[:, 0]**2 + h[:, 1]**2) / (2 * ks * A)
                            + h[:, 2]**2 / (2 * ks * J) + (h[:, 3]**2 + h[:, 4]**2)
                            / (2 * kn * I)))
