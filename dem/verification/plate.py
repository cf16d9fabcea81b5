"""Case E (thesis Section 7.1.3, Table 7.2): a clamped square plate as a grid of bonds.

Roark: ``delta = 0.0611 P a^2 / (E t^3)`` = 1.222 mm for the thesis' plate. Each
bond gets ``r_b = t / sqrt(3 (1 - nu^2))`` and ``E_b = E t da / (pi r_b^2)`` so
that a bond carries the flexural rigidity ``D da`` and the axial stiffness of
its strip.

Why a grid of beams has an error floor: a plate resists twist with the
rigidity ``D (1 - nu)`` and couples the two directions through ``nu D``; in
the orthotropic plate equation ``D w_xxxx + 2 H w_xxyy + D w_yyyy = q`` an
isotropic plate has ``H = D``. A bond grid has no Poisson coupling and its
twisting comes from the bonds' torsion alone, ``G_b J / da`` per unit width,
which with the mapping above is ``H = D / (1 + nu_b)``: 23 % too little
twisting stiffness at ``nu_b = 0.3``, so the grid is too flexible by a few
percent however fine it is. (``nu_b = 0`` gives ``H = D``.)
"""

from __future__ import annotations

import numpy as np

from ..structures import plate_bond_properties, plate_grid
from .common import add_beam_bonds, settle, structure_simulation
from .report import Row

A_SIDE, T, E_PLATE, NU_PLATE, LOAD = 1.0, 0.005, 20e9, 0.3, 50.0
ROARK_K = 0.0611
GRIDS = (4, 8, 16, 20, 32, 64)
THESIS = {4: -1.3065, 8: -1.2925, 16: -1.2814, 20: -1.2796, 32: -1.2771, 64: -1.2753}  # mm


def roark() -> float:
    """Central deflection of the clamped square plate (m)."""
    return ROARK_K * LOAD * A_SIDE**2 / (E_PLATE * T**3)


def plate(elements: int, formulation: str = "corotational", nu_bond: float = NU_PLATE,
          load: float = LOAD, damping: float = 0.3):
    """Clamped square plate of ``elements x elements`` grid cells, central load -z."""
    s = plate_grid(A_SIDE, A_SIDE, elements, elements)
    rb, Eb = plate_bond_properties(E_PLATE, NU_PLATE, T, A_SIDE / elements)
    sim = structure_simulation(s.positions, particle_radius=rb, density=7850.0,
                               damping=damping)
    i, j = s.all_bonds()
    add_beam_bonds(sim, i, j, E=Eb, nu=nu_bond, rb=rb, formulation=formulation)
    sim.fix(s.nodes["edges"], "all")
    sim.add_load(s.nodes["centre"], force=(0.0, 0.0, -load))
    return sim, int(s.nodes["centre"][0]), Eb


def case_e(grids=GRIDS, dynamic_grids=(4, 8, 16), linear_check_grids=(4, 8),
           formulation: str = "corotational", nu_zero_grid: int = 64) -> list[Row]:
    """Rows: each grid's linear answer against Roark (within the grid floor, 10 %); the
    dynamic run at load/100 against the static solver (1e-4: the linear answer of the grid);
    the dynamic run at the full load against the thesis' DEM (1 percentage point of Roark:
    both follow the geometry, so both see the membrane stiffening of the clamped edges)."""
    ref = roark()
    rows = []
    for n in grids:
        thesis = -THESIS[n] * 1e-3 / ref - 1 if n in THESIS else np.nan
        sim, c, Eb = plate(n)
        static = -sim.solve_static().displacement[c, 2]
        rows.append(Row("E", f"centre deflection {n}x{n} (E_b {Eb / 1e9:.0f} GPa)",
                        "static (linear)", ref, static, 0.10, thesis,
                        reference_kind="Roark (plate theory)", unit="m",
                        note="grid floor: twisting rigidity D/(1+nu_b) instead of D"))
        if n in linear_check_grids:
            # at 1/100 of the load the membrane effect, ~ (w/t)^2, is below 1e-5
            sim, c, _ = plate(n, formulation, load=LOAD * 1e-2)
            settle(sim, 1e-9, max_steps=5_000_000)
            rows.append(Row("E", f"centre deflection {n}x{n}, load/100",
                            f"dynamic {formulation}", static, -sim.displacements[c, 2] * 1e2,
                            1e-4, reference_kind="static solver, same grid", unit="m"))
        if n in dynamic_grids and n in THESIS:
            sim, c, _ = plate(n, formulation)
            settle(sim, 1e-8, max_steps=20_000_000)
            thesis_m = -THESIS[n] * 1e-3
            rows.append(Row("E", f"centre deflection {n}x{n} vs thesis DEM",
                            f"dynamic {formulation}", thesis_m, -sim.displacements[c, 2],
                            0.01 * ref / thesis_m, thesis,
                            reference_kind="thesis DEM (1 point of Roark)", unit="m",
                            note=f"ours {100 * (-sim.displacements[c, 2] / ref - 1):.2f} % "
                                 "from Roark"))
    if nu_zero_grid:
        sim, c, _ = plate(nu_zero_grid, nu_bond=0.0)
        rows.append(Row("E", f"centre deflection {nu_zero_grid}x{nu_zero_grid}, nu_b = 0",
                        "static (linear)", ref, -sim.solve_static().displacement[c, 2], 0.01,
                        reference_kind="Roark (plate theory)", unit="m",
                        note="H = D: the twisting floor closes"))
    return rows
