"""The tables README and docs/lab.md quote, as the commands a user runs make them, each
in a fresh process with its own empty specimen cache (so the packing is made as on a
fresh machine):

- ``case_g``: ``dem compress --seeds 5`` (50 x 100 mm), ``dem compress --full --seeds
  5`` (100 x 200 mm), both without the recording (which changes no result), and ``dem
  compress --bond-models tbbm,edem,parallel_bond``;
- ``case_h``: ``python examples/calibration.py`` (the thesis relations, refined, for
  the 10, 55 and 100 MPa targets);
- ``frp``: ``python examples/frp_single_shear.py`` on its quick and its default block,
  ``--quick --sensitivity``, and the quick block pulled at 20 and 50 mm/s;
- ``load_share``: ``python -m benchmarks.load_share`` (what share of the axial load the
  contacts carry) on the studies' reference run at both sizes, and on the small one with
  a particle friction of 0.1 and with E_p 10 GPa, one numba thread each, on the
  specimens of the studies' records (packed again where absent).

The rows they write (``bulk_properties.csv``, ``bond_models.csv``, ``calibration.csv``,
``summary.json``, ``sensitivity.csv``) go into the benchmarks' sections; README and
docs/lab.md quote the tables :mod:`dem.lab.seed_tables`,
:func:`dem.lab.compare.markdown_table`, :func:`dem.lab.calibration.markdown_table` and
the FRP example's ``markdown_runs`` and ``markdown_sensitivity`` render from them, and
``tests/test_quoted_tables.py`` holds the two to each other.

    python -m benchmarks.run --only case_g,case_h,frp    # about 30 minutes on two cores
    python -m benchmarks.run --only load_share           # about 6 minutes, one core
"""

from __future__ import annotations

import csv
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
#: per table: the command (``dem`` arguments, or a script and its arguments) and the
#: table file it writes into its ``--out``
CASE_G = {"small": (["dem", "compress", "--seeds", "5", "--no-record"], "bulk_properties.csv"),
          "thesis_size": (["dem", "compress", "--full", "--seeds", "5", "--no-record"],
                          "bulk_properties.csv"),
          "bond_models": (["dem", "compress", "--bond-models", "tbbm,edem,parallel_bond"],
                          "bond_models.csv")}
CASE_H = {"calibration": (["python", "examples/calibration.py"], "calibration.csv")}
FRP = {"quick": (["python", "examples/frp_single_shear.py", "--quick"], "summary.json"),
       "default": (["python", "examples/frp_single_shear.py"], "summary.json"),
       "sensitivity": (["python", "examples/frp_single_shear.py", "--quick",
                        "--sensitivity"], "sensitivity.csv"),
       "quick_20_mm_s": (["python", "examples/frp_single_shear.py", "--quick", "--speed",
                          "0.02"], "summary.json"),
       "quick_50_mm_s": (["python", "examples/frp_single_shear.py", "--quick", "--speed",
                          "0.05"], "summary.json")}


def _number(v: str):
    try:
        f = float(v)
    except ValueError:
        return v
    return int(f) if f.is_integer() and "." not in v and "e" not in v.lower() else f


def run_command(command: list[str], table: str) -> dict:
    """``command`` (``dem ...`` or ``python SCRIPT ...``) with ``--out`` a fresh folder and
    an empty specimen cache (``--cache`` for ``dem``, ``$DEM_CACHE`` for a script) in a
    fresh process: its table's rows, its wall seconds and the command as typed."""
    with tempfile.TemporaryDirectory() as tmp:
        out, cache = Path(tmp) / "out", Path(tmp) / "cache"
        if command[0] == "dem":
            argv = [sys.executable, "-c", "import sys; from dem.cli import main; "
                    "sys.exit(main(sys.argv[1:]))", *command[1:], "--out", str(out),
                    "--cache", str(cache)]
        else:
            argv = [sys.executable, *command[1:], "--out", str(out)]
        t = time.perf_counter()
        p = subprocess.run(argv, cwd=ROOT, capture_output=True, text=True,
                           env={**os.environ, "PYTHONPATH": str(ROOT), "DEM_CACHE": str(cache)})
        wall = time.perf_counter() - t
        if p.returncode:
            raise RuntimeError(f"{' '.join(command)}: exit status {p.returncode}\n"
                               f"{p.stderr[-2000:]}")
        if table.endswith(".json"):
            rows = json.loads((out / table).read_text())
        else:
            with open(out / table, newline="") as fh:
                rows = [{k: _number(v) for k, v in r.items()} for r in csv.DictReader(fh)]
    return {"command": " ".join(command), "wall_s": round(wall, 1), "rows": rows}


def _section(runs: dict) -> dict:
    out, commands = {}, []
    for name, (command, table) in runs.items():
        r = run_command(command, table)
        out[name] = r["rows"]
        commands.append({"table": name, "command": r["command"], "wall_s": r["wall_s"]})
    out["commands"] = commands
    return out


def bench_case_g(quick: bool) -> dict:
    """Case G's tables (with ``quick``, only the small specimen's, two seeds):
    ``{name: rows}`` and ``commands``, each command with its wall seconds."""
    if quick:
        command, table = CASE_G["small"]
        return _section({"small": (["2" if a == "5" else a for a in command], table)})
    return _section(CASE_G)


def bench_case_h(quick: bool) -> dict:
    """The calibration's table (the same run with ``quick``: the example has no smaller
    form)."""
    return _section(CASE_H)


def bench_frp(quick: bool) -> dict:
    """The FRP single-shear example's tables (``quick``: its quick block alone)."""
    return _section({"quick": FRP["quick"]} if quick else FRP)


#: the load-share runs: name -> ``benchmarks.load_share`` arguments
LOAD_SHARE = {"small": ["--size", "small"],
              "small_mu_pp_0.1": ["--size", "small", "--changes", "mu_pp=0.1"],
              "small_E_p_10": ["--size", "small", "--changes", "E_p=1e10"],
              "thesis": ["--size", "thesis"]}


def bench_load_share(quick: bool) -> dict:
    """Each :data:`LOAD_SHARE` run's JSON line (``quick``: the small reference alone),
    with the command and its wall seconds."""
    out, commands = {}, []
    for name, args in ({"small": LOAD_SHARE["small"]} if quick else LOAD_SHARE).items():
        argv = ["-m", "benchmarks.load_share", *args, "--cache", "docs/studies/records"]
        t = time.perf_counter()
        p = subprocess.run([sys.executable, *argv], cwd=ROOT, capture_output=True, text=True,
                           env={**os.environ, "PYTHONPATH": str(ROOT), "NUMBA_NUM_THREADS": "1"})
        if p.returncode:
            raise RuntimeError(f"load_share {' '.join(args)}: exit status {p.returncode}\n"
                               f"{p.stderr[-2000:]}")
        out[name] = json.loads(p.stdout.strip().splitlines()[-1])
        commands.append({"run": name, "command": "python " + " ".join(argv),
                         "wall_s": round(time.perf_counter() - t, 1)})
    out["commands"] = commands
    return out
