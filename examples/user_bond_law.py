"""A bonded law written outside the package: a plain axial spring-dashpot bond.

It subclasses :class:`dem.BondedLaw`, keeps its per-bond arrays, and fills the
end loads with its own ``@numba.njit`` kernel, so it runs at compiled speed
with no edit of ``dem``. The script hangs a chain of 11 particles from a
support under gravity with these bonds and compares the static stretch of
each spring with the weight it carries.

    python examples/user_bond_law.py
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

import dem


@nb.njit(cache=True)
def axial_spring_kernel(bi, bj, pos, vel, L0, k, c, intact, out):
    for b in range(bi.shape[0]):
        if not intact[b]:
            continue
        a, d = bi[b], bj[b]
        dx = pos[d, 0] - pos[a, 0]
        dy = pos[d, 1] - pos[a, 1]
        dz = pos[d, 2] - pos[a, 2]
        l = math.sqrt(dx * dx + dy * dy + dz * dz)
        nx, ny, nz = dx / l, dy / l, dz / l
        vrel = ((vel[d, 0] - vel[a, 0]) * nx + (vel[d, 1] - vel[a, 1]) * ny
                + (vel[d, 2] - vel[a, 2]) * nz)
        f = k[b] * (l - L0[b]) + c[b] * vrel  # tension positive
        out[b, 0], out[b, 1], out[b, 2] = f * nx, f * ny, f * nz
        out[b, 6], out[b, 7], out[b, 8] = -f * nx, -f * ny, -f * nz
        # no moments: rows 3-5 and 9-11 stay zero


class AxialSpring(dem.BondedLaw):
    """Linear spring ``k`` (N/m) with a dashpot ``c`` (N s/m) along the bond axis."""

    name = "axial spring"

    def __init__(self, stiffness: float, damping: float = 0.0):
        self.stiffness = float(stiffness)
        self.damping = float(damping)

    def setup(self, state) -> None:
        self.L0 = np.linalg.norm(state.pos[self.j] - state.pos[self.i], axis=1)
        self.k = np.full(self.n_bonds, self.stiffness)
        self.c = np.full(self.n_bonds, self.damping)

    def compute(self, state, dt, step, time) -> int:
        axial_spring_kernel(self.i, self.j, state.pos, state.vel, self.L0, self.k, self.c,
                            self.intact, self.out)
        return 0

    def critical_time_step(self, state) -> float:
        """Gershgorin bound: omega_max^2 <= max over particles of 2 sum(k) / m."""
        ksum = np.bincount(self.i, self.k, state.n) + np.bincount(self.j, self.k, state.n)
        lam = np.max(2.0 * ksum / state.mass)
        return float(2.0 / np.sqrt(lam))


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
