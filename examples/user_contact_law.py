"""A non-bonded contact law written outside the package: linear spring-dashpot.

The law subclasses :class:`dem.contacts.NonBondedLaw` and supplies a
``@numba.njit`` pair kernel plus a table of per-material-pair parameters; the
engine compiles the kernel into its contact loops (particle-particle and
particle-wall), so the law runs at compiled speed with no edit of ``dem``.
Detection, walls, history across list rebuilds and the force gather come from
the engine.

The script checks the law against its closed form (restitution
``e = exp(-zeta pi / sqrt(1 - zeta^2))`` and contact time
``pi / (omega_n sqrt(1 - zeta^2))``), then pours 1000 spheres into a box mould
and reports the contact throughput.

    python examples/user_contact_law.py
"""

from __future__ import annotations

import math
import time

import numba as nb
import numpy as np

import dem
from dem.contacts import NonBondedLaw
from dem.registry import register
from dem.walls import MeshWall


@nb.njit(cache=True)
def linear_spring_dashpot(params, row, hist, c, overlap, n, vn, vt, wi, wj, ri, rj, reff,
                          meff, dt, i, j, cp):
    """Normal ``k_n delta + c_n d(delta)/dt``, tangential spring ``k_t`` capped by Coulomb."""
    kn, zeta, kt, mu = params[row, 0], params[row, 1], params[row, 2], params[row, 3]
    fn = kn * overlap + 2.0 * zeta * math.sqrt(kn * meff) * vn
    hx = hist[c, 0] + vt[0] * dt
    hy = hist[c, 1] + vt[1] * dt
    hz = hist[c, 2] + vt[2] * dt
    hn = hx * n[0] + hy * n[1] + hz * n[2]  # keep the spring in the tangent plane
    hx, hy, hz = hx - hn * n[0], hy - hn * n[1], hz - hn * n[2]
    ftx, fty, ftz = -kt * hx, -kt * hy, -kt * hz
    ftm = math.sqrt(ftx * ftx + fty * fty + ftz * ftz)
    fmax = mu * max(fn, 0.0)
    if ftm > fmax:
        s = fmax / ftm
        ftx, fty, ftz = ftx * s, fty * s, ftz * s
        hx, hy, hz = -ftx / kt, -fty / kt, -ftz / kt
    hist[c, 0], hist[c, 1], hist[c, 2] = hx, hy, hz
    zero = (0.0, 0.0, 0.0)
    return fn, (ftx, fty, ftz), zero, zero


@register("contact", "linear_spring_dashpot")
class LinearSpringDashpot(NonBondedLaw):
    """One material: normal stiffness ``kn`` (N/m), restitution ``e``, ``kt`` = 2/7 kn,
    friction ``mu``."""

    name = "linear_spring_dashpot"
    n_history = 3

    def __init__(self, kn: float, restitution: float, mu: float = 0.5, **kw):
        super().__init__(**kw)
        dem.validation.check_positive("kn", kn)
        dem.validation.check_range("restitution", restitution, 0.0, 1.0, low_inclusive=False)
        self.kn, self.e, self.mu = float(kn), float(restitution), float(mu)

    @property
    def zeta(self) -> float:
        le = math.log(self.e)
        return -le / math.sqrt(le * le + math.pi**2)

    @property
    def n_materials(self) -> int:
        return 1

    def parameter_table(self) -> np.ndarray:
        return np.array([[self.kn, self.zeta, 2.0 / 7.0 * self.kn, self.mu]])

    def kernel(self):
        return linear_spring_dashpot

    def critical_time_step(self, state) -> float:
        return float(2.0 * np.sqrt(state.mass.min() / (2 * self.kn)))


def head_on(e: float, kn: float = 1e5, v: float = 1.0):
    """Two 1 cm spheres meet head on; returns measured (restitution, contact time)."""
    r = 0.01
    st = dem.ParticleState(np.array([[0.0, 0, 0], [2 * r + 1e-6, 0, 0]]), radius=r,
                           density=2500.0, vel=np.array([[v / 2, 0, 0], [-v / 2, 0, 0]]))
    sim = dem.Simulation(st, dt=2e-7)
    sim.add_contact_law(LinearSpringDashpot(kn, e, mu=0.0))
    steps = 0
    while True:
        sim.step()
        if 2 * r - (st.pos[1, 0] - st.pos[0, 0]) > 0:
            steps += 1
        elif steps:
            break
    return (st.vel[1, 0] - st.vel[0, 0]) / v, steps * sim.dt, st.mass[0] / 2


def theory(e: float, kn: float, meff: float):
    law = LinearSpringDashpot(kn, e)
    wn = math.sqrt(kn / meff)
    return math.exp(-law.zeta * math.pi / math.sqrt(1 - law.zeta**2)), math.pi / (
        wn * math.sqrt(1 - law.zeta**2))


def pour(n: int = 1000, steps: int = 2000):
    """Spheres rain into a box; returns (contacts at the end, contact-steps per second)."""
    rng = np.random.default_rng(0)
    side = int(round(n ** (1 / 3))) + 1
    g = np.stack(np.meshgrid(*[np.arange(side)] * 3, indexing="ij"), -1).reshape(-1, 3)[:n]
    pos = (g - side / 2 + 0.5) * 0.021 + rng.normal(0, 1e-4, (n, 3))
    pos[:, 2] += side * 0.021 / 2 + 0.011
    st = dem.ParticleState(pos, radius=0.01, density=2500.0)
    box = MeshWall.box((side * 0.021 + 0.05,) * 2 + (side * 0.05,),
                       center=(0, 0, side * 0.025))
    law = LinearSpringDashpot(1e5, 0.5, mu=0.5, walls=[box])
    sim = dem.Simulation(st, dt=5e-5, gravity=(0, 0, -9.81))
    sim.add_contact_law(law)
    sim.run(200)  # compile and settle in
    pairs, t0 = 0, time.perf_counter()
    for _ in range(steps // 100):
        sim.run(100)
        pairs += 100 * (law.engine().ci.size + law.engine().wp.size)
    return law.n_contacts, pairs / (time.perf_counter() - t0)


def main() -> None:
    kn = 1e5
    print("linear spring-dashpot, head-on impact of two spheres")
    print(f"{'e in':>6} {'e out':>9} {'e theory':>9} {'t_c (us)':>10} {'theory':>10} {'err %':>7}")
    for e in (0.2, 0.5, 0.9):
        eo, tc, meff = head_on(e, kn)
        et, tt = theory(e, kn, meff)
        print(f"{e:6.2f} {eo:9.5f} {et:9.5f} {tc * 1e6:10.2f} {tt * 1e6:10.2f} "
              f"{100 * (tc - tt) / tt:7.3f}")
    pour(64, 3000)  # compile the particle and wall contact loops once (numba), then measure
    n_c, rate = pour()
    print(f"pour of 1000 spheres into a box mould: {n_c} contacts at the end, "
          f"{rate / 1e6:.1f} M candidate-pair evaluations per second")


if __name__ == "__main__":
    main()
