"""What the scripts that probe one compression run of the studies share: the run on the
studies' specimen, which touching pairs a bond joined once, and the samples at 0.4 f_c on
the rising branch and at the peak."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np


def study_test(size: str, seed: int, changes: dict, cache: str | None):
    """The studies' compression test of packing 1 and strength draw ``seed`` with the
    material ``changes`` (SI), on the specimen in ``cache`` (default: the studies')."""
    from dem.lab import CompressionTest
    from dem.lab.studies import default_cache, make_run, run_specimen

    run = make_run(size, seed, changes, packing=1)
    return CompressionTest(run_specimen(run, cache or default_cache()), run.material())


def once_bonded(test) -> Callable[[np.ndarray, np.ndarray], np.ndarray]:
    """A function of pair ends ``(i, j)`` that says which pairs a bond of ``test`` joined
    (its bonds as created: broken or not)."""
    n = test.sim.state.n
    keys0 = np.sort(np.minimum(test.bonds.i, test.bonds.j) * n
                    + np.maximum(test.bonds.i, test.bonds.j))

    def was(i: np.ndarray, j: np.ndarray) -> np.ndarray:
        keys = np.minimum(i, j) * n + np.maximum(i, j)
        if not keys0.size:
            return np.zeros(keys.size, bool)
        at = np.minimum(np.searchsorted(keys0, keys), keys0.size - 1)
        return keys0[at] == keys

    return was


def rising_04_and_peak(series: dict) -> dict[str, int]:
    """The samples at 0.4 f_c on the rising branch and at the peak:
    ``{"at_0.4_fc": k, "at_peak": k}``."""
    kp = int(np.argmax(series["stress"]))
    return {"at_0.4_fc": int(np.argmax(series["stress"][:kp + 1]
                                       >= 0.4 * series["stress"][kp])), "at_peak": kp}


def nearest(samples: dict[int, object], step: int):
    """The value of ``samples`` (step -> value) recorded nearest ``step``."""
    return samples[min(samples, key=lambda m: abs(m - int(step)))]
