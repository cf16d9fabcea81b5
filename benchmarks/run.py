"""Benchmark suite: ``python -m benchmarks.run [--quick] [--only a,b]``.

Writes ``benchmarks/results.json``, ``benchmarks/results.md`` and ``accuracy.png`` (run
time against error). Every speed-up is the old and the new code timed side by side in this
process; each figure is the best of several repeats, with wall time and process CPU time
(on a shared machine the CPU time is the cost of the work, the wall time includes waiting
for a core; ``..._if_cores_idle`` is threads x bonds / CPU seconds, the throughput the
same work would give with every thread on its own idle core: a projection, not a
measurement). Sections:

kernel     bond-steps/s of the TBBM kernels (old vs new, 1 and 2 threads, particle order)
vector_width  the TBBM kernel with 512-bit against 256-bit vectors (one process each)
bond_laws  a bond law written outside the package (examples/user_parallel_bond.py) against
           the built-in TBBM and parallel bond: 9-particle cantilever (fused loop) and the
           50 x 100 mm compression scene at equal dt, per step
small      per-step cost of tiny structures: stage loop against the fused loop
contacts   contact-steps/s of Hertz-Mindlin on a packed bed (search included)
scaling    cost of a whole step against particle count (1,000 to 300,000)
skip       what not running a contact search saves on a bonded structure
accuracy   run time against error for the cantilever (dt factor, particles,
           formulation) and TBBM against the legacy EDEM bond
stability  time-step factor at which each reference scene goes unstable
energy     energy balance of damped and undamped runs
compress   the compression scene on the 50 x 100 mm specimen: ms per step, peak memory
reference  the reference cylinder crushed to a strain of 0.0025: wall time, peak memory
compress_accuracy  run time against error of the compression test (time step, formulation)
packing    collective rearrangement now against before: 50, 100, 200 mm cylinders, statistics
large      the 200 x 400 mm cylinder end to end (pack, bond, crush to 0.8 f_c after the
           peak) beside the thesis-size one: wall time, memory, bulk properties
case_g     case G's tables as ``dem compress --seeds 5``, ``--full --seeds 5`` and
           ``--bond-models tbbm,edem,parallel_bond`` write them (the tables README and
           docs/lab.md quote)
case_h     the calibration's table as ``python examples/calibration.py`` writes it
frp        the FRP single-shear example's tables (quick and default block, sensitivity)
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import subprocess
import sys
import time
from pathlib import Path

import numba
import numpy as np

import dem
from benchmarks.figures import write_figures
from benchmarks.large import bench_large
from benchmarks.packing import bench_packing
from benchmarks.quoted import bench_case_g, bench_case_h, bench_frp, bench_load_share
from benchmarks.scenes import RADIUS, bonded_specimen, fcc_cylinder
from dem.io.files import write_text_atomic

HERE = Path(__file__).parent


def load() -> list[float]:
    return [round(x, 2) for x in os.getloadavg()]


def best(fn, reps: int = 7) -> tuple[float, float]:
    """Best wall and best CPU seconds per call of ``fn()`` over ``reps`` measurements (one
    warm-up). A call shorter than 50 ms is repeated within a measurement until it lasts
    about that long: the process CPU clock does not yet hold the other threads' time at
    the end of a call of a few milliseconds, so single short calls undercount it."""
    t = time.perf_counter()
    fn()
    calls = max(1, int(0.05 / max(time.perf_counter() - t, 1e-6)))
    w, c = [], []
    for _ in range(reps):
        t, p = time.perf_counter(), time.process_time()
        for _ in range(calls):
            fn()
        w.append((time.perf_counter() - t) / calls)
        c.append((time.process_time() - p) / calls)
    return min(w), min(c)


def _alternated(fns: list, quick: bool, rounds: int = 4, reps: int = 7) -> dict:
    """Best wall and CPU seconds per call of each ``(name, fn)`` on one and two threads,
    ``{(name, threads): (wall, cpu)}``: the threads and the functions alternated over
    several rounds, best of each, because the speed of this shared machine drifts by tens
    of percent over minutes. ``fn`` picks its variant by ``numba.get_num_threads()``."""
    timing: dict = {}
    for _ in range(1 if quick else rounds):
        for threads in (1, 2):
            numba.set_num_threads(threads)
            for name, fn in fns:
                w, c = best(fn, 5 if quick else reps)
                old = timing.get((name, threads), (np.inf, np.inf))
                timing[(name, threads)] = (min(w, old[0]), min(c, old[1]))
    return timing


def _kernel_row(name: str, order: str, threads: int, nbonds: int, w: float, c: float) -> dict:
    return {"kernel": name, "order": order, "threads": threads, "bonds": nbonds,
            "ns_per_bond_wall": 1e9 * w / nbonds, "ns_per_bond_cpu": 1e9 * c / nbonds,
            "Mbond_steps_per_s_wall": nbonds / w / 1e6,
            "Mbond_steps_per_s_if_cores_idle": threads * nbonds / c / 1e6}


# ----------------------------------------------------------------------------- kernel
def bench_kernel(quick: bool) -> dict:
    from benchmarks.baseline_block_kernel import corot_parallel_v1, corot_serial_v1
    from benchmarks.baseline_kernels import (
        corot_parallel_v0,
        corot_serial_v0,
        incr_parallel_v0,
        incr_serial_v0,
    )
    from dem.contacts import tbbm_kernels as T

    rows = []
    n = 20000
    for order in ("lattice", "shuffled"):
        sim, law = bonded_specimen(n, order=order)
        st = sim.state
        redo = np.zeros(law.n_bonds, bool)  # the scalar block pass flags bonds in a mask
        args = (law.i, law.j, st.pos, st.quat, law.L0, law.k, law.geom, law.strength,
                law.tau_factor, law.qea, law.qeb, law.bowing, law.intact, law.mode,
                law.break_step, 0, law.floc, law.out)
        kernels = [("co-rotational, before", corot_serial_v0, corot_parallel_v0, ()),
                   ("co-rotational, scalar block pass", corot_serial_v1, corot_parallel_v1,
                    (redo, True)),
                   ("co-rotational, scalar block pass, no floc", corot_serial_v1,
                    corot_parallel_v1, (redo, False)),
                   ("co-rotational, now", T.corot_serial, T.corot_parallel,
                    (law._flag, law._nflag, True, law.live)),
                   ("co-rotational, now, no floc", T.corot_serial, T.corot_parallel,
                    (law._flag, law._nflag, False, law.live))]
        # the incremental formulation before and after its SIMD pass, on one specimen (both
        # carry its frames and loads on alike: the same arithmetic), alternated with the rest
        sim_i, law_i = bonded_specimen(n, order=order, formulation="incremental")
        law_i.compute(sim_i.state, 1e-8, 0, 0.0)  # past the fresh bonds' first step
        si = sim_i.state
        args_i = (law_i.i, law_i.j, si.pos, si.omega, 1e-8, law_i.L0, law_i.k, law_i.geom,
                  law_i.strength, law_i.tau_factor, law_i.qframe, law_i.fresh, law_i.intact,
                  law_i.mode, law_i.break_step, 1, law_i.floc, law_i.out)
        kernels += [("incremental, before", incr_serial_v0, incr_parallel_v0, ()),
                    ("incremental, now", T.incr_serial, T.incr_parallel, (law_i.live,))]
        assert law_i.n_bonds == law.n_bonds

        def variant(ser, par, extra, a):  # the parallel one on two threads
            return lambda: (par if numba.get_num_threads() > 1 else ser)(*a, *extra)

        fns = [(name, variant(ser, par, extra, args_i if name.startswith("incr") else args))
               for name, ser, par, extra in kernels]
        rows += [_kernel_row(name, order, threads, law.n_bonds, w, c)
                 for (name, threads), (w, c) in _alternated(fns, quick).items()]
        # what a step's bond stage does now (the loads added onto the particles, no rows)
        # against the rows of the kernel "now, no floc" plus the gather, alternated
        stage = sim.pipeline.stages[1]

        def gather(law=law, st=st, stage=stage):
            dem.gather.gather(stage.ptr, stage.ent, law.out, st.force, st.torque,
                              numba.get_num_threads() > 1)

        stages = [("bond stage: loads added directly (now)",
                   lambda law=law, st=st: law.accumulate(st, 1e-8, 0, 0.0)),
                  ("bond stage: rows + gather (CSR)",
                   lambda law=law, st=st: (law.compute(st, 1e-8, 0, 0.0), gather())),
                  ("gather (CSR) alone", gather)]
        rows += [_kernel_row(name, order, threads, law.n_bonds, w, c)
                 for (name, threads), (w, c) in _alternated(stages, quick).items()]
    numba.set_num_threads(numba.config.NUMBA_NUM_THREADS)
    return {"rows": rows}


# ----------------------------------------------------------------------------- contacts
def packed_bed(n: int):
    pos, _, _ = fcc_cylinder(n, jitter=0.02, seed=3)
    pos = pos * 0.995  # every neighbour pair overlaps a little
    st = dem.ParticleState(pos, radius=RADIUS, density=2500.0)
    sim = dem.Simulation(st, dt=2e-8)
    law = sim.add_contact_law(dem.contacts.HertzMindlin(E=30e9, nu=0.2, restitution=0.5,
                                                         friction=0.5))
    st.vel[:] = 1e-3 * np.random.default_rng(0).standard_normal(st.vel.shape)
    return sim, law


def bench_contacts(quick: bool) -> dict:
    rows = []
    for n in ((5000,) if quick else (5000, 20000)):
        sim, law = packed_bed(n)
        sim.run(5)
        for threads in (1, 2):
            numba.set_num_threads(threads)
            steps = 20
            eng = getattr(law, "_engine", None)
            r0 = getattr(eng, "n_rebuilds", 0)
            w, c = best(lambda sim=sim, steps=steps: sim.run(steps), 5)
            nc = law.n_contacts if isinstance(law.n_contacts, int) else law.n_contacts()
            rows.append({"particles": sim.state.n, "contacts": nc, "threads": threads,
                         "ms_per_step_wall": 1e3 * w / steps, "ms_per_step_cpu": 1e3 * c / steps,
                         "Mcontact_steps_per_s_wall": nc * steps / w / 1e6,
                         "Mcontact_steps_per_s_cpu": nc * steps / c / 1e6,
                         "rebuilds_in_timing": getattr(eng, "n_rebuilds", 0) - r0,
                         "timed_steps": 6 * steps})
    numba.set_num_threads(numba.config.NUMBA_NUM_THREADS)
    return {"rows": rows}


# ----------------------------------------------------------------------------- scaling
def _steady_step(sim, law, steps: int) -> dict:
    """Wall and CPU cost of a step of ``sim`` in steady state (best of three runs of
    ``steps``), and the bond stage's share from a fourth, profiled run."""
    w, c = best(lambda: sim.run(steps), 3)
    sim.profile_stages, sim.stage_times, sim.profiled_steps = True, {}, 0
    sim.run(steps)
    sim.profile_stages = False
    bond_ms = sum(r["ms_per_step"] for r in sim.profile() if r["stage"].startswith("bonds"))
    nb_ = max(law.n_bonds, 1)
    return {"particles": sim.state.n, "bonds": law.n_bonds, "steps": steps,
            "us_per_step_wall": 1e6 * w / steps, "ns_per_bond_step_wall": 1e9 * w / steps / nb_,
            "ns_per_bond_step_cpu": 1e9 * c / steps / nb_,
            "bond_stage_ns_per_bond": 1e6 * bond_ms / nb_}


def bench_scaling(quick: bool) -> dict:
    """Cost of a whole step from 1,000 to 300,000 particles, each size run for about 2e7
    bond-steps (at least 20 steps), so that the per-run set-up and the clock's granularity
    do not weigh on the large sizes; then the next-to-largest size again with its bonds
    shuffled (a bond list not sorted by particle, against the order of
    :func:`dem.bond_pairs`)."""
    sizes = (1000, 3000, 10000, 30000) if quick else (1000, 3000, 10000, 30000, 50000,
                                                      100000, 300000)

    def scene(n: int, bond_order: str, path: str):
        sim, law = bonded_specimen(n, bond_order=bond_order)
        law.keep_end_loads = path == "rows + gather"
        sim.dt = 1e-8
        sim.run(3)
        return sim, law

    def rows_at(n: int, bond_order: str) -> list[dict]:
        """Both bond-stage paths at one size, alternated run by run in one process (the
        machine's speed drifts): the loads added onto the particles directly (the
        default) and the rows of end loads plus the gather (what the energy balance
        uses)."""
        paths = ("direct", "rows + gather")
        scenes = {p: scene(n, bond_order, p) for p in paths}
        if not scenes["direct"][1].adds_loads_directly:  # a serial size: gathered anyway
            paths = ("rows + gather",)
        steps = max(20, int(2e7 // max(scenes["direct"][1].n_bonds, 1)))
        got: dict = {}
        for _ in range(2):
            for p in paths:
                r = _steady_step(*scenes[p], steps)
                if p not in got or r["ns_per_bond_step_wall"] < got[p]["ns_per_bond_step_wall"]:
                    got[p] = r
        return [{**got[p], "bond_order": bond_order, "bond_stage": p} for p in paths]

    rows = [r for n in sizes for r in rows_at(n, "sorted")]
    rows += rows_at(sizes[-2], "shuffled")
    out = {"rows": rows}
    # below 3,000 particles the fixed Python cost per step dominates
    for path in ("direct", "rows + gather"):
        sel = [r for r in rows if r["bond_order"] == "sorted" and r["bond_stage"] == path]
        p = np.array([r["particles"] for r in sel], float)
        t = np.array([r["us_per_step_wall"] for r in sel])
        for low in (3000, 30000):
            big = p >= low
            if big.sum() >= 2:
                out[f"loglog_slope_wall_above_{low} ({path})"] = float(
                    np.polyfit(np.log(p[big]), np.log(t[big]), 1)[0])
                per_bond = [r["ns_per_bond_step_wall"] for r, b in zip(sel, big) if b]
                out[f"ns_per_bond_step_wall_range_above_{low} ({path})"] = [min(per_bond),
                                                                            max(per_bond)]
    return out


# ----------------------------------------------------------------------------- skip
def bench_skip(quick: bool) -> dict:
    out = {}
    for with_contacts in (False, True):
        sim, law = bonded_specimen(10000)
        if with_contacts:
            sim.add_contact_law(dem.contacts.HertzMindlin(E=30e9, nu=0.2, restitution=0.5,
                                                          friction=0.5))
        sim.dt = 1e-8
        sim.run(3)
        w, c = best(lambda sim=sim: sim.run(50), 3)
        out["with contact search" if with_contacts else "bonds only"] = {
            "stages": sim.describe(), "ms_per_step_wall": 1e3 * w / 50,
            "ms_per_step_cpu": 1e3 * c / 50}
    a, b = out["bonds only"], out["with contact search"]
    out["saving_fraction_cpu"] = 1 - a["ms_per_step_cpu"] / b["ms_per_step_cpu"]
    return out


# ----------------------------------------------------------------------------- small
def bench_small(quick: bool) -> dict:
    """Per-step cost of tiny structures, stage loop against the fused loop (same process)."""
    from dem.verification import beams, portal, ring

    scenes = {"C cantilever 5 p.": lambda: beams.cantilever(5, "corotational", P=1e5)[0],
              "B beam 17 p.": lambda: beams.simply_supported(17)[0],
              "D portal": lambda: portal.frame(1.0)[0],
              "F ring": lambda: ring.pinched(1.0)[0]}
    rows = []
    for name, make in scenes.items():
        row = {"scene": name}
        for fuse in (False, True):
            sim = make()
            sim.fuse_small_structures = fuse
            steps = 3000 if quick else 20000
            w, c = best(lambda sim=sim, steps=steps: sim.run(steps), 3)
            row["particles"] = sim.state.n
            row["us_per_step_" + ("fused" if fuse else "stages")] = 1e6 * c / steps
        row["speedup"] = row["us_per_step_stages"] / row["us_per_step_fused"]
        rows.append(row)
    return {"rows": rows, "note": "CPU time; bit-identical results (tests/test_fused.py)"}


# ----------------------------------------------------------------------------- accuracy
def bench_accuracy(quick: bool) -> dict:
    from dem.verification import beams

    P = 1e3  # small load: linear theory is the reference
    d_lin, _ = beams.case_c_theory(P)
    rows = []
    counts = (2, 3, 5) if quick else (2, 3, 5, 9)
    for form in ("corotational", "incremental"):
        for n in counts:
            for f in (0.3, 0.8):
                sim, tip = beams.cantilever(n, form, P=P)
                sim.dt_safety = f
                t = time.perf_counter()
                steps = sim.run_until_static(1e-10)
                wall = time.perf_counter() - t
                d = sim.displacements[tip, 1]
                rows.append({"case": "C cantilever", "bond": f"TBBM {form}", "particles": n,
                             "dt_factor": f, "steps": steps, "wall_s": wall,
                             "rel_error": abs(d / d_lin - 1)})
    # legacy EDEM bond on the same cantilever
    E, nu, rb = beams.STEEL["E"], beams.STEEL["nu"], beams.C_RB
    for n in counts:
        s = dem.structures.line(n, beams.C_L)
        sim = dem.Simulation(dem.ParticleState(s.positions, radius=rb, density=7850.0),
                             damping=0.2, dt_safety=0.8)
        L = beams.C_L / (n - 1)
        sim.add_bonds(*s.bonds["line"], dem.contacts.edem_bond.EdemBond.from_modulus(
            E, nu, L, radius=rb))
        sim.fix(s.nodes["start"], "all")
        sim.fix(np.arange(n), "z rx ry")
        sim.add_load(s.nodes["end"], force=(0.0, P, 0.0))
        t = time.perf_counter()
        try:
            steps = sim.run_until_static(1e-10, max_steps=2_000_000)
            err = abs(sim.displacements[n - 1, 1] / d_lin - 1)
        except dem.DemError as exc:
            steps, err = -1, float("nan")
            print("EDEM:", exc)
        rows.append({"case": "C cantilever", "bond": "legacy EDEM", "particles": n,
                     "dt_factor": 0.8, "steps": steps, "wall_s": time.perf_counter() - t,
                     "rel_error": err})
    return {"rows": rows, "reference": "linear Timoshenko theory, tip load 1 kN"}


def bench_compress_accuracy(quick: bool) -> dict:
    """Run time against error on the compression test (strength seed 0): f_c, eps_c and
    E_c(0.4) at several time steps and both TBBM formulations on the 50 x 100 mm specimen,
    at two time steps on a 40 x 80 mm one (half the particles), and with EDEM's legacy
    bond (at 5e-8 s: its critical step is 6.4e-8 s), each run to 0.8 f_c past the peak,
    against the TBBM run at the smallest step on the same specimen (the converged
    reference; for the legacy bond the difference is the bond model's). Serial (one
    thread), so the wall times compare."""
    from dem.lab.compression import CompressionTest
    from dem.lab.parameters import BondedMaterial
    from dem.lab.reference import default_cache
    from dem.lab.specimens import small_cylinder
    from dem.lab.stopping import StopCriteria

    co, inc = "corotational", "incremental"
    runs = [(0.05, 5e-8, co, "tbbm"), (0.05, 1e-7, co, "tbbm"), (0.05, 2e-7, co, "tbbm"),
            (0.05, 3e-7, co, "tbbm"), (0.05, 2e-7, inc, "tbbm"), (0.05, 5e-8, co, "edem"),
            (0.04, 5e-8, co, "tbbm"), (0.04, 2e-7, co, "tbbm")]
    if quick:
        runs = [(0.05, 1e-7, co, "tbbm"), (0.05, 2e-7, co, "tbbm"), (0.05, 2e-7, inc, "tbbm")]
    numba.set_num_threads(1)
    rows, specs = [], {}
    for d, dt, form, model in runs:
        if d not in specs:
            specs[d] = small_cylinder(seed=1, diameter=d, cache=default_cache())
        mat = BondedMaterial.reference(dt=dt, formulation=form, bond_model=model)
        test = CompressionTest(specs[d], mat)
        t = time.perf_counter()
        res = test.run(StopCriteria(post_peak=0.8, max_strain=0.004))
        b = res.bulk
        rows.append({"diameter_mm": 1e3 * d, "particles": specs[d].n, "dt_s": dt,
                     "formulation": form if model == "tbbm" else "-", "bond_model": model,
                     "steps": res.info["steps"], "wall_s": time.perf_counter() - t,
                     "f_c_MPa": b.f_c / 1e6, "eps_c": b.eps_c, "E_c04_GPa": b.E_c04 / 1e9})
    numba.set_num_threads(numba.config.NUMBA_NUM_THREADS)
    refs = {}
    for r in rows:  # the first run on each specimen is the TBBM one at its smallest step
        ref = refs.setdefault(r["diameter_mm"], r)
        for k in ("f_c_MPa", "eps_c", "E_c04_GPa"):
            r[f"{k.split('_')[0]}_{k.split('_')[1]}_rel_error"] = abs(r[k] / ref[k] - 1)
    return {"rows": rows, "reference": "on each specimen, the TBBM run at dt = "
            f"{min(r['dt_s'] for r in rows):g} s, corotational"}


# ----------------------------------------------------------------------------- stability
def _scenes():
    from dem.verification import beams, portal, ring

    yield "C cantilever, 9 p.", lambda: beams.cantilever(9, "corotational", P=1e5)[0]
    yield "B simply supported, 17 p.", lambda: beams.simply_supported(17)[0]
    yield "D portal frame", lambda: portal.frame(1.0)[0]
    yield "F pinched ring", lambda: ring.pinched(1.0)[0]

    def specimen():
        sim, _ = bonded_specimen(3000, damping=0.0)
        z = sim.state.pos[:, 2]
        top, bot = np.flatnonzero(z > z.max() - 2.5 * RADIUS), np.flatnonzero(
            z < z.min() + 2.5 * RADIUS)
        sim.fix(bot, "all")
        sim.prescribe(top, "all", (0, 0, -0.05, 0, 0, 0))
        return sim
    yield "fcc specimen, 3000 p., platen", specimen


def bench_stability(quick: bool) -> dict:
    rows = []
    factors = (0.8, 0.85, 0.9, 0.95, 1.0, 1.05, 1.1, 1.2, 1.4, 1.7, 2.0, 2.5, 3.0)
    for name, make in _scenes():
        sim0 = make()
        est = sim0.time_step_estimate()
        res = {}
        for f in factors:
            sim = make()
            sim.allow_unstable_dt = True
            sim.dt = f * est.critical
            try:
                sim.run(2000 if quick else 5000)
                u = float(np.max(np.abs(sim.displacements)))
                stable = bool(np.isfinite(u) and u < 1.0)
            except dem.InstabilityError:
                stable = False
            res[f] = stable
        first_bad = next((f for f in factors if not res[f]), None)
        last_ok = max((f for f in factors if res[f]), default=None)
        rows.append({"scene": name, "critical_estimate_s": est.critical,
                     "governing": est.governing, "auto_dt_factor": sim0.dt_safety,
                     "stable_up_to": last_ok, "unstable_from": first_bad,
                     "margin": (last_ok / sim0.dt_safety) if last_ok else None})
    return {"rows": rows, "factors": factors}


# ----------------------------------------------------------------------------- energy
def bench_energy(quick: bool) -> dict:
    from dem.energy import EnergyBalance
    from dem.verification import beams

    rows = []
    for form in ("corotational", "incremental"):
        for damping in (0.0, 0.2):
            sim, _ = beams.cantilever(5, form, P=1e4, ramp_time=2e-3, damping=damping)
            eb = EnergyBalance(sim)
            sim.run(until=5e-3)
            rows.append({"scene": f"C cantilever 5 p. {form}", "damping": damping,
                         **eb.summary()})
    sim, _ = bonded_specimen(3000, damping=0.1)
    z = sim.state.pos[:, 2]
    sim.fix(np.flatnonzero(z < z.min() + 2.5 * RADIUS), "all")
    sim.prescribe(np.flatnonzero(z > z.max() - 2.5 * RADIUS), "all", (0, 0, -0.05, 0, 0, 0))
    sim.state.quat[:] = (1, 0, 0, 0)
    sim.state.omega[:] = 0
    for law in sim.bond_laws:
        law.setup(sim.state)
    sim.state.pos0 = sim.state.pos.copy()
    eb = EnergyBalance(sim)
    sim.run(2000 if quick else 10000)
    rows.append({"scene": "fcc specimen 3000 p., platen compression", "damping": 0.1,
                 **eb.summary()})
    rows += compression_energy()
    if not quick:  # the reference cylinder itself over its ascending branch (about 2 min)
        rows += compression_energy((0.0005, 0.001, 0.0015), reference=True)
    return {"rows": rows}


def compression_energy(strains=(0.0005, 0.001, 0.0015, 0.002, 0.0025), *,
                       reference: bool = False) -> list[dict]:
    """Energy balance of the compression scene (dem.lab, case G material, mesh platens,
    Hertz-Mindlin contacts, breakable TBBM bonds) at a series of strains: the 50 x 100 mm
    specimen at dt = 2e-7 s on one thread, or with ``reference`` the reference cylinder
    (100 x 200 mm, the benchmark's dt = 1e-7 s) on two."""
    from dem.energy import EnergyBalance
    from dem.lab.compression import CompressionTest
    from dem.lab.parameters import BondedMaterial
    from dem.lab.reference import default_cache
    from dem.lab.specimens import reference_cylinder, small_cylinder
    from dem.lab.stopping import StopCriteria

    numba.set_num_threads(min(2, numba.config.NUMBA_NUM_THREADS) if reference else 1)
    if reference:
        spec, dt, name = reference_cylinder(seed=1, cache=default_cache()), 1e-7, "100x200"
    else:
        spec, dt, name = small_cylinder(seed=1, cache=default_cache()), 2e-7, "50x100"
    test = CompressionTest(spec, BondedMaterial.reference(dt=dt))
    _ = test.sim.pipeline  # built before the balance starts
    eb = EnergyBalance(test.sim)
    rows = []
    for target in strains:
        test.run(StopCriteria(post_peak=None, max_strain=target), chunk=250)
        last = test.monitor.last
        rows.append({"scene": f"compression {name} mm, strain {last['strain']:.5f}",
                     "stress_MPa": last["stress"] / 1e6,
                     "broken": int(test.n_bonds0 - last["bonds_intact"]), **eb.summary()})
    numba.set_num_threads(numba.config.NUMBA_NUM_THREADS)
    return rows


# ----------------------------------------------------------------------------- compress
def bench_compress(quick: bool) -> dict:
    """The compression scene of :mod:`dem.lab` on the 50 x 100 mm specimen, 1 and 2 numba
    threads, each in a fresh process (peak memory is that process's). The step cost is
    timed after a warm-up run; the reference-cylinder figure is an extrapolation."""
    steps = 1000 if quick else 3000
    code = """
import json, sys, time
from benchmarks.memory import peak_mib
from dem.lab.reference import default_cache
from dem.lab.specimens import small_cylinder
from dem.lab.parameters import BondedMaterial
from dem.lab.compression import CompressionTest
from dem.lab.stopping import StopCriteria
spec = small_cylinder(seed=1, cache=default_cache(), verbose=False)
test = CompressionTest(spec, BondedMaterial.reference(dt=2e-7))
test.run(StopCriteria(post_peak=None, max_strain=1.0, max_steps=100), chunk=100)
t0 = time.perf_counter()
c0 = time.process_time()
res = test.run(StopCriteria(post_peak=None, max_strain=1.0, max_steps=int(sys.argv[1])),
               chunk=500)
print(json.dumps({"particles": spec.n, "steps": res.info["steps"],
  "run_s": time.perf_counter() - t0, "cpu_s": time.process_time() - c0,
  "describe": test.describe(),
  "peak_rss_MiB": peak_mib()}))
"""
    out = {"rows": []}
    for threads in (1, 2):
        env = dict(os.environ, NUMBA_NUM_THREADS=str(threads))
        try:
            p = subprocess.run([sys.executable, "-c", code, str(steps)], capture_output=True,
                               text=True, timeout=1200, cwd=HERE.parent, env=env)
        except subprocess.TimeoutExpired:
            out["rows"].append({"threads": threads, "skipped": "over 20 minutes"})
            continue
        line = [x for x in p.stdout.splitlines() if x.startswith("{")]
        if not line:
            out["rows"].append({"threads": threads, "skipped": p.stderr[-600:]})
            continue
        r = json.loads(line[-1])
        out["describe"] = r.pop("describe")
        r["threads"] = threads
        r["ms_per_step_wall"] = 1e3 * r["run_s"] / r["steps"]
        r["ms_per_step_cpu"] = 1e3 * r["cpu_s"] / r["steps"]
        # EXTRAPOLATED, not measured: cost linear in particles, 25,000 steps to 0.0025
        r["extrapolated_reference_cylinder_s"] = (r["ms_per_step_wall"] / 1e3 * 20500
                                                  / r["particles"] * 25000)
        out["rows"].append(r)
    return out


def bench_reference(quick: bool) -> dict:
    """The reference cylinder itself (case G, 100 x 200 mm, dt 1e-7 s) crushed to a strain
    of 0.0025 with two threads in a fresh process, no recording: measured wall time, the
    step cost per 2,500-step stretch (it rises as bonds break and contacts form), and the
    process's peak memory. ``quick`` stops at 0.0004."""
    strain = 0.0004 if quick else 0.0025
    code = """
import json, sys, time
from benchmarks.memory import peak_mib
from dem.lab.reference import default_cache
from dem.lab.specimens import reference_cylinder
from dem.lab.parameters import BondedMaterial
from dem.lab.compression import CompressionTest
t0 = time.perf_counter()
spec = reference_cylinder(seed=1, cache=default_cache(), verbose=False)
test = CompressionTest(spec, BondedMaterial.reference(dt=1e-7))
setup = time.perf_counter() - t0
sim, mon = test.sim, test.monitor
sim.profile_stages = True  # a dozen clock reads per step of about 4 ms
mon(sim)
stretches, t1 = [], time.perf_counter()
while mon.last["strain"] < float(sys.argv[1]):
    t = time.perf_counter()
    sim.run(2500)
    stretches.append(round(1e3 * (time.perf_counter() - t) / 2500, 2))
run = time.perf_counter() - t1
print(json.dumps({"particles": spec.n, "bonds": test.n_bonds0, "steps": sim.step_count,
  "strain": mon.last["strain"], "stress_MPa": mon.last["stress"] / 1e6,
  "broken_pct": 100 * (1 - mon.last["bonds_intact"] / test.n_bonds0),
  "setup_s": setup, "run_s": run, "ms_per_step": 1e3 * run / sim.step_count,
  "ms_per_step_by_2500": stretches, "describe": test.describe(),
  "profile": [(r["stage"], round(r["ms_per_step"], 3)) for r in sim.profile()],
  "peak_rss_MiB": peak_mib()}))
"""
    env = dict(os.environ, NUMBA_NUM_THREADS="2")
    p = subprocess.run([sys.executable, "-c", code, str(strain)], capture_output=True,
                       text=True, timeout=3600, cwd=HERE.parent, env=env)
    line = [x for x in p.stdout.splitlines() if x.startswith("{")]
    if not line:
        return {"skipped": p.stderr[-600:]}
    r = json.loads(line[-1])
    desc = r.pop("describe")
    profile = r.pop("profile")
    # the figure: 25,000 steps (nominal strain 0.0025 from the plate travel; the
    # measured strain, from the height with the plates' overlaps, lags behind it)
    r["first_25000_steps_s"] = 2.5 * sum(r["ms_per_step_by_2500"][:10])
    r["threads"] = 2
    r["target_s"] = 120.0
    r["lammps_2_ranks_ms_per_step"] = 8.6
    return {"rows": [r], "describe": "; ".join(desc),
            "profile_ms_per_step": "; ".join(f"{k} {v:g}" for k, v in profile)}


def bench_vector_width(quick: bool) -> dict:
    """The co-rotational kernel compiled for 512-bit vectors (what ``import dem`` sets on a
    processor with AVX-512 at full clock) against 256-bit ones (``DEM_VECTOR_WIDTH=256``):
    the width is a process setting, so each is timed in its own process, the two
    alternated over several rounds, best of each; outputs compared bit for bit."""
    code = """
import hashlib, json, numba
from numba.core import config
from dem.contacts import tbbm_kernels as T
from benchmarks.run import bonded_specimen, best
sim, law = bonded_specimen(20000, order="lattice")
st = sim.state
args = (law.i, law.j, st.pos, st.quat, law.L0, law.k, law.geom, law.strength,
        law.tau_factor, law.qea, law.qeb, law.bowing, law.intact, law.mode,
        law.break_step, 0, law.floc, law.out, law._flag, law._nflag, False, law.live)
res = {}
for th in (1, 2):
    numba.set_num_threads(th)
    k = T.corot_serial if th == 1 else T.corot_parallel
    res[th] = best(lambda k=k: k(*args), 7)[0] / law.n_bonds * 1e9
print(json.dumps({"features": config.CPU_FEATURES, "bonds": law.n_bonds, "ns": res,
                  "out_sha1": hashlib.sha1(law.out.tobytes()).hexdigest()}))
"""
    rounds = 1 if quick else 3
    got: dict = {}
    for _ in range(rounds):
        for width in ("512", "256"):
            env = dict(os.environ, NUMBA_NUM_THREADS="2")
            env.pop("DEM_VECTOR_WIDTH", None)
            if width == "256":
                env["DEM_VECTOR_WIDTH"] = "256"
            p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                               timeout=900, cwd=HERE.parent, env=env)
            line = [x for x in p.stdout.splitlines() if x.startswith("{")]
            if not line:
                return {"skipped": p.stderr[-600:]}
            r = json.loads(line[-1])
            if width == "512" and r["features"] is None:
                return {"skipped": "no AVX-512 at full clock here: import dem keeps 256 bits"}
            g = got.setdefault(width, {"ns": {}, "sha": set()})
            for th, v in r["ns"].items():
                g["ns"][th] = min(g["ns"].get(th, np.inf), v)
            g["sha"].add(r["out_sha1"])
    rows = [{"vectors": f"{w}-bit", "threads": int(th), "ns_per_bond_wall": v,
             "Mbond_steps_per_s_wall": 1e3 / v}
            for w in ("512", "256") for th, v in sorted(got[w]["ns"].items())]
    same = got["512"]["sha"] == got["256"]["sha"] and len(got["512"]["sha"]) == 1
    return {"rows": rows, "outputs_identical": same, "rounds": rounds}


def bench_bond_laws(quick: bool) -> dict:
    """Per-step cost of each bond law on the same scenes, in this process: the example's
    user-written parallel bond, the built-in parallel bond and the TBBM."""
    import importlib.util

    from dem.lab import BondedMaterial, CompressionTest
    from dem.lab.reference import default_cache
    from dem.lab.specimens import small_cylinder

    spec = importlib.util.spec_from_file_location(
        "user_parallel_bond", HERE.parent / "examples" / "user_parallel_bond.py")
    ex = importlib.util.module_from_spec(spec)
    sys.modules["user_parallel_bond"] = ex  # importable by name, as a user's module is
    spec.loader.exec_module(ex)
    kn, ks, R = 2.0e13, 8.0e12, 0.05
    laws = {"TBBM": lambda: dem.TimoshenkoBond(E=kn * 0.1, nu=0.25, radius=R),
            "parallel bond (built in)": lambda: dem.contacts.ParallelBond(kn, ks, radius=R),
            "parallel bond (user, example)": lambda: ex.MyParallelBond(kn, ks, R)}
    rows = []
    steps = 3000 if quick else 20000
    for name, make in laws.items():
        sim = ex.cantilever(make())
        sim.dt = 1e-6  # equal dt for every law
        w, c = best(lambda sim=sim: sim.run(steps), 3)
        rows.append({"scene": "cantilever 9 p. (fused)", "law": name,
                     "us_per_step_cpu": 1e6 * c / steps, "us_per_step_wall": 1e6 * w / steps})
    specimen = small_cylinder(seed=1, cache=default_cache())
    mat = BondedMaterial.reference(dt=2e-7)
    nsteps = 200 if quick else 500
    models = ("tbbm", "parallel_bond", "user_parallel_bond:MyParallelBond")
    tests = {m: CompressionTest(specimen, mat.with_(bond_model=m)) for m in models}
    for test in tests.values():
        test.sim.run(50)  # compile and settle
    best_w = dict.fromkeys(models, np.inf)
    best_c = dict.fromkeys(models, np.inf)
    for _ in range(2 if quick else 4):  # the models alternated, best of each
        for m, test in tests.items():
            w, c = best(lambda t=test: t.sim.run(nsteps), 1)
            best_w[m], best_c[m] = min(best_w[m], w), min(best_c[m], c)
    for m, test in tests.items():
        rows.append({"scene": f"compression 50 x 100 mm ({test.sim.state.n} p.)",
                     "law": m, "us_per_step_cpu": 1e6 * best_c[m] / nsteps,
                     "us_per_step_wall": 1e6 * best_w[m] / nsteps})
    for scene in {r["scene"] for r in rows}:
        base = next(r for r in rows if r["scene"] == scene and r["law"] in ("TBBM", "tbbm"))
        for r in rows:
            if r["scene"] == scene:
                r["cost_vs_tbbm"] = r["us_per_step_cpu"] / base["us_per_step_cpu"]
    return {"rows": rows, "threads": numba.get_num_threads(),
            "note": "CPU time per step, best of 3; equal dt per scene"}


SECTIONS = {"kernel": bench_kernel, "vector_width": bench_vector_width,
            "bond_laws": bench_bond_laws,
            "small": bench_small, "contacts": bench_contacts, "scaling": bench_scaling,
            "skip": bench_skip, "accuracy": bench_accuracy, "stability": bench_stability,
            "energy": bench_energy, "compress": bench_compress,
            "reference": bench_reference, "compress_accuracy": bench_compress_accuracy,
            "packing": bench_packing, "large": bench_large, "case_g": bench_case_g,
            "case_h": bench_case_h, "frp": bench_frp, "load_share": bench_load_share}


# ----------------------------------------------------------------------------- report
def _table(rows: list[dict], cols: list[str] | None = None) -> str:
    if not rows:
        return "(none)\n"
    if cols is None:
        cols = []
        for r in rows:
            cols += [k for k in r if k not in cols]

    def fmt(v):
        if isinstance(v, float):
            return f"{v:.4g}"
        if isinstance(v, list):
            return "; ".join(map(str, v))
        return str(v)
    out = "| " + " | ".join(cols) + " |\n|" + "---|" * len(cols) + "\n"
    for r in rows:
        out += "| " + " | ".join(fmt(r.get(c, "")) for c in cols) + " |\n"
    return out


def markdown(res: dict) -> str:
    md = ["# Benchmark results\n", f"Machine: {res['machine']}\n"]
    for name, sec in res["sections"].items():
        md.append(f"\n## {name}\n\nload average before/after: {sec['load_before']} / "
                  f"{sec['load_after']}; {sec['seconds']:.0f} s"
                  f"{' (quick sizes)' if sec.get('quick') else ''}\n")
        data = sec["result"]
        for k, v in data.items():
            if k == "rows":
                md.append(_table(v))
            elif isinstance(v, dict):
                md.append(f"\n**{k}**\n\n" + _table([v]))
            elif isinstance(v, list) and v and all(isinstance(x, dict) for x in v):
                md.append(f"\n**{k}**\n\n" + _table(v))
            else:
                md.append(f"\n{k}: {v}\n")
    return "\n".join(md)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description="dem benchmark suite")
    ap.add_argument("--quick", action="store_true", help="smaller sizes and fewer repeats")
    ap.add_argument("--only", default="", help="comma-separated sections")
    ap.add_argument("--out", default=str(HERE), help="folder for results.json and .md")
    a = ap.parse_args(argv)
    chosen = [s for s in a.only.split(",") if s] or list(SECTIONS)
    unknown = [s for s in chosen if s not in SECTIONS]
    if unknown:  # before any section runs
        ap.error(f"--only: unknown section {', '.join(map(repr, unknown))}; the sections "
                 f"are {', '.join(SECTIONS)}")
    res = {"machine": f"{platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
                      f"numba {numba.__version__}, numpy {np.__version__}, "
                      f"{numba.config.NUMBA_NUM_THREADS} numba threads",
           "sections": {}}
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)  # a bad folder fails here, not after a section
    path = out / "results.json"
    if path.exists():  # keep sections not rerun
        try:
            res["sections"] = json.loads(path.read_text())["sections"]
        except (ValueError, KeyError):
            pass
    for name in chosen:
        print(f"== {name}", flush=True)
        lb, t = load(), time.perf_counter()
        r = SECTIONS[name](a.quick)
        res["sections"][name] = {"result": r, "load_before": lb, "load_after": load(),
                                 "seconds": time.perf_counter() - t, "quick": a.quick}
        print(json.dumps(r, default=str)[:1500], flush=True)
        write_text_atomic(path, json.dumps(res, indent=1, default=str))
        write_text_atomic(out / "results.md", markdown(res))
        write_figures(res, out)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
