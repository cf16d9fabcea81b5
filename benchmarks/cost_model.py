"""Cost model of a step, fitted to measurements: ``python -m benchmarks.cost_model``.

Measures, on this machine, on one numba thread, in CPU seconds (the process clock: the
work, whatever the load of a shared machine; the stage clock of ``profile_stages`` is
pointed at it for these runs):

- the per-particle stages (load reset and integrator) and the bond stage of TBBM-bonded
  fcc cylinders of 5,000 to 60,000 particles (:func:`benchmarks.scenes.bonded_specimen`,
  5.8 bonds per particle), from profiled runs;
- the Hertz-Mindlin contact stage of the same bonded specimens, whose bonded neighbours
  are no contacts (its search), and of packed beds of 5,000 and 20,000 particles
  (:func:`benchmarks.run.packed_bed`, every neighbour in contact);
- one frame of the VTK recorder, without and with the bond lines, at 5,000 and 20,000
  particles;
- the memory the particle and bond arrays hold (their bytes, from the objects) and the
  resident memory of fresh processes holding bonded specimens of 20,000 and 100,000
  particles;

fits ``t_step = t0 + (a + s) N_particles + b N_bonds + c N_contacts`` (``s`` where there
is a contact law; and the frame cost per
particle and per bond), and checks the fit against the compression scene on the
50 x 100 mm specimen, measured in the same run. Two threads are not measured here: on a
shared machine their CPU clock counts the spinning of idle threads and their wall clock
the waiting for a core; docs/scaling.md takes their coefficients from the benchmarks'
wall figures measured on a quiet machine. Writes JSON to ``--out``.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
import types
from pathlib import Path

import numba
import numpy as np

HERE = Path(__file__).parent


def arrays_bytes(obj, length: int) -> int:
    """Bytes of the numpy arrays among ``obj``'s attributes with ``length`` rows."""
    return sum(v.nbytes for v in vars(obj).values()
               if isinstance(v, np.ndarray) and v.ndim and v.shape[0] == length)


def profiled(sim, steps: int) -> dict:
    """CPU ms per step of each stage over ``steps`` profiled steps (best of three runs,
    stage by stage), and of the whole step (best of three unprofiled runs)."""
    import dem.simulation

    best = np.inf
    for _ in range(3):
        t = time.process_time()
        sim.run(steps)
        best = min(best, time.process_time() - t)
    clocks = dem.simulation.time
    dem.simulation.time = types.SimpleNamespace(perf_counter=time.process_time)
    stages: dict = {}
    try:
        for _ in range(3):
            sim.profile_stages, sim.stage_times, sim.profiled_steps = True, {}, 0
            sim.run(steps)
            for r in sim.profile():
                key = r["stage"].split(":")[0].split(" (")[0]
                stages[key] = min(stages.get(key, np.inf), r["ms_per_step"])
    finally:
        sim.profile_stages = False
        dem.simulation.time = clocks
    stages["step"] = 1e3 * best / steps
    return stages


def bonded_rows(sizes) -> list[dict]:
    from benchmarks.scenes import bonded_specimen

    rows = []
    for n in sizes:
        sim, law = bonded_specimen(n)
        sim.dt = 1e-8
        sim.run(3)
        steps = max(20, int(4e6 // law.n_bonds))
        p = profiled(sim, steps)
        rows.append({"scene": "bonded fcc", "particles": sim.state.n, "bonds": law.n_bonds,
                     "steps": steps, "reset_ms": p.get("reset loads", 0.0),
                     "bonds_ms": p.get("bonds", 0.0), "integrator_ms": p.get("integrator", 0.0),
                     "step_ms": p["step"]})
    return rows


def contact_rows(sizes) -> list[dict]:
    from benchmarks.run import packed_bed

    rows = []
    for n in sizes:
        sim, law = packed_bed(n)
        sim.run(5)
        p = profiled(sim, 20)
        nc = law.n_contacts if isinstance(law.n_contacts, int) else law.n_contacts()
        rows.append({"scene": "packed bed", "particles": sim.state.n, "contacts": nc,
                     "contacts_ms": p.get("contacts", 0.0),
                     "integrator_ms": p.get("integrator", 0.0), "step_ms": p["step"]})
    return rows


def search_rows(sizes) -> list[dict]:
    """The contact stage of a bonded specimen with a Hertz-Mindlin law and (almost) no
    contacts: its bonded neighbours are excluded, so what it costs is the search."""
    import dem
    from benchmarks.scenes import bonded_specimen

    rows = []
    for n in sizes:
        sim, law = bonded_specimen(n)
        hm = sim.add_contact_law(dem.contacts.HertzMindlin(E=30e9, nu=0.2, restitution=0.5,
                                                            friction=0.5))
        sim.dt = 1e-8
        sim.run(3)
        p = profiled(sim, max(20, int(4e6 // law.n_bonds)))
        nc = hm.n_contacts if isinstance(hm.n_contacts, int) else hm.n_contacts()
        rows.append({"scene": "bonded fcc with a contact law", "particles": sim.state.n,
                     "bonds": law.n_bonds, "contacts": nc,
                     "contacts_ms": p.get("contacts", 0.0), "step_ms": p["step"]})
    return rows


def frame_rows(sizes) -> list[dict]:
    from benchmarks.scenes import bonded_specimen
    from dem.io.vtk import VtkRecorder

    rows = []
    for n in sizes:
        sim, law = bonded_specimen(n)
        for bonds in (False, True):
            with tempfile.TemporaryDirectory() as tmp:
                rec = VtkRecorder(tmp, bonds=bonds, cracks=False)
                rec.record(sim)
                best = np.inf
                for _ in range(3):
                    t = time.process_time()
                    rec.record(sim)
                    best = min(best, time.process_time() - t)
            rows.append({"scene": "bonded fcc", "particles": sim.state.n,
                         "bonds": law.n_bonds, "vtk_bond_lines": bonds,
                         "frame_ms": 1e3 * best})
    return rows


_RSS_CHILD = """
import json, sys
from benchmarks.scenes import bonded_specimen
from benchmarks.cost_model import arrays_bytes
sim, law = bonded_specimen(int(sys.argv[1]))
sim.dt = 1e-8
sim.run(3)
rss = 0.0
with open("/proc/self/status") as f:
    for line in f:
        if line.startswith("VmRSS:"):
            rss = int(line.split()[1]) * 1024.0
print(json.dumps({"particles": sim.state.n, "bonds": law.n_bonds, "rss_bytes": rss,
                  "particle_array_bytes": arrays_bytes(sim.state, sim.state.n),
                  "bond_array_bytes": arrays_bytes(law, law.n_bonds)}))
"""


def memory_rows(sizes) -> list[dict]:
    rows = []
    for n in sizes:
        p = subprocess.run([sys.executable, "-c", _RSS_CHILD, str(n)], capture_output=True,
                           text=True, cwd=HERE.parent, timeout=1200)
        line = [x for x in p.stdout.splitlines() if x.startswith("{")]
        rows.append(json.loads(line[-1]) if line else {"particles": n,
                                                       "skipped": p.stderr[-400:]})
    return rows


def validation_rows() -> list[dict]:
    """The compression scene on the 50 x 100 mm specimen (``dem compress``'s default)."""
    from dem.lab.compression import CompressionTest
    from dem.lab.parameters import BondedMaterial
    from dem.lab.reference import default_cache
    from dem.lab.specimens import small_cylinder
    from dem.lab.stopping import StopCriteria

    spec = small_cylinder(seed=1, cache=default_cache())
    test = CompressionTest(spec, BondedMaterial.reference(dt=2e-7))
    test.run(StopCriteria(post_peak=None, max_strain=1.0, max_steps=200), chunk=100)
    sim = test.sim
    p = profiled(sim, 500)
    nc = sum(law.n_contacts if isinstance(law.n_contacts, int) else law.n_contacts()
             for law in sim.contact_laws)
    return [{"scene": "compression 50 x 100 mm", "particles": sim.state.n,
             "bonds": test.n_bonds0, "contacts": nc, "step_ms": p["step"],
             "stages_ms": {k: round(v, 4) for k, v in p.items() if k != "step"}}]


def fit(bonded: list[dict], search: list[dict], contacts: list[dict],
        frames: list[dict]) -> dict:
    """CPU seconds of a step on one thread per particle (load reset and integrator), per
    bond, per particle for the contact search (where there is a contact law) and per
    contact, and the per-particle and per-bond cost of a frame: least squares through
    the origin, the per-contact term on the packed beds less their search. ``t0``: what
    the smallest bonded step costs beyond its stages."""
    n = np.array([r["particles"] for r in bonded], float)
    nb = np.array([r["bonds"] for r in bonded], float)
    part = np.array([r["reset_ms"] + r["integrator_ms"] for r in bonded]) / 1e3
    bond = np.array([r["bonds_ms"] for r in bonded]) / 1e3
    a = float(n @ part / (n @ n))
    b = float(nb @ bond / (nb @ nb))
    ns = np.array([r["particles"] for r in search], float)
    s = float(ns @ (np.array([r["contacts_ms"] for r in search]) / 1e3) / (ns @ ns))
    nc = np.array([r["contacts"] for r in contacts], float)
    tc = np.array([r["contacts_ms"] for r in contacts]) / 1e3
    tc = tc - s * np.array([r["particles"] for r in contacts], float)
    small = int(np.argmin(n))
    model = {"ns_per_particle": 1e9 * a, "ns_per_bond": 1e9 * b,
             "ns_per_particle_search": 1e9 * s,
             "ns_per_contact": 1e9 * float(nc @ tc / (nc @ nc)),
             "t0_us": 1e6 * float(bonded[small]["step_ms"] / 1e3 - a * n[small]
                                  - b * nb[small])}
    big = max(q["particles"] for q in frames)
    least = min(q["particles"] for q in frames)
    f = {(r["particles"], r["vtk_bond_lines"]): r for r in frames}
    per_p = ((f[big, False]["frame_ms"] - f[least, False]["frame_ms"])
             / (f[big, False]["particles"] - f[least, False]["particles"]))
    per_b = (f[big, True]["frame_ms"] - f[big, False]["frame_ms"]) / f[big, True]["bonds"]
    model["frame"] = {"ns_per_particle": 1e6 * per_p, "ns_per_bond": 1e6 * per_b,
                      "fixed_ms": f[least, False]["frame_ms"] - least * per_p}
    return model


def predict(model: dict, particles: int, bonds: int, contacts: int,
            contact_law: bool = True) -> float:
    """Model CPU time of a step on one thread (ms)."""
    per_p = model["ns_per_particle"] + (model["ns_per_particle_search"] if contact_law else 0)
    return 1e-6 * (per_p * particles + model["ns_per_bond"] * bonds
                   + model["ns_per_contact"] * contacts) + 1e-3 * model["t0_us"]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description="fit and check the cost model of a step")
    ap.add_argument("--out", default=str(HERE / "cost_model.json"))
    ap.add_argument("--quick", action="store_true", help="two sizes only")
    a = ap.parse_args(argv)
    sizes = (5000, 20000) if a.quick else (5000, 20000, 60000)
    load0 = os.getloadavg()
    numba.set_num_threads(1)
    res = {"bonded": bonded_rows(sizes), "search": search_rows(sizes[:2]),
           "contacts": contact_rows((5000, 20000)),
           "frames": frame_rows((5000, 20000)), "memory": memory_rows((20000, 100000))}
    res["model"] = fit(res["bonded"], res["search"], res["contacts"], res["frames"])
    res["validation"] = validation_rows()
    for r in res["validation"]:
        r["model_ms"] = predict(res["model"], r["particles"], r["bonds"], r["contacts"])
    m = [r for r in res["memory"] if "skipped" not in r]
    if len(m) == 2:
        d_rss = m[1]["rss_bytes"] - m[0]["rss_bytes"]
        res["memory_fit"] = {
            "particle_array_bytes_per_particle": m[1]["particle_array_bytes"] / m[1]["particles"],
            "bond_array_bytes_per_bond": m[1]["bond_array_bytes"] / m[1]["bonds"],
            "rss_bytes_per_particle_with_its_bonds": d_rss / (m[1]["particles"]
                                                              - m[0]["particles"]),
            "bonds_per_particle": m[1]["bonds"] / m[1]["particles"]}
    res["load_before_after"] = [list(load0), list(os.getloadavg())]
    Path(a.out).write_text(json.dumps(res, indent=1, default=str))
    print(json.dumps(res, indent=1, default=str))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
