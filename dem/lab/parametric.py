"""Parametric studies: one compression scene over a grid of parameter values (thesis Ch. 5).

:func:`parametric_study` runs every combination (``mode="grid"``) or every value of one
parameter at a time with the rest at the base values (``mode="one_at_a_time"``, the
thesis' Chapter 5 design) in a local process pool, and gathers the bulk properties
in one table. A run that fails (an unstable time step, a bad value) becomes a row
with its error; the others are kept. Each worker runs numba on one thread.
"""

from __future__ import annotations

import csv
import itertools
import multiprocessing as mp
import os
import tempfile
import time
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import fields
from pathlib import Path

from ..errors import InputError
from ..packing import Packing
from .parameters import BondedMaterial
from .stopping import StopCriteria

MODES = ("grid", "one_at_a_time")


def _init_worker() -> None:
    import numba

    numba.set_num_threads(1)


def run_case(specimen_path: str, material: BondedMaterial, stop: StopCriteria,
             sample_every: int = 100) -> dict:
    """One compression run; returns the bulk properties (thesis units) and timing."""
    from .compression import CompressionTest

    t0 = time.perf_counter()
    res = CompressionTest(specimen_path, material, sample_every=sample_every).run(stop)
    row = res.bulk.table_row()
    row.update({"steps": res.info["steps"], "wall_s": time.perf_counter() - t0,
                "stopped": res.info["stopped"]})
    return row


def cases(base: BondedMaterial, grid: dict, mode: str = "grid") -> list[dict]:
    """The parameter changes of each run: a list of ``{name: value}``."""
    if mode not in MODES:
        raise InputError(f"mode = {mode!r} is not one of {MODES}")
    known = {f.name for f in fields(BondedMaterial)}
    for k, vals in grid.items():
        if k not in known:
            raise InputError(f"unknown parameter {k!r} in the grid (one of {sorted(known)})")
        if len(list(vals)) == 0:
            raise InputError(f"parameter {k!r} has no values")
    if mode == "grid":
        names = list(grid)
        return [dict(zip(names, combo)) for combo in itertools.product(*grid.values())]
    return [{k: v} for k, vals in grid.items() for v in vals]


def parametric_study(specimen: Packing | str | Path, base: BondedMaterial, grid: dict, *,
                     stop: StopCriteria | None = None, mode: str = "grid",
                     processes: int | None = None, out: str | Path | None = None,
                     sample_every: int = 100, log=print) -> list[dict]:
    """Run ``base`` with each change of ``grid`` (``{parameter: [values]}``) and return
    one row per run: the changed parameters, the bulk properties, ``status`` ("ok" or
    the error). ``processes`` defaults to the CPU count (1 runs in this process).
    With ``out`` the table is written to ``out/parametric.csv``."""
    todo = cases(base, grid, mode)
    mats = [base.with_(**c) for c in todo]  # validates every value before anything runs
    stop = stop or StopCriteria()
    tmp = None
    if isinstance(specimen, Packing):
        tmp = tempfile.TemporaryDirectory()
        path = Path(tmp.name) / "specimen.npz"
        specimen.save(path)
        specimen = path
    specimen = str(specimen)
    if not Path(specimen).exists():
        raise InputError(f"specimen file {specimen} does not exist")
    rows: list[dict] = []

    def report(k: int, row: dict) -> None:
        what = ", ".join(f"{n} = {v:g}" for n, v in todo[k].items())
        if row["status"] == "ok":
            log(f"  {what}: f_c {row['f_c (MPa)']:.2f} MPa, E_c(0.4) "
                f"{row['E_c(0.4) (GPa)']:.2f} GPa ({row['wall_s']:.0f} s)")
        else:
            log(f"  {what}: FAILED {row['status']}")

    try:
        results = run_materials(specimen, mats, stop, processes=processes,
                                sample_every=sample_every, on_done=report)
    finally:
        if tmp is not None:
            tmp.cleanup()
    rows = [{**c, **r} for c, r in zip(todo, results)]
    if out is not None:
        write_table(rows, Path(out) / "parametric.csv")
    return rows


def run_materials(specimen_path: str, materials: list[BondedMaterial], stop: StopCriteria, *,
                  processes: int | None = None, sample_every: int = 100,
                  on_done=None) -> list[dict]:
    """Run each material on the specimen file; one row per run, in order, each with a
    ``status`` ("ok" or the error). A failed run does not stop the others."""
    processes = (os.cpu_count() or 1) if processes is None else int(processes)
    processes = max(1, min(processes, len(materials)))
    rows: list[dict] = [{} for _ in materials]

    def finish(k: int, fn) -> None:
        try:
            rows[k] = {**fn(), "status": "ok"}
        except Exception as e:  # noqa: BLE001 (one failed run must not lose the rest)
            rows[k] = {"status": f"{type(e).__name__}: {e}"}
        if on_done is not None:
            on_done(k, rows[k])

    if processes == 1:
        for k, m in enumerate(materials):
            finish(k, lambda m=m: run_case(specimen_path, m, stop, sample_every))
        return rows
    with ProcessPoolExecutor(max_workers=processes, mp_context=mp.get_context("spawn"),
                             initializer=_init_worker) as pool:
        futs = {pool.submit(run_case, specimen_path, m, stop, sample_every): k
                for k, m in enumerate(materials)}
        for f in as_completed(futs):
            finish(futs[f], f.result)
    return rows


def write_table(rows: list[dict], path: Path) -> Path:
    """Rows (dicts, possibly with different keys) as one CSV."""
    path.parent.mkdir(parents=True, exist_ok=True)
    keys: list[str] = []
    for r in rows:
        keys += [k for k in r if k not in keys]
    with open(path, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=keys)
        w.writeheader()
        for r in rows:
            w.writerow({k: (f"{v:.6g}" if isinstance(v, float) else v) for k, v in r.items()})
    return path


def format_table(rows: list[dict], columns: list[str] | None = None) -> str:
    """A plain-text table of the rows (the changed parameters first)."""
    if not rows:
        return "(no runs)"
    columns = columns or [k for k in rows[0] if k not in ("stopped",)]
    width = {c: max(len(c), 10) for c in columns}
    lines = ["  ".join(f"{c:>{width[c]}}" for c in columns)]
    for r in rows:
        cells = []
        for c in columns:
            v = r.get(c, "")
            cells.append(f"{v:>{width[c]}.4g}" if isinstance(v, float | int)
                         and not isinstance(v, bool) else f"{str(v)[:width[c]]:>{width[c]}}")
        lines.append("  ".join(cells))
    return "\n".join(lines)
