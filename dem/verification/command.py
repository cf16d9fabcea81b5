"""``dem verify``: run the verification cases and print the thesis-style table."""

from __future__ import annotations

import argparse
import json
import sys
import time


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--case", action="append", choices=["A", "B", "C", "D", "E", "F", "LR", "INV"],
                   help="run only these cases (repeatable)")
    p.add_argument("--full", action="store_true",
                   help="every load and grid dynamically, as in the thesis' tables (minutes)")
    p.add_argument("--json", action="store_true", help="machine-readable output")


def main(args) -> int:
    from .report import format_table
    from .suite import run

    t0 = time.perf_counter()
    rows = run(args.case, args.full)
    elapsed = time.perf_counter() - t0
    failed = [r for r in rows if not r.passed]
    if args.json:
        json.dump({"rows": [r.as_dict() for r in rows], "passed": not failed,
                   "seconds": elapsed}, sys.stdout, indent=1)
        print()
    else:
        print(format_table(rows))
        print(f"\n{len(rows) - len(failed)} passed, {len(failed)} failed ({elapsed:.1f} s)")
    return 1 if failed else 0
