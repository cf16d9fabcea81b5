"""Where the parallel loops start to pay: ``python -m benchmarks.thresholds``.

Times, in their serial and their parallel variant, one after the other, on numba's
present thread count, the best of five repeats of ``--reps`` calls each:

- one step of the leapfrog integrator (:mod:`dem.integrator`, damping on, every particle
  spinning) over particle counts from 128 to 8,192; it runs in parallel from
  :data:`dem.parallel.PARALLEL_INTEGRATION` particles;
- the Hertz-Mindlin particle-particle loop over a lattice of slightly overlapping
  spheres (each pair touching, with friction history), over 64 to 8,192 pairs in the
  loop; it runs in parallel from :data:`dem.parallel.PARALLEL_CONTACTS` pairs;
- its particle-wall loop over the lattice's bottom layer pressed into a box plate (a
  mesh of 12 triangles, as the compression test's plates), over 16 to 196 candidates; it
  runs in parallel from :data:`dem.parallel.PARALLEL_WALL_CONTACTS` candidates.

Prints one JSON line per count, with the machine's load.
"""

from __future__ import annotations

import argparse
import json
import os
import time

import numba as nb
import numpy as np

import dem
from dem.contacts import HertzMindlin
from dem.integrator import leapfrog_parallel, leapfrog_serial
from dem.parallel import PARALLEL_CONTACTS, PARALLEL_INTEGRATION, PARALLEL_WALL_CONTACTS
from dem.walls import MeshWall

SIZES = (128, 256, 512, 1024, 2048, 2519, 4096, 8192)
PAIRS = (64, 128, 256, 512, 1024, 2048, 4096, 8192)
WALL_CANDIDATES = (16, 32, 64, 128, 196)


def particles(n: int, seed: int = 0) -> tuple:
    """The integrator's arguments for ``n`` particles moving and spinning slowly (m, m/s,
    rad/s, N, N m; unit masses, 1 mm radii), with dt 2e-7 s and damping 0.2."""
    rng = np.random.default_rng(seed)
    quat = np.tile([1.0, 0.0, 0.0, 0.0], (n, 1))
    return (rng.random((n, 3)), rng.random((n, 3)) - 0.5, rng.random((n, 3)) - 0.5, quat,
            rng.random((n, 3)) - 0.5, rng.random((n, 3)) - 0.5, np.ones(n), np.ones(n),
            np.full(n, 1e-3), np.zeros((n, 6), bool), np.zeros((n, 6)), 2e-7, 0.2)


def touching_lattice(side: int = 14, r: float = 1e-3):
    """A simulation of ``side^3`` spheres of radius ``r`` (m) on a cubic lattice 0.1 %
    closer than touching, moving, with Hertz-Mindlin contacts, its bottom layer pressed
    0.1 % of ``r`` into a box plate, after two steps; and its contact engine, whose pairs
    all touch."""
    g = np.arange(side) * 2 * r * 0.999
    pos = np.stack(np.meshgrid(g, g, g, indexing="ij"), -1).reshape(-1, 3)
    rng = np.random.default_rng(1)
    st = dem.ParticleState(pos, radius=r, density=2500.0,
                           vel=1e-3 * rng.standard_normal(pos.shape))
    sim = dem.Simulation(st, dt=1e-8)
    span = 2 * r * side
    plate = MeshWall.box((2 * span, 2 * span, r), center=(span / 2, span / 2,
                                                                -0.999 * r - r / 2))
    law = HertzMindlin(E=30e9, nu=0.2, restitution=0.5, friction=0.5, walls=[plate])
    sim.add_contact_law(law)
    sim.run(2)
    return sim, law.engine()


def contact_loop(sim, eng, m: int, parallel: bool):
    """The pair loop over the first ``m`` listed pairs, and its arguments."""
    active = np.ascontiguousarray(np.arange(eng.ci.size)[:m])
    return (eng.loops["pp"][1 if parallel else 0],
            eng.pair_loop_args(sim.state, sim.dt, active))


def wall_loop(sim, eng, m: int, parallel: bool):
    """The wall loop over the first ``m`` wall candidates, and its arguments."""
    return eng.loops["pw"][1 if parallel else 0], eng.wall_loop_args(
        sim.state, sim.dt, np.ascontiguousarray(eng.wp[:m]), np.ascontiguousarray(eng.wk[:m]))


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
    sim, eng = touching_lattice()
    for m in PAIRS:
        before = os.getloadavg()[0]
        serial = best_us(*contact_loop(sim, eng, m, False), args.reps)
        parallel = best_us(*contact_loop(sim, eng, m, True), args.reps)
        print(json.dumps({"contact_pairs": m, "threads": nb.get_num_threads(),
                          "serial_us": round(serial, 2), "parallel_us": round(parallel, 2),
                          "runs_parallel": m >= PARALLEL_CONTACTS,
                          "load_before": round(before, 2),
                          "load_after": round(os.getloadavg()[0], 2)}), flush=True)
    touching = int(np.count_nonzero(eng.woverlap > 0))
    for m in WALL_CANDIDATES:
        before = os.getloadavg()[0]
        serial = best_us(*wall_loop(sim, eng, m, False), args.reps)
        parallel = best_us(*wall_loop(sim, eng, m, True), args.reps)
        print(json.dumps({"wall_candidates": m, "touching_in_all": touching,
                          "threads": nb.get_num_threads(), "serial_us": round(serial, 2),
                          "parallel_us": round(parallel, 2),
                          "runs_parallel": m >= PARALLEL_WALL_CONTACTS,
                          "load_before": round(before, 2),
                          "load_after": round(os.getloadavg()[0], 2)}), flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
