"""Where the integrator's parallel loop starts to pay: ``python -m benchmarks.thresholds``.

Times one step of the leapfrog integrator (:mod:`dem.integrator`, damping on, every
particle spinning) in its serial and its parallel variant, alternated, over particle
counts from 128 to 8,192, on numba's present thread count; the best of five repeats of
``--reps`` calls each. :data:`dem.parallel.PARALLEL_INTEGRATION` is the count from which
the parallel variant runs. Prints one JSON line per count, with the machine's load.
"""

from __future__ import annotations

import argparse
import json
import os
import time

import numba as nb
import numpy as np

from dem.integrator import leapfrog_parallel, leapfrog_serial
from dem.parallel import PARALLEL_INTEGRATION

SIZES = (128, 256, 512, 1024, 2048, 2519, 4096, 8192)


def particles(n: int, seed: int = 0) -> tuple:
    """The integrator's arguments for ``n`` particles moving and spinning slowly (m, m/s,
    rad/s, N, N m; unit masses, 1 mm radii), with dt 2e-7 s and damping 0.2."""
    rng = np.random.default_rng(seed)
    quat = np.tile([1.0, 0.0, 0.0, 0.0], (n, 1))
    return (rng.random((n, 3)), rng.random((n, 3)) - 0.5, rng.random((n, 3)) - 0.5, quat,
            rng.random((n, 3)) - 0.5, rng.random((n, 3)) - 0.5, np.ones(n), np.ones(n),
            np.full(n, 1e-3), np.zeros((n, 6), bool), np.zeros((n, 6)), 2e-7, 0.2)


def best_us(fn, args: tuple, reps: int) -> float:
    """Best over five repeats of the mean time (us) of ``reps`` calls of ``fn(*args)``."""
    fn(*args)
    best = float("inf")
    for _ in range(5):
        t0 = time.perf_counter()
        for _ in range(reps):
            fn(*args)
        best = min(best, (time.perf_counter() - t0) / reps * 1e6)
    return best


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--reps", type=int, default=2000)
    args = ap.parse_args(argv)
    for n in SIZES:
        before = os.getloadavg()[0]
        a = particles(n)
        serial = best_us(leapfrog_serial, a, args.reps)
        parallel = best_us(leapfrog_parallel, a, args.reps)
        print(json.dumps({"particles": n, "threads": nb.get_num_threads(),
                          "serial_us": round(serial, 2), "parallel_us": round(parallel, 2),
                          "runs_parallel": n >= PARALLEL_INTEGRATION,
                          "load_before": round(before, 2),
                          "load_after": round(os.getloadavg()[0], 2)}), flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
