"""``dem verify``: run the verification cases and print the thesis-style table."""

from __future__ import annotations

import argparse
import json
import sys
import time


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--case", action="append",
                   choices=["A", "B", "C", "D", "E", "E2", "F", "LR", "INV"],
                   help="run only these cases (repeatable)")
    p.add_argument("--full", action="store_true",
                   help="every load and grid dynamically, as in the thesis' tables (minutes)")
    p.add_argument("--json", action="store_true", help="machine-readable output")


def main(args) -> int:
    from .report import format_header, format_row
    from .suite import run

    def streamed(name, rows, seconds):  # one case's rows as soon as it finishes
        print("\n".join(format_row(r) for r in rows), flush=True)

    def progress(name, rows, seconds):  # JSON goes to stdout at the end; progress to stderr
        print(f"case {name}: {len(rows)} rows, {sum(not r.passed for r in rows)} failed "
              f"({seconds:.1f} s)", file=sys.stderr, flush=True)

    t0 = time.perf_counter()
    if not args.json:
        print(format_header(), flush=True)
    rows = run(args.case, args.full, on_case=progress if args.json else streamed)
    elapsed = time.perf_counter() - t0
    failed = [r for r in rows if not r.passed]
    if args.json:
        json.dump({"rows": [r.as_dict() for r in rows], "passed": not failed,
                   "seconds": elapsed}, sys.stdout, indent=1)
        print()
    else:
        print(f"\n{len(rows) - len(failed)} passed, {len(failed)} failed ({elapsed:.1f} s)")
    return 1 if failed else 0
