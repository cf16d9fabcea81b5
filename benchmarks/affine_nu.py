"""The bond network's affine (Voigt) elastic estimate against the measured nu(0.4) and
E_c(0.4) over the eta study: how much of the specimen's response the bonds give when every
particle follows the mean strain, and how much the particles' own relaxation (non-affine
motion) takes away as the bonds per particle fall.

``python -m benchmarks.affine_nu [--size small|thesis] [--cache DIR]`` reads packing 1 from
the studies' cache (``docs/studies/records`` holds the committed records but not the
specimens: ``dem studies --cache DIR`` packs them), bonds it at each eta of the study
(TBBM, lambda 1, the reference material), and prints one JSON line per eta: bonds per
particle, the affine Poisson's ratio and Young's modulus along the axis, and the measured
ones from the study's run records (plate travel and the middle-third gauge). The estimate
is :mod:`dem.lab.affine_estimate`'s, on the bonds of the study's own compression test
(:class:`dem.lab.CompressionTest` of the run's material), with the stiffnesses its TBBM
set up: ``k_ax = E A / L`` and ``k_1 = 12 E I / ((1 + phi) L^3)``.
"""

from __future__ import annotations

import argparse
import json

import numpy as np


def main(argv=None) -> int:
    from dem.lab import CompressionTest
    from dem.lab.affine_estimate import affine_stiffness, axial_moduli
    from dem.lab.studies import SIZES, cached_results, default_cache, make_run, run_specimen

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--size", default="small", choices=("small", "thesis"))
    ap.add_argument("--cache", default=None, help="the studies' cache (default: theirs)")
    ap.add_argument("--noise-seeds", type=int, default=None,
                    help="as the studies were run at this size (thesis: 2)")
    a = ap.parse_args(argv)
    cache = a.cache or default_cache()
    kw = {} if a.noise_seeds is None else {"noise_seeds": a.noise_seeds}
    res = cached_results(a.size, cache=cache, **kw)
    d, h = SIZES[a.size]
    volume = np.pi * d**2 / 4 * h
    study = next(s for s in res.plan.studies if s.id == "eta")
    spec = run_specimen(make_run(a.size, 0, {}), cache, pack=False)
    if spec is None:
        raise SystemExit(f"no specimen for packing 1 at {a.size} size in {cache}: "
                         f"run dem studies --cache {cache} first")
    for runs in res.plan.by_study["eta"]:
        run = runs[0]
        eta = float(dict(run.changes).get("eta", study.reference_value))
        bonds = CompressionTest(spec, run.material()).bonds  # the run's bonds, set up
        i, j, k = bonds.i, bonds.j, bonds.k
        E, nu = axial_moduli(affine_stiffness(spec.positions, i, j, k[:, 0], k[:, 2], volume))
        row = res.rows.get(run, {})
        got = {name: (None if row.get(key) is None else round(row[key], 4))
               for name, key in (("nu_plate", "nu(0.4)"), ("nu_gauge", "nu(0.4) gauge"),
                              ("E_plate_GPa", "E_c(0.4) (GPa)"),
                              ("E_gauge_GPa", "E_c(0.4) gauge (GPa)"))}
        print(json.dumps({"size": a.size, "eta": eta,
                          "bonds_per_particle": round(2 * i.size / spec.radii.size, 3),
                          "nu_affine": round(nu, 4), "E_affine_GPa": round(E / 1e9, 2),
                          **got}), flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
