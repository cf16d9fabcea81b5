"""The same scenes timed in two source trees, side by side: ``python -m
benchmarks.compare_trees OLD_TREE [--rounds 3] [--threads 1,2]``.

For a refactor that must change no result and lose no speed: each scene runs in a fresh
process per tree (``PYTHONPATH`` set to the tree), the trees alternated over the rounds,
best of each; the final particle positions are hashed so a result that changed by a bit
shows. Scenes: the 20,000-sphere TBBM-bonded fcc cylinder of :mod:`benchmarks.scenes`
(bonds only), the compression scene on the 50 x 100 mm specimen (TBBM, Hertz-Mindlin,
two plates) and ``reference``, the thesis-size 100 x 200 mm cylinder of case G at dt
1e-7 s; the specimens are packed by the current tree and saved, so both trees crush the
same packing.
"""

from __future__ import annotations

import argparse
import json
import tempfile
from pathlib import Path

from benchmarks.child import child_json

HERE = Path(__file__).resolve().parent

PROBE = """
import hashlib, json, sys, time
import numba
numba.set_num_threads({threads})
scene, steps = {scene!r}, {steps}
if scene == "lattice":
    from benchmarks.scenes import bonded_specimen
    sim, law = bonded_specimen(20000)
elif scene == "reference":
    from dem.lab import BondedMaterial, CompressionTest
    sim = CompressionTest({reference!r}, BondedMaterial.reference(dt=1e-7)).sim
else:
    from dem.lab import BondedMaterial, CompressionTest
    sim = CompressionTest({specimen!r}, BondedMaterial.reference(dt=2e-7)).sim
sim.run(50)  # compile, and leave the first steps out
best = float("inf")
for _ in range(3):
    t = time.perf_counter()
    sim.run(steps)
    best = min(best, (time.perf_counter() - t) / steps)
print(json.dumps({{"ms_per_step": 1e3 * best, "n": int(sim.state.n),
                  "pos_sha1": hashlib.sha1(sim.state.pos.tobytes()).hexdigest()}}))
"""


def probe(tree: Path, scene: str, threads: int, steps: int, specimen: str,
          reference: str = "") -> dict:
    code = PROBE.format(threads=threads, scene=scene, steps=steps, specimen=specimen,
                        reference=reference)
    return child_json(code, tree=tree, env={"NUMBA_CACHE_DIR": str(tree / ".numba_cache")},
                      timeout=1800)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("old", type=Path, help="the other source tree (e.g. a git worktree)")
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--threads", default="1,2")
    ap.add_argument("--steps", type=int, default=200)
    ap.add_argument("--scenes", default="lattice,compression")
    a = ap.parse_args(argv)
    new = HERE.parent
    from dem.lab.specimens import small_cylinder

    tmp = Path(tempfile.mkdtemp())
    specimen = str(tmp / "specimen.npz")
    small_cylinder(seed=1).save(specimen)
    reference = ""
    if "reference" in a.scenes.split(","):
        from dem.lab.reference import default_cache
        from dem.lab.specimens import reference_cylinder

        reference = str(tmp / "reference.npz")
        reference_cylinder(seed=1, cache=default_cache()).save(reference)
    rows = []
    for scene in a.scenes.split(","):
        for th in (int(t) for t in a.threads.split(",")):
            got: dict = {"old": [], "new": []}
            for _ in range(a.rounds):
                for name, tree in (("old", a.old.resolve()), ("new", new)):
                    got[name].append(probe(tree, scene, th, a.steps, specimen, reference))
            o = min(r["ms_per_step"] for r in got["old"])
            n = min(r["ms_per_step"] for r in got["new"])
            same = {r["pos_sha1"] for r in got["old"]} == {r["pos_sha1"] for r in got["new"]}
            rows.append({"scene": scene, "particles": got["new"][0]["n"], "threads": th,
                         "old_ms_per_step": o, "new_ms_per_step": n, "new_over_old": n / o,
                         "positions_identical": same})
            print(json.dumps(rows[-1]), flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
