"""Brazilian (splitting tensile) test of a bonded concrete disc (thesis Section 7.2.1).

    python examples/brazilian_test.py [--out DIR]

A 60 mm x 15 mm disc of 3 mm spheres (as in the thesis) with the case G bond
parameters, split between two steel plates. Prints P_max, f_ct = 2P/(pi D t) and
the broken bonds by mode; writes the load curve and the crack pattern (a damage
slice through the disc's face, where the split runs between the plates).
"""

import argparse
from pathlib import Path

from dem.io.plots import plot_damage_slice, plot_stress_strain
from dem.lab import BondedMaterial, StopCriteria
from dem.lab.brazilian import brazilian_test
from dem.lab.reference import default_cache
from dem.lab.specimens import thin_disc

if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="runs/brazilian")
    ap.add_argument("--diameter", type=float, default=0.06, help="m")
    ap.add_argument("--thickness", type=float, default=0.015, help="m")
    a = ap.parse_args()
    out = Path(a.out)
    disc = thin_disc(a.diameter, a.thickness, 1.5e-3, cache=default_cache(), verbose=True)
    mat = BondedMaterial.reference(dt=2e-7)
    b = brazilian_test(disc, mat, stop=StopCriteria(post_peak=0.5, max_strain=0.012),
                       progress=print)
    res = b.result
    print(f"{'P_max (kN)':<24}{b.P_max / 1e3:10.3f}")
    print(f"{'f_ct (MPa)':<24}{b.f_ct / 1e6:10.3f}")
    for m, n in res.info["broken_by_mode"].items():
        print(f"{'broken, ' + m:<24}{n:10d}")
    print(b.summary())
    out.mkdir(parents=True, exist_ok=True)
    res.save(out, prefix="brazilian", title="Brazilian test (stress = 2P / (pi D t))")
    plot_stress_strain(res.strain, res.stress, out / "brazilian_load.png", fc=None,
                       title="Brazilian test: 2P/(pi D t) against diametral strain")
    plot_damage_slice(res.positions, res.radii, res.damage, out / "brazilian_cracks.png",
                      normal="y", thickness=a.thickness,
                      title="Brazilian test: damage 1 - B/B0 over the disc face")
    print(f"crack pattern: {out / 'brazilian_cracks.png'}")
