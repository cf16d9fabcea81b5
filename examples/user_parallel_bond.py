"""A bond law written outside the package: the Potyondy-Cundall parallel bond, again.

Everything a law needs besides its physics (geometry, breakage bookkeeping, loads on both
particles, serial and parallel loops, the fused loop of small structures, disk caching,
tangent stiffness, snapshots) is the engine's: this file gives a kernel, the parameters
per bond and the history size, and registers the law by name. The script bends a
cantilever with it and with the built-in :class:`dem.contacts.ParallelBond` and prints
both tip deflections beside the closed form.

    python examples/user_parallel_bond.py
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

import dem
from dem.registry import register


@nb.njit(cache=True, inline="always")
def my_parallel_bond(p, h, l, l0, ai, aj, du, dth, tha, thb, dt):
    """``p = (k_n, k_s, A, I, J, R, sigma_c, tau_c, beta)``; ``h = (F_sy, F_sz, M_t, M_by,
    M_bz, F_n)`` in the bond frame. Returns the force and moment on B, mode and ratio."""
    kn, ks, A, I, J, R = p[0], p[1], p[2], p[3], p[4], p[5]
    fn = kn * A * (l - l0)  # tension positive
    h[5] = fn
    h[0] -= ks * A * du[1]  # shear force on B
    h[1] -= ks * A * du[2]
    h[2] -= ks * J * dth[0]  # twisting moment
    h[3] -= kn * I * dth[1]  # bending moments
    h[4] -= kn * I * dth[2]
    sigma = fn / A + p[8] * math.sqrt(h[3] * h[3] + h[4] * h[4]) * R / I
    tau = math.sqrt(h[0] * h[0] + h[1] * h[1]) / A + p[8] * abs(h[2]) * R / J
    rt, rs = sigma / p[6], tau / p[7]
    mode = 2 if rt > 1.0 else 0
    if rs > 1.0 and rs > rt:
        mode = 3
    return (-fn, h[0], h[1]), (h[2], h[3], h[4]), mode, max(rt, rs)


@register("bond", "my_parallel_bond")
class MyParallelBond(dem.BondedLaw):
    """``k_n``, ``k_s`` (Pa/m), bond radius ``R`` (m; else ``lam min(r_A, r_B)``),
    strengths (Pa), ``beta``."""

    name = "my_parallel_bond"
    n_history = 6
    stress_measures = (("tension", "Pa"), ("shear", "Pa"))
    strength_columns = ("tension", "shear")

    def __init__(self, kn, ks, radius=None, tensile_strength=np.inf, shear_strength=np.inf,
                 moment_factor=1.0, radius_multiplier=1.0):
        self.kn, self.ks, self.R, self.lam = float(kn), float(ks), radius, radius_multiplier
        self.sigma_c, self.tau_c = float(tensile_strength), float(shear_strength)
        self.beta = float(moment_factor)

    @classmethod
    def from_material(cls, mat, mean_length):
        """For ``BondedMaterial(bond_model="user_parallel_bond:MyParallelBond")``."""
        kn = mat.E_b / mean_length
        return cls(kn, kn / (2 * (1 + mat.nu_b)), None, mat.S_T, mat.S_S,
                   radius_multiplier=mat.lam)

    def kernel(self):
        return my_parallel_bond

    def setup(self, state):
        n = self.n_bonds
        R = np.full(n, self.R) if self.R is not None else self.lam * np.minimum(
            state.radius[self.i], state.radius[self.j])
        self.strength = np.tile([self.sigma_c, self.tau_c], (n, 1))
        self.params = np.column_stack([np.full(n, self.kn), np.full(n, self.ks), np.pi * R**2,
                                       np.pi * R**4 / 4, np.pi * R**4 / 2, R,
                                       self.strength, np.full(n, self.beta)])

    def stresses(self):
        p, h = self.params, self.hist
        sigma = h[:, 5] / p[:, 2] + p[:, 8] * np.hypot(h[:, 3], h[:, 4]) * p[:, 5] / p[:, 3]
        tau = np.hypot(h[:, 0], h[:, 1]) / p[:, 2] + p[:, 8] * np.abs(h[:, 2]) * p[:, 5] / p[:, 4]
        return np.column_stack([sigma, tau])


def cantilever(law, n=9, spacing=0.1, load=1e3):
    """A chain of ``n`` spheres clamped at particle 0, a transverse tip load (N)."""
    from dem.structures import line

    s = line(n, length=spacing * (n - 1))
    sim = dem.Simulation(dem.ParticleState(s.positions, radius=spacing / 2, density=7850.0),
                         damping=0.3)
    sim.add_bonds(*s.bonds["line"], law)
    sim.fix(0, "all")
    sim.add_load(n - 1, force=(0.0, load, 0.0))
    return sim


if __name__ == "__main__":
    kn, ks, R, P = 2.0e13, 8.0e12, 0.05, 1.0e3
    area, inertia = math.pi * R**2, math.pi * R**4 / 4
    m = np.arange(8) + 0.5
    exact = P * 0.1**2 * np.sum(m**2) / (kn * inertia) + 8 * P / (ks * area)
    for law in (MyParallelBond(kn, ks, R), dem.contacts.ParallelBond(kn, ks, radius=R)):
        sim = cantilever(law)
        steps = sim.run_until_static(tol=1e-9)
        tip = sim.displacements[-1, 1]
        print(f"{type(law).__name__:>16}: tip {tip:.6e} m after {steps} steps "
              f"(closed form {exact:.6e} m, {tip / exact - 1:+.2e}); "
              f"stages {sim.describe()[1]}")
