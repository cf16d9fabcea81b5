"""Case D (thesis Section 7.1.2, Figures 7.6-7.7): portal frame sway against beam stiffness.

Prints the table and plots the sway of joint B as the beam's flexural stiffness
rises from far below to far above the columns' (sway to bending), DEM against
an independent plane-frame solver, with the fixed-free and fixed-fixed limits.

    python examples/case_d_portal_frame.py [--out DIR]
"""

import argparse
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from dem.verification import portal  # noqa: E402
from dem.verification.report import format_table  # noqa: E402

if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="out")
    out = Path(ap.parse_args().out)
    out.mkdir(parents=True, exist_ok=True)
    print(format_table(portal.case_d()))
    ratios = np.logspace(-2, 4, 25)
    _, dem_static = portal.sway_curve(ratios)
    _, dem_dyn = portal.sway_curve(ratios[::4], dynamic=True)
    theory = portal.sway_theory(ratios)
    fixed_fixed = portal.rigid_beam_sway()
    fixed_free = fixed_fixed * (4 + 0.0054) / (1 + 0.0054)
    fig, axes = plt.subplots(1, 2, figsize=(11, 4))
    for ax, lim in zip(axes, ((1e-2, 1e4), (0, 20)), strict=True):
        ax.plot(ratios, theory * 1e3, "-", label="plane-frame solver")
        ax.plot(ratios, dem_static * 1e3, "o", mfc="none", label="DEM, static")
        ax.plot(ratios[::4], dem_dyn * 1e3, "x", ms=9, label="DEM, dynamic (co-rotational)")
        ax.axhline(fixed_fixed * 1e3, ls="--", c="k", lw=0.8, label="fixed-fixed columns")
        ax.axhline(fixed_free * 1e3, ls=":", c="k", lw=0.8, label="fixed-free columns")
        ax.set(xlabel="EI beam / EI column", ylabel="sway of B (mm)", xlim=lim)
        ax.grid(alpha=0.3)
    axes[0].set_xscale("log")
    axes[0].set_title("Figure 7.6: sway to bending")
    axes[1].set_title("Figure 7.7: ratio 0-20")
    axes[0].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out / "case_d_portal_frame.png", dpi=120)
    print(f"wrote {out / 'case_d_portal_frame.png'}")
