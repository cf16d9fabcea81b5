"""A bonded law written outside the package: a plain axial spring-dashpot bond.

The smallest bond law on the engine: a kernel, one parameter row per bond and the class
that says so. The engine gives the kernel the bond's length and the contact point's
relative motion; it does the geometry, the loads on both particles, the loops and their
caching, the tangent stiffness for ``solve_static``, breakage bookkeeping. The script
hangs a chain of 11 particles from a support under gravity with these bonds and compares
the static stretch of each spring with the weight it carries.

    python examples/user_bond_law.py
"""

from __future__ import annotations

import numba as nb
import numpy as np

import dem


@nb.njit(cache=True, inline="always")
def axial_spring_kernel(p, h, l, l0, ai, aj, du, dth, tha, thb, dt):
    """``p = (k, c)``: force on B ``-(k (l - l0) + c dl/dt)`` along the chord (N)."""
    f = p[0] * (l - l0) + p[1] * du[0] / dt  # tension positive
    zero = (0.0, 0.0, 0.0)
    return (-f, 0.0, 0.0), zero, 0, 0.0


class AxialSpring(dem.BondedLaw):
    """Linear spring ``k`` (N/m) with a dashpot ``c`` (N s/m) along the bond axis."""

    name = "axial spring"

    def __init__(self, stiffness: float, damping: float = 0.0):
        self.stiffness = float(stiffness)
        self.damping = float(damping)

    def kernel(self):
        return axial_spring_kernel

    def setup(self, state) -> None:
        self.k = np.full(self.n_bonds, self.stiffness)
        self.params = np.column_stack([self.k, np.full(self.n_bonds, self.damping)])


def hanging_chain(n: int = 11, k: float = 1e5, spacing: float = 0.01, g: float = 9.81):
    pos = np.column_stack([np.zeros(n), np.zeros(n), -spacing * np.arange(n)])
    sim = dem.Simulation(dem.ParticleState(pos, radius=0.004, density=7850.0),
                         gravity=(0.0, 0.0, -g), damping=0.3)
    law = sim.add_bonds(np.arange(n - 1), np.arange(1, n), AxialSpring(k, damping=0.5))
    sim.fix(0, "all")
    sim.fix(np.arange(1, n), "x y rx ry rz")
    return sim, law


if __name__ == "__main__":
    sim, law = hanging_chain()
    steps = sim.run_until_static(1e-9)
    m = sim.state.mass[1]
    stretch = np.diff(sim.state.pos[:, 2]) - np.diff(sim.state.pos0[:, 2])
    carried = m * 9.81 * np.arange(sim.state.n - 1, 0, -1)
    print(f"pipeline: {sim.describe()}")
    print(f"static after {steps} steps (dt = {sim.dt:.3e} s)")
    print(f"{'bond':>4} {'weight below (N)':>17} {'k x stretch (N)':>16} {'error':>9}")
    for b in range(law.n_bonds):
        f = -law.k[b] * stretch[b]
        print(f"{b:4d} {carried[b]:17.6f} {f:16.6f} {f / carried[b] - 1:9.2e}")
