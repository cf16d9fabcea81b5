"""Cases B (simply supported beam), C (cantilever) and the large-rotation cantilever.

Static answers come from the linear solver; dynamic ones from damped explicit
runs to rest. At the thesis' loads the beams are already geometrically
non-linear, so dynamic answers are compared with the geometrically exact
(Reissner) beam of :mod:`.nonlinear_reference` there, and with linear theory
at a load 1000 times smaller.
"""

from __future__ import annotations

import numpy as np

from ..structures import line
from .common import (
    FORMULATIONS,
    SHEAR_FACTOR,
    add_beam_bonds,
    section,
    settle,
    structure_simulation,
)
from .nonlinear_reference import cantilever_tip_load
from .report import Row

STEEL = dict(E=2e11, nu=0.3)

#: Dynamic tolerance per formulation. The co-rotational scheme meets 0.01 %; the incremental
#: (thesis) scheme has no beam-column term, so one or two bonds per span miss part of the
#: geometric non-linearity (0.04 % for the 2-particle cantilever): 0.05 %, still below the
#: thesis' own 0.07-0.15 %.
DYNAMIC_TOL = {"corotational": 1e-4, "incremental": 5e-4}

# ----------------------------------------------------------------------------- case B
B_L, B_RB, B_W = 6.0, 0.1, 1e5
B_COUNTS = (3, 5, 17, 31)
B_THESIS_MM = {3: 28.7151, 5: 28.7144, 17: 28.7142, 31: 28.7142}


def case_b_theory(W: float = B_W) -> float:
    """Central deflection ``W L^3/(48 EI) + W L f_s/(4 G A)`` (m)."""
    A, I, _ = section(B_RB)
    G = STEEL["E"] / (2 * (1 + STEEL["nu"]))
    return W * B_L**3 / (48 * STEEL["E"] * I) + W * B_L * SHEAR_FACTOR / (4 * G * A)


def case_b_nonlinear(W: float = B_W) -> float:
    """Geometrically exact central deflection: by symmetry each half is a cantilever of
    length L/2 clamped at mid-span with the roller reaction W/2 at its tip."""
    A, I, _ = section(B_RB)
    G = STEEL["E"] / (2 * (1 + STEEL["nu"]))
    sol = cantilever_tip_load(W / 2, B_L / 2, STEEL["E"] * I, STEEL["E"] * A,
                              G * A / SHEAR_FACTOR)
    return sol.tip_deflection


def simply_supported(n: int, formulation: str = "corotational", W: float = B_W):
    """Beam along x, pinned at x = 0, roller at x = L (free along x), load -z at mid-span.
    Torsion is held at the pin so the beam cannot spin about its axis."""
    s = line(n, B_L)
    sim = structure_simulation(s.positions, particle_radius=B_RB, damping=0.2)
    add_beam_bonds(sim, *s.bonds["line"], rb=B_RB, formulation=formulation, **STEEL)
    sim.fix(s.nodes["start"], "x y z rx")
    sim.fix(s.nodes["end"], "y z")
    sim.add_load(s.nodes["middle"], force=(0.0, 0.0, -W))
    return sim, int(s.nodes["middle"][0])


def case_b(counts=B_COUNTS, dynamic: bool = True, formulations=FORMULATIONS) -> list[Row]:
    rows = []
    lin, nl = case_b_theory(), case_b_nonlinear()
    for n in counts:
        thesis = B_THESIS_MM[n] * 1e-3 / lin - 1 if n in B_THESIS_MM else np.nan
        sim, mid = simply_supported(n)
        res = sim.solve_static()
        rows.append(Row("B", f"mid-span deflection, {n} particles", "static (linear)", lin,
                        -res.displacement[mid, 2], 1e-9, thesis, unit="m"))
        if not dynamic:
            continue
        for form in formulations:
            sim, mid = simply_supported(n, form)
            settle(sim, 1e-9)
            rows.append(Row("B", f"mid-span deflection, {n} particles", f"dynamic {form}", nl,
                            -sim.displacements[mid, 2], DYNAMIC_TOL[form], thesis,
                            reference_kind="geometrically exact beam", unit="m"))
            sim, mid = simply_supported(n, form, W=B_W * 1e-3)
            settle(sim, 1e-10)
            rows.append(Row("B", f"mid-span deflection, {n} p., load/1000",
                            f"dynamic {form}", lin, -sim.displacements[mid, 2] * 1e3, 1e-4,
                            thesis, unit="m"))
    return rows


# ----------------------------------------------------------------------------- case C
C_L, C_RB, C_P = 4.0, 0.1, 1e5
C_COUNTS = (2, 3, 5, 9)
#: Table 7.1 as printed (mm, degrees); "138.88" for 5 particles is +2.1 %, against the 0.09 %
#: the same table states, so it is a slip for 135.88.
C_THESIS = {2: (135.89, 2.9164), 3: (135.85, 2.9155), 5: (138.88, 2.9160), 9: (136.20, 2.9214)}


def case_c_theory(P: float = C_P) -> tuple[float, float]:
    """Tip deflection ``P L^3/(3EI) + P L f_s/(GA)`` (m) and rotation ``P L^2/(2EI)`` (rad)."""
    A, I, _ = section(C_RB)
    G = STEEL["E"] / (2 * (1 + STEEL["nu"]))
    return (P * C_L**3 / (3 * STEEL["E"] * I) + P * C_L * SHEAR_FACTOR / (G * A),
            P * C_L**2 / (2 * STEEL["E"] * I))


def case_c_nonlinear(P: float = C_P):
    A, I, _ = section(C_RB)
    G = STEEL["E"] / (2 * (1 + STEEL["nu"]))
    return cantilever_tip_load(P, C_L, STEEL["E"] * I, STEEL["E"] * A, G * A / SHEAR_FACTOR)


def cantilever(n: int, formulation: str = "corotational", P: float = C_P, length: float = C_L,
               rb: float = C_RB, damping: float = 0.2, ramp_time: float = 0.0):
    """Cantilever along x clamped at x = 0, tip load +y; motion kept in the x-y plane."""
    s = line(n, length)
    sim = structure_simulation(s.positions, particle_radius=rb, damping=damping)
    add_beam_bonds(sim, *s.bonds["line"], rb=rb, formulation=formulation, **STEEL)
    sim.fix(s.nodes["start"], "all")
    sim.fix(np.arange(n), "z rx ry")
    sim.add_load(s.nodes["end"], force=(0.0, P, 0.0), ramp_time=ramp_time)
    return sim, n - 1


def case_c(counts=C_COUNTS, dynamic: bool = True, formulations=FORMULATIONS) -> list[Row]:
    rows = []
    d_lin, r_lin = case_c_theory()
    ref = case_c_nonlinear()
    for n in counts:
        th_d, th_r = C_THESIS.get(n, (np.nan, np.nan))
        th_d = th_d * 1e-3 / d_lin - 1
        th_r = th_r / np.degrees(r_lin) - 1
        sim, tip = cantilever(n)
        res = sim.solve_static()
        rows.append(Row("C", f"tip deflection, {n} particles", "static (linear)", d_lin,
                        res.displacement[tip, 1], 1e-9, th_d, unit="m"))
        rows.append(Row("C", f"tip rotation, {n} particles", "static (linear)", r_lin,
                        res.rotation[tip, 2], 1e-9, th_r, unit="rad"))
        if not dynamic:
            continue
        for form in formulations:
            sim, tip = cantilever(n, form)
            settle(sim, 1e-9)
            kind = "geometrically exact beam"
            tol = DYNAMIC_TOL[form]
            rows.append(Row("C", f"tip deflection, {n} particles", f"dynamic {form}",
                            ref.tip_deflection, sim.displacements[tip, 1], tol, th_d,
                            reference_kind=kind, unit="m"))
            rows.append(Row("C", f"tip rotation, {n} particles", f"dynamic {form}",
                            ref.tip_rotation, sim.rotations[tip, 2], tol, th_r,
                            reference_kind=kind, unit="rad"))
            sim, tip = cantilever(n, form, P=C_P * 1e-3)
            settle(sim, 1e-10)
            rows.append(Row("C", f"tip deflection, {n} p., load/1000", f"dynamic {form}",
                            d_lin, sim.displacements[tip, 1] * 1e3, 1e-4, th_d, unit="m"))
            rows.append(Row("C", f"tip rotation, {n} p., load/1000", f"dynamic {form}",
                            r_lin, sim.rotations[tip, 2] * 1e3, 1e-4, th_r, unit="rad"))
    return rows


# ----------------------------------------------------------------------------- large rotation
ELASTICA_V, ELASTICA_H = 0.30172, 0.05643  # P L^2 / EI = 1 (Bisshopp and Drucker)


#: Tolerance of the large-rotation rows, both formulations. Measured (21 particles, rest at
#: 1e-8 m/s): co-rotational +0.021 % (deflection) and +0.021 % (shortening), incremental
#: +0.027 % and -0.023 %; 0.05 % is a margin of 1.9 over the worst. The small-deflection
#: answer (P L^3 / (3 EI) = L / 3, no shortening) is 10 % and 100 % off and fails.
LARGE_ROTATION_TOL = {"corotational": 5e-4, "incremental": 5e-4}


def large_rotation(n: int = 21, formulations=FORMULATIONS, slenderness: float = 100.0,
                   ) -> list[Row]:
    """Slender cantilever (L / r_b = ``slenderness``) with P L^2/(EI) = 1 against the elastica:
    tip deflection 0.3017 L and axial shortening 0.0564 L, within
    :data:`LARGE_ROTATION_TOL` for either formulation."""
    L = 1.0
    rb = L / slenderness
    _, I, _ = section(rb)
    P = STEEL["E"] * I / L**2
    ref = cantilever_tip_load(P, L, STEEL["E"] * I)  # pure elastica
    rows = []
    for form in formulations:
        sim, tip = cantilever(n, form, P=P, length=L, rb=rb, damping=0.3)
        settle(sim, 1e-8, max_steps=3_000_000)
        u = sim.displacements[tip]
        tol = LARGE_ROTATION_TOL[form]
        rows.append(Row("LR", f"elastica tip deflection / L, {n} particles", f"dynamic {form}",
                        ref.tip_deflection / L, u[1] / L, tol, reference_kind="elastica"))
        rows.append(Row("LR", f"elastica axial shortening / L, {n} particles",
                        f"dynamic {form}", ref.axial_shortening / L, -u[0] / L, tol,
                        reference_kind="elastica"))
    return rows
