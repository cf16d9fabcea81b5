"""Case D (thesis Section 7.1.2): a single-storey portal frame under a horizontal load.

Columns of height L on fixed bases, a beam joining their tops, load P at joint
B. The thesis' closed form for a rigid beam is ``P L^3 (1 + Phi) / (24 E I)``
(two fixed-fixed columns); it ignores the columns' axial shortening, which lets
the beam tilt and adds ``2 k2^2 / (2 k3 + k_ax s^2 / 2)`` of flexibility: 0.2 % at
a 4 m span, 0.05 % at the 8 m span used here. The whole sway-to-bending curve
is checked against :mod:`.frame2d`, an independent plane-frame stiffness
solver (exact for nodal loads on Timoshenko members).
"""

from __future__ import annotations

import numpy as np

from ..structures import portal_frame
from .common import (
    FORMULATIONS,
    SHEAR_FACTOR,
    add_beam_bonds,
    section,
    settle,
    structure_simulation,
)
from .frame2d import solve_frame
from .report import Row

E, NU, L, RB_COL, P = 2e11, 0.3, 4.0, 0.1, 1e5
SPAN = 8.0
THESIS_SWAY_ERROR = 17.14 / 17.07 - 1


def beam_radius(ratio: float) -> float:
    """Beam bond radius giving ``EI_beam / EI_column = ratio`` (same E)."""
    return RB_COL * ratio**0.25


def sway_theory(ratio: float | np.ndarray) -> np.ndarray:
    """Sway of joint B (m) by the plane-frame solver, for beam/column stiffness ratios."""
    G = E / (2 * (1 + NU))
    out = []
    for r in np.atleast_1d(np.asarray(ratio, float)):
        Ac, Ic, _ = section(RB_COL)
        Ab, Ib, _ = section(beam_radius(r))
        nodes = [(0.0, 0.0), (0.0, L), (SPAN, L), (SPAN, 0.0)]
        members = [(0, 1, E, G, Ac, Ic, SHEAR_FACTOR), (1, 2, E, G, Ab, Ib, SHEAR_FACTOR),
                   (3, 2, E, G, Ac, Ic, SHEAR_FACTOR)]
        fixed = [(0, k) for k in range(3)] + [(3, k) for k in range(3)]
        u = solve_frame(nodes, members, fixed, {(1, 0): P})
        out.append(u[1, 0])
    return np.asarray(out)


def rigid_beam_sway() -> float:
    """``P L^3 (1 + Phi) / (24 E I)``, the thesis' closed form (m)."""
    A, I, _ = section(RB_COL)
    G = E / (2 * (1 + NU))
    phi = 12 * E * I * SHEAR_FACTOR / (G * A * L**2)
    return P * L**3 * (1 + phi) / (24 * E * I)


def frame(ratio: float, formulation: str = "corotational", load: float = P,
          n_column: int = 2, n_beam: int = 2):
    s = portal_frame(L, SPAN, n_column, n_beam)
    sim = structure_simulation(s.positions, particle_radius=RB_COL, damping=0.2)
    add_beam_bonds(sim, *s.bonds["columns"], E=E, nu=NU, rb=RB_COL, formulation=formulation)
    add_beam_bonds(sim, *s.bonds["beam"], E=E, nu=NU, rb=beam_radius(ratio),
                   formulation=formulation)
    sim.fix(s.nodes["bases"], "all")
    sim.fix(np.arange(s.n), "y rx rz")  # in-plane frame (x-z plane)
    sim.add_load(s.nodes["B"], force=(load, 0.0, 0.0))
    return sim, int(s.nodes["B"][0])


def sway_curve(ratios, dynamic: bool = False) -> tuple[np.ndarray, np.ndarray]:
    """Static (or dynamic co-rotational, at P/1000) sway of B over stiffness ratios (m)."""
    out = []
    for r in ratios:
        if dynamic:
            sim, b = frame(r, load=P * 1e-3)
            settle(sim, 1e-10)
            out.append(sim.displacements[b, 0] * 1e3)
        else:
            sim, b = frame(r)
            out.append(sim.solve_static().displacement[b, 0])
    return np.asarray(ratios, float), np.asarray(out)


def case_d(dynamic: bool = True, formulations=FORMULATIONS, rigid_ratio: float = 1e4,
           dynamic_ratios=(1.0, 100.0)) -> list[Row]:
    rows = []
    ref = rigid_beam_sway()
    sim, b = frame(rigid_ratio)
    res = sim.solve_static()
    rows.append(Row("D", f"sway of B, EI_b/EI_c = {rigid_ratio:g}", "static (linear)", ref,
                    res.displacement[b, 0], 1e-3, THESIS_SWAY_ERROR,
                    reference_kind="rigid-beam closed form", unit="m"))
    for ratio in (0.01, 1.0, 100.0, rigid_ratio):
        sim, b = frame(ratio)
        rows.append(Row("D", f"sway of B, EI_b/EI_c = {ratio:g}", "static (linear)",
                        float(sway_theory(ratio)[0]), sim.solve_static().displacement[b, 0],
                        1e-9, reference_kind="plane-frame stiffness solver", unit="m"))
    if dynamic:
        for form in formulations:
            for ratio in dynamic_ratios:
                sim, b = frame(ratio, form, load=P * 1e-3)
                settle(sim, 1e-10)
                rows.append(Row("D", f"sway of B, EI_b/EI_c = {ratio:g}, load/1000",
                                f"dynamic {form}", float(sway_theory(ratio)[0]),
                                sim.displacements[b, 0] * 1e3, 1e-4,
                                reference_kind="plane-frame stiffness solver", unit="m"))
    return rows
