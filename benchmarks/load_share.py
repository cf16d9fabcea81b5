"""What share of the axial load the bonds and the non-bonded contacts carry, through the
loading.

``python -m benchmarks.load_share [--size thesis] [--changes mu_pp=0.1]`` runs one
compression test of the studies (packing 1, strength seed 0; the specimen from the
studies' cache) and, every sample, sums the axial force that crosses each of nine
horizontal planes through the middle half of the specimen (from 1/4 to 3/4 of its height):
for every pair with one particle below a plane and one above it, the axial component of
the force on the upper particle. The sum over a plane is the load the plane carries (the
plates' reaction, less the specimen's inertia); each pair is either an intact bond or a
touching particle pair, whose force is split further into its normal part and its
tangential (friction) part, and into pairs a bond joined once and pairs never bonded.
Prints one JSON line: each part's share of the load at 0.4 f_c on the rising branch and
at the peak (mean over the planes), the number of contacts there, and f_c.

``--apart`` measures what the contacts of broken pairs are worth to f_c: every bonded
pair gets a reference overlap of 1 m (:meth:`dem.Simulation.set_reference_overlaps`), so
once its bond breaks the pair never touches again (not a physical model: its particles
pass through each other).
"""

from __future__ import annotations

import argparse
import json

import numpy as np

#: the planes' heights, as fractions of the specimen's height
PLANES = np.linspace(0.25, 0.75, 9)


def _crossing(z: np.ndarray, a: np.ndarray, b: np.ndarray, planes: np.ndarray
              ) -> tuple[np.ndarray, np.ndarray]:
    """(n_planes, n_pairs) mask of the pairs ``a``-``b`` that cross each plane, and +1
    where ``b`` is the upper particle, -1 where ``a`` is."""
    za, zb = z[a], z[b]
    lo, hi = np.minimum(za, zb), np.maximum(za, zb)
    cross = (lo[None, :] < planes[:, None]) & (hi[None, :] >= planes[:, None])
    return cross, np.where(zb >= za, 1.0, -1.0)


def parse_changes(items: list[str]) -> dict[str, float]:
    """``["mu_pp=0.1", ...]`` -> ``{"mu_pp": 0.1, ...}`` (SI values)."""
    out = {}
    for it in items:
        key, _, val = it.partition("=")
        if not key or not val:
            raise SystemExit(f"--changes {it!r}: expected NAME=VALUE")
        out[key.strip()] = float(val)
    return out


def main(argv=None) -> int:
    from benchmarks.study_probe import nearest, once_bonded, rising_04_and_peak, study_test
    from dem.lab.studies import STOP

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--size", default="thesis", choices=("small", "thesis"))
    ap.add_argument("--seed", type=int, default=0, help="strength draw (default 0)")
    ap.add_argument("--changes", nargs="*", default=[],
                    help="material changes of the reference, NAME=VALUE in SI units")
    ap.add_argument("--cache", default=None, help="the studies' cache (default: theirs)")
    ap.add_argument("--apart", action="store_true",
                    help="broken pairs never touch again (what their contacts are worth)")
    a = ap.parse_args(argv)
    test = study_test(a.size, a.seed, parse_changes(a.changes), a.cache)
    st = test.sim.state
    law = test.bonds
    if a.apart:
        test.sim.set_reference_overlaps(law.i, law.j, 1.0)
    once_bonded_pair = once_bonded(test)
    z0 = st.pos[:, 2]
    planes = z0.min() + PLANES * (z0.max() - z0.min())
    samples: dict[int, dict[str, float]] = {}

    def share(sim) -> None:
        z = sim.state.pos[:, 2]
        live = law.intact_among()
        bi, bj = law.i[live], law.j[live]
        fb = law.end_loads()[live, 8]  # axial force the bond applies to B
        cross, up = _crossing(z, bi, bj, planes)
        # force on the upper particle: on B where B is above, on A (= -F_B) where A is
        bonds = (cross * (up * fb)[None, :]).sum(axis=1)
        ci, cj, _, fi = test.contacts.contacts()
        fi = np.asarray(fi, float).reshape(-1, 3)
        d = sim.state.pos[cj] - sim.state.pos[ci]
        nrm = d / np.maximum(np.linalg.norm(d, axis=1), 1e-30)[:, None]
        fn = np.sum(fi * nrm, axis=1)[:, None] * nrm  # normal part of the force on i
        ft = fi - fn
        was = once_bonded_pair(ci, cj)
        cross_c, up_c = _crossing(z, ci, cj, planes)
        # force on j is -f_i: on the upper particle, -f_i where j is above, f_i where i is
        sgn = -up_c
        parts = {"bonds": bonds,
                 "contacts_normal": (cross_c * (sgn * fn[:, 2])[None, :]).sum(axis=1),
                 "contacts_friction": (cross_c * (sgn * ft[:, 2])[None, :]).sum(axis=1),
                 "contacts_once_bonded": (cross_c * (sgn * fi[:, 2] * was)[None, :]).sum(1),
                 "contacts_never_bonded": (cross_c * (sgn * fi[:, 2] * ~was)[None, :]).sum(1)}
        total = parts["bonds"] + parts["contacts_normal"] + parts["contacts_friction"]
        row = {k: float(np.mean(v / np.where(total != 0, total, np.nan)))
               for k, v in parts.items()}
        row["load_kN"] = float(np.mean(total)) / 1e3
        row["n_contacts"] = int(ci.size)
        row["n_contacts_once_bonded"] = int(np.count_nonzero(was))
        samples[sim.step_count] = row

    test.sim.add_operation(share, test.sample_every)
    res = test.run(STOP)
    s = res.series
    at = rising_04_and_peak(s)
    out = {"size": a.size, "seed": a.seed, "changes": parse_changes(a.changes),
           "broken_pairs_apart": bool(a.apart),
           "f_c_MPa": round(res.bulk.f_c / 1e6, 3), "bonds": int(test.n_bonds0),
           "plate_load_kN_at_peak": round(float(s["stress"][at["at_peak"]]) * test.area
                                          / 1e3, 2)}
    for name, k in at.items():
        row = nearest(samples, s["step"][k])
        out[name] = {key: (round(v, 4) if isinstance(v, float) else v)
                     for key, v in row.items()}
        out[name]["broken"] = int(test.n_bonds0 - s["bonds_intact"][k])
    print(json.dumps(out))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
