"""Compression of a bonded concrete cube (thesis Section 7.2.1), beside the cylinder.

    python examples/cube_compression.py [--size 0.05] [--out DIR]

A cube (default 50 mm) packed with the thesis' radii (1.28-3.02 mm), case G bonds,
crushed between two plates. Prints the bulk properties; EN 206 puts the cube
strength about 1.2-1.25 times the cylinder's for normal concretes (plate friction
confines a squat specimen more). Writes the curve, broken bonds and crack pattern.
"""

import argparse
from pathlib import Path

from dem.lab import BondedMaterial, CompressionTest, StopCriteria
from dem.lab.reference import default_cache
from dem.lab.specimens import R_MAX, R_MIN, thin_box

if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="runs/cube")
    ap.add_argument("--size", type=float, default=0.05, help="edge (m)")
    a = ap.parse_args()
    cube = thin_box((a.size, a.size, a.size), r_min=R_MIN, r_max=R_MAX, cache=default_cache(),
                    verbose=True)
    test = CompressionTest(cube, BondedMaterial.reference(dt=2e-7))
    print("\n".join(test.describe()))
    res = test.run(StopCriteria(post_peak=0.6, max_strain=0.006), progress=print)
    print(res.summary())
    for k, v in res.bulk.table_row().items():
        print(f"{k:<26}{v:10.4g}")
    paths = res.save(Path(a.out), prefix="cube", title=f"Cube {1e3 * a.size:.0f} mm")
    print(f"crack pattern: {paths['damage_slice']}")
