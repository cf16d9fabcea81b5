"""Packing benchmark: collective rearrangement of cylinders of aspect ratio 2 with the
thesis' radii (uniform in 1.28-3.02 mm, as ``dem compress`` packs them), the packer now
against the one before the neighbour rows (:mod:`benchmarks.baseline_packer`), side by
side in one run, each pack in a fresh process with the thread count it names (its
peak memory is that process's; a small pack first compiles or loads the kernels, so
compiling is not timed).

``timing`` rows: wall and CPU seconds, particles per wall second, iterations, stages
and list builds, per diameter (50, 100 and 200 mm), packer and thread count.
``statistics`` rows: the same packings' statistics, and further seeds of the 50 mm
cylinder: particle count, porosity, mean radius, the Kolmogorov-Smirnov p-value against
the imposed uniform distribution, bonds per particle at a contact radius multiplier of
1.2 and the fabric's eigenvalue spread (anisotropy) of that network.
"""

from __future__ import annotations

import json
import os
import subprocess
from pathlib import Path

from benchmarks.child import child_json

HERE = Path(__file__).parent

_CHILD = """
import json, sys, time
import numpy as np
from scipy.stats import kstest
from benchmarks.memory import peak_mib
from benchmarks.baseline_packer import BaselineCollectiveRearrangement
from dem.packing import BoxMould, CollectiveRearrangement, CylinderMould
which, diameter, seed = sys.argv[1], float(sys.argv[2]), int(sys.argv[3])
cls = CollectiveRearrangement if which == "now" else BaselineCollectiveRearrangement
cls(1.28e-3, 3.02e-3).pack(BoxMould.from_size(0.02), seed=1)  # compile or load kernels
t, c = time.perf_counter(), time.process_time()
p = cls(1.28e-3, 3.02e-3).pack(CylinderMould(diameter, 2 * diameter), seed=seed)
wall, cpu = time.perf_counter() - t, time.process_time() - c
rep, r = p.report, p.radii
print(json.dumps({"particles": p.n, "wall_s": wall, "cpu_s": cpu,
  "pack_s": rep.packer["time_s"], "iterations": rep.packer["iterations"],
  "stages": rep.packer["stages"], "list_builds": rep.packer.get("list_builds"),
  "porosity": rep.porosity, "r_mean_mm": 1e3 * float(r.mean()),
  "ks_p": float(kstest(r, "uniform", args=(1.28e-3, 3.02e-3 - 1.28e-3)).pvalue),
  "bonds_per_particle_eta_1.2": rep.coordination_eta[1.2],
  "anisotropy_eta_1.2": rep.anisotropy, "peak_rss_MiB": peak_mib()}))
"""


def _pack(which: str, diameter: float, seed: int, threads: int, timeout: float) -> dict:
    """One pack in a fresh process; its JSON line, or why there is none."""
    head = {"packer": which, "diameter_mm": round(1e3 * diameter), "seed": seed,
            "threads": threads}
    try:
        r = child_json(_CHILD, (which, diameter, seed), env={"NUMBA_NUM_THREADS": str(threads)},
                       timeout=timeout)
    except subprocess.TimeoutExpired:
        return {**head, "skipped": f"over {timeout:.0f} s"}
    except RuntimeError as exc:
        return {**head, "skipped": str(exc)[-600:]}
    r["particles_per_s"] = r["particles"] / r["wall_s"]
    print("packing", json.dumps({**head, **r}), flush=True)  # progress, row by row
    return {**head, **r}


def bench_packing(quick: bool) -> dict:
    """Times the packer now (one and two threads; at 200 mm two only) and before (one
    thread: it has no parallel kernel; not at 200 mm, where it takes a quarter of an
    hour, unless ``DEM_BENCH_BASELINE_200=1``) on the 50, 100 and 200 mm cylinders,
    then compares their statistics on seeds 1-4 of the 50 mm cylinder."""
    diameters = (0.05, 0.1) if quick else (0.05, 0.1, 0.2)
    timing, stats = [], []
    for d in diameters:
        if d < 0.15 or os.environ.get("DEM_BENCH_BASELINE_200") == "1":
            timing.append(_pack("before", d, 1, 1, 3600))
        for threads in (1, 2) if d < 0.15 else (2,):
            timing.append(_pack("now", d, 1, threads, 3600))
        if d == 0.05:  # further seeds of the small cylinder before the long packs
            for seed in (2, 3) if quick else (2, 3, 4):
                for which in ("before", "now"):
                    stats.append(_pack(which, 0.05, seed, 1, 600))
    # one pack per diameter and packer: the one-thread one (two threads at 200 mm)
    stats = [r for r in timing if r.get("threads") == 1 or r["diameter_mm"] >= 150] + stats
    keys = ("packer", "diameter_mm", "seed", "particles", "porosity", "r_mean_mm", "ks_p",
            "bonds_per_particle_eta_1.2", "anisotropy_eta_1.2")
    cols = ("packer", "diameter_mm", "seed", "threads", "particles", "wall_s", "cpu_s",
            "particles_per_s", "iterations", "stages", "list_builds", "peak_rss_MiB",
            "skipped")
    return {"rows": [{k: r[k] for k in cols if k in r} for r in timing],
            "statistics": [{k: r[k] for k in keys if k in r} for r in stats
                           if "skipped" not in r]}


def profile(which: str, diameter: float, seed: int = 1) -> dict:
    """Seconds and calls of each part of one pack (``which`` is ``now`` or ``before``):
    the packer's kernels and the wall query wrapped in clocks, in this process."""
    import time
    from collections import defaultdict

    import numpy as np

    import benchmarks.baseline_packer as before
    import dem.packing.collective_rearrangement as now_mod
    import dem.packing.moulds as moulds
    import dem.packing.rearrangement_kernels as rk
    from dem.packing import CylinderMould

    seconds: dict = defaultdict(float)
    calls: dict = defaultdict(int)

    def clocked(f, label):
        def g(*a, **k):
            t = time.perf_counter()
            r = f(*a, **k)
            seconds[label] += time.perf_counter() - t
            calls[label] += 1
            return r
        return g

    moulds.CylinderMould.near_wall_distance = clocked(moulds.CylinderMould.near_wall_distance,
                                                      "wall query")
    if which == "now":
        rk._VARIANTS = {k: tuple(clocked(f, k) for f in v) for k, v in rk._VARIANTS.items()}
        rk.rows_halved = clocked(rk.rows_halved, "rows")
        packer = now_mod.CollectiveRearrangement(1.28e-3, 3.02e-3)
    else:
        for name in ("_relax", "_move", "_removal", "pair_list"):
            setattr(before, name, clocked(getattr(before, name), name.strip("_")))
        packer = before.BaselineCollectiveRearrangement(1.28e-3, 3.02e-3)
    t = time.perf_counter()
    pos, radius, info = packer._pack(CylinderMould(diameter, 2 * diameter),
                                     np.random.default_rng(seed))
    total = time.perf_counter() - t
    return {"packer": which, "diameter_mm": round(1e3 * diameter), "particles": radius.size,
            "total_s": total, **{k: info[k] for k in ("iterations", "stage_iterations",
                                                     "removal_rounds")},
            "parts": {k: {"s": round(seconds[k], 3), "calls": calls[k],
                          "ms_per_call": round(1e3 * seconds[k] / calls[k], 4)}
                      for k in seconds}}


_TREE_CHILD = """
import hashlib, json, sys, time
from dem.packing import BoxMould, CollectiveRearrangement, CylinderMould
import dem
CollectiveRearrangement(1.28e-3, 3.02e-3).pack(BoxMould.from_size(0.02), seed=1)  # compile
d, seed = float(sys.argv[1]), int(sys.argv[2])
t, c = time.perf_counter(), time.process_time()
p = CollectiveRearrangement(1.28e-3, 3.02e-3).pack(CylinderMould(d, 2 * d), seed=seed)
wall, cpu = time.perf_counter() - t, time.process_time() - c
digest = hashlib.sha1(p.positions.tobytes() + p.radii.tobytes()).hexdigest()[:16]
print(json.dumps({"package": dem.__file__, "particles": p.n, "wall_s": wall, "cpu_s": cpu,
                  "iterations": p.report.packer["iterations"],
                  "list_builds": p.report.packer["list_builds"], "digest": digest}))
"""


def compare_trees(old: str, diameter: float, seed: int = 1, threads: int = 2,
                  rounds: int = 2) -> dict:
    """The same pack by the packer of source tree ``old`` and of this one, each in fresh
    processes (``PYTHONPATH`` set to its tree), alternated over ``rounds``, best wall and
    CPU seconds of each, and a digest of the packing (equal digests: the same packing
    bit for bit)."""
    trees = {"old": old, "now": None}
    best: dict = {}
    for _ in range(rounds):
        for name, tree in trees.items():
            r = child_json(_TREE_CHILD, (diameter, seed), tree=tree,
                           env={"NUMBA_NUM_THREADS": str(threads)})
            print(name, json.dumps(r), flush=True)
            b = best.setdefault(name, r)
            for k in ("wall_s", "cpu_s"):
                b[k] = min(b[k], r[k])
    return {"diameter_mm": round(1e3 * diameter), "seed": seed, "threads": threads,
            "rounds": rounds, "load": list(os.getloadavg()), **best,
            "wall_ratio_old_over_now": best["old"]["wall_s"] / best["now"]["wall_s"],
            "same_packing": best["old"]["digest"] == best["now"]["digest"]}


def main(argv=None) -> int:
    import argparse

    ap = argparse.ArgumentParser(description="one pack part by part, or two trees' packs")
    ap.add_argument("which", help="now, before (one pack, part by part) or compare")
    ap.add_argument("args", nargs="+", help="DIAMETER_M, or OLD_TREE DIAMETER_M for compare")
    ap.add_argument("--rounds", type=int, default=2)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--seed", type=int, default=1)
    a = ap.parse_args(argv)
    if a.which == "compare":
        out = compare_trees(a.args[0], float(a.args[1]), a.seed, a.threads, a.rounds)
    else:
        out = profile(a.which, float(a.args[0]), a.seed)
    print(json.dumps(out, indent=1))
    return 0


if __name__ == "__main__":
    # python -m benchmarks.packing now|before DIAMETER_M: one pack, part by part
    # python -m benchmarks.packing compare OLD_TREE DIAMETER_M [--threads 2 --seed 1]
    raise SystemExit(main())
