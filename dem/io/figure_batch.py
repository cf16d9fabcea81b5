"""Drawing a batch of figures at once: the figures split over forked processes.

A figure costs matplotlib most of its time in laying out text and ticks, in Python, one
core at a time; a run that ends with ten figures waits for them one by one. Where the
operating system forks (Linux) and the figures draw through the Agg back end,
:func:`draw_figures` forks one worker per further core, each drawing its share of the
batch from the parent's memory as it stands (nothing is pickled), while the parent draws
its own share. A worker draws only: it collects no garbage (a cycle it freed could hold
an object whose finaliser needs a thread the fork did not copy), writes nothing to the
parent's streams and leaves through ``os._exit``. The parent waits for each worker at
most ``timeout`` seconds; a worker that failed, was killed or did not finish in time
has its figures drawn again by the parent, so a figure is never lost and a drawing error
is raised where it happened, in the parent. The files are the same whichever process
drew them.
"""

from __future__ import annotations

import gc
import os
import signal
import sys
import time
import warnings
from collections.abc import Callable, Mapping
from pathlib import Path

from ..validation import check_range
from .figures import pyplot

#: one figure: the file it writes and the call that writes it
FigureJob = tuple[Path, Callable[[], object]]


def usable_cores() -> int:
    """Cores this process may run on."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - not Linux
        return os.cpu_count() or 1


def can_fork() -> bool:
    """Whether figures may be drawn in forked workers: Linux, and matplotlib's Agg back
    end (an interactive back end's connection must not be shared with a copy)."""
    if not sys.platform.startswith("linux") or not hasattr(os, "fork"):
        return False
    import matplotlib

    pyplot()  # the back end the figures draw with
    return matplotlib.get_backend().lower() == "agg"


def draw_figures(jobs: Mapping[str, FigureJob], workers: int | None = None,
                 timeout: float = 120.0) -> dict[str, Path]:
    """Draw every figure of ``jobs`` (``name -> (path, draw)``); return ``name -> path``
    in the order of ``jobs``.

    ``workers``: processes drawing at once, the parent included (default: the usable
    cores, at most one per figure); 1 draws in this process alone. ``timeout``: the
    longest wait (s) for a worker once the parent's share is drawn."""
    if workers is not None:
        check_range("workers", workers, 1, None)
    check_range("timeout", timeout, 0.0, None)
    names = list(jobs)
    n = max(1, min(len(names), workers if workers is not None else usable_cores()))
    if n > 1 and not can_fork():
        n = 1
    shares = [names[k::n] for k in range(n)]
    children: list[tuple[int, list[str]]] = []
    try:
        for share in shares[1:]:
            pid = _fork_worker([jobs[name][1] for name in share])
            if pid is None:  # the fork failed: this process draws the share
                shares[0] = shares[0] + share
            else:
                children.append((pid, share))
        for name in shares[0]:
            jobs[name][1]()
        redo = _wait(children, timeout)
    finally:  # an error or an interrupt here: no worker left behind
        for pid, _ in children:
            _kill(pid)
    for name in redo:  # raises here what failed in a worker
        jobs[name][1]()
    return {name: Path(jobs[name][0]) for name in names}


def _fork_worker(draws: list[Callable[[], object]]) -> int | None:
    """Fork a process that calls each of ``draws`` and exits (0 when all succeeded);
    the child's pid, None if the fork failed."""
    for stream in (sys.stdout, sys.stderr):
        if stream is not None:
            stream.flush()
    # no interrupt between the fork and the worker's own try: it would unwind into the
    # parent's code (and run its exit handlers) in the worker
    blocked = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT, signal.SIGTERM})
    try:
        with warnings.catch_warnings():
            # Python 3.12+ warns that a fork of a process with threads (numba's, rerun's)
            # may deadlock in the child where it takes a lock another thread held; the
            # worker draws with matplotlib alone, which takes none of theirs
            warnings.filterwarnings("ignore", message=".*multi-threaded.*fork",
                                    category=DeprecationWarning)
            pid = os.fork()
    except OSError:
        signal.pthread_sigmask(signal.SIG_SETMASK, blocked)
        return None
    if pid:
        signal.pthread_sigmask(signal.SIG_SETMASK, blocked)
        return pid
    code = 1  # the worker: nothing below may return into the parent's code
    try:
        signal.pthread_sigmask(signal.SIG_SETMASK, blocked)
        gc.disable()
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, 1)
        os.dup2(devnull, 2)
        for draw in draws:
            draw()
        code = 0
    finally:
        os._exit(code)


def _kill(pid: int) -> None:
    """Kill and reap worker ``pid`` if it is still there."""
    try:
        if os.waitpid(pid, os.WNOHANG) == (0, 0):
            os.kill(pid, signal.SIGKILL)
            os.waitpid(pid, 0)
    except ChildProcessError:  # reaped already
        pass


def _wait(children: list[tuple[int, list[str]]], timeout: float) -> list[str]:
    """Reap every worker; the names of the figures of those that failed or did not end
    within ``timeout`` s (those are killed)."""
    redo: list[str] = []
    deadline = time.monotonic() + timeout
    for pid, share in children:
        while True:
            done, status = os.waitpid(pid, os.WNOHANG)
            if done:
                ok = os.WIFEXITED(status) and os.WEXITSTATUS(status) == 0
                break
            if time.monotonic() > deadline:
                os.kill(pid, signal.SIGKILL)
                os.waitpid(pid, 0)
                ok = False
                break
            time.sleep(0.005)
        if not ok:
            redo += share
    children.clear()  # every one reaped
    return redo
