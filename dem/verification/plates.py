"""Case E2 (thesis Section 7.1.3.3, Tables 7.3-7.4): square and 1.5 x 1 plates, fixed or
simply supported edges, a central point load or a uniform load, against Kirchhoff theory.

Table 7.3's plates: E = 20 GPa, t = 5 mm, nu = 0.3; 1 x 1 m on a 32 x 32 grid and
1.5 x 1 m on a 48 x 32 grid (element 31.25 mm, the length the thesis settled on after
Table 7.2); central load P = -25 N or q = -50 N/m^2, the latter as point loads
``Q = q da db`` on the free (interior) particles only, as the thesis did (equation 7.12:
the loaded area is 15.25:1 of the unloaded edge strip on the square, 18.44:1 on the
rectangle). Fixed edges hold every freedom; simply supported edges hold the translations
and the rotations except the one about the edge's own axis; a corner takes the union of
its two edges' restraints (the more severe, as the thesis did).

The theory is :mod:`.plate_theory` (Levy's series, or Timoshenko's superposition for four
clamped edges), the solutions of Young (1989) and Timoshenko and Woinowsky-Krieger (1959)
that the thesis used. The thesis' text states only that "most of the results are below a
10% error"; Table 7.4's individual figures are not in the text, so no thesis error is
given per row.
"""

from __future__ import annotations

from dataclasses import dataclass

from ..structures import plate_bond_properties, plate_grid
from .common import add_beam_bonds, settle, structure_simulation
from .plate_theory import centre_deflection
from .report import Row

E_PLATE, NU_PLATE, T = 20e9, 0.3, 0.005
POINT_LOAD, UNIFORM_LOAD = 25.0, 50.0  # N, N/m^2 (both act along -z)
ELEMENT = 0.03125  # m
#: (width a along x, length b along y) in m, Table 7.3
PLATES = {"square": (1.0, 1.0), "rectangle": (1.5, 1.0)}


@dataclass(frozen=True)
class PlateCase:
    """One row of Table 7.4: plate, edges ``x = +-a/2`` and ``y = +-b/2``, load kind."""

    plate: str
    x_edges: str
    y_edges: str
    load: str

    @property
    def name(self) -> str:
        """Short name: plate size, edges (``x`` the edges ``x = +-a/2``), load."""
        a, b = PLATES[self.plate]
        edges = (f"all {self.x_edges}" if self.x_edges == self.y_edges else
                 f"{self.x_edges} x, {self.y_edges} y")
        return f"{a:g}x{b:g} {edges}, {self.load}"

    @property
    def magnitude(self) -> float:
        return POINT_LOAD if self.load == "point" else UNIFORM_LOAD


CASES = tuple(PlateCase(p, e, e, ld) for p in PLATES for e in ("fixed", "ss")
              for ld in ("point", "uniform")) + (
    PlateCase("square", "ss", "fixed", "uniform"),
    PlateCase("rectangle", "ss", "fixed", "uniform"),  # short edges ss, long edges fixed
    PlateCase("rectangle", "fixed", "ss", "uniform"),  # short edges fixed, long edges ss
)

_EDGE_DOFS = {"fixed": {"x": "all", "y": "all"},
              "ss": {"x": "x y z rx rz", "y": "x y z ry rz"}}


def theory(case: PlateCase) -> float:
    """Kirchhoff centre deflection (m, along the load) of the whole plate under the load."""
    a, b = PLATES[case.plate]
    return centre_deflection(a, b, E_PLATE, NU_PLATE, T, case.load, case.magnitude,
                             case.x_edges, case.y_edges)


def build(case: PlateCase, formulation: str = "corotational", scale: float = 1.0,
          nu_bond: float = NU_PLATE, damping: float = 0.3):
    """The bonded grid of ``case`` with its supports and ``scale`` times its load; bonds of
    Poisson's ratio ``nu_bond`` (the thesis: the plate's)."""
    a, b = PLATES[case.plate]
    ea, eb = int(round(a / ELEMENT)), int(round(b / ELEMENT))
    s = plate_grid(a, b, ea, eb)
    rb, Eb = plate_bond_properties(E_PLATE, NU_PLATE, T, ELEMENT)
    sim = structure_simulation(s.positions, particle_radius=rb, damping=damping)
    add_beam_bonds(sim, *s.all_bonds(), E=Eb, nu=nu_bond, rb=rb, formulation=formulation)
    sim.fix(s.nodes["edges_x"], _EDGE_DOFS[case.x_edges]["x"])
    sim.fix(s.nodes["edges_y"], _EDGE_DOFS[case.y_edges]["y"])
    centre = int(s.nodes["centre"][0])
    if case.load == "point":
        sim.add_load(centre, force=(0.0, 0.0, -scale * POINT_LOAD))
    else:
        sim.add_load(s.nodes["interior"],
                     force=(0.0, 0.0, -scale * UNIFORM_LOAD * ELEMENT**2))
    return sim, centre


#: Tolerance of the linear grid (nu_b = 0.3, the thesis' grid) against Kirchhoff theory.
#: Measured +3.8 % to +10.3 % over :data:`CASES` (the grid is always the more flexible: its
#: twisting rigidity is D/(1 + nu_b) instead of D); 11 % is the worst plus 0.7 points.
#: The thesis: "most of the results are below a 10% error". The dynamic rows (co-rotational,
#: the full load, the geometry followed) use it too: measured -4.9 % to +5.8 %, the edges'
#: in-plane restraint stiffening the plates by up to 14 points (1.5 x 1, simply supported,
#: uniform load: +9.0 % linear, -4.9 % dynamic).
GRID_TOL = 0.11
#: Tolerance with nu_b = 0 (twisting rigidity D, no Poisson coupling). Four clamped edges:
#: measured +0.10 % to +0.29 %, so 0.5 % (a margin of 1.7); any simply supported edge
#: (where the missing Poisson coupling and the held corners count): -2.9 % to -0.2 %, so
#: 3.5 % (the worst plus 0.6 points).
GRID_NU0_TOL = {"clamped": 0.005, "other": 0.035}


def case_e2(cases=CASES, dynamic: bool = False, formulation: str = "corotational",
            nu_zero: bool = True) -> list[Row]:
    """Rows: each case's linear grid answer against Kirchhoff theory, with the thesis' bonds
    (nu_b = 0.3) and, with ``nu_zero``, with nu_b = 0; with ``dynamic`` also the damped run
    to rest at the full load (the geometry followed, as the thesis' DEM did)."""
    rows = []
    for case in cases:
        ref = theory(case)
        sim, c = build(case)
        static = -sim.solve_static().displacement[c, 2]
        rows.append(Row("E2", f"centre {case.name}", "static (linear)", ref, static,
                        GRID_TOL, reference_kind="Kirchhoff plate theory", unit="m",
                        note="grid floor: twisting rigidity D/(1+nu_b) instead of D"))
        if nu_zero:
            sim, c = build(case, nu_bond=0.0)
            clamped = case.x_edges == case.y_edges == "fixed"
            rows.append(Row("E2", f"centre {case.name}, nu_b 0", "static (linear)", ref,
                            -sim.solve_static().displacement[c, 2],
                            GRID_NU0_TOL["clamped" if clamped else "other"],
                            reference_kind="Kirchhoff plate theory", unit="m",
                            note="H = D: the twisting floor closes"))
        if dynamic:
            sim, c = build(case, formulation)
            settle(sim, 1e-8, max_steps=20_000_000)
            rows.append(Row("E2", f"centre {case.name}", f"dynamic {formulation}", ref,
                            -sim.displacements[c, 2], GRID_TOL,
                            reference_kind="Kirchhoff plate theory", unit="m",
                            note=f"linear grid {100 * (static / ref - 1):+.2f} %"))
    return rows


__all__ = ["CASES", "PLATES", "PlateCase", "build", "case_e2", "theory"]
