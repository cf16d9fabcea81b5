"""Where a warm run of the main job spends its time: ``python -m benchmarks.next_run``.

Runs ``dem compress`` (the specimen and the compiled kernels cached already: run it once
before) ``--runs`` times in this environment and timestamps each line it prints, so that
the run splits into its phases: starting and importing up to the specimen read from the
cache, building the test (bonds, plates, the first kernels loaded), the crush (its first
1,000 steps apart: they load the remaining kernels from numba's cache), the outputs
(figures, tables, the end of the recording) and the exit. Prints one JSON line per run
with the machine's load before and after.

``--stages`` instead crushes the main job's specimen in this process twice, without and
with the recording and the bond orientation at the peak (what ``dem compress`` adds),
each stage of the step timed over the whole crush (:attr:`dem.Simulation.profile_stages`):
where the crush's own time goes, as the bonds break and the contacts multiply.

``--against REV`` times the next run of this tree and of the commit ``REV`` (checked out
into a temporary git worktree, its own caches filled by one run first), alternated
``--runs`` times in this environment: a speed-up measured side by side.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time

#: phase -> the starts of the line that ends it (the crush: its last progress line)
MARKS = {"start, imports, specimen": ("specimen ready",), "build": ("seed 0: crushing",),
         "first 1000 steps": ("  loaded", "  compiled"), "crush": ("  step ",),
         "outputs": ("outputs in",)}


ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def one_run(out: str, tree: str = ROOT) -> dict:
    """Run ``dem compress --out out`` once from the source ``tree``; the seconds of each
    phase."""
    env = {**os.environ, "PYTHONPATH": tree}
    return phases([sys.executable, "-m", "dem.cli", "compress", "--out", out], cwd=tree,
                  env=env)


def against(rev: str, runs: int) -> None:
    """Alternate the next run of this tree and of commit ``rev``, printing each."""
    with tempfile.TemporaryDirectory() as tmp:
        other = os.path.join(tmp, "tree")
        subprocess.run(["git", "-C", ROOT, "worktree", "add", "--detach", "-q", other, rev],
                       check=True)
        try:
            trees = {"this": ROOT, rev: other}
            for name, tree in trees.items():  # fill each tree's caches (its own kernels)
                one_run(os.path.join(tmp, f"warm-{name}"), tree)
            for k in range(runs):
                for name, tree in trees.items():
                    before = os.getloadavg()[0]
                    row = one_run(os.path.join(tmp, f"{name}{k}"), tree)
                    print(json.dumps({"run": k + 1, "tree": name, **row,
                                      "load_before": round(before, 2),
                                      "load_after": round(os.getloadavg()[0], 2),
                                      "cores": os.cpu_count()}), flush=True)
        finally:
            subprocess.run(["git", "-C", ROOT, "worktree", "remove", "--force", other],
                           check=False)


def phases(command: list[str] | str, cwd: str | None = None, env: dict | None = None
           ) -> dict:
    """Run ``command`` (a ``dem compress``; a string runs in the shell), timestamping the
    lines it prints; the seconds of each phase of :data:`MARKS` and the total."""
    t0 = time.perf_counter()
    p = subprocess.Popen(command, stdout=subprocess.PIPE, text=True, bufsize=1, cwd=cwd,
                         env=env, shell=isinstance(command, str))
    seen: dict[str, float] = {}
    for line in p.stdout:
        for phase, marks in MARKS.items():
            if line.startswith(marks) and (phase not in seen or phase == "crush"):
                seen[phase] = time.perf_counter() - t0
    if p.wait():
        raise SystemExit(f"{command} failed (exit {p.returncode})")
    seen["exit"] = time.perf_counter() - t0
    row, last = {}, 0.0
    for phase in [*MARKS, "exit"]:
        if phase in seen:
            row[phase] = round(seen[phase] - last, 2)
            last = seen[phase]
    row["total_s"] = round(seen["exit"], 2)
    return row


def stages(record: bool, out: str) -> dict:
    """The main job's crush in this process, each stage's ms per step over all of it."""
    from dem.lab.compression import CompressionTest
    from dem.lab.diagnostics import OrientationAtPeak
    from dem.lab.parameters import BondedMaterial
    from dem.lab.reference import default_cache
    from dem.lab.specimens import small_cylinder
    from dem.lab.stopping import StopCriteria

    spec = small_cylinder(seed=1, cache=default_cache())
    test = CompressionTest(spec, BondedMaterial.reference(dt=2e-7, seed=0),
                           record=os.path.join(out, "seed0.rrd") if record else None)
    if record:
        test.sim.add_operation(OrientationAtPeak(lambda s: test.stress_now(s),
                                                 test.bonds), test.sample_every)
    sim = test.sim
    sim.profile_stages, sim.stage_times, sim.profiled_steps = True, {}, 0
    t0 = time.perf_counter()
    res = test.run(StopCriteria(post_peak=0.6, max_strain=0.004))
    wall = time.perf_counter() - t0
    steps = res.info["steps"]
    return {"recording": record, "steps": steps, "crush_s": round(wall, 2),
            "ms_per_step": round(1e3 * wall / steps, 4),
            **{r["stage"]: round(r["ms_per_step"], 4) for r in sim.profile()}}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--stages", action="store_true",
                    help="time the crush's stages in this process instead")
    ap.add_argument("--against", metavar="REV",
                    help="alternate with the next run of commit REV")
    args = ap.parse_args(argv)
    if args.against:
        against(args.against, args.runs)
        return 0
    if args.stages:
        with tempfile.TemporaryDirectory() as tmp:
            for record in (False, True):
                before = os.getloadavg()[0]
                row = stages(record, tmp)
                print(json.dumps({**row, "load_before": round(before, 2),
                                  "load_after": round(os.getloadavg()[0], 2)}), flush=True)
        return 0
    with tempfile.TemporaryDirectory() as tmp:
        for k in range(args.runs):
            before = os.getloadavg()[0]
            row = one_run(os.path.join(tmp, f"run{k}"))
            print(json.dumps({"run": k + 1, **row, "load_before": round(before, 2),
                              "load_after": round(os.getloadavg()[0], 2),
                              "cores": os.cpu_count()}), flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
