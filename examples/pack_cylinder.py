"""Pack a concrete cylinder by collective rearrangement and report it (thesis Section 4.3).

    python examples/pack_cylinder.py              # 50 mm x 100 mm, about 2,400 spheres
    python examples/pack_cylinder.py --thesis     # 100 mm x 200 mm, about 20,000 spheres

Radii are uniform in 1.28-3.02 mm, target overlap 2 % of the radius. Prints the
packing report, the bonds per particle at eta 1.1 and 1.2 beside the thesis'
8.23 and 9.58, and writes the specimen (npz) and PNG histograms of the size
distribution and of the contact orientations in the three planes (Figure 4.11).
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from dem.bonding import bond_pairs, bonds_per_particle  # noqa: E402
from dem.packing import CollectiveRearrangement, CylinderMould, load  # noqa: E402
from dem.packing.statistics import (  # noqa: E402
    contact_normals,
    orientation_histograms,
    size_distribution,
)

THESIS = {1.1: 8.23, 1.2: 9.58}


def plots(packing, out: Path, eta: float = 1.2) -> list[Path]:
    """Size distribution (histogram and cumulative) and bond-orientation roses."""
    edges, counts, cum = size_distribution(packing.radii, bins=20)
    fig, ax = plt.subplots(figsize=(6, 4))
    ax.bar(1e3 * edges[:-1], counts, width=1e3 * np.diff(edges), align="edge", alpha=0.6,
           label="count")
    ax.set_xlabel("particle radius (mm)")
    ax.set_ylabel("number of particles")
    ax2 = ax.twinx()
    ax2.plot(1e3 * edges[1:], 100 * cum, "k-", label="cumulative")
    ax2.set_ylabel("cumulative frequency (%)")
    ax.set_title(f"Size distribution, {packing.n} particles")
    fig.tight_layout()
    size_png = out / "size_distribution.png"
    fig.savefig(size_png, dpi=120)
    plt.close(fig)

    i, j = bond_pairs(packing.positions, packing.radii, eta)
    hist = orientation_histograms(contact_normals(packing.positions, i, j), bins=36)
    fig, axes = plt.subplots(1, 3, subplot_kw={"projection": "polar"}, figsize=(12, 4))
    for ax, (plane, (e, c)) in zip(axes, hist.items()):
        th = np.radians(np.concatenate([e[:-1], e[:-1] + 180.0]))  # undirected: both halves
        ax.bar(th, np.concatenate([c, c]), width=np.radians(np.diff(e)[0]), alpha=0.7)
        ax.set_title(f"{plane} plane")
        ax.set_yticklabels([])
    fig.suptitle(f"Bond orientations at eta = {eta:g} ({i.size} bonds)")
    fig.tight_layout()
    rose_png = out / "orientation.png"
    fig.savefig(rose_png, dpi=120)
    plt.close(fig)
    return [size_png, rose_png]


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--thesis", action="store_true", help="100 mm x 200 mm (thesis size)")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--out", type=Path, default=Path("out/pack_cylinder"))
    ap.add_argument("--reuse", action="store_true", help="load the specimen if already made")
    args = ap.parse_args(argv)

    d, h = (0.1, 0.2) if args.thesis else (0.05, 0.1)
    args.out.mkdir(parents=True, exist_ok=True)
    path = args.out / f"cylinder_{1e3 * d:.0f}x{1e3 * h:.0f}_seed{args.seed}.npz"
    if args.reuse and path.exists():
        packing = load(path)
        print(f"loaded {path}")
    else:
        packer = CollectiveRearrangement(r_min=1.28e-3, r_max=3.02e-3, target_overlap=0.02)
        t0 = time.perf_counter()
        packing = packer.pack(CylinderMould(d, h), seed=args.seed)
        print(f"packed {packing.n} particles in {time.perf_counter() - t0:.1f} s")
        packing.save(path)
        print(f"saved {path}")
    print(packing.mould.describe())
    print(packing.report.summary())
    print("\nbonds per particle   this packing   thesis (100 x 200 mm)")
    for eta, ref in THESIS.items():
        i, j = bond_pairs(packing.positions, packing.radii, eta)
        z = bonds_per_particle(i, j, packing.n).mean()
        print(f"  eta = {eta:<4g}          {z:6.2f}          {ref:6.2f}   ({i.size} bonds)")
    for png in plots(packing, args.out):
        print(f"wrote {png}")


if __name__ == "__main__":
    main()
