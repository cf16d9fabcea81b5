"""Which pairs carry the load-carrying contacts of thesis Table 5.2 at the peak.

``python -m benchmarks.contacts_at_peak [--size thesis] [--E-b 80]`` runs one compression
test of the studies (packing 1, strength seed 0; the specimen from the studies' cache)
and, every sample, splits the touching particle pairs into pairs a bond joined once
(broken since) and pairs never bonded, and counts those that transmit more than 1 N (the
thesis' measure in Section 5.3.1: "approximately 200 non-bonded contacts of which only 50
transmit a load of over 1 N" at 0.4 f_c). Prints one JSON line: the counts at 0.4 f_c on
the rising branch and at the peak, the broken bonds and f_c. The monitor's ``contacts``
column is the first count plus the second.
"""

from __future__ import annotations

import argparse
import json

import numpy as np


def main(argv=None) -> int:
    from benchmarks.study_probe import nearest, once_bonded, rising_04_and_peak, study_test
    from dem.lab.studies import STOP

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--size", default="thesis", choices=("small", "thesis"))
    ap.add_argument("--E-b", type=float, default=80.0, help="bond Young's modulus (GPa)")
    ap.add_argument("--cache", default=None, help="the studies' cache (default: theirs)")
    a = ap.parse_args(argv)
    test = study_test(a.size, 0, {"E_b": a.E_b * 1e9}, a.cache)
    was = once_bonded(test)
    samples = {}

    def count(sim) -> None:
        i, j, _, force = test.contacts.contacts()
        once = was(i, j)
        loaded = np.linalg.norm(np.asarray(force, float).reshape(-1, 3), axis=1) > 1.0
        samples[sim.step_count] = (int(np.count_nonzero(once)), int(np.count_nonzero(~once)),
                                   int(np.count_nonzero(loaded)))

    test.sim.add_operation(count, test.sample_every)
    res = test.run(STOP)
    s = res.series
    out = {"size": a.size, "E_b_GPa": a.E_b, "f_c_MPa": round(res.bulk.f_c / 1e6, 3),
           "bonds": int(test.n_bonds0)}
    for name, k in rising_04_and_peak(s).items():
        once, never, loaded = nearest(samples, s["step"][k])
        out[name] = {"broken": int(test.n_bonds0 - s["bonds_intact"][k]),
                     "touching": once + never, "bonded_once": once, "never_bonded": never,
                     "over_1_N": loaded}
    print(json.dumps(out))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
