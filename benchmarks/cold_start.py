"""What the first run compiles, kernel by kernel, and for how long.

Runs a command of the package (default: the main job, ``dem compress``) in a fresh
process with an empty numba cache, records numba's ``numba:compile`` events (each
dispatcher's compile time, nested compiles counted once, in the outermost), and prints
the kernels by their compile time with the total, beside the run's wall time. A second
run with the cache now filled shows what loading instead of compiling costs. What the
warm-up process of ``dem compress`` (:mod:`dem.lab.warmup`) compiles beside the packing is
not in the table (another process); its CPU time is printed beside the command's.

    python -m benchmarks.cold_start                  # dem compress, into a temp folder
    python -m benchmarks.cold_start --json out.json  # also the table as JSON
    python -m benchmarks.cold_start --no-warm-up     # every kernel compiled in the command
    python -m benchmarks.cold_start --against REV    # alternated with commit REV, cold

``--against`` runs ``--command`` cold (empty caches each time) from this tree and from a
git worktree of ``REV``, ``--runs`` rounds, each tree first in every other round (a run
right after another one was seen to be faster), one JSON line per run.

The conditions (cores, load average) are printed with the figures.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

#: run in the child: install a numba compile-event listener, then run the CLI
CHILD = r"""
import json, resource, sys, time
from numba.core import event

class Times(event.Listener):
    def __init__(self):
        self.depth, self.start, self.rows = 0, {}, []
    def on_start(self, ev):
        self.depth += 1
        self.start[id(ev.data["dispatcher"])] = (time.perf_counter(), time.thread_time(),
                                                 self.depth)
    def on_end(self, ev):
        d = ev.data["dispatcher"]
        t0, c0, depth = self.start.pop(id(d), (time.perf_counter(), time.thread_time(),
                                               self.depth))
        self.depth -= 1
        py = d.py_func
        self.rows.append({"kernel": f"{py.__module__}.{py.__qualname__}",
                          "seconds": time.perf_counter() - t0,
                          "cpu_s": time.thread_time() - c0, "depth": depth})

times = Times()
event.register("numba:compile", times)
from dem.cli import main
t0 = time.perf_counter()
c0 = time.process_time()
rc = main(sys.argv[2:])
wall = time.perf_counter() - t0
with open(sys.argv[1], "w") as fh:
    kids = resource.getrusage(resource.RUSAGE_CHILDREN)  # the warm-up (dem.lab.warmup)
    json.dump({"rc": rc, "wall_s": wall, "cpu_s": time.process_time() - c0,
               "children_cpu_s": kids.ru_utime + kids.ru_stime, "compiles": times.rows}, fh)
"""


ROOT = Path(__file__).resolve().parents[1]


def run(args: list[str], cache: Path, out: Path, warm_up: bool = True,
        tree: Path | None = None) -> dict:
    """Run ``dem args`` in a fresh process with numba's cache in ``cache``, from the
    source ``tree`` (default: this one); its compiles, wall and CPU seconds."""
    env = {**os.environ, "NUMBA_CACHE_DIR": str(cache), "MPLBACKEND": "Agg",
           "DEM_WARM_UP": "1" if warm_up else "0"}
    if tree is not None:
        env["PYTHONPATH"] = str(tree)  # the warm-up's processes inherit it
    t0 = time.perf_counter()
    # from the tree's root: ``-c`` puts the working folder first on the path
    subprocess.run([sys.executable, "-c", CHILD, str(out), *args], env=env, check=True,
                   stdout=subprocess.DEVNULL, cwd=tree or ROOT)
    res = json.loads(out.read_text())
    res["process_s"] = time.perf_counter() - t0
    return res


def table(res: dict, top: int = 25) -> list[dict]:
    """Outermost compiles summed per kernel (wall and CPU seconds of the compiling
    thread), longest CPU time first."""
    per: dict[str, list[float]] = {}
    for r in res["compiles"]:
        if r["depth"] == 1:
            row = per.setdefault(r["kernel"], [0.0, 0.0])
            row[0] += r["seconds"]
            row[1] += r.get("cpu_s", r["seconds"])
    rows = [{"kernel": k, "seconds": w, "cpu_s": c}
            for k, (w, c) in sorted(per.items(), key=lambda kv: -kv[1][1])]
    return rows[:top] if top else rows


def against(rev: str, runs: int, command: str, warm_up: bool) -> None:
    """Alternate cold runs of ``dem command`` (empty caches each: the packing and every
    compile) from this tree and from commit ``rev`` (a temporary git worktree), printing
    one JSON line per run."""
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        other = tmp / "tree"
        subprocess.run(["git", "-C", str(ROOT), "worktree", "add", "--detach", "-q",
                        str(other), rev], check=True)
        try:
            trees = [("this", ROOT), (rev, other)]
            for k in range(runs):  # in turn first: a run after another can be faster
                for name, tree in (trees if k % 2 == 0 else trees[::-1]):
                    d = tmp / f"{name}{k}"
                    args = [*command.split(), "--out", str(d / "out")]
                    if "compress" in args and "--cache" not in args:
                        args += ["--cache", str(d / "specimens")]
                    before = os.getloadavg()[0]
                    res = run(args, d / "numba", tmp / "res.json", warm_up, tree)
                    print(json.dumps({"run": k + 1, "tree": name, "command": command,
                                      "cold_s": round(res["process_s"], 2),
                                      "load_before": round(before, 2),
                                      "load_after": round(os.getloadavg()[0], 2),
                                      "cores": os.cpu_count()}), flush=True)
        finally:
            subprocess.run(["git", "-C", str(ROOT), "worktree", "remove", "--force",
                            str(other)], check=False)


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--command", default="compress --no-record",
                   help="the dem command line to time")
    p.add_argument("--json", default=None, help="write the results as JSON here")
    p.add_argument("--top", type=int, default=25, help="kernels to list")
    p.add_argument("--no-warm-up", action="store_true",
                   help="compile every kernel in the command (DEM_WARM_UP=0): the full table")
    p.add_argument("--numba-cache", default=None,
                   help="an empty folder for numba's cache, kept afterwards (default: a temp one)")
    p.add_argument("--against", default=None, metavar="REV",
                   help="instead, alternate cold runs of this tree and of commit REV")
    p.add_argument("--runs", type=int, default=3, help="rounds of --against")
    a = p.parse_args()
    if a.against:
        against(a.against, a.runs, a.command, not a.no_warm_up)
        return 0
    load = os.getloadavg()
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        args = [*a.command.split(), "--out", str(tmp / "out")]
        if "compress" in args and "--cache" not in args:
            args += ["--cache", str(tmp / "specimens")]  # the cold run packs, as a new user's
        cache = Path(a.numba_cache) if a.numba_cache else tmp / "numba"
        cold = run(args, cache, tmp / "cold.json", not a.no_warm_up)
        warm = run(args, cache, tmp / "warm.json", not a.no_warm_up)
    rows = table(cold, a.top)
    total = sum(r["seconds"] for r in table(cold, 0))
    total_cpu = sum(r["cpu_s"] for r in table(cold, 0))
    print(f"dem {a.command}: cold {cold['wall_s']:.1f} s in the command "
          f"({cold['process_s']:.1f} s with the interpreter; {cold.get('cpu_s', 0):.1f} CPU s "
          f"in the command, {cold.get('children_cpu_s', 0):.1f} in the warm-up process), of "
          f"which compiling in the command {total:.1f} s ({total_cpu:.1f} CPU s) in "
          f"{len(table(cold, 0))} kernels; warm {warm['wall_s']:.1f} s "
          f"({warm.get('cpu_s', 0):.1f} CPU s; cache loaded, "
          f"{sum(r['seconds'] for r in table(warm, 0)):.1f} s compiling)")
    print(f"conditions: {os.cpu_count()} cores, load average {load[0]:.2f} at the start, "
          f"{os.getloadavg()[0]:.2f} at the end")
    print("     wall    CPU  kernel (outermost compile, nested ones included)")
    for r in rows:
        print(f"  {r['seconds']:7.2f} {r['cpu_s']:6.2f}  {r['kernel']}")
    if a.json:
        Path(a.json).write_text(json.dumps({"cold": cold, "warm": warm, "load": load,
                                            "table": table(cold, 0)}, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
