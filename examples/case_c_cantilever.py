"""Case C (thesis Section 7.1.1, Table 7.1): cantilever with an end load.

Prints the table and writes the deflected shape of the 9-particle beam against
theory (thesis Figures 7.2-7.3) to ``out/case_c_cantilever.png``.

    python examples/case_c_cantilever.py [--out DIR]
"""

import argparse
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from dem.verification import beams  # noqa: E402
from dem.verification.common import section  # noqa: E402
from dem.verification.report import format_table  # noqa: E402

if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="out")
    out = Path(ap.parse_args().out)
    out.mkdir(parents=True, exist_ok=True)
    d, r = beams.case_c_theory()
    print(f"Theory: tip deflection {d * 1e3:.2f} mm, tip rotation {r:.6f} rad "
          f"({np.degrees(r):.4f} deg)")
    print(format_table(beams.case_c()))

    sim, tip = beams.cantilever(9)
    sim.run_until_static(1e-9)
    x = sim.state.pos0[:, 0]
    E, L, P = beams.STEEL["E"], beams.C_L, beams.C_P
    _, I, _ = section(beams.C_RB)
    xs = np.linspace(0, L, 200)
    w = P * xs**2 * (3 * L - xs) / (6 * E * I)  # bending part; shear adds P x f_s/(GA)
    A = np.pi * beams.C_RB**2
    G = E / 2.6
    w += P * xs * 10 / 9 / (G * A)
    slope = P * (2 * L * xs - xs**2) / (2 * E * I)
    fig, ax = plt.subplots(1, 2, figsize=(10, 4))
    ax[0].plot(xs, w * 1e3, label="Timoshenko theory")
    ax[0].plot(x, sim.displacements[:, 1] * 1e3, "o", label="DEM, 9 particles")
    ax[0].set(xlabel="x (m)", ylabel="deflection (mm)", title="Deflection")
    ax[1].plot(xs, slope, label="theory")
    ax[1].plot(x, sim.rotations[:, 2], "o", label="DEM, 9 particles")
    ax[1].set(xlabel="x (m)", ylabel="rotation (rad)", title="Slope")
    for a in ax:
        a.legend()
        a.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(out / "case_c_cantilever.png", dpi=120)
    print(f"wrote {out / 'case_c_cantilever.png'}")
