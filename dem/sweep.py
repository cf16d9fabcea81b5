"""Parameter sweeps on a local process pool, or on a Dask distributed cluster.

:func:`run_sweep` calls ``func(**case)`` for every case (a dict of keyword arguments) and
gathers one row per case: the case's parameters, ``status`` (``"ok"`` or the error as
text), ``wall_s`` and whatever mapping ``func`` returned. A run that raises becomes a row
with its error; the others are kept. By default the cases run in a local process pool
(each worker with numba on one thread, so a 2-core machine runs two cases at once); given
a scheduler address (``"tcp://host:8786"``) or a ``distributed.Client``, they run on that
Dask cluster (install the optional group ``dem[dist]``). :func:`grid` and
:func:`one_at_a_time` build case lists. ``func`` must be importable by the workers (a
module-level function).

The compression study of :mod:`dem.lab.parametric` is the compression-specific front end;
this is the generic engine for any function (verification cases, calibration loops,
time-step studies).
"""

from __future__ import annotations

import csv
import itertools
import multiprocessing as mp
import os
import time
import traceback
from collections.abc import Callable, Iterable, Mapping
from concurrent.futures import ProcessPoolExecutor, as_completed
from pathlib import Path

from .errors import InputError


def grid(**values: Iterable) -> list[dict]:
    """Every combination of the given values: ``grid(a=[1, 2], b=[3])``."""
    names = list(values)
    return [dict(zip(names, combo)) for combo in itertools.product(*values.values())]


def one_at_a_time(base: Mapping, **values: Iterable) -> list[dict]:
    """``base`` with one parameter changed at a time (the base case first)."""
    out = [dict(base)]
    for k, vals in values.items():
        out += [{**base, k: v} for v in vals if v != base.get(k)]
    return out


def _set_threads(threads: int) -> None:
    """numba's thread count for the calling thread."""
    import numba

    numba.set_num_threads(threads)


def _call(func: Callable, case: dict, threads: int | None = None) -> dict:
    """Run one case on ``threads`` numba threads (None: as set); never raises: failures
    come back as a row with their error. numba's thread count belongs to the calling
    thread, so it is set here, in the thread that runs the case (a Dask worker runs its
    tasks in threads of its own)."""
    if threads is not None:
        _set_threads(threads)
    t0 = time.perf_counter()
    row = dict(case)
    try:
        res = func(**case)
        if res is not None:
            if not isinstance(res, Mapping):
                res = {"result": res}
            row.update(res)
        row["status"] = "ok"
    except Exception as exc:  # one failed run must not lose the others
        row["status"] = f"{type(exc).__name__}: {exc}"
        row["traceback"] = traceback.format_exc(limit=5)
    row["wall_s"] = time.perf_counter() - t0
    return row


def run_sweep(func: Callable, cases: Iterable[Mapping], *, scheduler=None,
              processes: int | None = None, threads_per_run: int = 1,
              out: str | Path | None = None, log: Callable | None = None,
              on_done: Callable[[int, dict], None] | None = None) -> list[dict]:
    """Run ``func(**case)`` for each case and return the rows in case order.

    Parameters
    ----------
    scheduler
        ``None`` (local), a Dask scheduler address, or a ``distributed.Client``.
    processes
        Local pool size (default: CPU count); 1 runs in this process.
    threads_per_run
        numba threads of each run in a pool worker.
    out
        A ``.csv`` path for the gathered table (columns: union of the rows' keys).
    log
        Called with a line per finished run.
    on_done
        Called with the case's index and its row as each run finishes.
    """
    todo = [dict(c) for c in cases]
    if not todo:
        raise InputError("the sweep has no cases")
    rows: list[dict | None] = [None] * len(todo)

    def done(k: int, row: dict) -> None:
        rows[k] = row
        if on_done:
            on_done(k, row)
        if log:
            log(f"[{sum(r is not None for r in rows)}/{len(todo)}] {todo[k]}: {row['status']} "
                f"({row['wall_s']:.1f} s)")

    if scheduler is not None:
        _run_dask(func, todo, scheduler, threads_per_run, done)
    else:
        n = processes or os.cpu_count() or 1
        if n <= 1 or len(todo) == 1:
            for k, case in enumerate(todo):
                done(k, _call(func, case))
        else:
            ctx = mp.get_context("spawn")  # numba and threads do not survive fork well
            with ProcessPoolExecutor(n, mp_context=ctx) as pool:
                futs = {pool.submit(_call, func, case, threads_per_run): k
                        for k, case in enumerate(todo)}
                for fut in as_completed(futs):
                    k = futs[fut]
                    try:
                        row = fut.result()
                    except Exception as exc:  # the worker itself died (killed, out of memory)
                        row = {**todo[k], "status": f"worker lost: {exc!r}", "wall_s": 0.0}
                    done(k, row)
    table = [r for r in rows if r is not None]
    if out is not None:
        write_csv(table, out)
    return table


def _run_dask(func, todo, scheduler, threads, done) -> None:
    try:
        from distributed import Client
        from distributed import as_completed as dask_completed
    except ImportError as exc:  # pragma: no cover - depends on the optional group
        raise InputError("a Dask scheduler was given but dask.distributed is not installed: "
                         "pip install 'dem[dist]'") from exc
    own = not isinstance(scheduler, Client)
    client = Client(scheduler) if own else scheduler
    try:
        futs = [client.submit(_call, func, case, threads, pure=False) for case in todo]
        index = {f.key: k for k, f in enumerate(futs)}
        for fut in dask_completed(futs):
            k = index[fut.key]
            try:
                row = fut.result()
            except Exception as exc:  # worker lost
                row = {**todo[k], "status": f"worker lost: {exc!r}", "wall_s": 0.0}
            done(k, row)
    finally:
        if own:
            client.close()


def write_csv(rows: list[dict], path: str | Path) -> Path:
    """The gathered table as CSV (tracebacks left out)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    cols: list[str] = []
    for r in rows:
        cols += [k for k in r if k not in cols and k != "traceback"]
    with path.open("w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=cols, extrasaction="ignore")
        w.writeheader()
        w.writerows(rows)
    return path
