"""Each bond model against beam theory: a cantilever and a pinched ring.

:func:`compare_structures` builds the same two structures with each named bond model
(registered names or ``"package.module:Class"``, built by the law's
:meth:`~dem.BondedLaw.from_beam`: the beam itself for the TBBM, ``k_n = E/L``,
``k_s = G/L`` for the stiffness-per-area bonds), solves them (the linear static solver
where the law has a tangent stiffness, else dynamic relaxation to rest) and reports each
answer beside the closed form:

- cantilever of 9 particles, length 4 m, bond radius 0.1 m, steel, tip load 1 N (linear):
  Timoshenko ``P L^3 / (3 E I) + f_s P L / (G A)`` and ``P L^2 / (2 E I)``;
- the pinched ring of case F (64 particles, R = 51 mm, r_b = 0.5 mm) at W = 1 mN: Roark's
  ``D_h = 0.1366 W R^3 / (E I)``, ``D_v = -0.1488 W R^3 / (E I)``.
"""

from __future__ import annotations

import numpy as np

from ..errors import NotStaticError
from ..registry import lookup
from ..structures import line, ring
from .common import SHEAR_FACTOR, section, structure_simulation

E, NU = 2e11, 0.3
CANT_N, CANT_L, CANT_RB, CANT_P = 9, 4.0, 0.1, 1.0
RING_N, RING_R, RING_RB, RING_W = 64, 0.051, 0.0005, 1e-3


def cantilever_theory() -> tuple[float, float]:
    A, I, _ = section(CANT_RB)
    G = E / (2 * (1 + NU))
    return (CANT_P * CANT_L**3 / (3 * E * I) + CANT_P * CANT_L * SHEAR_FACTOR / (G * A),
            CANT_P * CANT_L**2 / (2 * E * I))


def ring_theory() -> tuple[float, float]:
    _, I, _ = section(RING_RB)
    f = RING_W * RING_R**3 / (E * I)
    return 0.1366 * f, -0.1488 * f


def _solve(sim, tol: float) -> tuple[np.ndarray, str]:
    """Displacements and rotations (n, 6) and how they were found."""
    try:
        return sim.solve_static().u, "static"
    except NotImplementedError:
        pass
    try:
        sim.run_until_static(tol, max_steps=2_000_000)
    except NotStaticError:
        return np.full((sim.state.n, 6), np.nan), "no equilibrium"
    return np.concatenate([sim.displacements, sim.rotations], axis=1), "dynamic"


def cantilever(model: str):
    cls = lookup("bond", model, "model")
    s = line(CANT_N, CANT_L)
    sim = structure_simulation(s.positions, particle_radius=CANT_L / (CANT_N - 1) / 2,
                               damping=0.3)
    sim.add_bonds(*s.bonds["line"], cls.from_beam(E, NU, CANT_RB, CANT_L / (CANT_N - 1)))
    sim.fix(s.nodes["start"], "all")
    sim.fix(np.arange(CANT_N), "z rx ry")
    sim.add_load(s.nodes["end"], force=(0.0, CANT_P, 0.0))
    return sim, int(s.nodes["end"][0]) if np.ndim(s.nodes["end"]) else int(s.nodes["end"])


def pinched_ring(model: str):
    cls = lookup("bond", model, "model")
    s = ring(RING_N, RING_R)
    spacing = 2 * RING_R * np.sin(np.pi / RING_N)
    sim = structure_simulation(s.positions, particle_radius=np.pi * RING_R / RING_N,
                               damping=0.3)
    sim.add_bonds(*s.bonds["ring"], cls.from_beam(E, NU, RING_RB, spacing))
    a, b, c, d = (int(s.nodes[k][0]) for k in "ABCD")
    sim.fix([a, c], "x")
    sim.fix([b, d], "y")
    sim.fix([a, b, c], "z")
    sim.fix(np.arange(RING_N), "z rx ry")
    sim.add_load(a, force=(0.0, -RING_W, 0.0))
    sim.add_load(c, force=(0.0, RING_W, 0.0))
    return sim, (a, b, c, d)


def compare_structures(models=("tbbm", "edem", "parallel_bond")) -> list[dict]:
    """One row per model, structure and quantity: theory, ours, relative error, method."""
    rows = []
    d_th, r_th = cantilever_theory()
    h_th, v_th = ring_theory()
    for model in models:
        sim, tip = cantilever(model)
        u, how = _solve(sim, 1e-12)
        for what, th, got in (("cantilever tip deflection (m)", d_th, u[tip, 1]),
                              ("cantilever tip rotation (rad)", r_th, u[tip, 5])):
            rows.append({"model": model, "quantity": what, "theory": th, "dem": float(got),
                         "error": float(got / th - 1.0), "solved": how})
        sim, (a, b, c, d) = pinched_ring(model)
        u, how = _solve(sim, 1e-13)
        for what, th, got in (("ring D_h (m)", h_th, u[b, 0] - u[d, 0]),
                              ("ring D_v (m)", v_th, u[a, 1] - u[c, 1])):
            rows.append({"model": model, "quantity": what, "theory": th, "dem": float(got),
                         "error": float(got / th - 1.0), "solved": how})
    return rows


def table(rows: list[dict]) -> str:
    lines = [f"{'model':<16} {'quantity':<30} {'theory':>12} {'dem':>12} {'error':>9}  solved"]
    for r in rows:
        err = f"{100 * r['error']:+8.3f}%" if np.isfinite(r["error"]) else "      n/a"
        lines.append(f"{r['model']:<16} {r['quantity']:<30} {r['theory']:12.5e} "
                     f"{r['dem']:12.5e} {err}  {r['solved']}")
    return "\n".join(lines)
