"""A parametric study (thesis Chapter 5): one parameter swept, the rest at case G.

    python examples/parametric_study.py                        # lambda, beside the thesis
    python examples/parametric_study.py --param E_b --values 20e9 35e9 50e9
    python examples/parametric_study.py --processes 2 --out DIR

Runs the 50 x 100 mm specimen for each value in a local process pool (a failed run
is reported as a row, the rest kept), prints one table of bulk properties and
writes it as CSV, with f_c and E_c(0.4) plotted against the parameter.
"""

import argparse
from pathlib import Path

import numpy as np

from dem.io.figures import pyplot, save_figure
from dem.lab import BondedMaterial, StopCriteria, small_cylinder
from dem.lab.parametric import format_table, parametric_study
from dem.lab.reference import default_cache

#: thesis Chapter 5, lambda sweep (f_c MPa, E_c GPa)
THESIS_LAMBDA = {0.25: (1.3, 1.2), 0.5: (5.6, 5.9), 0.75: (15.0, 14.9), 1.0: (30.5, 28.5),
                 1.2: (49.6, 42.4)}

if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--param", default="lam")
    ap.add_argument("--values", type=float, nargs="+", default=sorted(THESIS_LAMBDA))
    ap.add_argument("--processes", type=int, default=2)
    ap.add_argument("--out", default="runs/parametric")
    a = ap.parse_args()
    out = Path(a.out)
    specimen = small_cylinder(cache=default_cache(), verbose=True)
    base = BondedMaterial.reference(dt=2e-7)
    rows = parametric_study(specimen, base, {a.param: a.values}, processes=a.processes,
                            stop=StopCriteria(post_peak=0.7, max_strain=0.005), out=out)
    if a.param == "lam":
        for r in rows:
            th = THESIS_LAMBDA.get(r["lam"])
            if th:
                r["thesis f_c"], r["thesis E_c"] = th
    cols = [a.param, "f_c (MPa)", "E_c(0.4) (GPa)", "eps_c", "nu(0.4)", "broken at f_c (%)"]
    cols += ["thesis f_c", "thesis E_c"] if a.param == "lam" else []
    cols += ["status"]
    print(format_table(rows, cols))
    good = [r for r in rows if r["status"] == "ok"]
    if good:
        plt = pyplot()
        fig, ax = plt.subplots(figsize=(6.0, 4.0))
        x = np.array([r[a.param] for r in good])
        ax.plot(x, [r["f_c (MPa)"] for r in good], "o-", label="f_c (MPa)")
        ax.plot(x, [r["E_c(0.4) (GPa)"] for r in good], "s-", label="E_c(0.4) (GPa)")
        if a.param == "lam":
            tx = np.array(sorted(THESIS_LAMBDA))
            ax.plot(tx, [THESIS_LAMBDA[v][0] for v in tx], "o:", color="C0", alpha=0.5,
                    label="thesis f_c")
            ax.plot(tx, [THESIS_LAMBDA[v][1] for v in tx], "s:", color="C1", alpha=0.5,
                    label="thesis E_c")
        ax.set_xlabel(a.param)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
        print(f"plot: {save_figure(fig, out / f'parametric_{a.param}.png')}")
