"""Case G's quoted tables as the commands a user runs make them: ``dem compress --seeds 5``
(50 x 100 mm), ``dem compress --full --seeds 5`` (100 x 200 mm) and ``dem compress
--bond-models tbbm,edem,parallel_bond``, each in a fresh process with its own empty
specimen cache (so the packing is made as on a fresh machine), without the recording
(which changes no result). The rows they write (``bulk_properties.csv``,
``bond_models.csv``) go into the benchmarks' ``case_g`` section; README and docs/lab.md
quote the tables :mod:`dem.lab.seed_tables` and :func:`dem.lab.compare.markdown_table`
render from them, and ``tests/test_quoted_tables.py`` holds the two to each other.

    python -m benchmarks.run --only case_g      # about 20 minutes on two cores
"""

from __future__ import annotations

import csv
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
#: the commands, as ``dem`` arguments, and the table file each writes
RUNS = {"small": (["compress", "--seeds", "5", "--no-record"], "bulk_properties.csv"),
        "thesis_size": (["compress", "--full", "--seeds", "5", "--no-record"],
                        "bulk_properties.csv"),
        "bond_models": (["compress", "--bond-models", "tbbm,edem,parallel_bond"],
                        "bond_models.csv")}


def _number(v: str):
    try:
        f = float(v)
    except ValueError:
        return v
    return int(f) if f.is_integer() and "." not in v and "e" not in v.lower() else f


def run_command(args: list[str], table: str) -> dict:
    """``dem ARGS --out TMP --cache TMP2`` in a fresh process: its table's rows, its wall
    seconds and the command as a user types it."""
    with tempfile.TemporaryDirectory() as tmp:
        out, cache = Path(tmp) / "out", Path(tmp) / "cache"
        code = "import sys; from dem.cli import main; sys.exit(main(sys.argv[1:]))"
        t = time.perf_counter()
        p = subprocess.run([sys.executable, "-c", code, *args, "--out", str(out),
                            "--cache", str(cache)], cwd=ROOT, capture_output=True, text=True,
                           env={**os.environ, "PYTHONPATH": str(ROOT)})
        wall = time.perf_counter() - t
        if p.returncode:
            raise RuntimeError(f"dem {' '.join(args)}: exit status {p.returncode}\n"
                               f"{p.stderr[-2000:]}")
        with open(out / table, newline="") as fh:
            rows = [{k: _number(v) for k, v in r.items()} for r in csv.DictReader(fh)]
    return {"command": "dem " + " ".join(args), "wall_s": round(wall, 1), "rows": rows}


def bench_case_g(quick: bool) -> dict:
    """Each command of :data:`RUNS` (with ``quick``, only the small specimen's, two
    seeds): ``{name: rows}`` and ``commands``, each command with its wall seconds."""
    runs = {"small": (["2" if a == "5" else a for a in RUNS["small"][0]], RUNS["small"][1])
            } if quick else RUNS
    out, commands = {}, []
    for name, (args, table) in runs.items():
        r = run_command(args, table)
        out[name] = r["rows"]
        commands.append({"table": name, "command": r["command"], "wall_s": r["wall_s"]})
    out["commands"] = commands
    return out
