"""Parameter sweeps on the local process pool against a local Dask cluster, same cases.

The cases are compression tests of the 50 x 100 mm specimen (seed 1, packed once and
cached beforehand, so no worker packs), each stopped after a fixed number of steps and
given its own bond-strength seed, so the runs differ but cost the same. Both engines get
two workers of one numba thread each (`dem.sweep.run_sweep` with ``processes=2``, and a
``distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True)``); each
engine starts cold (fresh worker processes that load the cached kernels), and the time
includes starting and stopping the workers. Reported: wall time of the sweep, the sum
of the runs' own wall times, the engine's overhead (wall time less the ideal
``sum / workers``), and the results of the two engines compared (they must agree to the
last bit: same cases, same code).

    python -m benchmarks.sweep_engines                  # 6 cases of 20,000 steps
    python -m benchmarks.sweep_engines --cases 4 --steps 5000
"""

from __future__ import annotations

import argparse
import json
import os
import time


def crush(seed: int, steps: int) -> dict:
    """A compression test of the cached 50 x 100 mm specimen for ``steps`` steps."""
    from dem.lab.compression import CompressionTest
    from dem.lab.parameters import BondedMaterial
    from dem.lab.reference import default_cache
    from dem.lab.specimens import small_cylinder
    from dem.lab.stopping import StopCriteria

    spec = small_cylinder(seed=1, cache=default_cache())
    test = CompressionTest(spec, BondedMaterial.reference(seed=seed))
    res = test.run(StopCriteria(post_peak=None, max_steps=steps))
    return {"stress_MPa": float(res.stress[-1] / 1e6), "run_s": res.info["wall_s"]}


def _summary(rows: list[dict], wall: float, workers: int) -> dict:
    runs = sum(r["wall_s"] for r in rows)
    return {"wall_s": wall, "runs_sum_s": runs, "ideal_s": runs / workers,
            "overhead_s": wall - runs / workers, "failed": sum(r["status"] != "ok" for r in rows)}


def compare(cases: int, steps: int, workers: int = 2) -> dict:
    """Wall time and overhead of the same sweep on both engines, and whether they agree."""
    from distributed import Client, LocalCluster

    from dem.lab.reference import default_cache
    from dem.lab.specimens import small_cylinder
    from dem.sweep import run_sweep

    small_cylinder(seed=1, cache=default_cache())  # packed (or found) before any timing
    load_before = list(os.getloadavg())
    todo = [{"seed": s, "steps": steps} for s in range(1, cases + 1)]
    t = time.perf_counter()
    pool = run_sweep(crush, todo, processes=workers)
    pool_wall = time.perf_counter() - t
    t = time.perf_counter()
    with LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                      dashboard_address=None) as cluster, Client(cluster) as client:
        dask = run_sweep(crush, todo, scheduler=client)
    dask_wall = time.perf_counter() - t
    same = all(a["stress_MPa"] == b["stress_MPa"] for a, b in zip(pool, dask))
    return {"cases": cases, "steps": steps, "workers": workers, "cores": os.cpu_count(),
            "load_before": load_before, "load_after": list(os.getloadavg()),
            "process_pool": _summary(pool, pool_wall, workers),
            "dask_local_cluster": _summary(dask, dask_wall, workers),
            "dask_over_pool": dask_wall / pool_wall, "results_identical": same}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cases", type=int, default=6)
    ap.add_argument("--steps", type=int, default=20_000)
    a = ap.parse_args(argv)
    print(json.dumps(compare(a.cases, a.steps), indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
