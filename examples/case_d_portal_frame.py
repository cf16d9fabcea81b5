"""Case D (thesis Section 7.1.2, Figures 7.6-7.7): portal frame sway against beam stiffness.

Prints the table and plots the sway of joint B as the beam's flexural stiffness
rises from far below to far above the columns' (sway to bending), DEM against
an independent plane-frame solver, with the fixed-free and fixed-fixed limits.

    python examples/case_d_portal_frame.py [--out DIR]
"""

import argparse
import time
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
    t0 = time.perf_counter()
    print("case D: the portal frame, static and dynamic (the first run compiles the "
          "kernels) ...", flush=True)
    print(format_table(portal.case_d()), flush=True)
    ratios = np.logspace(-2, 4, 25)
    print(f"sway against beam stiffness: {ratios.size} static solves ...", flush=True)
    _, dem_static = portal.sway_curve(ratios)
    print(f"  done at {time.perf_counter() - t0:.0f} s; {ratios[::4].size} dynamic runs "
          "to rest:", flush=True)
    dem_dyn = []
    for ratio in ratios[::4]:  # one at a time, to say how far it got
        dem_dyn.append(portal.sway_curve(np.array([ratio]), dynamic=True)[1][0])
        print(f"  EI_b/EI_c = {ratio:8.3g}: sway {1e3 * dem_dyn[-1]:.3f} mm "
              f"({time.perf_counter() - t0:.0f} s)", flush=True)
    dem_dyn = np.array(dem_dyn)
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
