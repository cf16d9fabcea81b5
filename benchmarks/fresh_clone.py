"""The main job as a new user meets it: ``python -m benchmarks.fresh_clone [--runs 2]``.

Clones this repository into a temporary folder and runs the README's main-job command
there (its first code line, or ``--command``; ``--rev`` checks another revision out
first), each ``&&`` part timed on its own, with
empty caches (a fresh ``NUMBA_CACHE_DIR``, ``DEM_CACHE``, ``DEM_LOOPS_DIR`` and
``XDG_CACHE_HOME``, so uv's package cache is empty too); then runs its last part (``dem
compress``) again (``--runs``) to time the next run, with the caches now warm, each run
split into its phases (:func:`benchmarks.next_run.phases`). Prints one JSON line per run
with the machine's load before and after. pip's own download cache is
the user's, as on a machine that has installed packages before; ``--no-pip-cache``
empties it too.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import tempfile
import time
from pathlib import Path

from benchmarks.next_run import phases

ROOT = Path(__file__).resolve().parents[1]


def readme_command(readme: Path = ROOT / "README.md") -> str:
    """The README's main-job command: its first indented code line."""
    for line in readme.read_text().splitlines():
        if line.startswith("    ") and "dem compress" in line:
            return line.strip()
    raise SystemExit(f"no main-job command (an indented line with 'dem compress') in {readme}")


def _timed(cmd: str, cwd: Path, env: dict) -> float:
    t = time.perf_counter()
    p = subprocess.run(cmd, cwd=cwd, env=env, shell=True, capture_output=True, text=True)
    if p.returncode:
        raise SystemExit(f"{cmd} failed:\n{p.stdout[-2000:]}\n{p.stderr[-2000:]}")
    return time.perf_counter() - t


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=2, help="dem compress runs (the first cold)")
    ap.add_argument("--command", default=None,
                    help="the main-job command to time (default: the README's)")
    ap.add_argument("--no-pip-cache", action="store_true")
    ap.add_argument("--rev", default=None,
                    help="check this revision out in the clone (default: the branch's head)")
    a = ap.parse_args(argv)
    command = a.command or readme_command()
    parts = [c.strip() for c in command.split("&&")]
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        caches = tmp / "caches"
        env = {k: v for k, v in os.environ.items()
               if not k.startswith(("NUMBA_", "DEM_", "UV_", "VIRTUAL_ENV"))}
        env.update(NUMBA_CACHE_DIR=str(caches / "numba"), DEM_CACHE=str(caches / "dem"),
                   DEM_LOOPS_DIR=str(caches / "loops"), XDG_CACHE_HOME=str(caches / "xdg"),
                   MPLBACKEND="Agg")
        if a.no_pip_cache:
            env["PIP_NO_CACHE_DIR"] = "1"
        clone = tmp / "dem"
        load0 = os.getloadavg()[0]
        t_clone = _timed(f"git clone -q {ROOT} {clone}", tmp, env)
        if a.rev:
            _timed(f"git checkout -q {a.rev}", clone, env)
        setup = {part: round(_timed(part, clone, env), 1) for part in parts[:-1]}
        for k in range(a.runs):
            split = phases(parts[-1], str(clone), env)  # each printed line timestamped
            t_run = split.pop("total_s")
            row = {"run": k + 1, "dem_compress_s": round(t_run, 1), "phases_s": split,
                   "load_before": load0, "load_after": os.getloadavg()[0],
                   "cores": os.cpu_count()}
            if k == 0:
                rev = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=clone,
                                     capture_output=True, text=True).stdout.strip()
                row.update(command=command, rev=rev, clone_s=round(t_clone, 1), setup_s=setup,
                           total_s=round(t_clone + sum(setup.values()) + t_run, 1))
            print(json.dumps(row), flush=True)
            load0 = os.getloadavg()[0]
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
