"""Case F (thesis Section 7.1.4, Table 7.5): a thin ring pinched across a diameter.

64 particles on a circle of R = 51 mm, bonds r_b = 0.5 mm, two opposite loads W
at the top (A) and bottom (C). Roark (thin ring): ``D_h = +0.1366 W R^3/(EI)``,
``D_v = -0.1488 W R^3/(EI)``. At the thesis' loads (up to 1 N, diameter change
~4 % of R) the ring is geometrically non-linear; the reference there is the
inextensible elastica of :func:`.nonlinear_reference.pinched_ring`. The
thesis' DEM errors against Roark (0.02-0.85 % and 0.42-2.91 %) grow with
the load as that non-linearity does.
"""

from __future__ import annotations

import numpy as np

from ..structures import ring
from .common import FORMULATIONS, add_beam_bonds, section, settle, structure_simulation
from .nonlinear_reference import pinched_ring
from .report import Row

N, R, RB, E, NU = 64, 0.051, 0.0005, 2e11, 0.3
LOADS = (0.2, 0.4, 0.6, 0.8, 1.0)
THESIS_ERR = {0.2: (0.0002, 0.0042), 1.0: (0.0085, 0.0291)}  # (D_h, D_v), first and last
#: Tolerance of every row, both formulations. Measured at W = 0.2-1.0 N and 0.001 N: static
#: -0.169 % (D_h) and -0.165 % (D_v) against Roark, the polygon of 64 straight bonds;
#: dynamic against the elastica -0.184 to -0.187 % (D_h) and -0.152 to -0.163 % (D_v) for
#: both formulations. 0.3 % is a margin of 1.6 over the worst; Roark's linear answer misses
#: the elastica by 1.0 % (D_h) and 3.0 % (D_v) at 1 N and fails.
RING_TOL = 3e-3


def roark(W: float) -> tuple[float, float]:
    _, I, _ = section(RB)
    f = W * R**3 / (E * I)
    return 0.1366 * f, -0.1488 * f


def elastica(W: float) -> tuple[float, float]:
    _, I, _ = section(RB)
    sol = pinched_ring(W, R, E * I)
    return sol.horizontal_change, sol.vertical_change


def pinched(W: float, formulation: str = "corotational", damping: float = 0.3):
    """The ring with symmetric supports that carry no load: x held at A and C, y at B and
    D, z at A, B and C (no rigid-body motion left)."""
    s = ring(N, R)
    sim = structure_simulation(s.positions, particle_radius=np.pi * R / N,
                               damping=damping)
    add_beam_bonds(sim, *s.bonds["ring"], E=E, nu=NU, rb=RB, formulation=formulation)
    a, b, c, d = (int(s.nodes[k][0]) for k in "ABCD")
    sim.fix([a, c], "x")
    sim.fix([b, d], "y")
    sim.fix([a, b, c], "z")
    sim.add_load(a, force=(0.0, -W, 0.0))
    sim.add_load(c, force=(0.0, W, 0.0))
    return sim, (a, b, c, d)


def diameters(u: np.ndarray, ids) -> tuple[float, float]:
    a, b, c, d = ids
    return u[b, 0] - u[d, 0], u[a, 1] - u[c, 1]


def case_f(loads=LOADS, dynamic: bool = True, formulations=FORMULATIONS,
           small_load: float = 1e-3) -> list[Row]:
    rows = []
    for W in loads:
        dh, dv = roark(W)
        th = THESIS_ERR.get(W, (np.nan, np.nan))
        sim, ids = pinched(W)
        h, v = diameters(sim.solve_static().displacement, ids)
        rows.append(Row("F", f"D_h, W = {W:g} N", "static (linear)", dh, h, RING_TOL, th[0],
                        reference_kind="Roark (thin ring)", unit="m"))
        rows.append(Row("F", f"D_v, W = {W:g} N", "static (linear)", dv, v, RING_TOL, th[1],
                        reference_kind="Roark (thin ring)", unit="m"))
        if not dynamic:
            continue
        eh, ev = elastica(W)
        for form in formulations:
            sim, ids = pinched(W, form)
            settle(sim, 1e-8)
            h, v = diameters(sim.displacements, ids)
            rows.append(Row("F", f"D_h, W = {W:g} N", f"dynamic {form}", eh, h, RING_TOL,
                            th[0], reference_kind="elastica (non-linear)", unit="m"))
            rows.append(Row("F", f"D_v, W = {W:g} N", f"dynamic {form}", ev, v, RING_TOL,
                            th[1],
                            reference_kind="elastica (non-linear)", unit="m"))
    if dynamic and small_load:
        dh, dv = roark(small_load)
        for form in formulations:
            sim, ids = pinched(small_load, form)
            settle(sim, 1e-11)
            h, v = diameters(sim.displacements, ids)
            rows.append(Row("F", f"D_h, W = {small_load:g} N", f"dynamic {form}", dh, h,
                            RING_TOL, reference_kind="Roark (thin ring)", unit="m"))
            rows.append(Row("F", f"D_v, W = {small_load:g} N", f"dynamic {form}", dv, v,
                            RING_TOL, reference_kind="Roark (thin ring)", unit="m"))
    return rows
