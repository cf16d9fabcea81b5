"""Serial and parallel compiled variants of one kernel, each with its own disk cache.

numba names a cached function's files after its module, qualified name and first
line, and its cache index is keyed by the signature, not by ``parallel``. Compiling
one Python function twice, ``njit(cache=True)(f)`` and ``njit(cache=True,
parallel=True)(f)``, therefore makes both dispatchers share one cache entry:
whichever variant compiled first is what both load in every later process, so the
"parallel" kernel may silently run on one thread (or the "serial" one spawn
threads). :func:`serial_and_parallel` compiles two copies of the function under
distinct qualified names, so each variant keeps its own cache file.
"""

from __future__ import annotations

import types
from collections.abc import Callable

import numba as nb


def _renamed(func: Callable, suffix: str) -> Callable:
    """A copy of ``func`` (same code, globals, defaults) named ``<name>__<suffix>``."""
    copy = types.FunctionType(func.__code__, func.__globals__, f"{func.__name__}__{suffix}",
                              func.__defaults__, func.__closure__)
    copy.__qualname__ = f"{func.__qualname__}__{suffix}"
    copy.__module__ = func.__module__
    copy.__doc__ = func.__doc__
    copy.__kwdefaults__ = func.__kwdefaults__
    return copy


def serial_and_parallel(func: Callable, **options) -> tuple[Callable, Callable]:
    """``(serial, parallel)`` numba dispatchers of ``func`` (``cache=True`` plus
    ``options``), whose ``prange`` loops run on one thread and on numba's thread
    pool respectively, each cached under its own name."""
    serial = nb.njit(cache=True, **options)(_renamed(func, "serial"))
    parallel = nb.njit(cache=True, parallel=True, **options)(_renamed(func, "parallel"))
    return serial, parallel
