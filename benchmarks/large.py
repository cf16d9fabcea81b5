"""The 200 x 400 mm cylinder end to end: pack, bond, crush to 0.8 f_c after the peak.

Each specimen runs in a fresh process on two numba threads (its peak memory is that
process's): collective rearrangement with the thesis' radii (1.28-3.02 mm), the
reference material (case G, dt 1e-7 s, strain rate 1 /s, eta 1.2), the crush stopped
when the stress has fallen below 0.8 f_c after the peak; no recording. The thesis-size
cylinder (100 x 200 mm) runs the same way beside it, so that the size effect on the bulk
properties is measured on the same code and seed.

Reported per specimen: wall seconds of packing, of building the scene (bonds, contacts,
plates) and of the crush, with the total; steps and steps per second; peak resident
memory, and the bytes per particle and per bond of the particle state's and the bond
law's arrays (and, from the two sizes, what each further particle adds to the peak);
the bulk properties (f_c, eps_c, E_c(0.4), nu(0.4), broken bonds).

    python -m benchmarks.large                 # both specimens (about half an hour)
    python -m benchmarks.large --only 200      # the large one alone
    python -m benchmarks.large --tiled-memory [OLD_TREE]   # peak memory only, no packing
    python -m benchmarks.run --only large      # the same, into benchmarks/results.*
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
from pathlib import Path

HERE = Path(__file__).parent

#: run in the child: one specimen, pack to crush, one JSON line at the end
CHILD = r"""
import json, sys, time
import numba
from benchmarks.cost_model import arrays_bytes
from benchmarks.memory import peak_mib
from dem.lab.compression import CompressionTest
from dem.lab.parameters import BondedMaterial
from dem.lab.stopping import StopCriteria
from dem.packing import CollectiveRearrangement, CylinderMould

diameter, seed = float(sys.argv[1]), int(sys.argv[2])
say = lambda s: print(s, file=sys.stderr, flush=True)
t0 = time.perf_counter()
packing = CollectiveRearrangement(1.28e-3, 3.02e-3).pack(
    CylinderMould(diameter, 2 * diameter), seed=seed)
t_pack = time.perf_counter() - t0
say(f"packed {packing.n} particles in {t_pack:.1f} s")
t1 = time.perf_counter()
test = CompressionTest(packing, BondedMaterial.reference(dt=1e-7))
t_build = time.perf_counter() - t1
say(f"built the scene ({test.n_bonds0} bonds) in {t_build:.1f} s")
law = test.bonds
state_bytes = arrays_bytes(test.sim.state, test.sim.state.n)
bond_bytes = arrays_bytes(law, law.n_bonds)
t2 = time.perf_counter()
res = test.run(StopCriteria(post_peak=0.8), progress=say, progress_every=60.0)
t_crush = time.perf_counter() - t2
b = res.bulk
print(json.dumps({
    "particles": packing.n, "bonds": test.n_bonds0, "porosity": packing.report.porosity,
    "bonds_per_particle": 2 * test.n_bonds0 / packing.n,
    "pack_s": t_pack, "build_s": t_build, "crush_s": t_crush,
    "total_s": time.perf_counter() - t0, "steps": res.info["steps"],
    "steps_per_s": res.info["steps"] / t_crush, "ms_per_step": 1e3 * t_crush / res.info["steps"],
    "peak_rss_MiB": peak_mib(), "particle_bytes_each": state_bytes / packing.n,
    "bond_bytes_each": bond_bytes / max(law.n_bonds, 1),
    "f_c_MPa": b.f_c / 1e6, "eps_c": b.eps_c, "E_c04_GPa": b.E_c04 / 1e9, "nu04": b.nu04,
    "broken_peak_pct": 100 * b.broken_peak, "stopped": res.info["stopped"],
    "threads": numba.get_num_threads()}))
"""

#: targets of the large specimen (two cores)
TARGET_TOTAL_S = 20 * 60.0
TARGET_PEAK_MIB = 8 * 1024.0


def run_specimen(diameter: float, seed: int = 1, threads: int = 2,
                 timeout: float = 3 * 3600) -> dict:
    """One specimen of ``diameter`` (m), pack to crush, in a fresh process; its row, or
    why there is none. The child's progress goes to this process's stderr."""
    env = dict(os.environ, NUMBA_NUM_THREADS=str(threads))
    head = {"specimen": f"{round(1e3 * diameter)} x {round(2e3 * diameter)} mm",
            "seed": seed}
    try:
        p = subprocess.run([sys.executable, "-c", CHILD, str(diameter), str(seed)],
                           stdout=subprocess.PIPE, text=True, timeout=timeout,
                           cwd=HERE.parent, env=env)
    except subprocess.TimeoutExpired:
        return {**head, "skipped": f"over {timeout:.0f} s"}
    line = [x for x in p.stdout.splitlines() if x.startswith("{")]
    if p.returncode or not line:
        return {**head, "skipped": f"exit status {p.returncode}"}
    return {**head, **json.loads(line[-1])}


def bench_large(quick: bool, diameters: tuple[float, ...] = (0.2, 0.1)) -> dict:
    """The 200 x 400 mm cylinder and the thesis-size one beside it (``quick``: the thesis
    size alone), with the targets and the large one's bulk properties over the thesis
    size's (the size effect)."""
    rows = [run_specimen(d) for d in ((0.1,) if quick else diameters)]
    out: dict = {"rows": rows, "targets": {"total_s": TARGET_TOTAL_S,
                                           "peak_rss_MiB": TARGET_PEAK_MIB}}
    big = next((r for r in rows if r["specimen"].startswith("200") and "skipped" not in r),
               None)
    ref = next((r for r in rows if r["specimen"].startswith("100") and "skipped" not in r),
               None)
    if big and ref:
        out["size_effect"] = {k: big[k] / ref[k] for k in
                              ("f_c_MPa", "eps_c", "E_c04_GPa", "nu04", "porosity",
                               "bonds_per_particle")}
        # what a further particle (with its bonds) adds to the peak, between the two sizes
        out["peak_bytes_per_added_particle"] = (
            (big["peak_rss_MiB"] - ref["peak_rss_MiB"]) * 2**20
            / (big["particles"] - ref["particles"]))
    return out


#: run in the child: the thesis-size packing tiled 2 x 2 x 2 (no packing to wait for), the
#: compression scene built on it and run 100 steps; the peak memory after each
TILED = r"""
import json, sys
import numpy as np
from benchmarks.memory import peak_mib
from dem.lab.compression import CompressionTest
from dem.lab.parameters import BondedMaterial
from dem.lab.reference import default_cache
from dem.lab.specimens import reference_cylinder
from dem.packing import BoxMould
from dem.packing.base import Packing
spec = reference_cylinder(seed=1, cache=default_cache())
shift = [np.array([a * 0.1, b * 0.1, c * 0.2]) for a in (0, 1) for b in (0, 1) for c in (0, 1)]
pos = np.ascontiguousarray(np.concatenate([spec.positions + s for s in shift]))
packing = Packing(pos, np.tile(spec.radii, 8), BoxMould.from_size((0.2, 0.2, 0.4)), report=None)
test = CompressionTest(packing, BondedMaterial.reference(dt=1e-7), area=0.04)
built = peak_mib()
test.sim.run(100)
print(json.dumps({"particles": test.sim.state.n, "bonds": test.n_bonds0,
                  "peak_after_build_MiB": built, "peak_after_100_steps_MiB": peak_mib()}))
"""


def tiled_memory(tree: str | None = None) -> dict:
    """Peak memory of the compression scene on the thesis-size packing tiled 2 x 2 x 2
    (about the 200 x 400 mm cylinder's particles and bonds, without packing it), in a
    fresh process of this tree or of source tree ``tree``."""
    from benchmarks.child import child_json

    root = str(Path(tree).resolve()) if tree else str(HERE.parent)
    return {"tree": root, **child_json(TILED, tree=root, env={"NUMBA_NUM_THREADS": "1"})}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--only", choices=("100", "200"), help="one specimen (its diameter, mm)")
    ap.add_argument("--tiled-memory", nargs="*", metavar="TREE",
                    help="only the peak memory of the 2 x 2 x 2 tiled thesis packing, in this "
                         "tree and in each source TREE given")
    a = ap.parse_args(argv)
    if a.tiled_memory is not None:
        for tree in [None, *a.tiled_memory]:
            print(json.dumps(tiled_memory(tree)), flush=True)
        return 0
    diameters = {"100": (0.1,), "200": (0.2,), None: (0.2, 0.1)}[a.only]
    print(json.dumps(bench_large(False, diameters), indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
