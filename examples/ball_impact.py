"""A steel ball striking a bonded concrete disc at 50-500 m/s (thesis Section 7.2.2).

    python examples/ball_impact.py [--speeds 50 100 150 500] [--out DIR]

A 60 mm x 15 mm disc of 3 mm spheres with the case G bonds; a 10 mm steel ball
fired along its axis at the centre of a face. Prints, per speed, the broken bonds
(more with speed), their modes, the fragments and the ball's speed after; writes a
crack pattern per speed (damage over the disc's mid-plane).
"""

import argparse
from pathlib import Path

from dem.io.plots import plot_damage_slice
from dem.lab import BondedMaterial
from dem.lab.impact import ball_impact
from dem.lab.parametric import format_table
from dem.lab.reference import default_cache
from dem.lab.specimens import thin_disc

if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="runs/impact")
    ap.add_argument("--speeds", type=float, nargs="+", default=[50, 100, 150, 500])
    a = ap.parse_args()
    out = Path(a.out)
    disc = thin_disc(0.06, 0.015, 1.5e-3, cache=default_cache(), verbose=True)
    rows = []
    for v in a.speeds:
        r = ball_impact(disc, v, BondedMaterial.reference())
        rows.append(r.row())
        mid = 0.5 * disc.mould.height
        plot_damage_slice(r.positions, r.radii, r.damage, out / f"impact_{v:g}ms.png",
                          normal="z", at=mid, thickness=0.005,
                          title=f"ball at {v:g} m/s: damage 1 - B/B0, disc mid-plane")
        print(f"{v:g} m/s: {rows[-1]['broken (%)']:.1f} % of bonds broken", flush=True)
    print(format_table(rows))
    print(f"crack patterns: {out}/impact_*.png")
