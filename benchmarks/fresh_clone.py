"""The main job as a new user meets it: ``python -m benchmarks.fresh_clone [--runs 2]``.

Clones this repository into a temporary folder, runs the README's main-job command there
(venv, ``pip install -e .``, ``dem compress``) with empty package caches (a fresh
``NUMBA_CACHE_DIR``, ``DEM_CACHE``, ``DEM_LOOPS_DIR`` and ``XDG_CACHE_HOME``), and times
each phase; then runs ``dem compress`` again (``--runs``) to time the next run, with the
caches now warm. Prints one JSON line per run with the machine's load before and after.
pip's own download cache is the user's, as on a machine that has installed packages
before; ``--no-pip-cache`` empties it too.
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

ROOT = Path(__file__).resolve().parents[1]


def _timed(cmd: list[str], cwd: Path, env: dict) -> float:
    t = time.perf_counter()
    p = subprocess.run(cmd, cwd=cwd, env=env, capture_output=True, text=True)
    if p.returncode:
        raise SystemExit(f"{' '.join(cmd)} failed:\n{p.stdout[-2000:]}\n{p.stderr[-2000:]}")
    return time.perf_counter() - t


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=2, help="dem compress runs (the first cold)")
    ap.add_argument("--no-pip-cache", action="store_true")
    ap.add_argument("--pip-no-compile", action="store_true",
                    help="pip install --no-compile (no byte-compiling of what it installs)")
    a = ap.parse_args(argv)
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        caches = tmp / "caches"
        env = {k: v for k, v in os.environ.items() if not k.startswith(("NUMBA_", "DEM_"))}
        env.update(NUMBA_CACHE_DIR=str(caches / "numba"), DEM_CACHE=str(caches / "dem"),
                   DEM_LOOPS_DIR=str(caches / "loops"), XDG_CACHE_HOME=str(caches / "xdg"),
                   MPLBACKEND="Agg")
        if a.no_pip_cache:
            env["PIP_NO_CACHE_DIR"] = "1"
        clone = tmp / "dem"
        load0 = os.getloadavg()[0]
        t_clone = _timed(["git", "clone", "-q", str(ROOT), str(clone)], tmp, env)
        t_venv = _timed([sys.executable, "-m", "venv", ".venv"], clone, env)
        no_compile = ["--no-compile"] if a.pip_no_compile else []
        t_pip = _timed([".venv/bin/pip", "install", "-q", *no_compile, "-e", "."], clone, env)
        for k in range(a.runs):
            t_run = _timed([".venv/bin/dem", "compress"], clone, env)
            row = {"run": k + 1, "dem_compress_s": round(t_run, 1), "load_before": load0,
                   "load_after": os.getloadavg()[0], "cores": os.cpu_count()}
            if k == 0:
                row.update(clone_s=round(t_clone, 1), venv_s=round(t_venv, 1),
                           pip_no_compile=a.pip_no_compile,
                           pip_install_s=round(t_pip, 1),
                           total_s=round(t_clone + t_venv + t_pip + t_run, 1))
            print(json.dumps(row), flush=True)
            load0 = os.getloadavg()[0]
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
