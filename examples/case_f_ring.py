"""Case F (thesis Section 7.1.4, Table 7.5): pinched ring, linear and non-linear.

Prints the table and plots the diameter changes against the load: Roark (linear),
the elastica (geometrically exact), the static solver and both dynamic schemes.

    python examples/case_f_ring.py [--out DIR]
"""

import argparse
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from dem.verification import ring  # noqa: E402
from dem.verification.report import format_table  # noqa: E402

if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="out")
    out = Path(ap.parse_args().out)
    out.mkdir(parents=True, exist_ok=True)
    rows = ring.case_f()
    print(format_table(rows))
    W = np.array(ring.LOADS)
    fig, ax = plt.subplots(1, 2, figsize=(10, 4))
    for k, name in enumerate(("D_h", "D_v")):
        ax[k].plot(W, [ring.roark(w)[k] * 1e3 for w in W], "k--", label="Roark (linear)")
        ax[k].plot(W, [ring.elastica(w)[k] * 1e3 for w in W], "k-", label="elastica")
        for solver, mk in (("static (linear)", "s"), ("dynamic corotational", "o"),
                           ("dynamic incremental", "x")):
            v = [r.ours * 1e3 for r in rows if r.solver == solver
                 and r.quantity.startswith(name) and "0.001" not in r.quantity]
            ax[k].plot(W, v, mk, mfc="none", label=solver)
        ax[k].set(xlabel="W (N)", ylabel=f"{name} (mm)", title=name)
        ax[k].grid(alpha=0.3)
    ax[0].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out / "case_f_ring.png", dpi=120)
    print(f"wrote {out / 'case_f_ring.png'}")
