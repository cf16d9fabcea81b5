"""Which pairs carry the load-carrying contacts of thesis Table 5.2 at the peak.

``python -m benchmarks.contacts_at_peak [--size thesis] [--E-b 80]`` runs one compression
test of the studies (packing 1, strength seed 0; the specimen from the studies' cache)
and, every sample, splits the touching particle pairs into pairs a bond joined once
(broken since) and pairs never bonded. Prints one JSON line: the counts at the peak, the
broken bonds and f_c. The monitor's ``contacts`` column is the first count plus the
second.
"""

from __future__ import annotations

import argparse
import json

import numpy as np


def main(argv=None) -> int:
    from dem.lab import CompressionTest
    from dem.lab.studies import STOP, default_cache, make_run, run_specimen

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--size", default="thesis", choices=("small", "thesis"))
    ap.add_argument("--E-b", type=float, default=80.0, help="bond Young's modulus (GPa)")
    ap.add_argument("--cache", default=None, help="the studies' cache (default: theirs)")
    a = ap.parse_args(argv)
    run = make_run(a.size, 0, {"E_b": a.E_b * 1e9}, packing=1)
    test = CompressionTest(run_specimen(run, a.cache or default_cache()), run.material())
    n = test.sim.state.n
    bonded = np.sort(np.minimum(test.bonds.i, test.bonds.j) * n
                     + np.maximum(test.bonds.i, test.bonds.j))
    samples = {}

    def count(sim) -> None:
        i, j, _, _ = test.contacts.contacts()
        keys = np.minimum(i, j) * n + np.maximum(i, j)
        at = np.minimum(np.searchsorted(bonded, keys), max(bonded.size - 1, 0))
        once = bonded[at] == keys if bonded.size else np.zeros(keys.size, bool)
        samples[sim.step_count] = (int(np.count_nonzero(once)), int(np.count_nonzero(~once)))

    test.sim.add_operation(count, test.sample_every)
    res = test.run(STOP)
    s = res.series
    kp = int(np.argmax(s["stress"]))
    step = min(samples, key=lambda k: abs(k - int(s["step"][kp])))
    once, never = samples[step]
    print(json.dumps({"size": a.size, "E_b_GPa": a.E_b, "f_c_MPa": round(res.bulk.f_c / 1e6, 3),
                      "broken_at_peak": int(test.n_bonds0 - s["bonds_intact"][kp]),
                      "touching_at_peak": once + never, "bonded_once": once,
                      "never_bonded": never}))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
