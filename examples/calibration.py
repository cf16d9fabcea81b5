"""Calibration to a target strength (thesis Chapter 6, verification case H).

    python examples/calibration.py                 # thesis relations, targets 10/55/100 MPa
    python examples/calibration.py --fit           # redo the thesis' sweeps on this specimen first
    python examples/calibration.py --targets 30 45

For each target f_c the Eurocode gives E_c and eps_c; E_b = c E_c and S_T from
f_c = a S_T^2 + b S_T (interpolated in E_b) are chosen, the cylinder is crushed,
and target against predicted is printed as Table 6.6 (thesis predictions beside) and
written to --out as calibration.csv and calibration.md (the table docs/lab.md quotes).
The relations belong to a packing: ``--fit`` derives them on the specimen used.
"""

import argparse
from pathlib import Path

from dem.lab import small_cylinder
from dem.lab.calibration import (
    THESIS_RELATIONS,
    calibrate,
    fit_relations,
    flat_rows,
    format_table_6_6,
    markdown_table,
)
from dem.lab.parametric import write_table
from dem.lab.reference import default_cache

if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--targets", type=float, nargs="+", default=[10, 55, 100], help="MPa")
    ap.add_argument("--fit", action="store_true", help="fit the relations on this specimen")
    ap.add_argument("--processes", type=int, default=2)
    ap.add_argument("--out", default="runs/calibration")
    a = ap.parse_args()
    specimen = small_cylinder(cache=default_cache(), verbose=True)
    rel = THESIS_RELATIONS
    if a.fit:
        rel, sweep = fit_relations(specimen, processes=a.processes)
        write_table(sweep, Path(a.out) / "calibration_sweeps.csv")
        print(f"fitted: E_b = {rel.eb_per_ec:.3f} E_c(0.4); " + "; ".join(
            f"E_b {e / 1e9:g} GPa: f_c = {c[0]:.5f} S_T^2 + {c[1]:.4f} S_T"
            for e, c in rel.strength_curves.items()))
    rows = calibrate(specimen, [t * 1e6 for t in a.targets], relations=rel,
                     processes=a.processes)
    print(format_table_6_6(rows))
    flat = flat_rows(rows)
    print(f"table: {write_table(flat, Path(a.out) / 'calibration.csv')}")
    md = Path(a.out) / "calibration.md"
    md.write_text("\n".join(markdown_table(flat)) + "\n")
    print(f"markdown: {md}")
